"""Exact sheet tips (docs/reference/spec.md §2.4): the trouser tear, the peel, a knife slitting a moving web,
a straight crack, and two that must fail.

Each builder returns a jump-state tree from the kinematics and the balance laws of its
configuration (compatibility ``X_t + s τ = w`` on every arm, steady fields ``X_t = w -
lam0_dot^a X_a`` on the contours, free fold lines and faces); what they imply for ``G``, ``E``
and ``J_e`` (Rivlin and Thomas, Kendall with inertia, the knife's force) is derived in the tests
from those laws.

- :func:`trouser`: the quasi-static trouser tear of an inextensible sheet. The legs hang
  perpendicular to the waist; the fold lines below the waist are free only when the sheet's
  tension across them is ``mu c²`` on both sides (the semi-quiescent fold, section
  ``examples``), so the rest of the leg load F is a concentrated tension ``F - mu b c²`` along
  each inseam (docs/reference/tips.md A-7). Circular contours cross the waist and both legs.
- :func:`dynamic_trouser`: the string limit, three strands meeting at the tip (a waist of mass
  2m per length, two legs of mass m pulled with F), the legs' plane turned by ``beta`` about
  the waist.
- :func:`peel`: one strand peeled at angle θ off a strip at rest.
- :func:`knife`: a web moving at U past a knife at rest that slits it; the knife's force K
  reaches the web through the radial 1/r stress field ``sigma = (K/π) cos θ / r e_r e_r``
  (divergence free, and free on the radial crack faces), so the contour terms carry a finite
  force at every radius. With ``K = 0`` and a uniform tension along the crack
  (:func:`straight_crack`) everything vanishes.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ._sample import Sample

MU = 0.2
#: sample times (the tip moves, so boosts also move X)
TIMES = np.array([0.0, 0.5, 1.0])


def _circle(eps: float, start: float, points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angles, unit co-normals and trapezoid weights of a full circle of radius eps from angle
    ``start`` back to it (the rule is exact for the trigonometric integrands of a smooth field)."""
    theta = start + np.linspace(0.0, 2 * np.pi, points + 1)
    ds = np.full(points + 1, 2 * np.pi * eps / points)
    ds[[0, -1]] *= 0.5
    return theta, np.stack([np.cos(theta), np.sin(theta)], -1), ds


