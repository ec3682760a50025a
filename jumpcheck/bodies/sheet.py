"""The sheet body: document -> state -> residuals (docs/reference/spec.md §2.2).

Each side carries its own Darboux frame ``θ = X_l/|X_l|``, ``N = X_1 × X_2/|…|``,
``ν = θ × N``. Its components ``ν^a`` (and, with a continuous metric, ``ν_a``)
are the same on both sides. The plus side is the one at ``λ0 + ε ν^a``: there
ν points into the material, while on the minus side it points away from the
material. This is the orientation the momentum and energy brackets assume
(each side's outward boundary terms, matched across the line).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._types import Document
from ..formats.sheet import DOCUMENT
from ..kernels import sheet as k
from ..kernels._jump import Jump, jump, norm
from ..kernels.supplies import Kinematics, physical_scales
from ..quantities import DISSIPATION, CheckInfo
from ._base import Body, CheckResult, Evaluation, agent_velocity, apply, bracket, sides, spatial
from .string import free_end, missing_acceleration, no_material, void_label


@dataclass(frozen=True)
class SheetSide:
    X: np.ndarray = spatial("position")
    X_a: np.ndarray = spatial()
    X_t: np.ndarray = spatial("velocity")
    sigma: np.ndarray  # type: ignore[misc]  # spatial() without a default is a required field, which mypy cannot see
    mu: np.ndarray  # type: ignore[misc]  # spatial() without a default is a required field, which mypy cannot see
    X_ll: np.ndarray | None = spatial(None, None)
    #: the optional fields of acceleration_compatibility: ∂t²X, ∂t∂aX, ∂a∂bX
    X_tt: np.ndarray | None = spatial(None, None)
    X_ta: np.ndarray | None = spatial(None, None)
    X_ab: np.ndarray | None = spatial(None, None)
    #: no material on this side (a free edge): the edge's kinematics and frame, nothing else
    void: bool = False
    #: a void side's edge is driven by an agent (its supplies are reported, not required to vanish)
    driven: bool = False


def _void_side(material: SheetSide, driven: bool) -> SheetSide:
    """The void side beyond a free or driven edge (docs/reference/spec.md §2.1, eqs. ``boundarymomentumsurf``,
    ``boundaryenergysurf``): the edge's position, tangents and velocity (so ν, V_n, the mean
    material velocity of E and the line's spatial velocity are the material side's), with no
    stress and no mass, so that its terms of every bracket vanish, boosted or not."""
    return SheetSide(
        X=material.X,
        X_a=material.X_a,
        X_t=material.X_t,
        sigma=np.zeros((1, 2, 2)),
        mu=np.zeros(1),
        void=True,
        driven=driven,
    )


@dataclass(frozen=True)
class SheetState:
    plus: SheetSide
    minus: SheetSide
    lam0_dot: np.ndarray
    lam0_l: np.ndarray
    #: reference metric a_ab, when the document gives one
    a: np.ndarray | None
    l: np.ndarray | None
    t: np.ndarray | None
    #: the agent's velocity, when the document gives one (jump.agent)
    V_agent: np.ndarray | None = spatial("velocity", None)
    #: ∂t²λ0^a at fixed l, when the document gives it (acceleration_compatibility)
    lam0_ddot: np.ndarray | None = None


def _side(doc_side: Document, mu: np.ndarray) -> SheetSide:
    return SheetSide(
        X=doc_side.X,
        X_a=doc_side.X_a,
        X_t=doc_side.X_t,
        sigma=doc_side.sigma,
        mu=doc_side.mu if doc_side.mu is not None else mu,
        X_ll=doc_side.X_ll,
        X_tt=doc_side.X_tt,
        X_ta=doc_side.X_ta,
        X_ab=doc_side.X_ab,
    )


@dataclass(frozen=True)
class _Limits:
    """A side's arrays and its Darboux frame, as the kernels take them."""

    X: np.ndarray
    X_a: np.ndarray
    X_t: np.ndarray
    sigma: np.ndarray
    mu: np.ndarray
    X_ll: np.ndarray | None
    #: the side's geometry at the line, and the normal speed V_n = lam0_dot^a nu_a
    X_l: np.ndarray
    nu: np.ndarray
    nu_a: np.ndarray
    V_n: np.ndarray

    @classmethod
    def of(cls, side: SheetSide, lam0_dot: np.ndarray, lam0_l: np.ndarray) -> _Limits:
        geo = k.geometry(X_a=side.X_a, lam0_l=lam0_l)
        return cls(
            side.X,
            side.X_a,
            side.X_t,
            side.sigma,
            side.mu,
            side.X_ll,
            geo.X_l,
            geo.nu,
            geo.nu_a,
            k.normal_speed(lam0_dot=lam0_dot, nu_a=geo.nu_a),
        )


