"""The string body: document -> state -> residuals (SPEC §2.1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import string as k
from ..kernels._jump import Jump, norm
from ..models.string import DOCUMENT
from ._base import Body, CheckInfo, Evaluation, spatial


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


def _terms(side: StringSide, X_s_norm: np.ndarray, X_t_norm: np.ndarray):
    """(sigma, X_s, X_t, mu, |X_s|, |X_t|) of a side; a reservoir without X_s has no tension."""
    X_s = side.X_s if side.X_s is not None else _ZERO_VECTOR
    return side.sigma, X_s, side.X_t, side.mu, X_s_norm, X_t_norm


def _kinematics(side: StringSide, X_t_norm: dict, X_s_norm: dict):
    """(X_t, X_s, |X_t|, |X_s|) of a side, for the spatial velocity X_t + s0_dot X_s."""
    return side.X_t, side.X_s, X_t_norm[id(side)], X_s_norm[id(side)]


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
        CheckInfo("mass", "", "[[mu]] = 0", "mass conservation (when per-side mu is given)"),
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
        )

    @classmethod
    def evaluate(cls, state: StringState, *, checks: bool = True) -> Evaluation:
        plus, minus, s0_dot = state.plus, state.minus, state.s0_dot
        # the norms every scale is made of, computed once per side
        X_s_norm = {id(s): norm(s.X_s) if s.X_s is not None else _ZERO for s in (plus, minus)}
        X_t_norm = {id(s): norm(s.X_t) for s in (plus, minus)}
        tp = _terms(plus, X_s_norm[id(plus)], X_t_norm[id(plus)])
        tm = _terms(minus, X_s_norm[id(minus)], X_t_norm[id(minus)])
        P = k.momentum(tp, tm, s0_dot)
        W = k.energy_bracket(tp, tm, s0_dot)
        sides = [s for s in (plus, minus) if not s.reservoir]
        w_sides = [sum(k.spatial_velocity_terms(s.X_t, s.X_s, s0_dot)) for s in sides]
        w = w_sides[0] if len(w_sides) == 1 else 0.5 * (w_sides[0] + w_sides[1])
        results: dict[str, list[Jump] | str] = {}
        if checks:
            reservoir = next((n for n, s in (("plus", plus), ("minus", minus)) if s.reservoir), None)
            if reservoir:
                why = f"the {reservoir} side is a reservoir: no X, X_s"
                results["position"] = why
                results["velocity_compatibility"] = why
            else:
                results["position"] = [k.position(plus.X, minus.X)]
                results["velocity_compatibility"] = [
                    k.velocity_compatibility(
                        _kinematics(plus, X_t_norm, X_s_norm),
                        _kinematics(minus, X_t_norm, X_s_norm),
                        s0_dot,
                    )
                ]
            results["inextensibility"] = [
                k.inextensibility(s.X_s, X_s_norm[id(s)]) for s in (plus, minus) if s.X_s is not None
            ]
            results["mass"] = (
                [k.mass(plus.mu, minus.mu)] if state.mu_per_side else "no per-side mu given"
            )
        return Evaluation(
            checks=results,
            P=P,
            W=W,
            X_t_plus=plus.X_t,
            X_t_minus=minus.X_t,
            w=w,
            speed=np.abs(s0_dot),
            norms={"X_t_plus": X_t_norm[id(plus)], "X_t_minus": X_t_norm[id(minus)]},
        )
