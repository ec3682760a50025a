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
#: chords of this many nodes on each side measure a corner's net turning (a discrete body's wake
#: turns it node by node, back and forth; a corner turns it for good)
CHORD = 6
#: a second corner turns the chords by at least this fraction of the discontinuity's own turning
SECOND = 0.75
#: frames handled at once: what is made per frame and node (chords, window fits) stays bounded
FRAMES = 512


def _chunks(m: int) -> list[slice]:
    return [slice(a, min(a + FRAMES, m)) for a in range(0, m, FRAMES)]


@dataclass(frozen=True)
class TrackResult:
    s0: np.ndarray
    uncertainty: np.ndarray
    #: frames where a discontinuity was located
    found: np.ndarray
    #: per frame, where a corner was seen but the tracker's windows do not fit beside it: its
    #: distance in nodes from the nearer end of the body (NaN elsewhere), and whether that end is
    #: the one at the first node
    near_end: np.ndarray | None = None
    at_start: np.ndarray | None = None
    #: the nodes the tracker's windows need on each side of the corner (gap + window)
    needs: int = 0


def _unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` along the last axis, 0 where ``|v|`` is 0 (or NaN)."""
    # |v|² as np.linalg.norm sums it (the squares in component order, the same numbers), without
    # its temporaries: a loop over the few components, not the samples
    square = v * v
    norm2 = square[..., 0].copy()
    for i in range(1, v.shape[-1]):
        norm2 += square[..., i]
    norm = np.sqrt(norm2)[..., None]
    with np.errstate(invalid="ignore", divide="ignore"):
        out = v / norm
    out[~(norm[..., 0] > 0)] = 0.0
    return out


def guess(s: np.ndarray, X: np.ndarray, kink_order: int) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the last node surely on the minus side and the first surely on the plus side.

    The node where chords of a few nodes on each side turn most (:func:`corner_indicator`): a
    discrete body's wake or forerunner turns it node by node, back and forth, and may outdo the
    discontinuity at a single node, but not over a chord. Bodies too short for chords take the
    single node that turns most."""
    if X.shape[1] > 4 * CHORD:
        node = np.argmax(corner_indicator(s, X, kink_order), axis=1)
        return node - 1, node + 1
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


def track(s: np.ndarray, X: np.ndarray, kink_order: int, degree: int, window: int, gap: int) -> TrackResult:
    """Locate the discontinuity in every frame of ``X`` (m, n, 3), :data:`FRAMES` frames at a time."""
    m, n = X.shape[:2]
    if m > FRAMES:
        parts = [track(s, X[c], kink_order, degree, window, gap) for c in _chunks(m)]

        def joined(k: str) -> np.ndarray:
            return np.concatenate([getattr(p, k) for p in parts])

        return TrackResult(
            joined("s0"),
            joined("uncertainty"),
            joined("found"),
            joined("near_end"),
            joined("at_start"),
            gap + window,
        )
    last_minus, first_plus = guess(s, X, kink_order)
    minus_idx = last_minus[:, None] - gap - np.arange(window)
    plus_idx = first_plus[:, None] + gap + np.arange(window)
    found = (minus_idx[:, -1] >= 0) & (plus_idx[:, -1] < n)
    s0 = np.full(m, np.nan)
    delta = np.full(m, np.nan)
    near_end, at_start = _near_end(s, X, kink_order, last_minus, first_plus, found)
    frames = np.flatnonzero(found)
    if frames.size == 0:
        return TrackResult(s0, delta, found, near_end, at_start, gap + window)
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
    return TrackResult(s0, delta, found, near_end, at_start, gap + window)


def _near_end(
    s: np.ndarray,
    X: np.ndarray,
    kink_order: int,
    last_minus: np.ndarray,
    first_plus: np.ndarray,
    found: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Per frame whose windows do not fit: the corner's distance in nodes from the nearer end of
    the body, where a corner is seen at all (the indicator there above 10⁻³ of its largest over
    the record, and above rounding), NaN elsewhere; and whether that end is the first node's."""
    m, n = X.shape[:2]
    out = np.full(m, np.nan)
    node = np.clip((last_minus + first_plus) // 2, 0, n - 1)
    at_start = node <= n - 1 - node
    if found.all():
        return out, at_start
    node = np.clip((last_minus + first_plus) // 2, 0, n - 1)
    if n > 4 * CHORD:
        indicator = corner_indicator(s, X, kink_order)
        peak = indicator[np.arange(m), node]
        seen = (peak > 1e-3 * indicator.max()) & (peak > 1e-9)
    else:
        seen = np.ones(m, dtype=bool)
    distance = np.minimum(node, n - 1 - node).astype(float)
    out[~found & seen] = distance[~found & seen]
    return out, at_start


def corner_indicator(s: np.ndarray, X: np.ndarray, kink_order: int) -> np.ndarray:
    """(m, n): at each node, the turning between chords of ``CHORD`` nodes before and after it
    (string), or the jump of the curvature averaged over such chords (elastica); 0 near the ends."""
    m, n = X.shape[:2]
    k = CHORD
    out = np.zeros((m, n))
    if n <= 2 * k + 2:
        return out
    if kink_order == 1:
        # the chords of k nodes from each node: the one after a node is the one before the node
        # k further on (one chord array serves both)
        chords = _unit(X[:, k:] - X[:, :-k])
        before, after = chords[:, : n - 2 * k], chords[:, k:]
        cos = np.clip(np.einsum("mic,mic->mi", before, after), -1.0, 1.0)
        out[:, k:-k] = np.arccos(cos)
        return out
    h = np.diff(s)
    slopes = np.diff(X, axis=1) / h[None, :, None]
    curvature = np.diff(slopes, axis=1) / (0.5 * (h[:-1] + h[1:]))[None, :, None]
    # mean curvature over a chord: (slope at the far end - slope at the node) / length
    c = np.cumsum(np.concatenate([np.zeros((m, 1, X.shape[2])), curvature], axis=1), axis=1)
    i = np.arange(k, n - k - 1)
    mean_before = (c[:, i] - c[:, i - k + 1]) / (k - 1)
    mean_after = (c[:, np.minimum(i + k - 1, c.shape[1] - 1)] - c[:, i]) / (k - 1)
    out[:, i] = np.linalg.norm(mean_after - mean_before, axis=2)
    return out


def second_corners(
    s: np.ndarray, X: np.ndarray, s0: np.ndarray, kink_order: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, where the nearest second corner lies on each side of ``s0``: (plus, minus)
    positions in s (``+inf`` / ``-inf`` where there is none). A second corner is a local peak of
    :func:`corner_indicator` at least ``2 CHORD`` nodes from ``s0`` that turns the chords by
    ``SECOND`` of the discontinuity's own turning (the largest within ``CHORD`` nodes of s0)."""
    m, n = X.shape[:2]
    if m > FRAMES:  # :data:`FRAMES` frames at a time
        parts = [second_corners(s, X[c], s0[c], kink_order) for c in _chunks(m)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
    indicator = corner_indicator(s, X, kink_order)
    finite = np.isfinite(s0)
    node = np.searchsorted(s, np.where(finite, s0, s[0]))
    near = np.clip(node[:, None] + np.arange(-CHORD, CHORD + 1), 0, n - 1)
    own = np.take_along_axis(indicator, near, axis=1).max(axis=1)
    peak = np.zeros((m, n), dtype=bool)
    peak[:, 1:-1] = (indicator[:, 1:-1] >= indicator[:, :-2]) & (indicator[:, 1:-1] >= indicator[:, 2:])
    strong = peak & (indicator > SECOND * own[:, None]) & (own[:, None] > 0)
    index = np.arange(n)[None, :]
    ahead = strong & (index >= node[:, None] + 2 * CHORD)
    behind = strong & (index < node[:, None] - 2 * CHORD)
    plus = np.where(ahead.any(axis=1), s[np.argmax(ahead, axis=1)], np.inf)
    last = n - 1 - np.argmax(behind[:, ::-1], axis=1)
    minus = np.where(behind.any(axis=1), s[last], -np.inf)
    plus = np.where(finite, plus, np.inf)
    minus = np.where(finite, minus, -np.inf)
    return plus, minus
