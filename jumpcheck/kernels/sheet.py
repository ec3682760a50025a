"""Jump conditions of an inextensible sheet (seed section "A line discontinuity in a sheet").

Pure vectorized functions of one-sided limits at the line λ0^a(l, t). Shapes:
vectors ``(N, 3)``, surface pairs ``(N, 2)``, frames ``X_a`` ``(N, 2, 3)``
with ``X_a[n, a] = ∂aX``, 2×2 tensors ``(N, 2, 2)``; a leading 1 broadcasts.
Coordinates are general: the metric ``a_ab = X_a·X_b`` is never assumed to be
the identity.

Residual scales follow SPEC §5 with two readings made explicit: a contraction
``c^a X_a`` counts as its two terms ``c^1 X_1`` and ``c^2 X_2``, and a dot
product ``u·v`` counts with size ``|u| |v|``, so that what cancels inside a
projection (a component along the line, a right angle) still sets the scale.
One side's contribution to a jump is a :class:`Term`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._jump import Jump, dot, jump, norm


class Term(NamedTuple):
    """One side's bracketed quantity and the size of the terms that make it up."""

    value: np.ndarray
    scale: np.ndarray


class Geometry(NamedTuple):
    """Intrinsic and Darboux-frame quantities of one side at the line."""

    #: metric a_ab = X_a·X_b, (N, 2, 2)
    a: np.ndarray
    #: area element sqrt(a) = |X_1 × X_2|, (N,)
    sqrt_a: np.ndarray
    #: line tangent X_l = lam0_l^a X_a, (N, 3)
    X_l: np.ndarray
    #: unit tangent θ = X_l / |X_l|
    theta: np.ndarray
    #: unit surface normal N = X_1 × X_2 / |X_1 × X_2|
    N: np.ndarray
    #: unit tangent normal ν = θ × N
    nu: np.ndarray
    #: covariant components ν_a = X_a·ν, (N, 2)
    nu_a: np.ndarray
    #: contravariant components ν^a = a^ab ν_b, (N, 2)
    nu_up: np.ndarray


def _bracket(plus: Term, minus: Term) -> Jump:
    return Jump(plus.value - minus.value, plus.scale + minus.scale)


def contract(c: np.ndarray, X_a: np.ndarray) -> np.ndarray:
    """``c^a X_a``: a surface vector's components times the frame -> a vector in E³."""
    return np.einsum("...a,...ai->...i", c, X_a)


def _reach(c: np.ndarray, X_a: np.ndarray) -> np.ndarray:
    """``|c^1| |X_1| + |c^2| |X_2|``: the size of the terms of ``c^a X_a``."""
    return np.einsum("...a,...a->...", np.abs(c), norm(X_a))


def metric(X_a: np.ndarray) -> np.ndarray:
    """The surface metric ``a_ab = ∂aX·∂bX``."""
    return np.einsum("...ai,...bi->...ab", X_a, X_a)


def inverse(a: np.ndarray) -> np.ndarray:
    """``a^ab``, the inverse of a 2×2 tensor, per sample."""
    det = a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]
    adj = np.stack(
        [np.stack([a[..., 1, 1], -a[..., 0, 1]], -1), np.stack([-a[..., 1, 0], a[..., 0, 0]], -1)],
        -2,
    )
    return adj / det[..., None, None]


def geometry(X_a: np.ndarray, lam0_l: np.ndarray) -> Geometry:
    """Metric, area element and Darboux frame ``(θ, N, ν = θ × N)`` of one side.

    ``X_l = ∂l λ0^a ∂aX`` (the curve derivative of the section); ``ν`` is the
    tangent normal of the section, whose components ``ν^a`` are the same on
    both sides of a C¹-foldable jump.
    """
    a = metric(X_a)
    normal = np.cross(X_a[..., 0, :], X_a[..., 1, :])
    sqrt_a = norm(normal)
    X_l = contract(lam0_l, X_a)
    theta = X_l / norm(X_l)[..., None]
    N = normal / sqrt_a[..., None]
    nu = np.cross(theta, N)
    nu_a = np.einsum("...ai,...i->...a", X_a, nu)
    nu_up = np.einsum("...ab,...b->...a", inverse(a), nu_a)
    return Geometry(a, sqrt_a, X_l, theta, N, nu, nu_a, nu_up)


def normal_speed(lam0_dot: np.ndarray, nu_a: np.ndarray) -> np.ndarray:
    """``V_n = ∂tλ0^a ν_a``: the speed of the line through the material along ν."""
    return np.einsum("...a,...a->...", lam0_dot, nu_a)


