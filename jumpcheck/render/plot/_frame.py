"""The figure of one frame of a field document's extraction (from
:func:`jumpcheck.extraction.diagnose`): how each one-sided limit was obtained.

- top left, the nodes: the frame's curve in its plane of best fit, with the
  nodes of each side's tangent window, the discontinuity and the two one-sided
  tangents, so that the kink shows;
- top right, the choice made for every limit: gap, window, degree, δ and its
  largest part;
- one row per limit: on the left the window's data (order 0) or their finite
  differences (higher orders), the fitted curve from s0 to the far end of the
  window, and the limit at s0 with its ±COVERAGE·δ bar, the windows shaded;
  on the right the plateau scan, how far the estimate at each gap of the
  ladder is from the chosen limit (with the chosen window and degree, and
  with each gap's reference candidate), against the limit's δ;
- below, the extraction's diagnostics (plain sentences).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...tolerances import COVERAGE

if TYPE_CHECKING:
    from collections.abc import Callable

    from matplotlib.axes import Axes
    from matplotlib.ticker import NullLocator
from ...units import label as label_of
from ._figure import (
    AXES,
    COMPONENT_COLORS,
    NOTE_SIZE,
    NOTE_WIDTH,
    LegendLayout,
    new_figure,
    notes_height,
    notes_panel,
    split,
    wrap,
)

#: the colours of the sides
SIDE_COLORS = {"minus": "tab:purple", "plus": "tab:orange"}
#: heights in inches: the title, the row of the nodes, a limit's row
HEADER = 0.7
OVERVIEW = 2.7
ROW = 1.75
#: the widths of the fits' and the scans' columns
COLUMNS = (1.7, 1.0)
#: the width of the table of choices, inches
_TABLE_WIDTH = 2.6
#: the limit whose windows are shown on the nodes (the tangent: where a string kinks)
_SHOWN = ("X_s", "X")


def _sides(diagnosis: dict[str, Any]) -> list[str]:
    return [side for side in ("minus", "plus") if side in diagnosis["sides"]]


def _limits(diagnosis: dict[str, Any]) -> list[str]:
    names: list[str] = []
    for side in _sides(diagnosis):
        names.extend(n for n in diagnosis["sides"][side] if n not in names)
    return names


def _colors(c: int) -> list[str]:
    return list(COMPONENT_COLORS) if c == 3 else ["0.15"] * c


def _projection(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the mean, the two principal directions) of the nodes: the plane they lie nearest to."""
    mean = X.mean(axis=0)
    _, _, vt = np.linalg.svd(X - mean, full_matrices=False)
    basis = vt[:2] if vt.shape[0] >= 2 else np.eye(3)[:2]
    return mean, basis


