"""The string jump-state document (SPEC §2.1)."""

from __future__ import annotations

from ..errors import JumpcheckError
from ..quantities import STANDARD
from ._base import document_block, jump_fields, with_uncertainty
from ._spec import Block, Field, array

#: the supplies of a string: the standard ones
SUPPLIES = STANDARD

PARAMS = Block(
    "StringParams",
    "Material parameters.",
    {"mu": array("scalar", "mass per length (required unless both sides give mu)", sign="positive")},
)

JUMP = with_uncertainty(
    Block(
        "StringJump",
        "The discontinuity.",
        {
            "s0_dot": array("scalar", "ds0/dt: speed of the discontinuity through s", required=True),
            "t": array("scalar", "time of each sample"),
            "s0": array("scalar", "material position of the discontinuity"),
            **jump_fields(),
        },
    )
)

SIDE = with_uncertainty(
    Block(
        "StringSide",
        "One-sided limits at s0; a reservoir (pile, heap, spool) needs neither X nor X_s.",
        {
            "reservoir": Field("bool", "a pile or heap at rest (Cayley's chain, a table)", default=False),
            "X": array("vector", "position"),
            "X_s": array("vector", "unit tangent dX/ds"),
            "X_t": array("vector", "material velocity (reservoir default 0)"),
            "sigma": array("scalar", "tension (reservoir default 0)"),
            "mu": array("scalar", "this side's mass per length", sign="positive"),
        },
    )
)


def _finish(doc) -> None:
    if doc.plus.reservoir and doc.minus.reservoir:
        raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
    for label in ("plus", "minus"):
        side = getattr(doc, label)
        if side.reservoir:
            if side.sigma is not None and side.X_s is None and (side.sigma != 0).any():
                raise JumpcheckError(
                    "required when a reservoir side has non-zero sigma", field=f"{label}.X_s"
                )
            continue
        for name in ("X", "X_s", "X_t", "sigma"):
            if getattr(side, name) is None:
                raise JumpcheckError(
                    "required field is missing (the side is not a reservoir)", field=f"{label}.{name}"
                )
    if doc.params.mu is None and (doc.plus.mu is None or doc.minus.mu is None):
        raise JumpcheckError("required unless both sides give mu", field="params.mu")


DOCUMENT = document_block(
    "string",
    "A point discontinuity in an inextensible string.",
    {
        "params": Field("block", "material parameters", required=True, block=PARAMS),
        "jump": Field("block", "the discontinuity", required=True, block=JUMP),
        "plus": Field("block", "the side s > s0", required=True, block=SIDE),
        "minus": Field("block", "the side s < s0", required=True, block=SIDE),
    },
    _finish,
    supplies=SUPPLIES,
)
