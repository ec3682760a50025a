"""Exact sheet solutions: the paper's steady (lariat) and semi-quiescent
configurations (section "Examples of sheet motions near a line discontinuity")
on three geometries, each sampled along its line.

Each configuration is first written in coordinates ``u = (n, s)`` adapted to
the line: ``∂nX`` is the unit tangent normal on each side (the n-lines cross
the line at right angles, so the line is a geodesic of both sides and the flow
is normal to it) and ``∂sX`` runs along the line. The document is then moved
to general coordinates ``λ = φ(u)`` by a smooth, orientation-preserving change
with a non-constant Jacobian (:func:`change_coordinates`), so that ``X_a`` is
nowhere orthonormal, and to a random place in space by a rigid motion. The
stresses carry, besides the paper's ``sigma^nn = mu T²``, components along the
line (``θθ``, different on the two sides) and a shear ``νθ`` equal on both
sides: neither changes P or E.

Geometries (samples along the line, ``l`` not an arc length):

- a flat sheet folded along a straight line;
- a plane meeting a circular cylinder along a generator;
- a sheet folded back onto itself along a helix of a cylinder (a geodesic),
  where ``X_ll`` is non-zero and the curvature checks have work to do.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._geometry import unit
from ._sample import Sample

N = 24
MU = 0.12
#: where the line sits in the adapted coordinate n at the sampled instant
N0 = 0.3
#: the sampled instant (given so that Galilean boosts also move X)
T0 = 0.5


@dataclass(frozen=True)
class Line:
    """One-sided first derivatives along the line, in adapted coordinates ``u = (n, s)``."""

    l: np.ndarray
    #: s at each sample (u^2 of the line)
    s: np.ndarray
    X: np.ndarray
    #: ∂sX, shared by both sides
    X_s: np.ndarray
    #: ∂nX on each side: unit, normal to the line, = ν of that side
    X_n_plus: np.ndarray
    X_n_minus: np.ndarray
    #: ∂l u of the line: (0, ds/dl)
    u_l: np.ndarray
    X_ll: np.ndarray | None = None


@dataclass(frozen=True)
class Motion:
    X_t_plus: np.ndarray
    X_t_minus: np.ndarray
    #: ∂t u of the line: (-T, 0) or (-U, 0)
    u_t: np.ndarray
    #: sigma^nn on each side
    normal_tension_plus: np.ndarray
    normal_tension_minus: np.ndarray


def _samples_along(
    n: int, length: float = 1.5, stretch: float = 0.2
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """l in [0, length] and a non-uniform s(l) = l + stretch l², with s' and s''."""
    l = np.linspace(0.0, length, n)
    return l, l + stretch * l**2, 1.0 + 2.0 * stretch * l, np.full(n, 2.0 * stretch)


