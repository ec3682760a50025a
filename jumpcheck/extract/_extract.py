"""Field document -> jump-state tree with per-field uncertainties.

For each frame and each side of ``s0``, a least-squares polynomial in
``s - s0`` of degree ``p`` over ``window`` nodes, leaving out ``gap`` nodes next
to the discontinuity, gives the limit of the value and of its s-derivatives
at ``s0``. Time derivatives are material (at fixed s): each node's history is
fitted by a polynomial of ``time_degree`` over ``time_window`` frames, and the
resulting node field is fitted in s the same way; since a node's time window
must not see the discontinuity cross it, those fits also leave out the nodes
the discontinuity sweeps during the time window. ``s0_dot`` is the derivative
of a polynomial fit of ``s0(t)``.

Each limit carries an uncertainty, combined in quadrature from: the space
truncation ``|fit(p+1) - fit(p)|``, the residual scatter propagated through
the least-squares weights, the time truncation (the limit from node fields of
``time_degree + 1`` minus the limit from ``time_degree``), and the uncertainty
of ``s0`` times the next s-derivative.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ._fit import fit, time_derivative
from ._recipes import RECIPES, Recipe
from ._track import track

SIDES = ("plus", "minus")


@dataclass(frozen=True)
class Settings:
    """How limits are fitted. ``None`` takes the body's default (see :data:`DEFAULTS`)."""

    #: polynomial degree in s
    degree: int | None = None
    #: nodes in each one-sided window
    window: int | None = None
    #: nodes left out next to the discontinuity
    gap: int | None = None
    #: which frames to extract (a slice of frame indices; default all)
    frames: slice | None = None
    #: polynomial degree in t (for material time derivatives and s0_dot)
    time_degree: int | None = None
    #: frames in each time window (odd)
    time_window: int | None = None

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
        known = (*_NUMBERS, "frames")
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

    def resolve(self, body: str) -> Settings:
        """Concrete settings for ``body``; bad values raise JumpcheckError naming the setting."""
        base = DEFAULTS[body]
        out = replace(
            self,
            **{k: getattr(base, k) for k in _NUMBERS if getattr(self, k) is None},
            frames=self.frames if self.frames is not None else slice(None),
        )
        for name in _NUMBERS:
            value = getattr(out, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise JumpcheckError(f"must be a non-negative integer, got {value!r}", field=name)
        need_s = max(ks for _, ks in RECIPES[body].limits.values())
        need_t = max(kt for kt, _ in RECIPES[body].limits.values())
        if out.degree < need_s:
            raise JumpcheckError(
                f"must be at least {need_s}: a {body} needs s-derivatives of order {need_s}",
                field="degree",
            )
        if out.window < out.degree + 2:
            raise JumpcheckError(
                f"must be at least degree + 2 = {out.degree + 2} nodes", field="window"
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
        return out

    def describe(self) -> dict[str, Any]:
        """The settings as plain values, for the extraction record."""
        frames = self.frames if self.frames is not None else slice(None)
        step = [frames.step] if frames.step not in (None, 1) else []
        parts = [frames.start, frames.stop, *step]
        text = ":".join("" if p is None else str(p) for p in parts)
        return {**{k: getattr(self, k) for k in _NUMBERS}, "frames": "all" if text == ":" else text}


_NUMBERS = ("degree", "window", "gap", "time_degree", "time_window")

#: per body: what a fit uses unless told otherwise
DEFAULTS: dict[str, Settings] = {
    "string": Settings(degree=2, window=16, gap=3, time_degree=2, time_window=13),
    "elastica": Settings(degree=4, window=14, gap=2, time_degree=4, time_window=15),
}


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
        raise JumpcheckError(
            f"expected integers START:STOP[:STEP], got {text!r}", field="frames"
        ) from None
    if len(values) == 1:
        if values[0] is None:
            raise JumpcheckError(f"expected START:STOP[:STEP], got {text!r}", field="frames")
        stop = values[0] + 1 or None
        return slice(values[0], stop)
    if len(values) == 3 and values[2] is not None and values[2] <= 0:
        raise JumpcheckError("the step must be positive", field="frames")
    return slice(*values)


def promised_order(body: str, settings: Settings | None = None, *, velocities: bool = True) -> int:
    """The order of convergence of the extracted limits (and so of P and E) under refinement.

    A limit with ``ks`` s-derivatives from a fit of degree p errs by
    O(h^(p+1-ks)); a material time derivative of order kt from a fit of degree
    q by O(dt^(q+1-kt)), and ``s0_dot`` by O(dt^q). With ``velocities`` given
    (``fields.X_t``), one time derivative comes from the data instead.
    """
    cfg = (settings or Settings()).resolve(body)
    orders = [cfg.time_degree]
    for kt, ks in RECIPES[body].limits.values():
        fitted = kt - 1 if (kt and velocities) else kt
        orders.append(cfg.degree + 1 - ks)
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

    @property
    def swept(self) -> bool:
        return self.alt is not None


def _sources(doc, recipe: Recipe, cfg: Settings) -> tuple[dict, dict[str, tuple[tuple, int]]]:
    """Node fields to fit, and for each limit (source key, s-derivative order)."""
    f = doc.fields
    half = cfg.time_window // 2
    sources: dict[tuple, _Source] = {("X", 0): _Source(f.X, f.s)}
    plan: dict[str, tuple[tuple, int]] = {}
    for name, (kt, ks) in recipe.limits.items():
        base, order = ("X_t", kt - 1) if (kt and f.X_t is not None) else ("X", kt)
        key = (base, order)
        if key not in sources:
            values = getattr(f, base)
            if order == 0:
                sources[key] = _Source(values, f.s)
            else:
                sources[key] = _Source(
                    time_derivative(f.t, values, half, cfg.time_degree, order),
                    f.s,
                    time_derivative(f.t, values, half, cfg.time_degree + 1, order),
                )
        plan[name] = (key, ks)
    s_sigma = f.s_sigma if f.s_sigma is not None else f.s
    sources[("sigma", 0)] = _Source(f.sigma[:, :, None], s_sigma)
    plan["sigma"] = (("sigma", 0), 0)
    return sources, plan


def _windows(coords, lo, hi, side: str, cfg: Settings) -> tuple[np.ndarray, np.ndarray]:
    """Node indices (F, window) on ``side`` of [lo, hi], past the gap; and whether they fit."""
    n = coords.shape[0]
    safe_lo = np.where(np.isfinite(lo), lo, coords[0])
    safe_hi = np.where(np.isfinite(hi), hi, coords[0])
    if side == "plus":
        first = np.searchsorted(coords, safe_hi, side="right") + cfg.gap
        idx = first[:, None] + np.arange(cfg.window)
        ok = idx[:, -1] < n
    else:
        last = np.searchsorted(coords, safe_lo, side="left") - 1 - cfg.gap
        idx = last[:, None] - np.arange(cfg.window)
        ok = idx[:, -1] >= 0
    ok &= np.isfinite(lo) & np.isfinite(hi)
    return np.clip(idx, 0, n - 1), ok


def _rate(t, s0, cfg: Settings):
    """s0_dot and its uncertainty per frame (NaN where the time window does not fit)."""
    m = t.shape[0]
    half = cfg.time_window // 2
    rate = np.full(m, np.nan)
    delta = np.full(m, np.nan)
    if m < cfg.time_window:
        return rate, delta
    tw = np.lib.stride_tricks.sliding_window_view(t, cfg.time_window)
    sw = np.lib.stride_tricks.sliding_window_view(s0, cfg.time_window)
    ok = np.isfinite(sw).all(axis=1)
    u = tw[ok] - tw[ok, half : half + 1]
    y = sw[ok][..., None]
    lo, hi = fit(u, y, cfg.time_degree), fit(u, y, cfg.time_degree + 1)
    value = lo.derivative(1)[:, 0]
    err = _combine(lo, hi, 1, value[:, None])[:, 0]
    centres = np.flatnonzero(ok) + half
    rate[centres], delta[centres] = value, err
    return rate, delta


def _swept(s0, cfg: Settings) -> tuple[np.ndarray, np.ndarray]:
    """The interval of s that the discontinuity covers during each frame's time window."""
    m = s0.shape[0]
    half = cfg.time_window // 2
    lo = np.full(m, np.nan)
    hi = np.full(m, np.nan)
    if m >= cfg.time_window:
        sw = np.lib.stride_tricks.sliding_window_view(s0, cfg.time_window)
        lo[half : m - half] = sw.min(axis=1)
        hi[half : m - half] = sw.max(axis=1)
    return lo, hi


def extract(doc, settings: Settings | Mapping[str, Any] | None = None) -> Extraction:
    """Estimate the one-sided limits of a validated field document, frame by frame."""
    body = doc.body
    recipe = RECIPES[body]
    cfg = Settings.of(settings).resolve(body)
    f = doc.fields
    m = f.t.shape[0]
    selected = np.arange(m)[cfg.frames]
    sides = [label for label in SIDES if not _is_reservoir(doc, label)]

    if doc.track is not None:
        s0, ds0 = doc.track.s0, np.zeros(m)
        found = np.ones(m, dtype=bool)
        method = "given (track.s0)"
    else:
        tracked = track(f.s, f.X, recipe.kink_order, cfg.degree, cfg.window, cfg.gap)
        s0, ds0, found = tracked.s0, tracked.uncertainty, tracked.found
        method = f"tracked: {recipe.indicator}, refined where the one-sided fits meet"
    s0_dot, ds0_dot = _rate(f.t, s0, cfg)
    swept = _swept(s0, cfg)
    sources, plan = _sources(doc, recipe, cfg)

    space_ok = np.ones(selected.size, dtype=bool)
    time_ok = np.isfinite(s0_dot[selected])
    point = (s0[selected], s0[selected])
    placed: dict[str, dict[tuple, np.ndarray]] = {}
    for key, src in sources.items():
        lo, hi = (swept[0][selected], swept[1][selected]) if src.swept else point
        if src.swept:
            # the node time fits exist only where a whole time window of frames does
            time_ok &= np.isfinite(lo) & np.isfinite(hi) & np.isfinite(src.values[selected, 0, 0])
        for side in sides:
            idx, ok = _windows(src.coords, lo, hi, side, cfg)
            space_ok &= ok
            placed.setdefault(side, {})[key] = idx
    no_kink = ~found[selected]
    no_time = ~no_kink & ~time_ok
    no_space = ~no_kink & ~no_time & ~space_ok
    reasons = {
        "no discontinuity found": no_kink,
        "time window does not fit": no_time,
        "space window does not fit": no_space,
    }
    use = ~(no_kink | no_time | no_space)
    frames = selected[use]
    if frames.size == 0:
        why = ", ".join(f"{int(v.sum())} {k}" for k, v in reasons.items() if v.any())
        raise JumpcheckError(
            f"no frame where the windows fit ({why}; settings {cfg.describe()}; "
            f"{m} frames, {f.s.shape[0]} nodes)",
            field="fields",
        )

    s0_used, ds0_used = s0[frames], ds0[frames]
    limits = {
        side: _side_limits(sources, plan, placed[side], cfg.degree, frames, use, s0_used, ds0_used)
        for side in sides
    }

    tree = _tree(doc, frames, s0_used, ds0_used, s0_dot[frames], ds0_dot[frames], limits)
    info = {
        "from": "fields",
        "body": body,
        "settings": cfg.describe(),
        "frames": {
            "total": m,
            "selected": int(selected.size),
            "used": int(frames.size),
            "skipped": int(selected.size - frames.size),
            "skipped_because": {k: int(v.sum()) for k, v in reasons.items() if v.any()},
        },
        "frame_index": frames.tolist(),
        "track": {
            "method": method,
            "s0": s0_used.tolist(),
            "uncertainty": ds0_used.tolist(),
            "s0_dot_mean": float(np.mean(s0_dot[frames])),
        },
    }
    tree["extraction"] = info
    return Extraction(tree, info, frames)


def _side_limits(sources, plan, placed, degree, frames, use, s0, ds0) -> dict[str, tuple]:
    """(value, uncertainty) of each limit on one side, at the used frames."""
    fits: dict[tuple, tuple] = {}
    out = {}
    for name, (key, ks) in plan.items():
        if key not in fits:
            src = sources[key]
            idx = placed[key][use]
            u = src.coords[idx] - s0[:, None]
            y = src.values[frames[:, None], idx]
            alt = fit(u, src.alt[frames[:, None], idx], degree) if src.swept else None
            fits[key] = (fit(u, y, degree), fit(u, y, degree + 1), alt)
        lo, hi, alt = fits[key]
        value = lo.derivative(ks)
        delta2 = _combine(lo, hi, ks, value) ** 2 + (lo.derivative(ks + 1) * ds0[:, None]) ** 2
        if alt is not None:
            diff = alt.derivative(ks) - value
            delta2 += _truncation(diff, lo.stat_error(ks), alt.stat_error(ks)) ** 2
        delta = np.sqrt(delta2)
        out[name] = (value, delta)
    return out


def _truncation(diff: np.ndarray, stat_lo: np.ndarray, stat_hi: np.ndarray) -> np.ndarray:
    """The truncation estimate ``|fit(p+1) - fit(p)|``, but never below its own noise.

    For nested least-squares fits the difference has variance
    ``stat(p+1)² - stat(p)²``; when noise makes the difference small by
    chance, that spread still bounds what the difference could not resolve.
    """
    return np.sqrt(np.maximum(diff**2, stat_hi**2 - stat_lo**2))


def _combine(lo, hi, k: int, value: np.ndarray) -> np.ndarray:
    """Uncertainty of the k-th derivative of fit ``lo``: truncation and scatter in quadrature."""
    stat = lo.stat_error(k)
    return np.hypot(_truncation(hi.derivative(k) - value, stat, hi.stat_error(k)), stat)


def _is_reservoir(doc, label: str) -> bool:
    side = getattr(doc, label)
    return side is not None and side.reservoir


def _tree(doc, frames, s0, ds0, s0_dot, ds0_dot, limits) -> dict[str, Any]:
    from ..bodies import get
    from ..models._base import TOLERANCE
    from ..models._spec import as_tree

    blocks = get(doc.body).document.fields
    params = blocks["params"].block
    tree: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": doc.body,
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
        for name, (value, err) in limits[side].items():
            squeeze = name == "sigma"
            block[name] = value[:, 0] if squeeze else value
            delta[name] = err[:, 0] if squeeze else err
        block["uncertainty"] = delta
        tree[side] = block
    if doc.supplies is not None:
        # per-frame declarations follow the frames that became samples
        declared = as_tree(doc.supplies, blocks["supplies"].block)
        tree["supplies"] = {k: v[frames] if v.shape[0] > 1 else v for k, v in declared.items()}
    if doc.tolerance is not None:
        tree["tolerance"] = as_tree(doc.tolerance, TOLERANCE)
    return tree
