"""Discrete chains: seeded numpy simulations of point masses on stiff or damped links.

Field documents with a known answer that a continuum formula does not make
easy: a simulated chain spreads its discontinuity over a few links, rings,
and leaves a wake, as real simulator output does. Each scenario returns a
:class:`ChainRun`: the field document (docs/reference/spec.md §6.2), the exact answer of the
continuum limit at every frame, and what the simulation measured.

The chain: ``n_links`` links of rest length ``h = length / n_links`` between
point masses ``mu h`` (half at the ends). A link carries the tension
``T = EA (l / h - 1) + C dl/dt`` while taut and nothing when slack (a chain
cannot push); ``C = damping · 2 sqrt(EA mu)`` is a dashpot, ``damping`` the
fraction of a link's critical damping. Optional joints resist bending with
energy ``(B / 2h) |t_i - t_(i-1)|²`` (``t`` the links' unit vectors) and
dissipate ``(C_B / h) |dt_i/dt - dt_(i-1)/dt|²`` (``bending_damping``). The
motion is integrated by symplectic Euler, vectorized over the nodes.

The strain ``T / EA`` is kept small (``stiffness`` is EA in units of the
tension). By default (``model="string"``) the field document describes the
chain as the inextensible string it is to that order: s is measured along
the chain stretched by its steady strain ε (``s = (1 + ε) × rest length``),
the density is ``mu / (1 + ε)``, and the tension at the link midpoints is
``sigma = T (1 + ε) h / l``, so that ``|X_s| = 1`` where the strain is the
steady one and ``sigma X_s`` is the link force ``T t`` everywhere, which is
what the string's momentum balance (bulkmomentum, momentumjump) needs.

With ``model="extensible-string"`` the document is the chain as it is, for
the built-in model of an elastic string (``L = ½ mu X_t·X_t − ½ EA (|X_s| −
1)²``): ``"body": "model"``, s the rest length, ``mu`` per rest length, ``EA``
the links' stiffness, and ``sigma`` the links' tension ``T`` (optional in
that model: ``tension=False`` leaves it out, and the law gives it). No
approximation is made: ``|X_s| = 1 + ε`` and the link force is
``sigma X_s / |X_s|``. Checked as the inextensible string instead (the same
document with ``"body": "string"``), the stretch shows as ``|X_s| − 1 = ε``.

Scenarios (docs/reference/spec.md §3 anchors):

- :func:`cayley`: Cayley's chain drawn from a heap at rest at speed ``v`` by
  its driven end: P = 0, E = ½ μ' v³ with the strained density
  ``μ' = μ / (1 + ε)`` (tension ``μ' v²``). Each link is jerked
  into motion when it leaves the heap; the dashpots damp the ringing.
- :func:`kink`: a kink running along a taut chain (the scenario of the MuJoCo
  kink in tests/helpers/mujoco_chains.py): the chain at rest under tension, its end pulled by
  ``sigma0`` and driven sideways at ``u``. The kink runs at
  ``c = sqrt(T / mu)`` with ``T = sigma0 / cos θ``, ``u = c sin θ``; the plus side
  rests. P = 0 and E = 0 without joint damping; with it, E is the power the
  kink absorbs (measured from the run's energy balance, per frame).
- :func:`fall`: a chain falling along its length at ``v`` onto a table (no
  gravity): the landed part is a pile at rest (a reservoir), the falling part
  is free. F_ext = +μv² upward, E = 0, D = ½μv³; the table as the agent,
  A = ½μv³ and G = ½μv².
- :func:`laydown`: a chain falling at ``v`` onto a belt moving at U and laid
  out straight along it. P = −μv² (e_belt + e_up), E = 0; the belt as the
  agent, A = μv³ and G = μv² (the derivation is in its docstring).

Fall and lay-down land on a penalty contact (a stiff spring and dashpot per
node along the normal, a stiff grip along the plane): each landing is a
discrete impact, and on the belt a pulse of tension a few links long.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: integration step as a fraction of the link's wave-crossing time h / c_L
_COURANT = 0.35


@dataclass(frozen=True)
class Chain:
    """A chain's physical parameters (SI-like, the user's units)."""

    n_links: int = 300
    length: float = 3.0
    mu: float = 1.0
    #: axial stiffness EA in units of the scenario's tension scale
    stiffness: float = 1000.0
    #: dashpot of each link as a fraction of its critical damping
    damping: float = 0.0
    #: bending stiffness B of the joints, in units of tension scale × h² (0: a pure chain)
    bending: float = 0.0
    #: bending dashpot of the joints, as a fraction of the critical damping of one joint
    bending_damping: float = 0.0

    @property
    def h(self) -> float:
        return self.length / self.n_links


@dataclass(frozen=True)
class ChainRun:
    """A simulated run: the field document, the exact answer per frame, and the measurements."""

    tree: dict[str, Any]
    #: the continuum answer at every frame: "P" (m, 3), "E" (m,), "s0_dot" (m,), and per side
    #: "plus"/"minus" the limits "X_s", "X_t" (m, 3), "sigma" (m,) (None for a reservoir)
    answer: dict[str, Any]
    #: what the simulation measured: "absorbed_power" per frame (the power sent into the chain less
    #: its kinetic energy's rate, averaged over 41 frames), "dt", "steps", "strain"
    measured: dict[str, Any] = field(default_factory=dict)


class _Dynamics:
    """Forces of links and joints on the nodes, vectorized over the nodes."""

    def __init__(self, chain: Chain, tension: float) -> None:
        self.h = chain.h
        self.EA = chain.stiffness * tension
        self.C = chain.damping * 2.0 * np.sqrt(self.EA * chain.mu)
        self.B = chain.bending * tension * self.h**2
        # one joint: inertia ~ mu h³, stiffness ~ B / h
        self.CB = chain.bending_damping * 2.0 * np.sqrt(self.B / self.h * chain.mu * self.h**3) * self.h

    def forces(self, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(node forces, link tensions T, link lengths) of nodes x, v (k, 3)."""
        d = x[1:] - x[:-1]
        length = np.sqrt(np.einsum("ic,ic->i", d, d))
        t = d / np.maximum(length, 1e-300)[:, None]
        dv = v[1:] - v[:-1]
        rate = np.einsum("ic,ic->i", t, dv)
        taut = length > self.h
        T = np.where(taut, np.maximum(self.EA * (length / self.h - 1.0) + self.C * rate, 0.0), 0.0)
        F = np.zeros_like(x)
        pull = T[:, None] * t
        F[:-1] += pull
        F[1:] -= pull
        if self.B or self.CB:
            F += self._joints(t, dv, length)
        return F, T, length

    def _joints(self, t: np.ndarray, dv: np.ndarray, length: np.ndarray) -> np.ndarray:
        """Bending and its dashpot: forces from the joint energy and Rayleigh function."""
        # rate of each link's unit vector, (I - t t) dv / l
        tdot = (dv - np.einsum("ic,ic->i", t, dv)[:, None] * t) / length[:, None]
        F = np.zeros((t.shape[0] + 1, 3))
        for coefficient, vec in ((self.B, t), (self.CB, tdot)):
            if not coefficient:
                continue
            jump = np.diff(vec, axis=0)
            g = np.zeros_like(vec)
            g[1:] += jump
            g[:-1] -= jump
            # the generalized force on each link's direction, projected off the link
            g = g - np.einsum("ic,ic->i", g, t)[:, None] * t
            f = (coefficient / self.h) * g / length[:, None]
            F[1:] -= f
            F[:-1] += f
        return F


