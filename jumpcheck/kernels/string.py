"""Jump conditions of an inextensible string (seed section "A point discontinuity in a string").

Pure vectorized functions of one-sided limits. Vectors are ``(N, 3)``,
scalars ``(N,)`` (a leading 1 broadcasts); ``s0_dot`` is ∂t s0. Each returns a
:class:`~jumpcheck.kernels._jump.Jump` (``value``, ``scale``) or, for one side,
the tuple of that side's terms.
"""

from __future__ import annotations

import numpy as np

from ._jump import Jump, dot, jump, norm


def position(X_plus: np.ndarray, X_minus: np.ndarray) -> Jump:
    """``[[X]] = 0``: both sides meet at the discontinuity."""
    return jump((X_plus,), (X_minus,))


def spatial_velocity_terms(X_t: np.ndarray, X_s: np.ndarray, s0_dot: np.ndarray):
    """One side of eq. ``compatibility``: ``X_t + s0_dot X_s``, the kink's spatial velocity."""
    return X_t, s0_dot[:, None] * X_s


def velocity_compatibility(X_t_plus, X_s_plus, X_t_minus, X_s_minus, s0_dot) -> Jump:
    """Eq. ``compatibility``: ``[[X_t + s0_dot X_s]] = 0``."""
    return jump(
        spatial_velocity_terms(X_t_plus, X_s_plus, s0_dot),
        spatial_velocity_terms(X_t_minus, X_s_minus, s0_dot),
    )


def inextensibility(X_s: np.ndarray) -> Jump:
    """``|X_s| - 1 = 0`` on one side (arc length is the material coordinate)."""
    length = norm(X_s)
    return Jump(length - 1.0, length + 1.0)


def mass(mu_plus: np.ndarray, mu_minus: np.ndarray) -> Jump:
    """``[[mu]] = 0``: the string carries the same mass per length on both sides."""
    return jump((mu_plus,), (mu_minus,))


def momentum_terms(sigma, X_s, X_t, mu, s0_dot):
    """One side of eq. ``momentumjump``: ``sigma X_s + mu s0_dot X_t``."""
    return sigma[:, None] * X_s, (mu * s0_dot)[:, None] * X_t


def energy_terms(sigma, X_s, X_t, mu, s0_dot):
    """One side of the bracket of eq. ``energyjump``: ``sigma X_s·X_t + ½ mu s0_dot X_t·X_t``."""
    return sigma * dot(X_s, X_t), 0.5 * mu * s0_dot * dot(X_t, X_t)


def momentum(plus, minus, s0_dot) -> Jump:
    """Eq. ``momentumjump``: ``P = [[sigma X_s + mu s0_dot X_t]]``.

    ``plus`` and ``minus`` are ``(sigma, X_s, X_t, mu)`` of each side.
    """
    return jump(momentum_terms(*plus, s0_dot), momentum_terms(*minus, s0_dot))


def energy_bracket(plus, minus, s0_dot) -> Jump:
    """Left side of eq. ``energyjump``: ``W = [[sigma X_s·X_t + ½ mu s0_dot X_t·X_t]]``.

    ``W = E + ½ P·(X_t+ + X_t-)``; see :func:`jumpcheck.kernels.supplies.energy`.
    """
    return jump(energy_terms(*plus, s0_dot), energy_terms(*minus, s0_dot))
