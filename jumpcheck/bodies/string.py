"""The string body: document -> state -> residuals (SPEC §2.1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import string as k
from ..kernels._jump import Jump, dot, norm
from ..kernels.supplies import Kinematics, physical_scales
from ..models.string import DOCUMENT
from ..quantities import DISSIPATION, CheckInfo, bulk_momentum
from ._base import Body, Evaluation, agent_velocity, apply, bracket, spatial


@dataclass(frozen=True)
class StringSide:
    X_t: np.ndarray = spatial("velocity")
    sigma: np.ndarray
    mu: np.ndarray
    X: np.ndarray | None = spatial("position", None)
    X_s: np.ndarray | None = spatial(None, None)
    reservoir: bool = False


@dataclass(frozen=True)
class StringState:
    plus: StringSide
    minus: StringSide
    s0_dot: np.ndarray
    t: np.ndarray | None
    #: whether a side gave its own mu (only then is mass conservation checked)
    mu_per_side: bool
    #: the agent's velocity, when the document gives one (jump.agent)
    V_agent: np.ndarray | None = spatial("velocity", None)


_ZERO_VECTOR = np.zeros((1, 3))
_ZERO = np.zeros(1)


def _side(doc_side, mu) -> StringSide:
    return StringSide(
        X_t=doc_side.X_t if doc_side.X_t is not None else _ZERO_VECTOR,
        sigma=doc_side.sigma if doc_side.sigma is not None else _ZERO,
        mu=doc_side.mu if doc_side.mu is not None else mu,
        X=doc_side.X,
        X_s=doc_side.X_s,
        reservoir=doc_side.reservoir,
    )


@dataclass(frozen=True)
class _Limits:
    """A side's arrays as the kernels take them, with the norms every scale is made of and
    ``X_t·X_t`` (computed once per side); a reservoir without X_s has no tension."""

    X: np.ndarray | None
    X_s: np.ndarray
    X_t: np.ndarray
    sigma: np.ndarray
    mu: np.ndarray
    X_s_norm: np.ndarray
    X_t_norm: np.ndarray
    X_t_sq: np.ndarray

    @classmethod
    def of(cls, side: StringSide) -> _Limits:
        given = side.X_s is not None
        X_t_sq = dot(side.X_t, side.X_t)
        return cls(
            X=side.X,
            X_s=side.X_s if given else _ZERO_VECTOR,
            X_t=side.X_t,
            sigma=side.sigma,
            mu=side.mu,
            X_s_norm=norm(side.X_s) if given else _ZERO,
            X_t_norm=np.sqrt(X_t_sq),
            X_t_sq=X_t_sq,
        )


class String(Body):
    name = "string"
    document = DOCUMENT
    section = "A point discontinuity in a string"
    checks = (
        CheckInfo("position", "", "[[X]] = 0", "both sides meet at the discontinuity"),
        CheckInfo(
            "velocity_compatibility",
            "compatibility",
            "[[X_t + s0_dot X_s]] = 0",
            "one spatial velocity for the discontinuity",
        ),
        CheckInfo("inextensibility", "", "|X_s±| - 1 = 0", "arc length is material"),
        CheckInfo(
            "mass",
            "transport",
            "[[mu]] s0_dot = 0",
            "no mass is created where material crosses (when per-side mu is given)",
        ),
        CheckInfo(
            "momentum",
            "momentumjump",
            "P = [[sigma X_s + mu s0_dot X_t]]",
            "force supply P against the declared one",
        ),
        CheckInfo(
            "energy",
            "energyjump",
            "E = [[sigma X_s·X_t + ½ mu s0_dot X_t·X_t]] - ½ P·(X_t+ + X_t-)",
            "power supply E against the declared one",
        ),
        bulk_momentum("bulkmomentum", "mu X_tt - ∂s(sigma X_s)"),
        DISSIPATION,
    )

    @classmethod
    def state(cls, document) -> StringState:
        mu = document.params.mu
        return StringState(
            plus=_side(document.plus, mu),
            minus=_side(document.minus, mu),
            s0_dot=document.jump.s0_dot,
            t=document.jump.t,
            mu_per_side=document.plus.mu is not None or document.minus.mu is not None,
            V_agent=agent_velocity(document),
        )

    @staticmethod
    def reservoir(state: StringState) -> str | None:
        return next((n for n, s in (("plus", state.plus), ("minus", state.minus)) if s.reservoir), None)

    @classmethod
    def evaluate(cls, state: StringState, *, checks: bool = True) -> Evaluation:
        s0_dot = state.s0_dot
        plus, minus = _Limits.of(state.plus), _Limits.of(state.minus)
        brackets = {
            "P": bracket(k.momentum, plus, minus, s0_dot=s0_dot),
            "W": bracket(k.energy, plus, minus, s0_dot=s0_dot),
        }
        # the value of eq. compatibility's side kernel, X_t + s0_dot X_s (its terms' sizes unused)
        moving = [s.X_t + s0_dot[:, None] * s.X_s for s in (state.plus, state.minus) if not s.reservoir]
        w = moving[0] if len(moving) == 1 else 0.5 * (moving[0] + moving[1])
        kinematics = Kinematics(
            plus.X_t, minus.X_t, w, np.abs(s0_dot), plus.X_t_norm, minus.X_t_norm, state.V_agent
        )
        physical = physical_scales(
            plus.sigma[:, None] * plus.X_s,
            minus.sigma[:, None] * minus.X_s,
            plus.mu * s0_dot,
            minus.mu * s0_dot,
            kinematics,
        )
        results: dict[str, list[Jump] | str] = {}
        if checks:
            results = cls._checks(state, plus, minus)
        return Evaluation(results, brackets, kinematics, physical)

    @staticmethod
    def _checks(state: StringState, plus: _Limits, minus: _Limits) -> dict[str, list[Jump] | str]:
        results: dict[str, list[Jump] | str] = {}
        reservoir = String.reservoir(state)
        if reservoir:
            why = f"the {reservoir} side is a reservoir: no X, X_s"
            results["position"] = why
            results["velocity_compatibility"] = why
        else:
            results["position"] = [bracket(k.position, plus, minus)]
            compatibility = bracket(k.spatial_velocity, plus, minus, s0_dot=state.s0_dot)
            results["velocity_compatibility"] = [compatibility]
        results["inextensibility"] = [
            apply(k.inextensibility, limits)
            for side, limits in ((state.plus, plus), (state.minus, minus))
            if side.X_s is not None
        ]
        mass = [bracket(k.mass_flux, plus, minus, s0_dot=state.s0_dot)]
        results["mass"] = mass if state.mu_per_side else "no per-side mu given"
        return results
