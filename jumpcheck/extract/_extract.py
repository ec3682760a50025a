"""Field document -> jump-state tree with per-field uncertainties.

For each frame and each side of ``s0``, a least-squares polynomial in
``s - s0`` of degree ``p`` over ``window`` nodes, leaving out ``gap`` nodes next
to the discontinuity, gives the limit of the value and of its s-derivatives
at ``s0``. By default the three are chosen from the data, per side, per limit
and per block of frames (:mod:`._adapt`): a ladder of candidates is fitted
in every frame at once and the one of smallest estimated error kept, the
error made of noise (residual scatter or frame-to-frame jitter), truncation
(the change to the next degree) and plateau (the change with the gap). Given
``degree``, ``window`` or ``gap`` fix them.

Time derivatives are material (at fixed s): each node's history is fitted by
a polynomial of ``time_degree`` over ``time_window`` frames, and the
resulting node field is fitted in s the same way; since a node's time window
must not see the discontinuity cross it, those fits also leave out the nodes
the discontinuity sweeps during the time window. Their truncation (the limit
from node fields of ``time_degree + 1`` minus the limit from ``time_degree``)
adds to δ, as does the uncertainty of ``s0`` times the next s-derivative. A
vector limit's error has a direction (a wake ripples across the body): the
correlation of its components is estimated from samples of each part's
direction (:func:`._adapt.correlation`) and written beside δ
(``uncertainty.correlation``), for :mod:`jumpcheck.uncertainty` to propagate.
``s0_dot`` comes from fits of the track over as many frames as it supports
(:mod:`._speed`).
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from . import _adapt
from ._bulk import bulk_balance, bulk_momentum
from ._fit import polynomials, time_derivative, time_derivative_shifted
from ._recipes import Recipe, recipe_for
from ._speed import rate
from ._track import CHORD, second_corners, track

SIDES = ("plus", "minus")

#: frames per chunk of the scan: memory is bounded by a chunk, whatever the record's length
CHUNK_FRAMES = 128


@dataclass(frozen=True)
class Settings:
    """How limits are fitted. ``None`` for degree, window or gap: chosen from the data
    (adaptive); ``None`` for the time fits: the body's default (see :data:`DEFAULTS`)."""

    #: polynomial degree in s
    degree: int | None = None
    #: nodes in each one-sided window
    window: int | None = None
    #: nodes left out next to the discontinuity
    gap: int | None = None
    #: which frames to extract (a slice of frame indices; default all)
    frames: slice | None = None
    #: polynomial degree in t (for material time derivatives)
    time_degree: int | None = None
    #: frames in each time window (odd)
    time_window: int | None = None
    #: frames per block of the adaptive choice (one choice per side, limit and block)
    block: int | None = None

    @property
    def adaptive(self) -> bool:
        """Whether any of degree, window and gap is left to the data."""
        return None in (self.degree, self.window, self.gap)

    @classmethod
    def of(cls, value: Any) -> Settings:
        """Settings from Settings, None (the defaults) or a dict of them, whose ``frames`` may be
        ``"START:STOP[:STEP]"`` text; an unknown key is a JumpcheckError naming it."""
        if value is None:
            return cls()
        if isinstance(value, Settings):
            return value
        if not isinstance(value, Mapping):
            raise JumpcheckError(
                f"expected Settings or a dict of them, got {type(value).__name__}", field="settings"
            )
        known = (*_NUMBERS, "block", "frames")
        for key in value:
            if key not in known:
                from ..quantities import suggest

                raise JumpcheckError(f"unknown setting{suggest(str(key), known)}", field=str(key))
        frames = value.get("frames")
        if isinstance(frames, str):
            frames = parse_frames(frames)
        elif frames is not None and not isinstance(frames, slice):
            raise JumpcheckError(
                f"expected START:STOP[:STEP] text or a slice, got {frames!r}", field="frames"
            )
        return cls(**{**value, "frames": frames})

    def resolve(self, body: Any) -> Settings:
        """Concrete settings for ``body`` (a body's name, a body or a Recipe); bad values raise
        JumpcheckError naming the setting."""
        recipe = recipe_for(body)
        base = DEFAULTS[recipe.family]
        out = replace(
            self,
            **{k: getattr(base, k) for k in _FIXED if getattr(self, k) is None},
            frames=self.frames if self.frames is not None else slice(None),
        )
        for name in (*_NUMBERS, "block"):
            value = getattr(out, name)
            if value is None and name in _ADAPTIVE:
                continue
            if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)) or value < 0:
                raise JumpcheckError(f"must be a non-negative integer, got {_plain(value)}", field=name)
            out = replace(out, **{name: int(value)})
        need_s = max(ks for _, ks in recipe.limits.values())
        need_t = max(kt for kt, _ in recipe.limits.values())
        if out.degree is not None and out.degree < need_s:
            raise JumpcheckError(
                f"must be at least {need_s}: {recipe.label} needs s-derivatives of order {need_s}",
                field="degree",
            )
        if out.window is not None:
            degree = out.degree if out.degree is not None else min(degrees(recipe))
            if out.window < degree + 2:
                lowest = "" if out.degree is not None else " (the lowest candidate degree)"
                raise JumpcheckError(
                    f"must be at least degree + 2 = {degree + 2} nodes{lowest}", field="window"
                )
        if out.time_degree < max(need_t, 1):
            raise JumpcheckError(
                f"must be at least {max(need_t, 1)} (time derivatives of order {max(need_t, 1)})",
                field="time_degree",
            )
        if out.time_window % 2 == 0 or out.time_window < out.time_degree + 2:
            raise JumpcheckError(
                f"must be odd and at least time_degree + 2 = {out.time_degree + 2} frames",
                field="time_window",
            )
        if out.block < 4:
            raise JumpcheckError(f"must be at least 4 frames, got {out.block}", field="block")
        return out

    def ladder(self, body: Any) -> _adapt.Ladder:
        """The candidates of the adaptive choice (one when degree, window and gap are all given)."""
        fixed = {k: getattr(self, k) for k in _ADAPTIVE}
        return _adapt.Ladder(
            gaps=(fixed["gap"],) if fixed["gap"] is not None else _adapt.GAPS,
            windows=(fixed["window"],) if fixed["window"] is not None else _adapt.WINDOWS,
            degrees=(fixed["degree"],) if fixed["degree"] is not None else degrees(recipe_for(body)),
            # a window the user fixes may leave the next degree's fit no residual
            spare=2 if fixed["window"] is not None else 3,
        )

    def describe(self) -> dict[str, Any]:
        """The settings as plain values, for the extraction record (``"adaptive"`` where chosen)."""
        frames = self.frames if self.frames is not None else slice(None)
        step = [frames.step] if frames.step not in (None, 1) else []
        parts = [frames.start, frames.stop, *step]
        text = ":".join("" if p is None else str(p) for p in parts)
        out: dict[str, Any] = {
            k: "adaptive" if getattr(self, k) is None else getattr(self, k) for k in _NUMBERS
        }
        out["frames"] = "all" if text == ":" else text
        if self.adaptive:
            out["block"] = self.block
        return out


