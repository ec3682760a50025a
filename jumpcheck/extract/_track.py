"""Finding the discontinuity in each frame, below the node spacing.

First guess: the node (string) or node pair (elastica) where the discrete
indicator of the jumping derivative peaks: the turning angle between
consecutive links, or the jump of the second difference. Refinement: fit each
side away from the guess and place ``s0`` where the two fitted curves meet,
i.e. where the derivative of order ``kink_order - 1`` of their difference
``D(s) = X+(s) - X-(s)`` comes closest to zero (Gauss-Newton on ``|D|²``). The
uncertainty of ``s0`` is the miss distance and the fits' errors divided by the
jump of the next derivative, ``|D'|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._fit import fit

_ITERATIONS = 8


@dataclass(frozen=True)
class TrackResult:
    s0: np.ndarray
    uncertainty: np.ndarray
    #: frames where a discontinuity was located
    found: np.ndarray


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def guess(s: np.ndarray, X: np.ndarray, kink_order: int) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the last node surely on the minus side and the first surely on the plus side."""
    if kink_order == 1:
        links = _unit(np.diff(X, axis=1))
        cos = np.einsum("mic,mic->mi", links[:, :-1], links[:, 1:])
        node = 1 + np.argmax(-cos, axis=1)
        return node - 1, node + 1
    h = np.diff(s)
    slopes = np.diff(X, axis=1) / h[None, :, None]
    second = 2 * np.diff(slopes, axis=1) / (h[:-1] + h[1:])[None, :, None]
    jumps = np.linalg.norm(np.diff(second, axis=1), axis=2)
    pair = 1 + np.argmax(jumps, axis=1)
    return pair, pair + 1


def track(
    s: np.ndarray, X: np.ndarray, kink_order: int, degree: int, window: int, gap: int
) -> TrackResult:
    """Locate the discontinuity in every frame of ``X`` (m, n, 3)."""
    m, n = X.shape[:2]
    last_minus, first_plus = guess(s, X, kink_order)
    minus_idx = last_minus[:, None] - gap - np.arange(window)
    plus_idx = first_plus[:, None] + gap + np.arange(window)
    found = (minus_idx[:, -1] >= 0) & (plus_idx[:, -1] < n)
    s0 = np.full(m, np.nan)
    delta = np.full(m, np.nan)
    frames = np.flatnonzero(found)
    if frames.size == 0:
        return TrackResult(s0, delta, found)
    lo, hi = s[last_minus[frames]], s[first_plus[frames]]
    centre = 0.5 * (lo + hi)
    k = kink_order - 1
    fits = {}
    for label, idx in (("minus", minus_idx[frames]), ("plus", plus_idx[frames])):
        u = s[idx] - centre[:, None]
        y = X[frames[:, None], idx]
        fits[label] = (fit(u, y, degree), fit(u, y, degree + 1))
    (mp, mh), (pp, ph) = fits["minus"], fits["plus"]
    u = np.zeros(frames.size)
    for _ in range(_ITERATIONS):
        D = pp.derivative(k, u) - mp.derivative(k, u)
        slope = pp.derivative(k + 1, u) - mp.derivative(k + 1, u)
        denom = np.einsum("fc,fc->f", slope, slope)
        along = np.einsum("fc,fc->f", D, slope)
        step = np.divide(along, denom, out=np.zeros_like(u), where=denom > 0)
        u = np.clip(u - step, lo - centre, hi - centre)
    D = pp.derivative(k, u) - mp.derivative(k, u)
    slope = np.linalg.norm(pp.derivative(k + 1, u) - mp.derivative(k + 1, u), axis=1)
    trunc = ph.derivative(k, u) - pp.derivative(k, u) - (mh.derivative(k, u) - mp.derivative(k, u))
    stat2 = (pp.stat_error(k) ** 2 + mp.stat_error(k) ** 2).sum(axis=1)
    miss2 = np.einsum("fc,fc->f", D, D) + np.einsum("fc,fc->f", trunc, trunc) + stat2
    ok = slope > 0
    err = np.divide(np.sqrt(miss2), slope, out=np.full_like(slope, np.inf), where=ok)
    # a refinement pinned to the edge of the bracket is only known to lie in it
    pinned = np.isclose(u, lo - centre) | np.isclose(u, hi - centre)
    err = np.where(pinned, np.maximum(err, hi - lo), err)
    s0[frames] = np.where(ok, centre + u, np.nan)
    delta[frames] = np.where(ok, err, np.nan)
    found[frames] = ok
    return TrackResult(s0, delta, found)
