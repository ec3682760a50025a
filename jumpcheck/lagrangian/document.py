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
from ..formats._base import VOID_FIELDS, check_void, with_uncertainty
from ..formats._base import document_block as _document_block
from ..formats._spec import Block, Field, array
from ..formats.string import JUMP
from ..quantities import R, SupplyInfo, with_supplies
from .derivation import Derivation
from .model import jet_name, parse_jet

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


#: the jets of acceleration_compatibility, in the order of its formula: ∂t²F, ∂t∂sF, ∂s²F, ∂sF
_ACCELERATION_JETS = ((2, 0), (1, 1), (0, 2), (0, 1))


def acceleration_checks(derivation: Derivation) -> tuple[tuple[str, str, tuple[str, ...]], ...]:
    """``(check id, field, jets)`` of each field continuous at the discontinuity (``0`` among its
    continuous orders): the time derivative of its rate compatibility along ``s = s0(t)``,
    ``[[F_tt + 2 s0_dot F_ts + s0_dot² F_ss + s0_ddot F_s]] = 0`` (docs/reference/spec.md §2.1, the
    second derivative of ``F(s0(t), t)``), a kinematic identity of every continuous field: the
    position's check is ``acceleration_compatibility``, a further field's
    ``<field>_acceleration_compatibility``. A field that may jump (no ``0`` among its orders) has
    none: its two sides need not move together. A continuous derivative (``∂s^k F``, k > 0) gets
    only its rate compatibility: its second derivative would need jets of order k + 2."""
    out = []
    for name, info in derivation.model.fields.items():
        if 0 not in info.continuous:
            continue
        check = "acceleration_compatibility" if name == "X" else f"{name}_acceleration_compatibility"
        out.append((check, name, tuple(jet_name(name, i, j) for i, j in _ACCELERATION_JETS)))
    return tuple(out)


def acceleration_side_fields(derivation: Derivation) -> tuple[str, ...]:
    """The optional side fields that only :func:`acceleration_checks` read (``X_tt`` of a string;
    ``X_ts``, ``X_ss`` when the density does not already need them)."""
    given = {*derivation.side_fields, *derivation.optional_side_fields}
    jets = (jet for _, _, names in acceleration_checks(derivation) for jet in names[:3])
    return tuple(dict.fromkeys(jet for jet in jets if jet not in given))


def _acceleration_doc(derivation: Derivation, name: str) -> str:
    field = parse_jet(name)[0]
    check = next(c for c, f, _ in acceleration_checks(derivation) if f == field)
    return f"{describe(derivation, name)} (for {check})"


def side_names(derivation: Derivation) -> tuple[str, ...]:
    """Every array field of a side: the required, the laws', the acceleration's and the scalar
    parameters (what a void side may not give)."""
    params = tuple(p.name for p in derivation.model.params.values() if not p.vector)
    return (
        *derivation.side_fields,
        *derivation.optional_side_fields,
        *acceleration_side_fields(derivation),
        *params,
    )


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
    """One side's limits: the reservoir flag (a model with one), the void and driven flags (every
    model: a free or driven end, docs/reference/spec.md §2.1), the derivation's side fields, its
    optional laws' fields, the further jets of acceleration_compatibility and a side's own value
    of each scalar parameter."""
    model = derivation.model
    scalar_params = [p for p in model.params.values() if not p.vector]
    side_fields: dict[str, Field] = {}
    if model.reservoir:
        side_fields["reservoir"] = Field(
            "bool", "a pile or heap at rest (only X_t and the scalars; default 0)", default=False
        )
    side_fields.update(VOID_FIELDS)
    # required on each side with material (a void side gives none): checked by the finisher
    for name in derivation.side_fields:
        kind = "vector" if is_vector(derivation, name) else "scalar"
        side_fields[name] = array(kind, describe(derivation, name))
    for name in derivation.optional_side_fields:
        law = model.laws[name]
        side_fields[name] = array(
            "scalar", f"{describe(derivation, name)}; when given, checked as {law.check}"
        )
    for name in acceleration_side_fields(derivation):
        kind = "vector" if is_vector(derivation, name) else "scalar"
        side_fields[name] = array(kind, _acceleration_doc(derivation, name))
    for p in scalar_params:
        side_fields[p.name] = array("scalar", f"this side's {p.doc or p.name}", sign=p.sign)
    doc = (
        f"One-sided limits at s0 ({model.name}); a void side (no material beyond a free or driven "
        "end) gives nothing."
    )
    return with_uncertainty(Block(f"{prefix}Side", doc, side_fields))


def _finisher(derivation: Derivation) -> Callable[[Any], None]:
    """The run-time checks of a read document: its model's name, at most one reservoir side, at
    most one void side that gives nothing (:func:`~jumpcheck.formats._base.check_void`, as for
    the built-in bodies), the required fields of each side with material, and each scalar
    parameter given somewhere (on the side with material, at a void end)."""
    model = derivation.model
    scalar_params = [p for p in model.params.values() if not p.vector]
    names = side_names(derivation)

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
        void = check_void(doc, names)
        material = tuple(label for label in ("plus", "minus") if label != void)
        for label in material:
            s = getattr(doc, label)
            if model.reservoir and s.reservoir:
                _reservoir_side(derivation, s, label)
                continue
            for name in derivation.side_fields:
                if getattr(s, name) is None:
                    raise JumpcheckError("required field is missing", field=f"{label}.{name}")
        for p in scalar_params:
            if getattr(doc.params, p.name) is None and any(
                getattr(getattr(doc, label), p.name) is None for label in material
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
    "acceleration_checks",
    "acceleration_side_fields",
    "describe",
    "document_block",
    "is_vector",
    "params_per_side",
    "side_arrays",
    "side_names",
    "supply_table",
]