def _schedule(start: float, stop: float, frames: int, dt_max: float) -> tuple[float, int, int]:
    """(time step, steps per frame, step of the first frame) for frames evenly over [start, stop]."""
    interval = (stop - start) / max(frames - 1, 1)
    every = max(1, int(np.ceil(interval / dt_max)))
    dt = interval / every
    return dt, every, round(start / dt)


def _rotation(rng: np.random.Generator) -> np.ndarray:
    """A seeded proper rotation of E³."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _noisy(values: np.ndarray, level: float, rng: np.random.Generator) -> np.ndarray:
    return values + level * rng.standard_normal(values.shape) if level else values


#: the documents a run can give: the inextensible string (strained arc length), the elastic one
MODELS = ("string", "extensible-string")


def _document(
    name: str,
    chain: Chain,
    s: np.ndarray,
    t: np.ndarray,
    X: np.ndarray,
    V: np.ndarray,
    sigma: np.ndarray,
    T: np.ndarray,
    s0: np.ndarray | None,
    R: np.ndarray,
    noise: float,
    scales: tuple[float, float, float],
    stretch: float,
    rng: np.random.Generator,
    model: str,
    tension: bool,
    EA: float,
    **blocks: Any,
) -> dict[str, Any]:
    """The field document of a run: positions rotated by R, measurement noise added. For the
    inextensible string, s is measured along the chain stretched by its steady strain
    (``stretch = 1 + ε``): a string of density ``mu / stretch`` whose ``sigma X_s`` is the link
    force (``sigma`` is ``T h / l``, of the link tensions T and lengths l). For the extensible
    string, s is the rest length, ``EA`` the links' stiffness and sigma (unless not
    ``tension``) the link tension T."""
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    h, speed, scale = scales
    extensible = model == "extensible-string"
    if extensible:
        stretch = 1.0
        sigma = T
    else:
        sigma = sigma * stretch
    s, s0 = s * stretch, None if s0 is None else s0 * stretch
    X = _noisy(X @ R.T, noise * h, rng)
    V = _noisy(V @ R.T, noise * speed, rng)
    sigma = _noisy(sigma, noise * scale, rng)
    fields: dict[str, Any] = {"s": s, "t": t, "X": X, "X_t": V}
    if tension or not extensible:
        fields.update(sigma=sigma, s_sigma=0.5 * (s[1:] + s[:-1]))
    tree: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "fields",
        "body": "model" if extensible else "string",
        **({"model": model} if extensible else {}),
        "name": name + (f", noise {noise:g}" if noise else ""),
        "params": {"mu": chain.mu, "EA": EA} if extensible else {"mu": chain.mu / stretch},
        "fields": fields,
    }
    if s0 is not None:
        tree["track"] = {"s0": s0}
    tree.update(blocks)
    return tree


def cayley(
    chain: Chain | None = None,
    *,
    v: float = 1.0,
    frames: int = 240,
    picked: float = 0.6,
    lifted: int = 40,
    noise: float = 0.0,
    seed: int = 0,
) -> ChainRun:
    """Cayley's chain drawn at speed ``v`` from a heap at rest: P = 0, E = ½ μ v³.

    Its document is the inextensible string's (the extensible string has no reservoir side: a
    heap's state is not in its fields).

    The heap sits at the origin; the chain leaves it along a seeded direction,
    pulled by its last node at velocity ``v``. The run starts in the steady
    state with ``lifted`` links in the air and records ``frames`` frames while a
    fraction ``picked`` of the chain leaves the heap. ``noise`` adds seeded
    Gaussian measurement noise (that fraction of h, v and μv²).
    """
    chain = chain or Chain(n_links=300, length=3.0, mu=1.0, stiffness=300.0, damping=1.0)
    rng = np.random.default_rng(seed)
    N, h, mu = chain.n_links, chain.h, chain.mu
    tension = mu * v**2
    dyn = _Dynamics(chain, tension)
    strain = tension / dyn.EA
    s = h * np.arange(N + 1)
    c_L = np.sqrt(dyn.EA / mu)
    dt, every, _ = _schedule(
        0.0, picked * chain.length / v, frames, _COURANT * h / (c_L * max(1.0, 2.0 * chain.damping))
    )
    mass = np.full(N + 1, mu * h)
    mass[-1] = 0.5 * mu * h

    # steady state: nodes above the heap move at v along +x (the frame of the simulation)
    first = N - lifted
    x = np.zeros((N + 1, 3))
    v_nodes = np.zeros((N + 1, 3))
    x[first:, 0] = (s[first:] - s[first]) * (1.0 + strain)
    v_nodes[first:, 0] = v
    lowest = first  # nodes below this index rest in the heap at the origin

    m = frames
    X, V, sigma, T_links, s0 = _draw(dyn, x, v_nodes, lowest, mass, s, v, strain, dt, every, m)
    t = dt * every * np.arange(m)
    # through the top link, into the chain below it: the pull T t on node N - 1
    absorbed = _absorbed(t, X, V, sigma, mass, h, link=N - 1, into="below")
    R = _rotation(rng)
    e = R[:, 0]
    tree = _document(
        "Cayley's chain drawn from a heap (simulated)",
        chain,
        s,
        t,
        X,
        V,
        sigma,
        T_links,
        s0,
        R,
        noise,
        (h, v, tension),
        1.0 + strain,
        rng,
        "string",
        True,
        dyn.EA,
        minus={"reservoir": True},
        supplies={"P": [0.0, 0.0, 0.0], "E": 0.5 * mu * v**3 / (1.0 + strain)},
    )
    answer = _cayley_answer(m, mu, v, strain, e)
    measured = {"absorbed_power": absorbed, "dt": dt, "steps": (m - 1) * every, "strain": strain}
    return ChainRun(tree, answer, measured)


def _draw(
    dyn: _Dynamics,
    x: np.ndarray,
    v_nodes: np.ndarray,
    lowest: int,
    mass: np.ndarray,
    s: np.ndarray,
    v: float,
    strain: float,
    dt: float,
    every: int,
    m: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integrate Cayley's chain from the state ``x``, ``v_nodes`` (updated in place), nodes below
    ``lowest`` resting in the heap at the origin, the top node driven at ``v`` along +x; record
    ``m`` frames, one every ``every`` steps: (X, V, sigma, T_links, s0).

    Only the lifted links and the one leaving the heap are integrated; a node joins them when
    its link's end has left the heap by a link's length h."""
    N, h = mass.shape[0] - 1, dyn.h
    X = np.zeros((m, N + 1, 3))
    V = np.zeros((m, N + 1, 3))
    sigma = np.zeros((m, N))
    T_links = np.zeros((m, N))
    s0 = np.zeros(m)
    for k in range((m - 1) * every + 1):
        while lowest > 0 and np.linalg.norm(x[lowest]) >= h:
            lowest -= 1
        free = slice(max(lowest - 1, 0), N + 1)
        F, T, length = dyn.forces(x[free], v_nodes[free])
        j, at_frame = divmod(k, every)
        if at_frame == 0:
            X[j], V[j] = x, v_nodes
            ratio = np.where(length > 0, h / np.maximum(length, 1e-300), 1.0)
            sigma[j, free.start :] = T * ratio
            T_links[j, free.start :] = T
            # the material point at the heap: below the lowest lifted node by its height
            s0[j] = s[lowest] - np.linalg.norm(x[lowest]) / (1.0 + strain)
        acc = F / mass[free, None]
        acc[0] = 0.0 if lowest > 0 else acc[0]
        moving = v_nodes[free]
        moving += dt * acc
        moving[-1] = (v, 0.0, 0.0)
        if lowest > 0:
            moving[0] = 0.0
        x[free] += dt * moving
    return X, V, sigma, T_links, s0


