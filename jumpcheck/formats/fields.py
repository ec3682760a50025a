"""The field document (docs/reference/spec.md §6.2): raw simulation output on a grid of nodes and frames.

``fields.X[j, i]`` is the position of node ``s[i]`` at time ``t[j]``; one-sided
limits at the discontinuity are estimated from it by :mod:`jumpcheck.extraction`.
``params`` is the body's own params block, so a field document of a body
takes exactly the parameters of that body's jump document (all of them: a
field document has no per-side alternatives).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache, partial
from typing import Any

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from ._base import TOLERANCE, UNITS_DOC, VOID_FIELDS
from ._spec import Block, Field, grid

FIELDS = Block(
    "Fields",
    "The body's fields at every node and frame.",
    {
        "s": grid(1, "arc length (material coordinate) of the n nodes", required=True, increasing=True),
        "t": grid(1, "time of the m frames", required=True, increasing=True),
        "X": grid(3, "node positions, m × n × d (d = 2 or 3; planar: z = 0)", required=True),
        "X_t": grid(3, "node (material) velocities, m × n × d"),
        "sigma": grid(2, "tension, m × k, at s_sigma (default: at the nodes)"),
        "s_sigma": grid(1, "where sigma is given, k (e.g. link midpoints)", increasing=True),
    },
)

TRACK = Block(
    "Track",
    "Where the discontinuity is.",
    {"s0": grid(1, "material position of the discontinuity in each frame, m", required=True)},
)

FIELD_SIDE = Block(
    "FieldSide",
    "A side of the discontinuity.",
    {
        "reservoir": Field("bool", "a pile or heap at rest: no limits extracted", default=False),
        # a void side: the discontinuity is an end of the material (docs/reference/spec.md §2.1, §6.2)
        **VOID_FIELDS,
    },
)


def _axis(arr: np.ndarray, axis: int, want: int, what: str, ref: str, path: str) -> None:
    if arr.shape[axis] != want:
        raise JumpcheckError(f"has {arr.shape[axis]} {what} (axis {axis}), but {ref} has {want}", field=path)


#: the scalar side fields of the built-in bodies' field documents: (name, required, what it is)
TENSION = (("sigma", True, "the tension"),)


def _finish(
    doc: Any,
    params: Block,
    supplies: Block,
    scalars: tuple[tuple[str, bool, str], ...] = TENSION,
    model: str | None = None,
    reservoir: bool = True,
    void: bool = True,
) -> None:
    """The checks of a field document beyond its fields' own: its model, the shapes of the
    fields against ``t`` and ``s``, the track, the reservoir and void sides, the parameters and
    the declared supplies; then its samples (one per frame)."""
    m = doc.fields.t.shape[0]
    if model is not None:
        named = getattr(doc, "model", None)
        if named is not None and named != model:
            raise JumpcheckError(f"the document is for the model {named!r}, not {model!r}", field="model")
        if named is None:  # the model it was read as (extraction writes it into the jump document)
            object.__setattr__(doc, "model", model)
    _check_field_shapes(doc.fields, scalars)
    if doc.track is not None and doc.track.s0.shape[0] != m:
        raise JumpcheckError(f"has {doc.track.s0.shape[0]} entries, but fields.t has {m}", field="track.s0")
    _check_reservoirs(doc, model, reservoir)
    _check_voids(doc, model, void)
    for name in params.fields:
        if getattr(doc.params, name) is None:
            raise JumpcheckError("required in a field document", field=f"params.{name}")
    for name in supplies.fields:
        # a declared supply is one value for all frames, or one per frame
        value = getattr(doc.supplies, name, None) if doc.supplies is not None else None
        if value is not None and value.shape[0] not in (1, m):
            raise JumpcheckError(
                f"has {value.shape[0]} samples: give 1, or one per frame ({m})",
                field=f"supplies.{name}",
            )
    object.__setattr__(doc, "n_samples", m)


def _check_field_shapes(f: Any, scalars: tuple[tuple[str, bool, str], ...]) -> None:
    """X and X_t are (frames, nodes); each scalar field (frames, its points: ``s_<name>`` if
    given, else the nodes), and present when required."""
    m, n = f.t.shape[0], f.s.shape[0]
    for name in ("X", "X_t"):
        arr = getattr(f, name)
        if arr is not None:
            _axis(arr, 0, m, "frames", "fields.t", f"fields.{name}")
            _axis(arr, 1, n, "nodes", "fields.s", f"fields.{name}")
    for name, required, what in scalars:
        values, at = getattr(f, name), getattr(f, f"s_{name}")
        if values is None:
            if at is not None:
                raise JumpcheckError(f"given without fields.{name}", field=f"fields.s_{name}")
            if required:
                raise JumpcheckError(f"required: the jump conditions need {what}", field=f"fields.{name}")
            continue
        _axis(values, 0, m, "frames", "fields.t", f"fields.{name}")
        where, ref = (at, f"fields.s_{name}") if at is not None else (f.s, "fields.s")
        _axis(values, 1, where.shape[0], "points", ref, f"fields.{name}")


def _check_reservoirs(doc: Any, model: str | None, reservoir: bool) -> None:
    """At most one reservoir side, only where the body has them, and only with a given track."""
    sides = {label: getattr(doc, label) for label in ("plus", "minus")}
    reservoirs = [label for label, side in sides.items() if side is not None and side.reservoir]
    if reservoirs and not reservoir:
        raise JumpcheckError(
            f"the model {model} has no reservoir sides (its jump document has none)",
            field=f"{reservoirs[0]}.reservoir",
        )
    if len(reservoirs) > 1:
        raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
    if reservoirs and doc.track is None:
        raise JumpcheckError(
            "required when a side is a reservoir (a heap cannot be tracked)", field="track.s0"
        )


def _check_voids(doc: Any, model: str | None, void: bool) -> None:
    """At most one void side (docs/reference/spec.md §2.1), only where the body has them, never a
    reservoir, with material on its other side; only a void side is driven; a given track keeps
    the end on the grid (what lies beyond it on the void side is ignored)."""
    sides = {label: getattr(doc, label) for label in ("plus", "minus")}
    for label, side in sides.items():
        if side is not None and side.driven and not side.void:
            raise JumpcheckError("only a void side (void: true) is driven", field=f"{label}.driven")
    voids = [label for label, side in sides.items() if side is not None and side.void]
    if not voids:
        return
    if not void:
        raise JumpcheckError(
            f"the model {model} has no void sides (free or driven ends): its jump document has none",
            field=f"{voids[0]}.void",
        )
    if len(voids) > 1:
        raise JumpcheckError("at most one side may be void (the other is the material)", field="minus.void")
    label = voids[0]
    other = "minus" if label == "plus" else "plus"
    if sides[label].reservoir:
        raise JumpcheckError(
            "a side is a reservoir (material at rest) or void (no material), not both",
            field=f"{label}.reservoir",
        )
    if sides[other] is not None and sides[other].reservoir:
        raise JumpcheckError(
            f"the {label} side is void: the {other} side is the material whose end it is, not a reservoir",
            field=f"{other}.reservoir",
        )
    s = doc.fields.s
    if doc.track is not None:
        s0 = doc.track.s0
        # the material lies on the other side of the end: some of the grid must be there
        inside = (s0 > s[0]) & (s0 <= s[-1]) if label == "plus" else (s0 >= s[0]) & (s0 < s[-1])
        if not inside.all():
            j = int(np.flatnonzero(~inside)[0])
            raise JumpcheckError(
                f"frame {j}: the end s0 = {s0[j]:g} leaves no node of the material ({other} side) "
                f"on the grid [{s[0]:g}, {s[-1]:g}]",
                field="track.s0",
            )


def _document(
    name: str,
    doc: str,
    body: str,
    fields: Block,
    params: Block,
    supplies: Block,
    finish: Callable[[Document], None],
    model: tuple[tuple[str, Field], ...] = (),
) -> Block:
    """A field document's top-level block; ``model``: the ``model`` field of a model's."""
    return Block(
        name,
        doc,
        {
            "jumpcheck": Field("literal", "format version", required=True, choices=(1,)),
            "kind": Field("literal", "document kind", required=True, choices=("fields",)),
            "body": Field("literal", "the body", required=True, choices=(body,)),
            "name": Field("str", "case name shown in reports"),
            **dict(model),
            "params": Field("block", "as in the body's jump document", required=True, block=params),
            "fields": Field("block", "the fields", required=True, block=fields),
            "track": Field("block", "the discontinuity's position, when known", block=TRACK),
            "plus": Field("block", "the side s > s0", block=FIELD_SIDE),
            "minus": Field("block", "the side s < s0", block=FIELD_SIDE),
            "supplies": Field("block", "declared supplies, for the jump document", block=supplies),
            "tolerance": Field("block", "tolerances, for the jump document", block=TOLERANCE),
            "units": Field("units", UNITS_DOC),
            "recorder": Field(
                "info",
                "what recorded the fields (a simulator recorder: the body, whether it is "
                "extensible), informational; passed on to the extraction record",
            ),
        },
        finish,
    )


@cache
def fields_block(body: str, params: Block, supplies: Block) -> Block:
    """The field document of ``body``, whose jump document's params and supplies blocks
    are ``params`` and ``supplies``."""
    return _document(
        f"{body.capitalize()}FieldsDocument",
        f"Fields of {'an' if body[0] in 'aeiou' else 'a'} {body} on a grid of nodes × frames "
        "(docs/reference/spec.md §6.2).",
        body,
        FIELDS,
        params,
        supplies,
        partial(_finish, params=params, supplies=supplies),
    )


@cache
def model_fields_block(
    model: str,
    prefix: str,
    params: Block,
    supplies: Block,
    scalars: tuple[tuple[str, bool, str], ...],
    reservoir: bool,
    void: bool = False,
) -> Block:
    """The field document of the model ``model`` (body ``"model"``): the position's fields, and
    per scalar side field ``(name, required, what it is)`` its values ``fields.<name>`` at
    ``fields.s_<name>``; ``prefix`` names the blocks (``ModelExtensibleString``). ``reservoir``,
    ``void``: whether the model's jump document has reservoir or void sides (free and driven
    ends; a side marked so is refused otherwise)."""
    own: dict[str, Field] = {}
    for name, required, what in scalars:
        need = "; required" if required else ""
        own[name] = grid(2, f"{what}, m × k, at s_{name} (default: at the nodes){need}")
        own[f"s_{name}"] = grid(1, f"where {name} is given, k (e.g. link midpoints)", increasing=True)
    position = {k: v for k, v in FIELDS.fields.items() if k in ("s", "t", "X", "X_t")}
    fields = Block(
        f"{prefix}Fields", f"The fields of the model {model} at every node and frame.", {**position, **own}
    )
    named = Field("str", "the model's name (a built-in model, or the file given with --model)")
    finish = partial(
        _finish,
        params=params,
        supplies=supplies,
        scalars=scalars,
        model=model,
        reservoir=reservoir,
        void=void,
    )
    return _document(
        f"{prefix}FieldsDocument",
        f"Fields of a body of the model {model} on a grid of nodes × frames (docs/reference/spec.md §6.2).",
        "model",
        fields,
        params,
        supplies,
        finish,
        model=(("model", named),),
    )


def is_fields(document: Any) -> bool:
    """Whether a validated document is a field document."""
    return getattr(document, "kind", None) == "fields"


__all__ = [
    "FIELDS",
    "FIELD_SIDE",
    "TENSION",
    "TRACK",
    "fields_block",
    "is_fields",
    "model_fields_block",
]
