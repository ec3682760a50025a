"""One frame of an extraction, in full: what a plot of the fits needs.

:func:`diagnose` runs the extraction (the adaptive choice is made per block
of frames, so a frame cannot be extracted alone) and returns, for the frame
asked for, the nodes and fields, and per side and limit the chosen window,
the fitted curve, the limit with its δ in parts, and the plateau scan: the
estimate against the gap, for the chosen window and degree and for each
gap's reference candidate, with their errors.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from . import _adapt
from ._extract import Settings, run
from ._fit import evaluate, polynomials

#: points of a fitted curve, from s0 to the window's far end
CURVE_POINTS = 64


def diagnose(doc: Document, settings: Settings | None = None, frame: Any = 0) -> dict[str, Any]:
    """Everything about frame ``frame`` (an index into the record) of the extraction of ``doc``.

    Returns plain values (lists, floats, strings)::

        {"frame": k, "t": …, "s0": …, "s0_dot": …, "s0_dot_uncertainty": …,
         "nodes": {"s": [...], "X": [...], "X_t": [...] (if given), "s_sigma": [...], "sigma": [...]},
         "messages": [...],
         "sides": {"plus": {"X_s": {"order", "gap", "window", "degree", "nodes": [node indices],
                                    "window_s": [...], "data": [...], "curve_s": [...], "curve": [...],
                                    "value": [...], "delta": [...], "noise", "truncation", "plateau",
                                    "time", "track",
                                    "scan": {"gap": [...], "chosen": [...], "chosen_criterion": [...],
                                             "reference": [...], "reference_window": [...],
                                             "reference_degree": [...], "reference_error": [...]}},
                           ...}, "minus": {...}},
         "unfitted": {"minus": "a reservoir"}}

    ``data`` are the node values the limit was fitted to (positions for X and
    X_s, velocities for X_t, tensions for sigma); ``curve`` is the fit's
    s-derivative of the limit's order along ``curve_s`` (from s0 to the far
    end of the window); ``order`` is that derivative's order (0: the data's own quantity).
    ``messages`` are the extraction's diagnostics (plain sentences: where the limits have
    not settled, and the setting that would help). In ``scan``, ``chosen`` is the estimate with the
    chosen window and degree at each gap of the ladder, ``reference`` that of
    the gap's reference candidate (NaN where none fits). ``unfitted`` names each side without
    limits: a reservoir, or void (no material beyond a free or driven end).
    """
    result, state = run(doc, settings)
    frames = result.frames
    m = doc.fields.t.shape[0]
    if not isinstance(frame, (int, np.integer)) or isinstance(frame, bool):
        raise JumpcheckError(f"expected a frame index, got {frame!r}", field="frame")
    index = int(frame) + (m if frame < 0 else 0)
    if not 0 <= index < m:
        raise JumpcheckError(f"frame {int(frame)} is outside the record (frames 0 to {m - 1})", field="frame")
    where = np.flatnonzero(frames == index)
    if not where.size:
        skipped = result.info["frames"].get("skipped_because", {})
        why = "; ".join(f"{n} frames: {k}" for k, n in skipped.items()) or "it was not selected"
        raise JumpcheckError(
            f"frame {index} was not extracted ({why}); "
            f"extracted frames run {int(frames[0])} to {int(frames[-1])}",
            field="frame",
        )
    k = int(where[0])
    f = doc.fields
    tree = result.tree
    nodes: dict[str, Any] = {"s": f.s.tolist(), "X": f.X[index].tolist()}
    if f.X_t is not None:
        nodes["X_t"] = f.X_t[index].tolist()
    for name in state.recipe.scalars:  # a tension; an optional one when given
        values = getattr(f, name)
        if values is not None:
            at = getattr(f, f"s_{name}")
            nodes[f"s_{name}"] = (at if at is not None else f.s).tolist()
            nodes[name] = values[index].tolist()
    out: dict[str, Any] = {
        "frame": index,
        "t": float(f.t[index]),
        "s0": float(tree["jump"]["s0"][k]),
        "s0_dot": float(tree["jump"]["s0_dot"][k]),
        "s0_dot_uncertainty": float(tree["jump"]["uncertainty"]["s0_dot"][k]),
        "nodes": nodes,
        "sides": {},
        # where the limits have not settled, and what would help (the extraction's diagnostics)
        "messages": list(result.info.get("diagnostics", {}).get("messages", [])),
    }
    for side, named in state.limits.items():
        out["sides"][side] = {name: _limit(doc, state, side, lim, k, index) for name, lim in named.items()}
    # a side without limits: a reservoir, or void (no material beyond a free or driven end)
    out["unfitted"] = {side: _unfitted(tree[side]) for side in ("minus", "plus") if side not in state.limits}
    return out


def _unfitted(side: dict[str, Any]) -> str:
    if side.get("void"):
        return f"void (a {'driven' if side.get('driven') else 'free'} end: no material)"
    return "a reservoir"


def _limit(doc: Document, state: Any, side: str, lim: dict[str, Any], k: int, index: int) -> dict[str, Any]:
    ladder = state.ladder
    fits = lim["fits"]
    src = fits.src
    ks = lim["order"]
    sign = 1.0 if side == "plus" else -1.0
    g_i, w_i, p_i = int(lim["gap"][k]), int(lim["window"][k]), int(lim["degree"][k])
    gap, width, degree = ladder.gaps[g_i], ladder.windows[w_i], ladder.degrees[p_i]
    # the candidates' row of this frame (before frames without any fit were dropped)
    row = int(np.flatnonzero(fits.frames == index)[0])
    s0 = float(fits.s0[row])
    lo, hi = fits.lo[row : row + 1], fits.hi[row : row + 1]
    idx, _ = _adapt.windows(src.coords, lo, hi, side, gap, width)
    r = sign * (src.coords[idx] - s0)
    data = src.values[index, idx[0] - src.node0]
    poly = polynomials(r, data[None], degree)
    far = float(np.abs(r).max())
    grid = np.linspace(0.0, far, CURVE_POINTS)[None, :]
    curve, _ = evaluate(poly, ks, grid, degree)
    entry: dict[str, Any] = {
        "order": int(ks),
        "gap": gap,
        "window": width,
        "degree": degree,
        "nodes": idx[0].tolist(),
        "window_s": src.coords[idx[0]].tolist(),
        "data": data.tolist(),
        "curve_s": (s0 + sign * grid[0]).tolist(),
        "curve": (sign**ks * curve[0]).tolist(),
        "value": np.atleast_1d(lim["value"][k]).tolist(),
        "delta": np.atleast_1d(lim["delta"][k]).tolist(),
    }
    for part in ("noise", "truncation", "plateau", "time", "track"):
        entry[part] = float(np.linalg.norm(lim[part][k]))
    entry["scan"] = _scan(doc, state, side, lim, row, (g_i, w_i, p_i))
    return entry


def _scan(
    doc: Document, state: Any, side: str, lim: dict[str, Any], row: int, chosen: tuple[int, int, int]
) -> dict[str, list[Any]]:
    """The plateau scan of one frame: its block scanned again, with the tables of the choice."""
    ladder = state.ladder
    fits = lim["fits"]
    block_id = lim["block_of_candidates"]
    here = block_id == block_id[row]
    frames = fits.frames[here]
    position = int(np.flatnonzero(np.flatnonzero(here) == row)[0])
    src = fits.src
    result = _adapt.scan(
        src.coords,
        src.values,
        frames,
        fits.s0[here],
        fits.lo[here],
        fits.hi[here],
        side,
        [lim["order"]],
        ladder,
        state.stops[side][frames],
        node0=src.node0,
    )[lim["order"]]
    c = src.values.shape[2]
    choice = _adapt.choose(
        result, ladder, np.zeros(frames.size, dtype=int), {"limit": slice(0, c)}, tables=True
    )
    table = choice["limit"].table
    assert table is not None, "choose(tables=True) gives the tables"
    _, w_i, p_i = chosen
    G = len(ladder.gaps)
    rw, rd = table["reference_window"][:, 0], table["reference_degree"][:, 0]
    value = result.value[:, :, : len(ladder.degrees)]

    def norm_or_nan(v: np.ndarray) -> list[float]:
        return v.tolist() if np.isfinite(v).all() else [float("nan")] * c

    return {
        "gap": list(ladder.gaps),
        "chosen": [norm_or_nan(value[g, w_i, p_i, position]) for g in range(G)],
        "chosen_criterion": [float(table["criterion"][g, w_i, p_i, 0]) for g in range(G)],
        "reference": [norm_or_nan(value[g, rw[g], rd[g], position]) for g in range(G)],
        "reference_window": [int(ladder.windows[rw[g]]) for g in range(G)],
        "reference_degree": [int(ladder.degrees[rd[g]]) for g in range(G)],
        "reference_error": [float(table["own"][g, rw[g], rd[g], 0]) for g in range(G)],
    }