def _nodes_panel(ax: Axes, d: dict[str, Any], units: dict[str, str] | None = None) -> None:
    """The frame's curve in its plane, each side's window, the discontinuity and its tangents."""
    X = np.asarray(d["nodes"]["X"], dtype=float)
    s = np.asarray(d["nodes"]["s"], dtype=float)
    mean, basis = _projection(X)

    def project(points: Any) -> np.ndarray:
        projected: np.ndarray = (np.asarray(points, dtype=float).reshape(-1, 3) - mean) @ basis.T
        return projected

    p = project(X)
    ax.plot(p[:, 0], p[:, 1], "-", color="0.75", linewidth=1.0, zorder=1)
    ax.plot(p[:, 0], p[:, 1], ".", color="0.55", markersize=2.5, zorder=1, label="nodes")
    sides = _sides(d)
    shown = next((n for n in _SHOWN if all(n in d["sides"][side] for side in sides)), None)
    length = 0.15 * (s.max() - s.min()) if s.size > 1 else 1.0
    at = None
    for side in sides:
        limits = d["sides"][side]
        if shown is not None:
            w = limits[shown]
            q = p[w["nodes"]]
            ax.plot(
                q[:, 0],
                q[:, 1],
                "o",
                color=SIDE_COLORS[side],
                markersize=3.5,
                zorder=2,
                label=f"{side} {shown} window ({len(w['nodes'])} nodes, gap {w['gap']})",
            )
        if "X" in limits:
            at = project(limits["X"]["value"])[0]
    if at is not None:
        _tangent_arrows(ax, d, sides, at, length, project)
        ax.plot(*at, "*", color="black", markersize=11, zorder=4, label=f"discontinuity, s0 = {d['s0']:.4g}")
    if units and units.get("X"):
        ax.set_xlabel(f"in-plane coordinate ({units['X']})", fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(
        "the nodes in their plane of best fit; arrows: the one-sided tangents X_s", fontsize=9, loc="left"
    )
    ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best", framealpha=0.85)


def _tangent_arrows(
    ax: Axes,
    d: dict[str, Any],
    sides: list[str],
    at: Any,
    length: float,
    project: Callable[[Any], np.ndarray],
) -> None:
    """An arrow from the discontinuity ``at`` along each side's one-sided tangent X_s (along
    +X_s on the plus side, −X_s on the minus side), ``length`` long before projection."""
    for side in sides:
        tangent = d["sides"][side].get("X_s")
        if tangent is None:
            continue
        sign = 1.0 if side == "plus" else -1.0
        t = np.asarray(tangent["value"], dtype=float)
        end = project(np.asarray(d["sides"][side]["X"]["value"]) + sign * length * t)[0]
        ax.annotate(
            "",
            xy=end,
            xytext=at,
            zorder=5,
            arrowprops={
                "arrowstyle": "-|>",
                "color": "black",
                "linewidth": 1.4,
                "mutation_scale": 12,
                "shrinkA": 0,
                "shrinkB": 0,
            },
        )


def _choices(ax: Axes, d: dict[str, Any]) -> None:
    """The table of choices: per limit and side, gap, window, degree, |δ| and its largest part."""
    ax.set_axis_off()
    parts = ("noise", "truncation", "plateau", "time", "track")
    rows = [f"{'limit':<7}{'side':<6}{'gap':>4}{'window':>7}{'deg':>4}{'|δ|':>10}  mostly"]
    for name in _limits(d):
        for side in _sides(d):
            e = d["sides"][side].get(name)
            if e is None:
                continue
            delta = float(np.linalg.norm(e["delta"]))
            largest = max(parts, key=lambda k: e[k])
            part = largest if e[largest] > 0 else "—"
            choice = f"{e['gap']:>4}{e['window']:>7}{e['degree']:>4}"
            rows.append(f"{name:<7}{side:<6}{choice}{delta:>10.2e}  {part}")
    speed = f"s0_dot = {d['s0_dot']:.6g} ± {d['s0_dot_uncertainty']:.2g}"
    head = [f"s0 = {d['s0']:.6g}, {speed}"]
    unfitted = d.get("unfitted", {})
    head += [
        f"{side}: {unfitted.get(side, 'a reservoir')} (no limits fitted)"
        for side in ("minus", "plus")
        if side not in d["sides"]
    ]
    head.append("")
    lines = head + rows
    # monospace: about 0.6 em a character; the column is about a third of the figure's width
    size = min(
        7.5,
        _TABLE_WIDTH * 72 / (0.61 * max(len(line) for line in lines)),
        OVERVIEW * 0.72 * 72 / (1.2 * len(lines)),
    )
    text = ax.text(
        0.0,
        1.0,
        "\n".join(lines),
        transform=ax.transAxes,
        va="top",
        ha="left",
        family="monospace",
        fontsize=size,
    )
    text.set_in_layout(False)


def _fit_panel(ax: Axes, d: dict[str, Any], name: str, units: dict[str, str] | None = None) -> None:
    """Each side's fit of ``name`` about s0 (:func:`_fit_side`), the discontinuity dashed."""
    s0 = d["s0"]
    sides = [side for side in _sides(d) if name in d["sides"][side]]
    spans = [np.asarray(d["sides"][side][name]["window_s"], dtype=float) for side in sides]
    lo = min([s0, *(float(w.min()) for w in spans)])
    hi = max([s0, *(float(w.max()) for w in spans)])
    margin = 0.06 * (hi - lo or 1.0)
    lo, hi = lo - margin, hi + margin
    ys: list[np.ndarray] = []
    order = 0
    for side in sides:
        order, drawn = _fit_side(ax, d, name, side, lo, hi)
        ys.extend(drawn)
    ax.axvline(s0, color="black", linestyle="--", linewidth=1.0)
    ax.set_xlim(lo, hi)
    values = np.concatenate([np.asarray(y, dtype=float).ravel() for y in ys])
    values = values[np.isfinite(values)]
    if values.size:
        bottom, top = float(values.min()), float(values.max())
        pad = 0.08 * (top - bottom) or 0.05 * max(abs(top), 1e-300)
        ax.set_ylim(bottom - pad, top + pad)
    what = (
        "the fit of the data"
        if order == 0
        else f"the fit's s-derivative of order {order}; ×: finite differences"
    )
    ax.set_title(f"{name}: {what}", fontsize=8, loc="left")
    ax.set_ylabel(label_of(name, units), fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)


def _fit_side(
    ax: Axes, d: dict[str, Any], name: str, side: str, lo: float, hi: float
) -> tuple[int, list[np.ndarray]]:
    """One side's fit of ``name``: its window shaded, the data (order 0, with the nearby nodes) or
    finite differences of the data (higher orders), the fitted curve and the limit with its
    uncertainty band; returns the derivative's order and the values drawn (for the y range)."""
    s0 = d["s0"]
    e = d["sides"][side][name]
    order: int = e["order"]
    ys: list[np.ndarray] = []
    ws = np.asarray(e["window_s"], dtype=float)
    data = np.asarray(e["data"], dtype=float).reshape(ws.size, -1)
    curve = np.asarray(e["curve"], dtype=float).reshape(len(e["curve_s"]), -1)
    value = np.asarray(e["value"], dtype=float)
    delta = COVERAGE * np.abs(np.asarray(e["delta"], dtype=float))
    colors = _colors(curve.shape[1])
    ax.axvspan(ws.min(), ws.max(), color=SIDE_COLORS[side], alpha=0.09, linewidth=0)
    if order == 0:
        field, coordinate = d["nodes"].get(name), d["nodes"].get(f"s_{name}", d["nodes"]["s"])
        if field is not None:
            fs = np.asarray(coordinate, dtype=float)
            fv = np.asarray(field, dtype=float).reshape(fs.size, -1)
            near = (fs >= lo) & (fs <= hi)
            for j in range(fv.shape[1]):
                ax.plot(fs[near], fv[near, j], ".", color=colors[j], markersize=2.5, alpha=0.35)
        for j in range(data.shape[1]):
            ax.plot(ws, data[:, j], ".", color=colors[j], markersize=4.5)
        ys.append(data)
    elif ws.size > order:
        rank = np.argsort(ws)
        diff, at = data[rank], ws[rank]
        for _ in range(order):
            diff = np.gradient(diff, at, axis=0, edge_order=2 if diff.shape[0] > 2 else 1)
        for j in range(diff.shape[1]):
            ax.plot(at, diff[:, j], "x", color=colors[j], markersize=3, alpha=0.5, markeredgewidth=0.8)
    for j in range(curve.shape[1]):
        ax.plot(e["curve_s"], curve[:, j], "-", color=colors[j], linewidth=1.3)
    ys.extend([curve, (value - delta)[None], (value + delta)[None]])
    nudge = (0.012 if side == "plus" else -0.012) * (hi - lo)
    for j in range(value.size):
        ax.errorbar(
            s0 + nudge,
            value[j],
            yerr=delta[j],
            fmt="D",
            color=colors[j],
            markersize=4.5,
            markeredgecolor=SIDE_COLORS[side],
            markeredgewidth=1.2,
            capsize=2.5,
            elinewidth=1.0,
        )
    return order, ys


def _scan_panel(ax: Axes, d: dict[str, Any], name: str) -> None:
    """|estimate − limit| against the gap, for the chosen window and degree and for each gap's
    reference candidate; the limit's |δ| dotted; the chosen gap marked."""
    found: list[float] = []
    curves = []
    for side in _sides(d):
        e = d["sides"][side].get(name)
        if e is None:
            continue
        scan = e["scan"]
        gap = np.asarray(scan["gap"], dtype=float)
        value = np.asarray(e["value"], dtype=float)
        chosen = np.linalg.norm(np.asarray(scan["chosen"], dtype=float) - value, axis=1)
        reference = np.linalg.norm(np.asarray(scan["reference"], dtype=float) - value, axis=1)
        delta = float(np.linalg.norm(e["delta"]))
        found.extend(v for v in (*chosen, *reference, delta) if np.isfinite(v) and v > 0)
        curves.append((side, gap, chosen, reference, delta, e["gap"]))
    floor = min(found) / 10 if found else 1e-16
    for side, gap, chosen, reference, delta, picked in curves:
        color = SIDE_COLORS[side]
        ax.plot(gap, np.maximum(chosen, floor), "o-", color=color, markersize=3, linewidth=1.2)
        ax.plot(
            gap, np.maximum(reference, floor), "s--", color=color, markersize=2.5, linewidth=0.9, alpha=0.6
        )
        if delta > 0:
            ax.axhline(delta, color=color, linestyle=":", linewidth=1.2)
        ax.axvline(picked, color=color, linewidth=0.8, alpha=0.7)
    gaps = sorted({g for _, gap, *_ in curves for g in gap.tolist()})
    ax.set_xscale("symlog", linthresh=1.0, linscale=0.5)
    if gaps:
        ax.set_xlim(-0.3, max(gaps) * 1.25 + 0.5)
        ax.set_xticks(gaps, [f"{g:g}" for g in gaps])
        ax.xaxis.set_minor_locator(_no_ticks())
    ax.set_yscale("log")
    ax.set_ylim(bottom=floor / 2)
    ax.set_title(f"plateau scan of {name}: |estimate − limit|", fontsize=8, loc="left")
    ax.tick_params(labelsize=7)
    ax.grid(True, which="major", alpha=0.3)


def _no_ticks() -> NullLocator:
    from matplotlib.ticker import NullLocator

    return NullLocator()


def _legend_handles() -> tuple[list[Any], list[str]]:
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=SIDE_COLORS["minus"], linewidth=6, alpha=0.3),
        Line2D([], [], color=SIDE_COLORS["plus"], linewidth=6, alpha=0.3),
        *(Line2D([], [], color=c, linewidth=1.3) for c in COMPONENT_COLORS),
        Line2D([], [], color="0.3", marker=".", linestyle="none", markersize=6),
        Line2D([], [], color="0.3", marker="x", linestyle="none", markersize=4),
        Line2D([], [], color="0.3", marker="D", linestyle="none", markersize=4.5),
        Line2D([], [], color="black", linestyle="--"),
        Line2D([], [], color="0.3", marker="o", linewidth=1.2, markersize=3),
        Line2D([], [], color="0.3", marker="s", linestyle="--", linewidth=0.9, markersize=2.5),
        Line2D([], [], color="0.3", linestyle=":", linewidth=1.2),
        Line2D([], [], color="0.3", linewidth=0.8),
    ]
    labels = [
        "minus side (window shaded)",
        "plus side (window shaded)",
        *(f"{a} component" for a in AXES),
        "nodes (window: large)",
        "finite differences of the window's data",
        f"limit at s0 ± {COVERAGE:g}δ",
        "s0",
        "scan: chosen window and degree",
        "scan: each gap's reference candidate",
        "scan: |δ| of the limit",
        "scan: the chosen gap",
    ]
    return handles, labels


