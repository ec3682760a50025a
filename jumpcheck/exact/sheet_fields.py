"""An exact sheet field with a line discontinuity: a tape peeled from a table.

Material coordinates ``λ = (λ¹, λ²)``, the line at ``λ¹ = λ0(t) = x0 + c t + ½ a t²`` (straight,
along λ²). For ``λ¹ > λ0`` the tape lies flat on the table at rest, ``X = (λ¹, λ², 0)``,
unstressed: the plus side, into which ``ν`` points when the line is ordered along +λ². For
``λ¹ < λ0`` it has left the table at the peel angle θ along an arm of curvature κ (a circle in
the x–z plane, straight for κ = 0), carried with the front:

    X(λ, t) = (λ0(t), λ², 0) + γ(λ0(t) - λ¹),   γ(s) the arm at arc length s from the front,
    γ'(0) = (-cos θ, 0, sin θ),

so ``X`` is continuous across the line, ``|∂1X| = 1`` and ``∂1X·∂2X = 0`` (inextensible), and
``∂tX = λ̇0 ((1, 0, 0) + γ'(s))``: the material on the table is at rest and the arm's material
moves along the arm. The arm carries the tension ``F`` along it (``sigma^11 = F``) and a
tension ``sigma^22`` along the line on both sides (which enters neither P nor E).

At the line, eqs. ``momentumjumpsurf`` and ``energyjumpsurf`` with ``ν_a = (1, 0)``,
``V_n = λ̇0 = c`` and ``X_1^- = -γ'(0)`` give

    P = -F X_1^- - μ c² (1 - cos θ, 0, sin θ),   E = ½ F c (1 - cos θ),

and with the table as the agent ``A = W = (F - μc²) c (1 - cos θ)``, ``G = (F - μc²)(1 - cos θ)``
(docs/reference/spec.md §3: Kendall's peel with inertia). A rigid boost ``X → X + C t`` and a
linear change of the material coordinates ``λ → Kλ`` (``sigma → K sigma Kᵀ``) change neither.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._sample import Sample

MU = 0.5
F = 2.0
THETA = 1.1
C = 0.4


def arm(s: np.ndarray, theta: float, kappa: float) -> tuple[np.ndarray, np.ndarray]:
    """``γ(s)`` and ``γ'(s)`` (…, 3): the arm at arc length s from the front, leaving at the peel
    angle θ and turning in the x–z plane with curvature κ (straight for κ = 0)."""
    phi = theta + kappa * s  # the angle of γ' from -x, towards +z
    tangent = np.stack([-np.cos(phi), np.zeros_like(s), np.sin(phi)], axis=-1)
    if kappa == 0.0:
        return s[..., None] * tangent, tangent
    x = -(np.sin(phi) - np.sin(theta)) / kappa
    z = -(np.cos(phi) - np.cos(theta)) / kappa
    return np.stack([x, np.zeros_like(s), z], axis=-1), tangent


def peel_fields(
    *,
    nodes: int = 400,
    frames: int = 7,
    points: int = 5,
    dt: float = 0.05,
    theta: float = THETA,
    c: float = C,
    accel: float = 0.0,
    kappa: float = 0.0,
    F: float = F,
    sigma_line: float = 0.3,
    mu: float = MU,
    boost: Any = None,
    K: Any = None,
    noise: float = 0.0,
    seed: int = 31,
    velocities: bool = True,
) -> dict[str, Any]:
    """The field document of the peel (module docstring) at ``nodes`` scattered nodes (seeded)
    of ``[-1, 1] × [-0.6, 0.6]``, ``frames`` frames ``dt`` apart centred on t = 0, and the line's
    ``points`` points on ``λ² ∈ [-0.3, 0.3]``; ``boost`` adds ``C t``, ``K`` changes the material
    coordinates, ``noise`` adds seeded Gaussian noise of that size to X (and X_t)."""
    rng = np.random.default_rng(seed)
    lam = np.stack([rng.uniform(-1.0, 1.0, nodes), rng.uniform(-0.6, 0.6, nodes)], axis=-1)
    t = (np.arange(frames) - frames // 2) * dt
    lam0 = 0.02 + c * t + 0.5 * accel * t * t
    speed = c + accel * t
    s = lam0[:, None] - lam[None, :, 0]  # (m, n): arc length from the front, > 0 on the arm
    on_arm = s > 0
    gamma, tangent = arm(np.where(on_arm, s, 0.0), theta, kappa)
    front = np.stack(
        [
            np.broadcast_to(lam0[:, None], s.shape),
            np.broadcast_to(lam[None, :, 1], s.shape),
            np.zeros(s.shape),
        ],
        -1,
    )
    flat = np.stack([np.broadcast_to(lam[None, :, 0], s.shape), front[..., 1], np.zeros(s.shape)], -1)
    X = np.where(on_arm[..., None], front + gamma, flat)
    X_t = np.where(on_arm[..., None], speed[:, None, None] * (np.array([1.0, 0, 0]) + tangent), 0.0)
    sigma = np.zeros((frames, nodes, 2, 2))
    sigma[..., 1, 1] = sigma_line
    sigma[..., 0, 0] = np.where(on_arm, F, 0.0)
    line = np.stack(
        [
            np.broadcast_to(lam0[:, None], (frames, points)),
            np.broadcast_to(np.linspace(-0.3, 0.3, points), (frames, points)),
        ],
        -1,
    )
    if boost is not None:
        C_ = np.asarray(boost, dtype=float)
        X = X + t[:, None, None] * C_
        X_t = X_t + C_
    if K is not None:
        K_ = np.asarray(K, dtype=float)
        lam = lam @ K_.T
        line = line @ K_.T
        sigma = np.einsum("ac,mncd,bd->mnab", K_, sigma, K_)
    if noise:
        X = X + noise * rng.standard_normal(X.shape)
        X_t = X_t + noise * rng.standard_normal(X_t.shape)
    fields: dict[str, Any] = {"lam": lam, "t": t, "X": X, "sigma": sigma}
    if velocities:
        fields["X_t"] = X_t
    return {
        "jumpcheck": 1,
        "kind": "fields",
        "body": "sheet",
        "name": "tape peeled from a table",
        "params": {"mu": mu},
        "fields": fields,
        "track": {"lam0": line},
    }


def peel_supplies(theta: float = THETA, c: Any = C, F: float = F, mu: float = MU) -> dict[str, Any]:
    """P and E of the peel at the front speed ``c`` (a number, or one per frame), per the module
    docstring: one row per speed."""
    speed = np.atleast_1d(np.asarray(c, dtype=float))[:, None]
    X_1 = np.array([np.cos(theta), 0.0, -np.sin(theta)])
    P = -F * X_1 - mu * speed**2 * np.array([1 - np.cos(theta), 0.0, np.sin(theta)])
    return {"P": P, "E": 0.5 * F * speed[:, 0] * (1 - np.cos(theta))}


#: the shipped sample's front acceleration
ACCEL = 1.5


def peel_sample() -> dict[str, Any]:
    """The shipped sample: an accelerating peel (the front at ``c + a t``) at 200 nodes and 7
    frames, velocities from the time fits, with its supplies declared frame by frame."""
    tree = peel_fields(nodes=200, frames=7, points=5, accel=ACCEL, velocities=False)
    tree["name"] = "tape peeled from a table at 63°, accelerating: P, E of the peel with inertia"
    tree["supplies"] = peel_supplies(c=C + ACCEL * tree["fields"]["t"])
    return tree


def _samples() -> tuple[Sample, ...]:
    return (
        Sample(
            "fields-sheet-peel",
            "a tape peeled from a table, fields at scattered nodes: extracted, P and E of the peel",
            peel_sample,
            format="npz",
        ),
    )


__all__ = ["arm", "peel_fields", "peel_sample", "peel_supplies"]
