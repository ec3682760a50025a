"""Bulk momentum residuals over the one-sided windows: does the simulation solve the body's
equations where the limits come from?

The one-sided limits are only as good as the fields they extrapolate: a
window that straddles a second discontinuity, or fields that do not solve
the bulk equations next to the discontinuity, make them meaningless however
small their δ. For each side and used frame, over the nodes of the window
the tangent ``X_s`` was fitted from, the residual of the bulk momentum balance

- string (bulkmomentum): ``mu X_tt - ∂s(sigma X_s) = mu X_tt - sigma_s X_s - sigma X_ss``,
- elastica (bulkmomentumelastica):
  ``mu X_tt - ∂s(M X_tts - B X_sss + sigma X_s)
  = mu X_tt - M X_ttss + B X_ssss - sigma_s X_s - sigma X_ss``,
- a body derived from a model: the derivation's bulk Euler–Lagrange equation of X
  (``bulk.X``; the extensible string's ``mu X_tt - ∂s(sigma(lambda) X_s / lambda)``), evaluated
  by kernels generated from it with its sensitivities to each jet
  (:meth:`jumpcheck.lagrangian.body.ModelBody.bulk_balance`), which say which jets it needs,

is evaluated, at a few nodes spread over the window, from polynomial fits in s of X, of the node accelerations
``X_tt`` (material time fits of ``X_t``, or of ``X``) and of ``sigma`` (a model's scalar fields),
each of at least the degree its derivatives need. The window is that of the
tangent (its gap and width), moved, as the time-derived limits' windows
are, beyond the nodes the discontinuity sweeps during the time fits, and
ended, as adaptive windows are, short of a second corner. Reported per frame:
the root-mean-square over the window's nodes of ``|r|`` (``residual``), of
the sum of the norms of its terms (``scale``, docs/reference/spec.md §5) and of its uncertainty
(the fits' residual scatter propagated to each term, the change when every
fit gains a degree, and the accelerations' change when the time fits gain
one), and the window's reach from the discontinuity (``length``: the record
check ``bulk_momentum`` weighs the imbalance over it as a force, see
:mod:`jumpcheck.record_checks`). ``straddles`` marks frames whose window, or the
gap before it, holds a second corner (:func:`._track.second_corners`: chords
of a few nodes turning by most of the discontinuity's own turning). Adaptive
windows stop short of such corners; given ones may not. A frame whose
window, so moved, runs off the body (or keeps too few nodes short of a
second corner) has no residual (NaN).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np

from .._types import Document
from . import _adapt
from ._fit import (
    Abscissae,
    TimeDerivative,
    TimeWeights,
    abscissae,
    evaluate_degrees,
    gather,
    groups,
    node_time_derivative,
    polynomials,
    time_weights_at,
)

#: a fitted derivative: its value, statistical standard error and change with one more degree
_Jet: TypeAlias = tuple[np.ndarray, np.ndarray, np.ndarray]

#: nodes of a window the balance is evaluated at (spread over it)
POINTS = 8
#: frames evaluated at once (whole frames of the fields are gathered for them)
FRAMES = 256


def _fit_at(
    values: np.ndarray,
    frames: np.ndarray,
    idx: np.ndarray | None,
    r: np.ndarray | Abscissae,
    at: np.ndarray,
    degree: int,
    orders: Iterable[int],
) -> dict[int, _Jet]:
    """Fits of ``values`` (m, n, c) in the frames ``frames`` (F,) at nodes ``idx`` (F, w)
    (abscissae ``r``, or their :func:`abscissae`; ``idx`` None: the values are the window's
    already, (F, w, c)), of degree ``degree`` and one more, evaluated at ``at`` (F, J): per order
    k, (value, stat, change to the next degree)."""
    y = values if idx is None else gather(values, frames[:, None], idx)
    top = min(degree + 1, y.shape[1] - 1)
    degree = min(degree, top)
    poly = polynomials(r, y, top)
    s2 = poly.s2()
    out = {}
    for k in orders:
        (low, var), (high, _) = evaluate_degrees(poly, k, at, (degree, top))
        out[k] = (low, np.sqrt(var[..., None] * s2[:, None, degree]), high - low)
    return out


@dataclass(frozen=True)
class _Written:
    """The hand-written balance of a built-in body: what it takes, and its terms."""

    elastica: bool

    @property
    def shape(self) -> int:
        """The highest s-derivative of X it takes (from fits of ``fields.X``)."""
        return 4 if self.elastica else 2

    @property
    def rates(self) -> dict[int, tuple[int, ...]]:
        """Time order -> the s-derivatives of that time derivative of X it takes."""
        return {2: (0, 2) if self.elastica else (0,)}

    @property
    def scalars(self) -> dict[str, tuple[int, ...]]:
        return {"sigma": (0, 1)}

    def params(self, doc: Document) -> dict[str, float]:
        names = ("mu", "M", "B") if self.elastica else ("mu",)
        return {name: float(getattr(doc.params, name)[0]) for name in names}

    def evaluate(self, jets: dict[str, _Jet], params: dict[str, float]) -> tuple[Any, Any, Any, Any]:
        """bulkmomentum, bulkmomentumelastica: the residual at each node, its scale (the sum of the
        norms of its terms), the statistical variance per component and the change with a degree."""
        mu = params["mu"]
        X_s, X_ss, X_tt = jets["X_s"], jets["X_ss"], jets["X_tt"]
        sig, sig_s = jets["sigma"], jets["sigma_s"]
        terms = [
            (mu * X_tt[0], mu * X_tt[1], mu * X_tt[2]),
            _product(sig_s, X_s, -1.0),
            _product(sig, X_ss, -1.0),
        ]
        if self.elastica:
            M, B = params["M"], params["B"]
            X_ttss, X_ssss = jets["X_ttss"], jets["X_ssss"]
            terms += [
                (-M * X_ttss[0], M * X_ttss[1], -M * X_ttss[2]),
                (B * X_ssss[0], B * X_ssss[1], B * X_ssss[2]),
            ]
        total = sum(t[0] for t in terms)
        stat2 = sum(t[1] ** 2 for t in terms)
        change = sum(t[2] for t in terms)
        node_scale = sum(np.linalg.norm(t[0], axis=-1) for t in terms)
        return total, node_scale, stat2, change


_WRITTEN = {"string": _Written(elastica=False), "elastica": _Written(elastica=True)}


def bulk_balance(body: Any) -> Any:
    """The bulk balance of a body: the hand-written one of the string or the elastica, else the
    body's own (a model's, derived from its Lagrangian: :meth:`ModelBody.bulk_balance`)."""
    if body.name in _WRITTEN:
        return _WRITTEN[body.name]
    return body.bulk_balance()


def _jet(field: str, i: int, j: int) -> str:
    return field if i + j == 0 else f"{field}_{'t' * i}{'s' * j}"


def time_weights(
    doc: Document,
    balance: Any,
    cfg: Any,
    frames: np.ndarray,
    derived: Mapping[tuple[str, int], tuple[Any, Any]] | None = None,
) -> dict[int, TimeWeights]:
    """Per time order of the balance's accelerations, the weights of the time fits (degrees
    ``time_degree`` and one more) at ``frames``: one set for both sides of :func:`bulk_momentum`.
    ``derived``: per (field, order), time derivatives of the limits (:class:`._fit.TimeDerivative`,
    of both degrees) whose weights, where they are these, are taken rather than made again."""
    f = doc.fields
    half, degrees = cfg.time_window // 2, (cfg.time_degree, cfg.time_degree + 1)
    out = {}
    for i in balance.rates:
        key = ("X_t", i - 1) if f.X_t is not None else ("X", i)
        pair = (derived or {}).get(key, ())
        if len(pair) == 2 and all(
            isinstance(d, TimeDerivative) and d.t is f.t and (d.half, d.degree, d.order) == (half, q, key[1])
            for d, q in zip(pair, degrees, strict=True)
        ):
            (idx, low), (_, high) = (d.weights_at(frames) for d in pair)
            out[i] = (idx, [low, high])
        else:
            out[i] = time_weights_at(f.t, frames, half, degrees, key[1])
    return out


def bulk_momentum(
    doc: Document,
    balance: Any,
    cfg: Any,
    side: str,
    frames: np.ndarray,
    s0_all: np.ndarray,
    choice: Any,
    corner_all: Any,
    stop_all: Any,
    weights: dict[int, TimeWeights] | None = None,
) -> dict[str, np.ndarray]:
    """The bulk momentum residual of one side at the used ``frames`` (``s0_all`` the track in every
    frame); ``balance`` is the body's (:func:`bulk_balance`); ``choice`` gives, per frame, the gap,
    window and degree of the tangent's fit (the ``X_s`` limit's choice); ``corner_all`` where the
    nearest second corner on this side is in every frame (:func:`._track.second_corners`),
    ``stop_all`` where the side's adaptive windows end, short of it (±inf for given windows);
    ``weights`` the time fits' (:func:`time_weights`, made here when not given)."""
    f = doc.fields
    weights = weights if weights is not None else time_weights(doc, balance, cfg, frames)
    sign = 1.0 if side == "plus" else -1.0
    half = cfg.time_window // 2
    # the nodes the discontinuity sweeps during each time window see it pass: the windows start
    # beyond them (the time windows are shifted inwards at the record's ends)
    m = f.t.shape[0]
    width = min(2 * half + 1, m)
    start = np.clip(frames - half, 0, m - width)
    track = s0_all[start[:, None] + np.arange(width)]
    swept_lo, swept_hi = np.nanmin(track, axis=1), np.nanmax(track, axis=1)
    s0 = s0_all[frames]
    params = balance.params(doc)
    F = frames.size
    residual, scale, uncertainty, length = (np.full(F, np.nan) for _ in range(4))
    straddles = np.zeros(F, dtype=bool)
    gaps, widths, degrees = choice
    corner = corner_all[frames]
    need = balance.shape or 2
    # each frame's window, moved past the swept nodes, and how many of its nodes lie short of the
    # side's stop (a second corner, for adaptive windows): the balance is evaluated over those
    kept = np.zeros(F, dtype=int)
    for (g, w), use in groups(np.stack([gaps, widths])):
        idx, fits = _adapt.windows(f.s, swept_lo[use], swept_hi[use], side, int(g), int(w))
        short = (sign * (stop_all[frames[use], None] - f.s[idx]) > 0).sum(axis=1)
        kept[use] = np.where(fits, short, 0)
    # the fits need room for one more degree than the derivatives they give
    enough = kept >= np.maximum(degrees, need) + 3
    keys = np.stack([gaps, kept, degrees])
    time_degrees = (cfg.time_degree, cfg.time_degree + 1)
    for (g, w, p), same in groups(keys, enough):
        for start in range(0, same.size, FRAMES):  # memory bounded by chunks of frames
            use = same[start : start + FRAMES]
            idx, _ = _adapt.windows(f.s, swept_lo[use], swept_hi[use], side, int(g), int(w))
            r = sign * (f.s[idx] - s0[use, None])
            # the balance is evaluated at a few nodes spread over the window
            at = r[:, np.unique(np.linspace(0, idx.shape[1] - 1, POINTS).round().astype(int))]
            rows = {
                i: (frame_idx[use], [None if v is None else v[use] for v in wts])
                for i, (frame_idx, wts) in weights.items()
            }
            jets, alt_jets = _chunk_jets(
                f, balance, frames[use], s0[use], idx, r, at, int(p), need, sign, half, time_degrees, rows
            )
            total, node_scale, stat2, change = balance.evaluate(jets, params)
            # the balance's change when the time derivatives come from the higher time degree
            time_change = balance.evaluate({**jets, **alt_jets}, params)[0] - total
            node_r = np.linalg.norm(total, axis=-1)
            node_delta = np.sqrt(
                stat2.sum(axis=-1) + (change**2).sum(axis=-1) + (time_change**2).sum(axis=-1)
            )
            residual[use] = np.sqrt(np.mean(node_r**2, axis=1))
            scale[use] = np.sqrt(np.mean(node_scale**2, axis=1))
            uncertainty[use] = np.sqrt(np.mean(node_delta**2, axis=1))
            length[use] = r[:, -1]
            # a second corner between s0 and the window's far end
            far = f.s[idx[:, -1]]
            straddles[use] = sign * (far - corner[use]) >= 0
    return {
        "residual": residual,
        "scale": scale,
        "uncertainty": uncertainty,
        "length": length,
        "straddles": straddles,
    }


