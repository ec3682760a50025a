"""Exact string solutions: the paper's steady and semi-quiescent configurations
(section "Examples of sheet motions near a line discontinuity", applied to a
string), Cayley's chain drawn from a heap, a chain falling onto a table.

Each builder returns N samples of kinks with varied geometry and speeds
(seeded), with the supplies that the solution implies declared analytically.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._geometry import kinked_tangents, random_units
from ._sample import Sample

N = 16
MU = 0.08


def _doc(
    name: str,
    plus: dict[str, Any],
    minus: dict[str, Any],
    s0_dot: Any,
    supplies: dict[str, Any] | None,
    *,
    mu: Any = MU,
    t: np.ndarray | None = None,
) -> dict[str, Any]:
    n = len(s0_dot)
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "name": name,
        "params": {"mu": mu},
        "jump": {"s0_dot": s0_dot, "t": np.linspace(0.0, 1.0, n) if t is None else t},
        "plus": plus,
        "minus": minus,
        "supplies": supplies,
    }


def _side(X: np.ndarray, X_s: np.ndarray, X_t: np.ndarray, sigma: np.ndarray | float) -> dict[str, Any]:
    return {"X": X, "X_s": X_s, "X_t": X_t, "sigma": sigma}


def lariat(n: int = N, seed: int = 1, extra_tension: float = 0.0) -> dict[str, Any]:
    """Routh's lariat through a kink: X_t± = T X_s±, s0_dot = -T, sigma = mu T².

    With ``extra_tension`` Δσ added on the plus side the kink needs a supply
    P = Δσ X_s+ and E = ½ Δσ T (1 - X_s+·X_s-).
    """
    rng = np.random.default_rng(seed)
    X_s_minus, X_s_plus = kinked_tangents(rng, n)
    T = rng.uniform(0.5, 3.0, n)
    X = rng.uniform(-1, 1, (n, 3))
    sigma = MU * T**2
    P = extra_tension * X_s_plus
    E = 0.5 * extra_tension * T * (1.0 - np.einsum("ij,ij->i", X_s_plus, X_s_minus))
    return _doc(
        "lariat with extra tension" if extra_tension else "lariat",
        _side(X, X_s_plus, T[:, None] * X_s_plus, sigma + extra_tension),
        _side(X, X_s_minus, T[:, None] * X_s_minus, sigma),
        -T,
        {"P": P, "E": E},
    )


def fold(n: int = N, seed: int = 2) -> dict[str, Any]:
    """The semi-quiescent fold (falling folded chain): plus side at rest,
    X_t- = -U [[X_s]], s0_dot = -U, sigma = mu U².
    """
    rng = np.random.default_rng(seed)
    X_s_minus, X_s_plus = kinked_tangents(rng, n)
    U = rng.uniform(0.5, 3.0, n)
    X = rng.uniform(-1, 1, (n, 3))
    sigma = MU * U**2
    return _doc(
        "semi-quiescent fold",
        _side(X, X_s_plus, np.zeros((n, 3)), sigma),
        _side(X, X_s_minus, -U[:, None] * (X_s_plus - X_s_minus), sigma),
        -U,
        {"P": np.zeros(3), "E": 0.0},
    )


def cayley(n: int = N, seed: int = 3) -> dict[str, Any]:
    """Cayley's chain drawn from a heap at rest (minus side) at speed v with
    tension mu v² at the pick-up: P = 0, E = D = ½ mu v³.
    """
    rng = np.random.default_rng(seed)
    X_s = random_units(rng, n)
    v = rng.uniform(0.5, 3.0, n)
    return _doc(
        "Cayley's chain from a heap",
        _side(rng.uniform(-1, 1, (n, 3)), X_s, v[:, None] * X_s, MU * v**2),
        {"reservoir": True},
        -v,
        {"P": np.zeros(3), "E": 0.5 * MU * v**3},
    )


def table(n: int = N, seed: int = 4) -> dict[str, Any]:
    """A chain falling at speed v onto a table (a reservoir, minus side) with
    zero tension: P = -mu v² X_s+ (the table pushes with F_ext = +mu v² up the
    chain), E = 0, D = ½ mu v³.
    """
    rng = np.random.default_rng(seed)
    v = rng.uniform(0.5, 3.0, n)
    X_s = np.tile([0.0, 0.0, 1.0], (n, 1))
    return _doc(
        "chain falling onto a table",
        _side(np.zeros((n, 3)), X_s, -v[:, None] * X_s, np.zeros(n)),
        {"reservoir": True},
        v,
        {"P": -MU * v[:, None] ** 2 * X_s, "E": 0.0},
    )


def peel(n: int = N, seed: int = 7, substrate: float = 0.0) -> dict[str, Any]:
    """A string peeled steadily from a substrate at peel angle θ, front speed c (docs/reference/spec.md §3).

    The bonded side (minus) lies straight along a, at rest on the substrate, with no tension;
    the peeled arm (plus) leaves along b (cos θ = a·b) with tension sigma. The front eats into
    the bond (s0_dot = -c), and compatibility gives the arm's velocity X_t+ = -c (a - b). Then
    P = (sigma - mu c²) b + mu c² a, W = c (1 - cos θ)(sigma - mu c²) and, with the substrate as
    the agent (``jump.agent = "minus"``), A = W and G = A / c = (sigma - mu c²)(1 - cos θ): the
    energy release rate of Kendall's peel with inertia; E = ½ sigma c (1 - cos θ), D = sigma c.

    With ``substrate`` the substrate moves at that speed in a random direction U (every sample
    boosted by U, positions X = X0 + U t): every supply but W is the same.
    """
    rng = np.random.default_rng(seed)
    a, b = kinked_tangents(rng, n)
    c = rng.uniform(0.3, 2.0, n)
    sigma = MU * c**2 + rng.uniform(0.05, 1.0, n)
    U = substrate * random_units(rng, 1)
    t = np.linspace(0.0, 1.0, n)
    X = rng.uniform(-1, 1, (n, 3)) + t[:, None] * U
    cos = np.einsum("ij,ij->i", a, b)
    doc = _doc(
        "peel on a moving substrate" if substrate else "peel from a substrate at rest",
        _side(X, b, U - c[:, None] * (a - b), sigma),
        _side(X, a, np.broadcast_to(U, (n, 3)), np.zeros(n)),
        -c,
        {"P": (sigma - MU * c**2)[:, None] * b + (MU * c**2)[:, None] * a, "E": 0.5 * sigma * c * (1 - cos)},
        t=t,
    )
    doc["jump"]["agent"] = "minus"
    return doc


def knot(n: int = N, seed: int = 8) -> dict[str, Any]:
    """A knot joining ropes of mu = 0.05 and 0.2, carried with the material (s0_dot = 0): mass
    is conserved although [[mu]] ≠ 0, and the knot needs P = [[sigma X_s]]; E = 0."""
    rng = np.random.default_rng(seed)
    a, b = kinked_tangents(rng, n)
    V = rng.uniform(-2.0, 2.0, (n, 3))
    X = rng.uniform(-1, 1, (n, 3))
    sigma_plus, sigma_minus = rng.uniform(0.1, 2.0, (2, n))
    doc = _doc(
        "knot joining two ropes",
        {**_side(X, b, V, sigma_plus), "mu": 0.2},
        {**_side(X, a, V, sigma_minus), "mu": 0.05},
        np.zeros(n),
        {"P": sigma_plus[:, None] * b - sigma_minus[:, None] * a, "E": 0.0},
    )
    doc["params"] = {}
    return doc


def landing_under_tension(n: int = N, seed: int = 9) -> dict[str, Any]:
    """A chain landing at speed v on a table (a reservoir at rest) under a tension sigma above
    ½ mu v² at the landing point, declared passive: the table would absorb
    A = W = v (½ mu v² - sigma) < 0, i.e. the landing creates energy, which a passive
    discontinuity cannot: fails ``dissipation``."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(0.5, 3.0, n)
    X_s = random_units(rng, n)
    doc = _doc(
        "passive landing under too much tension (fails)",
        _side(np.zeros((n, 3)), X_s, -v[:, None] * X_s, MU * v**2 * rng.uniform(0.6, 1.5, n)),
        {"reservoir": True},
        v,
        None,
    )
    del doc["supplies"]
    doc["jump"]["passive"] = True
    return doc