def _rotate_about(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    return (
        np.cos(angle) * v
        + np.sin(angle) * np.cross(axis, v)
        + (1 - np.cos(angle)) * (np.einsum("ni,ni->n", axis, v)[:, None] * axis)
    )


def fold_line(n: int, angle: float, *, with_X_ll: bool = False, h: float = 0.8) -> Line:
    """A flat sheet folded along a straight line by ``angle`` (0: no fold, π: folded flat).

    The minus material lies along ``-d`` from the line, the plus material
    along ``d`` turned by ``angle`` about the line.
    """
    l, s, ds, dds = _samples_along(n)
    e = np.tile([0.0, 1.0, 0.0], (n, 1))
    d = np.tile([1.0, 0.0, 0.0], (n, 1))
    X_s = h * e
    return Line(
        l=l,
        s=s,
        X=s[:, None] * X_s,
        X_s=X_s,
        X_n_plus=_rotate_about(d, e, angle),
        X_n_minus=d,
        u_l=np.stack([np.zeros(n), ds], -1),
        X_ll=dds[:, None] * X_s if with_X_ll else None,
    )


def plane_cylinder_line(n: int, radius: float = 0.7, tilt: float = 0.9, h: float = 1.1) -> Line:
    """A cylinder (plus side, axis e_z, radius ``radius``) meeting a plane (minus side)
    along a generator; the plane leaves the generator at ``tilt`` to the cylinder."""
    l, s, ds, dds = _samples_along(n)
    psi = 0.4
    e_r = np.tile([np.cos(psi), np.sin(psi), 0.0], (n, 1))
    e_psi = np.tile([-np.sin(psi), np.cos(psi), 0.0], (n, 1))
    X_s = np.tile([0.0, 0.0, h], (n, 1))
    return Line(
        l=l,
        s=s,
        X=radius * e_r + s[:, None] * X_s,
        X_s=X_s,
        X_n_plus=e_psi,
        X_n_minus=np.cos(tilt) * e_psi + np.sin(tilt) * e_r,
        u_l=np.stack([np.zeros(n), ds], -1),
        X_ll=dds[:, None] * X_s,
    )


def helix_line(n: int, radius: float = 0.6, pitch: float = 0.35, rate: float = 1.3) -> Line:
    """A sheet folded back onto itself along the helix (R cos τ, R sin τ, p τ), τ = rate s:
    both layers lie on the cylinder, on the same side of the helix."""
    l, s, ds, dds = _samples_along(n)
    tau = 0.2 + rate * s
    c, si = np.cos(tau), np.sin(tau)
    X_tau = np.stack([-radius * si, radius * c, np.full(n, pitch)], -1)
    X_tautau = np.stack([-radius * c, -radius * si, np.zeros(n)], -1)
    # m = e_r × t: tangent to the cylinder, normal to the helix
    m = unit(np.stack([pitch * si, -pitch * c, np.full(n, radius)], -1))
    return Line(
        l=l,
        s=s,
        X=np.stack([radius * c, radius * si, pitch * tau], -1),
        X_s=rate * X_tau,
        X_n_plus=m,
        X_n_minus=-m,
        u_l=np.stack([np.zeros(n), ds], -1),
        X_ll=rate * dds[:, None] * X_tau + (rate * ds)[:, None] ** 2 * X_tautau,
    )


def steady(line: Line, T: float, mu: float = MU) -> Motion:
    """The lariat: ``X_t± = T ∂nX±``, ``∂tλ0^n = -T``, ``sigma^nn± = mu T²``."""
    n = line.X.shape[0]
    return Motion(
        X_t_plus=T * line.X_n_plus,
        X_t_minus=T * line.X_n_minus,
        u_t=np.tile([-T, 0.0], (n, 1)),
        normal_tension_plus=np.full(n, mu * T**2),
        normal_tension_minus=np.full(n, mu * T**2),
    )


def quiescent(line: Line, U: float, mu: float = MU) -> Motion:
    """The semi-quiescent configuration: ``X_t+ = 0``, ``X_t- = -U [[∂nX]]``,
    ``∂tλ0^n = -U``, ``sigma^nn± = mu U²``."""
    n = line.X.shape[0]
    return Motion(
        X_t_plus=np.zeros((n, 3)),
        X_t_minus=-U * (line.X_n_plus - line.X_n_minus),
        u_t=np.tile([-U, 0.0], (n, 1)),
        normal_tension_plus=np.full(n, mu * U**2),
        normal_tension_minus=np.full(n, mu * U**2),
    )


def _stress(line: Line, normal_tension: np.ndarray, shear: np.ndarray, along: np.ndarray) -> np.ndarray:
    """``sigma^ab = s_nn ν^a ν^b + s_nθ (ν^a θ^b + θ^a ν^b) + s_θθ θ^a θ^b`` in u coordinates,
    where ``ν^a = (1, 0)`` and ``θ^a = (0, 1/|∂sX|)``."""
    n = line.X.shape[0]
    nu = np.tile([1.0, 0.0], (n, 1))
    theta = np.stack([np.zeros(n), 1.0 / np.linalg.norm(line.X_s, axis=-1)], -1)

    def outer(p: np.ndarray, q: np.ndarray) -> np.ndarray:
        return np.einsum("na,nb->nab", p, q)

    return (
        normal_tension[:, None, None] * outer(nu, nu)
        + shear[:, None, None] * (outer(nu, theta) + outer(theta, nu))
        + along[:, None, None] * outer(theta, theta)
    )


def adapted_document(
    name: str,
    line: Line,
    motion: Motion,
    rng: np.random.Generator,
    *,
    mu: float = MU,
    reference_metric: bool = False,
) -> dict[str, Any]:
    """The jump-state tree in the adapted coordinates u (declaring P = 0, E = 0).

    The stresses get a shear ``νθ`` equal on both sides and tensions along the
    line that differ between the sides, all drawn from ``rng``.
    """
    n = line.X.shape[0]
    shear = np.full(n, rng.uniform(-0.3, 0.3))
    sides = {}
    for label, X_n, X_t, tension in (
        ("plus", line.X_n_plus, motion.X_t_plus, motion.normal_tension_plus),
        ("minus", line.X_n_minus, motion.X_t_minus, motion.normal_tension_minus),
    ):
        side = {
            "X": line.X,
            "X_a": np.stack([X_n, line.X_s], 1),
            "X_t": X_t,
            "sigma": _stress(line, tension, shear, np.full(n, rng.uniform(-0.5, 0.5))),
        }
        if line.X_ll is not None:
            side["X_ll"] = line.X_ll
        sides[label] = side
    params: dict[str, Any] = {"mu": mu}
    if reference_metric:
        size = np.einsum("ni,ni->n", line.X_s, line.X_s)
        params["a"] = np.stack(
            [np.stack([np.ones(n), np.zeros(n)], -1), np.stack([np.zeros(n), size], -1)], -2
        )
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "name": name,
        "params": params,
        "jump": {"lam0_dot": motion.u_t, "lam0_l": line.u_l, "l": line.l, "t": T0},
        **sides,
        "supplies": {"P": np.zeros(3), "E": 0.0},
    }