def _chunk_jets(
    f: Any,
    balance: Any,
    frames: np.ndarray,
    s0: np.ndarray,
    idx: np.ndarray,
    r: np.ndarray,
    at: np.ndarray,
    p: int,
    need: int,
    sign: float,
    half: int,
    time_degrees: tuple[int, int],
    weights: dict[int, TimeWeights],
) -> tuple[dict[str, _Jet], dict[str, _Jet]]:
    """The fits that :func:`bulk_momentum` evaluates its balance on, for one chunk of ``frames``
    sharing a window (nodes ``idx`` at signed distances ``r`` from ``s0``, evaluated at ``at``)
    of fit degree ``p``: the jets of the shape, of the time derivatives and of the scalar fields,
    and the time derivatives' jets from the time fit one degree higher (their time truncation;
    ``weights``, per time order, the time fits' at these frames)."""

    def term(fits: dict[int, _Jet], k: int) -> _Jet:
        value, stat, change = fits[k]
        return sign**k * value, stat, sign**k * change

    jets: dict[str, _Jet] = {}
    local = abscissae(r)  # the window's, for the fits of the shape and of the time derivatives
    if balance.shape:
        shape = _fit_at(f.X, frames, idx, local, at, max(p, need), range(1, need + 1))
        jets.update({_jet("X", 0, k): term(shape, k) for k in range(1, need + 1)})
    # the time derivatives, and from the time fit one degree higher: what their time
    # truncation may be
    alt_jets: dict[str, _Jet] = {}
    for i, orders in balance.rates.items():
        source, order = (f.X_t, i - 1) if f.X_t is not None else (f.X, i)
        acc, acc_alt = node_time_derivative(f.t, source, frames, idx, half, time_degrees, order, weights[i])
        degree = max(p, 2, *orders)
        rate = _fit_at(acc, frames, None, local, at, degree, orders)
        rate_alt = _fit_at(acc_alt, frames, None, local, at, degree, orders)
        jets.update({_jet("X", i, k): term(rate, k) for k in orders})
        alt_jets.update({_jet("X", i, k): term(rate_alt, k) for k in orders})
    for name, orders in balance.scalars.items():
        # the field at its own points within the window's span
        values, s_at = getattr(f, name), getattr(f, f"s_{name}")
        s_at = s_at if s_at is not None else f.s
        lo = np.minimum(f.s[idx[:, 0]], f.s[idx[:, -1]])
        hi = np.maximum(f.s[idx[:, 0]], f.s[idx[:, -1]])
        first = np.searchsorted(s_at, lo, side="left")
        count = max(int(np.min(np.searchsorted(s_at, hi, side="right") - first)), 1)
        sidx = np.clip(first[:, None] + np.arange(count), 0, s_at.size - 1)
        rs = sign * (s_at[sidx] - s0[:, None])
        degree = min(max(2, max(orders) + 1), max(count - 2, 0))
        scalar = _fit_at(values[:, :, None], frames, sidx, rs, at, degree, orders)
        jets.update({_jet(name, 0, k): term(scalar, k) for k in orders})
    return jets, alt_jets


def _product(a: _Jet, b: _Jet, factor: float) -> _Jet:
    """``factor · a b`` of a scalar fit ``a`` and a vector fit ``b``: value, stat, change."""
    value = factor * a[0] * b[0]
    stat = np.sqrt((a[1] * b[0]) ** 2 + (a[0] * b[1]) ** 2)
    change = factor * (a[2] * b[0] + a[0] * b[2])
    return value, stat, change
