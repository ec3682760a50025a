"""The field document (SPEC §6.2): raw simulation output on a grid of nodes and frames.

``fields.X[j, i]`` is the position of node ``s[i]`` at time ``t[j]``; one-sided
limits at the discontinuity are estimated from it by :mod:`jumpcheck.extract`.
``params`` is validated by the body's own params model, so a field document of
a body accepts exactly the parameters of that body's jump document.
"""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, PlainValidator, WithJsonSchema, create_model, model_validator
from pydantic_core import PydanticCustomError

from .._arrays import _locate_non_number
from ..errors import JumpcheckError
from ._base import Strict, Supplies, Tolerance


def _fail(message: str) -> PydanticCustomError:
    return PydanticCustomError("jumpcheck", "{msg}", {"msg": message})


def _numbers(value: Any) -> np.ndarray:
    """``value`` as a finite float64 array (any shape), or a located error."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "O":
            raise _fail("object arrays are not accepted (no pickled data)")
        if value.dtype.kind not in "fiu":
            raise _fail(f"expected numbers, got an array of dtype {value.dtype}")
        arr = value
    else:
        if isinstance(value, (bool, str, dict)) or value is None:
            what = "null" if value is None else type(value).__name__
            raise _fail(f"expected an array of numbers, got {what}")
        try:
            arr = np.asarray(value)
        except ValueError:
            raise _fail("ragged array (rows of different lengths)") from None
        if arr.dtype.kind not in "fiu":
            found = _locate_non_number(value)
            raise _fail(found if found else "ragged array (rows of different lengths)")
    arr = np.asarray(arr, dtype=np.float64)
    if arr.size == 0:
        raise _fail("empty array")
    finite = np.isfinite(arr)
    if not finite.all():
        index = "".join(f"[{i}]" for i in np.argwhere(~finite)[0])
        raise _fail(f"{index}: not a finite number")
    return arr


def _grid(ndim: int, what: str, *, increasing: bool = False):
    def validate(value: Any) -> np.ndarray:
        arr = _numbers(value)
        if arr.ndim != ndim:
            shape = "×".join(map(str, arr.shape)) or "a single number"
            raise _fail(f"expected {what}, got shape {shape}")
        if ndim == 3 and arr.shape[2] not in (2, 3):
            raise _fail(f"a vector needs 2 or 3 components, got {arr.shape[2]}")
        if increasing:
            steps = np.diff(arr)
            if (steps <= 0).any():
                i = int(np.argmax(steps <= 0))
                raise _fail(f"[{i + 1}]: must be strictly increasing ({arr[i + 1]!r} after {arr[i]!r})")
        if ndim == 3 and arr.shape[2] == 2:
            arr = np.concatenate([arr, np.zeros((*arr.shape[:2], 1))], axis=2)
        return arr

    schema: dict[str, Any] = {"type": "number"}
    for _ in range(ndim):
        schema = {"type": "array", "items": schema, "minItems": 1}
    schema["description"] = what
    return Annotated[np.ndarray, PlainValidator(validate), WithJsonSchema(schema)]


Coordinate = _grid(1, "a strictly increasing list of numbers", increasing=True)
Series = _grid(1, "one number per frame")
Grid = _grid(3, "frames × nodes × components (2 or 3)")
ScalarGrid = _grid(2, "frames × points")


class Fields(Strict):
    s: Coordinate = Field(description="material coordinate (arc length) of the nodes, n")
    t: Coordinate = Field(description="time of the frames, m")
    X: Grid = Field(description="node positions, m×n×d (d = 2 or 3; planar data get z = 0)")
    X_t: Grid | None = Field(None, description="node velocities (material), m×n×d")
    sigma: ScalarGrid | None = Field(None, description="tension, m×k, at s_sigma (default: the nodes)")
    s_sigma: Coordinate | None = Field(None, description="where sigma is given, k (e.g. link midpoints)")


class Track(Strict):
    s0: Series = Field(description="material position of the discontinuity in each frame, m")


class FieldSide(Strict):
    reservoir: bool = Field(False, description="a pile or heap at rest: no limits are extracted")


class FieldsDocument(Strict):
    """Fields of one body on a node × frame grid (SPEC §6.2)."""

    jumpcheck: Literal[1] = Field(description="format version")
    kind: Literal["fields"]
    name: str | None = Field(None, description="case name shown in reports")
    fields: Fields
    track: Track | None = None
    plus: FieldSide = Field(default_factory=FieldSide, description="the side s > s0")
    minus: FieldSide = Field(default_factory=FieldSide, description="the side s < s0")
    supplies: Supplies | None = Field(None, description="declared supplies, passed to the jump document")
    tolerance: Tolerance | None = Field(None, description="tolerances, passed to the jump document")

    @property
    def n_frames(self) -> int:
        return self.fields.t.shape[0]

    @property
    def n_nodes(self) -> int:
        return self.fields.s.shape[0]

    @model_validator(mode="after")
    def _shapes(self) -> FieldsDocument:
        f = self.fields
        m, n = self.n_frames, self.n_nodes
        frames = (m, "frames", "fields.t")
        nodes = (n, "nodes", "fields.s")
        for name in ("X", "X_t"):
            arr = getattr(f, name)
            if arr is None:
                continue
            for axis, (want, what, ref) in enumerate((frames, nodes)):
                if arr.shape[axis] != want:
                    raise JumpcheckError(
                        f"has {arr.shape[axis]} {what} (axis {axis}), but {ref} has {want}",
                        field=f"fields.{name}",
                    )
        if f.X_t is not None and f.X_t.shape != f.X.shape:
            raise JumpcheckError("must have the shape of fields.X", field="fields.X_t")
        if f.sigma is not None:
            if f.sigma.shape[0] != m:
                raise JumpcheckError(
                    f"has {f.sigma.shape[0]} frames (axis 0), but fields.t has {m}",
                    field="fields.sigma",
                )
            where, ref = (f.s_sigma, "fields.s_sigma") if f.s_sigma is not None else (f.s, "fields.s")
            if f.sigma.shape[1] != where.shape[0]:
                raise JumpcheckError(
                    f"has {f.sigma.shape[1]} points (axis 1), but {ref} has {where.shape[0]}",
                    field="fields.sigma",
                )
        elif f.s_sigma is not None:
            raise JumpcheckError("given without fields.sigma", field="fields.s_sigma")
        if self.track is not None and self.track.s0.shape[0] != m:
            raise JumpcheckError(
                f"has {self.track.s0.shape[0]} entries, but fields.t has {m}", field="track.s0"
            )
        if self.plus.reservoir and self.minus.reservoir:
            raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
        if (self.plus.reservoir or self.minus.reservoir) and self.track is None:
            raise JumpcheckError(
                "required when a side is a reservoir (a heap cannot be tracked)", field="track.s0"
            )
        if f.sigma is None:
            raise JumpcheckError(
                "required: the jump conditions need the tension on each side", field="fields.sigma"
            )
        params = getattr(self, "params", None)
        for name in type(params).model_fields if params is not None else ():
            # no per-side alternatives here: the fields carry no per-side parameters
            if getattr(params, name) is None:
                raise JumpcheckError("required in a field document", field=f"params.{name}")
        return self


@functools.cache
def fields_model(body: str, params: type) -> type[FieldsDocument]:
    """The field document of ``body``, whose ``params`` block is validated by ``params``."""
    return create_model(
        f"{body.capitalize()}FieldsDocument",
        __base__=FieldsDocument,
        body=(Literal[body], Field(description="the body the fields describe")),
        params=(params, Field(description="as in the body's jump document")),
    )
