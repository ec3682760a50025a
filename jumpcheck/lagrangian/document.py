"""The jump-state document a model requires (``"body": "model"``), and its arrays for the kernels.

The table is built from the derivation with the same Block/Field/array
pieces as the hand-written bodies' documents (``jumpcheck.formats.string``), so
the run-time validator, the pydantic models and ``jumpcheck schema`` all work
for a model unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ..formats._base import document_block as _document_block
from ..formats._base import with_uncertainty
from ..formats._spec import Block, Field, array
from ..formats.string import JUMP
from ..quantities import R, SupplyInfo, with_supplies
from .derive import Derivation
from .model import parse_jet

_SUPERSCRIPT = {2: "²", 3: "³", 4: "⁴"}


def _power(axis: str, n: int) -> str:
    return "" if n == 0 else f"∂{axis}{_SUPERSCRIPT.get(n, '') if n > 1 else ''}"


def describe(derivation: Derivation, name: str) -> str:
    """A line of documentation for a one-sided field (``X_ts`` -> ``∂t∂s X``)."""
    model = derivation.model
    field, i, j = parse_jet(name)
    if name in model.laws:
        return model.laws[name].doc or name
    if field in model.multipliers and i + j == 0:
        return model.multipliers[field].doc or name
    base = model.fields[field].doc if field in model.fields and i + j == 0 else ""
    if base:
        return base
    return f"{_power('t', i)}{_power('s', j)} {field}".strip()


def is_vector(derivation: Derivation, name: str) -> bool:
    """Whether a one-sided field of the model is a vector (a jet of a vector field)."""
    field = parse_jet(name)[0]
    info = derivation.model.fields.get(field)
    return bool(info and info.vector)


@cache
def supply_table(derivation: Derivation) -> tuple[SupplyInfo, ...]:
    """The model's supplies, in report order: the standard ones (P, E, W, D, A, G, F_ext), the couple
    R (``torque``) when the density has second s-derivatives, and one row for each further bracket
    (a further field's supply, ``torque2`` …), each checked by the condition of its name."""
    extra = []
    for c in derivation.conditions.values():
        if not c.supply or c.name in ("momentum", "energy"):
            continue
        if c.name == "torque":
            extra.append(R)
        else:
            kind = "vector" if c.vector else "scalar"
            extra.append(SupplyInfo(c.supply, kind, "generalized force", c.description, check=c.check))
    return with_supplies(*extra)


@cache
def document_block(derivation: Derivation) -> Block:
    """The Block of a ``"body": "model"`` jump document for this model (cached)."""
    model = derivation.model
    # block names say "Model": the JSON Schema of a model named "string" defines no StringParams,
    # StringSide of its own beside the built-in string's (whose fields differ)
    prefix = f"Model{_camel(model.name)}"
    params = _params_block(derivation, prefix)
    side = _side_block(derivation, prefix)
    finish = _finisher(derivation)
    return _document_block(
        "model",
        f"A discontinuity in a body described by the model {model.name}.",
        {
            "model": Field("str", "the model's name (a built-in model, or the file given with --model)"),
            "params": Field("block", "material parameters", required=True, block=params),
            "jump": Field("block", "the discontinuity", required=True, block=JUMP),
            "plus": Field("block", "the side s > s0", required=True, block=side),
            "minus": Field("block", "the side s < s0", required=True, block=side),
        },
        finish,
        supplies=supply_table(derivation),
        name=prefix,
        who=f"the model {model.name}",
    )


def _params_block(derivation: Derivation, prefix: str) -> Block:
    """The model's parameters: vectors required, scalars required unless both sides give them."""
    model = derivation.model
    return Block(
        f"{prefix}Params",
        f"Parameters of the model {model.name}.",
        {
            p.name: array(
                "vector" if p.vector else "scalar",
                p.doc + ("" if p.vector else " (required unless both sides give it)"),
                sign=p.sign,
                required=p.vector,
            )
            for p in model.params.values()
        },
    )


def _side_block(derivation: Derivation, prefix: str) -> Block:
    """One side's limits: the reservoir flag (a model with one), the derivation's side fields,
    its optional laws' fields and a side's own value of each scalar parameter."""
    model = derivation.model
    scalar_params = [p for p in model.params.values() if not p.vector]
    side_fields: dict[str, Field] = {}
    if model.reservoir:
        side_fields["reservoir"] = Field(
            "bool", "a pile or heap at rest (only X_t and the scalars; default 0)", default=False
        )
    for name in derivation.side_fields:
        side_fields[name] = array(
            "vector" if is_vector(derivation, name) else "scalar",
            describe(derivation, name),
            required=not model.reservoir,
        )
    for name in derivation.optional_side_fields:
        law = model.laws[name]
        side_fields[name] = array(
            "scalar", f"{describe(derivation, name)}; when given, checked as {law.check}"
        )
    for p in scalar_params:
        side_fields[p.name] = array("scalar", f"this side's {p.doc or p.name}", sign=p.sign)
    return with_uncertainty(Block(f"{prefix}Side", f"One-sided limits at s0 ({model.name}).", side_fields))


def _finisher(derivation: Derivation) -> Callable[[Any], None]:
    """The run-time checks of a read document: its model's name, at most one reservoir side,
    the required side fields, and each scalar parameter given somewhere."""
    model = derivation.model
    scalar_params = [p for p in model.params.values() if not p.vector]

    def finish(doc: Any) -> None:
        named = getattr(doc, "model", None)
        if named is not None and named != model.name:
            raise JumpcheckError(
                f"the document is for the model {named!r}, not {model.name!r}", field="model"
            )
        if named is None:  # the model it was read as (the engine finds its body by this name)
            object.__setattr__(doc, "model", model.name)
        if model.reservoir and doc.plus.reservoir and doc.minus.reservoir:
            raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
        for label in ("plus", "minus"):
            s = getattr(doc, label)
            if model.reservoir and s.reservoir:
                _reservoir_side(derivation, s, label)
                continue
            for name in derivation.side_fields:
                if getattr(s, name) is None:
                    raise JumpcheckError("required field is missing", field=f"{label}.{name}")
        for p in scalar_params:
            if getattr(doc.params, p.name) is None and (
                getattr(doc.plus, p.name) is None or getattr(doc.minus, p.name) is None
            ):
                raise JumpcheckError("required unless both sides give it", field=f"params.{p.name}")

    return finish


def _reservoir_side(derivation: Derivation, side: Any, label: str) -> None:
    """A reservoir (a heap at rest) gives X_t and the scalars, which default to 0; a non-zero
    scalar such as a tension needs the tangent it acts along (as for the string body)."""
    if "X_s" not in derivation.side_fields or side.X_s is not None:
        return
    for name in derivation.side_fields:
        value = getattr(side, name, None)
        if value is not None and not is_vector(derivation, name) and (value != 0).any():
            raise JumpcheckError(f"required when a reservoir side has non-zero {name}", field=f"{label}.X_s")


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.replace("_", "-").split("-"))


