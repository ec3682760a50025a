"""Local least-squares polynomials, many windows at once (pure numpy, no loops over windows).

A window is ``w`` abscissae ``u`` (offsets from the evaluation point) and
values ``y`` with ``c`` components. The fit of degree ``p`` is solved by a
batched QR factorisation in the scaled variable ``xi = u / max|u|``, which
keeps the Vandermonde matrices well conditioned whatever the grid spacing.
The k-th derivative at ``u = 0`` is ``k! coef_k / scale^k``; its statistical
error is the residual scatter propagated through the least-squares weights.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np


def vander(x: np.ndarray, degree: int) -> np.ndarray:
    """``x**q`` for ``q = 0 .. degree`` along a new last axis, by repeated products (numpy's
    power of a float array costs about ten products per element)."""
    x = np.asarray(x, dtype=float)
    out = np.empty((*x.shape, degree + 1))
    out[..., 0] = 1.0
    for q in range(1, degree + 1):
        np.multiply(out[..., q - 1], x, out=out[..., q])
    return out


#: m·n·k of one product in :func:`thin_product`: OpenBLAS runs a product this small on one thread
SERIAL_PRODUCT = 1 << 17


def thin_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for a tall 2-D ``a`` (N, k) and a small ``b`` (k, n), in blocks of rows.

    Such a product moves N (k + n) numbers for 2 N k n operations: memory, not arithmetic,
    bounds it, and OpenBLAS's threads (which it starts for a product of more than about 2¹⁸
    operations) cost more than they give; on a machine whose cores are busy they wait for each
    other, three times as long. In blocks below that size each product runs on one thread, with
    the same kernel and so the same rounding as the whole product.
    """
    N, k = a.shape
    n = b.shape[1]
    rows = max(1, SERIAL_PRODUCT // max(k * n, 1))
    if N <= rows:
        return a @ b
    out = np.empty((N, n), dtype=np.result_type(a, b))
    for start in range(0, N, rows):  # a few dozen blocks at most: a loop over blocks, not samples
        np.matmul(a[start : start + rows], b, out=out[start : start + rows])
    return out


def derivative_powers(x: np.ndarray, degree: int, k: int) -> np.ndarray:
    """The k-th derivatives of the monomials ``x**q``, ``q = 0 .. degree``, at ``x``:
    ``q!/(q-k)! x**(q-k)``, zero for ``q < k``; along a new last axis."""
    x = np.asarray(x, dtype=float)
    out = np.zeros((*x.shape, degree + 1))
    if k <= degree:
        falling = np.array([math.perm(q, k) for q in range(k, degree + 1)], dtype=float)
        np.multiply(vander(x, degree - k), falling, out=out[..., k:])
    return out


@dataclass(frozen=True)
class Fit:
    """Polynomial fits of ``F`` windows: ``coef`` (F, p+1, c) in ``xi = u / scale``."""

    coef: np.ndarray
    scale: np.ndarray
    #: residual variance per component, (F, c) (0 when the fit interpolates)
    s2: np.ndarray
    #: diagonal of (VᵀV)⁻¹, (F, p+1): the variance of coef_k per unit residual variance
    cov: np.ndarray

    @property
    def degree(self) -> int:
        return self.coef.shape[1] - 1

    def derivative(self, k: int, at: np.ndarray | None = None) -> np.ndarray:
        """The k-th derivative, (F, c), at ``u = at`` (F,) or at ``u = 0``."""
        p = self.degree
        if k > p:
            return np.zeros((self.coef.shape[0], self.coef.shape[2]))
        xi = np.zeros(self.coef.shape[0]) if at is None else at / self.scale
        value = np.einsum("fj,fjc->fc", derivative_powers(xi, p, k)[:, k:], self.coef[:, k:])
        return value / self.scale[:, None] ** k

    def stat_error(self, k: int) -> np.ndarray:
        """Standard error of the k-th derivative at ``u = 0`` from the residual scatter, (F, c)."""
        if k > self.degree:
            return np.zeros_like(self.s2)
        factor = math.factorial(k) / self.scale**k
        return factor[:, None] * np.sqrt(self.s2 * self.cov[:, k, None])


def fit(u: np.ndarray, y: np.ndarray, degree: int) -> Fit:
    """Least-squares polynomial of ``degree`` through each window: ``u`` (F, w), ``y`` (F, w, c)."""
    w = u.shape[1]
    scale = np.abs(u).max(axis=1)
    scale = np.where(scale > 0, scale, 1.0)
    V = vander(u / scale[:, None], degree)
    Q, R = np.linalg.qr(V)
    coef = np.linalg.solve(R, np.einsum("fwk,fwc->fkc", Q, y))
    resid = y - np.einsum("fwk,fkc->fwc", V, coef)
    dof = w - degree - 1
    s2 = (resid**2).sum(axis=1) / dof if dof > 0 else np.zeros((u.shape[0], y.shape[2]))
    Rinv = np.linalg.inv(R)
    cov = (Rinv**2).sum(axis=2)
    return Fit(coef, scale, s2, cov)


def time_weights(t: np.ndarray, half: int, degree: int, order: int) -> np.ndarray:
    """Weights of the ``order``-th time derivative at each centred window of ``2 half + 1`` frames.

    Returns (m - 2 half, 2 half + 1): row j gives the derivative at frame
    ``j + half`` as a weighted sum of frames ``j .. j + 2 half``.
    """
    length = 2 * half + 1
    windows = np.lib.stride_tricks.sliding_window_view(t, length)
    u = windows - windows[:, half : half + 1]
    scale = np.abs(u).max(axis=1)
    V = vander(u / scale[:, None], degree)
    Q, R = np.linalg.qr(V)
    rows = np.linalg.solve(R, np.swapaxes(Q, 1, 2))
    return math.factorial(order) * rows[:, order] / scale[:, None] ** order


def time_derivative(t: np.ndarray, A: np.ndarray, half: int, degree: int, order: int) -> np.ndarray:
    """The ``order``-th time derivative of ``A`` (m, ...) at fixed node, NaN where no window fits.

    Each node's history is fitted by a polynomial of ``degree`` over the
    ``2 half + 1`` frames centred on the frame (the material derivative).
    """
    m = A.shape[0]
    out = np.full(A.shape, np.nan)
    if m < 2 * half + 1:
        return out
    weights = time_weights(t, half, degree, order)
    windows = np.lib.stride_tricks.sliding_window_view(A, 2 * half + 1, axis=0)
    out[half : m - half] = np.einsum("jl,j...l->j...", weights, windows)
    return out


def time_derivative_shifted(t: np.ndarray, A: np.ndarray, half: int, degree: int, order: int) -> np.ndarray:
    """:func:`time_derivative` in every frame: the first and last ``half`` frames, whose centred
    window does not fit, take the record's first or last ``2 half + 1`` frames instead (the fit
    evaluated off its centre), NaN only when the record is shorter than a window."""
    out = time_derivative(t, A, half, degree, order)
    m, length = A.shape[0], 2 * half + 1
    if m < length:
        return out
    for j in (*range(half), *range(m - half, m)):  # at most 2 half frames, each its own weights
        start = 0 if j < half else m - length
        u = t[start : start + length] - t[j]
        scale = np.abs(u).max()
        Q, R = np.linalg.qr(vander(u / scale, degree))
        weights = math.factorial(order) * np.linalg.solve(R, Q.T)[order] / scale**order
        out[j] = np.einsum("l,l...->...", weights, A[start : start + length])
    return out


@dataclass(frozen=True)
class Polynomials:
    """Least-squares polynomials of every degree ``0..P`` through ``F`` windows at once.

    A window holds ``w`` abscissae ``r`` (F, w) and values (F, w, c). In the
    local variable ``x = (r - centre) / half`` (in [-1, 1]) the fits are
    expanded in polynomials ``q_i`` orthonormal on the window's points, so
    that the fit of degree p is the first ``p + 1`` terms of one expansion:
    every degree comes from one factorisation, and the coefficients of
    different degrees are uncorrelated, each with the residual variance. On a
    uniform grid every window has the same points in x and one basis serves
    all frames.
    """

    #: coefficients in the orthonormal basis, (F, P+1, c)
    coef: np.ndarray
    #: residual sum of squares of the fit of each degree, (F, P+1, c)
    sse: np.ndarray
    #: monomial coefficients of the basis, q_i(x) = Σ_m basis[..., m, i] x^m: (P+1, P+1) or (F, P+1, P+1)
    basis: np.ndarray
    centre: np.ndarray
    half: np.ndarray
    #: points per window
    w: int

    @property
    def degree(self) -> int:
        return self.coef.shape[1] - 1

    def _terms(self, k: int, at: np.ndarray | None) -> np.ndarray:
        """``d^k q_i / dr^k`` at ``r = at`` (default r = 0), (F, P+1)."""
        P = self.degree
        x = (0.0 if at is None else at) - self.centre
        x = x / self.half
        powers = derivative_powers(x, P, k)
        basis = self.basis if self.basis.ndim == 3 else self.basis[None]
        return np.einsum("fm,fmi->fi", powers, basis) / self.half[:, None] ** k

    def derivatives(self, k: int, at: np.ndarray | None = None) -> np.ndarray:
        """The k-th r-derivative at ``r = at`` (F,) or at r = 0 of the fit of each degree, (F, P+1, c)."""
        terms = self._terms(k, at)
        return np.cumsum(terms[:, :, None] * self.coef, axis=1)

    def variance_factor(self, k: int, at: np.ndarray | None = None) -> np.ndarray:
        """Variance of those derivatives per unit residual variance, (F, P+1)."""
        return np.cumsum(self._terms(k, at) ** 2, axis=1)

    def derivatives_and_variance(self, k: int, at: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`derivatives` and :meth:`variance_factor` from one evaluation of the basis."""
        terms = self._terms(k, at)
        return np.cumsum(terms[:, :, None] * self.coef, axis=1), np.cumsum(terms**2, axis=1)

    def s2(self) -> np.ndarray:
        """Residual variance of the fit of each degree, (F, P+1, c) (NaN without degrees of freedom)."""
        dof = self.w - np.arange(self.degree + 1) - 1
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(dof[None, :, None] > 0, self.sse / np.maximum(dof, 1)[None, :, None], np.nan)


@dataclass(frozen=True)
class Abscissae:
    """Windows' abscissae ``r`` (F, w) in the local variable ``x = (r - centre) / half`` of
    :class:`Polynomials`, and whether every window has the same points in x (a uniform grid)."""

    centre: np.ndarray
    half: np.ndarray
    x: np.ndarray
    uniform: bool

    def part(self, rows: slice | np.ndarray, r: np.ndarray) -> Abscissae:
        """The abscissae of some of the windows (``r``, theirs): these rows' where every window has
        the same points (so have some of them), else made from ``r``."""
        if not (self.uniform and r.shape[0]):
            return abscissae(r)
        return Abscissae(self.centre[rows], self.half[rows], self.x[rows], True)


def abscissae(r: np.ndarray) -> Abscissae:
    """The local variable of :func:`polynomials` for the windows ``r`` (F, w): made once, it
    serves fits of several degrees or values over the same windows."""
    centre = 0.5 * (r[:, 0] + r[:, -1])
    half = 0.5 * (r[:, -1] - r[:, 0])
    half = np.where(half != 0, half, 1.0)
    x = (r - centre[:, None]) / half[:, None]
    return Abscissae(centre, half, x, bool(r.shape[0] and np.ptp(x, axis=0).max() < 1e-9))


def polynomials(
    r: np.ndarray | Abscissae, y: np.ndarray, degree: int, *, residuals: bool = True
) -> Polynomials:
    """Fits of every degree up to ``degree`` of ``y`` (F, w, c) at abscissae ``r`` (F, w) (or
    their :func:`abscissae`).

    Without ``residuals`` the residual sums are not computed (``sse`` is NaN): for fits that are
    only evaluated, the coefficients alike, at half the cost."""
    local = r if isinstance(r, Abscissae) else abscissae(r)
    centre, half, x = local.centre, local.half, local.x
    F, w = x.shape
    P = min(degree, w - 1)
    if local.uniform:
        # a uniform grid: the same points in every window, one factorisation for all
        Q, R = np.linalg.qr(vander(x[0], P))
        basis = np.linalg.inv(R)
        coef = np.matmul(Q.T, y)
    else:
        Q, R = np.linalg.qr(vander(x, P))
        basis = np.linalg.inv(R)
        coef = np.matmul(np.swapaxes(Q, 1, 2), y)
    if residuals:
        fitted = np.matmul(Q, coef)
        np.subtract(y, fitted, out=fitted)
        top = np.einsum("fwc,fwc->fc", fitted, fitted)
        # lower degrees leave out the higher terms: the residual grows by their squares (no cancellation)
        tail = np.cumsum((coef**2)[:, ::-1], axis=1)[:, ::-1]
        sse = top[:, None] + np.concatenate([tail[:, 1:], np.zeros_like(tail[:, :1])], axis=1)
    else:
        sse = np.broadcast_to(np.nan, coef.shape)
    if P < degree:
        pad = degree - P
        coef = np.concatenate([coef, np.zeros((F, pad, y.shape[2]))], axis=1)
        sse = np.concatenate([sse, np.zeros((F, pad, y.shape[2]))], axis=1)
        eye = np.zeros((degree + 1, degree + 1))
        eye[: P + 1, : P + 1] = basis if basis.ndim == 2 else 0.0
        basis = eye if basis.ndim == 2 else np.pad(basis, ((0, 0), (0, pad), (0, pad)))
    return Polynomials(coef, sse, basis, centre, half, w)


def evaluate(poly: Polynomials, k: int, r: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """The k-th r-derivative of the degree-``degree`` fit at many points ``r`` (F, J) of each window:
    the values (F, J, c) and their variance per unit residual variance (F, J)."""
    return evaluate_degrees(poly, k, r, (degree,))[0]


def evaluate_degrees(
    poly: Polynomials, k: int, r: np.ndarray, degrees: Sequence[int]
) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`evaluate` for each of ``degrees``, the basis evaluated at ``r`` once for all."""
    P = poly.degree
    x = (r - poly.centre[:, None]) / poly.half[:, None]
    powers = derivative_powers(x, P, k)
    if poly.basis.ndim == 2:
        every = powers @ poly.basis
    else:
        every = np.einsum("fjm,fmi->fji", powers, poly.basis)
    out = []
    for degree in degrees:
        terms = every[..., : degree + 1] / poly.half[:, None, None] ** k
        value = np.einsum("fji,fic->fjc", terms, poly.coef[:, : degree + 1])
        out.append((value, (terms**2).sum(axis=-1)))
    return out


def groups(keys: np.ndarray, mask: np.ndarray | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """The distinct columns of the integer ``keys`` (K, F) among the columns ``mask`` (default
    all), in lexicographic order, each with its columns in increasing order: what
    ``np.unique(keys[:, mask], axis=1)`` and a mask per column give, by one sort of F columns."""
    keys = np.asarray(keys)
    cols = np.arange(keys.shape[1]) if mask is None else np.flatnonzero(mask)
    if not cols.size:
        return []
    order = cols[np.lexsort(keys[::-1][:, cols])]  # stable: each group's columns stay increasing
    ordered = keys[:, order]
    cut = np.flatnonzero((ordered[:, 1:] != ordered[:, :-1]).any(axis=0)) + 1
    bounds = zip(np.concatenate([[0], cut]), np.concatenate([cut, [order.size]]), strict=True)
    return [(ordered[:, a], order[a:b]) for a, b in bounds]


def gather(A: Any, frames: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """``A[frames, nodes]`` of a node field (m, n, c) at broadcasting integer arrays of frames and
    nodes (within range). A stored, C-contiguous record is read as m n records of c values each,
    by one flat index array (not two broadcast ones, nor c values one by one): the same values,
    read about three times faster."""
    if not (isinstance(A, np.ndarray) and A.ndim == 3 and A.flags.c_contiguous and A.size):
        return np.asarray(A[frames, nodes])
    m, n, c = A.shape
    records = A.reshape(m * n, c).view(np.dtype((np.void, c * A.itemsize))).reshape(m * n)
    index = frames * n + nodes
    return np.take(records, index).view(A.dtype).reshape(*index.shape, c)


#: the time windows of some frames and, per degree, the weights of a derivative over them
#: (:func:`time_weights_at`)
TimeWeights = tuple[np.ndarray, list[np.ndarray | None]]


def time_weights_at(
    t: np.ndarray, frames: np.ndarray, half: int, degrees: tuple[int, ...], order: int
) -> TimeWeights:
    """The frames of each of ``frames``' time windows (F, w) (centred where they fit, shifted
    inwards at the record's ends) and, per degree, the weights of the ``order``-th derivative at
    the frame over them (F, w), None where the degree is below the order (the derivative is 0)."""
    m = t.shape[0]
    w = min(2 * half + 1, m)
    start = np.clip(frames - half, 0, m - w)
    idx = start[:, None] + np.arange(w)
    u = t[idx] - t[frames][:, None]
    scale = np.abs(u).max(axis=1)
    scale = np.where(scale > 0, scale, 1.0)
    weights: list[np.ndarray | None] = []
    for d in degrees:
        q = min(d, w - 1)
        Q, R = np.linalg.qr(vander(u / scale[:, None], q))
        rows = np.linalg.solve(R, np.swapaxes(Q, 1, 2))
        weights.append(
            None if order > q else math.factorial(order) * rows[:, order] / scale[:, None] ** order
        )
    return idx, weights


#: history values gathered at once by :func:`_apply_weights` (memory bound of a read, 8 MB)
HISTORY_BUDGET = 1 << 20
#: consecutive frames that :class:`TimeDerivative` reads as one slab of the record
RUN = 4


def _apply_weights(
    A: np.ndarray, idx: np.ndarray, weights: list[np.ndarray | None], nodes: np.ndarray, rows: int = 0
) -> list[np.ndarray]:
    """Per weights of :func:`time_weights_at`, the weighted sums over the time windows ``idx``
    (F, w) of ``A`` (m, n, c) at the nodes ``nodes`` (F, J): (F, J, c) each (zero for None); the
    histories are gathered in chunks of ``rows`` frames (default: within HISTORY_BUDGET)."""
    F, J = nodes.shape
    c = A.shape[2]
    rows = rows or max(1, HISTORY_BUDGET // max(idx.shape[1] * J * c, 1))
    outs = [np.zeros((F, J, c)) if wt is None else np.empty((F, J, c)) for wt in weights]
    for a in range(0, F, rows):  # chunks of frames: a loop over blocks, not samples
        b = slice(a, a + rows)
        history = gather(A, idx[b][:, :, None], nodes[b][:, None, :])
        for wt, out in zip(weights, outs, strict=True):
            if wt is not None:
                out[b] = np.einsum("fl,fljc->fjc", wt[b], history)
    return outs


def node_time_derivative(
    t: np.ndarray,
    A: np.ndarray,
    frames: np.ndarray,
    nodes: np.ndarray,
    half: int,
    degree: int | tuple[int, ...],
    order: int,
    weights: TimeWeights | None = None,
) -> np.ndarray | tuple[np.ndarray, ...]:
    """The ``order``-th time derivative of ``A`` (m, n, c) at ``frames`` (F,) and, in each, the
    nodes ``nodes`` (F, J): a polynomial of ``degree`` over ``2 half + 1`` frames at fixed node,
    centred where it fits and shifted inwards at the record's ends (so that every frame has one).
    Returns (F, J, c); the histories are gathered in chunks of frames. ``degree`` may be a tuple
    of degrees: then a tuple of results, from one gathering of the histories. ``weights``: those of
    :func:`time_weights_at` for these frames, when they are known already."""
    degrees = degree if isinstance(degree, tuple) else (degree,)
    idx, wts = weights if weights is not None else time_weights_at(t, frames, half, degrees, order)
    outs = _apply_weights(A, idx, wts, nodes, rows=256)
    return tuple(outs) if isinstance(degree, tuple) else outs[0]


class TimeDerivative:
    """:func:`time_derivative` of ``A`` (m, n, c) (with ``shifted``, :func:`time_derivative_shifted`)
    computed where it is read, not stored: indexed like the (m, n, c) array it stands for, by
    ``[frames, nodes]`` (integer arrays that broadcast, or a slice of nodes) and optionally a
    component, each read computes the frames and nodes it reads only (its histories gathered
    within HISTORY_BUDGET), so that memory does not grow with the record. The values are those
    of the stored derivative, bit for bit (the same weights, each frame's sum alike)."""

    def __init__(self, t: np.ndarray, A: np.ndarray, half: int, degree: int, order: int, *, shifted: bool):
        m = A.shape[0]
        self.A = A
        self.shape: tuple[int, ...] = tuple(A.shape)
        self.ndim = 3
        self.t, self.half, self.degree, self.order = t, half, degree, order
        frames = np.arange(m)
        self._idx, weights = time_weights_at(t, frames, half, (degree,), order)
        self._weights = weights
        length = 2 * half + 1
        # where the stored derivative is NaN: no window fits; unshifted, also the ends' frames
        self._nan = np.full(m, m < length) if shifted else (frames < half) | (frames >= m - half)

    def weights_at(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Its time windows at ``frames`` and its weights there (:func:`time_weights_at`, made for
        every frame of the record: each frame's are its own)."""
        weights = self._weights[0]
        return self._idx[frames], None if weights is None else weights[frames]

    def _read(self, frames: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """At ``frames`` (F,) and, in each, ``nodes`` (F, J): (F, J, c), from the rows of the
        frames read over the range of nodes read (:meth:`_rows`)."""
        F, J = nodes.shape
        if not (F and J):
            return np.empty((F, J, self.shape[2]))
        lo, hi = int(nodes.min()), int(nodes.max()) + 1
        unique, inverse = np.unique(frames, return_inverse=True)
        out = gather(self._rows(unique, lo, hi), inverse.reshape(-1, 1), nodes - lo)
        out[self._nan[frames]] = np.nan
        return out

    def _rows(self, frames: np.ndarray, lo: int, hi: int) -> np.ndarray:
        """At the sorted ``frames`` and nodes ``lo:hi``, (F, hi - lo, c). A run of consecutive
        centred frames is one slab of the record, its windows a view (:func:`time_derivative`'s
        sum); the record's ends and isolated frames gather their own windows."""
        m = self.shape[0]
        half = self._idx.shape[1] // 2
        wt = self._weights[0]
        out = np.zeros((frames.size, hi - lo, self.shape[2]))
        if wt is None:
            return out
        # runs of at least RUN consecutive centred frames, each within the history budget
        centred = (frames >= half) & (frames < m - half) & (self._idx.shape[1] == 2 * half + 1)
        cut = np.flatnonzero((np.diff(frames) != 1) | ~centred[1:] | ~centred[:-1]) + 1
        starts, stops = np.concatenate([[0], cut]), np.concatenate([cut, [frames.size]])
        per = max(RUN, HISTORY_BUDGET // max((hi - lo) * self.shape[2] * (2 * half + 1), 1))
        slab = np.zeros(frames.size, dtype=bool)
        for a, b in zip(starts, stops, strict=True):  # runs and chunks of frames, not samples
            if b - a < RUN or not centred[a]:
                continue
            slab[a:b] = True
            for c in range(a, b, per):
                d = min(c + per, b)
                f0, f1 = frames[c] - half, frames[d - 1] + half + 1
                windows = np.lib.stride_tricks.sliding_window_view(self.A[f0:f1, lo:hi], 2 * half + 1, axis=0)
                out[c:d] = np.einsum("jl,j...l->j...", wt[frames[c:d]], windows)
        rest = np.flatnonzero(~slab)
        if rest.size:
            nodes = np.broadcast_to(np.arange(lo, hi), (rest.size, hi - lo))
            out[rest] = _apply_weights(self.A, self._idx[frames[rest]], [wt[frames[rest]]], nodes)[0]
        return out

    def __getitem__(self, key: Any) -> np.ndarray:
        key = key if isinstance(key, tuple) else (key,)
        m, n = self.shape[:2]
        which, at = key[0], key[1] if len(key) > 1 else slice(None)
        frames = np.arange(m)[which] if isinstance(which, slice) else np.asarray(which)
        if isinstance(at, slice):
            nodes = np.arange(n)[at]
            flat = frames.reshape(-1)
            out = self._read(flat, np.broadcast_to(nodes, (flat.size, nodes.size)))
            out = out.reshape(*frames.shape, nodes.size, self.shape[2])
        else:
            f, j = np.broadcast_arrays(frames, np.asarray(at))
            shape = f.shape
            f2 = f.reshape(-1, shape[-1] if f.ndim else 1)
            j2 = j.reshape(f2.shape)
            if (f2 == f2[:, :1]).all():  # one frame per row: the rows' nodes read together
                out = self._read(f2[:, 0], j2)
            else:
                out = self._read(f2.reshape(-1), j2.reshape(-1, 1))
            out = out.reshape(*shape, self.shape[2])
        return out[(Ellipsis, *key[2:])] if len(key) > 2 else out


#: a node field (m, n, c): stored, or a time derivative computed where it is read
Field = np.ndarray | TimeDerivative