def _cayley_answer(m: int, mu: float, v: float, strain: float, e: np.ndarray) -> dict[str, Any]:
    """Cayley's chain's continuum answer at each of ``m`` frames (the chain leaving along ``e``):
    P = 0, E = ½ μ' v³ with ``μ' = μ / (1 + ε)``, the heap a reservoir (docs/reference/spec.md §3)."""
    tension = mu * v**2
    ones = np.ones(m)
    return {
        "P": np.zeros((m, 3)),
        "E": 0.5 * mu * v**3 / (1.0 + strain) * ones,
        "s0_dot": -v * ones,
        "plus": {
            "X_s": np.outer(ones, e),
            "X_t": v * np.outer(ones, e),
            "sigma": tension / (1.0 + strain) * ones,
        },
        "minus": None,
        "scale": {"P": tension, "E": 0.5 * mu * v**3, "s0_dot": v, "sigma": tension},
    }


def _kink_state(sigma0: float, mu: float, u: float, EA: float) -> tuple[float, float, float]:
    """(θ, T, strain) of the steady kink: ``T cos θ = sigma0``, ``u = c' sin θ`` with the spatial
    kink speed ``c'² = T (1 + T / EA) / mu`` (bisection: u grows with θ)."""
    lo, hi = 0.0, 0.5 * np.pi - 1e-9

    def speed(theta: float) -> float:
        T = sigma0 / np.cos(theta)
        return float(np.sqrt(T * (1.0 + T / EA) / mu) * np.sin(theta))

    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if speed(mid) < u else (lo, mid)
    theta = 0.5 * (lo + hi)
    T = sigma0 / np.cos(theta)
    return float(theta), float(T), float(T / EA)