def position(X_plus: np.ndarray, X_minus: np.ndarray) -> Jump:
    """Eq. ``xjumpsurf``: ``[[X]] = 0``, both sides meet on the line."""
    return jump((X_plus,), (X_minus,))


def curve_tangent(X_l_plus: np.ndarray, X_l_minus: np.ndarray) -> Jump:
    """Eq. ``dlxjumpsurf``: ``[[∂lX]] = 0``."""
    return jump((X_l_plus,), (X_l_minus,))


def curve_curvature(X_ll_plus: np.ndarray, X_ll_minus: np.ndarray) -> Jump:
    """Eq. ``d2lxjumpsurf``: ``[[∂l²X]] = 0``."""
    return jump((X_ll_plus,), (X_ll_minus,))


def curve_metric(X_l_plus: np.ndarray, X_l_minus: np.ndarray) -> Jump:
    """Eq. ``curvemetricjumpsurf``: ``[[∂lX·∂lX]] = 0``."""
    return _bracket(
        Term(dot(X_l_plus, X_l_plus), dot(X_l_plus, X_l_plus)),
        Term(dot(X_l_minus, X_l_minus), dot(X_l_minus, X_l_minus)),
    )


def spatial_velocity_terms(X_t: np.ndarray, X_a: np.ndarray, lam0_dot: np.ndarray) -> Term:
    """One side of eq. ``velocityjumpsurf``: ``X_t + ∂tλ0^a ∂aX``."""
    return Term(X_t + contract(lam0_dot, X_a), norm(X_t) + _reach(lam0_dot, X_a))


def velocity_compatibility(plus, minus, lam0_dot: np.ndarray) -> Jump:
    """Eq. ``velocityjumpsurf``: ``[[X_t + ∂tλ0^a ∂aX]] = 0``.

    ``plus`` and ``minus`` are ``(X_t, X_a)`` of each side.
    """
    return _bracket(
        spatial_velocity_terms(*plus, lam0_dot), spatial_velocity_terms(*minus, lam0_dot)
    )


def line_velocity_terms(X_t: np.ndarray, V_n: np.ndarray, nu: np.ndarray) -> Term:
    """One side of eq. ``velocityjumpsurf2``: ``X_t + V_n ν``, the line's spatial velocity."""
    return Term(X_t + V_n[..., None] * nu, norm(X_t) + np.abs(V_n))


def velocity_compatibility_normal(plus, minus) -> Jump:
    """Eq. ``velocityjumpsurf2``: ``[[X_t + ∂tλ0^a ∂aX·ν ν]] = [[X_t + V_n ν]] = 0``.

    ``plus`` and ``minus`` are ``(X_t, V_n, ν)`` of each side.
    """
    return _bracket(line_velocity_terms(*plus), line_velocity_terms(*minus))


def _projection_terms(lam0_dot: np.ndarray, X_a: np.ndarray, v: np.ndarray) -> Term:
    """``∂tλ0^a ∂aX·v`` with the size ``sum_a |∂tλ0^a| |∂aX| |v|``."""
    return Term(dot(contract(lam0_dot, X_a), v), _reach(lam0_dot, X_a) * norm(v))


def boundary_velocity_tangential(plus, minus, lam0_dot: np.ndarray) -> Jump:
    """Eq. ``velocityprojtanjumpsurf``: ``[[∂tλ0^a ∂aX·∂lX]] = 0``.

    ``plus`` and ``minus`` are ``(X_a, X_l)`` of each side.
    """
    return _bracket(_projection_terms(lam0_dot, *plus), _projection_terms(lam0_dot, *minus))


def boundary_velocity_normal(plus, minus, lam0_dot: np.ndarray) -> Jump:
    """Eq. ``velocityprojnormjumpsurf``: ``[[∂tλ0^a ∂aX·ν]] = [[V_n]] = 0``.

    ``plus`` and ``minus`` are ``(X_a, ν)`` of each side.
    """
    return _bracket(_projection_terms(lam0_dot, *plus), _projection_terms(lam0_dot, *minus))


def geodesic_curvature(X_ll_plus, nu_plus, X_ll_minus, nu_minus) -> Jump:
    """Eq. ``geodesicjumpsurf``: ``[[∂l²X·ν]] = 0`` (the isometry keeps geodesic curvature)."""
    return _bracket(
        Term(dot(X_ll_plus, nu_plus), norm(X_ll_plus)),
        Term(dot(X_ll_minus, nu_minus), norm(X_ll_minus)),
    )


