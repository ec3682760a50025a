"""The elastica jump-state document (docs/reference/spec.md §2.3)."""

from __future__ import annotations

from .._types import Document
from ..errors import JumpcheckError
from ..quantities import R, with_supplies
from ._base import VOID_FIELDS, check_void, document_block, require_mu, with_uncertainty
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

#: the limits every side with material gives
REQUIRED = ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts", "sigma")

SIDE = with_uncertainty(
    Block(
        "ElasticaSide",
        "One-sided limits at s0 of the midline and its derivatives (none on a void side).",
        {
            **VOID_FIELDS,
            "X": array("vector", "position"),
            "X_s": array("vector", "unit tangent dX/ds"),
            "X_ss": array("vector", "d²X/ds² (curvature vector)"),
            "X_sss": array("vector", "d³X/ds³"),
            "X_t": array("vector", "material velocity dX/dt"),
            "X_ts": array("vector", "d/dt dX/ds: rate of change of the tangent"),
            "X_tts": array("vector", "d²/dt² dX/ds"),
            "sigma": array("scalar", "tension (the inextensibility multiplier)"),
            "mu": array("scalar", "this side's mass per length", sign="positive"),
            "X_tt": array("vector", "material acceleration (for acceleration_compatibility)"),
        },
    )
)


def _finish(doc: Document) -> None:
    void = check_void(doc, (*REQUIRED, "mu", "X_tt"))
    for label in ("plus", "minus"):
        if label == void:
            continue
        for name in REQUIRED:
            if getattr(getattr(doc, label), name) is None:
                raise JumpcheckError("required field is missing", field=f"{label}.{name}")
    require_mu(doc, void)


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


__all__ = [
    "DOCUMENT",
    "PARAMS",
    "REQUIRED",
    "SIDE",
    "SUPPLIES",
]