def _gauss_sectors(eps: float, edges: list[float], points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angles, co-normals and Gauss-Legendre weights on each sector ``edges[i]..edges[i+1]``."""
    x, wq = np.polynomial.legendre.leggauss(points)
    thetas: list[np.ndarray] = []
    weights: list[np.ndarray] = []
    for lo, hi in itertools.pairwise(edges):
        thetas.append(0.5 * (hi - lo) * x + 0.5 * (hi + lo))
        weights.append(0.5 * (hi - lo) * wq * eps)
    theta = np.concatenate(thetas)
    return theta, np.stack([np.cos(theta), np.sin(theta)], -1), np.concatenate(weights)


def _fold(
    X_tip: np.ndarray,
    along: float,
    waist: np.ndarray,
    leg: np.ndarray,
    w: np.ndarray,
    lam0_dot: np.ndarray,
    sigma: np.ndarray,
    points: tuple[float, ...] = (0.002, 0.01, 0.05, 0.25),
) -> dict[str, Any]:
    """A trouser fold's jump state at points ``l`` from the tip along ``t = (0, along)``: the
    waist at rest and the leg moving with ``w - lam0_dot^a X_a`` (steady), both under
    ``sigma = mu c² e_1 e_1``, the semi-quiescent fold (free: P = 0, E = 0 per length). The plus
    side is the one ν = θ × N points into: the waist for the upper fold, the leg for the lower."""
    l = np.asarray(points, dtype=float)
    X = X_tip[:, None, :] + along * l[None, :, None] * np.array([0.0, 1.0, 0.0])
    K = l.size

    def side(frame: np.ndarray) -> dict[str, np.ndarray]:
        X_t = w - np.einsum("a,ai->i", lam0_dot, frame)
        return {
            "X": X,
            "X_a": np.broadcast_to(frame, (K, 2, 3)).copy(),
            "X_t": np.broadcast_to(X_t, (K, 3)).copy(),
            "sigma": np.broadcast_to(sigma, (K, 2, 2)).copy(),
        }

    plus, minus = (side(waist), side(leg)) if along > 0 else (side(leg), side(waist))
    return {
        "jump": {
            "l": l,
            "lam0_dot": np.broadcast_to(lam0_dot, (K, 2)).copy(),
            "lam0_l": np.broadcast_to([0.0, along], (K, 2)).copy(),
        },
        "plus": plus,
        "minus": minus,
    }


def trouser(
    F: float = 3.0,
    b: float = 0.5,
    mu: float = MU,
    c: float = 0.05,
    radii: tuple[float, ...] = (0.01, 0.05, 0.2),
    points: int = 12,
    fold_tension: float = 0.0,
    fold_exponent: float = 0.0,
) -> dict[str, Any]:
    """The quasi-static trouser tear at tear speed c: waist ``x > 0`` flat and at rest, legs
    ``x < 0`` hanging up (``y > 0``) and down (``y < 0``), the tip at ``λ0 = (c t, 0)``.

    ``fold_tension`` δ and ``fold_exponent`` p add ``δ y^p`` to the upper leg's ``sigma^11``
    (``y``: the distance from the tip along the upper fold): divergence free (it depends on y
    alone) and free on the inseam (``n = (0, -1)``), so the upper fold carries the line supply
    ``δ l^p`` per length (and the contours that cross it ``∫_0^eps`` of it) and nothing else
    changes. The leg's contour points then use Gauss points in ``v`` with ``θ = π - (π/2)
    v^(1/(p+1))``, which makes the integrand smooth (p > -1)."""
    if fold_tension and fold_exponent <= -1.0:
        raise ValueError("a fold supply l^p with p <= -1 has no contour flux (not integrable)")
    f = F - mu * b * c**2
    frames = {
        "waist": np.array([[1.0, 0, 0], [0, 1.0, 0]]),
        "upper": np.array([[0, 0, -1.0], [0, 1.0, 0]]),
        "lower": np.array([[0, 0, 1.0], [0, 1.0, 0]]),
    }
    w = np.array([c, 0.0, 0.0])
    lam0_dot = np.array([c, 0.0])
    sigma = mu * c**2 * np.array([[1.0, 0], [0, 0]])
    contours = _trouser_contours(radii, points, frames, w, lam0_dot, sigma)
    X_tip = TIMES[:, None] * w
    arms = _trouser_arms(X_tip, frames, w, c, f, lam0_dot, sigma)
    if fold_tension:
        _tension_the_upper_fold(contours, arms, radii, points, fold_tension, fold_exponent)
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet-tip",
        "name": f"quasi-static trouser tear (F = {F:g}, c = {c:g})",
        "params": {"mu": mu},
        "tip": {
            "lam0": TIMES[:, None] * lam0_dot,
            "lam0_dot": lam0_dot,
            "X": X_tip,
            "w": w,
            "t": TIMES,
            "passive": True,
            "steady": True,
            "ideal": True,
        },
        "contours": contours,
        "arms": arms,
        "supplies": {"P": np.zeros(3), "E": 0.0},
    }


def _trouser_contours(
    radii: tuple[float, ...],
    points: int,
    frames: dict[str, np.ndarray],
    w: np.ndarray,
    lam0_dot: np.ndarray,
    sigma: np.ndarray,
) -> dict[str, Any]:
    """The trouser's circular contours of radii ``radii`` about the tip, crossing the waist
    (``|θ| < π/2``) and both legs, ``points`` Gauss points per sector, the fields steady in the
    tip's frame (``X_t = w - lam0_dot^a X_a``) under the uniform ``sigma``."""
    contours = {}
    for i, eps in enumerate(radii):
        theta, n, ds = _gauss_sectors(eps, [-np.pi, -np.pi / 2, np.pi / 2, np.pi], points)
        sector = np.where(np.abs(theta) < np.pi / 2, "waist", np.where(theta > 0, "upper", "lower"))
        X_a = np.stack([frames[s] for s in sector])
        X_t = w - np.einsum("a,kai->ki", lam0_dot, X_a)  # steady in the tip's frame
        contours[f"r{i}"] = {
            "eps": eps,
            "n": n,
            "ds": ds,
            "X_a": X_a,
            "X_t": X_t,
            "sigma": np.broadcast_to(sigma, (len(theta), 2, 2)).copy(),
        }
    return contours


def _tension_the_upper_fold(
    contours: dict[str, Any],
    arms: dict[str, Any],
    radii: tuple[float, ...],
    points: int,
    delta: float,
    p: float,
) -> None:
    """``sigma^11 += δ y^p`` on the upper leg: its contour points (re-placed by the substitution
    ``θ = π - (π/2) v^q``, ``q = 1/(p+1)``, Gauss-Legendre in v) and the upper fold's leg side."""
    x, wq = np.polynomial.legendre.leggauss(points)
    v, wv = 0.5 * (x[::-1] + 1.0), 0.5 * wq[::-1]
    q = 1.0 / (p + 1.0)
    theta = np.pi - 0.5 * np.pi * v**q  # increasing: v runs from 1 down
    for i, eps in enumerate(radii):
        contour = contours[f"r{i}"]
        upper = np.flatnonzero((contour["n"][:, 0] < 0) & (contour["n"][:, 1] > 0))
        contour["n"][upper] = np.stack([np.cos(theta), np.sin(theta)], -1)
        contour["ds"][upper] = eps * 0.5 * np.pi * q * v ** (q - 1.0) * wv
        contour["sigma"][upper, 0, 0] += delta * (eps * np.sin(theta)) ** p
    leg = arms["upper_fold"]["line"]["minus"]
    leg["sigma"][:, 0, 0] += delta * arms["upper_fold"]["line"]["jump"]["l"] ** p


def _trouser_arms(
    X_tip: np.ndarray,
    frames: dict[str, np.ndarray],
    w: np.ndarray,
    c: float,
    f: float,
    lam0_dot: np.ndarray,
    sigma: np.ndarray,
) -> dict[str, Any]:
    """The trouser's arms: the two inseams (faces carrying the concentrated tension ``f = F - mu
    b c²``, compatibility ``X_t = w + c τ``) and the two free folds below the waist."""
    arms: dict[str, Any] = {}
    for name, frame, n_face in (("upper", frames["upper"], [0, -1.0]), ("lower", frames["lower"], [0, 1.0])):
        tau = -frame[0]
        arms[f"{name}_inseam"] = {
            "role": "face",
            "t": [-1.0, 0],
            "tau": tau,
            "X": X_tip,
            "X_t": w + c * tau,
            "f": f,
            "gamma": f,
            "side": {"n": n_face, "X_a": frame, "sigma": sigma},
        }
    for name, along, leg in (("upper_fold", 1.0, "upper"), ("lower_fold", -1.0, "lower")):
        arms[name] = {
            "role": "line",
            "t": [0, along],
            "tau": [0, along, 0],
            "X": X_tip,
            "line": _fold(X_tip, along, frames["waist"], frames[leg], w, lam0_dot, sigma),
        }
    return arms


def dynamic_trouser(
    F: float = 2.0,
    m: float = 0.3,
    c: float = 1.5,
    beta: float = 0.7,
    free_waist: bool = False,
    waist_mass: float | None = None,
) -> dict[str, Any]:
    """The trouser in the string limit: the waist (mass 2m, at rest, along +x from the tip),
    two legs (mass m, tension F) along ±(0, cos beta, sin beta), the tip tearing at c. The
    waist's tension is what makes the tip free, ``2 m c²``, or 0 (``free_waist``: the tip then
    carries a force); each leg carries the edge energy ``F - m c²`` of an ideal tear."""
    w = np.array([c, 0.0, 0.0])
    leg = np.array([0.0, np.cos(beta), np.sin(beta)])
    X_tip = TIMES[:, None] * w
    gamma = F - m * c**2
    arms = {
        "waist": {
            "role": "strand",
            "t": [1.0, 0],
            "tau": [1.0, 0, 0],
            "X": X_tip,
            "X_t": [0.0, 0, 0],
            "f": 0.0 if free_waist else 2 * m * c**2,
            "m": 2 * m if waist_mass is None else waist_mass,
        }
    }
    for name, tau in (("upper", leg), ("lower", -leg)):
        arms[name] = {
            "role": "strand",
            "t": [-1.0, 0],
            "tau": tau,
            "X": X_tip,
            "X_t": w + c * tau,
            "f": F,
            "m": m,
            "gamma": gamma,
        }
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet-tip",
        "name": f"dynamic trouser, string limit (beta = {beta:g}{', free waist' if free_waist else ''})",
        "tip": {
            "lam0": TIMES[:, None] * np.array([c, 0.0]),
            "lam0_dot": [c, 0.0],
            "X": X_tip,
            "w": w,
            "t": TIMES,
            "passive": True,
            "ideal": not free_waist,
        },
        "arms": arms,
        "supplies": {"P": np.zeros(3), "E": 0.0} if not free_waist else {},
    }


