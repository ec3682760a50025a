"""Jump conditions of an inextensible elastica (seed section "A point discontinuity
in an elastica", Lagrangian density ``elasticalagrangiandensity``).

Side kernels: a side's named arrays in (keywords), a :class:`~._jump.Term`
out. Vectors are ``(N, 3)``, scalars ``(N,)`` (a leading 1 broadcasts);
``s0_dot`` is ∂t s0, ``M`` the rotary inertia density and ``B`` the bending
modulus. The conditions shared with the string (position, velocity
compatibility, ``|X_s| = 1``, mass) are the string's own kernels. Where the
norms of a side's vectors are given (``X_s_norm``, ``X_tts_norm``, ...), a
term ``c v`` is sized ``|c| |v|`` without another norm; where their squares are
(``X_t_sq``, ``X_ss_sq``, ``X_ts_sq``: the squares the norms were taken of),
``X_t·X_t`` and the like are not formed again.
"""

from __future__ import annotations

import numpy as np

from . import string
from ._jump import Jump, Term, dot, norm, scaled, square, term


def tangent(*, X_s: np.ndarray, X_s_norm: np.ndarray | None = None) -> Term:
    """One side of ``[[X_s]]``: whether the tangent is continuous (the smooth form's premise)."""
    return term(X_s, X_s_norm)


def inextensibility_derivatives(
    *,
    X_s: np.ndarray,
    X_ss: np.ndarray,
    X_sss: np.ndarray,
    X_ts: np.ndarray,
    X_tts: np.ndarray,
    X_s_norm: np.ndarray | None = None,
    X_ss_norm: np.ndarray | None = None,
    X_sss_norm: np.ndarray | None = None,
    X_ts_norm: np.ndarray | None = None,
    X_tts_norm: np.ndarray | None = None,
    X_ss_sq: np.ndarray | None = None,
    X_ts_sq: np.ndarray | None = None,
) -> list[Jump]:
    """Derivatives of ``X_s·X_s = 1`` on one side: ∂s, ∂t, ∂t² and ∂s² of it, halved.

    ``X_s·X_ss = 0``, ``X_s·X_ts = 0``, ``X_s·X_tts + X_ts·X_ts = 0`` (the
    identity the seed uses after eq. ``energyjumpelastica``) and
    ``X_s·X_sss + X_ss·X_ss = 0`` (without it an ``X_sss`` that lacks its
    ``-κ² X_s`` part would shift P by ``B κ² X_s`` unnoticed). A dot product
    ``a·b`` is scaled by ``|a| |b|``, its largest possible size (the ``*_norm``: the norms when
    they are known already; the ``*_sq``: the squares).
    """
    length = norm(X_s, X_s_norm)
    spin, bend = square(X_ts, X_ts_sq), square(X_ss, X_ss_sq)
    return [
        Jump(dot(X_s, X_ss), length * norm(X_ss, X_ss_norm)),
        Jump(dot(X_s, X_ts), length * norm(X_ts, X_ts_norm)),
        Jump(dot(X_s, X_tts) + spin, length * norm(X_tts, X_tts_norm) + spin),
        Jump(dot(X_s, X_sss) + bend, length * norm(X_sss, X_sss_norm) + bend),
    ]


def tangent_rate(
    *,
    X_ts: np.ndarray,
    X_ss: np.ndarray,
    s0_dot: np.ndarray,
    X_ts_norm: np.ndarray | None = None,
    X_ss_norm: np.ndarray | None = None,
) -> Term:
    """One side of ``[[X_ts + s0_dot X_ss]] = 0``: the rate of change of the tangent at the moving
    contact. Where the tangent is continuous, ``[[X_s(s0(t), t)]] = 0`` holds for all t, and its
    total time derivative is this condition (as eq. ``compatibility`` follows from ``[[X]] = 0``)."""
    return term(X_ts, X_ts_norm) + scaled(s0_dot, X_ss, X_ss_norm)