_ADAPTIVE = ("degree", "window", "gap")
_FIXED = ("time_degree", "time_window", "block")
_NUMBERS = ("degree", "window", "gap", "time_degree", "time_window")

#: per body: what the time fits use unless told otherwise (degree, window and gap are adaptive);
#: a model's body follows the built-in body of its kink order (its recipe's family)
DEFAULTS: dict[str, Settings] = {
    "string": Settings(time_degree=4, time_window=15, block=_adapt.BLOCK),
    "elastica": Settings(time_degree=4, time_window=15, block=_adapt.BLOCK),
}

#: per body: the candidate degrees of the adaptive choice (the elastica needs X_sss)
LADDERS: dict[str, tuple[int, ...]] = {"string": (1, 2, 3, 4), "elastica": (3, 4, 5)}

#: the fixed settings that locate a discontinuity when the document has no track
_TRACK_PROBE = {"string": (2, 16, 3), "elastica": (4, 14, 2)}


def degrees(recipe: Recipe) -> tuple[int, ...]:
    """The candidate degrees of a recipe: its family's, from the lowest its s-derivatives allow."""
    need = max(ks for _, ks in recipe.limits.values())
    return tuple(d for d in LADDERS[recipe.family] if d >= need) or (need, need + 1, need + 2)


def _plain(value: Any) -> str:
    """A value as a user wrote it: numbers without their numpy type, text quoted."""
    if isinstance(value, (np.generic, np.ndarray)):
        value = value.tolist()
    return repr(value) if isinstance(value, str) else str(value)


def parse_frames(text: str) -> slice:
    """``"44:302"``, ``"::2"``, ``"10:"``, ``"7"`` (one frame) or ``"all"`` as a slice of frames."""
    if text.strip() == "all":
        return slice(None)
    parts = text.strip().split(":")
    if len(parts) > 3 or not text.strip():
        raise JumpcheckError(f"expected START:STOP[:STEP], got {text!r}", field="frames")
    try:
        values = [int(p) if p.strip() else None for p in parts]
    except ValueError:
        raise JumpcheckError(f"expected integers START:STOP[:STEP], got {text!r}", field="frames") from None
    if len(values) == 1:
        if values[0] is None:
            raise JumpcheckError(f"expected START:STOP[:STEP], got {text!r}", field="frames")
        stop = values[0] + 1 or None
        return slice(values[0], stop)
    if len(values) == 3 and values[2] is not None and values[2] <= 0:
        raise JumpcheckError("the step must be positive", field="frames")
    return slice(*values)


def promised_order(body: Any, settings: Settings | None = None, *, velocities: bool = True) -> int:
    """The order of convergence of the extracted limits (and so of P and E) under refinement.

    A limit with ``ks`` s-derivatives from a fit of degree p errs by
    O(h^(p+1-ks)); a material time derivative of order kt from a fit of degree
    q by O(dt^(q+1-kt)). With ``velocities`` given (``fields.X_t``), one time
    derivative comes from the data instead. With an adaptive degree, the
    order is the one the highest candidate degree reaches, which smooth data
    choose once the grid is fine.
    """
    recipe = recipe_for(body)
    cfg = (settings or Settings()).resolve(recipe)
    degree = cfg.degree if cfg.degree is not None else max(degrees(recipe))
    orders = [cfg.time_degree]
    for kt, ks in recipe.limits.values():
        fitted = kt - 1 if (kt and velocities) else kt
        orders.append(degree + 1 - ks)
        if fitted:
            orders.append(cfg.time_degree + 1 - fitted)
    return min(orders)


