"""Figures of one case: its supplies along the samples, and each check's scaled
residual on a log axis against its tolerance, so a failing balance shows at once.

matplotlib is an optional extra (``pip install "jumpcheck[plot]"``); it is
imported only here, only when a figure is drawn, with the Agg canvas and a
:class:`matplotlib.figure.Figure` (never pyplot's global state).

A check passes at a sample when ``|r|/scale <= rtol + atol/scale``: the dashed
line is ``rtol``, the bound where ``scale`` is large against ``atol/rtol``.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..bodies import get
from ..errors import JumpcheckError
from ..quantities import Boost
from ..report import CaseReport, Status

FIGURE_FORMATS = ("png", "svg", "pdf")
#: scaled residuals of exactly 0 are drawn here (a log axis has no 0)
FLOOR = 1e-18
FIGSIZE = (8.0, 9.0)
DPI = 90
_AXES = "xyz"
_COMPONENT_COLORS = ("tab:red", "tab:green", "tab:blue")
_STATUS_COLORS = {Status.FAIL: "red", Status.INCONCLUSIVE: "darkorange"}
#: markers and dashes cycle over the checks, so that equal residuals stay distinguishable
_MARKERS = "os^vDxP*"
_LINES = ("-", "--", "-.", ":")


def figure_format(path: str | os.PathLike[str]) -> str:
    """The figure format of ``path`` from its suffix (png, svg or pdf)."""
    kind = Path(path).suffix.lower().lstrip(".")
    if kind not in FIGURE_FORMATS:
        shown = f"'.{kind}'" if kind else "no suffix"
        raise JumpcheckError(
            f"unknown figure format {shown} (use .png, .svg or .pdf)", source=os.fspath(path)
        )
    return kind


def _matplotlib() -> tuple[Any, Any, Any]:
    """(matplotlib, Figure, FigureCanvasAgg), or the one-line error saying how to install it."""
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise JumpcheckError(
            'jumpcheck plot needs matplotlib: pip install "jumpcheck[plot]"'
        ) from None
    return matplotlib, Figure, FigureCanvasAgg


def _abscissa(case: CaseReport) -> tuple[np.ndarray, str]:
    n = case.n_samples
    if case.coordinate is not None:
        name, value = case.coordinate
        if np.shape(value) == (n,) and n > 1:
            return np.asarray(value, dtype=float), name
    return np.arange(n, dtype=float), "sample"


def _style(n: int) -> dict[str, Any]:
    return {"marker": "o", "markersize": 3} if n <= 50 else {}


def _supplies(ax, case: CaseReport, x: np.ndarray, names: tuple[str, ...], title: str) -> None:
    style = _style(case.n_samples)
    for name in names:
        s = case.supplies.get(name)
        if s is None or s.values is None:
            continue
        values = np.array(s.values, dtype=float).reshape(case.n_samples, -1)
        if s.defined is not None:
            values[~s.defined] = np.nan
        dashes = "-" if name in ("P", "E") else "--" if name in ("R", "W") else ":"
        for j in range(values.shape[1]):
            color = _COMPONENT_COLORS[j] if values.shape[1] == 3 else None
            label = f"{name}_{_AXES[j]}" if values.shape[1] == 3 else name
            ax.plot(x, values[:, j], dashes, color=color, label=label, **style)
    ax.set_title(title, fontsize=10, loc="left")
    ax.axhline(0.0, color="0.7", linewidth=0.8)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, ncols=4, loc="best")


def _residuals(ax, case: CaseReport, x: np.ndarray) -> list[str]:
    """Each applicable check's scaled residual and its rtol line; the checks not drawn."""
    small = case.n_samples <= 50
    notes = []
    tolerances: dict[float, list[str]] = {}
    lowest = np.inf
    for i, c in enumerate(case.checks):
        if c.values is None:
            notes.append(f"{c.id} {c.status}" + (f" ({c.reason})" if c.reason else ""))
            continue
        values = np.maximum(np.broadcast_to(np.asarray(c.values, dtype=float), x.shape), FLOOR)
        lowest = min(lowest, float(values.min()))
        style = {"marker": _MARKERS[i % len(_MARKERS)], "markersize": 4} if small else {}
        ax.plot(x, values, _LINES[i % len(_LINES)], label=f"{c.id} ({c.status})", **style)
        if c.status in _STATUS_COLORS and c.worst_sample is not None:
            ax.plot(
                x[c.worst_sample],
                values[c.worst_sample],
                "o",
                markersize=9,
                markerfacecolor="none",
                markeredgecolor=_STATUS_COLORS[c.status],
                markeredgewidth=2,
            )
        tolerances.setdefault(c.rtol, []).append(c.id)
    for rtol, ids in sorted(tolerances.items()):
        which = "" if len(tolerances) == 1 else " (" + ", ".join(ids) + ")"
        ax.axhline(max(rtol, FLOOR), color="black", linestyle="--", linewidth=1.2,
                   label=f"rtol = {rtol:g}{which}")
    ax.set_yscale("log")
    # a decade below the smallest residual or rtol drawn (FLOOR / 10 when some residual is 0)
    ax.set_ylim(bottom=min(lowest, *(max(r, FLOOR) for r in tolerances), 1.0) / 10)
    ax.set_ylabel(f"|r| / scale  (0 drawn at {FLOOR:g})", fontsize=9)
    ax.set_title(
        "scaled residuals; dashed: rtol (a sample passes when |r|/scale <= rtol + atol/scale)",
        fontsize=10,
        loc="left",
    )
    ax.grid(True, which="major", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(
            fontsize=8,
            ncols=3,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.14),
            title="not drawn: " + "; ".join(notes) if notes else None,
            title_fontsize=7,
        )
    return notes


def figure(case: CaseReport) -> Any:
    """The figure of a case checked with per-sample values (a matplotlib Figure)."""
    if case.n_samples and all(c.values is None for c in case.checks if c.status != Status.NA):
        if any(c.status != Status.NA for c in case.checks):
            raise JumpcheckError("the case was checked without per-sample values")
    _, Figure, FigureCanvasAgg = _matplotlib()
    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    forces, powers, residuals = fig.subplots(3, 1, sharex=True, height_ratios=(1, 1, 1.4))
    x, label = _abscissa(case)
    table = get(case.body).supplies
    vectors = tuple(s.name for s in table if s.kind == "vector" and s.boost != Boost.FOLLOWS)
    scalars = tuple(s.name for s in table if s.kind == "scalar")
    titles = [f"{s.quantity} supply {s.name}" for s in table if s.name in vectors]
    _supplies(forces, case, x, vectors, " and ".join(titles) + " (F_ext = −P)")
    _supplies(powers, case, x, scalars, "power supplies and release rate: " + ", ".join(scalars))
    _residuals(residuals, case, x)
    residuals.set_xlabel(label)
    fig.suptitle(f"{case.name} ({case.body}): {case.status.upper()}\n{case.source}", fontsize=11)
    return fig


def figure_bytes(case: CaseReport, kind: str = "png") -> bytes:
    """The case's figure as a PNG, SVG or PDF file's bytes."""
    fig = figure(case)
    buffer = io.BytesIO()
    extra = {"pil_kwargs": {"optimize": True}} if kind == "png" else {}
    fig.savefig(buffer, format=kind, metadata=_metadata(kind), **extra)
    return buffer.getvalue()


def _metadata(kind: str) -> dict[str, Any]:
    # no software version or date, so that a PNG of the same case is the same file
    return {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[kind]