def peel(F: float = 2.0, m: float = 0.3, c: float = 1.5, theta: float = 2.0) -> dict[str, Any]:
    """A strand peeled at angle θ (from the already peeled direction) off a strip at rest: the
    bonded strip along +x from the front, the peeled arm along ``(-cos θ, sin θ, 0)``, the front
    moving into the strip at c; the agent is the strip."""
    w = np.array([c, 0.0, 0.0])
    tau = np.array([-np.cos(theta), np.sin(theta), 0.0])
    X_tip = TIMES[:, None] * w
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet-tip",
        "name": f"peel at angle {theta:g}",
        "tip": {
            "lam0": TIMES[:, None] * np.array([c, 0.0]),
            "lam0_dot": [c, 0.0],
            "X": X_tip,
            "w": w,
            "t": TIMES,
            "agent": "arm:strip",
        },
        "arms": {
            "strip": {
                "role": "strand",
                "t": [1.0, 0],
                "tau": [1.0, 0, 0],
                "X": X_tip,
                "X_t": [0.0, 0, 0],
                "m": m,
            },
            "peeled": {
                "role": "strand",
                "t": [-1.0, 0],
                "tau": tau,
                "X": X_tip,
                "X_t": w + c * tau,
                "f": F,
                "m": m,
            },
        },
    }