@dataclass(frozen=True)
class Extraction:
    """The jump-state tree (SPEC §6.1, with uncertainty blocks) and how it was obtained."""

    tree: dict[str, Any]
    info: dict[str, Any]
    #: indices of the frames that became samples
    frames: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class _Source:
    """A node field to fit in s: values (m, n', c) at ``coords``, optionally time-derived."""

    values: np.ndarray
    coords: np.ndarray
    #: the same field from a time fit one degree higher (time-truncation estimate)
    alt: np.ndarray | None = None
    #: a further limit's time-derived field (:func:`second_limits`), fitted in every frame
    #: (:func:`._fit.time_derivative_shifted`), and the interval of s that its own time windows
    #: sweep, (lo, hi) per frame (set where the track is known)
    shifted: bool = False
    span: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def swept(self) -> bool:
        return self.alt is not None


def second_limits(doc, recipe: Recipe, cfg: Settings) -> dict[str, tuple[int, int]]:
    """The recipe's further limits (acceleration_compatibility's) that the settings allow: every
    one, or none when a fixed degree is below one's s-derivative or the time fits' degree below
    one's time derivative."""
    velocities = doc.fields.X_t is not None
    for kt, ks in recipe.second.values():
        fitted = kt - 1 if (kt and velocities) else kt
        if (cfg.degree is not None and cfg.degree < ks) or cfg.time_degree < fitted:
            return {}
    return dict(recipe.second)


def _sources(
    doc, recipe: Recipe, cfg: Settings, second: bool = True
) -> tuple[dict, dict[str, tuple[tuple, int]]]:
    """Node fields to fit, and for each limit (source key, s-derivative order); ``second``: the
    further limits as well (:func:`second_limits`)."""
    f = doc.fields
    half = cfg.time_window // 2
    sources: dict[tuple, _Source] = {("X", 0): _Source(f.X, f.s)}
    plan: dict[str, tuple[tuple, int]] = {}
    further = second_limits(doc, recipe, cfg) if second else {}
    for name, (kt, ks) in {**recipe.limits, **further}.items():
        base, order = ("X_t", kt - 1) if (kt and f.X_t is not None) else ("X", kt)
        key = (base, order)
        if key not in sources:
            values = getattr(f, base)
            if order == 0:
                sources[key] = _Source(values, f.s)
            elif name in recipe.limits:
                sources[key] = _Source(
                    time_derivative(f.t, values, half, cfg.time_degree, order),
                    f.s,
                    time_derivative(f.t, values, half, cfg.time_degree + 1, order),
                )
            else:  # a further limit decides no frame: its time fits reach the record's ends
                sources[key] = _Source(
                    time_derivative_shifted(f.t, values, half, cfg.time_degree, order),
                    f.s,
                    time_derivative_shifted(f.t, values, half, cfg.time_degree + 1, order),
                    shifted=True,
                )
        plan[name] = (key, ks)
    # scalar side fields (a tension) at their own points; an optional one only when given
    for name in recipe.scalars:
        values = getattr(f, name)
        if values is None:
            continue
        at = getattr(f, f"s_{name}")
        sources[(name, 0)] = _Source(values[:, :, None], at if at is not None else f.s)
        plan[name] = ((name, 0), 0)
    return sources, plan