def bad_mass_flux(n: int = N, seed: int = 10) -> dict[str, Any]:
    """The semi-quiescent fold with denser material on the minus side: the kink moves through
    the material, so mass is created at the rate [[mu]] s0_dot; fails mass, and Galilean
    invariance with ΔP = [[mu]] s0_dot C."""
    doc = fold(n, seed)
    doc["name"] = "moving kink between ropes of different mu (fails)"
    doc["plus"]["mu"] = MU
    doc["minus"]["mu"] = 1.5 * MU
    del doc["supplies"]
    return doc


def bad_compatibility(n: int = N, seed: int = 5) -> dict[str, Any]:
    """A lariat whose kink moves at the wrong speed: it breaks velocity
    compatibility and needs a force supply, against the declared P = 0."""
    doc = lariat(n, seed)
    doc["name"] = "lariat with a wrong kink speed (fails)"
    doc["jump"]["s0_dot"] = 1.1 * doc["jump"]["s0_dot"]
    return doc


def _normal_to(rng: np.random.Generator, X_s: np.ndarray) -> np.ndarray:
    """A random unit vector normal to each row of ``X_s``."""
    v = random_units(rng, X_s.shape[0])
    v = v - np.einsum("ij,ij->i", v, X_s)[:, None] * X_s
    return v / np.linalg.norm(v, axis=1)[:, None]


