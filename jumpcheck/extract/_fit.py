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
from dataclasses import dataclass

import numpy as np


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
        j = np.arange(k, p + 1)
        falling = np.array([math.perm(int(jj), k) for jj in j], dtype=float)
        powers = xi[:, None] ** (j - k)
        value = np.einsum("fj,fjc->fc", falling * powers, self.coef[:, k:])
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
    V = (u / scale[:, None])[..., None] ** np.arange(degree + 1)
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
    V = (u / scale[:, None])[..., None] ** np.arange(degree + 1)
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
