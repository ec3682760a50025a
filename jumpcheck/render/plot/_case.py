"""The figure of one case: its supplies along the samples, one panel per physical quantity
(force, torque, power, energy per length), and each check's scaled residual on a log axis
against its tolerance, so a failing balance shows at once.

On extracted data each supply carries a shaded band of ``±COVERAGE·δ`` (the band within
which a residual is inconclusive rather than failing); a declared supply is a black dashed
line, with its tolerance ``±(atol + rtol·scale)`` shaded grey around it. With a
:class:`~._context.Context`, a supply within ``ROUNDING`` of the size of its terms is drawn
as 0, and a panel where every value is is marked "zero to rounding" (rounding noise is not
autoscaled into apparent structure).

Bands and declared lines carry a ``gid`` (``band P_x``, ``declared E``, ``tolerance P_y``;
the ids of an SVG), by which they can be found.

A check passes at a sample when ``|r|/scale <= rtol + atol/scale``: the dashed line of the
residual panel is ``rtol``, the bound where ``scale`` is large against ``atol/rtol``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...bodies import get
from ...errors import JumpcheckError
from ...quantities import Boost
from ...report import AGENT_SUPPLIES, CaseReport, Status
from ...tolerances import COVERAGE
from ...tolerances import ROUNDING as TERMS_ROUNDING
from ...units import label as label_of
from ._context import Context

if TYPE_CHECKING:
    from matplotlib.axes import Axes
from ._figure import (
    AXES,
    COMPONENT_COLORS,
    LEGEND_SIZE,
    NOTE_WIDTH,
    STATUS_COLORS,
    LegendLayout,
    new_figure,
    notes_height,
    notes_panel,
    split,
    wrap,
)

#: the residual axis is logarithmic from this many decades below the smallest non-zero residual
#: (or rtol) drawn, and linear below it, down to 0: a residual of exactly 0 is drawn at 0
LINEAR_DECADES = 1
#: the tolerance lines of the residual panel, one style each (dashes and colour), in rtol order
_TOLERANCE_STYLES: tuple[tuple[str, Any], ...] = (
    ("black", "--"),
    ("tab:red", ":"),
    ("tab:purple", "-."),
    ("tab:olive", (0, (3, 1, 1, 1, 1, 1))),
)
#: markers of the scalar supplies of a panel (so that equal curves stay visible), staggered
_SCALAR_MARKERS = "osD^v<>p"
#: a supply within this fraction of the size of its terms is rounding noise: drawn as 0
ROUNDING = 1e-13
#: samples up to which every sample gets a marker; and up to which lines are dashed
MARKED = 50
DASHED = 200
#: heights in inches: the title, a supply panel, the residual panel
HEADER = 0.75
PANEL = 1.85
RESIDUALS = 3.0
#: the colours and dashes of the scalar supplies, in table order
_SCALAR_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
_SCALAR_LINES = ("-", "--", ":", "-.")
#: markers and dashes cycle over the checks, so that equal residuals stay distinguishable
_MARKERS = "os^vDxP*"
_LINES = ("-", "--", "-.", ":")
#: the colours of the checks (20 distinct ones)
_CHECK_COLORS = "tab20"


def _abscissa(case: CaseReport) -> tuple[np.ndarray, str]:
    n = case.n_samples
    if case.coordinate is not None:
        name, value = case.coordinate
        if np.shape(value) == (n,) and n > 1:
            return np.asarray(value, dtype=float), name
    return np.arange(n, dtype=float), "sample"


def panels(case: CaseReport) -> list[tuple[str, list[str]]]:
    """The supply panels of a case: (quantity, supply names) in the body's table order, one
    panel per quantity; the force a vector follows from (F_ext = −P) is not drawn again."""
    out: dict[str, list[str]] = {}
    for s in get(case.body).supplies:
        if s.kind == "vector" and s.boost == Boost.FOLLOWS:
            continue
        if s.name in case.supplies:
            out.setdefault(s.quantity, []).append(s.name)
    return list(out.items())


def _title(case: CaseReport, quantity: str, names: list[str]) -> str:
    table = {s.name: s for s in get(case.body).supplies}
    title = f"{quantity}: {', '.join(names)}"
    follows = [s.name for s in table.values() if s.kind == "vector" and s.boost == Boost.FOLLOWS]
    if any(table[n].kind == "vector" for n in names) and follows and "P" in names:
        title += f" ({follows[0]} = −P)"
    if case.agent and any(n in AGENT_SUPPLIES for n in names):
        title += f"; agent of {', '.join(n for n in names if n in AGENT_SUPPLIES)}: {case.agent}"
    return title


def _resolved(values: np.ndarray, scale: np.ndarray | None) -> tuple[np.ndarray, bool]:
    """Values with those below the rounding of their terms set to 0; whether any was."""
    if scale is None:
        return values, False
    noise = np.abs(values) <= ROUNDING * scale.reshape(-1, *([1] * (values.ndim - 1)))
    zeroed = noise & (values != 0)
    return np.where(noise, 0.0, values), bool(zeroed.any())


def _supply_panel(
    ax: Axes, case: CaseReport, x: np.ndarray, quantity: str, names: list[str], context: Context | None
) -> None:
    """Draw a panel's supplies, their bands, and the declared values with their tolerance.

    Every component of a vector gets its ±COVERAGE·δ band; of several scalars in a panel only
    the declared ones do (else the first), as overlapping bands of four powers hide each other.
    """
    n = case.n_samples
    marker = {"marker": "o", "markersize": 3} if n <= MARKED else {}
    width = 1.5 if n <= DASHED else 0.8
    declared = set(context.declared) if context else set()
    scalars = [m for m in names if (v := case.supplies[m].values) is not None and np.size(v) == n]
    banded = [m for m in scalars if m in declared] or scalars[:1]
    zeroed_any, any_value, all_zero, largest = False, False, True, 0.0
    extra: list[tuple[Any, str]] = []  # bands, declared lines and tolerances: listed after the supplies
    scalar = 0
    drawn: dict[str, np.ndarray] = {}  # the scalars drawn so far, to name those another one hides
    hidden: dict[str, str] = {}  # name -> " (= A, W)": the legend says which curves coincide
    for name in names:
        s = case.supplies[name]
        if s.values is None:
            continue
        values = np.array(s.values, dtype=float).reshape(n, -1)
        c = values.shape[1]
        scale = context.scales.get(name) if context else None
        largest = max(largest, float(np.nanmax(np.abs(values), initial=0.0)))
        values, zeroed = _resolved(values, scale)
        zeroed_any = zeroed_any or zeroed
        if s.defined is not None:
            values[~np.asarray(s.defined).reshape(n)] = np.nan
        finite = values[np.isfinite(values)]
        any_value = any_value or bool(finite.size)
        all_zero = all_zero and not bool(np.any(finite != 0))
        if c == 1:
            colors, dashes, style = _scalar_style(scalar, n)
            scalar += 1
        else:
            colors, dashes, style = list(COMPONENT_COLORS), "-", dict(marker)
        same = [other for other, v in drawn.items() if c == 1 and _coincide(v, values[:, 0])]
        if c == 1:
            drawn[name] = values[:, 0].copy()
        if same:
            hidden[name] = f" (= {', '.join(same)})"
        for j in range(c):
            label = f"{name}_{AXES[j]}" if c == 3 else name
            ax.plot(x, values[:, j], dashes, color=colors[j], label=label, linewidth=width, zorder=4, **style)
        if s.uncertainty_values is not None and (c > 1 or name in banded):
            extra += _bands(ax, x, values, s.uncertainty_values, name, colors)
        if context is not None and name in context.declared:
            extra.extend(_declared(ax, case, x, name, c, context))
    _panel_axes(ax, case, quantity, names)
    _panel_note(ax, any_value, all_zero and zeroed_any, largest)
    handles, labels = ax.get_legend_handles_labels()
    labels = [text + hidden.get(text, "") for text in labels]
    handles += [h for h, _ in extra]
    labels += [text for _, text in extra]
    if handles:
        ax.legend(
            handles,
            labels,
            fontsize=LEGEND_SIZE - 1,
            loc="upper left",
            bbox_to_anchor=(1.005, 1.0),
            borderaxespad=0.0,
            frameon=False,
        )


def _scalar_style(scalar: int, n: int) -> tuple[list[str], str, dict[str, Any]]:
    """The colour, dashes and markers of the ``scalar``-th scalar of a panel: each scalar its
    own marker, on samples staggered between the scalars, so that where curves coincide
    (W = D = A when the agent rests) every one of them still shows."""
    colors = [_SCALAR_COLORS[scalar % len(_SCALAR_COLORS)]]
    dashes = _SCALAR_LINES[scalar % len(_SCALAR_LINES)] if n <= DASHED else "-"
    every = max(1, n // 12)
    style = {
        "marker": _SCALAR_MARKERS[scalar % len(_SCALAR_MARKERS)],
        "markersize": 4.5,
        "markevery": (min(scalar * max(1, every // 4), n - 1), every),
        "markerfacecolor": "none",
        "markeredgewidth": 1.1,
    }
    return colors, dashes, style


def _bands(
    ax: Axes, x: np.ndarray, values: np.ndarray, uncertainty: np.ndarray, name: str, colors: list[str]
) -> list[tuple[Any, str]]:
    """The ±COVERAGE·δ band of each component of a supply; the first one for the legend."""
    n, c = values.shape
    delta = COVERAGE * np.abs(np.asarray(uncertainty, dtype=float).reshape(n, -1))
    extra = []
    for j in range(c):
        band = ax.fill_between(
            x,
            values[:, j] - delta[:, j],
            values[:, j] + delta[:, j],
            color=colors[j],
            alpha=0.18,
            linewidth=0,
            zorder=1,
            label="_",
            gid=f"band {name}" + (f"_{AXES[j]}" if c == 3 else ""),
        )
        if j == 0:
            extra.append((band, f"±{COVERAGE:g}δ" + (f" of {name}" if c == 1 else "")))
    return extra


def _panel_axes(ax: Axes, case: CaseReport, quantity: str, names: list[str]) -> None:
    """A supply panel's title, unit, zero line and grid."""
    ax.set_title(_title(case, quantity, names), fontsize=10, loc="left")
    unit = {(case.units or {}).get(m) for m in names} - {None, "1"}
    if len(unit) == 1:
        ax.set_ylabel(f"{quantity} ({unit.pop()})", fontsize=8)
    elif unit:  # a panel's supplies in units of their own (a document naming them one by one)
        ax.set_ylabel(", ".join(label_of(m, case.units) for m in names), fontsize=7)
    ax.axhline(0.0, color="0.7", linewidth=0.8, zorder=0)
    ax.grid(True, alpha=0.3)