def accelerating_lariat(n: int = N, seed: int = 19) -> dict[str, Any]:
    """A lariat whose flow speeds up: both sides X = Γ±(s - s0(t)) with s0_dot = -T,
    s0_ddot = -a, so X_t = T X_s, X_ss = Γ'' = κ n, X_ts = -s0_dot Γ'' = T κ n and
    X_tt = s0_dot² Γ'' - s0_ddot Γ' = T² κ n + a X_s on each side; sigma = mu T² at the kink
    (P = 0, E = 0). Each side's spatial acceleration of the corner,
    X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s, is zero: acceleration_compatibility."""
    rng = np.random.default_rng(seed)
    X_s_minus, X_s_plus = kinked_tangents(rng, n)
    T, a = rng.uniform(0.5, 3.0, n), rng.uniform(-2.0, 2.0, n)
    X = rng.uniform(-1, 1, (n, 3))

    def side(X_s: np.ndarray) -> dict[str, Any]:
        kappa_n = rng.uniform(0.2, 2.0, n)[:, None] * _normal_to(rng, X_s)
        return {
            **_side(X, X_s, T[:, None] * X_s, MU * T**2),
            "X_ss": kappa_n,
            "X_ts": T[:, None] * kappa_n,
            "X_tt": (T**2)[:, None] * kappa_n + a[:, None] * X_s,
        }

    doc = _doc("lariat speeding up", side(X_s_plus), side(X_s_minus), -T, {"P": np.zeros(3), "E": 0.0})
    doc["jump"]["s0_ddot"] = -a
    return doc


def whip_tip(n: int = N, L: float = 2.0, omega: float = 3.0, mu: float = 0.7) -> dict[str, Any]:
    """The free tip of a whirled whip: a straight string rotating about s = 0 at rate ω and
    drifting at V, X = s e_r(ωt) + V t. Its bulk equation, -μω² s e_r = ∂s(sigma e_r), gives
    sigma = ½μω²(L² - s²): zero at the tip s = L, where X_t = Lω e_θ + V. The plus side is void
    (no material beyond the end): boundarymomentum and boundaryenergy hold, P = 0, W = 0."""
    t = np.linspace(0.0, 2.0, n)
    e_r = np.stack([np.cos(omega * t), np.sin(omega * t), 0 * t], axis=1)
    e_th = np.stack([-np.sin(omega * t), np.cos(omega * t), 0 * t], axis=1)
    V = np.array([0.5, -1.0, 0.25])
    doc = _doc(
        "free tip of a whirled whip",
        {"void": True},
        _side(L * e_r + t[:, None] * V, e_r, L * omega * e_th + V, 0.5 * mu * omega**2 * (L**2 - L**2)),
        np.zeros(n),
        None,
        mu=mu,
        t=t,
    )
    del doc["supplies"]
    return doc