def change_coordinates(tree: dict[str, Any], K: np.ndarray) -> dict[str, Any]:
    """The same physical data in coordinates λ' with Jacobian ``K = ∂λ'/∂λ`` (N×2×2).

    Tangents are covariant (``X'_a = X_b (K⁻¹)^b_a``), the stress and the line's
    velocity and tangent contravariant (``sigma' = K sigma Kᵀ``, ``∂tλ0' = K ∂tλ0``,
    ``∂lλ0' = K ∂lλ0``), the reference metric covariant.
    """
    K_inv = np.linalg.inv(K)
    out = {**tree, "jump": dict(tree["jump"]), "params": dict(tree["params"])}
    for key in ("lam0_dot", "lam0_l"):
        out["jump"][key] = np.einsum("...ab,...b->...a", K, np.asarray(tree["jump"][key]))
    if "a" in tree["params"]:
        a = np.asarray(tree["params"]["a"])
        out["params"]["a"] = np.einsum("...ca,...cd,...db->...ab", K_inv, a, K_inv)
    for label in ("plus", "minus"):
        side = dict(tree[label])
        side["X_a"] = np.einsum("...bi,...ba->...ai", np.asarray(side["X_a"]), K_inv)
        sigma = np.asarray(side["sigma"])
        side["sigma"] = np.einsum("...ac,...cd,...bd->...ab", K, sigma, K)
        out[label] = side
    return out


def smooth_jacobian(rng: np.random.Generator) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The Jacobian ``∂λ/∂u`` of a random orientation-preserving change of coordinates
    ``λ = A u + ε (sin(k u²), sin(k u¹))``, as a function of ``(u¹, u²)`` per sample."""
    while True:
        A = rng.uniform(-1.5, 1.5, (2, 2))
        if np.linalg.det(A) > 0.8 and np.linalg.cond(A) < 6:
            break
    eps, k = 0.1, 1.5

    def jacobian(u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
        J = np.broadcast_to(A, (u2.shape[0], 2, 2)).copy()
        J[:, 0, 1] += eps * k * np.cos(k * u2)
        J[:, 1, 0] += eps * k * np.cos(k * u1)
        return J

    return jacobian


def rotation(rng: np.random.Generator) -> np.ndarray:
    """A random proper rotation."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def place(tree: dict[str, Any], R: np.ndarray, b: np.ndarray) -> dict[str, Any]:
    """The tree moved rigidly in space: ``X -> R X + b``, every other vector ``v -> R v``."""
    out = dict(tree)
    for label in ("plus", "minus"):
        side = {
            key: value if key == "sigma" else np.asarray(value) @ R.T for key, value in tree[label].items()
        }
        side["X"] = side["X"] + b
        out[label] = side
    if "supplies" in tree:
        out["supplies"] = {**tree["supplies"], "P": np.asarray(tree["supplies"]["P"]) @ R.T}
    return out


