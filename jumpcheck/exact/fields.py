"""Manufactured field documents: exact continuous motions with a moving discontinuity.

Each :class:`Motion` gives, in closed form, every field of each side as a
function of ``ell = s - s0(t)`` and ``t``, so that a field document can be
sampled on any grid of nodes and frames and the exact one-sided limits
(``ell = 0``) are known at every frame. The motions:

- **lariat**: Routh's lariat through a kink (seed paper, "Steady
  configuration"): material flows along a fixed curved shape, a helix joined to
  a circle at a corner, ``X(s, t) = Γ(s - s0(t))``, ``s0_dot = -T``,
  ``sigma = mu T²``. An exact solution of the bulk equations as well. P = 0, E = 0.
- **fold**: the semi-quiescent fold ("Semi-quiescent configuration") on a
  helix: the plus side is a helix at rest; the minus side is its mirror image
  (axial component of the tangent reversed), translating rigidly at
  ``X_t- = s0_dot [[X_s]]``; the fold accelerates, ``sigma = mu s0_dot²`` at the
  fold (and varies smoothly away from it). P = 0, E = 0 in every frame.
- **cayley**: Cayley's chain drawn up from a heap at rest (the minus side, a
  reservoir) along a rising helix at speed v, tension ``mu v²`` at the pick-up.
  P = 0, E = ½ mu v³.
- **extensible lariat** (the built-in model ``extensible-string``): the
  lariat in an elastic string stretched uniformly by ``lambda``,
  ``X(s, t) = Γ(lambda (s - s0(t)))``, the material flowing at ``v = -s0_dot``
  (per reference length) whose momentum flux is the tension:
  ``sigma = EA (lambda - 1) = mu lambda v²``. It solves the model's bulk
  equation ``mu X_tt - ∂s(sigma X_s / lambda) = 0``; read as the inextensible
  string (same fields, ``sigma`` recorded) it leaves ``mu X_tt - ∂s(sigma X_s)
  = (1 - lambda) mu v² X_ss``. P = 0, E = 0.
- **peel** (elastica): a tape peeled from a straight bond (the minus side, at
  rest) along a helix that leaves it tangentially, the contact moving at an
  oscillating speed: ``X_s`` is continuous and ``X_ss`` jumps by ``κ N``. The
  supplies P, R, E follow from the limits; only they enter the comparison.

And, not a :class:`Motion` (no discontinuity moves through the material), the
**whirled whip** (:func:`whip_tip_fields`): a straight string rotating rigidly
with its plus side void, the free tip the grid's last node.

Fields away from the discontinuity (the tension's variation along s) need not
solve the bulk equations: only the one-sided limits enter the jump conditions.
The check ``bulk_momentum`` (:mod:`jumpcheck.record_checks`) would see it (a helix at
rest under tension is not in equilibrium: the fold, Cayley and peel fields
leave an imbalance of 8-38 % of the jump's forces over their windows), so the
documents of a motion that does not solve its bulk equations (``solves_bulk``
false: all but the lariat) say so, with ``bulk_momentum``'s tolerance set to
1 in their ``tolerance`` block: an imbalance as large as its own terms.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._sample import Sample

MU = 0.08


@dataclass(frozen=True)
class Helix:
    """A helix by arc length through the origin: curvature ``kappa``, torsion ``tau``,
    Frenet frame ``(T, N, B)`` at ``ell = 0`` given by the rows of ``frame``
    (``tau = 0``: a circle)."""

    kappa: float
    tau: float
    frame: np.ndarray

    def d(self, ell: np.ndarray, k: int) -> np.ndarray:
        """The k-th derivative in ell, shape ``ell.shape + (3,)``."""
        w = np.hypot(self.kappa, self.tau)
        a, b = self.kappa / w**2, self.tau / w**2
        phase = w * ell + k * np.pi / 2
        x = a * w**k * np.cos(phase) - (a if k == 0 else 0.0)
        y = a * w**k * np.sin(phase)
        z = {0: b * w * ell, 1: b * w + 0 * ell}.get(k, 0 * ell)
        # Frenet frame of the standard helix (a cos, a sin, b w ell) at ell = 0
        standard = np.array([[0.0, a * w, b * w], [-1.0, 0.0, 0.0], [0.0, -b * w, a * w]])
        return np.stack([x, y, z], axis=-1) @ standard.T @ self.frame

    @property
    def axis(self) -> np.ndarray:
        """Unit vector along the helix axis (the direction of the Darboux vector)."""
        T, _, B = self.frame
        return (self.tau * T + self.kappa * B) / np.hypot(self.kappa, self.tau)


def frame(tangent: Any, normal_hint: Any) -> np.ndarray:
    """A proper orthonormal frame (T, N, B): T along ``tangent``, N towards ``normal_hint``."""
    T = np.asarray(tangent, dtype=float)
    T = T / np.linalg.norm(T)
    N = np.asarray(normal_hint, dtype=float)
    N = N - (N @ T) * T
    N = N / np.linalg.norm(N)
    return np.stack([T, N, np.cross(T, N)])


def _quadratic(
    t: np.ndarray, s_mid: float, rate: float, accel: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s0, s0_dot, s0_ddot) of ``s0 = s_mid + rate t + ½ accel t²``."""
    return s_mid + rate * t + 0.5 * accel * t**2, rate + accel * t, accel + 0 * t


