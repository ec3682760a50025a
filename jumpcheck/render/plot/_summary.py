"""The summary figure of a batch: one row per file, one point per applicable check at the
check's worst scaled residual over the file's samples divided by its ``rtol``, on a log axis,
coloured by the check's status; the line at 1 is the tolerance. Unreadable files are listed
below the axes with what is wrong.

A check passes at a sample when ``|r|/scale <= rtol + atol/scale`` (on extracted data it is
inconclusive when its ``COVERAGE·δ`` band covers the residual and exceeds the tolerance): a
pass right of the line is a residual within ``atol`` where the scale is small; the colour is
the verdict.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ...report import CaseReport, Report, Status
from .._common import safe, summary
from ._figure import (
    NOTE_SIZE,
    NOTE_WIDTH,
    STATUS_COLORS,
    LegendLayout,
    new_figure,
    notes_height,
    notes_panel,
    split,
    wrap,
)

#: the most files drawn (the notes say how many more there were)
MAX_ROWS = 150
#: inches: the title, a file's row, the axis below the rows
HEADER = 0.75
ROW = 0.24
AXIS = 0.75
#: characters of a file's name shown (its end)
LABEL = 46
#: worst first, so that a failing check is drawn above a passing one at the same place
_ORDER = (Status.PASS, Status.INCONCLUSIVE, Status.FAIL)


def common_folder(sources: list[str]) -> str:
    """The folder every source lies in ("" when they share none), so that rows name files
    relative to it."""
    folders = [os.path.dirname(s) for s in sources]
    if not folders or not all(folders):
        return ""
    try:
        return os.path.commonpath(folders)
    except ValueError:  # absolute and relative paths mixed
        return ""


def _label(source: str, folder: str, case_status: Status, invariance_failed: list[str]) -> str:
    name = safe(os.path.relpath(source, folder) if folder else source)
    if len(name) > LABEL:
        name = "…" + name[-(LABEL - 1) :]
    extra = f", {' and '.join(invariance_failed)} not invariant" if invariance_failed else ""
    return f"{name}  {case_status.value}{extra}"


def ratios(report: Report) -> list[list[tuple[str, Status, float]]]:
    """Per case, each applicable check's (id, status, worst |r|/scale ÷ rtol); rtol 0 gives
    inf for a residual and 0 for none."""
    out: list[list[tuple[str, Status, float]]] = []
    for case in report.cases:
        row: list[tuple[str, Status, float]] = []
        for c in case.checks:
            if c.status == Status.NA or c.max_scaled_residual is None:
                continue
            worst = float(c.max_scaled_residual)
            ratio = worst / c.rtol if c.rtol > 0 else (np.inf if worst > 0 else 0.0)
            row.append((c.id, c.status, ratio))
        out.append(row)
    return out


def summary_figure(report: Report, *, rows: int = MAX_ROWS) -> Any:
    """The summary figure of a batch's Report (a matplotlib Figure): at most ``rows`` files."""
    cases = report.cases[:rows]
    points = ratios(report)[:rows]
    handles, labels = _legend_entries()
    legend = LegendLayout.of(labels, NOTE_WIDTH)
    lines = wrap(_notes(report, rows), NOTE_WIDTH, NOTE_SIZE)
    below = notes_height(legend, lines)
    body = HEADER + ROW * max(len(cases), 1) + AXIS
    fig = new_figure(body + below)
    top, bottom = split(fig, body, below)
    ax = top.subplots()
    folder = common_folder([c.source for c in cases])
    finite = [r for row in points for _, _, r in row if np.isfinite(r) and r > 0]
    lo = min([*finite, 1e-3]) / 5
    hi = max([*finite, 10.0]) * 5
    for y, row in enumerate(points):
        _draw_row(ax, y, row, lo, hi)
    ax.axvline(1.0, color="black", linestyle="--", linewidth=1.0)
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(max(len(cases), 1) - 0.5, -0.5)
    if not cases:
        ax.text(0.5, 0.5, "no file could be checked", transform=ax.transAxes, ha="center", va="center")
    _label_files(ax, cases, folder)
    where = f" in {safe(folder)}{os.sep}" if folder else ""
    top.suptitle(f"jumpcheck: {summary(report)}{where}", fontsize=11)
    if bottom is not None:
        notes_panel(bottom, below, handles, labels, lines, legend)
    return fig


