"""The sheet body: document -> state -> residuals (SPEC §2.2).

Each side carries its own Darboux frame ``θ = X_l/|X_l|``, ``N = X_1 × X_2/|…|``,
``ν = θ × N``. Its components ``ν^a`` (and, with a continuous metric, ``ν_a``)
are the same on both sides. The plus side is the one at ``λ0 + ε ν^a``: there
ν points into the material, while on the minus side it points away from the
material. This is the orientation the momentum and energy brackets assume
(each side's outward boundary terms, matched across the line).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import sheet as k
from ..kernels._jump import Jump, norm
from ..models.sheet import DOCUMENT
from ._base import Body, CheckInfo, Evaluation, spatial


@dataclass(frozen=True)
class SheetSide:
    X: np.ndarray = spatial("position")
    X_a: np.ndarray = spatial()
    X_t: np.ndarray = spatial("velocity")
    sigma: np.ndarray
    mu: np.ndarray
    X_ll: np.ndarray | None = spatial(None, None)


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


def _side(doc_side, mu) -> SheetSide:
    return SheetSide(
        X=doc_side.X,
        X_a=doc_side.X_a,
        X_t=doc_side.X_t,
        sigma=doc_side.sigma,
        mu=doc_side.mu if doc_side.mu is not None else mu,
        X_ll=doc_side.X_ll,
    )


def _terms(side: SheetSide, geo: k.Geometry, V_n: np.ndarray):
    """(sigma, X_a, X_t, mu, ν_a, V_n) of a side, for the momentum and energy brackets."""
    return side.sigma, side.X_a, side.X_t, side.mu, geo.nu_a, V_n


class Sheet(Body):
    name = "sheet"
    document = DOCUMENT
    section = "A line discontinuity in a sheet"
    speed_name = "|V_n|"
    checks = (
        CheckInfo("position", "xjumpsurf", "[[X]] = 0", "both sides meet on the line"),
        CheckInfo("curve_tangent", "dlxjumpsurf", "[[X_l]] = 0", "one tangent for the line"),
        CheckInfo(
            "curve_curvature",
            "d2lxjumpsurf",
            "[[X_ll]] = 0",
            "one second derivative for the line (when X_ll is given on both sides)",
        ),
        CheckInfo(
            "curve_metric", "curvemetricjumpsurf", "[[X_l·X_l]] = 0", "one curve metric"
        ),
        CheckInfo(
            "velocity_compatibility",
            "velocityjumpsurf",
            "[[X_t + lam0_dot^a X_a]] = 0",
            "one spatial velocity for the line",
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
        CheckInfo("mass", "", "[[mu √a]] = 0", "mass conservation across the line"),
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
    )

    @classmethod
    def state(cls, document) -> SheetState:
        mu = document.params.mu
        return SheetState(
            plus=_side(document.plus, mu),
            minus=_side(document.minus, mu),
            lam0_dot=document.jump.lam0_dot,
            lam0_l=document.jump.lam0_l,
            a=document.params.a,
            l=document.jump.l,
            t=document.jump.t,
        )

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
        plus, minus, lam0_dot = state.plus, state.minus, state.lam0_dot
        gp, gm = k.geometry(plus.X_a, state.lam0_l), k.geometry(minus.X_a, state.lam0_l)
        Vp, Vm = k.normal_speed(lam0_dot, gp.nu_a), k.normal_speed(lam0_dot, gm.nu_a)
        P = k.momentum(_terms(plus, gp, Vp), _terms(minus, gm, Vm))
        W = k.energy_bracket(_terms(plus, gp, Vp), _terms(minus, gm, Vm))
        w_plus = k.line_velocity_terms(plus.X_t, Vp, gp.nu).value
        w_minus = k.line_velocity_terms(minus.X_t, Vm, gm.nu).value
        results: dict[str, list[Jump] | str] = {}
        if checks:
            results = cls._checks(state, gp, gm, Vp, Vm)
        return Evaluation(
            checks=results,
            P=P,
            W=W,
            X_t_plus=plus.X_t,
            X_t_minus=minus.X_t,
            w=0.5 * (w_plus + w_minus),
            speed=0.5 * (np.abs(Vp) + np.abs(Vm)),
        )

    @staticmethod
    def _checks(state: SheetState, gp: k.Geometry, gm: k.Geometry, Vp, Vm):
        plus, minus, lam0_dot = state.plus, state.minus, state.lam0_dot
        results: dict[str, list[Jump] | str] = {
            "position": [k.position(plus.X, minus.X)],
            "curve_tangent": [k.curve_tangent(gp.X_l, gm.X_l)],
            "curve_metric": [k.curve_metric(gp.X_l, gm.X_l)],
            "velocity_compatibility": [
                k.velocity_compatibility((plus.X_t, plus.X_a), (minus.X_t, minus.X_a), lam0_dot)
            ],
            "velocity_compatibility_normal": [
                k.velocity_compatibility_normal((plus.X_t, Vp, gp.nu), (minus.X_t, Vm, gm.nu))
            ],
            "boundary_velocity": [
                k.boundary_velocity_tangential((plus.X_a, gp.X_l), (minus.X_a, gm.X_l), lam0_dot),
                k.boundary_velocity_normal((plus.X_a, gp.nu), (minus.X_a, gm.nu), lam0_dot),
            ],
            "metric": [k.metric_jump(plus.X_a, minus.X_a)]
            + (
                [k.metric_reference(s.X_a, state.a) for s in (plus, minus)]
                if state.a is not None
                else []
            ),
            "mass": [k.mass(plus.mu, plus.X_a, minus.mu, minus.X_a)],
        }
        missing = [name for name, s in (("plus", plus), ("minus", minus)) if s.X_ll is None]
        if missing:
            sides = " and ".join(missing) + " side" + "s" * (len(missing) > 1)
            why = f"X_ll is not given on the {sides}"
            results["curve_curvature"] = results["geodesic_curvature"] = why
        else:
            results["curve_curvature"] = [k.curve_curvature(plus.X_ll, minus.X_ll)]
            results["geodesic_curvature"] = [
                k.geodesic_curvature(plus.X_ll, gp.nu, minus.X_ll, gm.nu)
            ]
        return results
