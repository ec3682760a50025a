"""The supplies every body shares, derived in one place from its brackets and kinematics
(docs/reference/spec.md §3).

A body supplies its momentum jump ``P`` and the bracket ``W`` on the left of
its energy jump condition (and any body-specific bracket, such as the
elastica's torque ``R``), together with its :class:`Kinematics`. If the
force ``-P`` is applied by an agent moving with velocity ``V``, the power
absorbed at the discontinuity is ``A(V) = W - P·V`` (docs/reference/spec.md §3); the named
supplies are such agents: ``E`` (the mean material velocity, the paper's
Galilean-invariant form of eqs. ``energyjump``, ``energyjumpsurf``,
``energyjumpelastica``), ``W = A(0)`` and ``D`` (an agent that moves with
the discontinuity). ``A`` is the case's own agent (:data:`AGENTS`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ._jump import Jump, dot, norm


@dataclass(frozen=True)
class Kinematics:
    """The velocities a body reports with its brackets, per sample.

    ``X_t_plus``/``X_t_minus`` are the material velocities on each side (zero
    on a reservoir at rest), with their norms; ``w`` is the spatial velocity
    of the discontinuity; ``speed`` is how fast it moves through the material
    (``|s0_dot|``, or ``|V_n|`` for a sheet's line).
    """

    X_t_plus: np.ndarray
    X_t_minus: np.ndarray
    w: np.ndarray
    speed: np.ndarray
    X_t_plus_norm: np.ndarray
    X_t_minus_norm: np.ndarray
    #: an agent's velocity given as data (boosted and rotated with the state), if any
    V_agent: np.ndarray | None = None

    @classmethod
    def of(
        cls,
        *,
        X_t_plus: np.ndarray,
        X_t_minus: np.ndarray,
        w: np.ndarray,
        speed: np.ndarray,
        X_t_plus_norm: np.ndarray | None = None,
        X_t_minus_norm: np.ndarray | None = None,
        V_agent: np.ndarray | None = None,
    ) -> Kinematics:
        """The kinematics, computing the norms of the velocities unless they are known."""
        return cls(
            X_t_plus,
            X_t_minus,
            w,
            speed,
            norm(X_t_plus, X_t_plus_norm),
            norm(X_t_minus, X_t_minus_norm),
            V_agent,
        )


def absorbed(P: Jump, W: Jump, V: np.ndarray, V_size: np.ndarray, P_size: np.ndarray | None = None) -> Jump:
    """``A(V) = W - P·V``: the power absorbed at the discontinuity when the agent that applies
    ``-P`` moves with velocity ``V``; ``V_size`` is the size of ``V``'s terms (docs/reference/spec.md §5), and
    ``P_size`` is ``|P|`` when it is known already."""
    return Jump(W.value - dot(P.value, V), W.scale + norm(P.value, P_size) * V_size)


def energy(P: Jump, W: Jump, kinematics: Kinematics, P_size: np.ndarray | None = None) -> Jump:
    """``E = W - ½ P·(X_t+ + X_t-) = A(mean material velocity)``, the Galilean-invariant
    power supply (right side of eqs. ``energyjump``, ``energyjumpsurf``, ``energyjumpelastica``)."""
    k = kinematics
    mean = 0.5 * (k.X_t_plus + k.X_t_minus)
    return absorbed(P, W, mean, 0.5 * (k.X_t_plus_norm + k.X_t_minus_norm), P_size)


def dissipation(P: Jump, W: Jump, kinematics: Kinematics, P_size: np.ndarray | None = None) -> Jump:
    """``D = W - P·w = A(w)``: power absorbed by an agent that moves with the discontinuity."""
    return absorbed(P, W, kinematics.w, norm(kinematics.w), P_size)


#: who applies -P (docs/reference/spec.md §3): the material of one side, the mean material velocity, the
#: discontinuity itself, or a velocity given as data
AGENTS = ("plus", "minus", "mean", "discontinuity", "velocity")


def agent_power(
    P: Jump, W: Jump, kinematics: Kinematics, agent: str, E: Jump, D: Jump, P_size: np.ndarray | None = None
) -> Jump:
    """``A = A(V)`` for the named agent (``E`` and ``D`` are the mean and the discontinuity's)."""
    k = kinematics
    if agent == "plus":
        return absorbed(P, W, k.X_t_plus, k.X_t_plus_norm, P_size)
    if agent == "minus":
        return absorbed(P, W, k.X_t_minus, k.X_t_minus_norm, P_size)
    if agent == "velocity":
        assert k.V_agent is not None, "the agent 'velocity' comes with its V_agent"
        return absorbed(P, W, k.V_agent, norm(k.V_agent), P_size)
    return {"mean": E, "discontinuity": D}[agent]


def derive(brackets: Mapping[str, Jump], kinematics: Kinematics, agent: str = "mean") -> dict[str, Jump]:
    """Every per-sample supply: the body's brackets (P, W, ...) and E, D and A (with ``agent``)
    derived from them."""
    P, W = brackets["P"], brackets["W"]
    P_size = norm(P.value)  # once for every supply's scale
    E, D = energy(P, W, kinematics, P_size), dissipation(P, W, kinematics, P_size)
    return {**brackets, "E": E, "D": D, "A": agent_power(P, W, kinematics, agent, E, D, P_size)}


def release_rate(A: Jump, speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``G = A / speed`` where ``speed > 0`` (``|s0_dot|``, or ``|V_n|`` for a sheet): the energy
    absorbed per unit length (area) of material crossing the discontinuity. Returns
    ``(G, defined)`` (G is 0 elsewhere)."""
    defined = speed > 0
    G = np.divide(A.value, speed, out=np.zeros(np.broadcast(A.value, speed).shape), where=defined)
    return G, np.broadcast_to(defined, G.shape)


def physical_scales(
    f_plus: np.ndarray,
    f_minus: np.ndarray,
    m_plus: np.ndarray,
    m_minus: np.ndarray,
    kinematics: Kinematics,
    E_extra: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Galilean-invariant scales of ``P`` and ``E`` per sample (docs/reference/spec.md §9), from each side's
    force
    ``f`` (``sigma X_s``; a sheet's traction ``nu_a sigma^ab X_b``; the elastica's
    ``M X_tts - B X_sss + sigma X_s``) and mass flux ``m`` (``mu s0_dot``, ``mu V_n``).

    With mass conserved (``m+ = m- = m``) eq. ``momentumjump`` reads ``P = [[f]] + m [[X_t]]``, and
    the energy supply that follows from eq. ``energyjump``, ``E = W - ½ P·(X_t+ + X_t-)``, is
    exactly ``E = <f>·[[X_t]]`` (``<f>`` the mean of the sides; the kinetic terms cancel, see the
    derivation in ``docs/reference/spec.md`` §9). Every factor is invariant under ``X_t -> X_t +
    C``, unlike the sum of the norms of the frame's terms (docs/reference/spec.md §5), which grows with the
    frame's speed. The scales are the norms of these invariant terms, and for E also the
    kinetic-energy flux ``½ |m| |[[X_t]]|²`` (the power a pick-up or a landing absorbs):

        scale_P = |[[f]]| + |m| |[[X_t]]|
        scale_E = |<f>| |[[X_t]]| + ½ |m| |[[X_t]]|²  (+ ``E_extra``, a body's own invariant terms)

    For Cayley's chain (heap at rest, speed v, tension mu v²) they are 2 mu v² and mu v³.
    """
    k = kinematics
    dX_t = norm(k.X_t_plus - k.X_t_minus)
    m = 0.5 * np.abs(m_plus + m_minus)
    scale_P = norm(f_plus - f_minus) + m * dX_t
    scale_E = norm(0.5 * (f_plus + f_minus)) * dX_t + 0.5 * m * dX_t * dX_t
    if E_extra is not None:
        scale_E = scale_E + E_extra
    return {"P": scale_P, "E": scale_E}


def supply_scales(
    physical: Mapping[str, np.ndarray], kinematics: Kinematics, agent: str
) -> dict[str, np.ndarray]:
    """The physical scale of every supply from those of ``P`` and ``E`` (:func:`physical_scales`).

    ``A(V) = E + P·(<X_t> - V)`` (docs/reference/spec.md §3), so its scale is
    ``scale_E + scale_P |V - <X_t>|``, which is invariant when ``V`` moves with the data (the agents ``plus``,
    ``minus``, ``mean``,
    ``discontinuity``, or a velocity given as data); ``W = A(0)`` is not invariant, and neither
    is its scale. A body's other supplies (the elastica's ``R``) keep theirs."""
    k = kinematics
    mean = 0.5 * (k.X_t_plus + k.X_t_minus)
    sP, sE = physical["P"], physical["E"]

    def of(V: np.ndarray | None) -> np.ndarray:
        return sE + sP * (norm(mean) if V is None else norm(V - mean))

    velocity = {"plus": k.X_t_plus, "minus": k.X_t_minus, "discontinuity": k.w, "velocity": k.V_agent}
    A = sE if agent == "mean" else of(velocity[agent])
    return {**physical, "W": of(None), "D": of(k.w), "A": A}


__all__ = [
    "AGENTS",
    "Kinematics",
    "absorbed",
    "agent_power",
    "derive",
    "dissipation",
    "energy",
    "physical_scales",
    "release_rate",
    "supply_scales",
]
