"""Point balances at a sheet's tip (seed section ``crack``: eqs. ``generalL``,
``spatiallagrangian``, ``temporallagrangian``; docs/reference/spec.md §2.4 and docs/reference/tips.md §3).

The tip is the boundary ``∂∂V`` of the boundary ``∂V``. Its supplies are the limit, over a
contour ``Γ_ε`` that shrinks onto it, of the bulk's boundary terms (those of
``boundarymomentumsurf``, ``boundaryenergysurf``, with the co-normal ``n_a`` pointing away from
the tip and the contour's normal speed ``V_n = lam0_dot^a n_a``), plus what the arms that end at
the tip carry (a strand's ``boundarymomentum``, ``boundaryenergy``), plus the boundary-boundary
term of ``temporallagrangian``.

Shapes: per sample ``(N, ...)`` with a leading 1 broadcasting; a contour's points add an axis of
K points (``n`` ``(N, K, 2)``, ``X_a`` ``(N, K, 2, 3)``, ...), the arms an axis of A arms
(``t`` ``(N, A, 2)``, ``tau`` ``(N, A, 3)``, ``f`` ``(N, A)``). Sums over points and arms are
einsums: no Python loop over samples. Scales follow docs/reference/spec.md §5: each point's
``n_a sigma^ab X_b`` counts ``Σ |n_a sigma^ab| |X_b|`` and ``mu V_n X_t`` counts ``|mu V_n| |X_t|``, both
times
``ds``; each arm's ``f τ`` counts ``|f|`` and ``m s X_t`` counts ``|m s| |X_t|``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._jump import Jump, norm


class Fluxes(NamedTuple):
    """The momentum, energy and mass brackets of a contour or of the arms (each a Jump whose
    value is the quantity and whose scale is the sum of its terms' sizes)."""

    P: Jump
    W: Jump
    M: Jump

    def __add__(self, other: Fluxes) -> Fluxes:  # type: ignore[override]
        return Fluxes(*(Jump(a.value + b.value, a.scale + b.scale) for a, b in zip(self, other, strict=True)))


def material_dot(a: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``a_ab u^a v^b`` per sample (``u`` or ``v`` may carry an axis of arms: ``(N, A, 2)``)."""
    if u.ndim == 3 or v.ndim == 3:
        u3 = u if u.ndim == 3 else u[:, None]
        v3 = v if v.ndim == 3 else v[:, None]
        return np.einsum("nab,nka,nkb->nk", a, u3, v3)
    return np.einsum("nab,na,nb->n", a, u, v)


def material_speed(*, a: np.ndarray, lam0_dot: np.ndarray) -> np.ndarray:
    """``adot = |lam0_dot|_a = sqrt(a_ab lam0_dot^a lam0_dot^b)``: the tip's speed through the
    material (docs/reference/tips.md §1; ``∂tλ0^a`` of ``temporallagrangian`` read as the tip's
    total derivative)."""
    return np.sqrt(np.maximum(material_dot(a, lam0_dot, lam0_dot), 0.0))


def arm_rates(*, a: np.ndarray, lam0_dot: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``s_k = a_ab lam0_dot^a t_k^b``: the rate at which the tip moves into arm k's material
    (``(N, A)``; ``-adot`` for a face that trails an advancing tip): ``∂tλ0^a θ_a`` of eq.
    ``temporallagrangian`` on each piece of ∂V, with the outward tangent ``-t_k``, up to sign."""
    return material_dot(a, lam0_dot, t)


def _traction(n: np.ndarray, sigma: np.ndarray, X_a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``n_a sigma^ab X_b`` at each point, and the size of its four terms."""
    coefficients = np.einsum("...a,...ab->...b", n, sigma)
    value = np.einsum("...b,...bi->...i", coefficients, X_a)
    size = np.einsum("...a,...ab,...b->...", np.abs(n), np.abs(sigma), norm(X_a))
    return value, size


def contour_fluxes(
    *,
    n: np.ndarray,
    ds: np.ndarray,
    X_a: np.ndarray,
    X_t: np.ndarray,
    sigma: np.ndarray,
    mu: np.ndarray,
    lam0_dot: np.ndarray,
) -> Fluxes:
    """The bulk's share of the tip's brackets over one contour (eqs. ``boundarymomentumsurf``,
    ``boundaryenergysurf`` on ``Γ_ε``, summed with the quadrature weights ``ds``):

    ``P_Γ = Σ ds n_a[sigma^ab X_b + mu V_n X_t]``,
    ``W_Γ = Σ ds [n_a sigma^ab X_b·X_t + ½ mu V_n X_t·X_t]``,
    ``M_Γ = Σ ds mu V_n``, with ``V_n = lam0_dot^a n_a`` (the contour moves rigidly with the tip
    in material coordinates, so its normal speed carries the convected kinetic energy).
    """
    V_n = np.einsum("na,nka->nk", lam0_dot, n)
    traction, t_size = _traction(n, sigma, X_a)
    speed = norm(X_t)
    flow = mu * V_n
    P = np.einsum("nk,nki->ni", ds, traction + flow[..., None] * X_t)
    P_size = np.einsum("nk,nk->n", ds, t_size + np.abs(flow) * speed)
    kinetic = 0.5 * flow * speed**2
    W = np.einsum("nk,nk->n", ds, np.einsum("nki,nki->nk", traction, X_t) + kinetic)
    W_size = np.einsum("nk,nk->n", ds, t_size * speed + np.abs(kinetic))
    M = np.einsum("nk,nk->n", ds, flow)
    M_size = np.einsum("nk,nk->n", ds, np.abs(flow))
    return Fluxes(Jump(P, P_size), Jump(W, W_size), Jump(M, M_size))


def arm_fluxes(*, f: np.ndarray, m: np.ndarray, s: np.ndarray, tau: np.ndarray, X_t: np.ndarray) -> Fluxes:
    """The arms' share of the tip's brackets: each arm's ``L_S`` integrated by parts along l
    moves its end terms to ``∂∂V`` (a strand's ``boundarymomentum``, ``boundaryenergy``):

    ``P_arms = Σ_k [f_k τ_k + m_k s_k X_t,k]``,
    ``W_arms = Σ_k [f_k τ_k·X_t,k + ½ m_k s_k X_t,k·X_t,k]``, ``M_arms = Σ_k m_k s_k``.
    """
    speed = norm(X_t)
    flow = m * s
    P = np.einsum("nk,nki->ni", f, tau) + np.einsum("nk,nki->ni", flow, X_t)
    P_size = np.einsum("nk,nk->n", np.abs(f), norm(tau)) + np.einsum("nk,nk->n", np.abs(flow), speed)
    kinetic = 0.5 * flow * speed**2
    W = np.einsum("nk,nk->n", f, np.einsum("nki,nki->nk", tau, X_t)) + kinetic.sum(axis=-1)
    W_size = np.einsum("nk,nk->n", np.abs(f), norm(tau) * speed) + np.abs(kinetic).sum(axis=-1)
    return Fluxes(Jump(P, P_size), Jump(W, W_size), Jump(flow.sum(axis=-1), np.abs(flow).sum(axis=-1)))


def boundary_boundary(*, gamma: np.ndarray, s: np.ndarray) -> Jump:
    """The boundary-boundary term of eq. ``temporallagrangian`` at the tip,
    ``L_S ∂tλ0^a (θ^R_a - θ^L_a) = Σ_k gamma_k s_k``.

    With ``L_S = -gamma`` and ``θ^R - θ^L = -Σ_k t_k`` (the tangents of ∂V at the tip, each arm's
    ``t_k`` pointing away from it), this is ``L_S`` times the rate at which ∂V gains length:
    ``-2 gamma adot`` for a straight crack whose two faces trail the tip (the choices A-1, A-2 of
    docs/reference/tips.md §8, the only reading in which the term is ``d/dt ∫_∂V L_S dS``).
    """
    value = np.einsum("nk,nk->n", gamma, s)
    return Jump(value, np.einsum("nk,nk->n", np.abs(gamma), np.abs(s)))


def energy_release(
    *,
    J_contour: Jump | None,
    a: np.ndarray,
    t: np.ndarray,
    e: np.ndarray,
    f: np.ndarray,
    m: np.ndarray,
    s: np.ndarray,
) -> Jump:
    """``J_e``: the contour integral of the sheet's energy-momentum tensor along ``e`` plus the
    arms' share ``Σ_k a(t_k, e) (½ m_k s_k² - f_k)`` (docs/reference/tips.md §5; with no stored
    energy in an inextensible sheet). The seed states no J integral: this is its eqs.
    ``boundaryenergysurf`` and ``boundarymomentumsurf`` on the contour, combined as
    ``D = W - P·w`` for a steady tip. ``J_contour`` is :func:`contour_release` of the contour."""
    along = material_dot(a, t, e)
    value = np.einsum("nk,nk->n", along, 0.5 * m * s**2 - f)
    size = np.einsum("nk,nk->n", np.abs(along), 0.5 * m * s**2 + np.abs(f))
    if J_contour is not None:
        value, size = value + J_contour.value, size + J_contour.scale
    return Jump(value, size)


def contour_release(
    *,
    n: np.ndarray,
    ds: np.ndarray,
    X_a: np.ndarray,
    X_t: np.ndarray,
    sigma: np.ndarray,
    mu: np.ndarray,
    w: np.ndarray,
    e: np.ndarray,
) -> Jump:
    """The contour's share of ``J_e``: ``Σ ds [½ mu |X_t - w|² n_a e^a - n_a sigma^a_b e^b]`` with
    ``sigma^a_b = sigma^ac a_cb`` and the metric ``a_cb = X_c·X_b`` at each point (Rice's J and
    Freund's crack-tip flux divided by the speed, docs/reference/tips.md §5; from eqs.
    ``boundarymomentumsurf``, ``boundaryenergysurf`` with steady fields ``X_t = w - lam0_dot^a X_a``)."""
    metric = np.einsum("nkai,nkbi->nkab", X_a, X_a)
    e_down = np.einsum("nkab,nb->nka", metric, e)
    relative = X_t - w[:, None, :]
    kinetic = 0.5 * mu * np.einsum("nki,nki->nk", relative, relative)
    n_e = np.einsum("nka,na->nk", n, e)
    stress = np.einsum("nka,nkab,nkb->nk", n, sigma, e_down)
    stress_size = np.einsum("nka,nkab,nkb->nk", np.abs(n), np.abs(sigma), np.abs(e_down))
    value = np.einsum("nk,nk->n", ds, kinetic * n_e - stress)
    size = np.einsum("nk,nk->n", ds, np.abs(kinetic * n_e) + stress_size)
    return Jump(value, size)


def extrapolation_weights(eps: np.ndarray) -> np.ndarray:
    """The weights ``w_c`` of the least-squares line through ``(eps_c, q_c)`` at eps = 0:
    ``q(0) = Σ_c w_c q_c`` (one contour: its own value): the limit ``Γ_ε -> ∂∂V`` of the bulk's
    boundary terms in eqs. ``spatiallagrangian``, ``temporallagrangian``."""
    eps = np.asarray(eps, dtype=float)
    if eps.size < 2:
        return np.ones(eps.size)
    S1, S2, count = eps.sum(), (eps**2).sum(), eps.size
    return (S2 - eps * S1) / (count * S2 - S1**2)


def polygon_contour(
    *, lam: np.ndarray, lam0: np.ndarray, X_a: np.ndarray, closed: bool, a: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Co-normals and quadrature weights of a contour given by its points ``lam`` (N, K, 2), in
    order: the tangent ``T`` by central differences (periodic when ``closed``, one-sided at the
    ends of a contour that runs from face to face), the covariant co-normal ``n ∝ (T^2, -T^1)``
    turned to point away from the tip ``lam0`` and normalised in the metric (``a`` (N, 2, 2), else
    ``X_a·X_b`` at each point), and trapezoid weights from the segments' metric lengths. The
    bulk's boundary terms of eqs. ``boundarymomentumsurf``, ``boundaryenergysurf`` are then
    summed with these weights."""
    metric = (
        np.einsum("nkai,nkbi->nkab", X_a, X_a)
        if a is None
        else np.broadcast_to(a[:, None], (*np.broadcast_shapes(lam.shape[:2], X_a.shape[:2]), 2, 2))
    )
    if closed:
        ahead, behind = np.roll(lam, -1, axis=1), np.roll(lam, 1, axis=1)
        T = 0.5 * (ahead - behind)
        steps = ahead - lam
    else:
        T = np.gradient(lam, axis=1)
        steps = np.diff(lam, axis=1)
    n = np.stack([T[..., 1], -T[..., 0]], -1)
    outward = np.einsum("nka,nka->nk", n, lam - lam0[:, None, :])
    n = np.where((outward < 0)[..., None], -n, n)
    n = n / np.sqrt(np.einsum("nkab,nka,nkb->nk", np.linalg.inv(metric), n, n))[..., None]
    if closed:
        mid = 0.5 * (metric + np.roll(metric, -1, axis=1))
    else:
        mid = 0.5 * (metric[:, 1:] + metric[:, :-1])
    length = np.sqrt(np.einsum("nkab,nka,nkb->nk", mid, steps, steps))
    if closed:
        ds = 0.5 * (length + np.roll(length, 1, axis=1))
    else:
        ds = np.zeros((length.shape[0], length.shape[1] + 1))
        ds[:, :-1] += 0.5 * length
        ds[:, 1:] += 0.5 * length
    return n, ds


def traction_free(*, n: np.ndarray, sigma: np.ndarray, X_a: np.ndarray) -> Jump:
    """A free material boundary (a crack face, ``boundarymomentumsurf`` with nothing beyond it):
    ``n_a sigma^ab X_b = 0`` on the face, ``n`` the face's co-normal."""
    value, size = _traction(n, sigma, X_a)
    return Jump(value, size)


def invariant_sizes(
    *,
    n: np.ndarray,
    ds: np.ndarray,
    X_a: np.ndarray,
    X_t: np.ndarray,
    sigma: np.ndarray,
    mu: np.ndarray,
    lam0_dot: np.ndarray,
    w: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The Galilean-invariant sizes of one contour's terms of ``P`` and ``D`` (docs/reference/spec.md §9).

    With ``v = X_t - w`` (the material's velocity relative to the tip, unchanged by a boost),
    eqs. ``boundarymomentumsurf``, ``boundaryenergysurf`` on the contour read
    ``P_Γ = Σ ds n_a[sigma^ab X_b + mu V_n v] + M_Γ w`` and
    ``W_Γ - P_Γ·w = Σ ds [n_a sigma^ab X_b·v + ½ mu V_n |v|²] - ½ M_Γ |w|²``: with mass conserved
    (``M = 0``, checked by ``tip_mass``) only invariant terms remain. Their sizes are
    ``Σ ds [Σ |n_a sigma^ab| |X_b| + |mu V_n| |v|]`` and
    ``Σ ds [Σ |n_a sigma^ab| |X_b| |v| + ½ |mu V_n| |v|²]``."""
    V_n = np.einsum("na,nka->nk", lam0_dot, n)
    _, t_size = _traction(n, sigma, X_a)
    v = norm(X_t - w[:, None, :])
    flow = np.abs(mu * V_n)
    P = np.einsum("nk,nk->n", ds, t_size + flow * v)
    D = np.einsum("nk,nk->n", ds, t_size * v + 0.5 * flow * v * v)
    return P, D


def arm_invariant_sizes(
    *, f: np.ndarray, m: np.ndarray, s: np.ndarray, tau: np.ndarray, X_t: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The arms' share of :func:`invariant_sizes`: with ``v_k = X_t,k - w``, a strand's end terms
    (eqs. ``boundarymomentum``, ``boundaryenergy``) are ``f_k τ_k + m_k s_k v_k`` in ``P`` and
    ``f_k τ_k·v_k + ½ m_k s_k |v_k|²`` in ``D``, once the mass they carry, ``Σ m_k s_k``, has
    joined ``M``; their sizes are ``|f_k| + |m_k s_k| |v_k|`` and
    ``|f_k| |v_k| + ½ |m_k s_k| |v_k|²``."""
    v = norm(X_t - w[:, None, :])
    f_size = np.abs(f) * norm(tau)
    flow = np.abs(m * s)
    return (f_size + flow * v).sum(axis=-1), (f_size * v + 0.5 * flow * v * v).sum(axis=-1)


__all__ = [
    "Fluxes",
    "arm_fluxes",
    "arm_invariant_sizes",
    "arm_rates",
    "boundary_boundary",
    "contour_fluxes",
    "contour_release",
    "energy_release",
    "extrapolation_weights",
    "invariant_sizes",
    "material_dot",
    "material_speed",
    "polygon_contour",
    "traction_free",
]