def knife(
    K: float = 1.5,
    U: float = 2.0,
    gamma: float = 0.4,
    mu: float = MU,
    tension: float = 0.0,
    radii: tuple[float, ...] = (1e-3, 1e-2, 0.3),
    points: int = 32,
    face_load: float = 0.0,
) -> dict[str, Any]:
    """A web moving at U e_x past a knife at rest at the origin: the tip at ``λ0 = (-U t, 0)``,
    the slit faces along +x from it (material and moving with the web), the knife's force K
    through ``sigma = (K/π) cos θ / r e_r e_r`` plus a uniform ``tension`` along the crack.

    ``face_load`` p adds the bounded stress ``sigma^22 = p θ / 2π`` (θ from the upper face, 0, to
    the lower one, 2π): a load on the lower face whose contour terms grow like eps, which only the
    limit eps -> 0 removes; the contours then use Gauss-Legendre points (the integrand is no longer
    periodic) and the faces give no side state."""
    lam0_dot = np.array([-U, 0.0])
    frame = np.eye(2, 3)
    X_t = np.array([U, 0.0, 0.0])
    contours = _knife_contours(K, tension, face_load, radii, points, frame, X_t)
    X_tip = np.zeros((1, 3))
    arms = _knife_faces(K, tension, gamma, face_load, X_tip, X_t, frame)
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet-tip",
        "name": f"knife slitting a moving web (K = {K:g}, U = {U:g})",
        "params": {"mu": mu},
        "tip": {
            "lam0": TIMES[:, None] * lam0_dot,
            "lam0_dot": lam0_dot,
            "X": X_tip,
            "w": [0.0, 0, 0],
            "t": TIMES,
            "passive": True,
            "steady": True,
        },
        "contours": contours,
        "arms": arms,
        "supplies": {"P": [K, 0.0, 0.0], "E": U * (K - 2 * gamma)},
    }


def _knife_contours(
    K: float,
    tension: float,
    face_load: float,
    radii: tuple[float, ...],
    points: int,
    frame: np.ndarray,
    X_t: np.ndarray,
) -> dict[str, Any]:
    """The knife's circular contours of radii ``radii`` about the tip, the web moving with
    ``X_t``, under ``sigma = (K/π) cos θ / r e_r e_r`` plus the uniform ``tension`` along the crack
    and the face load's ``p θ / 2π e_2 e_2`` (Gauss-Legendre sectors with a face load, else
    ``points`` equal arcs)."""
    contours = {}
    for i, eps in enumerate(radii):
        if face_load:
            theta, n, ds = _gauss_sectors(eps, [0.0, np.pi, 2 * np.pi], points)
        else:
            theta, n, ds = _circle(eps, 0.0, points)
        e_r = n
        sigma = (K / (np.pi * eps)) * np.cos(theta)[:, None, None] * np.einsum("ka,kb->kab", e_r, e_r)
        sigma = sigma + tension * np.array([[1.0, 0], [0, 0]])
        sigma = sigma + face_load * (theta / (2 * np.pi))[:, None, None] * np.array([[0, 0], [0, 1.0]])
        k = len(theta)
        contours[f"r{i}"] = {
            "eps": eps,
            "n": n,
            "ds": ds,
            "X_a": np.broadcast_to(frame, (k, 2, 3)).copy(),
            "X_t": np.broadcast_to(X_t, (k, 3)).copy(),
            "sigma": sigma,
        }
    return contours


