"""The field document (SPEC §6.2): raw simulation output on a grid of nodes and frames.

``fields.X[j, i]`` is the position of node ``s[i]`` at time ``t[j]``; one-sided
limits at the discontinuity are estimated from it by :mod:`jumpcheck.extract`.
``params`` is the body's own params block, so a field document of a body
takes exactly the parameters of that body's jump document (all of them: a
field document has no per-side alternatives).
"""

from __future__ import annotations

from functools import cache, partial
from typing import Any

from ..errors import JumpcheckError
from ._base import TOLERANCE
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
    {"reservoir": Field("bool", "a pile or heap at rest: no limits extracted", default=False)},
)


def _axis(arr, axis: int, want: int, what: str, ref: str, path: str) -> None:
    if arr.shape[axis] != want:
        raise JumpcheckError(
            f"has {arr.shape[axis]} {what} (axis {axis}), but {ref} has {want}", field=path
        )


def _finish(doc: Any, params: Block, supplies: Block) -> None:
    f = doc.fields
    m, n = f.t.shape[0], f.s.shape[0]
    for name in ("X", "X_t"):
        arr = getattr(f, name)
        if arr is not None:
            _axis(arr, 0, m, "frames", "fields.t", f"fields.{name}")
            _axis(arr, 1, n, "nodes", "fields.s", f"fields.{name}")
    if f.sigma is None:
        if f.s_sigma is not None:
            raise JumpcheckError("given without fields.sigma", field="fields.s_sigma")
        raise JumpcheckError("required: the jump conditions need the tension", field="fields.sigma")
    _axis(f.sigma, 0, m, "frames", "fields.t", "fields.sigma")
    where, ref = (f.s_sigma, "fields.s_sigma") if f.s_sigma is not None else (f.s, "fields.s")
    _axis(f.sigma, 1, where.shape[0], "points", ref, "fields.sigma")
    if doc.track is not None and doc.track.s0.shape[0] != m:
        raise JumpcheckError(
            f"has {doc.track.s0.shape[0]} entries, but fields.t has {m}", field="track.s0"
        )
    sides = {label: getattr(doc, label) for label in ("plus", "minus")}
    reservoirs = [label for label, side in sides.items() if side is not None and side.reservoir]
    if len(reservoirs) > 1:
        raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
    if reservoirs and doc.track is None:
        raise JumpcheckError(
            "required when a side is a reservoir (a heap cannot be tracked)", field="track.s0"
        )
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


@cache
def fields_block(body: str, params: Block, supplies: Block) -> Block:
    """The field document of ``body``, whose jump document's params and supplies blocks
    are ``params`` and ``supplies``."""
    return Block(
        f"{body.capitalize()}FieldsDocument",
        f"Fields of a {body} on a grid of nodes × frames (SPEC §6.2).",
        {
            "jumpcheck": Field("literal", "format version", required=True, choices=(1,)),
            "kind": Field("literal", "document kind", required=True, choices=("fields",)),
            "body": Field("literal", "the body", required=True, choices=(body,)),
            "name": Field("str", "case name shown in reports"),
            "params": Field("block", "as in the body's jump document", required=True, block=params),
            "fields": Field("block", "the fields", required=True, block=FIELDS),
            "track": Field("block", "the discontinuity's position, when known", block=TRACK),
            "plus": Field("block", "the side s > s0", block=FIELD_SIDE),
            "minus": Field("block", "the side s < s0", block=FIELD_SIDE),
            "supplies": Field("block", "declared supplies, for the jump document", block=supplies),
            "tolerance": Field("block", "tolerances, for the jump document", block=TOLERANCE),
        },
        partial(_finish, params=params, supplies=supplies),
    )


def is_fields(document: Any) -> bool:
    """Whether a validated document is a field document."""
    return getattr(document, "kind", None) == "fields"
