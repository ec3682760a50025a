"""Jump conditions of an inextensible sheet (seed section "A line discontinuity in a sheet").

Pure vectorized functions of one-sided limits at the line λ0^a(l, t). Shapes:
vectors ``(N, 3)``, surface pairs ``(N, 2)``, frames ``X_a`` ``(N, 2, 3)``
with ``X_a[n, a] = ∂aX``, 2×2 tensors ``(N, 2, 2)``; a leading 1 broadcasts.
Coordinates are general: the metric ``a_ab = X_a·X_b`` is never assumed to be
the identity.

Residual scales follow docs/reference/spec.md §5 with two readings made explicit: a contraction
``c^a X_a`` counts as its two terms ``c^1 X_1`` and ``c^2 X_2``, and a dot
product ``u·v`` counts with size ``|u| |v|``, so that what cancels inside a
projection (a component along the line, a right angle) still sets the scale.
Side kernels take a side's named arrays as keywords and return its
contribution to a jump as one :class:`~._jump.Term` sized by all its parts.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._jump import Jump, Term, dot, norm, term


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


def geometry(*, X_a: np.ndarray, lam0_l: np.ndarray) -> Geometry:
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


def normal_speed(*, lam0_dot: np.ndarray, nu_a: np.ndarray) -> np.ndarray:
    """``V_n = ∂tλ0^a ν_a``: the speed of the line through the material along ν."""
    return np.einsum("...a,...a->...", lam0_dot, nu_a)


def position(*, X: np.ndarray) -> Term:
    """One side of eq. ``xjumpsurf``: ``[[X]] = 0``, both sides meet on the line."""
    return term(X)


def curve_tangent(*, X_l: np.ndarray) -> Term:
    """One side of eq. ``dlxjumpsurf``: ``[[∂lX]] = 0``."""
    return term(X_l)


def curve_curvature(*, X_ll: np.ndarray) -> Term:
    """One side of eq. ``d2lxjumpsurf``: ``[[∂l²X]] = 0``."""
    return term(X_ll)


def curve_metric(*, X_l: np.ndarray) -> Term:
    """One side of eq. ``curvemetricjumpsurf``: ``∂lX·∂lX``."""
    length2 = dot(X_l, X_l)
    return term(length2, length2)


def spatial_velocity(*, X_t: np.ndarray, X_a: np.ndarray, lam0_dot: np.ndarray) -> Term:
    """One side of eq. ``velocityjumpsurf``: ``X_t + ∂tλ0^a ∂aX``."""
    return term(X_t + contract(lam0_dot, X_a), norm(X_t) + _reach(lam0_dot, X_a))


def spatial_acceleration(
    *,
    X_tt: np.ndarray,
    X_ta: np.ndarray,
    X_ab: np.ndarray,
    X_a: np.ndarray,
    lam0_dot: np.ndarray,
    lam0_ddot: np.ndarray,
) -> Term:
    """One side of the time derivative of eq. ``velocityjumpsurf`` along the line ``λ0(l, t)``
    at fixed l: ``X_tt + 2 ∂tλ0^a ∂t∂aX + ∂tλ0^a ∂tλ0^b ∂a∂bX + ∂t²λ0^a ∂aX``, the line's
    spatial acceleration (``d/dt [X_t + ∂tλ0^a ∂aX]`` at ``λ0(l, t)``, with ``∂a∂tX = ∂t∂aX``;
    docs/reference/spec.md §2.1, the sheet's form of the string's
    ``X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s``)."""
    convected = np.einsum("...a,...b,...abi->...i", lam0_dot, lam0_dot, X_ab)
    convected_size = np.einsum("...a,...b,...ab->...", np.abs(lam0_dot), np.abs(lam0_dot), norm(X_ab))
    return (
        term(X_tt)
        + term(2.0 * contract(lam0_dot, X_ta), 2.0 * _reach(lam0_dot, X_ta))
        + term(convected, convected_size)
        + term(contract(lam0_ddot, X_a), _reach(lam0_ddot, X_a))
    )


def line_velocity(*, X_t: np.ndarray, V_n: np.ndarray, nu: np.ndarray) -> Term:
    """One side of eq. ``velocityjumpsurf2``: ``X_t + V_n ν``, the line's spatial velocity."""
    return term(X_t + V_n[..., None] * nu, norm(X_t) + np.abs(V_n))


def boundary_velocity(*, lam0_dot: np.ndarray, X_a: np.ndarray, direction: np.ndarray) -> Term:
    """One side of eqs. ``velocityprojtanjumpsurf`` (``direction`` = ∂lX) and
    ``velocityprojnormjumpsurf`` (``direction`` = ν, where it is ``V_n``):
    ``∂tλ0^a ∂aX·direction``, sized ``sum_a |∂tλ0^a| |∂aX| |direction|``."""
    return term(dot(contract(lam0_dot, X_a), direction), _reach(lam0_dot, X_a) * norm(direction))