def general(tree: dict[str, Any], line: Line, rng: np.random.Generator) -> dict[str, Any]:
    """An adapted-coordinate tree in smooth general coordinates, placed at random in space."""
    jacobian = smooth_jacobian(rng)
    K = jacobian(np.full_like(line.s, N0), line.s)
    return place(change_coordinates(tree, K), rotation(rng), rng.uniform(-1, 1, 3))


def _build(
    name: str,
    line: Line,
    motion_of: Callable[[Line, float], Any],
    seed: int,
    *,
    reference_metric: bool = False,
) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    speed = rng.uniform(0.6, 2.5)
    tree = adapted_document(name, line, motion_of(line, speed), rng, reference_metric=reference_metric)
    return general(tree, line, rng)


def fold_steady(n: int = N, seed: int = 11) -> dict[str, Any]:
    """Lariat through a straight fold (no X_ll: the curvature checks are n/a)."""
    return _build("steady fold of a flat sheet", fold_line(n, 2.1), steady, seed)


def fold_quiescent(n: int = N, seed: int = 12) -> dict[str, Any]:
    """Semi-quiescent straight fold: the plus half-plane at rest, the minus one translating."""
    line = fold_line(n, 1.2, with_X_ll=True)
    return _build("semi-quiescent fold of a flat sheet", line, quiescent, seed)


def plane_cylinder_steady(n: int = N, seed: int = 13) -> dict[str, Any]:
    """Lariat from a plane onto a cylinder: the cylinder turns, the plane translates."""
    line = plane_cylinder_line(n)
    return _build("steady plane-cylinder", line, steady, seed, reference_metric=True)


def plane_cylinder_quiescent(n: int = N, seed: int = 14) -> dict[str, Any]:
    """Semi-quiescent plane-cylinder: the cylinder at rest, the plane laid onto it (tape
    wound onto a roll)."""
    line = plane_cylinder_line(n)
    return _build("semi-quiescent plane-cylinder", line, quiescent, seed)


def helix_fold(n: int = N, seed: int = 15) -> dict[str, Any]:
    """Lariat through a fold back along a helix: both layers on the cylinder, moving
    helically in opposite directions."""
    return _build("steady fold along a helix", helix_line(n), steady, seed, reference_metric=True)


def helix_fold_quiescent(n: int = N, seed: int = 16) -> dict[str, Any]:
    """Semi-quiescent fold back along a helix: the plus layer at rest, the minus layer
    pulled along at ``-U [[∂nX]] = -2U ν+``."""
    return _build("semi-quiescent fold along a helix", helix_line(n), quiescent, seed)


def fold_tension(n: int = N, seed: int = 17, extra: float = 0.05) -> dict[str, Any]:
    """The steady fold with an extra tension ``extra`` normal to the line on the plus side,
    ``sigma^ab += extra ν^a ν^b``. By hand: P = extra ν+ (ν+ = ∂nX+, unit) and
    E = W - ½ P·(X_t+ + X_t-) = extra ν+·X_t+ - ½ extra ν+·(X_t+ + X_t-)
    = ½ extra T (1 - ν+·ν-)."""
    rng = np.random.default_rng(seed)
    T = rng.uniform(0.6, 2.5)
    line = fold_line(n, 2.1, with_X_ll=True)
    motion = steady(line, T)
    motion = Motion(
        motion.X_t_plus,
        motion.X_t_minus,
        motion.u_t,
        motion.normal_tension_plus + extra,
        motion.normal_tension_minus,
    )
    tree = adapted_document("steady fold with extra tension", line, motion, rng)
    nu_plus, nu_minus = line.X_n_plus, line.X_n_minus
    tree["supplies"] = {
        "P": extra * nu_plus,
        "E": 0.5 * extra * T * (1.0 - np.einsum("ni,ni->n", nu_plus, nu_minus)),
    }
    return general(tree, line, rng)