def bad_free_end(n: int = N, L: float = 2.0, omega: float = 3.0, mu: float = 0.7) -> dict[str, Any]:
    """The whirled whip cut at s = L/2 and declared a free end: the tension there,
    ½μω²(L² - L²/4), fails boundarymomentum (it is the force of the outer half)."""
    doc = whip_tip(n, L, omega, mu)
    doc["name"] = "a 'free' end under tension (fails)"
    minus = doc["minus"]
    e_r = minus["X_s"]
    t = doc["jump"]["t"]
    V = np.array([0.5, -1.0, 0.25])
    minus["X"] = 0.5 * L * e_r + t[:, None] * V
    minus["X_t"] = 0.5 * (minus["X_t"] - V) + V
    minus["sigma"] = np.full(n, 0.5 * mu * omega**2 * (L**2 - 0.25 * L**2))
    return doc


def _samples() -> tuple[Sample, ...]:
    """The string's built-in samples: the exact solutions, then those that must fail."""
    return (*_holding(), *_failing())


def _holding() -> tuple[Sample, ...]:
    """The exact solutions of the string: every check passes (``expect`` 0)."""
    return (
        Sample("string-lariat", "Routh's lariat through a steady kink: P = 0, E = 0", lariat),
        Sample(
            "string-fold",
            "semi-quiescent fold, a falling folded chain: P = 0, E = 0",
            fold,
            format="npz",
        ),
        Sample("string-cayley", "Cayley's chain drawn from a heap: P = 0, E = ½μv³", cayley),
        Sample("string-table", "chain falling onto a table: F_ext = μv², E = 0, D = ½μv³", table),
        Sample(
            "string-lariat-tension",
            "lariat with extra tension: non-zero P and E, declared",
            lambda: lariat(seed=6, extra_tension=0.05),
            format="npz",
        ),
        Sample(
            "string-peel",
            "peel from a substrate at rest (agent: the substrate): G = (σ - μc²)(1 - cos θ)",
            peel,
        ),
        Sample(
            "string-peel-moving-substrate",
            "the same peel on a substrate moving at 10⁴: every supply but W unchanged",
            lambda: peel(seed=7, substrate=1e4),
            format="npz",
        ),
        Sample(
            "string-knot", "a knot joining ropes of μ = 0.05 and 0.2 (s0_dot = 0): mass is conserved", knot
        ),
        Sample(
            "string-lariat-accelerating",
            "a lariat speeding up, with second derivatives: acceleration_compatibility applies",
            accelerating_lariat,
        ),
        Sample(
            "string-whip-tip",
            "the free tip of a whirled whip (a void side): boundarymomentum, boundaryenergy hold",
            whip_tip,
        ),
    )


def _failing() -> tuple[Sample, ...]:
    """Strings that break one law each: the check must fail (``expect=1``)."""
    return (
        Sample(
            "string-bad-free-end",
            "a 'free' end under tension: fails boundarymomentum and boundaryenergy",
            bad_free_end,
            expect=1,
        ),
        Sample(
            "string-bad-landing-passive",
            "a passive landing under tension above ½μv²: creates energy, fails dissipation",
            landing_under_tension,
            expect=1,
        ),
        Sample(
            "string-bad-mass-flux",
            "a kink moving between ropes of different μ: fails mass and Galilean invariance",
            bad_mass_flux,
            expect=1,
        ),
        Sample(
            "string-bad-compatibility",
            "a kink at the wrong speed: fails velocity_compatibility and momentum",
            bad_compatibility,
            expect=1,
        ),
    )


__all__ = [
    "MU",
    "N",
    "accelerating_lariat",
    "bad_compatibility",
    "bad_free_end",
    "bad_mass_flux",
    "cayley",
    "fold",
    "knot",
    "landing_under_tension",
    "lariat",
    "peel",
    "table",
    "whip_tip",
]