def geodesic_curvature(*, X_ll: np.ndarray, nu: np.ndarray) -> Term:
    """One side of eq. ``geodesicjumpsurf``: ``∂l²X·ν`` (the isometry keeps geodesic curvature)."""
    return term(dot(X_ll, nu), norm(X_ll))


def _metric_size(X_a: np.ndarray) -> np.ndarray:
    """``|X_1|² + |X_2|²``: the Frobenius norm of the matrix ``|X_a| |X_b|``."""
    return np.einsum("...ai,...ai->...", X_a, X_a)


def metric_side(*, X_a: np.ndarray) -> Term:
    """One side of ``[[a_ab]] = 0``: a C¹-foldable jump keeps the surface metric (section "A line
    discontinuity in a sheet", the paragraph on mass conservation)."""
    return term(metric(X_a), _metric_size(X_a))


def metric_reference(*, X_a: np.ndarray, a: np.ndarray) -> Jump:
    """``a_ab - a_ab(reference) = 0`` on one side: the sheet is isometric to its reference."""
    return Jump(metric(X_a) - a, _metric_size(X_a) + np.sqrt(np.einsum("...ab,...ab->...", a, a)))


def mass_flux(*, mu: np.ndarray, V_n: np.ndarray, X_l: np.ndarray) -> Term:
    """One side of the mass balance across the line: ``mu V_n |X_l|``, the mass that crosses unit
    curve coordinate l of the line per unit time.

    From eq. ``transport`` with ``Q = mu`` (mass per area): the boundary term of one side is
    ``∫ dS mu ∂tλ0^a ν_a = ∫ dl |X_l| mu V_n``, and the complementary side's has the opposite
    sense, so mass is conserved when ``[[mu V_n |X_l|]] = 0``. Since ``|X_l| ν_a = sqrt(a)
    ε_ab ∂lλ0^b`` this is ``[[mu sqrt(a)]] (∂tλ0^1 ∂lλ0^2 - ∂tλ0^2 ∂lλ0^1) = 0``: the paper's
    ``[[mu sqrt(a)]] = 0`` where the line moves through material, and no condition on a material
    line (a junction of sheets of different density).
    """
    return term(mu * V_n * norm(X_l))


def traction(*, sigma: np.ndarray, X_a: np.ndarray, nu_a: np.ndarray) -> Term:
    """``ν_a sigma^ab ∂bX``: the stress resultant on the line, with the size of its four terms."""
    coefficients = np.einsum("...a,...ab->...b", nu_a, sigma)
    size = np.einsum("...a,...ab,...b->...", np.abs(nu_a), np.abs(sigma), norm(X_a))
    return term(contract(coefficients, X_a), size)


def momentum(
    *, sigma: np.ndarray, X_a: np.ndarray, X_t: np.ndarray, mu: np.ndarray, nu_a: np.ndarray, V_n: np.ndarray
) -> Term:
    """One side of eq. ``momentumjumpsurf``: ``ν_a sigma^ab ∂bX + mu ∂tλ0^a ν_a ∂tX``.

    Each side has its own ν_a (equal on both sides when the metric is
    continuous, which is why the paper can take ν_a out of the bracket).
    """
    stress = traction(sigma=sigma, X_a=X_a, nu_a=nu_a)
    flux = (mu * V_n)[..., None] * X_t
    return term(stress.value + flux, stress.scale + norm(flux))


def energy(
    *, sigma: np.ndarray, X_a: np.ndarray, X_t: np.ndarray, mu: np.ndarray, nu_a: np.ndarray, V_n: np.ndarray
) -> Term:
    """One side of the bracket of eq. ``energyjumpsurf``:
    ``ν_a sigma^ab ∂bX·∂tX + ½ mu ∂tλ0^a ν_a ∂tX·∂tX``.

    Its jump is ``W = E + ½ P·(X_t+ + X_t-)`` (see :mod:`jumpcheck.kernels.supplies`).
    """
    stress = traction(sigma=sigma, X_a=X_a, nu_a=nu_a)
    speed = norm(X_t)
    kinetic = 0.5 * mu * V_n * dot(X_t, X_t)
    return term(dot(stress.value, X_t) + kinetic, stress.scale * speed + np.abs(kinetic))


__all__ = [
    "Geometry",
    "boundary_velocity",
    "contract",
    "curve_curvature",
    "curve_metric",
    "curve_tangent",
    "energy",
    "geodesic_curvature",
    "geometry",
    "inverse",
    "line_velocity",
    "mass_flux",
    "metric",
    "metric_reference",
    "metric_side",
    "momentum",
    "normal_speed",
    "position",
    "spatial_velocity",
    "traction",
]