def _knife_faces(
    K: float,
    tension: float,
    gamma: float,
    face_load: float,
    X_tip: np.ndarray,
    X_t: np.ndarray,
    frame: np.ndarray,
) -> dict[str, Any]:
    """The slit's two faces (material, moving with the web, face energy ``gamma``), with the side
    state at ``r = 0.05`` on the crack line unless a ``face_load`` is applied (then none)."""
    r_face = 0.05
    face_sigma = (K / (np.pi * r_face)) * np.array([[1.0, 0], [0, 0]]) + tension * np.array(
        [[1.0, 0], [0, 0]]
    )
    arms: dict[str, Any] = {
        name: {
            "role": "face",
            "t": [1.0, 0],
            "tau": [1.0, 0, 0],
            "X": X_tip,
            "X_t": X_t,
            "gamma": gamma,
            "side": {"n": n_face, "X_a": frame, "sigma": face_sigma},
        }
        for name, n_face in (("upper_face", [0, -1.0]), ("lower_face", [0, 1.0]))
    }
    if face_load:
        for arm in arms.values():
            del arm["side"]
    return arms


def straight_crack(tension: float = 0.8, U: float = 2.0) -> dict[str, Any]:
    """A straight crack in a web moving at U under a uniform tension along the crack, with no
    knife and no face energy: every supply is 0."""
    tree = knife(K=0.0, U=U, gamma=0.0, tension=tension)
    tree["name"] = "straight crack under uniform tension"
    tree["tip"]["ideal"] = True
    tree["supplies"] = {"P": np.zeros(3), "E": 0.0}
    return tree


def knife_declared_free() -> dict[str, Any]:
    """Must fail: the knife's tip declared free (P = 0) and ideal (E = 0, G = G_c)."""
    tree = knife()
    tree["name"] = "knife declared as a free, ideal tip (must fail)"
    tree["tip"]["ideal"] = True
    tree["supplies"] = {"P": np.zeros(3), "E": 0.0}
    return tree


def junction_without_mass_conservation() -> dict[str, Any]:
    """Must fail: the dynamic trouser with a waist of mass 2.2 m per length, so that mass is
    created at the tip (M = 0.2 m c) and P changes by M C under a boost."""
    tree = dynamic_trouser(waist_mass=2.2 * 0.3)
    tree["name"] = "junction that does not conserve mass (must fail)"
    tree["supplies"] = {}
    tree["tip"]["ideal"] = False
    return tree


def knife_fields(
    K: float = 1.5,
    U: float = 2.0,
    gamma: float = 0.4,
    mu: float = MU,
    face_load: float = 0.0,
    rings: int = 33,
    rays: int = 49,
) -> dict[str, Any]:
    """The knife's exact field as a tip field document: a polar mesh that moves with the tip
    (rings geometric from 0.004 to 0.4, rays from the upper face round to the lower one), two
    frames. With 33 rings the default radii of the extraction (four, geometric from the second
    ring to the last but one) fall on rings, where the interpolation is exact."""
    t = np.array([0.0, 0.5])
    r = np.geomspace(0.004, 0.4, rings)
    theta = np.linspace(0.0, 2 * np.pi, rays)
    e_r = np.stack([np.cos(theta), np.sin(theta)], -1)
    radial = np.einsum("ka,kb->kab", e_r, e_r) * (K / np.pi * np.cos(theta))[:, None, None]
    load = face_load * (theta / (2 * np.pi))[None, :, None, None] * np.diag([0.0, 1.0])
    sigma = radial[None] / r[:, None, None, None] + load
    m = t.size
    faces = {
        name: {"role": "face", "t": [1.0, 0], "tau": [1.0, 0, 0], "X_t": [U, 0, 0], "gamma": gamma}
        for name in ("upper_face", "lower_face")
    }
    return {
        "jumpcheck": 1,
        "kind": "fields",
        "body": "sheet-tip",
        "name": f"knife slitting a moving web, from fields (K = {K:g})",
        "params": {"mu": mu},
        "fields": {
            "t": t,
            "r": r,
            "theta": theta,
            "X_a": np.broadcast_to(np.eye(2, 3), (m, rings, rays, 2, 3)).copy(),
            "X_t": np.broadcast_to([U, 0.0, 0.0], (m, rings, rays, 3)).copy(),
            "sigma": np.broadcast_to(sigma, (m, rings, rays, 2, 2)).copy(),
        },
        "track": {
            "lam0": np.stack([-U * t, 0 * t], -1),
            "lam0_dot": np.tile([-U, 0.0], (m, 1)),
            "X": np.zeros((m, 3)),
            "w": np.zeros((m, 3)),
        },
        "tip": {"steady": True, "passive": True},
        "arms": faces,
    }