def side_arrays(
    derivation: Derivation, document: Any
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """``(plus, minus, common)`` keyword arrays for the kernels, from a validated document.

    Works for a model's document and for a hand-written body's document with
    the same field names. A reservoir side's missing vectors and scalars are 0
    (as for the string body: no tension term, material at rest unless X_t is
    given); a side's own parameter overrides ``params``.
    """
    model = derivation.model
    common: dict[str, Any] = {"s0_dot": document.jump.s0_dot}
    params = {p.name: getattr(document.params, p.name, None) for p in model.params.values()}
    sides = []
    for label in ("plus", "minus"):
        s = getattr(document, label)
        out: dict[str, Any] = {}
        reservoir = bool(getattr(s, "reservoir", False))
        for name in (*derivation.side_fields, *derivation.optional_side_fields):
            value = getattr(s, name, None)
            if value is None and reservoir and name not in derivation.optional_side_fields:
                value = np.zeros((1, 3)) if is_vector(derivation, name) else np.zeros(1)
            if value is not None:
                out[name] = value
        for name, value in params.items():
            own = getattr(s, name, None)
            out[name] = own if own is not None else value
        sides.append(out)
    return sides[0], sides[1], common


def params_per_side(derivation: Derivation, document: Any) -> bool:
    """Whether a side gives its own parameters (then ``mass`` is checked)."""
    return any(
        getattr(getattr(document, label), p.name, None) is not None
        for label in ("plus", "minus")
        for p in derivation.model.params.values()
    )


__all__ = [
    "describe",
    "document_block",
    "is_vector",
    "params_per_side",
    "side_arrays",
    "supply_table",
]
