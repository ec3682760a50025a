"""Blocks shared by every body's jump-state document (docs/reference/spec.md §6.1).

Unknown keys are rejected everywhere, so a misspelt field is an error rather
than silently ignored.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from ..errors import JumpcheckError
from ..quantities import SupplyInfo
from ._spec import ARRAY_KINDS, Block, Field, array, named_vector, set_samples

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
    "|r| <= atol + rtol * scale for every sample (docs/reference/spec.md §5).",
    {
        "rtol": Field("tol", "relative tolerance (default 1e-9)"),
        "atol": Field("tol", "absolute tolerance (default 1e-12)"),
        "checks": Field("map", "per-check overrides, by check id", block=CHECK_TOLERANCE, default={}),
    },
)

#: the agent names a document may give (a velocity is given as a vector instead)
AGENT_NAMES = ("plus", "minus", "mean", "discontinuity")


#: the fields of a side that may be void: no material beyond a free or driven end (docs/reference/spec.md
#: §2.1)
VOID_FIELDS = {
    "void": Field(
        "bool",
        "no material on this side: a free end (checks boundarymomentum, boundaryenergy), or a "
        "driven one (with driven: true)",
        default=False,
    ),
    "driven": Field(
        "bool",
        "a void side's end is driven by an agent (a hand, a spool): momentum and energy give the "
        "supply it provides instead of requiring it to vanish",
        default=False,
    ),
}


def require_mu(doc: Any, void: str | None) -> None:
    """``params.mu`` is required unless every side with material (not ``void``) gives its own."""
    if doc.params.mu is None and any(
        getattr(doc, label).mu is None for label in ("plus", "minus") if label != void
    ):
        raise JumpcheckError("required unless both sides give mu", field="params.mu")


def check_void(doc: Any, names: Iterable[str]) -> str | None:
    """The void side of a document (``plus``, ``minus``) or None, after checking that at most one
    side is void, that it gives none of ``names`` (nothing lies beyond the end), that the other
    side has material (is not a reservoir), that only a void side is driven, and that the agent
    is not the void side's material (it has none)."""
    void = [label for label in ("plus", "minus") if getattr(doc, label).void]
    for label in ("plus", "minus"):
        side = getattr(doc, label)
        if side.driven and not side.void:
            raise JumpcheckError("only a void side (void: true) is driven", field=f"{label}.driven")
    if len(void) > 1:
        raise JumpcheckError("at most one side may be void (a body with material)", field="minus.void")
    if not void:
        return None
    label = void[0]
    side = getattr(doc, label)
    if getattr(side, "reservoir", False):
        raise JumpcheckError(
            "a side is a reservoir (material at rest) or void (no material), not both",
            field=f"{label}.reservoir",
        )
    other = "minus" if label == "plus" else "plus"
    if getattr(getattr(doc, other), "reservoir", False):
        raise JumpcheckError(
            f"the {label} side is void: the end needs material on the {other} side, not a reservoir",
            field=f"{other}.reservoir",
        )
    for name in (*names, "uncertainty"):
        if getattr(side, name, None) is not None:
            raise JumpcheckError(
                "a void side has no material beyond the end: give no fields but void (and driven)",
                field=f"{label}.{name}",
            )
    if isinstance(getattr(doc.jump, "agent", None), str) and doc.jump.agent == label:
        raise JumpcheckError(
            f"the {label} side is void: it has no material to move with; the end's own material is 'mean'",
            field="jump.agent",
        )
    return label


def jump_fields() -> dict[str, Field]:
    """The fields of every body's ``jump`` block about what acts there (docs/reference/spec.md §3)."""
    return {
        "agent": named_vector(
            "who applies -P: 'plus' or 'minus' (that side's material: a table, a heap, a substrate), "
            "'mean', 'discontinuity', or its velocity (boosted with the data); default the reservoir "
            "side, else 'mean'",
            AGENT_NAMES,
        ),
        "passive": Field("bool", "the discontinuity cannot create energy: check A >= 0"),
    }


def supplies_block(
    body: str, supplies: Iterable[SupplyInfo], *, name: str | None = None, who: str | None = None
) -> Block:
    """The ``supplies`` block of a body's documents: one optional field per declarable supply.
    ``name`` prefixes the block's name (default the body's, capitalized); ``who`` is the body as
    messages name it (default ``a BODY``)."""
    declarable = [s for s in supplies if s.declarable]
    names = [s.name for s in declarable]
    listed = ", ".join(names[:-1]) + f" or {names[-1]}" if len(names) > 1 else "".join(names)
    return Block(
        f"{name or body.capitalize()}Supplies",
        "Declared concentrated supplies; the supply checks compare against them.",
        {s.name: array(s.kind, s.doc, every_component=True) for s in declarable},
        hint=f"{who or 'a ' + body} declares {listed}",
    )


