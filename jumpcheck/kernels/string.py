"""Jump conditions of an inextensible string (seed section "A point discontinuity in a string").

Pure vectorized functions of one-sided limits. Vectors are ``(N, 3)``,
scalars ``(N,)`` (a leading 1 broadcasts); ``s0_dot`` is ∂t s0. Each returns a
:class:`~jumpcheck.kernels._jump.Jump` (``value``, ``scale``) or, for one side,
the tuple of that side's terms.
"""

from __future__ import annotations

import numpy as np

from ._jump import Jump, Term, dot, jump, norm


def position(X_plus: np.ndarray, X_minus: np.ndarray) -> Jump:
    """``[[X]] = 0``: both sides meet at the discontinuity."""
    return jump((X_plus,), (X_minus,))


def spatial_velocity_terms(X_t, X_s, s0_dot, X_t_norm=None, X_s_norm=None):
    """One side of eq. ``compatibility``: ``X_t + s0_dot X_s``, the kink's spatial velocity.

    With the norms of X_t and X_s given, the terms carry their magnitudes.
    """
    moving = s0_dot[:, None] * X_s
    if X_t_norm is None or X_s_norm is None:
        return X_t, moving
    return Term(X_t, X_t_norm), Term(moving, np.abs(s0_dot) * X_s_norm)


def velocity_compatibility(plus, minus, s0_dot) -> Jump:
    """Eq. ``compatibility``: ``[[X_t + s0_dot X_s]] = 0``.

    ``plus`` and ``minus`` are ``(X_t, X_s)`` or ``(X_t, X_s, |X_t|, |X_s|)``.
    """
    X_t_p, X_s_p, *norms_p = plus
    X_t_m, X_s_m, *norms_m = minus
    return jump(
        spatial_velocity_terms(X_t_p, X_s_p, s0_dot, *norms_p),
        spatial_velocity_terms(X_t_m, X_s_m, s0_dot, *norms_m),
    )


def inextensibility(X_s: np.ndarray, X_s_norm: np.ndarray | None = None) -> Jump:
    """``|X_s| - 1 = 0`` on one side (arc length is the material coordinate)."""
    length = norm(X_s) if X_s_norm is None else X_s_norm
    return Jump(length - 1.0, length + 1.0)


def mass(mu_plus: np.ndarray, mu_minus: np.ndarray) -> Jump:
    """``[[mu]] = 0``: the string carries the same mass per length on both sides."""
    return jump((mu_plus,), (mu_minus,))


def momentum_terms(sigma, X_s, X_t, mu, s0_dot, X_s_norm=None, X_t_norm=None):
    """One side of eq. ``momentumjump``: ``sigma X_s + mu s0_dot X_t``.

    With the norms of X_s and X_t given, the terms carry their magnitudes.
    """
    flux = (mu * s0_dot)[:, None] * X_t
    if X_s_norm is None or X_t_norm is None:
        return sigma[:, None] * X_s, flux
    return (
        Term(sigma[:, None] * X_s, np.abs(sigma) * X_s_norm),
        Term(flux, np.abs(mu * s0_dot) * X_t_norm),
    )


def energy_terms(sigma, X_s, X_t, mu, s0_dot, X_s_norm=None, X_t_norm=None):
    """One side of the bracket of eq. ``energyjump``: ``sigma X_s·X_t + ½ mu s0_dot X_t·X_t``.

    (The norms are accepted so that a side's tuple serves every kernel; scalar
    terms need none.)
    """
    return sigma * dot(X_s, X_t), 0.5 * mu * s0_dot * dot(X_t, X_t)


def momentum(plus, minus, s0_dot) -> Jump:
    """Eq. ``momentumjump``: ``P = [[sigma X_s + mu s0_dot X_t]]``.

    ``plus`` and ``minus`` are ``(sigma, X_s, X_t, mu)`` of each side, optionally
    followed by ``(|X_s|, |X_t|)``.
    """
    return jump(momentum_terms(*plus[:4], s0_dot, *plus[4:]), momentum_terms(*minus[:4], s0_dot, *minus[4:]))


def energy_bracket(plus, minus, s0_dot) -> Jump:
    """Left side of eq. ``energyjump``: ``W = [[sigma X_s·X_t + ½ mu s0_dot X_t·X_t]]``.

    ``W = E + ½ P·(X_t+ + X_t-)``; see :func:`jumpcheck.kernels.supplies.energy`.
    """
    return jump(energy_terms(*plus[:4], s0_dot, *plus[4:]), energy_terms(*minus[:4], s0_dot, *minus[4:]))
