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
from typing import TYPE_CHECKING, Any, TypeAlias, cast

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from . import _adapt, _layer
from ._bulk import bulk_balance, bulk_momentum, time_weights
from ._fit import (
    Abscissae,
    Field,
    Polynomials,
    TimeDerivative,
    TimeWeights,
    abscissae,
    gather,
    groups,
    polynomials,
)
from ._recipes import Recipe, recipe_for
from ._robust import Robust, place_outliers, robust_track
from ._speed import Speed, rate
from ._track import CHORD, TrackResult, second_corners, track

if TYPE_CHECKING:
    from ..bodies import Body

SIDES = ("plus", "minus")

#: frames per chunk of the scan: memory is bounded by a chunk, whatever the record's length
CHUNK_FRAMES = 128
#: a smaller ladder (a setting given) scans more frames at once, as many candidate windows ×
#: frames as the default ladder's chunk, up to this many times CHUNK_FRAMES
CHUNK_GROWTH = 16

#: per side, per limit: its record (value, δ and its parts, the choices)
_Limits: TypeAlias = dict[str, dict[str, dict[str, Any]]]
#: a node field's key: (field, order of its time derivative)
_Key: TypeAlias = tuple[str, int]
#: per limit: (its source's key, its s-derivative order)
_Plan: TypeAlias = dict[str, tuple[_Key, int]]
#: sources fitted together (:func:`_shared`)
_Group: TypeAlias = tuple["_Source", list[_Key], dict[_Key, slice], list[int], dict[int, np.ndarray]]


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
            # (typeshed does not register bool as a numbers.Integral, so mypy thinks the test unreachable)
            if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)) or value < 0:  # type: ignore[redundant-expr, unreachable]
                raise JumpcheckError(f"must be a non-negative integer, got {_plain(value)}", field=name)
            out = replace(out, **cast(dict[str, Any], {name: int(value)}))
        # (the loop leaves the time fits' settings and the block integers)
        assert out.time_degree is not None
        assert out.time_window is not None
        assert out.block is not None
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
    assert cfg.time_degree is not None  # resolved
    orders = [cfg.time_degree]
    for kt, ks in recipe.limits.values():
        fitted = kt - 1 if (kt and velocities) else kt
        orders.append(degree + 1 - ks)
        if fitted:
            orders.append(cfg.time_degree + 1 - fitted)
    return min(orders)


@dataclass(frozen=True)
class Extraction:
    """The jump-state tree (docs/reference/spec.md §6.1, with uncertainty blocks) and how it was obtained."""

    tree: dict[str, Any]
    info: dict[str, Any]
    #: indices of the frames that became samples
    frames: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class _Source:
    """A node field to fit in s: values (m, n', c) at ``coords``, optionally time-derived."""

    values: Field
    coords: np.ndarray
    #: the same field from a time fit one degree higher (time-truncation estimate)
    alt: Field | None = None
    #: a further limit's time-derived field (:func:`second_limits`), fitted in every frame
    #: (:func:`._fit.time_derivative_shifted`), and the interval of s that its own time windows
    #: sweep, (lo, hi) per frame (set where the track is known)
    shifted: bool = False
    span: tuple[np.ndarray, np.ndarray] | None = None
    #: the nodes a window can read (:func:`_reach`; a time-derived field is computed there only);
    #: None: every node
    reach: slice | None = None
    #: the node of ``values``' first (a time-derived field holds the nodes of ``reach`` only)
    node0: int = 0

    @property
    def swept(self) -> bool:
        return self.alt is not None


def second_limits(doc: Document, recipe: Recipe, cfg: Settings) -> dict[str, tuple[int, int]]:
    """The recipe's further limits (acceleration_compatibility's) that the settings allow: every
    one, or none when a fixed degree is below one's s-derivative or the time fits' degree below
    one's time derivative."""
    velocities = doc.fields.X_t is not None
    assert cfg.time_degree is not None  # resolved settings
    for kt, ks in recipe.second.values():
        fitted = kt - 1 if (kt and velocities) else kt
        if (cfg.degree is not None and cfg.degree < ks) or cfg.time_degree < fitted:
            return {}
    return dict(recipe.second)


def _sources(
    doc: Document, recipe: Recipe, cfg: Settings, second: bool = True, nodes: slice | None = None
) -> tuple[dict[_Key, _Source], _Plan]:
    """Node fields to fit, and for each limit (source key, s-derivative order); ``second``: the
    further limits as well (:func:`second_limits`). ``nodes``: the nodes any window can reach
    (:func:`_reach`); time-derived fields are computed there only (NaN elsewhere)."""
    f = doc.fields
    nodes = nodes if nodes is not None else slice(None)
    assert cfg.time_window is not None  # resolved settings
    assert cfg.time_degree is not None
    half = cfg.time_window // 2
    sources: dict[_Key, _Source] = {("X", 0): _Source(f.X, f.s, reach=nodes)}
    plan: _Plan = {}
    further = second_limits(doc, recipe, cfg) if second else {}
    for name, (kt, ks) in {**recipe.limits, **further}.items():
        base, order = ("X_t", kt - 1) if (kt and f.X_t is not None) else ("X", kt)
        key = (base, order)
        if key not in sources:
            values = getattr(f, base)
            if order == 0:
                sources[key] = _Source(values, f.s, reach=nodes)
            else:  # (a further limit decides no frame: its time fits reach the record's ends)
                shifted = name not in recipe.limits
                sources[key] = _Source(
                    _on_nodes(f.t, values, nodes, half, cfg.time_degree, order, shifted),
                    f.s,
                    _on_nodes(f.t, values, nodes, half, cfg.time_degree + 1, order, shifted),
                    shifted=shifted,
                    reach=nodes,
                    node0=nodes.start or 0,
                )
        plan[name] = (key, ks)
    # scalar side fields (a tension) at their own points; an optional one only when given
    for name in recipe.scalars:
        values = getattr(f, name)
        if values is None:
            continue
        at = getattr(f, f"s_{name}")
        own = at is not None and at is not f.s
        sources[(name, 0)] = _Source(
            values[:, :, None], at if at is not None else f.s, reach=slice(None) if own else nodes
        )
        plan[name] = ((name, 0), 0)
    return sources, plan


def _on_nodes(
    t: np.ndarray, values: np.ndarray, nodes: slice, half: int, degree: int, order: int, shifted: bool
) -> TimeDerivative:
    """A time derivative (:func:`._fit.time_derivative` or, ``shifted``, its shifted form) of
    ``values`` (m, n, c) at the nodes ``nodes`` only, (m, n', c) (each node's history is its own),
    computed where it is read (:class:`._fit.TimeDerivative`): per chunk of frames, only at the
    nodes their windows read, so that memory does not grow with the record."""
    return TimeDerivative(t, values[:, nodes], half, degree, order, shifted=shifted)


def _reach(
    coords: np.ndarray, s0: np.ndarray, cfg: Settings, ladder: _adapt.Ladder, frames: np.ndarray
) -> slice:
    """The nodes that a window of the ladder can use in ``frames``: beyond the interval the
    discontinuity sweeps during their time windows (at the record's ends, the shifted ones'), by
    at most the largest gap and window, each side."""
    lo, hi = _swept(s0, cfg, shifted=True)
    ends = np.concatenate([lo[frames], hi[frames], s0[frames]])
    ends = ends[np.isfinite(ends)]
    if not ends.size:
        return slice(None)
    n = coords.size
    extent = max(ladder.gaps) + max(ladder.windows) + 1
    first = int(np.searchsorted(coords, ends.min(), side="left")) - 1 - extent
    last = int(np.searchsorted(coords, ends.max(), side="right")) + extent
    if first <= 0 and last >= n:
        return slice(None)
    return slice(max(first, 0), min(last, n))


