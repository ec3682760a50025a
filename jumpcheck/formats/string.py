"""The string jump-state document (docs/reference/spec.md §2.1)."""

from __future__ import annotations

from .._types import Document
from ..errors import JumpcheckError
from ..quantities import STANDARD
from ._base import VOID_FIELDS, check_void, document_block, jump_fields, require_mu, with_uncertainty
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
            "s0_ddot": array(
                "scalar", "d²s0/dt²: the discontinuity's acceleration through s (acceleration_compatibility)"
            ),
            **jump_fields(),
        },
    )
)

SIDE = with_uncertainty(
    Block(
        "StringSide",
        "One-sided limits at s0; a reservoir (pile, heap, spool) needs neither X nor X_s; a void "
        "side (no material beyond a free or driven end) gives nothing.",
        {
            "reservoir": Field("bool", "a pile or heap at rest (Cayley's chain, a table)", default=False),
            **VOID_FIELDS,
            "X": array("vector", "position"),
            "X_s": array("vector", "unit tangent dX/ds"),
            "X_t": array("vector", "material velocity (reservoir default 0)"),
            "sigma": array("scalar", "tension (reservoir default 0)"),
            "mu": array("scalar", "this side's mass per length", sign="positive"),
            "X_tt": array("vector", "material acceleration (for acceleration_compatibility)"),
            "X_ts": array("vector", "d/dt dX/ds: rate of change of the tangent (acceleration_compatibility)"),
            "X_ss": array("vector", "d²X/ds² (curvature vector; acceleration_compatibility)"),
        },
    )
)


def _finish(doc: Document) -> None:
    if doc.plus.reservoir and doc.minus.reservoir:
        raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
    void = check_void(doc, ("X", "X_s", "X_t", "sigma", "mu", "X_tt", "X_ts", "X_ss"))
    for label in ("plus", "minus"):
        side = getattr(doc, label)
        if label == void:
            continue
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
    require_mu(doc, void)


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


__all__ = [
    "DOCUMENT",
    "JUMP",
    "PARAMS",
    "SIDE",
    "SUPPLIES",
]
