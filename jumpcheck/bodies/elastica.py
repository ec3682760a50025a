"""The elastica body: document -> state -> residuals (SPEC §2.3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..kernels import elastica as k
from ..kernels._jump import Jump, difference
from ..kernels.supplies import energy
from ..models.elastica import DOCUMENT
from ..tolerances import ATOL, RTOL
from ._base import Body, CheckInfo, Evaluation, spatial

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
    sigma: np.ndarray
    mu: np.ndarray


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


def _side(doc_side, mu) -> ElasticaSide:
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
    )


def tangent_is_continuous(plus: ElasticaSide, minus: ElasticaSide) -> bool:
    """Whether ``[[X_s]] = 0`` at every sample, within the default tolerances (SPEC §5)."""
    kink = k.tangent(plus.X_s, minus.X_s)
    return bool((kink.residual <= ATOL + RTOL * kink.scale).all())


class Elastica(Body):
    name = "elastica"
    document = DOCUMENT
    section = "A point discontinuity in an elastica"
    supply_checks: ClassVar[dict[str, str]] = {"momentum": "P", "energy": "E", "torque": "R"}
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
            "inextensibility_derivatives",
            "",
            "X_s·X_ss = 0, X_s·X_ts = 0, X_s·X_tts + X_ts·X_ts = 0",
            "the derivatives of |X_s| = 1 on each side",
        ),
        CheckInfo("mass", "", "[[mu]] = 0", "mass conservation (when per-side mu is given)"),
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
    )

    @classmethod
    def state(cls, document) -> ElasticaState:
        mu = document.params.mu
        return ElasticaState(
            plus=_side(document.plus, mu),
            minus=_side(document.minus, mu),
            s0_dot=document.jump.s0_dot,
            M=document.params.M,
            B=document.params.B,
            t=document.jump.t,
            mu_per_side=document.plus.mu is not None or document.minus.mu is not None,
        )

    @classmethod
    def evaluate(cls, state: ElasticaState, *, checks: bool = True) -> Evaluation:
        plus, minus, s0_dot, M, B = state.plus, state.minus, state.s0_dot, state.M, state.B
        P = k.momentum(plus, minus, s0_dot, M, B)
        W = k.energy_bracket(plus, minus, s0_dot, M, B)
        R = k.torque(plus, minus, s0_dot, M, B)
        w = 0.5 * (
            sum(k.spatial_velocity_terms(plus.X_t, plus.X_s, s0_dot))
            + sum(k.spatial_velocity_terms(minus.X_t, minus.X_s, s0_dot))
        )
        results: dict[str, list[Jump] | str] = {}
        if checks:
            results["position"] = [k.position(plus.X, minus.X)]
            results["velocity_compatibility"] = [
                k.velocity_compatibility((plus.X_t, plus.X_s), (minus.X_t, minus.X_s), s0_dot)
            ]
            results["inextensibility"] = [k.inextensibility(s.X_s) for s in (plus, minus)]
            results["inextensibility_derivatives"] = [
                c
                for s in (plus, minus)
                for c in k.inextensibility_derivatives(s.X_s, s.X_ss, s.X_ts, s.X_tts)
            ]
            results["mass"] = (
                [k.mass(plus.mu, minus.mu)] if state.mu_per_side else "no per-side mu given"
            )
            if tangent_is_continuous(plus, minus):
                E = energy(P, W, plus.X_t, minus.X_t)
                results["energy_smooth"] = [
                    difference(k.momentum_smooth(plus, minus, M, B), P),
                    difference(k.energy_smooth(plus, minus, s0_dot, M, B), E),
                ]
            else:
                results["energy_smooth"] = KINKED
        return Evaluation(
            checks=results,
            P=P,
            W=W,
            X_t_plus=plus.X_t,
            X_t_minus=minus.X_t,
            w=w,
            speed=np.abs(s0_dot),
            extra={"R": R},
        )