def frame_figure(
    diagnosis: dict[str, Any],
    *,
    name: str | None = None,
    source: str | None = None,
    units: dict[str, str] | None = None,
) -> Any:
    """The figure of one frame of an extraction (``diagnosis``: what
    :func:`jumpcheck.extraction.diagnose` returns), a matplotlib Figure; ``units``: each quantity's
    unit (:func:`jumpcheck.units.table` of the document's), shown on the axes."""
    limits = _limits(diagnosis)
    handles, labels = _legend_handles()
    legend = LegendLayout.of(labels, NOTE_WIDTH, size=7.5)
    messages = diagnosis.get("messages") or []
    paragraphs = [f"extraction: {m}" for m in messages] or [
        "extraction: every limit settled (no diagnostics)"
    ]
    lines = wrap(paragraphs, NOTE_WIDTH, NOTE_SIZE)
    below = notes_height(legend, lines)
    body = HEADER + OVERVIEW + ROW * len(limits)
    fig = new_figure(body + below)
    top, bottom = split(fig, body, below)
    grid = top.add_gridspec(
        1 + len(limits), 2, height_ratios=[OVERVIEW] + [ROW] * len(limits), width_ratios=COLUMNS
    )
    _nodes_panel(top.add_subplot(grid[0, 0]), diagnosis, units)
    _choices(top.add_subplot(grid[0, 1]), diagnosis)
    fits = []
    for i, limit in enumerate(limits, 1):
        fit = top.add_subplot(grid[i, 0])
        _fit_panel(fit, diagnosis, limit, units)
        fits.append(fit)
        _scan_panel(top.add_subplot(grid[i, 1]), diagnosis, limit)
    if fits:
        fits[-1].set_xlabel(label_of("s", units), fontsize=8)
    title = f"{name or 'field document'}: frame {diagnosis['frame']} (t = {diagnosis['t']:.6g})"
    top.suptitle(title + (f"\n{source}" if source else ""), fontsize=11)
    if bottom is not None:
        notes_panel(bottom, below, handles, labels, lines, legend)
    return fig