def momentum(
    *,
    sigma: np.ndarray,
    X_s: np.ndarray,
    X_t: np.ndarray,
    mu: np.ndarray,
    X_tts: np.ndarray,
    X_sss: np.ndarray,
    s0_dot: np.ndarray,
    M: np.ndarray,
    B: np.ndarray,
    X_s_norm: np.ndarray | None = None,
    X_t_norm: np.ndarray | None = None,
    X_tts_norm: np.ndarray | None = None,
    X_sss_norm: np.ndarray | None = None,
) -> Term:
    """One side of eq. ``momentumjumpelastica``: ``F + mu s0_dot X_t``,
    ``F = M X_tts - B X_sss + sigma X_s``."""
    return (
        string.momentum(
            sigma=sigma, X_s=X_s, X_t=X_t, mu=mu, s0_dot=s0_dot, X_s_norm=X_s_norm, X_t_norm=X_t_norm
        )
        + scaled(M, X_tts, X_tts_norm)
        + scaled(-B, X_sss, X_sss_norm)
    )


def torque(
    *,
    X_ss: np.ndarray,
    X_ts: np.ndarray,
    s0_dot: np.ndarray,
    M: np.ndarray,
    B: np.ndarray,
    X_ss_norm: np.ndarray | None = None,
    X_ts_norm: np.ndarray | None = None,
) -> Term:
    """One side of eq. ``momentumjumpelasticatorque``: ``B X_ss + M s0_dot X_ts``."""
    return scaled(B, X_ss, X_ss_norm) + scaled(M * s0_dot, X_ts, X_ts_norm)


def bending_energy(
    *,
    X_ss: np.ndarray,
    X_ts: np.ndarray,
    s0_dot: np.ndarray,
    M: np.ndarray,
    B: np.ndarray,
    X_ss_sq: np.ndarray | None = None,
    X_ts_sq: np.ndarray | None = None,
) -> Term:
    """``B X_ss·X_ts + ½ s0_dot (M X_ts·X_ts + B X_ss·X_ss)``: one side of eq.
    ``energyjumpelasticasmooth``, and the bending part of eq. ``energyjumpelastica``."""
    return (
        term(B * dot(X_ss, X_ts))
        + term(0.5 * M * s0_dot * square(X_ts, X_ts_sq))
        + term(0.5 * B * s0_dot * square(X_ss, X_ss_sq))
    )


def energy(
    *,
    sigma: np.ndarray,
    X_s: np.ndarray,
    X_t: np.ndarray,
    mu: np.ndarray,
    X_ss: np.ndarray,
    X_sss: np.ndarray,
    X_ts: np.ndarray,
    X_tts: np.ndarray,
    s0_dot: np.ndarray,
    M: np.ndarray,
    B: np.ndarray,
    X_t_sq: np.ndarray | None = None,
    X_ss_sq: np.ndarray | None = None,
    X_ts_sq: np.ndarray | None = None,
) -> Term:
    """One side of the bracket of eq. ``energyjumpelastica``:
    ``B X_ss·X_ts + F·X_t + ½ s0_dot (mu X_t·X_t + M X_ts·X_ts + B X_ss·X_ss)``.

    Its jump is ``W = E + ½ P·(X_t+ + X_t-)`` (see :mod:`jumpcheck.kernels.supplies`).
    """
    return (
        string.energy(sigma=sigma, X_s=X_s, X_t=X_t, mu=mu, s0_dot=s0_dot, X_t_sq=X_t_sq)
        + term(M * dot(X_tts, X_t))
        + term(-B * dot(X_sss, X_t))
        + bending_energy(X_ss=X_ss, X_ts=X_ts, s0_dot=s0_dot, M=M, B=B, X_ss_sq=X_ss_sq, X_ts_sq=X_ts_sq)
    )


def momentum_smooth(
    *,
    X_tts: np.ndarray,
    X_sss: np.ndarray,
    sigma: np.ndarray,
    tangent: np.ndarray,
    M: np.ndarray,
    B: np.ndarray,
    X_tts_norm: np.ndarray | None = None,
    X_sss_norm: np.ndarray | None = None,
) -> Term:
    """One side of the smooth-tangent form of eq. ``momentumjumpelastica`` (the first of the
    three equations ending in ``energyjumpelasticasmooth``): its jump is
    ``P = [[M X_tts - B X_sss]] + [[sigma]] X_s``, with the common ``tangent`` X_s."""
    return scaled(M, X_tts, X_tts_norm) + scaled(-B, X_sss, X_sss_norm) + term(sigma[:, None] * tangent)


__all__ = [
    "bending_energy",
    "energy",
    "inextensibility_derivatives",
    "momentum",
    "momentum_smooth",
    "tangent",
    "tangent_rate",
    "torque",
]
