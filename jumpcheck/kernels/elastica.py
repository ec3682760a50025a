"""Jump conditions of an inextensible elastica (seed section "A point discontinuity
in an elastica", Lagrangian density ``elasticalagrangiandensity``).

Pure vectorized functions of one-sided limits. Vectors are ``(N, 3)``,
scalars ``(N,)`` (a leading 1 broadcasts); ``s0_dot`` is ∂t s0, ``M`` the
rotary inertia density and ``B`` the bending modulus. A *side* is any object
with the attributes of :class:`Side`. The conditions shared with the string
(position, velocity compatibility, ``|X_s| = 1``, mass) are the string's own
kernels, re-exported here.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ._jump import Jump, dot, jump, norm
from .string import energy_terms as _string_energy_terms
from .string import (
    inextensibility,
    mass,
    position,
    spatial_velocity_terms,
    velocity_compatibility,
)
from .string import momentum_terms as _string_momentum_terms

__all__ = [
    "Side",
    "energy_bracket",
    "energy_smooth",
    "energy_terms",
    "inextensibility",
    "inextensibility_derivatives",
    "mass",
    "momentum",
    "momentum_smooth",
    "momentum_terms",
    "position",
    "spatial_velocity_terms",
    "tangent",
    "torque",
    "torque_terms",
    "velocity_compatibility",
]


class Side(Protocol):
    """One-sided limits at s0 that the elastica's conditions involve."""

    X_s: np.ndarray
    X_ss: np.ndarray
    X_sss: np.ndarray
    X_t: np.ndarray
    X_ts: np.ndarray
    X_tts: np.ndarray
    sigma: np.ndarray
    mu: np.ndarray


def tangent(X_s_plus: np.ndarray, X_s_minus: np.ndarray) -> Jump:
    """``[[X_s]]``: whether the tangent is continuous (the smooth form's premise)."""
    return jump((X_s_plus,), (X_s_minus,))


def inextensibility_derivatives(X_s, X_ss, X_ts, X_tts) -> list[Jump]:
    """Derivatives of ``X_s·X_s = 1`` on one side: ∂s, ∂t and ∂t² of it, halved.

    ``X_s·X_ss = 0``, ``X_s·X_ts = 0`` and ``X_s·X_tts + X_ts·X_ts = 0`` (the
    identity the seed uses after eq. ``energyjumpelastica``). A dot product
    ``a·b`` is scaled by ``|a| |b|``, its largest possible size.
    """
    return [
        Jump(dot(X_s, X_ss), norm(X_s) * norm(X_ss)),
        Jump(dot(X_s, X_ts), norm(X_s) * norm(X_ts)),
        Jump(dot(X_s, X_tts) + dot(X_ts, X_ts), norm(X_s) * norm(X_tts) + dot(X_ts, X_ts)),
    ]


def momentum_terms(side: Side, s0_dot, M, B):
    """One side of eq. ``momentumjumpelastica``: ``F + mu s0_dot X_t``,
    ``F = M X_tts - B X_sss + sigma X_s``.
    """
    return (
        *_string_momentum_terms(side.sigma, side.X_s, side.X_t, side.mu, s0_dot),
        M[:, None] * side.X_tts,
        -B[:, None] * side.X_sss,
    )


def momentum(plus: Side, minus: Side, s0_dot, M, B) -> Jump:
    """Eq. ``momentumjumpelastica``: ``P = [[M X_tts - B X_sss + sigma X_s + mu s0_dot X_t]]``."""
    return jump(momentum_terms(plus, s0_dot, M, B), momentum_terms(minus, s0_dot, M, B))


def torque_terms(side: Side, s0_dot, M, B):
    """One side of eq. ``momentumjumpelasticatorque``: ``B X_ss + M s0_dot X_ts``."""
    return B[:, None] * side.X_ss, (M * s0_dot)[:, None] * side.X_ts


def torque(plus: Side, minus: Side, s0_dot, M, B) -> Jump:
    """Eq. ``momentumjumpelasticatorque``: ``R = [[B X_ss + M s0_dot X_ts]]``."""
    return jump(torque_terms(plus, s0_dot, M, B), torque_terms(minus, s0_dot, M, B))


def _bending_energy_terms(side: Side, s0_dot, M, B):
    """``B X_ss·X_ts + ½ s0_dot (M X_ts·X_ts + B X_ss·X_ss)``: the terms of the smooth form."""
    return (
        B * dot(side.X_ss, side.X_ts),
        0.5 * M * s0_dot * dot(side.X_ts, side.X_ts),
        0.5 * B * s0_dot * dot(side.X_ss, side.X_ss),
    )


def energy_terms(side: Side, s0_dot, M, B):
    """One side of the bracket of eq. ``energyjumpelastica``:
    ``B X_ss·X_ts + F·X_t + ½ s0_dot (mu X_t·X_t + M X_ts·X_ts + B X_ss·X_ss)``.
    """
    return (
        *_string_energy_terms(side.sigma, side.X_s, side.X_t, side.mu, s0_dot),
        M * dot(side.X_tts, side.X_t),
        -B * dot(side.X_sss, side.X_t),
        *_bending_energy_terms(side, s0_dot, M, B),
    )


def energy_bracket(plus: Side, minus: Side, s0_dot, M, B) -> Jump:
    """Left side of eq. ``energyjumpelastica``, ``W = E + ½ P·(X_t+ + X_t-)``.

    See :func:`jumpcheck.kernels.supplies.energy` for E.
    """
    return jump(energy_terms(plus, s0_dot, M, B), energy_terms(minus, s0_dot, M, B))


def momentum_smooth(plus: Side, minus: Side, M, B) -> Jump:
    """The smooth-tangent form of eq. ``momentumjumpelastica`` (the first of the
    three equations ending in ``energyjumpelasticasmooth``):
    ``P = [[M X_tts - B X_sss]] + [[sigma]] X_s``.

    ``X_s`` is the mean of the sides (they agree where the form applies).
    """
    X_s = 0.5 * (plus.X_s + minus.X_s)

    def terms(side: Side):
        return M[:, None] * side.X_tts, -B[:, None] * side.X_sss, side.sigma[:, None] * X_s

    return jump(terms(plus), terms(minus))


def energy_smooth(plus: Side, minus: Side, s0_dot, M, B) -> Jump:
    """Eq. ``energyjumpelasticasmooth``:
    ``E = [[B X_ss·X_ts]] + [[½ s0_dot (M X_ts·X_ts + B X_ss·X_ss)]]``.
    """
    return jump(
        _bending_energy_terms(plus, s0_dot, M, B), _bending_energy_terms(minus, s0_dot, M, B)
    )
