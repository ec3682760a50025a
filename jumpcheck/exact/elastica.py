"""Exact elastica states: a contact rolling steadily along a substrate (the
adhesion anchor of docs/reference/spec.md §3), a moving contact with continuous tangent, a moving
kink, and states that break the kinematics: a contact that moves while both
sides stay at rest (inadmissible: its tangent would have to jump), and
derivatives that break inextensibility.

Every state is a true inextensible planar motion near s0: on each side the
tangent is ``X_s = (cos φ, sin φ)`` with the angle φ(s, t) given by its
one-sided derivatives, so that (with ``t = X_s``, ``n = (-sin φ, cos φ)``)

    X_ss = φ_s n,  X_sss = φ_ss n - φ_s² t,  X_ts = φ_t n,  X_tts = φ_tt n - φ_t² t.

The plane is then turned into E³ by a seeded rotation per sample (except for
the adhesion state, which stays in the plane and is written with 2-component
vectors). The declared supplies are worked out by hand in the (t, n) frame of
each side, not by the kernels.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..kernels._jump import dot
from ._sample import Sample

N = 16
MU = 0.08
M_ROT = 0.004
B_BEND = 0.3


class Angle(NamedTuple):
    """The tangent angle φ on one side at s0 and its derivatives, per sample."""

    phi: np.ndarray
    phi_s: np.ndarray
    phi_ss: np.ndarray
    phi_t: np.ndarray
    phi_tt: np.ndarray

    @property
    def t(self) -> np.ndarray:
        return np.stack([np.cos(self.phi), np.sin(self.phi)], axis=-1)

    @property
    def n(self) -> np.ndarray:
        return np.stack([-np.sin(self.phi), np.cos(self.phi)], axis=-1)

    def derivatives(self, centripetal: bool = True, curvature_square: bool = True) -> dict[str, np.ndarray]:
        """X_s, X_ss, X_sss, X_ts, X_tts in the plane. ``centripetal=False`` drops the
        ``-φ_t² t`` term of X_tts and ``curvature_square=False`` the ``-φ_s² t`` term of X_sss:
        the errors that break inextensibility."""
        t, n = self.t, self.n
        spin2 = self.phi_t**2 if centripetal else np.zeros_like(self.phi_t)
        bend2 = self.phi_s**2 if curvature_square else np.zeros_like(self.phi_s)
        return {
            "X_s": t,
            "X_ss": self.phi_s[:, None] * n,
            "X_sss": self.phi_ss[:, None] * n - bend2[:, None] * t,
            "X_ts": self.phi_t[:, None] * n,
            "X_tts": self.phi_tt[:, None] * n - spin2[:, None] * t,
        }


def _rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` proper rotations of E³ (seeded)."""
    q, r = np.linalg.qr(rng.standard_normal((n, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=1, axis2=2))[:, None, :]
    q[np.linalg.det(q) < 0, :, 0] *= -1
    return q


def _embed(v: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Planar vectors (N, 2) as vectors of E³ in the plane turned by Q (N, 3, 3)."""
    return np.einsum("nij,nj->ni", Q, np.concatenate([v, np.zeros((len(v), 1))], axis=1))


def _doc(
    name: str,
    plus: dict[str, Any],
    minus: dict[str, Any],
    s0_dot: np.ndarray,
    supplies: dict[str, Any] | None = None,
) -> dict[str, Any]:
    n = len(s0_dot)
    doc: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "elastica",
        "name": name,
        "params": {"mu": MU, "M": M_ROT, "B": B_BEND},
        "jump": {"s0_dot": s0_dot, "t": np.linspace(0.0, 1.0, n)},
        "plus": plus,
        "minus": minus,
    }
    if supplies is not None:
        doc["supplies"] = supplies
    return doc


def _side(
    X: np.ndarray, X_t: np.ndarray, sigma: np.ndarray, vectors: dict[str, np.ndarray]
) -> dict[str, Any]:
    return {"X": X, **vectors, "X_t": X_t, "sigma": sigma}


def _speeds(rng: np.random.Generator, n: int) -> np.ndarray:
    """Contact speeds of either sign, 0.2 ≤ |s0_dot| ≤ 2."""
    return rng.choice([-1.0, 1.0], n) * rng.uniform(0.2, 2.0, n)


def _flat(n: int) -> Angle:
    zero = np.zeros(n)
    return Angle(zero, zero, zero, zero, zero)


def static_contact(n: int = N, seed: int = 11) -> dict[str, Any]:
    """An inadmissible contact: both sides at rest (X_t = X_ts = X_tts = 0) while the contact
    moves, the bonded side (minus) straight along x, the free side (plus) leaving it
    tangentially with curvature κ (X_ss+ = κ n).

    The tangent is continuous now, but ``[[X_ts + s0_dot X_ss]] = s0_dot κ n ≠ 0``: as the
    contact moves, the tangent at the contact would jump. It fails
    ``tangent_rate_compatibility`` by ``|s0_dot| κ`` (the admissible state is
    :func:`rolling`, whose free material turns as it is laid down); its brackets would give
    E = ½ Bκ² s0_dot, the opposite sign of the rolling contact's.
    """
    rng = np.random.default_rng(seed)
    kappa = rng.uniform(0.5, 3.0, n)
    kappa_s = rng.uniform(-1.0, 1.0, n)
    free = Angle(np.zeros(n), kappa, kappa_s, np.zeros(n), np.zeros(n))
    s0_dot = _speeds(rng, n)
    sigma_plus, sigma_minus = rng.uniform(0.0, 1.0, (2, n))
    X = np.column_stack([rng.uniform(-1, 1, n), np.zeros(n)])
    rest = np.zeros((n, 2))
    return _doc(
        "contact moving while both sides rest (inadmissible: fails)",
        _side(X, rest, sigma_plus, free.derivatives()),
        _side(X, rest, sigma_minus, _flat(n).derivatives()),
        s0_dot,
    )


def rolling(n: int = N, seed: int = 12) -> dict[str, Any]:
    """A contact rolling steadily along a substrate: the free side's shape is
    carried along with the contact, X(s, t) = Γ(s - s0(t)) + s0_dot t e_x with
    constant s0_dot = c, while the bonded side (minus) rests straight along x.

    At the contact X_t+ = c (e_x - X_s) = 0, but the free material turns as it is
    laid down or lifted: X_ts+ = -c X_ss+ = -cκ n and X_tts+ = c² X_sss+, so that
    ``[[X_ts + s0_dot X_ss]] = 0`` and the tangent stays continuous. Then
    P = (Mc² - B)(κ_s n - κ² t) + [[sigma]] t, R = (B - Mc²) κ n and
    E = W = -½ (B - Mc²) κ² c, so |G| = ½ Bκ² at M = 0: the contact-curvature
    condition of adhesion. The agent is the substrate (the bonded side).
    """
    rng = np.random.default_rng(seed)
    kappa = rng.uniform(0.5, 3.0, n)
    kappa_s = rng.uniform(-1.0, 1.0, n)
    c = _speeds(rng, n)
    free = Angle(np.zeros(n), kappa, kappa_s, -c * kappa, c**2 * kappa_s)
    sigma_plus, sigma_minus = rng.uniform(0.0, 1.0, (2, n))
    Q = _rotations(rng, n)
    X = rng.uniform(-1, 1, (n, 3))
    t, nrm = free.t, free.n
    stiffness = B_BEND - M_ROT * c**2
    P = (
        -stiffness[:, None] * (kappa_s[:, None] * nrm - (kappa**2)[:, None] * t)
        + (sigma_plus - sigma_minus)[:, None] * t
    )
    plus = {k: _embed(v, Q) for k, v in free.derivatives().items()}
    minus = {k: _embed(v, Q) for k, v in _flat(n).derivatives().items()}
    rest = np.zeros((n, 3))
    doc = _doc(
        "contact rolling steadily along a substrate",
        _side(X, rest, sigma_plus, plus),
        _side(X, rest, sigma_minus, minus),
        c,
        {
            "P": _embed(P, Q),
            "R": _embed((stiffness * kappa)[:, None] * nrm, Q),
            "E": -0.5 * stiffness * kappa**2 * c,
        },
    )
    doc["jump"]["agent"] = "minus"
    return doc


def _random_angle(rng: np.random.Generator, phi: np.ndarray) -> Angle:
    n = len(phi)
    return Angle(phi, *rng.uniform(-2.0, 2.0, (4, n)))


def _supplies(
    plus: Angle,
    minus: Angle,
    X_t_plus: np.ndarray,
    X_t_minus: np.ndarray,
    sigma_plus: np.ndarray,
    sigma_minus: np.ndarray,
    c: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P, R, E of eqs. ``momentumjumpelastica``, ``momentumjumpelasticatorque`` and
    ``energyjumpelastica`` for planar states, worked out in each side's (t, n) frame.

    F = M X_tts - B X_sss + sigma X_s = (sigma + Bφ_s² - Mφ_t²) t + (Mφ_tt - Bφ_ss) n;
    the bracket of the energy condition is
    Bφ_sφ_t + F_t (t·X_t) + F_n (n·X_t) + ½ c (mu |X_t|² + Mφ_t² + Bφ_s²).
    """
    M, B = M_ROT, B_BEND

    def one(a: Angle, X_t: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        F_t = sigma + B * a.phi_s**2 - M * a.phi_t**2
        F_n = M * a.phi_tt - B * a.phi_ss
        momentum = F_t[:, None] * a.t + F_n[:, None] * a.n + (MU * c)[:, None] * X_t
        torque = (B * a.phi_s + M * c * a.phi_t)[:, None] * a.n
        power = (
            B * a.phi_s * a.phi_t
            + F_t * dot(a.t, X_t)
            + F_n * dot(a.n, X_t)
            + 0.5 * c * (MU * dot(X_t, X_t) + M * a.phi_t**2 + B * a.phi_s**2)
        )
        return momentum, torque, power

    (Pp, Rp, Wp), (Pm, Rm, Wm) = one(plus, X_t_plus, sigma_plus), one(minus, X_t_minus, sigma_minus)
    P = Pp - Pm
    return P, Rp - Rm, (Wp - Wm) - 0.5 * dot(P, X_t_plus + X_t_minus)


def _moving(n: int, seed: int, kinked: bool) -> tuple[Any, ...]:
    """Random planar states (angles, velocities, tensions) that satisfy
    compatibility ``X_t+ = X_t- - s0_dot [[X_s]]``; a continuous tangent also
    keeps ``[[X_ts + s0_dot X_ss]] = 0`` (it stays continuous as s0 moves)."""
    rng = np.random.default_rng(seed)
    phi_minus = rng.uniform(0.0, 2 * np.pi, n)
    kink = rng.choice([-1.0, 1.0], n) * rng.uniform(0.3, np.pi - 0.3, n) if kinked else 0.0
    minus = _random_angle(rng, phi_minus)
    plus = _random_angle(rng, phi_minus + kink)
    c = _speeds(rng, n)
    if not kinked:
        plus = plus._replace(phi_t=minus.phi_t - c * (plus.phi_s - minus.phi_s))
    X_t_minus = rng.uniform(-2.0, 2.0, (n, 2))
    X_t_plus = X_t_minus - c[:, None] * (plus.t - minus.t)
    sigma_plus, sigma_minus = rng.uniform(-0.5, 2.0, (2, n))
    return rng, plus, minus, c, X_t_plus, X_t_minus, sigma_plus, sigma_minus


def _moving_doc(
    name: str,
    n: int,
    seed: int,
    *,
    kinked: bool,
    declare: bool = True,
    centripetal: bool = True,
    curvature_square: bool = True,
) -> dict[str, Any]:
    rng, plus, minus, c, X_t_plus, X_t_minus, sigma_plus, sigma_minus = _moving(n, seed, kinked)
    Q = _rotations(rng, n)
    X = rng.uniform(-1, 1, (n, 3))
    supplies = None
    if declare:
        P, R, E = _supplies(plus, minus, X_t_plus, X_t_minus, sigma_plus, sigma_minus, c)
        supplies = {"P": _embed(P, Q), "R": _embed(R, Q), "E": E}

    def side(a: Angle, X_t: np.ndarray, sigma: np.ndarray) -> dict[str, Any]:
        vectors = {k: _embed(v, Q) for k, v in a.derivatives(centripetal, curvature_square).items()}
        return _side(X, _embed(X_t, Q), sigma, vectors)

    return _doc(name, side(plus, X_t_plus, sigma_plus), side(minus, X_t_minus, sigma_minus), c, supplies)


def smooth_contact(n: int = N, seed: int = 13) -> dict[str, Any]:
    """A moving contact with continuous tangent, curvature, spin and tension
    jumping: ``energy_smooth`` applies, and P, R, E are declared."""
    return _moving_doc("moving contact with continuous tangent", n, seed, kinked=False)


def kink(n: int = N, seed: int = 14) -> dict[str, Any]:
    """A moving kink with every term non-zero (tangent, curvature, spin, velocity
    and tension jump), P, R, E declared."""
    return _moving_doc("moving kink", n, seed, kinked=True)


def bad_inextensibility(n: int = N, seed: int = 15) -> dict[str, Any]:
    """A moving kink whose X_tts lacks the centripetal term -φ_t² t, so that
    X_s·X_tts + X_ts·X_ts = φ_t² ≠ 0 on both sides."""
    return _moving_doc(
        "kink without the centripetal part of X_tts (fails)",
        n,
        seed,
        kinked=True,
        declare=False,
        centripetal=False,
    )


def bad_curvature_derivative(n: int = N, seed: int = 16) -> dict[str, Any]:
    """A moving contact with continuous tangent whose X_sss lacks its ``-κ² X_s`` part, so that
    X_s·X_sss + X_ss·X_ss = κ² ≠ 0: P would be off by ``[[B κ² X_s]]``. P, R, E are declared
    from the correct state, so momentum fails too."""
    doc = _moving_doc("contact whose X_sss lacks -κ² X_s (fails)", n, seed, kinked=False)
    wrong = _moving_doc("", n, seed, kinked=False, declare=False, curvature_square=False)
    for side in ("plus", "minus"):
        doc[side]["X_sss"] = wrong[side]["X_sss"]
    return doc


def _samples() -> tuple[Sample, ...]:
    return (
        Sample(
            "elastica-rolling",
            "contact rolling along a substrate, c = s0_dot: E = -½(B - Mc²)κ² c, R = (B - Mc²)κ n, "
            "|G| = ½Bκ² at M = 0 (the adhesion anchor)",
            rolling,
        ),
        Sample(
            "elastica-bad-static-contact",
            "a contact moving while both sides rest, X_ts = 0: fails tangent_rate_compatibility",
            static_contact,
            expect=1,
        ),
        Sample(
            "elastica-bad-curvature-derivative",
            "X_sss without its -κ² X_s part: fails inextensibility_derivatives (and momentum)",
            bad_curvature_derivative,
            expect=1,
        ),
        Sample(
            "elastica-smooth-contact",
            "moving contact with continuous tangent: energy_smooth applies and agrees",
            smooth_contact,
        ),
        Sample(
            "elastica-kink",
            "moving kink with every term non-zero: P, R, E declared",
            kink,
            format="npz",
        ),
        Sample(
            "elastica-bad-inextensibility",
            "X_tts without its centripetal term: fails inextensibility_derivatives",
            bad_inextensibility,
            expect=1,
        ),
    )


__all__ = [
    "B_BEND",
    "MU",
    "M_ROT",
    "Angle",
    "N",
    "bad_curvature_derivative",
    "bad_inextensibility",
    "kink",
    "rolling",
    "smooth_contact",
    "static_contact",
]