def _swept(s0, cfg: Settings, shifted: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The interval of s that the discontinuity covers during each frame's time window (with
    ``shifted``, also at the record's ends, over the windows shifted inwards there)."""
    m = s0.shape[0]
    half = cfg.time_window // 2
    lo = np.full(m, np.nan)
    hi = np.full(m, np.nan)
    if m >= cfg.time_window:
        sw = np.lib.stride_tricks.sliding_window_view(s0, cfg.time_window)
        lo[half : m - half] = sw.min(axis=1)
        hi[half : m - half] = sw.max(axis=1)
        if shifted:
            lo[:half], hi[:half] = sw[0].min(), sw[0].max()
            lo[m - half :], hi[m - half :] = sw[-1].min(), sw[-1].max()
    return lo, hi


def _frames_text(frames: slice, m: int) -> str:
    parts = [frames.start, frames.stop] + ([frames.step] if frames.step not in (None, 1) else [])
    return ":".join("" if p is None else str(p) for p in parts)


def extract(doc, settings: Settings | Mapping[str, Any] | None = None) -> Extraction:
    """Estimate the one-sided limits of a validated field document, frame by frame."""
    return _run(doc, settings)[0]


@dataclass(frozen=True)
class _State:
    """What an extraction knows beyond its tree (for :func:`jumpcheck.extract.diagnose`)."""

    cfg: Settings
    recipe: Recipe
    ladder: _adapt.Ladder
    limits: dict[str, dict[str, Any]]
    s0: np.ndarray
    stops: dict[str, np.ndarray]


def _run(doc, settings: Settings | None) -> tuple[Extraction, _State]:
    from ..bodies import for_document

    body = for_document(doc)
    recipe = recipe_for(body)
    balance = bulk_balance(body)  # a model's bulk equation that the fits cannot give says so first
    cfg = Settings.of(settings).resolve(recipe)
    ladder = cfg.ladder(recipe)
    f = doc.fields
    m = f.t.shape[0]
    selected = np.arange(m)[cfg.frames]
    if selected.size == 0:
        raise JumpcheckError(
            f"the range {_frames_text(cfg.frames, m)} selects no frame "
            f"(the record has {m} frames, 0 to {m - 1})",
            field="frames",
        )
    sides = [label for label in SIDES if not _is_reservoir(doc, label)]

    if doc.track is not None:
        s0, ds0 = doc.track.s0, np.zeros(m)
        found = np.ones(m, dtype=bool)
        method = "given (track.s0)"
        speed = rate(f.t, s0, ds0, found, selected, given=True)
    else:
        degree, window, gap = (
            v if v is not None else d
            for v, d in zip((cfg.degree, cfg.window, cfg.gap), _TRACK_PROBE[recipe.family], strict=True)
        )
        tracked = track(f.s, f.X, recipe.kink_order, degree, window, gap)
        s0, ds0, found = tracked.s0, tracked.uncertainty, tracked.found
        method = f"tracked: {recipe.indicator}, refined where the one-sided fits meet"
        if found[selected].any():
            # the tracker's fits sit next to the discontinuity; the adaptive ones, clear of what
            # disturbs it there, place it again (one Newton step where the two sides meet), and
            # the fitted track smooths what is left of the frame-to-frame scatter
            corners = second_corners(f.s, f.X, s0, recipe.kink_order)
            first = _limits(
                doc, cfg, ladder, recipe, sides, selected, s0, ds0, found, _stops(doc, cfg, corners),
                correlations=False,
            )
            s0, ds0, found = _meet(first, recipe, s0, ds0, found)
            speed = rate(f.t, s0, ds0, found, selected, given=False)
            smooth = np.isfinite(speed.s0) & found
            s0 = np.where(smooth, speed.s0, s0)
            ds0 = np.where(smooth, np.minimum(ds0, speed.s0_delta), ds0)
            method += "; placed again where the adaptive fits meet, then smoothed by the track fit"
        else:
            speed = rate(f.t, s0, ds0, found, selected, given=False)
    corners = second_corners(f.s, f.X, s0, recipe.kink_order)
    stops = _stops(doc, cfg, corners)
    limits, frames, reasons = _limits(doc, cfg, ladder, recipe, sides, selected, s0, ds0, found, stops)
    acceleration = _complete_second(limits, recipe, speed, frames)

    s0_used, ds0_used = s0[frames], ds0[frames]
    values = {
        side: {name: (lim["value"], lim["delta"], lim.get("correlation")) for name, lim in named.items()}
        for side, named in limits.items()
    }
    speeds = (speed.s0_dot[frames], speed.delta[frames])
    tree = _tree(doc, body, recipe, frames, s0_used, ds0_used, *speeds, values)
    if acceleration["written"] and "s0_ddot" in body.document.fields["jump"].block.fields:
        tree["jump"]["s0_ddot"] = speed.s0_ddot[frames]
        tree["jump"]["uncertainty"]["s0_ddot"] = speed.ddelta[frames]
    info = {
        "from": "fields",
        "body": doc.body,
        **({"model": doc.model} if recipe.body != doc.body else {}),
        "settings": cfg.describe(),
        "frames": {
            "total": m,
            "selected": int(selected.size),
            "used": int(frames.size),
            "skipped": int(selected.size - frames.size),
        },
        "frame_index": frames.tolist(),
        "track": {
            "method": method,
            "s0": s0_used.tolist(),
            "uncertainty": ds0_used.tolist(),
            "s0_dot_mean": float(np.mean(speed.s0_dot[frames])),
            "speed": speed.describe(frames),
        },
        "adaptive": {
            side: {name: _record(lim, ladder) for name, lim in limits[side].items()} for side in limits
        },
        "bulk_momentum": {
            side: _bulk_record(
                doc, balance, cfg, side, frames, s0, limits[side]["X_s"], ladder, corners, stops
            )
            for side in limits
        },
    }
    if recipe.second:
        info["acceleration"] = acceleration
    skipped = {k: int(v.sum()) for k, v in reasons.items() if v.any()}
    if skipped:  # left out when empty: NPZ has no empty groups, and every container reads the same
        info["frames"]["skipped_because"] = skipped
    info["diagnostics"] = _diagnostics(limits, ladder, cfg, stops, s0, _spacing(f.s))
    tree["extraction"] = info
    state = _State(cfg, recipe, ladder, limits, s0, stops)
    return Extraction(tree, info, frames), state


def _limits(doc, cfg, ladder, recipe, sides, selected, s0, ds0, found, stops, correlations=True):
    """Every side's limits at the frames where they can be had: (limits, frames, reasons); with
    ``correlations``, also the correlation of each vector limit's error (and the further limits
    of :func:`second_limits`, which decide no frame)."""
    f = doc.fields
    m = f.t.shape[0]
    swept = _swept(s0, cfg)
    sources, plan = _sources(doc, recipe, cfg, second=correlations)
    time_ok = np.ones(m, dtype=bool)
    for key, src in sources.items():
        if src.shifted:
            sources[key] = replace(src, span=_swept(s0, cfg, shifted=True))
        elif src.swept:
            time_ok &= np.isfinite(swept[0]) & np.isfinite(src.values[:, 0, 0])
    no_kink = ~found[selected]
    no_time = ~no_kink & ~time_ok[selected]
    candidates = selected[~no_kink & ~no_time]
    limits: dict[str, dict[str, Any]] = {}
    missing = np.zeros(candidates.size, dtype=bool)
    if candidates.size:
        for side in sides:
            limits[side] = _side(
                sources, plan, side, candidates, s0, swept, ds0, ladder, cfg, stops[side], correlations
            )
            for name, lim in limits[side].items():
                if name not in recipe.second:
                    missing |= lim["missing"]
    no_space = np.zeros(selected.size, dtype=bool)
    no_space[np.searchsorted(selected, candidates[missing])] = True
    reasons = {
        "no discontinuity found": no_kink,
        "time window does not fit": no_time,
        "space window does not fit": no_space,
    }
    use = ~(no_kink | no_time | no_space)
    frames = selected[use]
    if frames.size == 0:
        raise JumpcheckError(_no_frame_message(reasons, selected, cfg, m, f.s.shape[0]), field="fields")
    keep = ~missing
    for side in limits:
        for name, lim in limits[side].items():
            if name in recipe.second:  # a further limit that some kept frame lacks is dropped
                lim["incomplete"] = bool(lim["missing"][keep].any())
            if "correlation" in lim:
                lim["correlation"] = lim["correlation"][keep]
            for key in (
                "value",
                "delta",
                "noise",
                "truncation",
                "plateau",
                "time",
                "track",
                "gap",
                "window",
                "degree",
                "block",
                "s0",
            ):
                lim[key] = lim[key][keep]
            lim["frames"] = frames
    return limits, frames, reasons


def _complete_second(limits, recipe: Recipe, speed, frames) -> dict[str, Any]:
    """Keep the further limits (:func:`second_limits`) only where every side has all of them at
    every frame, with a finite s0_ddot (else drop them all: the document then has no
    acceleration_compatibility). Returns the extraction record's note on them."""
    names = sorted(recipe.second)
    why = None
    if not names:
        why = "the body has none"
    elif not all(name in named for named in limits.values() for name in names):
        why = "the settings leave no room for them (a fixed degree or time degree too low)"
    elif any(named[name]["incomplete"] for named in limits.values() for name in names):
        why = "their windows do not fit at every frame"
    elif speed.s0_ddot is None or not np.isfinite(speed.s0_ddot[frames]).all():
        why = "the track's fits give no s0_ddot at every frame"
    if why is not None:
        for named in limits.values():
            for name in names:
                named.pop(name, None)
        return {"written": False, "fields": names, "reason": why}
    return {"written": True, "fields": [*names, "s0_ddot"]}


def _meet(first, recipe: Recipe, s0, ds0, found):
    """Where the two sides' fitted curves meet, from one pass of limits: s0 moves by
    ``u = -[[D]]·[[D']] / |[[D']]|²``, D the derivative below the one that jumps (X for a
    string's kink, X_s for an elastica's contact); its uncertainty is ``|δ[[D]]| / |[[D']]|``.
    Frames the pass did not reach (their time windows did not fit) keep the tracker's s0."""
    limits, frames, _ = first
    names = {ks: name for name, (kt, ks) in recipe.limits.items() if kt == 0}
    if recipe.kink_order not in names or recipe.kink_order - 1 not in names:
        return s0, ds0, found  # the document has no limit to place it by: the tracker's s0 stays
    below, jumping = names[recipe.kink_order - 1], names[recipe.kink_order]
    jump = {name: limits["plus"][name]["value"] - limits["minus"][name]["value"] for name in (below, jumping)}
    spread = np.hypot(limits["plus"][below]["delta"], limits["minus"][below]["delta"])
    size2 = np.einsum("fc,fc->f", jump[jumping], jump[jumping])
    ok = size2 > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        u = -np.einsum("fc,fc->f", jump[below], jump[jumping]) / size2
        delta = np.linalg.norm(spread, axis=1) / np.sqrt(size2)
    s0, ds0, found = s0.copy(), ds0.copy(), found.copy()
    moved = ok & np.isfinite(u)
    s0[frames] = np.where(moved, limits["plus"]["X"]["s0"] + u, s0[frames])
    ds0[frames] = np.where(moved, delta, ds0[frames])
    return s0, ds0, found


def _no_frame_message(reasons, selected, cfg: Settings, m: int, n: int) -> str:
    """Why no frame could be used, and what would help."""
    counts = {k: int(v.sum()) for k, v in reasons.items() if v.any()}
    why = ", ".join(f"{v} of {selected.size} selected frames: {k}" for k, v in counts.items())
    hints = []
    if "space window does not fit" in counts:
        if cfg.adaptive:
            hints.append(f"the smallest windows need {min(_adapt.WINDOWS)} nodes on each side")
        else:
            hints.append(
                f"gap {cfg.gap} + window {cfg.window} nodes do not fit on a side of the "
                f"discontinuity in {n} nodes: use a smaller --gap or --window"
            )
    if "time window does not fit" in counts:
        hints.append(
            f"time fits need {cfg.time_window} frames centred on each frame: a smaller --time-window, "
            "or frames away from the ends of the record"
        )
    if "no discontinuity found" in counts:
        hints.append("give track.s0, or frames where the discontinuity is away from the ends")
    text = f"no frame where the windows fit ({why}; record of {m} frames, {n} nodes)"
    return text + (": " + "; ".join(hints) if hints else "")


def _stops(doc, cfg: Settings, corners) -> dict[str, np.ndarray]:
    """Where each side's windows must end: adaptive windows (and the gaps before them) stop short
    of a second corner (``corners``, the nearest on each side), since what lies beyond is another
    state of the body (given gap and window are the user's, corner or not)."""
    f = doc.fields
    if cfg.gap is not None and cfg.window is not None:
        return {"plus": np.full(f.t.shape[0], np.inf), "minus": np.full(f.t.shape[0], -np.inf)}
    h = CHORD * _spacing(f.s)
    return {"plus": corners[0] - h, "minus": corners[1] + h}


def _spacing(s: np.ndarray) -> float:
    return float(np.median(np.diff(s))) if s.size > 1 else 0.0


def _side(
    sources, plan, side, candidates, s0_all, swept, ds0_all, ladder, cfg, stop_all, correlations=True
) -> dict[str, dict]:
    """Each limit of one side at the candidate frames: value, δ and its parts, the choices."""
    s0 = s0_all[candidates]
    stop = stop_all[candidates]
    ds0 = ds0_all[candidates]
    block_id = _adapt.blocks_of(candidates.size, cfg.block)
    nb = int(block_id[-1]) + 1
    # chunks of whole blocks keep the scan's memory bounded
    per_chunk = max(1, CHUNK_FRAMES // max(cfg.block, 1))
    chunk_of = block_id // per_chunk
    # sources on the same nodes and windows (positions and given velocities) share their fits
    groups: dict[tuple, list[tuple]] = {}
    for key, src in sources.items():
        groups.setdefault((id(src.coords), src.swept, src.shifted), []).append(key)
    shared = []
    for keys in groups.values():
        first = sources[keys[0]]
        sizes = [sources[k].values.shape[2] for k in keys]
        bounds = np.concatenate([[0], np.cumsum(sizes)])
        slices = {k: slice(int(a), int(b)) for k, a, b in zip(keys, bounds[:-1], bounds[1:], strict=True)}
        orders = sorted({ks for key, ks in plan.values() if key in slices})
        shared.append((first, keys, slices, orders))
    out: dict[str, dict[str, Any]] = {}
    for name in plan:
        out[name] = {
            k: [] for k in ("value", "noise", "truncation", "plateau", "gap", "window", "degree", "missing")
        }
        out[name].update(
            settled=np.zeros(nb, dtype=bool),
            confirmed=np.zeros(nb, dtype=bool),
            dominant=np.empty(nb, dtype=object),
        )
    for chunk in np.unique(chunk_of):
        sel = chunk_of == chunk
        frames = candidates[sel]
        bid = block_id[sel] - block_id[sel][0]
        offset = block_id[sel][0]
        for src, keys, slices, orders in shared:
            span = src.span or swept
            lo, hi = (span[0][frames], span[1][frames]) if src.swept else (s0[sel], s0[sel])
            # only what can fit in some frame of the chunk is scanned
            part, gap_at, window_at = ladder.trim(_adapt.reach(src.coords, lo, hi, side, stop[sel]))
            if len(keys) == 1:
                values, at = src.values, frames
            else:  # the chunk's frames of the fields fitted together (never a copy of the record)
                values = np.concatenate([sources[k].values[frames] for k in keys], axis=2)
                at = np.arange(frames.size)
            scans = _adapt.scan(src.coords, values, at, s0[sel], lo, hi, side, orders, part, stop[sel])
            for ks in orders:
                wanted = {name: slices[key] for name, (key, k) in plan.items() if key in slices and k == ks}
                for name, choice in _adapt.choose(scans[ks], part, bid, wanted).items():
                    rec = out[name]
                    choice = replace(choice, gap=gap_at[choice.gap], window=window_at[choice.window])
                    for part_name in (
                        "value",
                        "noise",
                        "truncation",
                        "plateau",
                        "gap",
                        "window",
                        "degree",
                        "missing",
                    ):
                        rec[part_name].append(getattr(choice, part_name))
                    rec["settled"][offset : offset + choice.settled.size] = choice.settled
                    rec["confirmed"][offset : offset + choice.settled.size] = choice.confirmed
                    rec["dominant"][offset : offset + choice.dominant.size] = choice.dominant
    for name, (key, ks) in plan.items():
        rec = out[name]
        for part in ("value", "noise", "truncation", "plateau", "gap", "window", "degree", "missing"):
            rec[part] = np.concatenate(rec[part])
        src = sources[key]
        span = src.span or swept
        lo, hi = (span[0][candidates], span[1][candidates]) if src.swept else (s0, s0)
        fits = _Chosen(src, candidates, s0, lo, hi, side, ladder, rec, stop)
        # the uncertainty of s0 moves the limit by the next derivative times δs0
        rec["track"] = np.abs(fits.derivative(ks + 1)) * ds0[:, None]
        rec["time"] = np.zeros_like(rec["value"])
        if src.swept:
            alt = fits.derivative(ks, values=src.alt)
            rec["time"] = np.sqrt(_adapt.systematic2(alt - rec["value"], block_id))
            if src.shifted:  # an off-centre time fit errs more than its block's: its own change
                rec["time"] = np.maximum(rec["time"], np.abs(alt - rec["value"]))
        rec["delta"] = np.sqrt(
            rec["noise"] ** 2
            + rec["truncation"] ** 2
            + rec["plateau"] ** 2
            + rec["time"] ** 2
            + rec["track"] ** 2
        )
        if correlations and rec["value"].shape[1] > 1:
            # a vector's error has a direction: each part's, from samples of it (see _adapt.correlation)
            directions = {
                "noise": _centred_steps(rec["value"], block_id),
                "truncation": fits.variant(ks, extra_degree=1) - rec["value"],
                "plateau": _gap_change(fits, ks, rec["value"]),
                "time": alt - rec["value"] if src.swept else np.zeros_like(rec["value"]),
                "track": fits.derivative(ks + 1) * ds0[:, None],
            }
            parts = [(rec[part], direction) for part, direction in directions.items()]
            rec["correlation"] = _adapt.correlation(parts, block_id)
        rec["block"] = block_id
        rec["block_of_candidates"] = block_id
        rec["candidates"] = candidates
        rec["s0"] = s0
        rec["source"] = key
        rec["order"] = ks
        rec["fits"] = fits
    return out


def _gap_change(fits: _Chosen, k: int, value: np.ndarray) -> np.ndarray:
    """How the estimate changes with the gap, a sample of the plateau's direction: to the next gap
    of the ladder, or from the gap before where the next does not fit."""
    further = fits.variant(k, gap_step=1) - value
    short = ~np.isfinite(further).all(axis=1)
    if short.any():
        further[short] = (value - fits.variant(k, gap_step=-1, only=short))[short]
    return further


def _centred_steps(value: np.ndarray, block_id: np.ndarray) -> np.ndarray:
    """The frame-to-frame steps of an estimate (F, c) about their block's mean (NaN at a block's
    first frame): samples of the direction of its noise, as the jitter sees it."""
    steps = np.full_like(value, np.nan)
    steps[1:] = np.diff(value, axis=0)
    steps[np.concatenate([[True], block_id[1:] != block_id[:-1]])] = np.nan
    finite = np.isfinite(steps).all(axis=1)
    nb = int(block_id[-1]) + 1
    sums = np.zeros((nb, value.shape[1]))
    np.add.at(sums, block_id[finite], steps[finite])
    counts = np.bincount(block_id[finite], minlength=nb)
    return steps - (sums / np.maximum(counts, 1)[:, None])[block_id]


class _Chosen:
    """The chosen fit of one limit in every frame, refitted to evaluate it anywhere."""

    def __init__(self, src: _Source, frames, s0, lo, hi, side, ladder, rec, stop=None):
        self.src, self.frames, self.s0, self.lo, self.hi, self.side = src, frames, s0, lo, hi, side
        self.ladder = ladder
        self.stop = stop
        self.gap = np.array(ladder.gaps)[rec["gap"]]
        self.window = np.array(ladder.windows)[rec["window"]]
        self.degree = np.array(ladder.degrees)[rec["degree"]]
        self.missing = rec["missing"]

    def derivative(
        self, k: int, at: np.ndarray | None = None, values: np.ndarray | None = None
    ) -> np.ndarray:
        """The k-th s-derivative of the chosen fit at ``s0 + at`` (default s0), (F, c)."""
        values = self.src.values if values is None else values
        sign = 1.0 if self.side == "plus" else -1.0
        out = np.full((self.frames.size, values.shape[2]), np.nan)
        groups = np.stack([self.gap, self.window, self.degree])
        for g, w, p in np.unique(groups[:, ~self.missing], axis=1).T:
            same = np.flatnonzero((self.gap == g) & (self.window == w) & (self.degree == p) & ~self.missing)
            for start in range(0, same.size, CHUNK_FRAMES * 2):  # memory bounded by chunks of frames
                use = same[start : start + CHUNK_FRAMES * 2]
                lo, hi = self.lo[use], self.hi[use]
                idx, _ = _adapt.windows(self.src.coords, lo, hi, self.side, int(g), int(w))
                r = sign * (self.src.coords[idx] - self.s0[use, None])
                poly = polynomials(r, values[self.frames[use, None], idx], int(p))
                where = None if at is None else sign * at[use]
                out[use] = sign**k * poly.derivatives(k, where)[:, int(p)]
        return out

    def variant(
        self, k: int, *, gap_step: int = 0, extra_degree: int = 0, only: np.ndarray | None = None
    ) -> np.ndarray:
        """The k-th s-derivative at s0 of the chosen fit with its gap moved ``gap_step`` steps along
        the ladder (short of the side's stop) or its degree raised by ``extra_degree``, (F, c), in
        the frames ``only`` (a mask; default all); NaN where that fit does not fit."""
        values = self.src.values
        sign = 1.0 if self.side == "plus" else -1.0
        gaps = np.array(self.ladder.gaps)
        out = np.full((self.frames.size, values.shape[2]), np.nan)
        groups = np.stack([self.gap, self.window, self.degree])
        for g, w, p in np.unique(groups[:, ~self.missing], axis=1).T:
            moved = int(np.searchsorted(gaps, g)) + gap_step
            if not 0 <= moved < gaps.size:
                continue
            chosen = (self.gap == g) & (self.window == w) & (self.degree == p) & ~self.missing
            use = np.flatnonzero(chosen if only is None else chosen & only)
            gap = int(gaps[moved])
            idx, ok = _adapt.windows(self.src.coords, self.lo[use], self.hi[use], self.side, gap, int(w))
            if self.stop is not None:
                ok &= sign * (self.stop[use] - self.src.coords[idx[:, -1]]) > 0
            use, idx = use[ok], idx[ok]
            if not use.size:
                continue
            r = sign * (self.src.coords[idx] - self.s0[use, None])
            degree = int(p) + extra_degree
            poly = polynomials(r, values[self.frames[use, None], idx], degree)
            out[use] = sign**k * poly.derivatives(k)[:, degree]
        return out


_HINTS = {
    "noise": "a longer window or a lower degree (--window, --degree) would average more of it",
    "truncation": "a shorter window or a higher degree (--window, --degree) would follow the field closer",
    "plateau": "a larger --gap would help, if the body has the nodes",
}


def _diagnostics(limits, ladder, cfg: Settings, stops, s0, h: float) -> dict[str, Any]:
    """Where the limits have not settled (they still change with the gap more than their noise and
    truncation explain), and the setting that would help, as plain sentences."""
    messages = []
    settled_all = True
    for side, named in limits.items():
        for name, lim in named.items():
            block = lim["block"]
            frames = lim["frames"]
            unsettled = [b for b in np.unique(block) if not lim["settled"][b]]
            if not unsettled or not cfg.adaptive:
                continue
            settled_all = False
            here = np.isin(block, unsettled)
            largest = int(np.array(ladder.gaps)[lim["gap"][here]].max())
            confirmed = bool(lim["confirmed"][unsettled].all())
            why = (
                ""
                if confirmed
                else f"; nothing beyond the gap it uses (up to {largest} nodes) fits to confirm it"
            )
            corner = np.abs(stops[side][frames[here]] - s0[frames[here]])
            if np.isfinite(corner).any():
                nodes = round(float(np.median(corner[np.isfinite(corner)])) / h)
                why += f"; a second corner bounds the windows about {nodes} nodes from the discontinuity"
            messages.append(
                f"{side} {name}: no plateau in {int(here.sum())} of {frames.size} frames "
                f"({int(frames[here][0])}-{int(frames[here][-1])}): "
                f"the limit still changes with the gap{why}; "
                f"{_HINTS['plateau']} (or a longer body beyond the discontinuity), or a coarser tolerance"
            )
    return {"settled": settled_all, "messages": messages}


def _bulk_record(doc, balance, cfg, side, frames, s0, tangent, ladder, corners, stops) -> dict[str, list]:
    """The bulk momentum residual over the windows of the side's tangent, as plain lists."""
    choice = (
        np.array(ladder.gaps)[tangent["gap"]],
        np.array(ladder.windows)[tangent["window"]],
        np.array(ladder.degrees)[tangent["degree"]],
    )
    corner = corners[0 if side == "plus" else 1]
    bulk = bulk_momentum(doc, balance, cfg, side, frames, s0, choice, corner, stops[side])
    return {k: v.tolist() for k, v in bulk.items()}


def _record(lim: dict[str, Any], ladder) -> dict[str, Any]:
    """What was chosen for one limit, block by block, and why: the parts of δ (medians over the
    block's frames) and whether the limit settled (a larger gap confirms it)."""
    frames = lim["frames"]
    block = lim["block"]
    gaps, windows, degrees = (np.array(v) for v in (ladder.gaps, ladder.windows, ladder.degrees))
    rows: dict[str, list] = {
        k: []
        for k in (
            "frames",
            "gap",
            "window",
            "degree",
            "noise",
            "truncation",
            "plateau",
            "time",
            "settled",
            "confirmed",
            "dominant",
        )
    }
    for b in np.unique(block):
        here = block == b
        if not here.any():
            continue
        # the block's main choice: the setting most of its frames use
        keys = np.stack([lim["gap"][here], lim["window"][here], lim["degree"][here]])
        uniq, counts = np.unique(keys, axis=1, return_counts=True)
        g, w, p = uniq[:, np.argmax(counts)]
        rows["frames"].append([int(frames[here][0]), int(frames[here][-1])])
        rows["gap"].append(int(gaps[g]))
        rows["window"].append(int(windows[w]))
        rows["degree"].append(int(degrees[p]))
        for part in ("noise", "truncation", "plateau", "time"):
            rows[part].append(float(np.median(np.linalg.norm(lim[part][here], axis=1))))
        rows["settled"].append(bool(lim["settled"][b]))
        rows["confirmed"].append(bool(lim["confirmed"][b]))
        rows["dominant"].append(str(lim["dominant"][b]))
    return rows


def _is_reservoir(doc, label: str) -> bool:
    side = getattr(doc, label)
    return side is not None and side.reservoir


def _tree(doc, body, recipe: Recipe, frames, s0, ds0, s0_dot, ds0_dot, limits) -> dict[str, Any]:
    from ..models._base import TOLERANCE
    from ..models._spec import as_tree

    blocks = body.document.fields
    params = blocks["params"].block
    tree: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": doc.body,
        **({"model": doc.model} if "model" in blocks else {}),
        "params": as_tree(doc.params, params),
        "jump": {
            "s0_dot": s0_dot,
            "t": doc.fields.t[frames],
            "s0": s0,
            "uncertainty": {"s0_dot": ds0_dot, "s0": ds0},
        },
    }
    if doc.name is not None:
        tree["name"] = doc.name
    for side in SIDES:
        if side not in limits:
            tree[side] = {"reservoir": True}
            continue
        block: dict[str, Any] = {}
        delta: dict[str, Any] = {}
        correlation: dict[str, Any] = {}
        for name, (value, err, corr) in limits[side].items():
            squeeze = name in recipe.scalars
            block[name] = value[:, 0] if squeeze else value
            delta[name] = err[:, 0] if squeeze else err
            if corr is not None:
                correlation[name] = corr
        if correlation:
            delta["correlation"] = correlation
        block["uncertainty"] = delta
        tree[side] = block
    if doc.supplies is not None:
        # per-frame declarations follow the frames that became samples
        declared = as_tree(doc.supplies, blocks["supplies"].block)
        tree["supplies"] = {k: v[frames] if v.shape[0] > 1 else v for k, v in declared.items()}
    if doc.tolerance is not None:
        tree["tolerance"] = as_tree(doc.tolerance, TOLERANCE)
    return tree