def _panel_note(ax: Axes, any_value: bool, rounded: bool, largest: float) -> None:
    """A note on a panel with no value at any sample, or whose values are all zero to rounding."""
    if not any_value:
        ax.text(
            0.5,
            0.5,
            "not defined at any sample (the discontinuity does not move through the material)",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=8,
            color="0.3",
        )
    elif rounded:
        ax.text(
            0.5,
            0.62,
            f"zero to rounding (|value| ≤ {ROUNDING:g} × the size of its terms; largest {largest:.2g})",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=8,
            color="0.25",
            bbox={"facecolor": "white", "edgecolor": "0.8", "alpha": 0.9},
            zorder=5,
        )


def _coincide(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two curves lie on each other as drawn: within 1e-3 of the larger's largest value at
    every sample (and undefined at the same samples)."""
    if not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    both = ~np.isnan(a)
    size = max(float(np.abs(a[both]).max(initial=0.0)), float(np.abs(b[both]).max(initial=0.0)))
    return bool(np.all(np.abs(a[both] - b[both]) <= 1e-3 * size))


def _declared(
    ax: Axes, case: CaseReport, x: np.ndarray, name: str, c: int, context: Context
) -> list[tuple[Any, str]]:
    """The declared value of a supply (a dashed line) and its tolerance band around it (edged,
    so that the bands of a vector's components stay apart); their legend entries."""
    n = case.n_samples
    target = np.broadcast_to(context.declared[name].reshape(-1, c), (n, c))
    info = {s.name: s for s in get(case.body).supplies}[name]
    verdict = next((v for v in case.checks if v.id == info.check), None)
    bound = None
    if verdict is not None and verdict.status != Status.NA and name in context.scales:
        # the check's bound on |value - declared| (engine._compare): the supply's physical scale,
        # never below the rounding of its terms; else its terms plus |declared| (docs/reference/spec.md §5)
        if name in context.physical:
            size = context.physical[name]
            if verdict.rtol > 0:
                size = size + (TERMS_ROUNDING / verdict.rtol) * context.scales[name]
        else:
            size = context.scales[name] + np.linalg.norm(target, axis=1)
        bound = verdict.atol + verdict.rtol * size
    out: list[tuple[Any, str]] = []
    for j in range(c):
        suffix = f"_{AXES[j]}" if c == 3 else ""
        (line,) = ax.plot(
            x,
            target[:, j],
            color="black",
            linestyle=(0, (5, 3)),
            linewidth=1.0,
            zorder=5,
            label="_",
            gid=f"declared {name}{suffix}",
        )
        if j == 0:
            out.append((line, f"declared {name}"))
        if bound is None:
            continue
        band = ax.fill_between(
            x,
            target[:, j] - bound,
            target[:, j] + bound,
            facecolor="0.5",
            alpha=0.12,
            edgecolor="none",
            zorder=2,
            label="_",
            gid=f"tolerance {name}{suffix}",
        )
        for edge in (target[:, j] - bound, target[:, j] + bound):
            ax.plot(x, edge, color="0.45", linewidth=0.6, zorder=2, label="_")
        if j == 0:
            out.append((band, f"tolerance of {name}"))
    return out


def _residuals(ax: Axes, case: CaseReport, x: np.ndarray) -> tuple[list[Any], list[str]]:
    """Each applicable check's scaled residual and its rtol line; the legend's (handles, labels)."""
    n = case.n_samples
    small = n <= MARKED
    lowest = np.inf
    colors = _colors(len(case.checks))
    tolerances = _tolerance_labels(case)
    for i, c in enumerate(case.checks):
        if c.values is None:
            continue
        values = np.broadcast_to(np.asarray(c.values, dtype=float), x.shape)
        positive = values[values > 0]
        lowest = min(lowest, float(positive.min(initial=np.inf)))
        # earlier checks get larger markers, drawn below: equal residuals show as rings
        size = max(3.0, 7.0 - 0.5 * i)
        style: dict[str, Any] = {"marker": _MARKERS[i % len(_MARKERS)], "markersize": size} if small else {}
        dashes = _LINES[i % len(_LINES)] if n <= DASHED else "-"
        ax.plot(
            x,
            values,
            dashes,
            color=colors[i],
            label=f"{c.id} ({c.status})",
            linewidth=1.4 if n <= DASHED else 0.7,
            zorder=2 + i / 100,
            **style,
        )
        if c.status in (Status.FAIL, Status.INCONCLUSIVE) and c.worst_sample is not None:
            ax.plot(
                x[c.worst_sample],
                values[c.worst_sample],
                "o",
                markersize=9,
                markerfacecolor="none",
                markeredgecolor=STATUS_COLORS[c.status],
                markeredgewidth=2,
                label="_",
                zorder=3,
            )
    for k, (rtol, text) in enumerate(tolerances.items()):
        color, dashes = _TOLERANCE_STYLES[k % len(_TOLERANCE_STYLES)]
        # above the residuals' curves, which may run along them
        ax.axhline(
            rtol, color=color, linestyle=dashes, linewidth=1.3, label=text, gid=f"rtol {rtol:g}", zorder=4
        )
    # logarithmic down to a decade below the smallest non-zero residual or rtol, linear below: 0 is 0
    smallest = min(lowest, *(r for r in tolerances if r > 0), 1.0)
    linear = 10.0 ** (np.floor(np.log10(smallest)) - LINEAR_DECADES)
    ax.set_yscale("symlog", linthresh=linear, linscale=0.4)
    ax.set_ylim(bottom=0.0)
    ax.axhspan(0.0, linear, color="0.93", zorder=0, linewidth=0, gid="linear range")
    ax.set_ylabel(f"|r| / scale  (linear below {linear:.0e}: 0 is 0)", fontsize=9)
    ax.set_title(
        "scaled residuals; tolerance lines: rtol (a sample passes when |r|/scale ≤ rtol + atol/scale)",
        fontsize=10,
        loc="left",
    )
    ax.grid(True, which="major", alpha=0.3)
    return ax.get_legend_handles_labels()


def _tolerance_labels(case: CaseReport) -> dict[float, str]:
    """rtol -> the label of its line (naming its checks when the checks have several)."""
    tolerances: dict[float, list[str]] = {}
    for c in case.checks:
        if c.values is not None:
            tolerances.setdefault(c.rtol, []).append(c.id)
    return {
        rtol: f"rtol = {rtol:g}" + ("" if len(tolerances) == 1 else " (" + ", ".join(ids) + ")")
        for rtol, ids in sorted(tolerances.items())
    }


def _colors(k: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps[_CHECK_COLORS]
    # the dark shade of each of tab20's pairs first, then the light ones
    order = [*range(0, 20, 2), *range(1, 20, 2)]
    return [cmap(order[i % 20]) for i in range(k)]


def _invariance_notes(case: CaseReport) -> list[str]:
    out = []
    for kind, v in case.invariance.items():
        if v.passed:
            out.append(f"{kind}: invariant")
        else:
            out.append(f"{kind}: NOT invariant" + (f" ({v.reason})" if v.reason else ""))
    return ["; ".join(out)] if out else []


def _extraction_notes(case: CaseReport) -> list[str]:
    messages = ((case.extraction or {}).get("diagnostics") or {}).get("messages") or []
    return [f"extraction: {m}" for m in messages]


def figure(case: CaseReport, context: Context | None = None) -> Any:
    """The figure of a case checked with per-sample values (a matplotlib Figure).

    ``context`` (:func:`jumpcheck.render.plot.context`) brings the declared supplies' values
    and the size of each supply's terms: without it, no declared line or tolerance band is
    drawn and no value is taken for rounding noise.
    """
    if case.n_samples and all(c.values is None for c in case.checks if c.status != Status.NA):
        if any(c.status != Status.NA for c in case.checks):
            raise JumpcheckError("the case was checked without per-sample values")
    groups = panels(case)
    x, label = _abscissa(case)
    # the residuals' legend and the notes: measured first, so that their row has the room they need
    labels = [f"{c.id} ({c.status})" for c in case.checks if c.values is not None]
    labels += list(_tolerance_labels(case).values())
    legend = LegendLayout.of(labels, NOTE_WIDTH)
    not_drawn = [
        f"{c.id} {c.status}" + (f" ({c.reason})" if c.reason else "") for c in case.checks if c.values is None
    ]
    paragraphs = ["not drawn: " + "; ".join(not_drawn)] if not_drawn else []
    above = [
        c.id
        for c in case.checks
        if c.values is not None
        and c.status == Status.PASS
        and c.max_scaled_residual is not None
        and c.max_scaled_residual > c.rtol
    ]
    if above:
        paragraphs.append(
            f"{', '.join(above)} pass{'es' * (len(above) == 1)} above the rtol line: where the scale is "
            "small, the absolute tolerance atol decides"
        )
    paragraphs += _invariance_notes(case) + _extraction_notes(case)
    lines = wrap(paragraphs, NOTE_WIDTH)
    below = notes_height(legend, lines)
    body = HEADER + PANEL * len(groups) + RESIDUALS
    fig = new_figure(body + below)
    top, bottom = split(fig, body, below)
    axes = top.subplots(
        len(groups) + 1, 1, sharex=True, height_ratios=[PANEL] * len(groups) + [RESIDUALS], squeeze=False
    )[:, 0]
    for ax, (quantity, names) in zip(axes, groups, strict=False):
        _supply_panel(ax, case, x, quantity, names, context)
    handles, legend_labels = _residuals(axes[-1], case, x)
    axes[-1].set_xlabel(label_of(label, case.units))
    if bottom is not None:
        notes_panel(bottom, below, handles, legend_labels, lines, legend)
    else:
        axes[-1].legend(fontsize=LEGEND_SIZE)
    top.suptitle(f"{case.name} ({case.body}): {case.status.upper()}\n{case.source}", fontsize=11)
    return fig