def _metric_size(X_a: np.ndarray) -> np.ndarray:
    """``|X_1|² + |X_2|²``: the Frobenius norm of the matrix ``|X_a| |X_b|``."""
    return np.einsum("...ai,...ai->...", X_a, X_a)


def metric_jump(X_a_plus: np.ndarray, X_a_minus: np.ndarray) -> Jump:
    """``[[a_ab]] = 0``: a C¹-foldable jump keeps the surface metric (section "A line
    discontinuity in a sheet", the paragraph on mass conservation)."""
    return _bracket(
        Term(metric(X_a_plus), _metric_size(X_a_plus)),
        Term(metric(X_a_minus), _metric_size(X_a_minus)),
    )


def metric_reference(X_a: np.ndarray, a: np.ndarray) -> Jump:
    """``a_ab - a_ab(reference) = 0`` on one side: the sheet is isometric to its reference."""
    return Jump(metric(X_a) - a, _metric_size(X_a) + np.sqrt(np.einsum("...ab,...ab->...", a, a)))


def mass_terms(mu: np.ndarray, X_a: np.ndarray) -> Term:
    """``mu sqrt(a)``, the mass per coordinate area ``dλ^1 dλ^2``, sized by ``mu |X_1| |X_2|``."""
    X_1, X_2 = X_a[..., 0, :], X_a[..., 1, :]
    return Term(mu * norm(np.cross(X_1, X_2)), mu * norm(X_1) * norm(X_2))


def mass(mu_plus, X_a_plus, mu_minus, X_a_minus) -> Jump:
    """``[[mu sqrt(a)]] = 0`` with ``sqrt(a) = |X_1 × X_2|``: mass is conserved across the
    line (the paragraph on mass conservation around eq. ``transport``): the mass swept
    per unit l and time, ``mu V_n |X_l| = mu sqrt(a) (∂tλ0^1 ∂lλ0^2 - ∂tλ0^2 ∂lλ0^1)``, is
    the same on both sides."""
    return _bracket(mass_terms(mu_plus, X_a_plus), mass_terms(mu_minus, X_a_minus))


def traction(sigma: np.ndarray, X_a: np.ndarray, nu_a: np.ndarray) -> Term:
    """``ν_a sigma^ab ∂bX``: the stress resultant on the line, with the size of its four terms."""
    coefficients = np.einsum("...a,...ab->...b", nu_a, sigma)
    size = np.einsum("...a,...ab,...b->...", np.abs(nu_a), np.abs(sigma), norm(X_a))
    return Term(contract(coefficients, X_a), size)


def momentum_terms(sigma, X_a, X_t, mu, nu_a, V_n) -> Term:
    """One side of eq. ``momentumjumpsurf``: ``ν_a sigma^ab ∂bX + mu ∂tλ0^a ν_a ∂tX``."""
    stress = traction(sigma, X_a, nu_a)
    flux = (mu * V_n)[..., None] * X_t
    return Term(stress.value + flux, stress.scale + norm(flux))


def energy_terms(sigma, X_a, X_t, mu, nu_a, V_n) -> Term:
    """One side of eq. ``energyjumpsurf``: ``ν_a sigma^ab ∂bX·∂tX + ½ mu ∂tλ0^a ν_a ∂tX·∂tX``."""
    stress = traction(sigma, X_a, nu_a)
    speed = norm(X_t)
    kinetic = 0.5 * mu * V_n * dot(X_t, X_t)
    return Term(dot(stress.value, X_t) + kinetic, stress.scale * speed + np.abs(kinetic))


def momentum(plus, minus) -> Jump:
    """Eq. ``momentumjumpsurf``: ``P = [[ν_a sigma^ab ∂bX + mu ∂tλ0^a ν_a ∂tX]]``.

    ``plus`` and ``minus`` are ``(sigma, X_a, X_t, mu, ν_a, V_n)`` of each side,
    each side with its own ν_a (equal on both sides when the metric is
    continuous, which is why the paper can take ν_a out of the bracket).
    """
    return _bracket(momentum_terms(*plus), momentum_terms(*minus))


def energy_bracket(plus, minus) -> Jump:
    """Left side of eq. ``energyjumpsurf``:
    ``W = [[ν_a sigma^ab ∂bX·∂tX + ½ mu ∂tλ0^a ν_a ∂tX·∂tX]]``.

    ``W = E + ½ P·(X_t+ + X_t-)``; see :func:`jumpcheck.kernels.supplies.energy`.
    """
    return _bracket(energy_terms(*plus), energy_terms(*minus))