class Motion(ABC):
    """An exact motion: ``s0(t)`` and each side's fields at (ell, t) (same shapes)."""

    name: str
    body = "string"
    #: the model of a document with body "model"
    model: str | None = None
    #: s runs over [0, length]; s0(0) = length / 2
    length = 3.0
    reservoir: str | None = None
    #: whether the fields solve the body's bulk equations away from the discontinuity
    solves_bulk = False

    @property
    def params(self) -> dict[str, float]:
        return {"mu": MU}

    @abstractmethod
    def s0(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s0, s0_dot, s0_ddot) at times t."""

    @abstractmethod
    def side(self, label: str, ell: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        """Every field of side ``label`` (X, X_s, X_t, sigma, ...) at ``ell = s - s0(t)``."""

    def supplies(self, t: np.ndarray) -> dict[str, Any]:
        """The supplies the motion implies at times t (declared in its field documents)."""
        return {"P": np.zeros(3), "E": 0.0}

    def limits(self, t: np.ndarray) -> dict[str, Any]:
        """The exact jump-state tree at times ``t``."""
        s0, s0_dot, _ = self.s0(t)
        tree: dict[str, Any] = {
            "jumpcheck": 1,
            "kind": "jump",
            "body": self.body,
            **({"model": self.model} if self.model else {}),
            "name": f"{self.name} (exact limits)",
            "params": self.params,
            "jump": {"s0_dot": s0_dot, "t": t, "s0": s0},
            "supplies": self.supplies(t),
        }
        for label in ("plus", "minus"):
            if label == self.reservoir:
                tree[label] = {"reservoir": True}
            else:
                fields = self.side(label, np.zeros_like(t), t)
                tree[label] = {k: v for k, v in fields.items() if k != "X_tt"}
        return tree


class Lariat(Motion):
    """Routh's lariat: a helix and a circle joined at a corner, material flowing at speed T."""

    name = "lariat on a helix and a circle"
    solves_bulk = True

    def __init__(self, T: float = 1.5) -> None:
        self.T = T
        self.curves = {
            "plus": Helix(0.6, 0.25, frame([1.0, 0.2, 0.1], [0.0, 1.0, 0.3])),
            "minus": Helix(0.5, 0.0, frame([0.3, 1.0, -0.2], [1.0, 0.0, 0.5])),
        }

    def s0(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _quadratic(t, 0.5 * self.length, -self.T, 0.0)

    def side(self, label: str, ell: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        curve = self.curves[label]
        _, s0_dot, _ = self.s0(t)
        X_s = curve.d(ell, 1)
        return {
            "X": np.array([0.2, -0.1, 0.3]) + curve.d(ell, 0),
            "X_s": X_s,
            "X_t": -s0_dot[..., None] * X_s,
            "sigma": MU * s0_dot**2,
        }


class ExtensibleLariat(Lariat):
    """Routh's lariat in an elastic string stretched by ``stretch``, flowing at ``v`` per reference
    length: ``EA = mu stretch v² / (stretch - 1)`` makes the momentum flux the tension."""

    name = "lariat in a stretched elastic string"
    body = "model"
    model = "extensible-string"

    def __init__(self, v: float = 1.5, stretch: float = 1.1) -> None:
        super().__init__(v)
        self.stretch = stretch
        self.EA = MU * stretch * v**2 / (stretch - 1.0)

    @property
    def params(self) -> dict[str, float]:
        return {"mu": MU, "EA": self.EA}

    def side(self, label: str, ell: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        curve = self.curves[label]
        _, s0_dot, _ = self.s0(t)
        lam = self.stretch
        X_s = lam * curve.d(lam * ell, 1)
        return {
            "X": np.array([0.2, -0.1, 0.3]) + curve.d(lam * ell, 0),
            "X_s": X_s,
            "X_t": -s0_dot[..., None] * X_s,
            "sigma": self.EA * (lam - 1.0) + 0.0 * ell,
        }


class Fold(Motion):
    """The semi-quiescent fold on a helix: plus side at rest, minus side its mirror image
    translating at ``s0_dot D``, ``D = [[X_s]]`` along the axis; the fold's speed
    oscillates, ``s0_dot = -U (1 + wobble sin(omega t))``."""

    name = "semi-quiescent fold on a helix"

    def __init__(
        self, U: float = 1.2, wobble: float = 0.25, omega: float = 4.0, extra_tension: float = 0.0
    ) -> None:
        self.U, self.wobble, self.omega = U, wobble, omega
        #: added to the minus side's tension: the fold then needs a supply P = -Δσ X_s-
        self.extra_tension = extra_tension
        self.helix = Helix(0.5, 0.45, frame([0.6, 0.8, 0.0], [0.0, 0.0, 1.0]))
        axis = self.helix.axis
        self.D = 2.0 * (self.helix.d(np.zeros(()), 1) @ axis) * axis

    def s0(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        U, a, w = self.U, self.wobble, self.omega
        s0 = 0.5 * self.length - U * t + U * a * (np.cos(w * t) - 1.0) / w
        return s0, -U * (1.0 + a * np.sin(w * t)), -U * a * w * np.cos(w * t)

    def side(self, label: str, ell: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        s0, s0_dot, _ = self.s0(t)
        s = s0 + ell - 0.5 * self.length
        X, X_s = self.helix.d(s, 0) + np.array([0.4, 0.3, -0.2]), self.helix.d(s, 1)
        slope = 0.3 if label == "plus" else -0.5
        sigma = MU * s0_dot**2 * (1.0 + slope * ell + 0.2 * ell**2)
        if label == "plus":
            return {"X": X, "X_s": X_s, "X_t": 0 * X, "sigma": sigma}
        return {
            "X": X - ell[..., None] * self.D,
            "X_s": X_s - self.D,
            "X_t": s0_dot[..., None] * self.D + 0 * X,
            "sigma": sigma + self.extra_tension,
        }


class Cayley(Motion):
    """Cayley's chain: drawn at speed v from a heap at the origin (the minus side)
    up a rising helix; tension mu v² at the pick-up, growing along the chain."""

    name = "Cayley's chain drawn from a heap"
    reservoir = "minus"

    def __init__(self, v: float = 1.4) -> None:
        self.v = v
        self.curve = Helix(0.5, 0.3, frame([0.2, 0.1, 1.0], [1.0, 0.0, 0.0]))

    def s0(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _quadratic(t, 0.5 * self.length, -self.v, 0.0)

    def supplies(self, t: np.ndarray) -> dict[str, Any]:
        return {"P": np.zeros(3), "E": 0.5 * MU * self.v**3}

    def side(self, label: str, ell: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        _, s0_dot, _ = self.s0(t)
        if label == "minus":
            # the heap: material at rest at the pick-up point, no tension
            zero = np.zeros((*np.shape(ell), 3))
            return {"X": zero, "X_s": zero, "X_t": zero, "sigma": 0 * ell}
        X_s = self.curve.d(ell, 1)
        return {
            "X": self.curve.d(ell, 0),
            "X_s": X_s,
            "X_t": -s0_dot[..., None] * X_s,
            "sigma": MU * s0_dot**2 * (1.0 + 0.6 * ell),
        }


class Peel(Motion):
    """An elastica peeled from a straight bond: ``X = Γ(s - s0(t)) + e (s0(t) - s0(0))``
    with Γ the bond line ``e ell`` for ell < 0 and a helix tangent to it for ell > 0."""

    name = "elastica peeled from a straight bond"
    body = "elastica"

    def __init__(self, v: float = -0.9, wobble: float = 0.3, omega: float = 3.0) -> None:
        self.v, self.wobble, self.omega = v, wobble, omega
        self.e = np.array([0.8, 0.6, 0.0])
        self.curve = Helix(0.8, 0.3, frame(self.e, [0.0, 0.0, 1.0]))
        self.origin = np.array([0.1, -0.2, 0.3])

    @property
    def params(self) -> dict[str, float]:
        from .elastica import B_BEND, M_ROT

        return {"mu": MU, "M": M_ROT, "B": B_BEND}

    def s0(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v, a, w = self.v, self.wobble, self.omega
        s0 = 0.5 * self.length + v * t + v * a * (1.0 - np.cos(w * t)) / w
        return s0, v * (1.0 + a * np.sin(w * t)), v * a * w * np.cos(w * t)

    def supplies(self, t: np.ndarray) -> dict[str, Any]:
        """Worked out in the helix's Frenet frame (T = e, N, B) at the contact, where X_t± = 0:
        P = (Bκ² - M s0_dot² κ² + [[sigma]]) T - M s0_ddot κ N + (M s0_dot² - B) κτ B,
        R = (B - M s0_dot²) κ N, E = -½ s0_dot κ² (B - M s0_dot²)."""
        p = self.params
        B, M = p["B"], p["M"]
        kappa, tau = self.curve.kappa, self.curve.tau
        T, N, Bn = self.curve.frame
        _, rate, accel = self.s0(t)
        jump_sigma = 0.4 - 0.6
        P = (
            (B * kappa**2 - M * rate**2 * kappa**2 + jump_sigma)[:, None] * T
            - (M * accel * kappa)[:, None] * N
            + ((M * rate**2 - B) * kappa * tau)[:, None] * Bn
        )
        R = ((B - M * rate**2) * kappa)[:, None] * N
        E = -0.5 * rate * kappa**2 * (B - M * rate**2)
        return {"P": P, "R": R, "E": E}

    def side(self, label: str, ell: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        s0, s0_dot, s0_ddot = self.s0(t)
        drift = self.origin + (s0 - 0.5 * self.length)[..., None] * self.e
        rate, accel = s0_dot[..., None], s0_ddot[..., None]
        if label == "minus":
            zero = 0 * ell[..., None] * self.e
            X_s = self.e + zero
            return {
                "X": drift + ell[..., None] * self.e,
                "X_s": X_s,
                "X_ss": zero,
                "X_sss": zero,
                "X_t": rate * (self.e - X_s),
                "X_ts": zero,
                "X_tts": zero,
                "sigma": 0.6 + 0.1 * ell + 0 * t,
            }
        d = [self.curve.d(ell, k) for k in range(4)]
        return {
            "X": drift + d[0],
            "X_s": d[1],
            "X_ss": d[2],
            "X_sss": d[3],
            "X_t": rate * (self.e - d[1]),
            "X_ts": -rate * d[2],
            "X_tts": -accel * d[2] + rate**2 * d[3],
            "sigma": 0.4 + 0.2 * ell - 0.1 * ell**2 + 0 * t,
        }


MOTIONS: dict[str, type[Motion]] = {
    "lariat": Lariat,
    "fold": Fold,
    "cayley": Cayley,
    "peel": Peel,
    "extensible-lariat": ExtensibleLariat,
}


def sample(
    motion: Motion,
    n: int,
    frames: int = 41,
    *,
    nodes_per_frame: float = 0.5,
    X_t: bool = True,
    track: bool = True,
    sigma_at_links: bool = False,
    noise: float = 0.0,
    seed: int = 0,
    rtol: float | None = None,
    atol: float | None = None,
) -> dict[str, Any]:
    """A field document of ``motion`` on ``n`` nodes and ``frames`` frames centred on t = 0.

    The frame interval follows the node spacing (the discontinuity moves
    ``nodes_per_frame`` nodes per frame), so refining the grid refines both.
    ``noise`` adds seeded Gaussian noise of that standard deviation to X (and
    X_t, relative to the speed scale, and sigma, relative to the tension scale).
    ``rtol`` and ``atol`` set the document's tolerances; a motion that does not solve its bulk
    equations sets ``bulk_momentum``'s to 1 (see the module docstring).
    """
    s = np.linspace(0.0, motion.length, n)
    h = s[1] - s[0]
    _, rate, _ = motion.s0(np.zeros(1))
    dt = nodes_per_frame * h / abs(rate[0])
    t = (np.arange(frames) - (frames - 1) / 2) * dt
    S, T = np.meshgrid(s, t)
    values = _grid(motion, S, T)
    coords = s
    if sigma_at_links:
        coords = 0.5 * (s[1:] + s[:-1])
        S2, T2 = np.meshgrid(coords, t)
        values["sigma"] = _grid(motion, S2, T2)["sigma"]
    rng = np.random.default_rng(seed)
    if noise:
        speed = abs(rate[0])
        tension = MU * rate[0] ** 2
        values["X"] = values["X"] + noise * rng.standard_normal(values["X"].shape)
        values["X_t"] = values["X_t"] + noise * speed * rng.standard_normal(values["X_t"].shape)
        shape = values["sigma"].shape
        values["sigma"] = values["sigma"] + noise * tension * rng.standard_normal(shape)
    tree: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "fields",
        "body": motion.body,
        **({"model": motion.model} if motion.model else {}),
        "name": f"{motion.name}, n = {n}" + (f", noise {noise:g}" if noise else ""),
        "params": motion.params,
        "fields": {"s": s, "t": t, "X": values["X"], "sigma": values["sigma"]},
        "supplies": motion.supplies(t),
    }
    if X_t:
        tree["fields"]["X_t"] = values["X_t"]
    if sigma_at_links:
        tree["fields"]["s_sigma"] = coords
    if track:
        tree["track"] = {"s0": motion.s0(t)[0]}
    if motion.reservoir:
        tree[motion.reservoir] = {"reservoir": True}
    tolerance: dict[str, Any] = {k: v for k, v in (("rtol", rtol), ("atol", atol)) if v is not None}
    if not motion.solves_bulk:
        tolerance["checks"] = {"bulk_momentum": {"rtol": 1.0}}
    if tolerance:
        tree["tolerance"] = tolerance
    return tree


def _grid(motion: Motion, S: np.ndarray, T: np.ndarray) -> dict[str, np.ndarray]:
    """Every field at the points (S, T), each side's formula on its own side of s0."""
    ell = S - motion.s0(T)[0]
    plus = motion.side("plus", ell, T)
    minus = motion.side("minus", ell, T)
    on_plus = ell > 0
    return {
        k: np.where(on_plus[..., None] if plus[k].ndim > ell.ndim else on_plus, plus[k], minus[k])
        for k in plus
    }


#: tolerances of the shipped samples: extracted limits at n = 100 are good to about 1 %,
#: and limits that vanish exactly (a straight side's curvature) come out at rounding level
SAMPLE_RTOL = 0.05
SAMPLE_ATOL = 1e-9


def whip_tip_fields(
    n: int = 30, frames: int = 41, L: float = 2.0, omega: float = 3.0, mu: float = 0.7
) -> dict[str, Any]:
    """Fields of a whirled whip whose tip is free (a void plus side, docs/reference/spec.md §2.1): the
    straight string of :func:`jumpcheck.exact.string.whip_tip`, X = s e_r(ωt) + V t on
    ``n`` nodes of [0, L] and ``frames`` frames of t in [0, 1], sigma = ½μω²(L² - s²), without
    velocities (fitted in time) and without a track: the end is the grid's last node. At the
    tip sigma = 0 and s0_dot = 0: boundarymomentum and boundaryenergy hold, P = 0, W = 0.
    Every term at a free end vanishes, so the tolerance's atol is the tension called zero."""
    s = np.linspace(0.0, L, n)
    t = np.linspace(0.0, 1.0, frames)
    e_r = np.stack([np.cos(omega * t), np.sin(omega * t), 0 * t], axis=1)
    V = np.array([0.5, -1.0, 0.25])
    return {
        "jumpcheck": 1,
        "kind": "fields",
        "body": "string",
        "name": "free tip of a whirled whip, from fields",
        "params": {"mu": mu},
        "fields": {
            "s": s,
            "t": t,
            "X": s[None, :, None] * e_r[:, None, :] + t[:, None, None] * V,
            "sigma": np.broadcast_to(0.5 * mu * omega**2 * (L**2 - s**2), (frames, n)).copy(),
        },
        "plus": {"void": True},
        "tolerance": {"rtol": SAMPLE_RTOL, "atol": SAMPLE_ATOL},
    }


def _make(motion: Callable[[], Motion], n: int = 100, **kw: Any) -> Callable[[], dict[str, Any]]:
    """A sample's maker: ``motion`` sampled on ``n`` nodes at the samples' tolerances."""
    rtol = kw.pop("rtol", SAMPLE_RTOL)
    return lambda: sample(motion(), n, rtol=rtol, atol=SAMPLE_ATOL, **kw)


def _samples() -> tuple[Sample, ...]:
    series = tuple(
        Sample(
            f"fields-string-lariat-n{n}",
            f"lariat fields on {n} nodes (time derivatives fitted): the convergence series",
            _make(Lariat, n, frames=25, X_t=False),
            format="npz",
            expect=0,
        )
        for n in (50, 100, 200, 400)
    )
    return (*_string_samples(), *_elastica_samples(), *series)


def _elastica_samples() -> tuple[Sample, ...]:
    return (
        Sample(
            "fields-elastica-peel",
            "an elastica peeled from a straight bond: X_ss jumps at the moving contact",
            _make(Peel),
            format="npz",
        ),
        Sample(
            "fields-elastica-peel-tracked",
            "the peeled elastica without a track or velocities: contact located by the X_ss jump",
            _make(Peel, X_t=False, track=False),
            format="npz",
        ),
    )


def _string_samples() -> tuple[Sample, ...]:
    return (
        Sample(
            "fields-string-fold",
            "semi-quiescent fold on a helix, fields with velocities, tension at link midpoints",
            _make(Fold, sigma_at_links=True),
            format="npz",
        ),
        Sample(
            "fields-string-cayley",
            "Cayley's chain drawn from a heap (a reservoir side): E = ½μv³",
            _make(Cayley),
            format="npz",
        ),
        Sample(
            "fields-string-lariat-tracked",
            "lariat fields without a track: the kink is located in each frame",
            _make(Lariat, frames=41, X_t=False, track=False),
            format="npz",
        ),
        Sample(
            "fields-string-fold-noisy",
            "noisy fold fields against a 0.1 % tolerance: inconclusive (exit 3)",
            _make(Fold, noise=1e-3, seed=11, rtol=1e-3),
            format="npz",
            expect=3,
        ),
        Sample(
            "fields-string-fold-wrong-tension",
            "fold fields whose moving side carries 20 % extra tension: P = 0 fails",
            lambda: sample(Fold(extra_tension=0.2 * MU * 1.2**2), 100, rtol=SAMPLE_RTOL, atol=SAMPLE_ATOL),
            format="npz",
            expect=1,
        ),
        Sample(
            "fields-string-whip-tip",
            "fields of a whirled whip's free tip (a void side, no track): boundarymomentum holds",
            whip_tip_fields,
            format="npz",
        ),
    )


__all__ = [
    "MOTIONS",
    "MU",
    "SAMPLE_ATOL",
    "SAMPLE_RTOL",
    "Cayley",
    "ExtensibleLariat",
    "Fold",
    "Helix",
    "Lariat",
    "Motion",
    "Peel",
    "frame",
    "sample",
    "whip_tip_fields",
]