#: the fields acceleration_compatibility needs on each side
ACCELERATION_FIELDS = ("X_tt", "X_ta", "X_ab")


def _acceleration(state: SheetState) -> list[Jump] | str:
    """``acceleration_compatibility``: the jump of :func:`~jumpcheck.kernels.sheet.spatial_acceleration`,
    or why it does not apply."""
    void = void_label(state)
    if void:
        return no_material(void).replace("end", "edge")
    missing = missing_acceleration(state, ACCELERATION_FIELDS, "lam0_ddot", state.lam0_ddot)
    if missing:
        return missing
    return [
        bracket(
            k.spatial_acceleration,
            state.plus,
            state.minus,
            lam0_dot=state.lam0_dot,
            lam0_ddot=state.lam0_ddot,
        )
    ]


class Sheet(Body):
    name = "sheet"
    stackable = True
    document = DOCUMENT
    section = "A line discontinuity in a sheet"
    checks = (
        CheckInfo("position", "xjumpsurf", "[[X]] = 0", "both sides meet on the line"),
        CheckInfo("curve_tangent", "dlxjumpsurf", "[[X_l]] = 0", "one tangent for the line"),
        CheckInfo(
            "curve_curvature",
            "d2lxjumpsurf",
            "[[X_ll]] = 0",
            "one second derivative for the line (when X_ll is given on both sides)",
        ),
        CheckInfo("curve_metric", "curvemetricjumpsurf", "[[X_l·X_l]] = 0", "one curve metric"),
        CheckInfo(
            "velocity_compatibility",
            "velocityjumpsurf",
            "[[X_t + lam0_dot^a X_a]] = 0",
            "one spatial velocity for the line",
        ),
        CheckInfo(
            "acceleration_compatibility",
            "velocityjumpsurf",
            "[[X_tt + 2 lam0_dot^a X_ta + lam0_dot^a lam0_dot^b X_ab + lam0_ddot^a X_a]] = 0",
            "the time derivative of velocityjumpsurf along λ0(l, t): one spatial acceleration for "
            "the line (when both sides give X_tt, X_ta, X_ab and jump.lam0_ddot is given)",
        ),
        CheckInfo(
            "velocity_compatibility_normal",
            "velocityjumpsurf2",
            "[[X_t + V_n ν]] = 0",
            "Hadamard compatibility with the tangent normal ν",
        ),
        CheckInfo(
            "boundary_velocity",
            "velocityprojtanjumpsurf, velocityprojnormjumpsurf",
            "[[lam0_dot^a X_a·X_l]] = 0, [[lam0_dot^a X_a·ν]] = 0",
            "the line's velocity through the material, along θ and along ν",
        ),
        CheckInfo(
            "geodesic_curvature",
            "geodesicjumpsurf",
            "[[X_ll·ν]] = 0",
            "one geodesic curvature (when X_ll is given on both sides)",
        ),
        CheckInfo(
            "metric",
            "",
            "[[a_ab]] = 0; a± - a = 0 when params.a is given",
            "C¹-foldability: the surface metric does not jump",
        ),
        CheckInfo(
            "mass",
            "transport",
            "[[mu V_n |X_l|]] = 0",
            "no mass is created where material crosses the line (flux form)",
        ),
        CheckInfo(
            "momentum",
            "momentumjumpsurf",
            "P = [[nu_a sigma^ab X_b + mu V_n X_t]]",
            "force supply P (per length of line) against the declared one",
        ),
        CheckInfo(
            "energy",
            "energyjumpsurf",
            "E = [[nu_a sigma^ab X_b·X_t + ½ mu V_n X_t·X_t]] - ½ P·(X_t+ + X_t-)",
            "power supply E (per length of line) against the declared one",
        ),
        DISSIPATION,
    )

    @classmethod
    def state(cls, document: Document) -> SheetState:
        mu = document.params.mu
        plus, minus = sides(document, mu, _side, _void_side)
        return SheetState(
            plus=plus,
            minus=minus,
            lam0_dot=document.jump.lam0_dot,
            lam0_l=document.jump.lam0_l,
            a=document.params.a,
            l=document.jump.l,
            t=document.jump.t,
            V_agent=agent_velocity(document),
            lam0_ddot=document.jump.lam0_ddot,
        )

    void = staticmethod(void_label)
    free_end = staticmethod(free_end)
    boundary_equations: ClassVar[dict[str, str]] = {
        "momentum": "boundarymomentumsurf",
        "energy": "boundaryenergysurf",
    }

    @staticmethod
    def line_element(state: SheetState) -> tuple[np.ndarray, np.ndarray] | None:
        """``(l, dS/dl)`` with ``dS/dl = |X_l|`` (the mean of the two sides), when l is given."""
        if state.l is None:
            return None
        X_l_plus = k.contract(state.lam0_l, state.plus.X_a)
        X_l_minus = k.contract(state.lam0_l, state.minus.X_a)
        return state.l, 0.5 * (norm(X_l_plus) + norm(X_l_minus))

    @classmethod
    def evaluate(cls, state: SheetState, *, checks: bool = True) -> Evaluation:
        plus = _Limits.of(state.plus, state.lam0_dot, state.lam0_l)
        minus = _Limits.of(state.minus, state.lam0_dot, state.lam0_l)
        brackets = {"P": bracket(k.momentum, plus, minus), "W": bracket(k.energy, plus, minus)}
        w_plus, w_minus = apply(k.line_velocity, plus).value, apply(k.line_velocity, minus).value
        kinematics = Kinematics.of(
            X_t_plus=plus.X_t,
            X_t_minus=minus.X_t,
            w=0.5 * (w_plus + w_minus),
            speed=0.5 * (np.abs(plus.V_n) + np.abs(minus.V_n)),
            V_agent=state.V_agent,
        )
        physical = physical_scales(
            apply(k.traction, plus).value,
            apply(k.traction, minus).value,
            plus.mu * plus.V_n,
            minus.mu * minus.V_n,
            kinematics,
        )
        results: dict[str, CheckResult] = {}
        if checks:
            results = cls._checks(state, plus, minus)
        return Evaluation(results, brackets, kinematics, physical)

    @staticmethod
    def _checks(state: SheetState, plus: _Limits, minus: _Limits) -> dict[str, CheckResult]:
        lam0_dot = state.lam0_dot
        results: dict[str, CheckResult] = {
            "position": [bracket(k.position, plus, minus)],
            "curve_tangent": [bracket(k.curve_tangent, plus, minus)],
            "curve_metric": [bracket(k.curve_metric, plus, minus)],
            "velocity_compatibility": [bracket(k.spatial_velocity, plus, minus, lam0_dot=lam0_dot)],
            "velocity_compatibility_normal": [bracket(k.line_velocity, plus, minus)],
            "boundary_velocity": [
                jump(
                    apply(k.boundary_velocity, plus, lam0_dot=lam0_dot, direction=plus.X_l),
                    apply(k.boundary_velocity, minus, lam0_dot=lam0_dot, direction=minus.X_l),
                ),
                jump(
                    apply(k.boundary_velocity, plus, lam0_dot=lam0_dot, direction=plus.nu),
                    apply(k.boundary_velocity, minus, lam0_dot=lam0_dot, direction=minus.nu),
                ),
            ],
            "metric": [bracket(k.metric_side, plus, minus)]
            + ([] if state.a is None else [apply(k.metric_reference, s, a=state.a) for s in (plus, minus)]),
            "mass": [bracket(k.mass_flux, plus, minus)],
            "acceleration_compatibility": _acceleration(state),
        }
        void = void_label(state)
        if void:  # a free edge: only what one side's limits say applies
            why = no_material(void).replace("end", "edge")
            for check_id in results:
                if check_id != "mass":
                    results[check_id] = why
            material = minus if void == "plus" else plus
            if state.a is not None:
                results["metric"] = [apply(k.metric_reference, material, a=state.a)]
            results["curve_curvature"] = results["geodesic_curvature"] = why
            return results
        missing = [name for name, s in (("plus", plus), ("minus", minus)) if s.X_ll is None]
        if missing:
            sides = " and ".join(missing) + " side" + "s" * (len(missing) > 1)
            why = f"X_ll is not given on the {sides}"
            results["curve_curvature"] = results["geodesic_curvature"] = why
        else:
            results["curve_curvature"] = [bracket(k.curve_curvature, plus, minus)]
            results["geodesic_curvature"] = [bracket(k.geodesic_curvature, plus, minus)]
        return results


__all__ = [
    "Sheet",
    "SheetSide",
    "SheetState",
]