def change_coordinates(tree: dict[str, Any], L: np.ndarray) -> dict[str, Any]:
    """The same tip in material coordinates ``λ' = L λ`` (docs/reference/tips.md §4): contravariant
    ``lam0``, ``lam0_dot``, ``e``, the arms' ``t`` and the stresses (``sigma' = L sigma Lᵀ``),
    covariant ``X_a`` and co-normals (``X'_a = X_b (L⁻¹)^b_a``) and the metric; ``ds`` is metric
    length and does not change. A document without ``params.a`` and without contours (metric
    the identity) gets the transformed identity."""
    L = np.asarray(L, dtype=float)
    L_inv = np.linalg.inv(L)

    def up(v: Any) -> np.ndarray:
        return np.einsum("ab,...b->...a", L, np.asarray(v, dtype=float))

    def down(v: Any) -> np.ndarray:
        return np.einsum("...b,ba->...a", np.asarray(v, dtype=float), L_inv)

    def frame(X_a: Any) -> np.ndarray:
        return np.einsum("...bi,ba->...ai", np.asarray(X_a, dtype=float), L_inv)

    def stress(s: Any) -> np.ndarray:
        return np.einsum("ac,...cd,bd->...ab", L, np.asarray(s, dtype=float), L)

    out = {**tree, "tip": dict(tree["tip"]), "params": dict(tree.get("params", {}))}
    for key in ("lam0", "lam0_dot", "e"):
        if key in out["tip"]:
            out["tip"][key] = up(out["tip"][key])
    a = np.asarray(out["params"].get("a", np.eye(2)), dtype=float)
    if "a" in out["params"] or not tree.get("contours"):
        out["params"]["a"] = np.einsum("ca,...cd,db->...ab", L_inv, a, L_inv)
    out["contours"] = {
        name: {**c, "n": down(c["n"]), "X_a": frame(c["X_a"]), "sigma": stress(c["sigma"])}
        for name, c in tree.get("contours", {}).items()
    }
    arms = {}
    for name, arm in tree.get("arms", {}).items():
        arm = {**arm, "t": up(arm["t"])}
        if "side" in arm:
            side = arm["side"]
            arm["side"] = {"n": down(side["n"]), "X_a": frame(side["X_a"]), "sigma": stress(side["sigma"])}
        arms[name] = arm
    out["arms"] = arms
    return out


def _samples() -> tuple[Sample, ...]:
    return (
        Sample(
            "sheet-tip-trouser", "quasi-static trouser tear: P = 0, E = 0, G = G_c = 2(F - mu b c²)", trouser
        ),
        Sample(
            "sheet-tip-trouser-dynamic",
            "trouser in the string limit: P = 0, E = 0, G = 2(F - m c²) for any agent",
            dynamic_trouser,
        ),
        Sample(
            "sheet-tip-peel", "strand peeled at angle θ: G = (F - m c²)(1 - cos θ) (agent: the strip)", peel
        ),
        Sample(
            "sheet-tip-knife", "knife slitting a moving web through a 1/r field: G = K", knife, format="npz"
        ),
        Sample(
            "sheet-tip-straight-crack", "straight crack under uniform tension: every supply 0", straight_crack
        ),
        Sample(
            "fields-sheet-tip-knife",
            "the knife's 1/r field on a polar mesh around the tip: extracted, G = K",
            knife_fields,
            format="npz",
        ),
        Sample(
            "sheet-tip-bad-free-knife",
            "the knife declared free and ideal: fails tip_momentum, tip_energy, griffith",
            knife_declared_free,
            expect=1,
        ),
        Sample(
            "sheet-tip-bad-mass",
            "a junction that creates mass: fails tip_mass and Galilean invariance (P changes by M C)",
            junction_without_mass_conservation,
            expect=1,
        ),
    )


__all__ = [
    "MU",
    "TIMES",
    "change_coordinates",
    "dynamic_trouser",
    "junction_without_mass_conservation",
    "knife",
    "knife_declared_free",
    "knife_fields",
    "peel",
    "straight_crack",
    "trouser",
]
