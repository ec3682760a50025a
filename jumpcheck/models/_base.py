"""Blocks shared by every body's jump-state document (SPEC §6.1).

Unknown keys are rejected everywhere, so a misspelt field is an error rather
than silently ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import JumpcheckError
from ._spec import Block, Field, array, set_samples

CHECK_TOLERANCE = Block(
    "CheckTolerance",
    "Tolerances for one check.",
    {
        "rtol": Field("tol", "relative tolerance for this check"),
        "atol": Field("tol", "absolute tolerance for this check"),
    },
)

TOLERANCE = Block(
    "Tolerance",
    "|r| <= atol + rtol * scale for every sample (SPEC §5).",
    {
        "rtol": Field("tol", "relative tolerance (default 1e-9)"),
        "atol": Field("tol", "absolute tolerance (default 1e-12)"),
        "checks": Field("map", "per-check overrides, by check id", block=CHECK_TOLERANCE, default={}),
    },
)

SUPPLIES = Block(
    "Supplies",
    "Declared concentrated supplies; the supply checks compare against them.",
    {
        "P": array("vector", "force supply P"),
        "E": array("scalar", "power supply E (invariant form, or the frame-dependent W)"),
        "R": array("vector", "torque supply R (elastica only)"),
    },
)


def document_block(
    body: str,
    doc: str,
    fields: dict[str, Field],
    finish: Callable[[Any], None],
    supplies: tuple[str, ...] = ("P", "E"),
) -> Block:
    """The top-level block of a body's document: the common fields, then the body's."""

    def finish_document(document: Any) -> None:
        set_samples(document, block)
        declared = getattr(document, "supplies", None)
        if declared is not None:
            for name in ("P", "E", "R"):
                if name not in supplies and getattr(declared, name) is not None:
                    raise JumpcheckError(f"a {body} has no {name} supply", field=f"supplies.{name}")
        finish(document)

    common = {
        "jumpcheck": Field("literal", "format version", required=True, choices=(1,)),
        "kind": Field("literal", "document kind", required=True, choices=("jump",)),
        "body": Field("literal", "the body", required=True, choices=(body,)),
        "name": Field("str", "case name shown in reports"),
    }
    tail = {
        "supplies": Field("block", "declared supplies", block=SUPPLIES),
        "tolerance": Field("block", "tolerances", block=TOLERANCE),
    }
    block = Block(f"{body.capitalize()}Document", doc, {**common, **fields, **tail}, finish_document)
    return block