def _swept(s0: np.ndarray, cfg: Settings, shifted: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The interval of s that the discontinuity covers during each frame's time window (with
    ``shifted``, also at the record's ends, over the windows shifted inwards there)."""
    m = s0.shape[0]
    assert cfg.time_window is not None  # resolved settings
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


def extract(doc: Document, settings: Settings | Mapping[str, Any] | None = None) -> Extraction:
    """Estimate the one-sided limits of a validated field document, frame by frame."""
    return run(doc, settings)[0]


@dataclass(frozen=True)
class _State:
    """What an extraction knows beyond its tree (for :func:`jumpcheck.extraction.diagnose`)."""

    cfg: Settings
    recipe: Recipe
    ladder: _adapt.Ladder
    limits: dict[str, dict[str, Any]]
    s0: np.ndarray
    stops: dict[str, np.ndarray]


def _selected(cfg: Settings, m: int) -> np.ndarray:
    """The frames of the record that the settings' range selects (at least one, or the error)."""
    selected = np.arange(m)[cfg.frames]
    if selected.size == 0:
        assert cfg.frames is not None  # resolved settings
        raise JumpcheckError(
            f"the range {_frames_text(cfg.frames, m)} selects no frame "
            f"(the record has {m} frames, 0 to {m - 1})",
            field="frames",
        )
    return selected


@dataclass(frozen=True)
class _Context:
    """What every step of one extraction reads: the validated document, its settings resolved,
    the candidates' ladder, the body's recipe, the sides fitted (not a reservoir's or a void's)
    and the frames the settings select."""

    doc: Document
    cfg: Settings
    ladder: _adapt.Ladder
    recipe: Recipe
    sides: list[str]
    selected: np.ndarray


@dataclass(frozen=True)
class _Where:
    """Where the limits are taken, per frame of the record: the track ``s0``, its uncertainty
    ``ds0``, the frames where the discontinuity was ``found``, and per side where the windows
    ``stops`` (a second corner, or the body's end)."""

    s0: np.ndarray
    ds0: np.ndarray
    found: np.ndarray
    stops: dict[str, np.ndarray]


@dataclass(frozen=True)
class _Placed:
    """Where the discontinuity is in every frame of the record (:func:`_place`): the track ``s0``
    and its uncertainty ``ds0``, the frames where it was ``found``, its ``speed``, the robust local
    line whose outliers it flags, the tracker's result ``near_end`` (None for a given track) and
    the ``method``'s description."""

    s0: np.ndarray
    ds0: np.ndarray
    found: np.ndarray
    speed: Speed
    robust: Robust
    near_end: TrackResult | None
    method: str


def _place(ctx: _Context) -> _Placed:
    """The track of the discontinuity and its speed: the document's own (``track.s0``), or the
    tracker's, its outliers placed on the robust line of their neighbours and, where it found
    the discontinuity, placed again where the adaptive fits meet (:func:`_place_again`)."""
    doc, cfg, recipe, selected = ctx.doc, ctx.cfg, ctx.recipe, ctx.selected
    f = doc.fields
    m = f.t.shape[0]
    h = _spacing(f.s)
    void = _void(doc)
    if doc.track is not None or void is not None:
        # a void side's end without a track is the grid's own end (docs/reference/spec.md §6.2)
        s0 = doc.track.s0 if doc.track is not None else np.full(m, f.s[-1] if void == "plus" else f.s[0])
        # an end's track is fitted from its first selected frame's place: an end that does not
        # move through the material has s0_dot exactly 0 (G = A/|s0_dot| is then undefined)
        ref = s0[selected[0]] if void is not None else 0.0
        ds0 = np.zeros(m)
        found = np.ones(m, dtype=bool)
        robust = robust_track(f.t, s0 - ref, found, selected, h)
        s0, ds0, speed = _robust_rate(f.t, s0 - ref, ds0, found, selected, robust, given=True)
        speed = replace(speed, s0=speed.s0 + ref)
        return _Placed(s0 + ref, ds0, found, speed, robust, None, _given(doc, void))
    degree, window, gap = (
        v if v is not None else d
        for v, d in zip((cfg.degree, cfg.window, cfg.gap), _TRACK_PROBE[recipe.family], strict=True)
    )
    tracked = track(f.s, f.X, recipe.kink_order, degree, window, gap)
    s0, ds0, found = tracked.s0, tracked.uncertainty, tracked.found
    method = f"tracked: {recipe.indicator}, refined where the one-sided fits meet"
    # a frame where the locator jumps to another feature is placed on the robust local line
    # of its neighbours before any fit is taken there
    robust = robust_track(f.t, s0, found, selected, h)
    s0 = np.where(robust.outliers, robust.line, s0)
    ds0 = np.where(robust.outliers, np.maximum(ds0, robust.bound), ds0)
    if not found[selected].any():  # (nothing found: the track stays as the tracker left it)
        s0, ds0, speed = _robust_rate(f.t, s0, ds0, found, selected, robust, given=True)
        return _Placed(s0, ds0, found, speed, robust, tracked, method)
    s0, ds0, found, speed, robust = _place_again(ctx, s0, ds0, found, robust.outliers)
    method += "; placed again where the adaptive fits meet, then smoothed by the track fit"
    return _Placed(s0, ds0, found, speed, robust, tracked, method)


def _place_again(
    ctx: _Context,
    s0: np.ndarray,
    ds0: np.ndarray,
    found: np.ndarray,
    first_outliers: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Speed, Robust]:
    """The tracker's fits sit next to the discontinuity; the adaptive ones, clear of what
    disturbs it there, place it again (one Newton step where the two sides meet, :func:`_meet`),
    and the fitted track smooths what is left of the frame-to-frame scatter. ``first_outliers``:
    the frames the tracker's track had as outliers. Returns (s0, ds0, found, speed, robust)."""
    f, selected = ctx.doc.fields, ctx.selected
    h = _spacing(f.s)
    corners = second_corners(f.s, f.X, s0, ctx.recipe.kink_order)
    where = _Where(s0, ds0, found, _stops(ctx.doc, ctx.cfg, corners))
    first = _limits(ctx, where, correlations=False, only=_placing(ctx.recipe))
    s0, ds0, found = _meet(first, ctx.recipe, s0, ds0, found)
    robust = robust_track(f.t, s0, found, selected, h)
    robust = replace(robust, outliers=robust.outliers | (first_outliers & found))
    smoothed, smoothed_delta, speed = _robust_rate(f.t, s0, ds0, found, selected, robust, given=False)
    smooth = np.isfinite(speed.s0) & found
    s0 = np.where(smooth, smoothed, s0)
    ds0 = np.where(smooth & ~robust.outliers, np.minimum(ds0, smoothed_delta), ds0)
    ds0 = np.where(smooth & robust.outliers, smoothed_delta, ds0)
    return s0, ds0, found, speed, robust


def run(doc: Document, settings: Settings | Mapping[str, Any] | None) -> tuple[Extraction, _State]:
    """The extraction of a field document (:func:`extract`) and the state that further checks of
    it reuse: the track placed (:func:`_place`), every side's limits at the frames where they can
    be had, a front's inner structure handled (:func:`_layers`), the document's tree and its
    ``extraction`` record (:func:`_info`)."""
    from ..bodies import for_document

    body = for_document(doc)
    recipe = recipe_for(body)
    balance = bulk_balance(body)  # a model's bulk equation that the fits cannot give says so first
    cfg = Settings.of(settings).resolve(recipe)
    ladder = cfg.ladder(recipe)
    f = doc.fields
    selected = _selected(cfg, f.t.shape[0])
    sides = [label for label in SIDES if not _is_reservoir(doc, label) and label != _void(doc)]
    ctx = _Context(doc, cfg, ladder, recipe, sides, selected)
    placed = _place(ctx)
    s0, ds0, speed = placed.s0, placed.ds0, placed.speed
    corners = second_corners(f.s, f.X, s0, recipe.kink_order)
    stops = _stops(doc, cfg, corners)
    where = _Where(s0, ds0, placed.found, stops)
    limits, frames, reasons = _limits(ctx, where, near_end=placed.near_end)
    layer = None
    if cfg.adaptive and "sigma" in recipe.scalars and f.sigma is not None and limits:
        # a front with inner structure: move the windows out of the layer, or widen δ over it
        limits, frames, reasons, layer = _layers(ctx, where, (limits, frames, reasons), speed)
    acceleration = _complete_second(limits, recipe, speed, frames)

    values = {
        side: {name: (lim["value"], lim["delta"], lim.get("correlation")) for name, lim in named.items()}
        for side, named in limits.items()
    }
    speeds = (speed.s0_dot[frames], speed.delta[frames])
    tree = _tree(doc, body, recipe, frames, s0[frames], ds0[frames], *speeds, values)
    assert body.document.fields["jump"].block is not None  # every body's document has a jump block
    if acceleration["written"] and "s0_ddot" in body.document.fields["jump"].block.fields:
        # (written: the track's fits gave s0_ddot, and with it its uncertainty)
        assert speed.s0_ddot is not None
        assert speed.ddelta is not None
        tree["jump"]["s0_ddot"] = speed.s0_ddot[frames]
        tree["jump"]["uncertainty"]["s0_ddot"] = speed.ddelta[frames]
    info = _info(ctx, balance, frames, placed, limits, corners, stops)
    if recipe.second:
        info["acceleration"] = acceleration
    skipped = {k: int(v.sum()) for k, v in reasons.items() if v.any()}
    if skipped:  # left out when empty: NPZ has no empty groups, and every container reads the same
        info["frames"]["skipped_because"] = skipped
    info["diagnostics"] = _run_diagnostics(ctx, placed, limits, reasons, stops, layer)
    if getattr(doc, "recorder", None):
        info["recorder"] = doc.recorder
    tree["extraction"] = info
    state = _State(cfg, recipe, ladder, limits, s0, stops)
    return Extraction(tree, info, frames), state


def _info(
    ctx: _Context,
    balance: Any,
    frames: np.ndarray,
    placed: _Placed,
    limits: _Limits,
    corners: tuple[np.ndarray, np.ndarray],
    stops: dict[str, np.ndarray],
) -> dict[str, Any]:
    """The ``extraction`` record of :func:`run` but for its acceleration, skipped frames,
    diagnostics and recorder: the settings, the frames, the resolution, the track, the adaptive
    choices and the bulk momentum residuals."""
    doc, cfg, ladder, recipe, selected = ctx.doc, ctx.cfg, ctx.ladder, ctx.recipe, ctx.selected
    f = doc.fields
    m = f.t.shape[0]
    s0, speed, robust = placed.s0, placed.speed, placed.robust
    # the bulk balance's time fits at the used frames, for both sides (those of the limits' time
    # derivatives where they are the same)
    derived = {
        lim["source"]: (lim["fits"].src.values, lim["fits"].src.alt)
        for side in limits.values()
        for lim in side.values()
        if "fits" in lim
    }
    weights = time_weights(doc, balance, cfg, frames, derived)
    return {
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
        # the node spacing in s: the length on which measured positions are judged (docs/reference/spec.md §9)
        "resolution": {"h": _spacing(f.s), "nodes": int(f.s.size)},
        "track": {
            "method": placed.method,
            "s0": s0[frames].tolist(),
            "uncertainty": placed.ds0[frames].tolist(),
            "s0_dot_mean": float(np.mean(speed.s0_dot[frames])),
            "speed": speed.describe(frames),
            # frames of the record where the locator jumped to another feature (their samples)
            "outliers": frames[robust.outliers[frames]].tolist(),
            "outlier_samples": np.flatnonzero(robust.outliers[frames]).tolist(),
            "segments": _segments(robust.segment, frames),
        },
        "adaptive": {
            side: {name: _record(lim, ladder) for name, lim in limits[side].items()} for side in limits
        },
        "bulk_momentum": {
            side: _bulk_record(
                doc, balance, cfg, side, frames, s0, limits[side]["X_s"], ladder, corners, stops, weights
            )
            for side in limits
        },
    }


def _run_diagnostics(
    ctx: _Context,
    placed: _Placed,
    limits: _Limits,
    reasons: dict[str, np.ndarray],
    stops: dict[str, np.ndarray],
    layer: dict[str, Any] | None,
) -> dict[str, Any]:
    """The diagnostics of :func:`run`'s record (:func:`_diagnostics`), with what a layer, a
    stretched body and frames near an end add to them."""
    doc, selected = ctx.doc, ctx.selected
    f = doc.fields
    diagnostics = _diagnostics(limits, ctx.ladder, ctx.cfg, stops, placed.s0, _spacing(f.s))
    if layer is not None:
        diagnostics["layer"] = layer
        diagnostics["messages"].append(layer["reason"])
        diagnostics["settled"] &= layer["resolved"]
    stretched = _stretch_hint(doc, limits)
    if stretched:
        diagnostics["messages"].append(stretched)
    if reasons[NEAR_END].any():
        near_end = placed.near_end
        assert near_end is not None  # only the tracker's result gives frames near an end
        diagnostics["messages"].append(near_end_message(near_end, selected[reasons[NEAR_END]], f.s))
    return diagnostics


def _limits(
    ctx: _Context,
    where: _Where,
    correlations: bool = True,
    near_end: TrackResult | None = None,
    least_gaps: dict[str, int] | None = None,
    only: tuple[str, ...] = (),
) -> tuple[_Limits, np.ndarray, dict[str, np.ndarray]]:
    """Every side's limits at the frames where they can be had: (limits, frames, reasons); with
    ``correlations``, also the correlation of each vector limit's error (and the further limits
    of :func:`second_limits`, which decide no frame). ``near_end``: the
    tracker's result, which tells frames whose discontinuity is too near an end of the body;
    ``least_gaps``: per side, the smallest gap the adaptive choice may take (beyond a layer);
    ``only``: the limits wanted, where not all (:func:`_only`; the frames are those of all)."""
    doc, cfg, ladder, recipe, selected = ctx.doc, ctx.cfg, ctx.ladder, ctx.recipe, ctx.selected
    s0, ds0, stops = where.s0, where.ds0, where.stops
    f = doc.fields
    m = f.t.shape[0]
    swept = _swept(s0, cfg)
    nodes = _reach(f.s, s0, cfg, ladder, selected)
    sources, plan = _sources(doc, recipe, cfg, second=correlations, nodes=nodes)
    # a source fitted off-centre at the record's ends: the interval its shifted windows sweep
    sources = {
        k: replace(v, span=_swept(s0, cfg, shifted=True)) if v.shifted else v for k, v in sources.items()
    }
    no_kink, no_time = _unplaced(sources, where, swept, selected)
    if only:
        sources, plan = _only(sources, plan, only)
    candidates = selected[~no_kink & ~no_time]
    limits: _Limits = {}
    missing = np.zeros(candidates.size, dtype=bool)
    if candidates.size:
        for side in ctx.sides:
            limits[side] = _side(
                sources,
                plan,
                side,
                candidates,
                s0,
                swept,
                ds0,
                ladder,
                cfg,
                stops[side],
                correlations,
                (least_gaps or {}).get(side, 0),
            )
            for name, lim in limits[side].items():
                if name not in recipe.second:
                    missing |= lim["missing"]
    no_space = np.zeros(selected.size, dtype=bool)
    no_space[np.searchsorted(selected, candidates[missing])] = True
    near = np.zeros(selected.size, dtype=bool)
    if near_end is not None and near_end.near_end is not None:
        near = no_kink & np.isfinite(near_end.near_end[selected])
    reasons = {
        "no discontinuity found": no_kink & ~near,
        NEAR_END: near,
        "time window does not fit": no_time,
        "space window does not fit": no_space,
    }
    use = ~(no_kink | no_time | no_space)
    frames = selected[use]
    if frames.size == 0:
        text = _no_frame_message(reasons, selected, cfg, m, f.s.shape[0])
        if near.any():
            assert near_end is not None
            text += "; " + near_end_message(near_end, selected[near], f.s)
        raise JumpcheckError(text, field="fields")
    _keep(limits, ~missing, frames, recipe)
    return limits, frames, reasons


def _unplaced(
    sources: dict[_Key, _Source], where: _Where, swept: tuple[np.ndarray, np.ndarray], selected: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Of the ``selected`` frames, those where no discontinuity was found, and of the others those
    whose time window does not fit (a time-derived field is NaN there: the fields are finite;
    a shifted source's windows fit in every frame)."""
    time_ok = np.ones(where.s0.shape[0], dtype=bool)
    for src in sources.values():
        if src.swept and not src.shifted:
            time_ok &= np.isfinite(swept[0]) & np.isfinite(src.values[:, 0, 0])
    no_kink = ~where.found[selected]
    return no_kink, ~no_kink & ~time_ok[selected]


#: what a limit records per candidate frame (kept only at the frames used)
_PER_FRAME = (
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
)


def _keep(limits: _Limits, keep: np.ndarray, frames: np.ndarray, recipe: Recipe) -> None:
    """Keep, in place, each limit's per-frame records at the candidate frames ``keep`` (those that
    are ``frames``); a further limit that some kept frame lacks is marked incomplete."""
    for named in limits.values():
        for name, lim in named.items():
            if name in recipe.second:
                lim["incomplete"] = bool(lim["missing"][keep].any())
            if "correlation" in lim:
                lim["correlation"] = lim["correlation"][keep]
            for key in _PER_FRAME:
                lim[key] = lim[key][keep]
            lim["frames"] = frames


def _complete_second(limits: _Limits, recipe: Recipe, speed: Speed, frames: np.ndarray) -> dict[str, Any]:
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


#: the reason for frames where no window beyond a layer fits (the others were resolved)
BEYOND_LAYER = "no window beyond the layer fits"
#: a layer is resolved when windows beyond it fit in at least this fraction of the frames
RESOLVED = 0.5


def _layers(
    ctx: _Context, where: _Where, first: tuple[_Limits, np.ndarray, dict[str, np.ndarray]], speed: Speed
) -> tuple[_Limits, np.ndarray, dict[str, np.ndarray], dict[str, Any] | None]:
    """Fronts with inner structure (:mod:`._layer`): where a side's tension is intermittent at the
    node scale next to the front and its limits were taken inside that layer, extract again with
    gaps beyond it; where no window beyond it fits in enough frames, widen the tension's δ to the
    pulses' jitter over each frame's window (so that the checks are inconclusive, not failed).
    ``first``: the limits, frames and reasons of :func:`_limits` at ``where``. Returns (limits,
    frames, reasons, the layer's record or None)."""
    limits, frames, reasons = first
    gaps = np.array(ctx.ladder.gaps)
    layered, beyond = _detect_layers(ctx.doc, ctx.recipe, limits, frames, where.s0, speed, gaps)
    if not layered:
        return limits, frames, reasons, None
    least, unresolved = _least_gaps(layered, beyond, gaps)
    moved: dict[str, int] = {}
    frames_before = frames
    if least:
        second: tuple[_Limits, np.ndarray, dict[str, np.ndarray]] | None
        try:
            second = _limits(replace(ctx, selected=frames), where, least_gaps=least)
        except JumpcheckError:
            second = None
        if second is not None and second[1].size >= RESOLVED * frames.size:
            limits, kept = second[0], second[1]
            lost = np.isin(ctx.selected, frames) & ~np.isin(ctx.selected, kept)
            reasons = {**reasons, BEYOND_LAYER: lost}
            moved = {side: int(kept.size) for side in least}
            frames = kept
    record = _layer_record(limits, ctx.ladder, layered, beyond, least, unresolved, moved, frames_before.size)
    return limits, frames, reasons, record


def _detect_layers(
    doc: Document,
    recipe: Recipe,
    limits: _Limits,
    frames: np.ndarray,
    s0: np.ndarray,
    speed: Speed,
    gaps: np.ndarray,
) -> tuple[dict[str, _layer.Profile], dict[str, str]]:
    """The sides of :func:`_layers` whose tension next to the front is intermittent at the node
    scale (their profiles, :func:`._layer.profile`), and of those, the ones whose windows lie
    beyond the layer already (with what to say of them)."""
    f = doc.fields
    h = _spacing(f.s)
    coords = f.s_sigma if f.s_sigma is not None else f.s
    mu = getattr(doc.params, "mu", None)
    mu = float(np.median(np.asarray(mu, dtype=float))) if mu is not None else 0.0
    flux = mu * float(np.nanmedian(speed.s0_dot[frames])) ** 2 if frames.size else 0.0
    layered: dict[str, _layer.Profile] = {}
    beyond: dict[str, str] = {}
    for side in limits:
        prof = _layer.profile(coords, f.sigma, s0[frames], side, h, abs(flux), frames)
        if not prof.detected:
            continue
        # (the further limits of acceleration_compatibility decide nothing here)
        used = min(
            int(gaps[lim["gap"]].min()) for name, lim in limits[side].items() if name not in recipe.second
        )
        if np.isfinite(prof.thickness) and used >= prof.thickness:
            beyond[side] = f"{side} side: its windows lie beyond it already (gaps of {used} nodes or more)"
        layered[side] = prof
    return layered, beyond


def _least_gaps(
    layered: dict[str, _layer.Profile], beyond: dict[str, str], gaps: np.ndarray
) -> tuple[dict[str, int], set[str]]:
    """Per side whose limits were taken inside its layer, the smallest gap of the ladder that
    clears the layer; and the sides where none does (for which the least gap only leaves out
    the link being picked up)."""
    least: dict[str, int] = {}
    unresolved: set[str] = set()
    for side in (side for side in layered if side not in beyond):
        thick = layered[side].thickness
        larger = gaps[gaps >= thick] if np.isfinite(thick) else gaps[:0]
        if larger.size:
            least[side] = int(larger[0])
        else:
            # no gap clears it: at least the link being picked up, whose tension is low in the
            # time mean too, is left out (the pulses beyond average out over the record)
            least[side] = int(gaps[gaps >= _layer.LEAST][0]) if (gaps >= _layer.LEAST).any() else 0
            unresolved.add(side)
    return least, unresolved


def _layer_record(
    limits: _Limits,
    ladder: _adapt.Ladder,
    layered: dict[str, _layer.Profile],
    beyond: dict[str, str],
    least: dict[str, int],
    unresolved: set[str],
    moved: dict[str, int],
    before: int,
) -> dict[str, Any]:
    """The layer's record of :func:`_layers` (``before``: the frames used before the limits were
    taken beyond it); a side whose limits stay inside its layer has its tension's δ widened
    (:func:`_widen`) in ``limits``, in place."""
    quantities, parts = [], []
    resolved = True
    thickness = 0.0
    for side, prof in layered.items():
        thick = prof.thickness
        size = f"{thick:.0f} nodes" if np.isfinite(thick) else f"more than {prof.reach} nodes"
        thickness = max(thickness, thick if np.isfinite(thick) else float(prof.reach))
        peak = float(np.nanmax(prof.relative()[: prof.reach + 1]))
        what = (
            f"{side} side: the tension within {size} of the front is intermittent at the node scale "
            f"(its frame-to-frame jitter up to {peak:.2g} of its scale {prof.scale:.3g}: a discrete "
            "chain's front takes up or lays down one link at a time, each sending a tension pulse; "
            "at a pick-up they lie about sqrt(EA/(mu v²)) links apart)"
        )
        if side in beyond:
            parts.append(f"{what}; {beyond[side].split(': ', 1)[1]}")
            continue
        quantities += [f"{side}.{name}" for name in limits[side]]
        if side in moved and side not in unresolved:
            parts.append(
                f"{what}; the limits are taken beyond it, with gaps of at least {least[side]} nodes, "
                f"in {moved[side]} of {before} frames (in the others no such window fits)"
            )
            continue
        resolved = False
        _widen(limits[side], prof, ladder)
        out = (
            f" (gaps of at least {least[side]} nodes leave out the link being picked up)"
            if side in moved
            else ""
        )
        parts.append(
            f"{what}; no window beyond it fits in enough frames{out}: the tension's δ is widened to "
            "the pulses' jitter over each window, so the checks that use it cannot pass or fail; a "
            "longer body beyond the front, or a tolerance as wide as the pulses, would resolve it"
        )
    return {
        "detected": True,
        "resolved": resolved,
        "thickness_nodes": float(thickness),
        "quantities": quantities,
        "reason": "front with inner structure (a layer): " + "; ".join(parts),
    }


def _widen(named: dict[str, dict[str, Any]], prof: _layer.Profile, ladder: _adapt.Ladder) -> None:
    """Widen, in place, the δ of a side's tension to the largest jitter of the raw tension over the
    distances each frame's window spans (from its gap to its far end), in quadrature."""
    lim = named.get("sigma")
    if lim is None:
        return
    gap = np.array(ladder.gaps)[lim["gap"]]
    reach = gap + np.array(ladder.windows)[lim["window"]]
    jitter = np.nan_to_num(prof.jitter, nan=0.0)
    # the largest jitter from each distance out to each farther one: a running maximum per row
    J = jitter.size
    span = np.zeros(gap.size)
    for g in np.unique(gap):
        rows = gap == g
        tail = np.maximum.accumulate(jitter[min(int(g), J - 1) :])
        span[rows] = tail[np.clip(reach[rows] - int(g) - 1, 0, tail.size - 1)]
    lim["delta"] = np.hypot(lim["delta"], span[:, None])
    lim["layer"] = span[:, None]


def _segments(segment: np.ndarray, frames: np.ndarray) -> list[list[int]]:
    """The track's segments as [first, last] frames of the record (of the used frames)."""
    seg = segment[frames]
    out = []
    for k in np.unique(seg[seg >= 0]):
        here = frames[seg == k]
        out.append([int(here[0]), int(here[-1])])
    return out


def _robust_rate(
    t: np.ndarray,
    s0: np.ndarray,
    ds0: np.ndarray,
    found: np.ndarray,
    selected: np.ndarray,
    robust: Robust,
    *,
    given: bool,
) -> tuple[np.ndarray, np.ndarray, Speed]:
    """The track's speed fitted segment by segment over its inliers (:mod:`._robust`), the outliers
    placed on the fitted track: (s0, δs0, Speed). A given track keeps its own s0 but at outliers;
    a located one takes the fitted s0."""
    inliers = found & ~robust.outliers
    segments = range(int(robust.segment.max()) + 1) if (robust.segment >= 0).any() else [None]
    speed = None
    for k in segments:
        mask = inliers if k is None else inliers & (robust.segment == k)
        part = rate(t, s0, ds0, mask, selected, given=given)
        if speed is None:
            speed = part
            continue
        here = mask & np.isfinite(part.s0_dot)
        merged = {
            name: np.where(here, getattr(part, name), getattr(speed, name))
            for name in ("s0_dot", "delta", "s0", "s0_delta", "half", "degree", "s0_ddot", "ddelta")
            if getattr(speed, name) is not None
        }
        speed = replace(speed, **merged, noise=max(speed.noise, part.noise))
    assert speed is not None  # there is at least one segment
    fitted, fitted_delta, s0_dot, delta = place_outliers(
        t, robust, speed.s0, speed.s0_delta, speed.s0_dot, speed.delta
    )
    speed = replace(speed, s0_dot=s0_dot, delta=delta, s0=fitted, s0_delta=fitted_delta)
    if given:
        flagged = robust.outliers & np.isfinite(fitted)
        return np.where(flagged, fitted, s0), np.where(flagged, fitted_delta, ds0), speed
    return fitted, fitted_delta, speed


def _meet(
    first: tuple[_Limits, np.ndarray, dict[str, np.ndarray]],
    recipe: Recipe,
    s0: np.ndarray,
    ds0: np.ndarray,
    found: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the two sides' fitted curves meet, from one pass of limits: s0 moves by
    ``u = -[[D]]·[[D']] / |[[D']]|²``, D the derivative below the one that jumps (X for a
    string's kink, X_s for an elastica's contact); its uncertainty is ``|δ[[D]]| / |[[D']]|``.
    Frames the pass did not reach (their time windows did not fit) keep the tracker's s0."""
    limits, frames, _ = first
    placing = _placing(recipe)
    if not placing:
        return s0, ds0, found  # the document has no limit to place it by: the tracker's s0 stays
    below, jumping = placing
    jump = {name: limits["plus"][name]["value"] - limits["minus"][name]["value"] for name in (below, jumping)}
    spread = np.hypot(limits["plus"][below]["delta"], limits["minus"][below]["delta"])
    size2 = np.einsum("fc,fc->f", jump[jumping], jump[jumping])
    ok = size2 > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        u = -np.einsum("fc,fc->f", jump[below], jump[jumping]) / size2
        delta = np.linalg.norm(spread, axis=1) / np.sqrt(size2)
    s0, ds0, found = s0.copy(), ds0.copy(), found.copy()
    moved = ok & np.isfinite(u)
    s0[frames] = np.where(moved, limits["plus"][below]["s0"] + u, s0[frames])
    ds0[frames] = np.where(moved, delta, ds0[frames])
    return s0, ds0, found


def _placing(recipe: Recipe) -> tuple[str, ...]:
    """The limits :func:`_meet` places the discontinuity by: the derivative below the one that
    jumps and the one that jumps (X and X_s for a string's kink), or none."""
    names = {ks: name for name, (kt, ks) in recipe.limits.items() if kt == 0}
    if recipe.kink_order not in names or recipe.kink_order - 1 not in names:
        return ()
    return names[recipe.kink_order - 1], names[recipe.kink_order]


def _only(
    sources: dict[_Key, _Source], plan: _Plan, names: tuple[str, ...]
) -> tuple[dict[_Key, _Source], _Plan]:
    """The sources and plan of a pass that needs the limits ``names`` only, and the frames they
    can be had at: every limit fitted with one of them (the same nodes, windows and values, so
    the same frames where a window fits) is left out; a limit fitted otherwise stays, for the
    frames it decides."""

    wanted = {_fitted_with(sources[plan[name][0]]) for name in names}
    kept = {
        name: entry
        for name, entry in plan.items()
        if name in names or _fitted_with(sources[entry[0]]) not in wanted
    }
    keys = {key for key, _ in kept.values()}
    return {key: src for key, src in sources.items() if key in keys}, kept


#: the reason for frames whose discontinuity the tracker sees too near an end for its windows
NEAR_END = "discontinuity too near an end"


def near_end_message(near: TrackResult, frames: np.ndarray, s: np.ndarray) -> str:
    """What the tracker saw in ``frames`` (its :class:`~._track.TrackResult` ``near``): how far the
    discontinuity is from which end, what its windows need, and what would fit."""
    assert near.near_end is not None  # the tracker saw frames near an end
    assert near.at_start is not None
    parts = []
    for start in (True, False):
        here = frames[near.at_start[frames] == start]
        if not here.size:
            continue
        d = near.near_end[here]
        lo, hi = int(np.nanmin(d)), int(np.nanmax(d))
        end = f"the end s = {float(s[0] if start else s[-1]):.6g}"
        span = f"{lo}" if lo == hi else f"{lo}-{hi}"
        # a fit of degree 2 needs 4 nodes; the gap and the corner node itself come first
        fits = hi - 1
        hint = (
            f"--gap 1 --window {fits} would fit where it is {hi} nodes away (as would track.s0)"
            if fits >= 5
            else "no window fits there: give track.s0, or leave those frames out (--frames)"
        )
        parts.append(
            f"in {here.size} frames ({int(here[0])}-{int(here[-1])}) the discontinuity is {span} nodes "
            f"from {end}, too near it for the tracker's windows, which need {near.needs} nodes on "
            f"each side (gap + window); {hint}"
        )
    return "; ".join(parts)


def _no_frame_message(
    reasons: dict[str, np.ndarray], selected: np.ndarray, cfg: Settings, m: int, n: int
) -> str:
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
    if NEAR_END in counts and "no discontinuity found" not in counts:
        hints.append("give track.s0, or frames where the discontinuity is away from the ends")
    text = f"no frame where the windows fit ({why}; record of {m} frames, {n} nodes)"
    return text + (": " + "; ".join(hints) if hints else "")


def _stops(doc: Document, cfg: Settings, corners: tuple[np.ndarray, np.ndarray]) -> dict[str, np.ndarray]:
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
    sources: dict[_Key, _Source],
    plan: _Plan,
    side: str,
    candidates: np.ndarray,
    s0_all: np.ndarray,
    swept: tuple[np.ndarray, np.ndarray],
    ds0_all: np.ndarray,
    ladder: _adapt.Ladder,
    cfg: Settings,
    stop_all: np.ndarray,
    correlations: bool = True,
    least_gap: int = 0,
) -> dict[str, dict[str, Any]]:
    """Each limit of one side at the candidate frames: value, δ and its parts, the choices."""
    s0 = s0_all[candidates]
    stop = stop_all[candidates]
    assert cfg.block is not None  # resolved settings
    block_id = _adapt.blocks_of(candidates.size, cfg.block)
    nb = int(block_id[-1]) + 1
    # chunks of whole blocks keep the scan's memory bounded: the default ladder's 128 frames, or
    # as many more as a smaller ladder's fewer windows hold in the same memory (fewer calls)
    windows = len(ladder.gaps) * len(ladder.windows)
    chunk_frames = min(
        CHUNK_FRAMES * len(_adapt.GAPS) * len(_adapt.WINDOWS) // windows, CHUNK_GROWTH * CHUNK_FRAMES
    )
    per_chunk = max(1, chunk_frames // max(cfg.block, 1))
    chunk_of = block_id // per_chunk
    shared = _shared(sources, plan)
    out: dict[str, dict[str, Any]] = {}
    for name in plan:
        out[name] = {k: [] for k in _CHOICE_PARTS}
        out[name].update(
            settled=np.zeros(nb, dtype=bool),
            confirmed=np.zeros(nb, dtype=bool),
            dominant=np.empty(nb, dtype=object),
        )
    for chunk in np.unique(chunk_of):
        sel = chunk_of == chunk
        for group in shared:
            _scan_chunk(
                sources,
                plan,
                group,
                out,
                side,
                candidates[sel],
                s0[sel],
                stop[sel],
                swept,
                ladder,
                block_id[sel],
                least_gap,
            )
    for rec in out.values():  # each limit's choices, joined over the chunks
        rec.update({part: np.concatenate(rec[part]) for part in _CHOICE_PARTS})
    caches = _shared_refits(out, plan)
    for name, (key, ks) in plan.items():
        _finish(
            out[name],
            sources[key],
            key,
            ks,
            side,
            candidates,
            s0,
            stop,
            swept,
            ds0_all[candidates],
            ladder,
            cfg,
            block_id,
            correlations,
            caches.pop(name, None),
        )
        out[name]["fits"].cache = None  # (the refits go with the last limit that shares them)
    return out


def _shared_refits(out: dict[str, dict[str, Any]], plan: _Plan) -> dict[str, dict[Any, Polynomials]]:
    """Per limit that made the same choices in every frame as another limit of its source (with
    every setting given, all of them do): the cache of refits they share (:class:`_Chosen`), so
    that each refit is made once. Limits that chose otherwise keep no refits (memory)."""
    alike: dict[tuple[Any, ...], list[str]] = {}
    for name, (key, _) in plan.items():
        rec = out[name]
        choice = tuple(rec[part].tobytes() for part in ("gap", "window", "degree", "missing"))
        alike.setdefault((key, *choice), []).append(name)
    caches: dict[str, dict[Any, Polynomials]] = {}
    for names in alike.values():
        if len(names) > 1:
            shared: dict[Any, Polynomials] = {}
            caches.update(dict.fromkeys(names, shared))
    return caches


#: what the choice gives per frame of a limit
_CHOICE_PARTS = ("value", "noise", "truncation", "plateau", "gap", "window", "degree", "missing")


def _at_nodes(src: _Source, frames: np.ndarray, nodes: slice) -> np.ndarray:
    """A source's values at ``frames`` and the nodes ``nodes`` (of the body), (F, n', c)."""
    start = (nodes.start or 0) - src.node0
    stop = None if nodes.stop is None else nodes.stop - src.node0
    return src.values[frames, start:stop]


def _fitted_with(src: _Source) -> tuple[int, bool, bool]:
    """What the sources fitted together share (:func:`_shared`): the nodes, and whether the
    windows start beyond the swept interval and are shifted at the record's ends."""
    return id(src.coords), src.swept, src.shifted


def _shared(sources: dict[_Key, _Source], plan: _Plan) -> list[_Group]:
    """The sources on the same nodes and windows (positions and given velocities), fitted
    together: per group (its first source, its keys, each key's slice of the components, the
    s-derivative orders wanted, and per order the components wanted)."""
    groups: dict[tuple[int, bool, bool], list[_Key]] = {}
    for key, src in sources.items():
        groups.setdefault(_fitted_with(src), []).append(key)
    shared = []
    for keys in groups.values():
        sizes = [sources[k].values.shape[2] for k in keys]
        bounds = np.concatenate([[0], np.cumsum(sizes)])
        slices = {k: slice(int(a), int(b)) for k, a, b in zip(keys, bounds[:-1], bounds[1:], strict=True)}
        orders = sorted({ks for key, ks in plan.values() if key in slices})
        # an order is estimated only for the components of the limits that want it
        components = {
            ks: np.concatenate(
                [np.arange(slices[k].start, slices[k].stop) for k in keys if (k, ks) in plan.values()]
            )
            for ks in orders
        }
        shared.append((sources[keys[0]], keys, slices, orders, components))
    return shared


def _scan_chunk(
    sources: dict[_Key, _Source],
    plan: _Plan,
    group: _Group,
    out: dict[str, dict[str, Any]],
    side: str,
    frames: np.ndarray,
    s0: np.ndarray,
    stop: np.ndarray,
    swept: tuple[np.ndarray, np.ndarray],
    ladder: _adapt.Ladder,
    bid: np.ndarray,
    least_gap: int,
) -> None:
    """Scan one chunk of frames for one group of sources and append, per limit, its choice."""
    src, keys, slices, orders, components = group
    offset = bid[0]
    bid = bid - offset
    span = src.span or swept
    lo, hi = (span[0][frames], span[1][frames]) if src.swept else (s0, s0)
    # only what can fit in some frame of the chunk is scanned
    room = _adapt.reach(src.coords, lo, hi, side, stop)
    part, gap_at, window_at = ladder.trim(room, least_gap)
    same = src.reach is not None and all(sources[k].reach == src.reach for k in keys)
    reach = src.reach if same else slice(None)
    assert reach is not None  # (same: src.reach is a slice)
    if len(keys) == 1:
        values, at, first = src.values, frames, src.node0
    else:  # the chunk's frames of the fields fitted together, at the nodes a window can read
        first = reach.start or 0
        values = np.concatenate([_at_nodes(sources[k], frames, reach) for k in keys], axis=2)
        at = np.arange(frames.size)
    scans = _adapt.scan(src.coords, values, at, s0, lo, hi, side, orders, part, stop, components, first)
    for ks in orders:
        # each limit's components among those scanned for the order
        place = {int(c): i for i, c in enumerate(components[ks])}
        wanted = {
            name: slice(place[slices[key].start], place[slices[key].stop - 1] + 1)
            for name, (key, k) in plan.items()
            if key in slices and k == ks
        }
        for name, choice in _adapt.choose(scans[ks], part, bid, wanted).items():
            rec = out[name]
            choice = replace(choice, gap=gap_at[choice.gap], window=window_at[choice.window])
            for part_name in _CHOICE_PARTS:
                rec[part_name].append(getattr(choice, part_name))
            rec["settled"][offset : offset + choice.settled.size] = choice.settled
            rec["confirmed"][offset : offset + choice.settled.size] = choice.confirmed
            rec["dominant"][offset : offset + choice.dominant.size] = choice.dominant


def _finish(
    rec: dict[str, Any],
    src: _Source,
    key: _Key,
    ks: int,
    side: str,
    candidates: np.ndarray,
    s0: np.ndarray,
    stop: np.ndarray,
    swept: tuple[np.ndarray, np.ndarray],
    ds0: np.ndarray,
    ladder: _adapt.Ladder,
    cfg: Settings,
    block_id: np.ndarray,
    correlations: bool,
    cache: dict[Any, Polynomials] | None = None,
) -> None:
    """One limit's record completed (its choices joined over the chunks): blended across blocks,
    and δ with its parts (and, with ``correlations``, the correlation of a vector's error);
    ``cache`` holds the refits it shares with limits of its source that chose alike."""
    nb = int(block_id[-1]) + 1
    span = src.span or swept
    lo, hi = (span[0][candidates], span[1][candidates]) if src.swept else (s0, s0)
    fits = _Chosen(src, candidates, s0, lo, hi, side, ladder, rec, stop, cache)
    # the own block's choice in every frame; near a block's edges the estimate and its error
    # parts are blended with the neighbouring block's choice (a partition of unity), so that
    # the limit does not step where the choice changes
    own = rec["value"]
    if cfg.adaptive and nb > 1:
        _blend(rec, fits, ks, block_id)
    # the uncertainty of s0 moves the limit by the next derivative times δs0 (and a vector's
    # truncation has the direction of the change to the next degree, from the same windows)
    vector = correlations and rec["value"].shape[1] > 1
    if vector:
        next_derivative, raised = fits.next_and_raised(ks)
    else:
        next_derivative = fits.derivative(ks + 1)
    rec["track"] = np.abs(next_derivative) * ds0[:, None]
    rec["time"] = np.zeros_like(rec["value"])
    if src.swept:
        alt = fits.derivative(ks, values=src.alt)
        rec["time"] = np.sqrt(_adapt.systematic2(alt - own, block_id))
        if src.shifted:  # an off-centre time fit errs more than its block's: its own change
            rec["time"] = np.maximum(rec["time"], np.abs(alt - own))
    rec["delta"] = np.sqrt(
        rec["noise"] ** 2
        + rec["truncation"] ** 2
        + rec["plateau"] ** 2
        + rec["time"] ** 2
        + rec["track"] ** 2
    )
    if vector:
        # a vector's error has a direction: each part's, from samples of it (see _adapt.correlation)
        directions = {
            "noise": _centred_steps(rec["value"], block_id),
            "truncation": raised - own,
            "plateau": _gap_change(fits, ks, own),
            "time": alt - own if src.swept else np.zeros_like(own),
            "track": next_derivative * ds0[:, None],
        }
        parts = [(rec[part], direction) for part, direction in directions.items()]
        rec["correlation"] = _adapt.correlation(parts, block_id)
    rec.update(
        block=block_id,
        block_of_candidates=block_id,
        candidates=candidates,
        s0=s0,
        source=key,
        order=ks,
        fits=fits,
    )


def blend_weights(block_id: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frame of F, the neighbouring block whose choice is blended in (-1: none) and its weight.

    The weights are the hat functions of the blocks' centres, a partition of unity: a frame
    between the centres c_b and c_b' of two neighbouring blocks gives block b' the weight
    ``|f − c_b| / |c_b' − c_b|`` and its own block the rest, so that at a block's edge both
    choices weigh about half and at its centre the own choice alone; before the first centre and
    after the last the own choice alone."""
    F = block_id.size
    nb = int(block_id[-1]) + 1
    frames = np.arange(F)
    centre = np.bincount(block_id, weights=frames, minlength=nb) / np.maximum(
        np.bincount(block_id, minlength=nb), 1
    )
    c = centre[block_id]
    left = (frames < c) & (block_id > 0)
    right = (frames > c) & (block_id < nb - 1)
    neighbour = np.where(left, block_id - 1, np.where(right, block_id + 1, -1))
    other = centre[np.clip(neighbour, 0, nb - 1)]
    with np.errstate(invalid="ignore", divide="ignore"):
        weight = np.where(neighbour >= 0, np.abs(frames - c) / np.abs(other - c), 0.0)
    return neighbour, np.clip(weight, 0.0, 0.5)


def _blend(rec: dict[str, Any], fits: _Chosen, k: int, block_id: np.ndarray) -> None:
    """Blend, in place, each frame's estimate and error parts with the choice of the neighbouring
    block (its choice at its frame nearest the edge; :func:`blend_weights`), where that choice
    differs and fits in the frame. The error parts are blended as the estimates are (the
    neighbour's at its edge frame): a mixture's error is at most the mixture of the errors."""
    neighbour, weight = blend_weights(block_id)
    F = block_id.size
    frames = np.arange(F)
    first = np.searchsorted(block_id, np.arange(int(block_id[-1]) + 1), side="left")
    last = np.searchsorted(block_id, np.arange(int(block_id[-1]) + 1), side="right") - 1
    # the neighbour's frame nearest the edge: its last frame on the left, its first on the right
    near = np.clip(neighbour, 0, None)
    source = np.where(neighbour < block_id, last[near], first[near])
    source = np.where(neighbour >= 0, source, frames)
    choice = np.stack([rec["gap"], rec["window"], rec["degree"]])
    differs = (
        (neighbour >= 0)
        & (weight > 0)
        & ~rec["missing"]
        & ~rec["missing"][source]
        & (choice[:, source] != choice).any(axis=0)
    )
    rows = np.flatnonzero(differs)
    if not rows.size:
        return
    other = fits.at(k, rows, *(c[source[rows]] for c in choice))
    ok = np.isfinite(other).all(axis=1)
    rows, other = rows[ok], other[ok]
    w = weight[rows, None]
    value = rec["value"].copy()
    value[rows] = (1 - w) * value[rows] + w * other
    rec["value"] = value
    for part in ("noise", "truncation", "plateau"):
        mixed = rec[part].copy()
        mixed[rows] = (1 - w) * mixed[rows] + w * rec[part][source[rows]]
        rec[part] = mixed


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
    """The chosen fit of one limit in every frame, refitted to evaluate it anywhere.

    ``cache`` (shared, while their records are completed, by the limits of one source on one side
    that chose alike: all of them, with every setting given; :func:`_shared_refits`) keeps each
    refit by what it is fitted from (values, gap, window, degree and frames): they fit it once."""

    def __init__(
        self,
        src: _Source,
        frames: np.ndarray,
        s0: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        side: str,
        ladder: _adapt.Ladder,
        rec: dict[str, Any],
        stop: np.ndarray | None = None,
        cache: dict[Any, Polynomials] | None = None,
    ) -> None:
        self.src, self.frames, self.s0, self.lo, self.hi, self.side = src, frames, s0, lo, hi, side
        self.ladder = ladder
        self.stop = stop
        self.gap = np.array(ladder.gaps)[rec["gap"]]
        self.window = np.array(ladder.windows)[rec["window"]]
        self.degree = np.array(ladder.degrees)[rec["degree"]]
        self.missing = rec["missing"]
        self.cache = cache

    @staticmethod
    def _key(values: Field, use: np.ndarray, gap: int, width: int, degree: int) -> tuple[Any, ...]:
        return (id(values), gap, width, degree, use.tobytes())

    def _fit(
        self,
        values: Field,
        use: np.ndarray,
        idx: np.ndarray,
        gap: int,
        degree: int,
        data: np.ndarray | None = None,
        local: Abscissae | None = None,
    ) -> Polynomials:
        """The degree-``degree`` fits of ``values`` over the windows ``idx`` (gap ``gap``) of the
        frames ``use`` (rows of the candidates), from the cache where it holds them; ``data`` and
        ``local``: the values read there and the windows' abscissae, when they are made already."""
        key = self._key(values, use, gap, idx.shape[1], degree)
        if self.cache is not None and key in self.cache:
            return self.cache[key]
        if local is None:
            local = abscissae(self._distance(use, idx))
        if data is None:
            data = gather(values, self.frames[use, None], idx - self.src.node0)
        poly = polynomials(local, data, degree, residuals=False)
        if self.cache is not None:
            self.cache[key] = poly
        return poly

    def _distance(self, use: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """The signed distances from s0 of the nodes ``idx`` of the frames ``use``."""
        sign = 1.0 if self.side == "plus" else -1.0
        return sign * (self.src.coords[idx] - self.s0[use, None])

    def _groups(self, only: np.ndarray | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
        """The frames (not missing; and in ``only``) of each chosen (gap, window, degree)."""
        mask = ~self.missing if only is None else ~self.missing & only
        return groups(np.stack([self.gap, self.window, self.degree]), mask)

    def derivative(self, k: int, at: np.ndarray | None = None, values: Field | None = None) -> np.ndarray:
        """The k-th s-derivative of the chosen fit at ``s0 + at`` (default s0), (F, c)."""
        values = self.src.values if values is None else values
        sign = 1.0 if self.side == "plus" else -1.0
        out = np.full((self.frames.size, values.shape[2]), np.nan)
        for (g, w, p), same in self._groups():
            for start in range(0, same.size, CHUNK_FRAMES * 2):  # memory bounded by chunks of frames
                use = same[start : start + CHUNK_FRAMES * 2]
                lo, hi = self.lo[use], self.hi[use]
                idx, _ = _adapt.windows(self.src.coords, lo, hi, self.side, int(g), int(w))
                poly = self._fit(values, use, idx, int(g), int(p))
                where = None if at is None else sign * at[use]
                out[use] = sign**k * poly.derivatives(k, where)[:, int(p)]
        return out

    def next_and_raised(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``derivative(k + 1)`` and ``variant(k, extra_degree=1)`` together: their fits share
        each window, whose values are read once for both, (F, c) each."""
        values = self.src.values
        sign = 1.0 if self.side == "plus" else -1.0
        step = CHUNK_FRAMES * 2  # derivative()'s chunks of frames, fitted alike
        following, raised = (np.full((self.frames.size, values.shape[2]), np.nan) for _ in range(2))
        for (g, w, p), same in self._groups():
            g, w, p = int(g), int(w), int(p)
            idx, ok = _adapt.windows(self.src.coords, self.lo[same], self.hi[same], self.side, g, w)
            if self.stop is not None:
                ok &= sign * (self.stop[same] - self.src.coords[idx[:, -1]]) > 0
            chunks = [slice(a, a + step) for a in range(0, same.size, step)]
            keys = [self._key(values, same[c], g, w, p) for c in chunks]
            keys.append(self._key(values, same[ok], g, w, p + 1))
            parts: list[tuple[np.ndarray | None, Abscissae | None]] = [(None, None)] * len(chunks)
            kept: tuple[np.ndarray | None, Abscissae | None] = (None, None)
            if not (self.cache is not None and all(key in self.cache for key in keys)):
                # the group's values and abscissae, made once, in parts for each fit
                data = gather(values, self.frames[same, None], idx - self.src.node0)
                r = self._distance(same, idx)
                local = abscissae(r)
                parts = [(data[c], local.part(c, r[c])) for c in chunks]
                kept = (data, local) if ok.all() else (data[ok], local.part(ok, r[ok]))
            for c, part in zip(chunks, parts, strict=True):
                poly = self._fit(values, same[c], idx[c], g, p, *part)
                following[same[c]] = sign ** (k + 1) * poly.derivatives(k + 1)[:, p]
            if ok.any():
                poly = self._fit(values, same[ok], idx[ok], g, p + 1, *kept)
                raised[same[ok]] = sign**k * poly.derivatives(k)[:, p + 1]
        return following, raised

    def at(
        self, k: int, rows: np.ndarray, gap: np.ndarray, window: np.ndarray, degree: np.ndarray
    ) -> np.ndarray:
        """The k-th s-derivative at s0 in the frames ``rows`` of the fits of other choices (ladder
        indices of gap, window and degree per row), (R, c); NaN where such a fit does not fit."""
        values = self.src.values
        sign = 1.0 if self.side == "plus" else -1.0
        ladder = self.ladder
        gaps, widths, degrees = (np.array(v) for v in (ladder.gaps, ladder.windows, ladder.degrees))
        out = np.full((rows.size, values.shape[2]), np.nan)
        for (g, w, p), pick in groups(np.stack([gap, window, degree])):
            use = rows[pick]
            lo, hi = self.lo[use], self.hi[use]
            idx, ok = _adapt.windows(self.src.coords, lo, hi, self.side, int(gaps[g]), int(widths[w]))
            if self.stop is not None:
                ok &= sign * (self.stop[use] - self.src.coords[idx[:, -1]]) > 0
            pick, use, idx = pick[ok], use[ok], idx[ok]
            if not use.size:
                continue
            poly = self._fit(values, use, idx, int(gaps[g]), int(degrees[p]))
            out[pick] = sign**k * poly.derivatives(k)[:, int(degrees[p])]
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
        for (g, w, p), use in self._groups(only):
            moved = int(np.searchsorted(gaps, g)) + gap_step
            if not 0 <= moved < gaps.size:
                continue
            gap = int(gaps[moved])
            idx, ok = _adapt.windows(self.src.coords, self.lo[use], self.hi[use], self.side, gap, int(w))
            if self.stop is not None:
                ok &= sign * (self.stop[use] - self.src.coords[idx[:, -1]]) > 0
            use, idx = use[ok], idx[ok]
            if not use.size:
                continue
            degree = int(p) + extra_degree
            poly = self._fit(values, use, idx, gap, degree)
            out[use] = sign**k * poly.derivatives(k)[:, degree]
        return out


_HINTS = {
    "noise": "a longer window or a lower degree (--window, --degree) would average more of it",
    "truncation": "a shorter window or a higher degree (--window, --degree) would follow the field closer",
    "plateau": "a larger --gap would help, if the body has the nodes",
}


def _diagnostics(
    limits: _Limits,
    ladder: _adapt.Ladder,
    cfg: Settings,
    stops: dict[str, np.ndarray],
    s0: np.ndarray,
    h: float,
) -> dict[str, Any]:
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


#: a steady stretch |X_s| − 1 = ε is hinted at when it exceeds this many times the median δ of
#: |X_s|, in this fraction of the frames at least, within half of ε of its median
STRETCH_DELTAS = 10.0
STRETCH_STEADY = 0.9
#: ... and this much (a stretch below it is within any inextensibility tolerance worth stating)
STRETCH_LEAST = 1e-6


def _stretch_hint(doc: Document, limits: _Limits) -> str | None:
    """For the inextensible string: a sentence when a side's ``|X_s| − 1 = ε`` is steady and well
    beyond its δ (the data are of a stretched body, such as a chain of springs, which the
    inextensible string cannot be: its momentum jump then leaves a residual of order ε times the
    tension), suggesting the extensible string; None otherwise."""
    if doc.body != "string":
        return None
    found = []
    for side, named in limits.items():
        if "X_s" not in named:
            continue
        value, delta = named["X_s"]["value"], named["X_s"]["delta"]
        eps = np.linalg.norm(value, axis=1) - 1.0
        if not eps.size:
            continue
        mid = float(np.median(eps))
        scale = float(np.median(np.linalg.norm(delta, axis=1)))
        steady = np.mean(np.abs(eps - mid) <= 0.5 * abs(mid))
        if abs(mid) > max(STRETCH_DELTAS * scale, STRETCH_LEAST) and steady >= STRETCH_STEADY:
            found.append(
                f"{side} |X_s| − 1 = {mid:.3g} (δ {scale:.2g}, steady in {100 * steady:.0f} % of frames)"
            )
    if not found:
        return None
    return (
        f"{'; '.join(found)}: the body is stretched, which the inextensible string is not "
        "(its momentum jump then leaves a residual of about ε times the tension); if it is a chain "
        'of springs or an elastic string, check it with --model extensible-string (body "model", '
        "params mu and EA)"
    )


def _bulk_record(
    doc: Document,
    balance: Any,
    cfg: Settings,
    side: str,
    frames: np.ndarray,
    s0: np.ndarray,
    tangent: dict[str, Any],
    ladder: _adapt.Ladder,
    corners: tuple[np.ndarray, np.ndarray],
    stops: dict[str, np.ndarray],
    weights: dict[int, TimeWeights],
) -> dict[str, list[Any]]:
    """The bulk momentum residual over the windows of the side's tangent, as plain lists
    (``weights``: the time fits', :func:`._bulk.time_weights`)."""
    choice = (
        np.array(ladder.gaps)[tangent["gap"]],
        np.array(ladder.windows)[tangent["window"]],
        np.array(ladder.degrees)[tangent["degree"]],
    )
    corner = corners[0 if side == "plus" else 1]
    bulk = bulk_momentum(doc, balance, cfg, side, frames, s0, choice, corner, stops[side], weights)
    return {k: v.tolist() for k, v in bulk.items()}


def _record(lim: dict[str, Any], ladder: _adapt.Ladder) -> dict[str, Any]:
    """What was chosen for one limit, block by block, and why: the parts of δ (medians over the
    block's frames) and whether the limit settled (a larger gap confirms it)."""
    frames = lim["frames"]
    # the frames of a block are consecutive (the blocks follow the frames)
    blocks, first, size = np.unique(lim["block"], return_index=True, return_counts=True)
    gaps, windows, degrees = (np.array(v) for v in (ladder.gaps, ladder.windows, ladder.degrees))
    g, w, p = _main_choice(lim, blocks, (gaps.size, windows.size, degrees.size))
    rows: dict[str, list[Any]] = {
        "frames": np.stack([frames[first], frames[first + size - 1]], axis=1).tolist(),
        "gap": gaps[g].tolist(),
        "window": windows[w].tolist(),
        "degree": degrees[p].tolist(),
    }
    for part in ("noise", "truncation", "plateau", "time"):
        rows[part] = _block_medians(np.linalg.norm(lim[part], axis=1), first, size).tolist()
    rows["settled"] = [bool(x) for x in lim["settled"][blocks]]
    rows["confirmed"] = [bool(x) for x in lim["confirmed"][blocks]]
    rows["dominant"] = [str(x) for x in lim["dominant"][blocks]]
    return rows


def _main_choice(
    lim: dict[str, Any], blocks: np.ndarray, shape: tuple[int, int, int]
) -> tuple[np.ndarray, ...]:
    """Per block, the setting most of its frames use (of several, the first in the ladder's
    order of gap, window, degree), as ladder indices (g, w, p)."""
    size = int(np.prod(shape))
    key = np.ravel_multi_index((lim["gap"], lim["window"], lim["degree"]), shape)
    pair, count = np.unique(lim["block"].astype(np.int64) * size + key, return_counts=True)
    where = np.searchsorted(blocks, pair // size)
    # by block, then the most frames, then the ladder's order: each block's first is its choice
    order = np.lexsort((pair, -count, where))
    pick = order[np.searchsorted(where[order], np.arange(blocks.size))]
    return np.unravel_index(pair[pick] % size, shape)


def _block_medians(x: np.ndarray, first: np.ndarray, size: np.ndarray) -> np.ndarray:
    """The median of ``x`` over each run of consecutive entries (``first``, ``size``), as
    ``np.median`` gives it (the mean of the middle two of an even count; NaN if any is NaN)."""
    group = np.repeat(np.arange(first.size), size)
    ranked = x[np.lexsort((x, group))]
    lower = first + (size - 1) // 2
    upper = first + size // 2
    out = (ranked[lower] + ranked[upper]) / 2
    out = np.where(lower == upper, ranked[lower], out)
    nan = np.add.reduceat(np.isnan(x).astype(int), first) > 0 if x.size else np.zeros(0, bool)
    return np.where(nan, np.nan, out)


def _is_reservoir(doc: Document, label: str) -> bool:
    side = getattr(doc, label)
    return side is not None and side.reservoir


def _void(doc: Document) -> str | None:
    """The void side of a field document (no material beyond its end), if any."""
    return next((label for label in SIDES if getattr(getattr(doc, label), "void", False)), None)


def _given(doc: Document, void: str | None) -> str:
    """How a track that is not located was placed: the document's, or a void side's end."""
    if doc.track is not None:
        beyond = f"; nodes beyond it on the void {void} side ignored" if void else ""
        return f"given (track.s0){beyond}"
    return f"the end of the grid (the {void} side is void: the {'last' if void == 'plus' else 'first'} node)"


def _one_sided(doc: Document, label: str) -> dict[str, bool]:
    """The jump document's side without limits: a void one (and whether driven), or a reservoir."""
    side = getattr(doc, label)
    if side is not None and getattr(side, "void", False):
        return {"void": True, **({"driven": True} if side.driven else {})}
    return {"reservoir": True}


def _tree(
    doc: Document,
    body: type[Body],
    recipe: Recipe,
    frames: np.ndarray,
    s0: np.ndarray,
    ds0: np.ndarray,
    s0_dot: np.ndarray,
    ds0_dot: np.ndarray,
    limits: dict[str, dict[str, tuple[np.ndarray, np.ndarray, np.ndarray | None]]],
) -> dict[str, Any]:
    from ..formats._base import TOLERANCE
    from ..formats._spec import as_tree

    blocks = body.document.fields
    params = blocks["params"].block
    assert params is not None  # a document's params are a block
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
            tree[side] = _one_sided(doc, side)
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
        assert blocks["supplies"].block is not None
        declared = as_tree(doc.supplies, blocks["supplies"].block)
        tree["supplies"] = {k: v[frames] if v.shape[0] > 1 else v for k, v in declared.items()}
    if doc.tolerance is not None:
        tree["tolerance"] = as_tree(doc.tolerance, TOLERANCE)
    if getattr(doc, "units", None) is not None:
        tree["units"] = doc.units
    return tree
