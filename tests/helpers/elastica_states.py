"""Elastica states and documents shared by the elastica tests (seeded; not a test module)."""

from __future__ import annotations

import dataclasses

import numpy as np

from jumpcheck.bodies.elastica import ElasticaSide, ElasticaState
from tests.helpers import edited

VECTORS = ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts")
#: fields that change sign when the orientation of s is reversed
ODD_IN_S = ("X_s", "X_sss", "X_ts", "X_tts")


def random_side(rng: np.random.Generator, n: int, mu: float, **given) -> ElasticaSide:
    """Generic one-sided limits (no constraint imposed): every term is exercised."""
    fields = {name: rng.normal(size=(n, 3)) for name in VECTORS}
    fields["sigma"] = rng.normal(size=n)
    fields["mu"] = np.full(n, mu)
    fields.update(given)
    return ElasticaSide(**fields)


def random_state(
    rng: np.random.Generator, n: int = 8, *, smooth: bool = False, mu_minus: float | None = None
) -> ElasticaState:
    """A random state; ``smooth`` makes X_s and X_t continuous (the smooth form's premise)."""
    mu = float(rng.uniform(0.1, 2.0))
    minus = random_side(rng, n, mu if mu_minus is None else mu_minus)
    plus = random_side(rng, n, mu, **({"X_s": minus.X_s, "X_t": minus.X_t} if smooth else {}))
    return ElasticaState(
        plus=plus,
        minus=minus,
        s0_dot=rng.uniform(-2.0, 2.0, n),
        M=rng.uniform(0.0, 1.0, n),
        B=rng.uniform(0.0, 1.0, n),
        t=np.linspace(0.0, 1.0, n),
        mu_per_side=mu_minus is not None,
    )


def reversed_orientation(state: ElasticaState) -> ElasticaState:
    """The same state described with s -> -s: the sides swap, odd derivatives and s0_dot flip."""

    def flip(side: ElasticaSide) -> ElasticaSide:
        return dataclasses.replace(side, **{f: -getattr(side, f) for f in ODD_IN_S})

    return dataclasses.replace(state, plus=flip(state.minus), minus=flip(state.plus), s0_dot=-state.s0_dot)


#: a contact rolling along a substrate with B = 2, M = 0.01, κ = 0.5, c = s0_dot = ±0.3 (docs/reference/spec.md §3):
#: the free side (plus) curls away from the straight bonded side with X_ss+ = κ n, n = e_y; the
#: material at the contact is at rest, but the free side's tangent turns as it is laid down or
#: lifted: X_ts+ = -c κ n, X_tts+ = c² X_sss+. With B - M c² = 1.9991:
#: P = (B - Mc²) κ² X_s = 0.499775 e_x, R = (B - Mc²) κ n = 0.99955 e_y,
#: E = -½ (B - Mc²) κ² c = ∓0.07496625.
ROLLING = {
    "jumpcheck": 1,
    "kind": "jump",
    "body": "elastica",
    "name": "rolling contact",
    "params": {"mu": 0.1, "M": 0.01, "B": 2.0},
    "jump": {"s0_dot": [0.3, -0.3]},
    "plus": {
        "X": [0, 0],
        "X_s": [1, 0],
        "X_ss": [0, 0.5],
        "X_sss": [-0.25, 0],
        "X_t": [0, 0],
        "X_ts": [[0, -0.15], [0, 0.15]],
        "X_tts": [-0.0225, 0],
        "sigma": 1.0,
    },
    "minus": {
        "X": [0, 0],
        "X_s": [1, 0],
        "X_ss": [0, 0],
        "X_sss": [0, 0],
        "X_t": [0, 0],
        "X_ts": [0, 0],
        "X_tts": [0, 0],
        "sigma": 1.0,
    },
    "supplies": {"P": [0.499775, 0], "R": [0, 0.99955], "E": [-0.07496625, 0.07496625]},
}


def rolling_tree(**overrides):
    """A copy of ROLLING with ``{"plus.X_sss": value}`` overrides (DELETE removes a key)."""
    return edited(ROLLING, **overrides)