def kink(
    chain: Chain | None = None,
    *,
    sigma0: float = 1.2,
    u: float = 0.5,
    ramp: float = 0.002,
    frames: int = 400,
    track: str | None = "simulator",
    turn: tuple[float, float] | None = None,
    noise: float = 0.0,
    seed: int = 0,
    model: str = "string",
    tension: bool = True,
) -> ChainRun:
    """A kink running along a taut chain into its resting part: P = 0, E = 0 (or the joints' loss).

    The chain lies along +x, anchored at s = L; from t = 0 its end s = 0 is
    driven sideways at ``u`` (reached smoothly within ``ramp``) while pulled
    along -x by ``sigma0`` in the steady state. The chain starts under the
    steady tension ``T = sigma0 / cos θ`` and the pull follows the end's
    angle, ``T cos θ(t)`` with ``sin θ(t) = u(t) / c``, so that the tension
    does not change as the kink forms (a change would ring along stiff links
    for the whole run, as longitudinal waves). Frames run until the kink is 15
    links from the anchor. ``track``: ``"simulator"``, the simulator's own track
    (where the straight moving segment, fitted behind the kink, meets the rest
    line); ``"exact"``, the continuum's; ``None``, none (jumpcheck finds it).
    ``turn = (t1, u1)`` changes the end's sideways speed to ``u1`` at ``t1``: a
    second kink follows the first (whose answer it does not change) at the
    distance the first has run by ``t1``.

    ``model``: ``"string"`` (the default), the document of the inextensible string in the
    strained arc length; ``"extensible-string"``, the chain as it is, in its rest length, with
    the links' stiffness as ``EA`` and their tension as ``sigma`` (left out unless
    ``tension``). The answer is in the document's arc length (``s0``, ``s0_dot``, and ``X_s``
    of length ``1 + ε`` for the extensible string).
    """
    chain = chain or Chain(n_links=200, length=2.0, mu=0.08)
    rng = np.random.default_rng(seed)
    N, h, mu = chain.n_links, chain.h, chain.mu
    dyn = _Dynamics(chain, sigma0)
    theta, T, strain = _kink_state(sigma0, mu, u, dyn.EA)
    # the kink's speed in s (material) and in space
    s0_dot = np.sqrt(T / (mu * (1.0 + strain)))
    c = s0_dot * (1.0 + strain)
    s = h * np.arange(N + 1)
    c_L = np.sqrt(dyn.EA / mu)
    stiff = max(1.0, 2.0 * chain.damping, 3.0 * np.sqrt(chain.bending) * c / c_L)
    # record from the kink 24 links in (the simulator's track needs a segment behind it)
    # to 15 links before the anchor
    start, stop = 24 * h / c + 0.5 * ramp, (chain.length - 15 * h) / c + 0.5 * ramp
    dt, every, first = _schedule(start, stop, frames, _COURANT * h / (c_L * stiff))
    mass = np.full(N + 1, mu * h)
    mass[0] = 0.5 * mu * h

    x = np.zeros((N + 1, 3))
    x[:, 0] = s * (1.0 + strain)
    v_nodes = np.zeros((N + 1, 3))
    m = frames
    X, V, sigma, T_links = _drive(dyn, x, v_nodes, mass, T, c, u, ramp, turn, dt, every, first, m)
    t = dt * (first + every * np.arange(m))
    # what the kink absorbs: the power sent through a link near the end, less the kinetic energy
    # gained beyond it (the joints' dissipation where they are damped; 0 for a chain without)
    absorbed = _absorbed(t, X, V, sigma, mass, h, link=4, into="beyond")
    # the kink's continuum track: the end's sideways lag of ramp/2 delays it by that
    s0_exact = s0_dot * (t - 0.5 * ramp)
    if track not in ("simulator", "exact", None):
        raise ValueError(f"track must be 'simulator', 'exact' or None, got {track!r}")
    s0 = {"simulator": _line_track(s, X, strain), "exact": s0_exact, None: None}[track]
    R = _rotation(rng)
    tree = _document(
        "a kink running along a taut chain (simulated)",
        chain,
        s,
        t,
        X,
        V,
        sigma,
        T_links,
        s0,
        R,
        noise,
        (h, u, T),
        1.0 + strain,
        rng,
        model,
        tension,
        dyn.EA,
        supplies={"P": [0.0, 0.0, 0.0], "E": 0.0},
    )
    E = absorbed if chain.bending_damping else np.zeros(m)
    answer = _kink_answer(m, theta, T, strain, c, u, R, s0_exact, E, model)
    measured = {"absorbed_power": absorbed, "dt": dt, "steps": first + m * every, "strain": strain}
    return ChainRun(tree, answer, measured)


