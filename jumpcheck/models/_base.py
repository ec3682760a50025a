"""Pieces shared by every body's document model.

Array fields are numpy arrays produced by :func:`jumpcheck._arrays.coerce`
(float64, finite, leading sample axis). Unknown keys are rejected everywhere so
that a misspelt field is an error rather than silently ignored.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PlainValidator, WithJsonSchema, model_validator
from pydantic_core import PydanticCustomError

from .._arrays import coerce
from ..errors import JumpcheckError

_NUMBER = {"type": "number"}


def _nested(depth: int, leaf: dict[str, Any], sizes: tuple[tuple[int, int] | None, ...]) -> dict:
    schema: dict[str, Any] = leaf
    for size in reversed(sizes[:depth]):
        schema = {"type": "array", "items": schema}
        if size is not None:
            schema["minItems"], schema["maxItems"] = size
        else:
            schema["minItems"] = 1
    return schema


def _array_schema(kind: str, positive: bool) -> dict[str, Any]:
    leaf = {"type": "number", "exclusiveMinimum": 0} if positive else _NUMBER
    one = {
        "scalar": (),
        "vector": ((2, 3),),
        "pair": ((2, 2),),
        "frame": ((2, 2), (2, 3)),
        "matrix": ((2, 2), (2, 2)),
    }[kind]
    single = _nested(len(one), leaf, one)
    many = {"type": "array", "items": single, "minItems": 1}
    return {"anyOf": [single, many], "description": f"{kind}: one value (broadcast) or N samples"}


def _validator(kind: str, positive: bool):
    def validate(value: Any) -> np.ndarray:
        try:
            arr = coerce(value, kind)
        except JumpcheckError as err:
            raise PydanticCustomError("jumpcheck", "{msg}", {"msg": err.message}) from None
        if positive and not (arr > 0).all():
            bad = np.argwhere(~(arr > 0))[0]
            where = "".join(f"[{i}]" for i in bad) if np.ndim(value) else ""
            raise PydanticCustomError(
                "jumpcheck", "{msg}", {"msg": f"{where}: must be > 0".lstrip(": ")}
            )
        return arr

    return validate


def _array(kind: str, positive: bool = False) -> Any:
    return Annotated[
        np.ndarray,
        PlainValidator(_validator(kind, positive)),
        WithJsonSchema(_array_schema(kind, positive)),
    ]


Scalar = _array("scalar")
PositiveScalar = _array("scalar", positive=True)
Vector = _array("vector")
Pair = _array("pair")
Frame = _array("frame")
Matrix = _array("matrix")


class Strict(BaseModel):
    """A block of a document: no unknown keys, numpy arrays allowed, immutable."""

    model_config = ConfigDict(extra="forbid", arbitrary_types_allowed=True, frozen=True)


class CheckTolerance(Strict):
    rtol: float | None = Field(None, ge=0, description="relative tolerance for this check")
    atol: float | None = Field(None, ge=0, description="absolute tolerance for this check")


class Tolerance(Strict):
    """``|r| <= atol + rtol * scale`` for every sample (SPEC §5)."""

    rtol: float | None = Field(None, ge=0)
    atol: float | None = Field(None, ge=0)
    checks: dict[str, CheckTolerance] = Field(
        default_factory=dict, description="per-check overrides, by check id"
    )


def _uncertainty_block(value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise PydanticCustomError(
            "jumpcheck", "{msg}", {"msg": "expected an object of field -> uncertainty"}
        )
    return dict(value)


#: ``{"X_s": δ, ...}``: the uncertainty of each named field of the same block, same shape;
#: checked against the block's fields by the document (see ``_uncertainties``)
Uncertainty = Annotated[
    dict,
    PlainValidator(_uncertainty_block),
    WithJsonSchema(
        {
            "type": "object",
            "additionalProperties": {"anyOf": [_NUMBER, {"type": "array"}]},
            "description": "per-field uncertainty (>= 0), same shape as the field",
        }
    ),
]


def _kind_of(arr: np.ndarray) -> str:
    """The array kind of a validated (coerced) field, from its stored shape."""
    if arr.ndim == 1:
        return "scalar"
    if arr.ndim == 2:
        return "pair" if arr.shape[1] == 2 else "vector"
    return "frame" if arr.shape[2] == 3 else "matrix"


class Supplies(Strict):
    """Declared concentrated supplies; the supply checks compare against them."""

    P: Vector | None = Field(None, description="force supply P (vector)")
    E: Scalar | None = Field(None, description="power supply E (scalar)")
    R: Vector | None = Field(None, description="torque supply R (elastica only)")


def _walk(model: BaseModel, prefix: str = "") -> Iterator[tuple[str, np.ndarray]]:
    for name in type(model).model_fields:
        value = getattr(model, name)
        path = f"{prefix}{name}"
        if isinstance(value, np.ndarray):
            yield path, value
        elif isinstance(value, BaseModel) and name != "tolerance":
            yield from _walk(value, path + ".")


class JumpDocumentBase(Strict):
    """The fields every jump-state document has (SPEC §6.1)."""

    #: supplies this body can declare
    SUPPLIES: ClassVar[tuple[str, ...]] = ("P", "E")

    jumpcheck: Literal[1] = Field(description="format version")
    kind: Literal["jump"]
    name: str | None = Field(None, description="case name shown in reports")
    supplies: Supplies | None = None
    tolerance: Tolerance | None = None
    extraction: dict[str, Any] | None = Field(
        None, description="how the jump states were extracted from fields (informational)"
    )

    @property
    def n_samples(self) -> int:
        return self._n

    def arrays(self) -> Iterator[tuple[str, np.ndarray]]:
        """Every array field with its dotted path."""
        return _walk(self)

    @model_validator(mode="after")
    def _consistent_samples(self) -> JumpDocumentBase:
        first: tuple[str, int] | None = None
        for path, arr in self.arrays():
            n = arr.shape[0]
            if n == 1:
                continue
            if first is None:
                first = (path, n)
            elif n != first[1]:
                raise JumpcheckError(
                    f"has {n} samples, but {first[0]} has {first[1]}", field=path
                )
        object.__setattr__(self, "_n", first[1] if first else 1)
        self._uncertainties()
        if self.supplies is not None:
            for name in ("P", "E", "R"):
                if name not in self.SUPPLIES and getattr(self.supplies, name) is not None:
                    raise JumpcheckError(
                        f"a {self.body_name()} has no {name} supply", field=f"supplies.{name}"
                    )
        return self

    def _uncertainties(self) -> None:
        """Coerce each block's ``uncertainty`` entries like the fields they belong to."""
        for label in type(self).model_fields:
            block = getattr(self, label)
            delta = getattr(block, "uncertainty", None) if isinstance(block, BaseModel) else None
            if not delta:
                continue
            for name, raw in list(delta.items()):
                path = f"{label}.uncertainty.{name}"
                value = getattr(block, name, None) if name in type(block).model_fields else None
                if not isinstance(value, np.ndarray):
                    raise JumpcheckError(
                        f"{label} has no array field {name!r} to attach an uncertainty to",
                        field=path,
                    )
                try:
                    arr = coerce(raw, _kind_of(value))
                except JumpcheckError as err:
                    index, sep, rest = err.message.partition(": ")
                    if sep and index.startswith("["):
                        raise JumpcheckError(rest, field=path + index) from None
                    raise JumpcheckError(err.message, field=path) from None
                if (arr < 0).any():
                    raise JumpcheckError("an uncertainty must be >= 0", field=path)
                if arr.shape[0] not in (1, self._n):
                    raise JumpcheckError(
                        f"has {arr.shape[0]} samples, but the document has {self._n}", field=path
                    )
                delta[name] = arr

    def uncertain(self) -> bool:
        """Whether any block carries an uncertainty (extracted data)."""
        return any(
            getattr(getattr(self, label), "uncertainty", None)
            for label in type(self).model_fields
            if isinstance(getattr(self, label), BaseModel)
        )

    @classmethod
    def body_name(cls) -> str:
        return cls.model_fields["body"].annotation.__args__[0]  # type: ignore[union-attr]