def _legend_entries() -> tuple[list[Any], list[str]]:
    """The legend's handles and labels: one marker per verdict, then the tolerance line."""
    from matplotlib.lines import Line2D

    statuses = [Status.PASS, Status.INCONCLUSIVE, Status.FAIL]
    handles: list[Any] = [
        Line2D([], [], marker="o", linestyle="none", color=STATUS_COLORS[s], markersize=6) for s in statuses
    ]
    labels = [s.value for s in statuses]
    handles.append(Line2D([], [], color="black", linestyle="--"))
    labels.append("tolerance: worst |r|/scale = rtol")
    return handles, labels


def _notes(report: Report, rows: int) -> list[str]:
    """The paragraphs below the summary: how to read it, the files not drawn, the unreadable ones."""
    paragraphs = [
        "each point: a check's worst scaled residual |r|/scale over the file's samples, divided by its "
        "rtol (log scale); the colour is the verdict (a pass right of the line lies within atol, "
        "where the scale is small; an inconclusive check, within its uncertainty band on extracted "
        "data); checks that do not apply are left out; "
        "0 is drawn at the left edge; a file that does not pass is labelled with its worst failing "
        "check (its worst inconclusive one when none fails)."
    ]
    if len(report.cases) > rows:
        paragraphs.append(f"… and {len(report.cases) - rows} more files, not drawn (the report lists them)")
    for e in report.errors:
        paragraphs.append(f"unreadable: {safe(e.source)}: {safe(e.message)}")
    return paragraphs


def _draw_row(ax: Any, y: int, row: list[tuple[str, Status, float]], lo: float, hi: float) -> None:
    """One file's row: a point per check (clipped to [lo, hi]), coloured by its verdict, and the
    label of the check that makes the file's verdict."""
    for status in _ORDER:
        xs = [min(max(r, lo), hi) for _, s, r in row if s == status]
        if xs:
            ax.plot(
                xs,
                [y] * len(xs),
                "o",
                color=STATUS_COLORS[status],
                markersize=5,
                alpha=0.85,
                markeredgewidth=0.5,
                markeredgecolor="white",
                zorder=2 + _ORDER.index(status),
            )
    # the check that makes the file's verdict: a failing one before any inconclusive one
    bad = [(s == Status.FAIL, r, i) for i, s, r in row if s != Status.PASS]
    if bad:
        _, r, check = max(bad)
        ax.annotate(
            check,
            (min(max(r, lo), hi), y),
            xytext=(6, 0),
            textcoords="offset points",
            fontsize=6.5,
            va="center",
            color="0.2",
            annotation_clip=False,
        )


def _label_files(ax: Any, cases: list[CaseReport], folder: str) -> None:
    """The y axis: each file's label, coloured by its verdict; the x label and the grid."""
    ax.set_yticks(range(len(cases)))
    ticks = ax.set_yticklabels(
        [
            _label(c.source, folder, c.status, [k for k, v in c.invariance.items() if not v.passed])
            for c in cases
        ],
        fontsize=7,
    )
    for tick, case in zip(ticks, cases, strict=True):
        tick.set_color(STATUS_COLORS[case.status] if case.status != Status.PASS else "0.15")
    ax.set_xlabel("worst |r| / scale ÷ rtol", fontsize=9)
    ax.grid(True, axis="x", which="major", alpha=0.3)
    ax.grid(True, axis="y", alpha=0.15)
    ax.tick_params(axis="x", labelsize=8)
