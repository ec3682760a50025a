"""The string body: document -> state -> residuals (docs/reference/spec.md §2.1)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .._types import Document
from ..formats.string import DOCUMENT
from ..kernels import string as k
from ..kernels._jump import Jump, dot, jump, norm
from ..kernels.supplies import Kinematics, physical_scales
from ..quantities import DISSIPATION, CheckInfo, bulk_momentum
from ._base import Body, CheckResult, Evaluation, agent_velocity, apply, bracket, sides, spatial


@dataclass(frozen=True)
class StringSide:
    X_t: np.ndarray = spatial("velocity")
    sigma: np.ndarray  # type: ignore[misc]  # spatial() without a default is a required field, which mypy cannot see
    mu: np.ndarray  # type: ignore[misc]  # spatial() without a default is a required field, which mypy cannot see
    X: np.ndarray | None = spatial("position", None)
    X_s: np.ndarray | None = spatial(None, None)
    reservoir: bool = False
    #: no material on this side (a free or driven end): the end's own kinematics, no tension or mass
    void: bool = False
    #: a void side's end is driven by an agent (its supplies are reported, not required to vanish)
    driven: bool = False
    #: the optional fields of acceleration_compatibility
    X_tt: np.ndarray | None = spatial(None, None)
    X_ts: np.ndarray | None = spatial(None, None)
    X_ss: np.ndarray | None = spatial(None, None)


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
    #: ∂t² s0, when the document gives it (acceleration_compatibility)
    s0_ddot: np.ndarray | None = None


_ZERO_VECTOR = np.zeros((1, 3))
_ZERO = np.zeros(1)


def _side(doc_side: Document, mu: np.ndarray) -> StringSide:
    return StringSide(
        X_t=doc_side.X_t if doc_side.X_t is not None else _ZERO_VECTOR,
        sigma=doc_side.sigma if doc_side.sigma is not None else _ZERO,
        mu=doc_side.mu if doc_side.mu is not None else mu,
        X=doc_side.X,
        X_s=doc_side.X_s,
        reservoir=doc_side.reservoir,
        X_tt=doc_side.X_tt,
        X_ts=doc_side.X_ts,
        X_ss=doc_side.X_ss,
    )


def void_side(material: StringSide, driven: bool = False) -> StringSide:
    """The void side beyond a free or driven end (docs/reference/spec.md §2.1): nothing there, so no tension
    and no mass (its terms of every bracket vanish, boosted or not: the brackets are then the
    material side's alone, eqs. ``boundarymomentum``, ``boundaryenergy``), with the end's own
    position, tangent and velocity, so that the mean material velocity of ``E`` and the end's
    spatial velocity ``w`` are the material side's."""
    return StringSide(
        X_t=material.X_t,
        sigma=_ZERO,
        mu=_ZERO,
        X=material.X,
        X_s=material.X_s,
        void=True,
        driven=driven,
    )


def free_end(state: Any, vanish: tuple[tuple[str, int], ...] = (("P", 3), ("W", 0))) -> dict[str, np.ndarray]:
    """At a free end (a void side that is not driven), the supplies that must vanish, as
    declarations (name -> zeros: a vector for ``3``, a scalar for ``0``); else none."""
    label = void_label(state)
    if label is None or getattr(state, label).driven:
        return {}
    return {name: np.zeros((1, 3)) if size else np.zeros(1) for name, size in vanish}


def void_label(state: Any) -> str | None:
    """The side (``plus``, ``minus``) of a state that is void, if any."""
    return next((n for n in ("plus", "minus") if getattr(state, n).void), None)


#: why a check that needs both sides does not apply at a free or driven end
def no_material(label: str) -> str:
    return f"the {label} side is void (a free or driven end): there is no material beyond the end"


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
        X_t_sq = dot(side.X_t, side.X_t)
        return cls(
            X=side.X,
            X_s=side.X_s if side.X_s is not None else _ZERO_VECTOR,
            X_t=side.X_t,
            sigma=side.sigma,
            mu=side.mu,
            X_s_norm=norm(side.X_s) if side.X_s is not None else _ZERO,
            X_t_norm=np.sqrt(X_t_sq),
            X_t_sq=X_t_sq,
        )


class String(Body):
    name = "string"
    stackable = True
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
        CheckInfo(
            "acceleration_compatibility",
            "compatibility",
            "[[X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s]] = 0",
            "the time derivative of compatibility along s0(t): one spatial acceleration for the "
            "discontinuity (when both sides give X_tt, X_ts, X_ss and jump.s0_ddot is given)",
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
    def state(cls, document: Document) -> StringState:
        plus, minus = sides(document, document.params.mu, _side, void_side)
        return StringState(
            plus=plus,
            minus=minus,
            s0_dot=document.jump.s0_dot,
            t=document.jump.t,
            mu_per_side=document.plus.mu is not None or document.minus.mu is not None,
            V_agent=agent_velocity(document),
            s0_ddot=document.jump.s0_ddot,
        )

    @staticmethod
    def reservoir(state: StringState) -> str | None:
        return next((n for n, s in (("plus", state.plus), ("minus", state.minus)) if s.reservoir), None)

    void = staticmethod(void_label)
    free_end = staticmethod(free_end)
    boundary_equations: ClassVar[dict[str, str]] = {
        "momentum": "boundarymomentum",
        "energy": "boundaryenergy",
    }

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
        results: dict[str, CheckResult] = {}
        if checks:
            results = cls._checks(state, plus, minus)
        return Evaluation(results, brackets, kinematics, physical)

    @staticmethod
    def _checks(state: StringState, plus: _Limits, minus: _Limits) -> dict[str, CheckResult]:
        results: dict[str, CheckResult] = {}
        reservoir, void = String.reservoir(state), void_label(state)
        if reservoir or void:
            why = no_material(void) if void else f"the {reservoir} side is a reservoir: no X, X_s"
            results["position"] = why
            results["velocity_compatibility"] = why
        else:
            results["position"] = [bracket(k.position, plus, minus)]
            compatibility = bracket(k.spatial_velocity, plus, minus, s0_dot=state.s0_dot)
            results["velocity_compatibility"] = [compatibility]
        results["acceleration_compatibility"] = acceleration(state, reservoir or void)
        results["inextensibility"] = [
            apply(k.inextensibility, limits)
            for side, limits in ((state.plus, plus), (state.minus, minus))
            if side.X_s is not None and not side.void
        ]
        mass = [bracket(k.mass_flux, plus, minus, s0_dot=state.s0_dot)]
        # at a void end the flux is the material side's alone: what crosses the end would leave
        # the body into nothing (a spool or nozzle that takes or gives material is a reservoir)
        results["mass"] = mass if state.mu_per_side or void else "no per-side mu given"
        return results


#: the fields acceleration_compatibility needs on each side
ACCELERATION_FIELDS = ("X_tt", "X_ts", "X_ss")


def missing_acceleration(state: Any, fields: tuple[str, ...], rate: str, value: Any) -> str | None:
    """Why ``acceleration_compatibility`` does not apply, when a side lacks one of ``fields`` or
    the jump lacks the second rate ``rate`` (``value``); None when everything is given."""
    missing = [
        f"{label}.{name}"
        for label in ("plus", "minus")
        for name in fields
        if getattr(getattr(state, label), name) is None
    ]
    if value is None:
        missing.append(f"jump.{rate}")
    if not missing:
        return None
    return f"needs {', '.join(fields)} on both sides and jump.{rate}; not given: " + ", ".join(missing)


def acceleration(state: Any, one_sided: str | None) -> list[Jump] | str:
    """``acceleration_compatibility`` of a string or elastica state: the jump of
    :func:`~jumpcheck.kernels.string.spatial_acceleration`, or why it does not apply."""
    if one_sided:
        kind = "void" if getattr(state, one_sided).void else "a reservoir"
        return f"the {one_sided} side is {kind}: there is no second side to match"
    missing = missing_acceleration(state, ACCELERATION_FIELDS, "s0_ddot", state.s0_ddot)
    if missing:
        return missing
    return [
        jump(
            *(
                apply(k.spatial_acceleration, s, s0_dot=state.s0_dot, s0_ddot=state.s0_ddot)
                for s in (state.plus, state.minus)
            )
        )
    ]


__all__ = [
    "ACCELERATION_FIELDS",
    "String",
    "StringSide",
    "StringState",
    "acceleration",
    "free_end",
    "missing_acceleration",
    "no_material",
    "void_label",
    "void_side",
]