def _drive(
    dyn: _Dynamics,
    x: np.ndarray,
    v_nodes: np.ndarray,
    mass: np.ndarray,
    T: float,
    c: float,
    u: float,
    ramp: float,
    turn: tuple[float, float] | None,
    dt: float,
    every: int,
    first: int,
    m: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the kink's chain from ``x``, ``v_nodes`` (updated in place), its end s = 0 driven
    sideways and pulled with ``T cos θ(t)``, ``sin θ(t) = u(t) / c``, its end s = L anchored;
    record ``m`` frames, one every ``every`` steps from step ``first``: (X, V, sigma, T_links)."""
    N, h = mass.shape[0] - 1, dyn.h
    X = np.zeros((m, N + 1, 3))
    V = np.zeros((m, N + 1, 3))
    sigma = np.zeros((m, N))
    T_links = np.zeros((m, N))
    for k in range(first + (m - 1) * every + 1):
        F, Tl, length = dyn.forces(x, v_nodes)
        j, at_frame = divmod(k - first, every)
        if k >= first and at_frame == 0:
            X[j], V[j] = x, v_nodes
            sigma[j] = Tl * h / length
            T_links[j] = Tl
        # the driven end: its sideways speed is prescribed, smoothly ramped, and its pull follows
        side_speed = u * _smoothstep(k * dt / ramp)
        if turn is not None:
            side_speed += (turn[1] - u) * _smoothstep((k * dt - turn[0]) / ramp)
        F[0, 0] -= T * np.sqrt(max(1.0 - (side_speed / c) ** 2, 0.0))
        acc = F / mass[:, None]
        v_nodes += dt * acc
        v_nodes[0, 1] = side_speed
        v_nodes[0, 2] = 0.0
        v_nodes[-1] = 0.0
        x += dt * v_nodes
    return X, V, sigma, T_links


def _kink_answer(
    m: int,
    theta: float,
    T: float,
    strain: float,
    c: float,
    u: float,
    R: np.ndarray,
    s0_exact: np.ndarray,
    E: np.ndarray,
    model: str,
) -> dict[str, Any]:
    """The kink's continuum answer at each of ``m`` frames, rotated by ``R``, in the document's
    arc length: strained (the string's), or the rest length (``|X_s| = 1 + ε``). The plus side
    rests along +x; the minus side runs at angle ``θ`` with velocity ``(c (1 − cos θ), u, 0)``."""
    ones = np.ones(m)
    stretch = 1.0 + strain if model == "string" else 1.0
    lam = 1.0 + strain if model != "string" else 1.0
    rest = lam * np.array([1.0, 0.0, 0.0])
    moving = lam * np.array([np.cos(theta), -np.sin(theta), 0.0])
    velocity = np.array([c * (1.0 - np.cos(theta)), u, 0.0])
    return {
        "P": np.zeros((m, 3)),
        "E": E,
        "s0_dot": c / lam * ones,
        "s0": s0_exact * stretch,
        "plus": {"X_s": np.outer(ones, R @ rest), "X_t": np.zeros((m, 3)), "sigma": T * ones},
        "minus": {
            "X_s": np.outer(ones, R @ moving),
            "X_t": np.outer(ones, R @ velocity),
            "sigma": T * ones,
        },
        "scale": {"P": T, "E": T * u, "s0_dot": c / lam, "sigma": T},
        "theta": theta,
    }


def _agent_frame_power(
    t: np.ndarray, V: np.ndarray, mass: np.ndarray, velocity: Any, span: int = 41
) -> np.ndarray:
    """Per frame, ``−dK/dt`` of the chain's kinetic energy in the frame of an agent moving at
    ``velocity`` (the power absorbed with that agent, docs/reference/spec.md §3), averaged over ``span``
    frames."""
    relative = V - np.asarray(velocity)[None, None, :]
    kinetic = 0.5 * np.einsum("n,mn->m", mass, np.einsum("mnc,mnc->mn", relative, relative))
    rate = -np.gradient(kinetic, t)
    width = min(span, V.shape[0])
    kernel = np.ones(width) / width
    padded = np.pad(rate, (width // 2, width - 1 - width // 2), mode="edge")
    return np.convolve(padded, kernel, mode="valid")


def _landing(
    chain: Chain,
    *,
    v: float,
    belt: float,
    laid: bool,
    frames: int,
    landed: int,
    fraction: float,
    contact: float,
    contact_damping: float,
) -> tuple[Any, ...]:
    """Integrate a chain falling at ``v`` (along −z, s = 0 at its free top end) onto the plane z = 0,
    which moves at ``belt`` along +x; the landed part piles at the contact point (``laid`` False)
    or lies along +x (``laid`` True). Returns the recorded arrays and the run's numbers.

    The contact is a penalty on each node below the plane, a linear spring and dashpot along the
    normal (frequency ``contact · v / h``, damping ratio ``contact_damping``: from 1 up a node
    that lands stays in contact, below it bounces), and along the plane a critically damped spring
    of the same frequency that ties the node to the point of the plane where it touched down (the
    grip of static friction: a node that slides on after touching down is pulled back, so that
    the landed links keep their length and no strain is frozen into them)."""
    if chain.bending or chain.bending_damping:
        raise ValueError("a landing chain has no bending joints (bending and bending_damping must be 0)")
    if not 0 < landed < chain.n_links:
        raise ValueError(f"landed must lie between 0 and n_links = {chain.n_links}, got {landed}")
    N, h, mu = chain.n_links, chain.h, chain.mu
    tension = mu * v**2
    dyn = _Dynamics(chain, tension)
    c_L = np.sqrt(dyn.EA / mu)
    omega = contact * v / h
    first = N - landed  # nodes first … N are on the plane at the start
    duration = min(fraction, (first - 1) / N) * chain.length / v
    # the links' step (as cayley's) and a tenth of the contact's period, shortened by its damping
    dt_links = _COURANT * h / (c_L * max(1.0, 2.0 * chain.damping))
    dt_max = min(dt_links, 0.1 / (omega * max(1.0, contact_damping)))
    dt, every, _ = _schedule(0.0, duration, frames, dt_max)
    s = h * np.arange(N + 1)
    mass = np.full(N + 1, mu * h)
    mass[0] = 0.5 * mu * h  # the free top end

    x = np.zeros((N + 1, 3))
    v_nodes = np.zeros((N + 1, 3))
    x[:first, 2] = h * (first - np.arange(first))
    v_nodes[:first] = (belt - v if laid else 0.0, 0.0, -v)
    if laid:
        x[first:, 0] = s[first:] - s[first]
        v_nodes[first:, 0] = belt
    touched = np.zeros(N + 1, dtype=bool)
    touched[first:] = True
    anchor = x[:, :2].copy()  # where each node touched the plane, carried with it

    m = frames
    contact_law = (omega, contact_damping, np.array([belt, 0.0]))
    X, V, sigma, T_links, s0 = _touch_down(
        dyn, x, v_nodes, touched, anchor, s, mass, contact_law, dt, every, m
    )
    t = dt * every * np.arange(m)
    return s, t, X, V, sigma, T_links, s0, mass, dyn.EA, dt, (m - 1) * every


def _touch_down(
    dyn: _Dynamics,
    x: np.ndarray,
    v_nodes: np.ndarray,
    touched: np.ndarray,
    anchor: np.ndarray,
    s: np.ndarray,
    mass: np.ndarray,
    contact_law: tuple[float, float, np.ndarray],
    dt: float,
    every: int,
    m: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the landing chain from ``x``, ``v_nodes``, ``touched``, ``anchor`` (all updated
    in place) with the penalty contact ``contact_law = (omega, contact_damping, plane velocity)``
    of :func:`_landing`; record ``m`` frames, one every ``every`` steps:
    (X, V, sigma, T_links, s0)."""
    omega, contact_damping, plane = contact_law
    N, h = mass.shape[0] - 1, dyn.h
    k_n = mass * omega**2
    c_n = 2.0 * contact_damping * mass * omega
    c_t = 2.0 * mass[:, None] * omega
    k_t = mass[:, None] * omega**2
    step = dt / mass[:, None]
    X = np.zeros((m, N + 1, 3))
    V = np.zeros((m, N + 1, 3))
    sigma = np.zeros((m, N))
    T_links = np.zeros((m, N))
    s0 = np.zeros(m)
    for k in range((m - 1) * every + 1):
        F, T, length = dyn.forces(x, v_nodes)
        # the nodes that can touch the plane: those that have, and the two above them
        low = int(np.argmax(touched))
        c = slice(max(low - 2, 0), None)
        xc, vc = x[c], v_nodes[c]
        depth = -xc[:, 2]
        touching = depth > 0.0
        landing = touching & ~touched[c]
        if landing.any():
            # the point where it crossed the plane within the step, carried on with the plane since
            back = depth[landing] / np.maximum(-vc[landing, 2], 1e-300)
            anchor[c][landing] = xc[landing, :2] - back[:, None] * (vc[landing, :2] - plane)
            touched[c] |= touching
        j, at_frame = divmod(k, every)
        if at_frame == 0:
            X[j], V[j] = x, v_nodes
            sigma[j] = np.where(length > 0, T * h / np.maximum(length, 1e-300), 0.0)
            T_links[j] = T
            # the material point at the plane: the lowest node that has not landed, its height above it
            low = int(np.argmax(touched)) - 1
            s0[j] = s[low] + x[low, 2]
        F[c, 2] += touching * (k_n[c] * depth - c_n[c] * vc[:, 2])
        F[c, :2] -= touching[:, None] * (k_t[c] * (xc[:, :2] - anchor[c]) + c_t[c] * (vc[:, :2] - plane))
        v_nodes += step * F
        x += dt * v_nodes
        anchor[c] += dt * plane
    return X, V, sigma, T_links, s0


def fall(
    chain: Chain | None = None,
    *,
    v: float = 1.0,
    frames: int = 200,
    landed: int = 20,
    fraction: float = 0.5,
    contact: float = 20.0,
    contact_damping: float = 1.0,
    noise: float = 0.0,
    seed: int = 0,
) -> ChainRun:
    """A chain falling at speed ``v`` onto a table: F_ext = +μv² up the chain, E = 0, D = ½μv³.

    The chain falls straight, along its length, onto a table at rest (no gravity: it falls at a
    uniform speed, as the landing of tests/helpers/mujoco_chains.py); ``landed`` links lie in the pile at
    the start, and ``frames`` frames are recorded while a further ``fraction`` of the chain lands.
    Each node that reaches the table is stopped by the contact (see :func:`_landing`) and comes to
    rest in a pile at the contact point: the plus side (s > s0, s = 0 the chain's top) is a
    reservoir at rest. The falling part is free: its links are slack as they land, it carries no
    tension and keeps its speed. With the table as the agent (the reservoir side, the default),
    ``A = ½μv³`` and ``G = ½μv²``: the kinetic energy per length lost at the landing (docs/reference/spec.md
    §3);
    ``measured["absorbed_power"]`` is the rate at which the chain loses its kinetic energy.
    """
    chain = chain or Chain(n_links=200, length=2.0, mu=1.0, stiffness=1000.0, damping=1.0)
    rng = np.random.default_rng(seed)
    mu = chain.mu
    s, t, X, V, sigma, T_links, s0, mass, EA, dt, steps = _landing(
        chain,
        v=v,
        belt=0.0,
        laid=False,
        frames=frames,
        landed=landed,
        fraction=fraction,
        contact=contact,
        contact_damping=contact_damping,
    )
    absorbed = _agent_frame_power(t, V, mass, np.zeros(3))
    R = _rotation(rng)
    up = R[:, 2]
    P = -mu * v**2 * up
    tree = _document(
        "a chain falling onto a table (simulated)",
        chain,
        s,
        t,
        X,
        V,
        sigma,
        T_links,
        s0,
        R,
        noise,
        (chain.h, v, mu * v**2),
        1.0,
        rng,
        "string",
        True,
        EA,
        plus={"reservoir": True},
        supplies={"P": P.tolist(), "E": 0.0},
    )
    ones = np.ones(frames)
    answer = {
        "P": np.outer(ones, P),
        "E": np.zeros(frames),
        "A": 0.5 * mu * v**3 * ones,
        "G": 0.5 * mu * v**2 * ones,
        "D": 0.5 * mu * v**3 * ones,
        "agent": "plus",
        "s0_dot": -v * ones,
        "plus": None,
        "minus": {"X_s": np.outer(ones, -up), "X_t": np.outer(ones, -v * up), "sigma": np.zeros(frames)},
        # the physical scales (docs/reference/spec.md §9): |[[sigma X_s]]| + mu |s0_dot| |[[X_t]]|, and
        # |<sigma X_s>| |[[X_t]]| + ½ mu |s0_dot| |[[X_t]]|²
        "scale": {"P": mu * v**2, "E": 0.5 * mu * v**3, "s0_dot": v, "sigma": mu * v**2},
    }
    measured = {"absorbed_power": absorbed, "dt": dt, "steps": steps, "strain": 0.0}
    return ChainRun(tree, answer, measured)


def laydown(
    chain: Chain | None = None,
    *,
    v: float = 1.0,
    belt: float = 1.5,
    frames: int = 200,
    landed: int = 40,
    fraction: float = 0.4,
    contact: float = 20.0,
    contact_damping: float = 1.0,
    noise: float = 0.0,
    seed: int = 0,
) -> ChainRun:
    """A chain laid onto a moving belt: ``P = −μv² (e_belt + e_up)``, E = 0; with the belt as the
    agent, ``A = μv³`` and ``G = μv²``.

    A straight chain falls at ``v`` along its length onto a belt moving at ``belt`` (a speed U,
    along e_belt, in the belt's plane) and lies on it along e_belt: the lay-down of a chain fed
    onto a conveyor. (s = 0 is the falling part's top; the plus side, s > s0, is on the belt.)
    The continuum's steady state, free of tension: on the belt the material moves with the belt,
    ``X_t+ = U e_belt``, and lies straight, ``X_s+ = e_belt``; the landing point moves along the
    belt at ``w = U − v`` (compatibility, ``X_t+ + s0_dot X_s+ = w`` with ``s0_dot = −v``), and the
    falling part, straight with ``X_s− = −e_up``, moves with it: ``X_t− = (U − v) e_belt − v e_up``.
    Neither side carries tension (the falling part is free; each link lands slack), so

    - ``P = [[σ X_s + μ s0_dot X_t]] = −μv [[X_t]] = −μv² (e_belt + e_up)``: the belt pushes up
      by μv² (it stops the fall) and forward by μv² (it brings the landing material from U − v to U);
    - ``E = <σ X_s>·[[X_t]] = 0`` (docs/reference/spec.md §3 with mass conserved);
    - the belt as the agent, ``A(U e_belt) = W − P·U e_belt = ½ μ v |[[X_t]]|² = μv³``: the kinetic
      energy, in the belt's frame, of the material that lands (``½|X_t− − U e_belt|² = v²`` per
      mass) at the rate μv; ``G = A / v = μv²``; and ``D = A(w) = 0`` with the landing point's
      velocity ``w = (U − v) e_belt``.

    At ``belt = v`` the landing point is at rest and the chain falls straight down. The contact is
    that of :func:`fall`; ``measured["absorbed_power"]`` is the rate at which the chain loses its
    kinetic energy in the belt's frame.
    """
    chain = chain or Chain(n_links=200, length=2.0, mu=1.0, stiffness=1000.0, damping=1.0)
    rng = np.random.default_rng(seed)
    mu = chain.mu
    s, t, X, V, sigma, T_links, s0, mass, EA, dt, steps = _landing(
        chain,
        v=v,
        belt=belt,
        laid=True,
        frames=frames,
        landed=landed,
        fraction=fraction,
        contact=contact,
        contact_damping=contact_damping,
    )
    absorbed = _agent_frame_power(t, V, mass, np.array([belt, 0.0, 0.0]))
    R = _rotation(rng)
    along, up = R[:, 0], R[:, 2]
    P = -mu * v**2 * (along + up)
    tree = _document(
        "a chain laid onto a moving belt (simulated)",
        chain,
        s,
        t,
        X,
        V,
        sigma,
        T_links,
        s0,
        R,
        noise,
        (chain.h, max(v, abs(belt)), mu * v**2),
        1.0,
        rng,
        "string",
        True,
        EA,
        supplies={"P": P.tolist(), "E": 0.0},
    )
    ones = np.ones(frames)
    minus_velocity = (belt - v) * along - v * up
    answer = {
        "P": np.outer(ones, P),
        "E": np.zeros(frames),
        "A": mu * v**3 * ones,
        "G": mu * v**2 * ones,
        "D": np.zeros(frames),
        "agent": "plus",
        "s0_dot": -v * ones,
        "plus": {"X_s": np.outer(ones, along), "X_t": np.outer(ones, belt * along), "sigma": 0.0 * ones},
        "minus": {"X_s": np.outer(ones, -up), "X_t": np.outer(ones, minus_velocity), "sigma": 0.0 * ones},
        # |[[X_t]]| = √2 v: the physical scales of docs/reference/spec.md §9
        "scale": {"P": np.sqrt(2.0) * mu * v**2, "E": mu * v**3, "s0_dot": v, "sigma": mu * v**2},
    }
    measured = {"absorbed_power": absorbed, "dt": dt, "steps": steps, "strain": 0.0}
    return ChainRun(tree, answer, measured)


def _absorbed(
    t: np.ndarray,
    X: np.ndarray,
    V: np.ndarray,
    sigma: np.ndarray,
    mass: np.ndarray,
    h: float,
    link: int,
    into: str,
    span: int = 41,
) -> np.ndarray:
    """Per frame, the power absorbed in one part of the chain, from the recorded fields: what link
    ``link`` delivers to the nodes ``"beyond"`` it (higher s) or ``"below"`` it, less the rate of
    their kinetic energy, both averaged over ``span`` frames (the ringing of stiff links comes and
    goes; its mean does not). The stretch energy, of the order of the strain, is left out."""
    d = X[:, link + 1] - X[:, link]
    length = np.linalg.norm(d, axis=1)
    force = (sigma[:, link] * length / h)[:, None] * d / length[:, None]
    if into == "beyond":
        flux = -np.einsum("mc,mc->m", force, V[:, link + 1])
        part = slice(link + 1, None)
    else:
        flux = np.einsum("mc,mc->m", force, V[:, link])
        part = slice(None, link + 1)
    kinetic = 0.5 * np.einsum("n,mn->m", mass[part], np.einsum("mnc,mnc->mn", V[:, part], V[:, part]))
    rate = flux - np.gradient(kinetic, t)
    width = min(span, X.shape[0])
    kernel = np.ones(width) / width
    padded = np.pad(rate, (width // 2, width - 1 - width // 2), mode="edge")
    return np.convolve(padded, kernel, mode="valid")


def _smoothstep(x: float) -> float:
    """0 before 0, 1 after 1, and 3x² - 2x³ between."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def _line_track(s: np.ndarray, X: np.ndarray, strain: float) -> np.ndarray:
    """The simulator's track: the moving segment's line, fitted from 5 links off the end to
    12 links behind the kink (the node of largest turning angle), meets the rest line y = 0.

    NaN where the segment is still too short to fit (fewer than 4 nodes)."""
    links = np.diff(X, axis=1)
    links /= np.linalg.norm(links, axis=2, keepdims=True)
    turn = 1.0 - np.einsum("mic,mic->mi", links[:, :-1], links[:, 1:])
    peak = 1 + np.argmax(turn, axis=1)
    index = np.arange(s.size)
    use = (index[None, :] >= 5) & (index[None, :] <= peak[:, None] - 12)
    w = use.astype(float)
    count = w.sum(axis=1)
    x, y = X[..., 0], X[..., 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        mx, my = (w * x).sum(1) / count, (w * y).sum(1) / count
        sxy = (w * (x - mx[:, None]) * (y - my[:, None])).sum(1)
        syy = (w * (y - my[:, None]) ** 2).sum(1)
        # x as a function of y along the segment, evaluated on the rest line y = 0
        x0 = mx - sxy / syy * my
    # the rest side ends at the anchor, x = L (1 + strain), stretched by the tension T
    anchor = s[-1] * (1.0 + strain)
    return np.where(count >= 4, s[-1] - (anchor - x0) / (1.0 + strain), np.nan)


__all__ = [
    "MODELS",
    "Chain",
    "ChainRun",
    "cayley",
    "fall",
    "kink",
    "laydown",
]
