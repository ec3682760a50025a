"""The elastica body: document -> state -> residuals (docs/reference/spec.md §2.3)."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .._types import Document
from ..formats.elastica import DOCUMENT
from ..kernels import elastica as k
from ..kernels import string
from ..kernels._jump import Jump, difference, dot, jump
from ..kernels.supplies import Kinematics, energy, physical_scales
from ..quantities import DISSIPATION, CheckInfo, R, bulk_momentum, with_supplies
from ..tolerances import ATOL, RTOL
from ._base import Body, CheckResult, Evaluation, Partial, agent_velocity, apply, bracket, sides, spatial
from .string import acceleration, free_end, no_material, void_label

#: why ``energy_smooth`` does not apply to a case with a kink
KINKED = "the tangent jumps ([[X_s]] ≠ 0): the smooth form does not apply"


@dataclass(frozen=True)
class ElasticaSide:
    """One-sided limits. Only X and X_t move under a (uniform) Galilean boost."""

    X: np.ndarray = spatial("position")
    X_s: np.ndarray = spatial()
    X_ss: np.ndarray = spatial()
    X_sss: np.ndarray = spatial()
    X_t: np.ndarray = spatial("velocity")
    X_ts: np.ndarray = spatial()
    X_tts: np.ndarray = spatial()
    sigma: np.ndarray  # type: ignore[misc]  # spatial() without a default is a required field, which mypy cannot see
    mu: np.ndarray  # type: ignore[misc]  # spatial() without a default is a required field, which mypy cannot see
    #: no material on this side (a free or driven end): the end's kinematics, nothing else
    void: bool = False
    #: a void side's end is driven by an agent (its supplies are reported, not required to vanish)
    driven: bool = False
    #: the optional field of acceleration_compatibility
    X_tt: np.ndarray | None = spatial(None, None)


@dataclass(frozen=True)
class ElasticaState:
    plus: ElasticaSide
    minus: ElasticaSide
    s0_dot: np.ndarray
    M: np.ndarray
    B: np.ndarray
    t: np.ndarray | None
    #: whether a side gave its own mu (only then is mass conservation checked)
    mu_per_side: bool
    #: the agent's velocity, when the document gives one (jump.agent)
    V_agent: np.ndarray | None = spatial("velocity", None)
    #: ∂t² s0, when the document gives it (acceleration_compatibility)
    s0_ddot: np.ndarray | None = None


_ZERO_VECTOR = np.zeros((1, 3))
_ZERO = np.zeros(1)


def _void_side(material: ElasticaSide, driven: bool) -> ElasticaSide:
    """The void side beyond a free or driven end (docs/reference/spec.md §2.1): the end's position, tangent
    and velocity (for the mean material velocity of E and the end's spatial velocity), with no
    curvature, tension, mass or tangent rates, so that every term of its brackets vanishes
    (with the shared M and B: ``M X_tts - B X_sss``, ``B X_ss + M s0_dot X_ts``), boosted or not."""
    zero = _ZERO_VECTOR
    return ElasticaSide(
        X=material.X,
        X_s=material.X_s,
        X_ss=zero,
        X_sss=zero,
        X_t=material.X_t,
        X_ts=zero,
        X_tts=zero,
        sigma=_ZERO,
        mu=_ZERO,
        void=True,
        driven=driven,
    )


def _side(doc_side: Document, mu: np.ndarray) -> ElasticaSide:
    return ElasticaSide(
        X=doc_side.X,
        X_s=doc_side.X_s,
        X_ss=doc_side.X_ss,
        X_sss=doc_side.X_sss,
        X_t=doc_side.X_t,
        X_ts=doc_side.X_ts,
        X_tts=doc_side.X_tts,
        sigma=doc_side.sigma,
        mu=doc_side.mu if doc_side.mu is not None else mu,
        X_tt=doc_side.X_tt,
    )


def _square_of(name: str) -> functools.cached_property[np.ndarray]:
    """``side.name · side.name`` per sample, computed once per side when first asked for."""

    def sq(self: _Limits) -> np.ndarray:
        v = getattr(self._side, name)
        return dot(v, v)

    sq.__name__ = f"{name}_sq"
    return functools.cached_property(sq)


def _norm_of(name: str) -> functools.cached_property[np.ndarray]:
    """``|side.name|`` per sample (the root of its square, :func:`_square_of`), computed once per
    side when first asked for."""

    def size(self: _Limits) -> np.ndarray:
        return np.sqrt(getattr(self, f"{name}_sq"))

    size.__name__ = f"{name}_norm"
    return functools.cached_property(size)


class _Limits:
    """A side's one-sided limits as the kernels take them (:func:`~._base.apply`), with the norm
    of each vector (``X_s_norm``, ..., ``X_tts_norm``) and its square (``X_s_sq``, ...)
    computed once, when a kernel first asks for it: every term ``c v`` of a side is then sized
    ``|c| |v|``, and ``X_t·X_t``, ``X_ss·X_ss``, ``X_ts·X_ts`` are formed once."""

    def __init__(self, side: ElasticaSide) -> None:
        self._side = side

    def __getattr__(self, name: str) -> Any:
        return getattr(self._side, name)

    X_s_sq = _square_of("X_s")
    X_ss_sq = _square_of("X_ss")
    X_sss_sq = _square_of("X_sss")
    X_t_sq = _square_of("X_t")
    X_ts_sq = _square_of("X_ts")
    X_tts_sq = _square_of("X_tts")
    X_s_norm = _norm_of("X_s")
    X_ss_norm = _norm_of("X_ss")
    X_sss_norm = _norm_of("X_sss")
    X_t_norm = _norm_of("X_t")
    X_ts_norm = _norm_of("X_ts")
    X_tts_norm = _norm_of("X_tts")


def _physical(
    state: ElasticaState, plus: _Limits, minus: _Limits, brackets: dict[str, Jump], kinematics: Kinematics
) -> dict[str, np.ndarray]:
    """The invariant scales of P, E and R (docs/reference/spec.md §9). Each side's force is
    ``F = M X_tts - B X_sss + sigma X_s`` (eq. ``momentumjumpelastica``), and with mass conserved
    eq. ``energyjumpelastica`` gives ``E = <F>·[[X_t]] + [[B X_ss·X_ts + ½ s0_dot (M X_ts·X_ts + B
    X_ss·X_ss)]]`` (the kinetic terms cancel as for the string); the bending bracket is made of
    invariant fields, and its terms' sizes enter the scale of E. R's terms (``B X_ss``,
    ``M s0_dot X_ts``) are invariant: R keeps the scale of its terms."""
    s0_dot, M, B = state.s0_dot, state.M, state.B

    def force(s: _Limits) -> np.ndarray:
        return M[:, None] * s.X_tts - B[:, None] * s.X_sss + s.sigma[:, None] * s.X_s

    extra = sum(
        (
            np.abs(B * dot(s.X_ss, s.X_ts)) + 0.5 * np.abs(s0_dot) * (M * s.X_ts_sq + B * s.X_ss_sq)
            for s in (plus, minus)
        ),
        start=np.zeros(1),
    )
    out = physical_scales(force(plus), force(minus), plus.mu * s0_dot, minus.mu * s0_dot, kinematics, extra)
    out["R"] = brackets["R"].scale
    return out


#: why ``tangent_rate_compatibility`` does not apply
KINKED_EVERYWHERE = "the tangent jumps ([[X_s]] ≠ 0) at every sample: no tangent rate to match"


def continuous_tangent(
    plus: ElasticaSide | _Limits,
    minus: ElasticaSide | _Limits,
    X_s_norms: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Per sample, whether ``[[X_s]] = 0`` within the default tolerances (docs/reference/spec.md §5);
    ``X_s_norms``: ``|X_s|`` of each side when they are known already."""
    if X_s_norms is None:
        kink = bracket(k.tangent, plus, minus)
    else:
        sides = zip((plus, minus), X_s_norms, strict=True)
        kink = jump(*(k.tangent(X_s=s.X_s, X_s_norm=n) for s, n in sides))
    return kink.residual <= ATOL + RTOL * kink.scale


def tangent_is_continuous(plus: ElasticaSide, minus: ElasticaSide) -> bool:
    """Whether ``[[X_s]] = 0`` at every sample, within the default tolerances (docs/reference/spec.md §5)."""
    return bool(continuous_tangent(plus, minus).all())


class Elastica(Body):
    name = "elastica"
    document = DOCUMENT
    section = "A point discontinuity in an elastica"
    supplies = with_supplies(R)
    checks = (
        CheckInfo("position", "", "[[X]] = 0", "both sides meet at the discontinuity"),
        CheckInfo(
            "velocity_compatibility",
            "compatibility",
            "[[X_t + s0_dot X_s]] = 0",
            "one spatial velocity for the discontinuity",
        ),
        CheckInfo(
            "acceleration_compatibility",
            "compatibility",
            "[[X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s]] = 0",
            "the time derivative of compatibility along s0(t): one spatial acceleration for the "
            "discontinuity (when both sides give X_tt and jump.s0_ddot is given)",
        ),
        CheckInfo("inextensibility", "", "|X_s±| - 1 = 0", "arc length is material"),
        CheckInfo(
            "inextensibility_derivatives",
            "",
            "X_s·X_ss = 0, X_s·X_ts = 0, X_s·X_tts + X_ts·X_ts = 0, X_s·X_sss + X_ss·X_ss = 0",
            "the derivatives of |X_s| = 1 on each side",
        ),
        CheckInfo(
            "tangent_rate_compatibility",
            "",
            "[[X_ts + s0_dot X_ss]] = 0 where [[X_s]] = 0",
            "the time derivative of a continuous tangent at the moving contact",
        ),
        CheckInfo(
            "mass",
            "transport",
            "[[mu]] s0_dot = 0",
            "no mass is created where material crosses (when per-side mu is given)",
        ),
        CheckInfo(
            "momentum",
            "momentumjumpelastica",
            "P = [[M X_tts - B X_sss + sigma X_s + mu s0_dot X_t]]",
            "force supply P against the declared one",
        ),
        CheckInfo(
            "torque",
            "momentumjumpelasticatorque",
            "R = [[B X_ss + M s0_dot X_ts]]",
            "torque supply R against the declared one",
        ),
        CheckInfo(
            "energy",
            "energyjumpelastica",
            "E = [[B X_ss·X_ts + F·X_t + ½ s0_dot (mu X_t·X_t + M X_ts·X_ts + B X_ss·X_ss)]]"
            " - ½ P·(X_t+ + X_t-)",
            "power supply E against the declared one",
        ),
        CheckInfo(
            "energy_smooth",
            "energyjumpelasticasmooth",
            "[[M X_tts - B X_sss]] + [[sigma]] X_s = P, "
            "[[B X_ss·X_ts]] + [[½ s0_dot (M X_ts·X_ts + B X_ss·X_ss)]] = E",
            "where [[X_s]] = 0, the simplified conditions agree with momentum and energy",
        ),
        bulk_momentum("bulkmomentumelastica", "mu X_tt - ∂s(M X_tts - B X_sss + sigma X_s)"),
        DISSIPATION,
    )

    @classmethod
    def state(cls, document: Document) -> ElasticaState:
        plus, minus = sides(document, document.params.mu, _side, _void_side)
        return ElasticaState(
            plus=plus,
            minus=minus,
            s0_dot=document.jump.s0_dot,
            M=document.params.M,
            B=document.params.B,
            t=document.jump.t,
            mu_per_side=document.plus.mu is not None or document.minus.mu is not None,
            V_agent=agent_velocity(document),
            s0_ddot=document.jump.s0_ddot,
        )

    void = staticmethod(void_label)
    boundary_equations: ClassVar[dict[str, str]] = {
        "momentum": "momentumjumpelastica",
        "torque": "momentumjumpelasticatorque",
        "energy": "energyjumpelastica",
    }

    @staticmethod
    def free_end(state: ElasticaState) -> dict[str, np.ndarray]:
        """At a free end: P, R and W vanish (the one-sided brackets of eqs.
        ``momentumjumpelastica``, ``momentumjumpelasticatorque``, ``energyjumpelastica``)."""
        return free_end(state, (("P", 3), ("R", 3), ("W", 0)))

    @classmethod
    def evaluate(cls, state: ElasticaState, *, checks: bool = True) -> Evaluation:
        plus, minus = _Limits(state.plus), _Limits(state.minus)
        params = {"s0_dot": state.s0_dot, "M": state.M, "B": state.B}
        brackets = {
            "P": bracket(k.momentum, plus, minus, **params),
            "R": bracket(k.torque, plus, minus, **params),
            "W": bracket(k.energy, plus, minus, **params),
        }
        # the values of eq. compatibility's side kernel, X_t + s0_dot X_s (its terms' sizes unused)
        s0_dot = state.s0_dot[:, None]
        w = 0.5 * ((plus.X_t + s0_dot * plus.X_s) + (minus.X_t + s0_dot * minus.X_s))
        kinematics = Kinematics.of(
            X_t_plus=plus.X_t,
            X_t_minus=minus.X_t,
            w=w,
            speed=np.abs(state.s0_dot),
            X_t_plus_norm=plus.X_t_norm,
            X_t_minus_norm=minus.X_t_norm,
            V_agent=state.V_agent,
        )
        results: dict[str, CheckResult] = {}
        if checks:
            results = cls._checks(state, plus, minus, brackets, kinematics)
        return Evaluation(results, brackets, kinematics, _physical(state, plus, minus, brackets, kinematics))

    @staticmethod
    def _checks(
        state: ElasticaState, plus: _Limits, minus: _Limits, brackets: dict[str, Jump], kinematics: Kinematics
    ) -> dict[str, CheckResult]:
        s0_dot = state.s0_dot
        lengths = plus.X_s_norm, minus.X_s_norm
        void = void_label(state)
        material = [s for s in (plus, minus) if not s.void]
        results: dict[str, CheckResult] = {
            "position": [bracket(string.position, plus, minus)],
            "velocity_compatibility": [bracket(string.spatial_velocity, plus, minus, s0_dot=s0_dot)],
            "acceleration_compatibility": acceleration(state, void),
            "inextensibility": [apply(string.inextensibility, s) for s in material],
            "inextensibility_derivatives": [
                c for s in material for c in apply(k.inextensibility_derivatives, s)
            ],
            "mass": (
                [bracket(string.mass_flux, plus, minus, s0_dot=s0_dot)]
                if state.mu_per_side or void
                else "no per-side mu given"
            ),
        }
        if void:
            why = no_material(void)
            for check_id in ("position", "velocity_compatibility", "tangent_rate_compatibility"):
                results[check_id] = why
            results["energy_smooth"] = why
            return results
        # only where the tangent is continuous does it have one rate on both sides
        smooth = continuous_tangent(plus, minus, lengths)
        rate = bracket(k.tangent_rate, plus, minus, s0_dot=s0_dot)
        results["tangent_rate_compatibility"] = Partial.where(smooth, [rate], KINKED_EVERYWHERE)
        if smooth.all():
            P, W = brackets["P"], brackets["W"]
            tangent = 0.5 * (plus.X_s + minus.X_s)
            momentum_smooth = bracket(k.momentum_smooth, plus, minus, tangent=tangent, M=state.M, B=state.B)
            energy_smooth = bracket(k.bending_energy, plus, minus, s0_dot=s0_dot, M=state.M, B=state.B)
            results["energy_smooth"] = [
                difference(momentum_smooth, P),
                difference(energy_smooth, energy(P, W, kinematics)),
            ]
        else:
            results["energy_smooth"] = KINKED
        return results


__all__ = [
    "KINKED",
    "KINKED_EVERYWHERE",
    "Elastica",
    "ElasticaSide",
    "ElasticaState",
    "continuous_tangent",
    "tangent_is_continuous",
]