def metric_jump(n: int = N, seed: int = 18, stretch: float = 1.05) -> dict[str, Any]:
    """A steady fold whose plus side is stretched normal to the line (``∂nX+`` longer by
    ``stretch``, velocities still compatible): not C¹-foldable. Fails metric, mass,
    boundary_velocity (the normal speeds differ), momentum, energy and Galilean
    invariance."""
    rng = np.random.default_rng(seed)
    base = fold_line(n, 2.1, with_X_ll=True)
    line = Line(
        base.l,
        base.s,
        base.X,
        base.X_s,
        stretch * base.X_n_plus,
        base.X_n_minus,
        base.u_l,
        base.X_ll,
    )
    tree = adapted_document("fold with a metric jump (fails)", line, steady(line, 1.5), rng)
    return general(tree, line, rng)


def free_edge(n: int = N, seed: int = 20) -> dict[str, Any]:
    """A flapping sheet's free edge that carries a tension along itself (a hem): at each sample a
    random frame X_a (not orthonormal), a line tangent lam0_l, a velocity X_t, and the stress
    sigma^ab = τ lam0_l^a lam0_l^b, so that ν_a sigma^ab = τ (ν·X_l) lam0_l^b = 0 (ν ⟂ X_l). The
    edge is material (lam0_dot = 0) and the plus side void: boundarymomentumsurf and
    boundaryenergysurf hold, P = 0, W = 0."""
    rng = np.random.default_rng(seed)
    X_a = rng.uniform(-1.0, 1.0, (n, 2, 3)) + np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    lam0_l = unit(rng.uniform(-1.0, 1.0, (n, 2)))
    tau = rng.uniform(0.1, 2.0, n)
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "name": "free edge of a flapping sheet, a hem under tension",
        "params": {"mu": MU},
        "jump": {"lam0_dot": np.zeros((n, 2)), "lam0_l": lam0_l, "t": np.full(n, T0)},
        "plus": {"void": True},
        "minus": {
            "X": rng.uniform(-1.0, 1.0, (n, 3)),
            "X_a": X_a,
            "X_t": rng.uniform(-2.0, 2.0, (n, 3)),
            "sigma": tau[:, None, None] * lam0_l[:, :, None] * lam0_l[:, None, :],
        },
    }


def _samples() -> tuple[Sample, ...]:
    return (
        Sample(
            "sheet-fold-steady",
            "lariat through a straight fold of a flat sheet: P = 0, E = 0",
            fold_steady,
        ),
        Sample(
            "sheet-fold-quiescent",
            "semi-quiescent straight fold: P = 0, E = 0",
            fold_quiescent,
        ),
        Sample(
            "sheet-plane-cylinder-steady",
            "lariat from a plane onto a cylinder along a generator: P = 0, E = 0",
            plane_cylinder_steady,
        ),
        Sample(
            "sheet-plane-cylinder-quiescent",
            "a plane laid onto a cylinder at rest along a generator: P = 0, E = 0",
            plane_cylinder_quiescent,
            format="npz",
        ),
        Sample(
            "sheet-helix-fold",
            "lariat through a fold back along a helix (a geodesic): P = 0, E = 0",
            helix_fold,
        ),
        Sample(
            "sheet-helix-fold-quiescent",
            "semi-quiescent fold back along a helix: P = 0, E = 0",
            helix_fold_quiescent,
        ),
        Sample(
            "sheet-fold-tension",
            "steady fold with extra line-normal tension: P and E non-zero, declared",
            fold_tension,
            format="npz",
        ),
        Sample(
            "sheet-free-edge",
            "a flapping sheet's free edge, tension along it only (a void side): P = 0, W = 0",
            free_edge,
        ),
        Sample(
            "sheet-metric-jump",
            "a fold whose metric jumps: fails metric, mass, energy and Galilean invariance",
            metric_jump,
            expect=1,
        ),
    )


__all__ = [
    "MU",
    "N0",
    "T0",
    "Line",
    "Motion",
    "N",
    "adapted_document",
    "change_coordinates",
    "fold_line",
    "fold_quiescent",
    "fold_steady",
    "fold_tension",
    "free_edge",
    "general",
    "helix_fold",
    "helix_fold_quiescent",
    "helix_line",
    "metric_jump",
    "place",
    "plane_cylinder_line",
    "plane_cylinder_quiescent",
    "plane_cylinder_steady",
    "quiescent",
    "rotation",
    "smooth_jacobian",
    "steady",
]