def with_uncertainty(block: Block) -> Block:
    """``block`` with an optional ``uncertainty`` block: δ of each of its array fields, and for
    its vectors optionally the correlation of their components' errors.

    Extracted jump states carry these (see :mod:`jumpcheck.extraction`); each δ
    has the shape of its field and is >= 0, each correlation is a 3×3 (2×2 for
    planar data) correlation matrix per sample, and the sample counts are
    checked with the rest of the document. Without a correlation the errors of
    one vector's components are taken to be as alike as can be (see
    :mod:`jumpcheck.uncertainty`).
    """
    fields = {
        name: array(f.kind, f"uncertainty of {name}", sign="nonnegative")
        for name, f in block.fields.items()
        if f.kind in ARRAY_KINDS
    }
    vectors = [name for name, f in block.fields.items() if f.kind == "vector"]
    if vectors:
        correlation = Block(
            f"{block.name}Correlation",
            f"Correlation of the errors of the components of each vector of {block.name} "
            "(a correlation matrix per sample).",
            {name: array("correlation", f"correlation of the error of {name}") for name in vectors},
        )
        fields["correlation"] = Field("block", "correlations of the vectors' errors", block=correlation)
    delta = Block(
        f"{block.name}Uncertainty",
        f"Uncertainty (>= 0, same shape) of each field of {block.name}.",
        fields,
    )
    extra = {"uncertainty": Field("block", "uncertainties of extracted limits", block=delta)}
    return Block(block.name, block.doc, {**block.fields, **extra}, block.finish)


def _uncertainties_have_fields(document: Any, block: Block) -> None:
    for label, f in block.fields.items():
        part = getattr(document, label, None)
        if f.kind != "block" or part is None or getattr(part, "uncertainty", None) is None:
            continue
        delta = part.uncertainty
        fields = f.inner.fields["uncertainty"].inner.fields
        for name, g in fields.items():
            if g.kind in ARRAY_KINDS and getattr(delta, name) is not None and getattr(part, name) is None:
                raise JumpcheckError(
                    f"an uncertainty of {label}.{name}, which is not given",
                    field=f"{label}.uncertainty.{name}",
                )
        correlation = getattr(delta, "correlation", None)
        if correlation is None:
            continue
        for name in fields["correlation"].inner.fields:
            if getattr(correlation, name) is not None and getattr(delta, name) is None:
                raise JumpcheckError(
                    f"a correlation of the error of {label}.{name}, whose uncertainty is not given",
                    field=f"{label}.uncertainty.correlation.{name}",
                )


#: the ``units`` field of every document (jumpcheck.units)
UNITS_DOC = (
    "the data's units, shown in reports and figures (nothing is converted): a system, SI, cgs or "
    "mm-g-s, or an object of base units (length, mass, time), a system and quantities' units"
)


def document_block(
    body: str,
    doc: str,
    fields: dict[str, Field],
    finish: Callable[[Any], None],
    supplies: Iterable[SupplyInfo],
    *,
    name: str | None = None,
    who: str | None = None,
) -> Block:
    """The top-level block of a body's document: the common fields, then the body's;
    ``supplies`` is the body's supply table (its declarable rows may be declared). ``name``
    prefixes the names of the block and its supplies block (default the body's, capitalized:
    ``StringDocument``), so that the JSON Schemas of different formats do not define one name
    twice; ``who`` names the body in messages (see :func:`supplies_block`)."""

    def finish_document(document: Any) -> None:
        set_samples(document, block)
        _uncertainties_have_fields(document, block)
        finish(document)

    common = {
        "jumpcheck": Field("literal", "format version", required=True, choices=(1,)),
        "kind": Field("literal", "document kind", required=True, choices=("jump",)),
        "body": Field("literal", "the body", required=True, choices=(body,)),
        "name": Field("str", "case name shown in reports"),
    }
    tail = {
        "supplies": Field(
            "block", "declared supplies", block=supplies_block(body, supplies, name=name, who=who)
        ),
        "tolerance": Field("block", "tolerances", block=TOLERANCE),
        "units": Field("units", UNITS_DOC),
        "extraction": Field("info", "how the states were extracted from fields (informational)"),
    }
    block = Block(f"{name or body.capitalize()}Document", doc, {**common, **fields, **tail}, finish_document)
    return block
