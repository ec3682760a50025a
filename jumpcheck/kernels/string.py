"""Jump conditions of an inextensible string (seed section "A point discontinuity in a string").

Side kernels: a side's named arrays in (keywords), a :class:`~._jump.Term`
out; :func:`~._jump.jump` of the plus and minus Terms is the bracket. Vectors
are ``(N, 3)``, scalars ``(N,)`` (a leading 1 broadcasts); ``s0_dot`` is
∂t s0. Where the norms of ``X_s`` and ``X_t`` are given (``X_s_norm``,
``X_t_norm``), a term ``c v`` is sized ``|c| |v|`` without another norm; where
``X_t·X_t`` is (``X_t_sq``, the square the norm was taken of), it is not formed again.
"""

from __future__ import annotations

import numpy as np

from ._jump import Jump, Term, dot, norm, scaled, square, term


def position(*, X: np.ndarray) -> Term:
    """One side of ``[[X]] = 0``: both sides meet at the discontinuity."""
    return term(X)


def spatial_velocity(
    *,
    X_t: np.ndarray,
    X_s: np.ndarray,
    s0_dot: np.ndarray,
    X_t_norm: np.ndarray | None = None,
    X_s_norm: np.ndarray | None = None,
) -> Term:
    """One side of eq. ``compatibility``: ``X_t + s0_dot X_s``, the kink's spatial velocity."""
    return term(X_t, X_t_norm) + scaled(s0_dot, X_s, X_s_norm)


def spatial_acceleration(
    *,
    X_tt: np.ndarray,
    X_ts: np.ndarray,
    X_ss: np.ndarray,
    X_s: np.ndarray,
    s0_dot: np.ndarray,
    s0_ddot: np.ndarray,
    X_s_norm: np.ndarray | None = None,
) -> Term:
    """One side of the time derivative of eq. ``compatibility`` along ``s = s0(t)``:
    ``X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s``, the discontinuity's spatial
    acceleration (``d/dt [X_t + s0_dot X_s]`` at ``s0(t)``, with ``X_st = X_ts``)."""
    return (
        term(X_tt)
        + scaled(2.0 * s0_dot, X_ts)
        + scaled(s0_dot * s0_dot, X_ss)
        + scaled(s0_ddot, X_s, X_s_norm)
    )


def inextensibility(*, X_s: np.ndarray, X_s_norm: np.ndarray | None = None) -> Jump:
    """``|X_s| - 1 = 0`` on one side (arc length is the material coordinate)."""
    length = norm(X_s, X_s_norm)
    return Jump(length - 1.0, length + 1.0)


def mass_flux(*, mu: np.ndarray, s0_dot: np.ndarray) -> Term:
    """One side of ``[[mu]] s0_dot = 0``: ``mu s0_dot``, the mass per unit time that crosses the
    discontinuity (eq. ``transport`` on a line: the flux through a boundary moving at s0_dot
    through the material). A stationary material junction (s0_dot = 0: a knot, a splice) may join
    ropes of different mu; a moving one creates or destroys mass unless [[mu]] = 0."""
    return term(mu * s0_dot)


def momentum(
    *,
    sigma: np.ndarray,
    X_s: np.ndarray,
    X_t: np.ndarray,
    mu: np.ndarray,
    s0_dot: np.ndarray,
    X_s_norm: np.ndarray | None = None,
    X_t_norm: np.ndarray | None = None,
) -> Term:
    """One side of eq. ``momentumjump``: ``sigma X_s + mu s0_dot X_t``."""
    return scaled(sigma, X_s, X_s_norm) + scaled(mu * s0_dot, X_t, X_t_norm)


def energy(
    *,
    sigma: np.ndarray,
    X_s: np.ndarray,
    X_t: np.ndarray,
    mu: np.ndarray,
    s0_dot: np.ndarray,
    X_t_sq: np.ndarray | None = None,
) -> Term:
    """One side of the bracket of eq. ``energyjump``: ``sigma X_s·X_t + ½ mu s0_dot X_t·X_t``.

    Its jump is ``W = E + ½ P·(X_t+ + X_t-)`` (see :mod:`jumpcheck.kernels.supplies`).
    """
    return term(sigma * dot(X_s, X_t)) + term(0.5 * mu * s0_dot * square(X_t, X_t_sq))


__all__ = [
    "energy",
    "inextensibility",
    "mass_flux",
    "momentum",
    "position",
    "spatial_acceleration",
    "spatial_velocity",
]
