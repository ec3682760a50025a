"""Adaptive one-sided limits: scan gaps, windows and degrees, and keep what has settled.

For one side of the discontinuity and one node field, every candidate
setting ``(gap, window, degree)`` of a ladder gives, in every frame, an
estimate ``e`` of each limit (a value or an s-derivative at ``s0``) with
its residual-based standard error ``s``. In each block of consecutive frames
each candidate is given an error estimate, in three parts:

- **noise**: the larger of ``s`` and the candidate's *jitter*, the scatter of
  its estimates from frame to frame (from the differences of the series, see
  :func:`_jitter2`: blind to smooth change). Jitter sees what residuals
  cannot: an oscillating wake or a jerky pick-up
  makes the errors of neighbouring nodes alike, so the residual scatter
  understates the error of the extrapolated value, while the pattern moves
  past the nodes from frame to frame and shows as jitter.
- **truncation**: the change to the next degree, ``e(p+1) - e(p)``, as a
  root-mean-square over the block with its own noise taken out (plus one
  standard error of that estimate, so that what the noise could hide still
  counts).
- **plateau**: the change of the estimate when the window moves further
  from the discontinuity. Each gap has a *reference*, its candidate (any
  window and degree) of smallest error but for the plateau; the gap's plateau
  is the largest change from its reference to those of a few larger gaps,
  beyond their own errors. A gap that nothing further out can confirm (the
  largest gaps that fit, or a second corner beyond) takes its change from the
  reference of the gap before it: the limit is taken to be still changing as
  fast as it was. A candidate adds, in quadrature, what sets it apart from
  its gap's reference beyond the reference's own error. Where the limit has
  settled (a plateau in the gap) it vanishes; in the disturbed region next to
  a discrete kink or a pick-up it measures the disturbance.

``δ² = noise² + truncation² + plateau²`` (per component). In each block the
candidate of smallest root-mean-square δ is chosen; a frame where it does not
fit takes the best one that does. Everything is vectorized over frames,
candidates and components (loops run over the ladder's windows and a few gap
steps only); sums over the frames of a block are masked einsum reductions.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ._fit import Field, derivative_powers, polynomials, thin_product, vander

#: candidate gaps and windows, in nodes (roughly geometric, so that a few cover every scale)
GAPS = (0, 1, 2, 3, 5, 8, 12, 18, 27, 40, 60, 90)
WINDOWS = (6, 9, 13, 19, 28, 40, 58, 84, 120)
#: a gap beyond this many windows extrapolates too far to be worth a fit
REACH = 2
#: frames per block of the adaptive choice
BLOCK = 32
#: var(Δ³ e) / var(e) for independent errors
_THIRD = 20.0
#: the larger gaps each gap is compared with, as steps along the ladder: near and far, so that a
#: disturbance that spans several small gaps still shows (the ladder is about geometric)
_FURTHER = (1, 2, 4, 6)
#: for the diagnosis "settled": a change from a reference within this many times the reference's
#: own error may be the reference's (its truncation, estimated from the next degree, can fall short
#: by about that much); δ itself allows only the reference's error once
_REFERENCE = 2.0
#: a limit has settled when its change with the gap is within this many times its other errors
SETTLED = 3.0
#: least frames of a block a candidate must fit to be judged there
_MIN_FRAMES = 6


@dataclass(frozen=True)
class Ladder:
    """The candidate settings: gaps and windows in nodes, degrees in s."""

    gaps: tuple[int, ...]
    windows: tuple[int, ...]
    degrees: tuple[int, ...]
    #: nodes beyond the degree a window needs: 3 leaves the next degree's fit a residual
    #: (2, when the user fixes the window, lets that fit interpolate)
    spare: int = 3

    def allowed(self) -> np.ndarray:
        """(G, W, D) mask of the candidates worth a fit: room for the next degree, gap within reach."""
        g = np.array(self.gaps)[:, None, None]
        w = np.array(self.windows)[None, :, None]
        p = np.array(self.degrees)[None, None, :]
        fixed = len(self.gaps) == 1
        return (w >= p + self.spare) & ((g <= REACH * w) | fixed)

    def trim(self, reach: int, least_gap: int = 0) -> tuple[Ladder, np.ndarray, np.ndarray]:
        """The part of the ladder that can fit in ``reach`` nodes (gap + window), of gaps at least
        ``least_gap``, and where its gaps and windows sit in this one (a shorter body or frame is
        not scanned for what cannot fit)."""
        allowed = [i for i, g in enumerate(self.gaps) if g >= least_gap] or [len(self.gaps) - 1]
        smallest = self.gaps[allowed[0]]
        gaps = [i for i in allowed if self.gaps[i] + min(self.windows) <= reach] or allowed[:1]
        windows = [j for j, w in enumerate(self.windows) if smallest + w <= reach] or [0]
        trimmed = Ladder(
            tuple(self.gaps[i] for i in gaps),
            tuple(self.windows[j] for j in windows),
            self.degrees,
            self.spare,
        )
        return trimmed, np.array(gaps), np.array(windows)

    @property
    def top(self) -> int:
        """The highest degree fitted (one above the highest candidate, for truncation)."""
        return max(self.degrees) + 1


def reach(coords: np.ndarray, lo: np.ndarray, hi: np.ndarray, side: str, stop: np.ndarray) -> int:
    """The most nodes any frame has on ``side`` beyond [lo, hi] and short of ``stop``."""
    n = coords.shape[0]
    if side == "plus":
        room = np.minimum(n, np.searchsorted(coords, stop, side="left")) - np.searchsorted(
            coords, hi, side="right"
        )
    else:
        room = np.searchsorted(coords, lo, side="left") - np.maximum(
            0, np.searchsorted(coords, stop, side="right")
        )
    return int(room.max()) if room.size else 0


def windows(
    coords: np.ndarray, lo: np.ndarray, hi: np.ndarray, side: str, gap: int, width: int
) -> tuple[np.ndarray, np.ndarray]:
    """Node indices (F, width) on ``side`` of [lo, hi] past ``gap`` nodes, nearest first; and whether
    they fit on the body."""
    n = coords.shape[0]
    if side == "plus":
        first = np.searchsorted(coords, hi, side="right") + gap
        idx = first[:, None] + np.arange(width)
        ok = idx[:, -1] < n
    else:
        last = np.searchsorted(coords, lo, side="left") - 1 - gap
        idx = last[:, None] - np.arange(width)
        ok = idx[:, -1] >= 0
    return np.clip(idx, 0, n - 1), ok


@dataclass(frozen=True)
class Scan:
    """Estimates of one limit for every candidate: (G, W, D+1, F, c), degrees ``d_min .. d_max + 1``."""

    value: np.ndarray
    stat: np.ndarray
    #: (G, W, F): the window fits on the body
    fits: np.ndarray
    #: (G, W, F): every component of the window's values is finite (None: judged from ``value``,
    #: which then holds every component)
    known: np.ndarray | None = None


def uniform(coords: np.ndarray) -> bool:
    """Whether the nodes are equally spaced (to rounding)."""
    if coords.size < 3:
        return False
    h = np.diff(coords)
    return bool(np.ptp(h) <= 1e-9 * np.abs(h).max())


def scan(
    coords: np.ndarray,
    values: Field,
    frames: np.ndarray,
    s0: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    side: str,
    orders: Sequence[int],
    ladder: Ladder,
    stop: np.ndarray | None = None,
    components: Mapping[int, np.ndarray] | None = None,
    node0: int = 0,
) -> dict[int, Scan]:
    """Estimates of the ``orders``-th s-derivatives at ``s0`` of a node field, for every candidate.

    ``values`` (m, n', c) at ``coords`` (n',); ``frames`` (F,) the frames;
    the windows start beyond ``[lo, hi]`` (F,) (``s0`` itself, or the interval
    it sweeps during a time window) and end short of ``stop`` (F,), a second
    corner (default: the body's end). Derivatives are in s: on the minus side
    the distance ``r = s0 - s`` runs the other way. ``components``: per order,
    the indices of the components wanted (default all); a Scan then holds those,
    with ``known`` judged from all of them. ``node0``: the node of ``values``' first (they may
    hold only the nodes from it that the windows read).
    """
    G, W = len(ladder.gaps), len(ladder.windows)
    D1 = len(ladder.degrees) + 1
    F, c = frames.size, values.shape[2]
    comps = {k: np.arange(c) if components is None else np.asarray(components[k]) for k in orders}
    out = {
        k: (np.full((G, W, D1, F, comps[k].size), np.nan), np.full((G, W, D1, F, comps[k].size), np.nan))
        for k in orders
    }
    fits = np.zeros((G, W, F), dtype=bool)
    known = np.zeros((G, W, F), dtype=bool)
    if stop is None:
        stop = np.full(F, np.inf if side == "plus" else -np.inf)
    job = _Job(coords, values, frames, s0, lo, hi, side, orders, ladder, out, fits, stop, comps, known, node0)
    (_scan_uniform if uniform(coords) else _scan_general)(job)
    return {k: Scan(v, s, fits, known) for k, (v, s) in out.items()}


@dataclass(frozen=True)
class _Job:
    """One :func:`scan`: its inputs (as there) and the arrays its fits fill, ``out`` (per order,
    values and standard errors, (G, W, D1, F, c)), ``fits`` and ``known`` (G, W, F); ``comps``
    per order the components written (default all)."""

    coords: np.ndarray
    values: Field
    frames: np.ndarray
    s0: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    side: str
    orders: Sequence[int]
    ladder: Ladder
    out: dict[int, tuple[np.ndarray, np.ndarray]]
    fits: np.ndarray
    stop: np.ndarray
    comps: dict[int, np.ndarray] = field(default_factory=dict)
    known: np.ndarray | None = None
    node0: int = 0

    def __post_init__(self) -> None:
        if not self.comps:
            every = {k: np.arange(self.values.shape[2]) for k in self.orders}
            object.__setattr__(self, "comps", every)


def _scan_general(job: _Job) -> None:
    """Any grid: one batched QR per candidate window (``comps``: per order, the components
    written to ``out``; ``known``, (G, W, F), where the fit's values are all finite)."""
    degrees = [*job.ladder.degrees, job.ladder.top]
    sign = 1.0 if job.side == "plus" else -1.0
    allowed = np.asarray(job.ladder.allowed().any(axis=2))
    for i, g in enumerate(job.ladder.gaps):
        for j, w in enumerate(job.ladder.windows):
            if not allowed[i, j]:
                continue
            idx, ok = windows(job.coords, job.lo, job.hi, job.side, g, w)
            ok &= sign * (job.stop - job.coords[idx[:, -1]]) > 0
            job.fits[i, j] = ok
            if not ok.any():
                continue
            use = np.flatnonzero(ok)
            r = sign * (job.coords[idx[use]] - job.s0[use, None])
            poly = polynomials(r, job.values[job.frames[use, None], idx[use] - job.node0], job.ladder.top)
            if job.known is not None:
                job.known[i, j, use] = np.isfinite(poly.coef).all(axis=(1, 2))
            s2 = poly.s2()[:, degrees]
            for k in job.orders:
                value, stat = job.out[k]
                c = job.comps[k]
                # (mixed indexing puts the frames first)
                value[i, j, :, use] = sign**k * poly.derivatives(k)[:, degrees][..., c]
                stat[i, j, :, use] = np.sqrt(poly.variance_factor(k)[:, degrees, None] * s2[..., c])


@functools.lru_cache(maxsize=64)
def _window_basis(w: int, P: int) -> tuple[np.ndarray, np.ndarray]:
    """The orthonormal basis of ``w`` equally spaced points in [-1, 1] up to degree
    ``min(P, w - 1)``: its values at the points (w, top + 1) and the map from it to the monomials
    (P + 1, P + 1), zero beyond top (read-only: every scan of the width shares them)."""
    half = 0.5 * (w - 1)
    x = (np.arange(w) - half) / half
    top = min(P, w - 1)
    Q, R = np.linalg.qr(vander(x, top))
    basis = np.zeros((P + 1, P + 1))
    basis[: top + 1, : top + 1] = np.linalg.inv(R)
    Q.setflags(write=False)
    basis.setflags(write=False)
    return Q, basis


def _fit_windows(
    Y: np.ndarray, gaps: np.ndarray, w: int, P: int, degrees: list[int], above: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fits of :func:`_scan_uniform` of one window width ``w`` at each of ``gaps`` along the
    strip ``Y`` (F, c, reach): the coefficients in the orthonormal basis (F, c, gaps, P + 1),
    every degree's residual variance (F, c, gaps, degrees) and the map from that basis to the
    window's monomials (P + 1, P + 1)."""
    Q, basis = _window_basis(w, P)
    top = Q.shape[1] - 1
    # (F c gaps, w): each gap's window gathered from the strip, one row per fit
    Yg = np.take(Y, gaps[:, None] + np.arange(w), axis=2)
    shape = Yg.shape[:-1]
    Yg = Yg.reshape(-1, w)
    coef = thin_product(Yg, Q)
    # the residual sum of squares from the residuals themselves: as sum(Y²) - sum(coef²) it
    # was the difference of two O(1) sums, so that rounding (which differs with the BLAS
    # kernel of the machine) set the smallest residuals, and through them the choice
    resid = thin_product(coef, Q.T)
    np.subtract(Yg, resid, out=resid)
    sse_top = np.einsum("ij,ij->i", resid, resid)
    del resid, Yg
    coef = np.concatenate([coef, np.zeros((coef.shape[0], P - top))], axis=-1)
    sse = sse_top[:, None] + thin_product(coef**2, above)
    dof = (w - np.array(degrees) - 1).astype(float)
    s2 = np.where(dof > 0, sse / np.maximum(dof, 1), 0.0).reshape(*shape, len(degrees))
    coef = coef.reshape(*shape, P + 1)
    return coef, s2, basis


def _scan_uniform(job: _Job) -> None:
    """Equally spaced nodes: every window of one width has the same points, so one orthonormal
    basis serves all frames and gaps; the nodes beyond the gap are gathered once as a strip
    (``comps`` and ``known`` as for :func:`_scan_general`)."""
    n = job.coords.size
    h = (job.coords[-1] - job.coords[0]) / (n - 1)
    sign = 1.0 if job.side == "plus" else -1.0
    degrees = [*job.ladder.degrees, job.ladder.top]
    P = job.ladder.top
    allowed = np.asarray(job.ladder.allowed().any(axis=2))
    if job.side == "plus":
        first = np.searchsorted(job.coords, job.hi, side="right")
        offset = (job.coords[np.minimum(first, n - 1)] - job.s0) / h
        room = np.minimum(n, np.searchsorted(job.coords, job.stop, side="left")) - first
    else:
        first = np.searchsorted(job.coords, job.lo, side="left") - 1
        offset = (job.s0 - job.coords[np.maximum(first, 0)]) / h
        room = first + 1 - np.maximum(0, np.searchsorted(job.coords, job.stop, side="right"))
    reach = max(
        g + w
        for i, g in enumerate(job.ladder.gaps)
        for j, w in enumerate(job.ladder.windows)
        if allowed[i, j]
    )
    # a lower degree d leaves out the terms above it: sse(d) = sse(top) + Σ_{q > d} coef_q², and
    # the fit's k-th derivative is Σ_{q <= d} (the q-th term): sums by products with these 0/1
    # matrices (P + 1, degrees)
    above = (np.arange(P + 1)[:, None] > np.array(degrees)[None, :]).astype(float)
    upto = 1.0 - above
    strip = first[:, None] + (1 if job.side == "plus" else -1) * np.arange(reach)
    # (F, c, reach), nodes last for fast windows; less the first node's value, which keeps the
    # residual sums free of cancellation (a constant shifts the value of every fit alike)
    Y = np.ascontiguousarray(
        np.swapaxes(job.values[job.frames[:, None], np.clip(strip, 0, n - 1) - job.node0], 1, 2)
    )
    base = Y[:, :, :1].copy()
    Y -= base
    for j, w in enumerate(job.ladder.windows):
        rows = [i for i in range(len(job.ladder.gaps)) if allowed[i, j]]
        if not rows:
            continue
        gaps = np.array(job.ladder.gaps)[rows]
        job.fits[rows, j] = room[None, :] >= gaps[:, None] + w
        half = 0.5 * (w - 1)
        coef, s2, basis = _fit_windows(Y, gaps, w, P, degrees, above)
        if job.known is not None:
            job.known[rows, j] = np.isfinite(coef).all(axis=(1, 3)).T
        # a window that runs off the body (at a gap, in a frame) gives NaN estimates
        off = ~job.fits[rows, j].T[:, None, :, None]  # (F, 1, gaps, 1)
        np.copyto(coef, np.nan, where=off)
        np.copyto(s2, np.nan, where=off)
        # s0 in the window's variable: r = h (gap + offset + j), x = (r / h - gap - offset - half) / half
        x0 = -(gaps[None, :] + offset[:, None] + half) / half
        every = {k: job.comps[k].size == coef.shape[1] for k in job.orders}
        for k in job.orders:
            c = slice(None) if every[k] else job.comps[k]
            powers = derivative_powers(x0, P, k)
            terms = (powers @ basis) / (half * h) ** k
            # (F, c, gaps, D1)
            value = (terms[:, None] * coef[:, c]) @ upto
            if k == 0:
                value += base[:, c, None]
            var = ((terms**2) @ upto)[:, None]
            v_out, s_out = job.out[k]
            # (F, c, gaps, D1) -> (gaps, D1, F, c)
            v_out[rows, j] = sign**k * np.transpose(value, (2, 3, 0, 1))
            s_out[rows, j] = np.sqrt(np.transpose(var * s2[:, c], (2, 3, 0, 1)))


def blocks_of(F: int, block: int = BLOCK) -> np.ndarray:
    """Block number of each of F consecutive frames: equal blocks of about ``block`` frames
    (the last one may be shorter)."""
    nb = max(1, round(F / block))
    size = -(-F // nb)
    return np.arange(F) // max(size, 1)


def _msum(a: np.ndarray, mask: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
    """Σ_f a mask (or Σ_f a b mask) over the frames of each block, in one pass, no temporaries:
    a, b (..., c, nb, B) and mask (..., nb, B) -> (..., nb, c)."""
    if b is None:
        return np.einsum("gwdcbf,gwdbf->gwdbc", a, mask)
    return np.einsum("gwdcbf,gwdcbf,gwdbf->gwdbc", a, b, mask)


def _blocked(a: np.ndarray, nb: int, B: int, keep: np.ndarray | None = None) -> np.ndarray:
    """(G, W, D, F, c) -> (G, W, D, c, nb, B): each component's frames in blocks (frames last, so
    that sums and differences over them run along contiguous memory); the missing frames of the
    last block, and with ``keep`` (G, W, D, F) the frames not kept, zero."""
    F, c = a.shape[-2:]
    out = np.zeros((*a.shape[:-2], c, nb * B))
    src = np.swapaxes(a, -1, -2)
    if keep is None:
        out[..., :F] = src
    else:
        np.copyto(out[..., :F], src, where=keep[..., None, :])
    return out.reshape(*a.shape[:-2], c, nb, B)


def _blocked_mask(keep: np.ndarray, nb: int, B: int) -> np.ndarray:
    """(..., F) booleans -> (..., nb, B) ones and zeros, the missing frames of the last block zero."""
    out = np.zeros((*keep.shape[:-1], nb * B))
    out[..., : keep.shape[-1]] = keep
    return out.reshape(*keep.shape[:-1], nb, B)


def _third_mask(m: np.ndarray) -> np.ndarray:
    """Where a third difference has all four of its frames."""
    return m[..., 3:] * m[..., 2:-1] * m[..., 1:-2] * m[..., :-3]


def _first(a: np.ndarray) -> np.ndarray:
    return np.diff(a, axis=-1)


def _first_mask(m: np.ndarray) -> np.ndarray:
    return m[..., 1:] * m[..., :-1]


def _jitter2(d1: np.ndarray, m1: np.ndarray, d3: np.ndarray, m3: np.ndarray) -> np.ndarray:
    """Frame-to-frame variance of a series from its first and third differences, (..., nb, c).

    Third differences (``var(Δ³e) / 20``) are blind to a smooth trend, but
    see only part of an error that is correlated over a few frames (a wake
    or a pick-up drifting past the nodes); first differences about their
    block mean (``var(Δe) / 2``) see such errors, but a curved trend too.
    The estimate is the first-difference one, never more than four times the
    third-difference one (twice in standard deviation): for independent
    errors the two agree, and a trend cannot inflate it by more.
    """
    n1 = m1.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean1 = _msum(d1, m1) / np.maximum(n1, 1)[..., None]
        var1 = (_msum(d1, m1, d1) - n1[..., None] * mean1**2) / np.maximum(n1 - 1, 1)[..., None]
    J1 = np.where(n1[..., None] >= 3, np.maximum(var1, 0.0) / 2.0, 0.0)
    J3 = np.nan_to_num(_ratio(_msum(d3, m3, d3), _THIRD * m3.sum(axis=-1), 3), nan=0.0)
    return np.maximum(J3, np.minimum(J1, 4.0 * J3))


def _series_jitter2(x: np.ndarray, m: np.ndarray) -> np.ndarray:
    """:func:`_jitter2` of a blocked series ``x`` with mask ``m``; the third differences are the
    second differences of the first ones (what ``np.diff(x, n=3)`` computes, in one pass fewer)."""
    d1 = _first(x)
    return _jitter2(d1, _first_mask(m), np.diff(d1, n=2, axis=-1), _third_mask(m))


def _ratio(num: np.ndarray, den: np.ndarray, least: float) -> np.ndarray:
    """``num / den`` where ``den >= least`` (per component), else NaN."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den[..., None] >= least, num / np.maximum(den, 1e-300)[..., None], np.nan)


@dataclass(frozen=True)
class Choice:
    """The chosen estimate of one limit in every frame, with its error parts (all (F, c))."""

    value: np.ndarray
    noise: np.ndarray
    truncation: np.ndarray
    plateau: np.ndarray
    #: indices into the ladder's gaps, windows and degrees, (F,)
    gap: np.ndarray
    window: np.ndarray
    degree: np.ndarray
    #: the frames where no candidate fits
    missing: np.ndarray
    #: per block: whether the limit has settled: the change of its gap's reference with the gap,
    #: beyond what the further references' errors (allowed to fall short by _REFERENCE) explain,
    #: is within SETTLED times its noise and truncation together, (nb,)
    settled: np.ndarray
    #: per block: whether a reference at a larger gap could be compared at all, (nb,)
    confirmed: np.ndarray
    #: per block: the part of δ that dominates ("noise", "truncation", "plateau"), (nb,)
    dominant: np.ndarray
    block: np.ndarray
    #: (with ``tables``) per candidate (G, W, D, nb): "criterion", "own" (its error but for the
    #: plateau) and "plateau", and per gap and block the reference's window and degree indices
    table: dict[str, np.ndarray] | None = None

    @property
    def delta(self) -> np.ndarray:
        return np.sqrt(self.noise**2 + self.truncation**2 + self.plateau**2)


@dataclass(frozen=True)
class _Blocked:
    """The frame-level arrays of :func:`choose`, (G, W, D, c, nb, B) and zero where the candidate
    is not valid: estimates ``e``, their variances ``s2``, the mask ``m`` and count ``n`` of valid
    frames, the noise (``noise2``, its block mean ``mean_noise2``), the truncation ``trunc2`` and
    each candidate's own error but for the plateau ``own2``; ``least``, the frames a block needs."""

    valid: np.ndarray
    e: np.ndarray
    s2: np.ndarray
    m: np.ndarray
    n: np.ndarray
    noise2: np.ndarray
    mean_noise2: np.ndarray
    trunc2: np.ndarray
    own2: np.ndarray
    least: int


def _bias2(a: np.ndarray, b: np.ndarray, va: np.ndarray, vb: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Mean square of a - b over each block less its noise (the larger of the mean
    residual-based variance difference |va - vb| and the jitter of a - b), plus one standard
    error of that estimate: a bias that the noise could hide is not taken to be zero."""
    diff = a - b
    count = mask.sum(axis=-1)
    square = _ratio(_msum(diff, mask, diff), count, 1)
    jitter = _series_jitter2(diff, mask)
    var = np.maximum(np.abs(_ratio(_msum(va - vb, mask), count, 1)), jitter)
    bias = np.maximum(square - var, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        spread = np.sqrt((2 * var**2 + 4 * bias * var) / np.maximum(count, 1)[..., None])
    return bias + spread


def _blocked_arrays(result: Scan, ladder: Ladder, block_id: np.ndarray) -> _Blocked:
    """The candidates' estimates of :func:`choose` per block (zero-filled where not valid), with
    each one's noise (the larger of its residual variance and its frame-to-frame jitter) and
    truncation (its bias against the next degree)."""
    D = len(ladder.degrees)
    nb = int(block_id[-1]) + 1
    B = int(np.bincount(block_id).max())
    if result.known is None:
        known = np.isfinite(result.value).all(axis=-1)
        known = known[:, :, :D] & known[:, :, 1:]
    else:
        known = result.known[:, :, None]
    valid = result.fits[:, :, None, :] & ladder.allowed()[..., None] & known
    # frame-level arrays are (G, W, D, c, nb, B), zero where the candidate is not valid
    e = _blocked(result.value[:, :, :D], nb, B, valid)
    eh = _blocked(result.value[:, :, 1:], nb, B, valid)
    s2 = np.square(_blocked(result.stat[:, :, :D], nb, B, valid))
    sh2 = np.square(_blocked(result.stat[:, :, 1:], nb, B, valid))
    m = _blocked_mask(valid, nb, B)
    n = m.sum(axis=-1)
    least = min(_MIN_FRAMES, B)
    # jitter: the frame-to-frame variance of each candidate's estimates
    J2 = _series_jitter2(e, m)
    noise2 = np.maximum(s2, np.swapaxes(J2, -1, -2)[..., None])
    mean_noise2 = _ratio(_msum(noise2, m), n, 1)
    trunc2 = np.nan_to_num(_bias2(eh, e, sh2, s2, m), nan=0.0)
    # each candidate's error but for the plateau, per block and component
    own2 = mean_noise2 + trunc2
    return _Blocked(valid, e, s2, m, n, noise2, mean_noise2, trunc2, own2, least)


def _gap_plateau(
    R: np.ndarray, Rs2: np.ndarray, Rm: np.ndarray, Rown: np.ndarray, G: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each gap's plateau (the references ``R`` of :func:`choose`, one per gap): its reference
    against the references of a few larger gaps, beyond their own errors, and where nothing
    further out can confirm it, its change from the gap before. Returns (plateau², the same with
    the references' truncation allowed to fall short by ``_REFERENCE``, compared)."""
    # (twice, once allowing the references' truncation to fall short by _REFERENCE: for the
    # diagnosis "settled", which should not blame the limit for what the references miss)
    gap_plateau2 = np.zeros((2, *Rown.shape))
    compared = np.zeros(Rown.shape[:-1], dtype=bool)
    allowance = np.array([1.0, _REFERENCE])[:, None, None, None, None, None]
    steps = [j for j in _FURTHER if j < G]
    if not steps:  # one gap: nothing to compare it with
        return gap_plateau2[0], gap_plateau2[1], compared
    # every step's pairs of references in one call (the gaps of each step one after another)
    ends = np.cumsum([0] + [G - j for j in steps])
    near = [np.concatenate([a[:-j] for j in steps]) for a in (R, Rs2, Rm)]
    far = [np.concatenate([a[j:] for j in steps]) for a in (R, Rs2, Rm)]
    b2_steps = _bias2(near[0], far[0], near[1], far[1], near[2] * far[2])
    for j, a, b in zip(steps, ends[:-1], ends[1:], strict=True):
        excess = np.sqrt(b2_steps[a:b]) - allowance * np.sqrt(Rown[j:])
        finite = np.isfinite(excess)
        gap_plateau2[:, :-j] = np.maximum(
            gap_plateau2[:, :-j], np.where(finite, np.maximum(excess, 0.0), 0.0) ** 2
        )
        compared[:-j] |= finite[0].all(axis=-1)
    # ... and where nothing further out can confirm it, its change from the gap before: the
    # limit is taken to be still changing as fast as it was. These are the first step's pairs
    # (steps[0] is 1) the other way round, and _bias2 is symmetric to the bit: each difference
    # enters squared or by its size
    assert steps[0] == 1
    b2 = b2_steps[: G - 1]
    excess = np.sqrt(b2) - allowance * np.sqrt(Rown[:-1])
    unconfirmed = ~compared[1:, ..., None] & np.isfinite(excess)
    gap_plateau2[:, 1:] = np.where(
        unconfirmed, np.maximum(gap_plateau2[:, 1:], np.maximum(excess, 0.0) ** 2), gap_plateau2[:, 1:]
    )
    return gap_plateau2[0], gap_plateau2[1], compared


def choose(
    result: Scan, ladder: Ladder, block_id: np.ndarray, limits: dict[str, slice], *, tables: bool = False
) -> dict[str, Choice]:
    """For each limit (a slice of the scanned components): per block, the candidate of smallest
    error; its estimate and error parts in every frame (and, with ``tables``, the scan itself).

    Sums over the frames of a block are masked einsum reductions (one pass, no
    temporaries) over zero-filled arrays; a gap's larger neighbours on the
    ladder are views shifted along the gap axis.
    """
    arrays = _blocked_arrays(result, ladder, block_id)
    return {
        name: _choose_limit(result, ladder, block_id, arrays, part, tables) for name, part in limits.items()
    }


@dataclass(frozen=True)
class _Ranking:
    """The ranking of :func:`_rank`: the criterion as ranked (each block's, or for a block too
    short to judge any candidate the one before it, its ``source``), whether each ranked
    candidate fits each frame, the picked (gap, window, degree) per frame and the best per block."""

    crit: np.ndarray
    ranked: np.ndarray
    picks: tuple[np.ndarray, ...]
    best: tuple[np.ndarray, ...]
    source: np.ndarray


def _rank(crit: np.ndarray, valid: np.ndarray, block_id: np.ndarray) -> _Ranking:
    """The ranking of :func:`_choose_limit`: per block the candidates by their criterion
    ``crit`` (G, W, D, nb); in each frame the best that fits it."""
    F = block_id.size
    nb = crit.shape[-1]
    frames = np.arange(F)
    blocks = np.arange(nb)
    # a block too short to judge any candidate takes the ranking of the block before it
    judged = np.isfinite(crit).reshape(-1, nb).any(axis=0)
    source = np.maximum.accumulate(np.where(judged, blocks, 0))
    crit = crit[..., source]
    order = np.argsort(crit.reshape(-1, nb).T, axis=1, kind="stable")
    fits_flat = valid.reshape(-1, F)
    ranked = fits_flat[order[block_id], frames[:, None]]
    pick = order[block_id, np.argmax(ranked, axis=1)]
    gi, wi, di = np.unravel_index(pick, crit.shape[:3])
    bg, bw, bd = np.unravel_index(order[:, 0], crit.shape[:3])
    return _Ranking(crit, ranked, (gi, wi, di), (bg, bw, bd), source)


def _references(
    own: np.ndarray, arrays: _Blocked, part: slice, ladder: Ladder
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, ...]]:
    """Per gap and block the reference of :func:`_choose_limit` (the candidate of that gap with
    the smallest ``own`` error): its window and degree, and its frame-level series, mask,
    variances and own error in the candidates' layout, one window and degree each (G, 1, 1, ...)."""
    e, s2, m, own2 = arrays.e, arrays.s2, arrays.m, arrays.own2
    G, W, D = len(ladder.gaps), len(ladder.windows), len(ladder.degrees)
    nb = own.shape[-1]
    blocks = np.arange(nb)
    # per gap and block the reference: the candidate of that gap with the smallest own error
    best = np.argmin(own.reshape(G, W * D, nb), axis=1)
    rw, rd = np.unravel_index(best, (W, D))
    rg = np.arange(G)[:, None]
    has_ref = np.isfinite(own[rg, rw, rd, blocks])
    # the references' frame-level series, (G, c, nb, B)
    ref, ref_s2 = (np.swapaxes(a[rg, rw, rd, part, blocks], 1, 2) for a in (e, s2))
    ref_m = m[rg, rw, rd, blocks] * has_ref[..., None]
    ref = np.where(has_ref[:, None, :, None], ref, 0.0)
    ref_own = own2[rg, rw, rd, blocks][..., part]
    # the references in the candidates' layout, one window and degree each: (G, 1, 1, ...)
    R, Rm, Rs2, Rown = (a[:, None, None] for a in (ref, ref_m, ref_s2, ref_own))
    return (rw, rd), (R, Rm, Rs2, Rown)


def _apart2(
    arrays: _Blocked, part: slice, refs: tuple[np.ndarray, ...], keep: np.ndarray | None
) -> np.ndarray:
    """What sets each candidate apart from its gap's reference beyond the reference's error,
    squared (G, W, D, nb, c): for every candidate, or (``keep``, (G, W, D)) for those kept only,
    zero for the others (each kept one's numbers are those of the whole, to the bit)."""
    R, Rm, Rs2, Rown = refs
    ep, s2p, m = arrays.e[:, :, :, part], arrays.s2[:, :, :, part], arrays.m
    if keep is None:
        b2 = _bias2(ep, R, s2p, Rs2, m * Rm)
        return np.nan_to_num(np.maximum(np.sqrt(b2) - np.sqrt(Rown), 0.0), nan=0.0) ** 2
    out = np.zeros(arrays.own2[..., part].shape)
    gi, wi, di = np.nonzero(keep)
    if gi.size:
        # the kept candidates in a row, (K, 1, 1, ...): the layout _bias2's sums are written for
        def rows(a: np.ndarray, w: np.ndarray | int, d: np.ndarray | int) -> np.ndarray:
            return a[gi, w, d][:, None, None]

        b2 = _bias2(
            rows(ep, wi, di),
            rows(R, 0, 0),
            rows(s2p, wi, di),
            rows(Rs2, 0, 0),
            rows(m, wi, di) * rows(Rm, 0, 0),
        )
        apart = np.nan_to_num(np.maximum(np.sqrt(b2) - np.sqrt(rows(Rown, 0, 0)), 0.0), nan=0.0)
        out[gi, wi, di] = apart[:, 0, 0] ** 2
    return out


def _criterion(arrays: _Blocked, own2: np.ndarray, plateau2: np.ndarray) -> np.ndarray:
    """The criterion of :func:`_choose_limit`, (G, W, D, nb): the root-sum-square of each
    candidate's noise and truncation ``own2`` and ``plateau2`` per block, over the limit's
    components (inf where it cannot be judged)."""
    crit2 = (own2 + plateau2).sum(axis=-1)
    return np.where(np.isfinite(crit2) & (arrays.n >= arrays.least), np.sqrt(np.abs(crit2)), np.inf)


def _unchanged(
    ranking: _Ranking, low: np.ndarray, keep: np.ndarray, valid: np.ndarray, block_id: np.ndarray
) -> bool:
    """Whether leaving out the candidates not ``keep`` (their criterion taken as inf) changes no
    frame's pick: in every frame, the pick's criterion is below the lower bound ``low`` of the
    criterion of every candidate left out that fits the frame (or none such fits it)."""
    F = block_id.size
    gi, wi, di = ranking.picks
    least = (
        np.where(~keep[..., None] & valid, low[..., ranking.source[block_id]], np.inf)
        .reshape(-1, F)
        .min(axis=0)
    )
    pick = np.where(ranking.ranked.any(axis=1), ranking.crit[gi, wi, di, block_id], np.inf)
    return bool(((pick < least) | np.isinf(least)).all())


def _choose_limit(
    result: Scan, ladder: Ladder, block_id: np.ndarray, arrays: _Blocked, part: slice, tables: bool
) -> Choice:
    """One limit of :func:`choose` (the components ``part``): per gap and block the reference
    (the candidate of that gap with the smallest own error), each candidate's plateau against
    it, and per block the candidate of smallest error that fits each frame."""
    valid, n = arrays.valid, arrays.n
    noise2, mean_noise2, trunc2, own2 = arrays.noise2, arrays.mean_noise2, arrays.trunc2, arrays.own2
    F = block_id.size
    nb = int(block_id[-1]) + 1
    B = int(np.bincount(block_id).max())
    G = len(ladder.gaps)
    frames = np.arange(F)
    pos = frames - block_id * B
    blocks = np.arange(nb)
    own2_part = own2[..., part]  # noise and truncation: the criterion but for the plateau
    own = own2_part.sum(axis=-1)
    own = np.where(np.isfinite(own) & (n >= arrays.least), own, np.inf)
    (rw, rd), (R, Rm, Rs2, Rown) = _references(own, arrays, part, ladder)
    # each gap's plateau: its reference against the references of a few larger gaps
    gap_plateau2, strict2, compared = _gap_plateau(R, Rs2, Rm, Rown, G)
    compared = np.broadcast_to(compared, own.shape)
    # a candidate adds what sets it apart from its gap's reference, beyond the reference's error.
    # Without it, the criterion is a bound from below, reached by each reference; a candidate
    # whose bound exceeds in every block the best reference's criterion is never a block's best,
    # and is left out unless some frame where the best does not fit would have picked it
    low = _criterion(arrays, own2_part, gap_plateau2)
    keep = None if tables else (low <= low[np.arange(G)[:, None], rw, rd, blocks].min(axis=0)).any(axis=-1)
    plateau2 = gap_plateau2 + _apart2(arrays, part, (R, Rm, Rs2, Rown), keep)
    ranking = _rank(_criterion(arrays, own2_part, plateau2), valid, block_id)
    if keep is not None and not _unchanged(ranking, low, keep, valid, block_id):
        plateau2 = gap_plateau2 + _apart2(arrays, part, (R, Rm, Rs2, Rown), None)
        ranking = _rank(_criterion(arrays, own2_part, plateau2), valid, block_id)
    crit, ranked, (gi, wi, di), (bg, bw, bd) = ranking.crit, ranking.ranked, ranking.picks, ranking.best
    sums = np.nan_to_num(
        np.stack(
            [
                mean_noise2[bg, bw, bd, blocks][..., part].sum(axis=-1),
                trunc2[bg, bw, bd, blocks][..., part].sum(axis=-1),
                plateau2[bg, bw, bd, blocks].sum(axis=-1),
                strict2[bg, 0, 0, blocks].sum(axis=-1),
            ]
        ),
        nan=0.0,
    )
    return Choice(
        value=result.value[gi, wi, di, frames][:, part],
        noise=np.sqrt(noise2[gi, wi, di, part, block_id, pos]),
        truncation=np.sqrt(trunc2[gi, wi, di, block_id][:, part]),
        plateau=np.sqrt(plateau2[gi, wi, di, block_id]),
        gap=gi,
        window=wi,
        degree=di,
        missing=np.asarray(~ranked.any(axis=1)),
        settled=sums[3] <= SETTLED**2 * (sums[0] + sums[1]),
        confirmed=compared[bg, bw, bd, blocks],
        dominant=np.array(["noise", "truncation", "plateau"])[np.argmax(sums[:3], axis=0)],
        block=block_id,
        table=None
        if not tables
        else {
            "criterion": crit,
            "own": np.sqrt(own),
            "plateau": np.sqrt(plateau2.sum(axis=-1)),
            "reference_window": rw,
            "reference_degree": rd,
        },
    )


def systematic2(diff: np.ndarray, block_id: np.ndarray) -> np.ndarray:
    """Per frame, the mean square over its block of a difference series (F, c), its jitter taken
    out: the systematic part of a difference between two estimates."""
    nb = int(block_id[-1]) + 1
    B = int(np.bincount(block_id).max())
    finite = np.isfinite(diff).all(axis=-1)
    d = _blocked(diff[None, None, None], nb, B, finite[None, None, None])
    m = _blocked_mask(finite[None, None, None], nb, B)
    jitter = _series_jitter2(d, m)
    b2 = np.maximum(_ratio(_msum(d, m, d), m.sum(axis=-1), 1) - jitter, 0.0)
    return np.nan_to_num(b2[0, 0, 0][block_id], nan=0.0)


def correlation(parts: list[tuple[np.ndarray, np.ndarray]], block_id: np.ndarray) -> np.ndarray:
    """The correlation of a vector limit's error in every frame, (F, c, c), from its parts.

    Each part of δ is given by its size per frame and component ``p`` (F, c) and by samples of
    its direction ``v`` (F, c; NaN where there is none): the frame-to-frame differences of the
    estimate for the noise, the change to the next degree for the truncation, and so on. A
    part's correlation ``ρ`` is the second moment of its samples over the block, normalized
    (a component without samples is uncorrelated), and the error's covariance in a frame is
    ``C = Σ_parts ρ ∘ p pᵀ``, whose diagonal is ``δ² = Σ p²``: the result is ``C / δ δᵀ`` (the
    identity where δ vanishes). Every ``ρ`` is positive semidefinite and so, by Schur's product
    theorem, is each term and ``C``.
    """
    F, c = parts[0][0].shape
    nb = int(block_id[-1]) + 1
    eye = np.eye(c)
    C = np.zeros((F, c, c))
    for size, direction in parts:
        finite = np.isfinite(direction).all(axis=1)
        v = np.where(finite[:, None], direction, 0.0)
        second = np.zeros((nb, c, c))
        np.add.at(second, block_id, np.einsum("fi,fj->fij", v, v))
        spread = np.sqrt(np.einsum("bii->bi", second))
        with np.errstate(invalid="ignore", divide="ignore"):
            rho = second / (spread[:, :, None] * spread[:, None, :])
        known = (spread[:, :, None] > 0) & (spread[:, None, :] > 0)
        rho = np.where(known, rho, eye)
        C += rho[block_id] * size[:, :, None] * size[:, None, :]
    delta = np.sqrt(np.einsum("fii->fi", C))
    with np.errstate(invalid="ignore", divide="ignore"):
        R = C / (delta[:, :, None] * delta[:, None, :])
    known = (delta[:, :, None] > 0) & (delta[:, None, :] > 0)
    R = np.where(known, R, eye)
    # a frame whose parts are not all finite (no candidate fits there) knows no correlation
    whole = np.asarray(np.isfinite(R).all(axis=(1, 2)))
    R = np.where(whole[:, None, None], R, eye)
    # rounding can leave an entry a hair beyond ±1
    return np.clip(0.5 * (R + np.swapaxes(R, 1, 2)), -1.0, 1.0)
