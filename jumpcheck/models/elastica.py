"""The elastica jump-state document (SPEC §2.3)."""

from __future__ import annotations

from ..errors import JumpcheckError
from ..quantities import R, with_supplies
from ._base import document_block, with_uncertainty
from ._spec import Block, Field, array
from .string import JUMP

#: the elastica's supplies: the standard ones and the torque R
SUPPLIES = with_supplies(R)

PARAMS = Block(
    "ElasticaParams",
    "Material parameters.",
    {
        "mu": array("scalar", "mass per length (required unless both sides give mu)", sign="positive"),
        "M": array(
            "scalar", "rotary inertia density (moment of inertia / length)", required=True, sign="nonnegative"
        ),
        "B": array("scalar", "bending modulus", required=True, sign="nonnegative"),
    },
)

SIDE = with_uncertainty(
    Block(
        "ElasticaSide",
        "One-sided limits at s0 of the midline and its derivatives.",
        {
            "X": array("vector", "position", required=True),
            "X_s": array("vector", "unit tangent dX/ds", required=True),
            "X_ss": array("vector", "d²X/ds² (curvature vector)", required=True),
            "X_sss": array("vector", "d³X/ds³", required=True),
            "X_t": array("vector", "material velocity dX/dt", required=True),
            "X_ts": array("vector", "d/dt dX/ds: rate of change of the tangent", required=True),
            "X_tts": array("vector", "d²/dt² dX/ds", required=True),
            "sigma": array("scalar", "tension (the inextensibility multiplier)", required=True),
            "mu": array("scalar", "this side's mass per length", sign="positive"),
        },
    )
)


def _finish(doc) -> None:
    if doc.params.mu is None and (doc.plus.mu is None or doc.minus.mu is None):
        raise JumpcheckError("required unless both sides give mu", field="params.mu")


DOCUMENT = document_block(
    "elastica",
    "A point discontinuity in an inextensible Euler elastica.",
    {
        "params": Field("block", "material parameters", required=True, block=PARAMS),
        "jump": Field("block", "the discontinuity (as for the string)", required=True, block=JUMP),
        "plus": Field("block", "the side s > s0", required=True, block=SIDE),
        "minus": Field("block", "the side s < s0", required=True, block=SIDE),
    },
    _finish,
    supplies=SUPPLIES,
)
