"""Document formats as data: one table of fields per block.

The same table drives two validators that must agree:

- :func:`validate`, the lean one used at run time (plain Python and numpy:
  no pydantic import, so ``jumpcheck validate`` starts fast), which builds
  immutable :class:`Record` objects with attribute access;
- :func:`pydantic_model`, which generates the pydantic v2 models of the
  format (the JSON Schema in ``schemas/`` and ``jumpcheck schema`` come from
  them, and ``jumpcheck.formats`` exposes them for users' own code).

Array fields go through :func:`jumpcheck._arrays.coerce_single` in both. Checks that
involve several fields are plain functions of a document (``finish``), called
by both validators on their own objects, which have the same attributes.
"""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Callable, Iterator
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np

from .._arrays import TRAILING, coerce_single, first_non_finite, numbers
from ..errors import JumpcheckError

if TYPE_CHECKING:
    from pydantic import BaseModel

ARRAY_KINDS = frozenset(TRAILING)


@dataclasses.dataclass(frozen=True)
class Field:
    """One field of a block: its kind, whether it is required, and its meaning."""

    kind: str
    doc: str = ""
    required: bool = False
    default: Any = None
    #: for arrays: every entry > 0 ("positive") or >= 0 ("nonnegative")
    sign: str | None = None
    #: for kinds "literal" and "named_vector": the accepted values (names)
    choices: tuple[Any, ...] = ()
    #: for kinds "block" and "map" (the map's values)
    block: Block | None = None
    #: for kind "grid": the number of axes (a 3-axis grid holds vectors: last axis 2 or 3)
    ndim: int = 0
    #: for vectors: a single number stands for every component (a declared ``P: 0``)
    every_component: bool = False

    @property
    def inner(self) -> Block:
        """The block of a "block" field, or of the values of a "map" field."""
        assert self.block is not None, f"a {self.kind} field without its block"
        return self.block


def array(
    kind: str, doc: str, *, required: bool = False, sign: str | None = None, every_component: bool = False
) -> Field:
    assert kind in ARRAY_KINDS, kind
    return Field(kind, doc, required, sign=sign, every_component=every_component and kind == "vector")


@dataclasses.dataclass(frozen=True, eq=False)
class Block:
    """A JSON object of the format: named fields, no others allowed."""

    name: str
    doc: str
    fields: dict[str, Field]
    #: cross-field checks run after the fields validate (document blocks only)
    finish: Callable[[Any], None] | None = None
    #: what an unknown key is told when no field's name is close to it
    hint: str | None = None

    def unknown(self, key: str) -> str:
        """The message for an unknown ``key``: a close field's name, or the block's hint."""
        from ..quantities import suggest

        close = suggest(str(key), self.fields)
        return "unknown field" + (close or (f" ({self.hint})" if self.hint else ""))

    def at(self, loc: tuple[Any, ...]) -> Block | None:
        """The block at the path ``loc`` below this one (map keys included), or None."""
        block: Block | None = self
        items = iter(loc)
        for key in items:
            f = block.fields.get(key) if block is not None and isinstance(key, str) else None
            if f is None or f.block is None:
                return None
            block = f.block
            if f.kind == "map":
                next(items, None)
        return block

    @property
    def record(self) -> type:
        return _record_class(self)


class Record:
    """An immutable, validated block of a document; fields are attributes."""

    __slots__: tuple[str, ...] = ()

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __repr__(self) -> str:
        shown = ", ".join(
            f"{k}={'array' + str(v.shape) if isinstance(v, np.ndarray) else repr(v)}"
            for k in self.__slots__
            if (v := getattr(self, k)) is not None
        )
        return f"{type(self).__name__}({shown})"


@cache
def _record_class(block: Block) -> type:
    names = (*block.fields, *(("n_samples",) if block.finish else ()))

    def __init__(self: Record, **values: Any) -> None:
        for k in names:
            object.__setattr__(self, k, values.get(k))

    return type(block.name, (Record,), {"__slots__": names, "__init__": __init__, "__doc__": block.doc})


def _kind_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, np.ndarray):
        return f"an array of shape {'×'.join(map(str, value.shape)) or '()'}"
    return {dict: "an object", list: "an array", str: "a string", bool: "a boolean"}.get(
        type(value), type(value).__name__
    )


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _array(value: Any, f: Field, path: str) -> np.ndarray:
    if f.every_component and isinstance(value, (int, float, np.ndarray)) and np.ndim(value) == 0:
        if not isinstance(value, bool):
            value = [value] * 3  # checked as any vector (an integer beyond float64 too)
    try:
        arr, single = coerce_single(value, f.kind)
    except JumpcheckError as err:
        raise err.within(path) from None
    check_sign(arr, f.sign, path, single=single)
    if f.kind == "correlation":
        check_correlation(arr, path, single)
    return arr


def check_correlation(arr: np.ndarray, path: str, single: bool) -> None:
    """Raise unless every (3, 3) matrix of ``arr`` is a correlation matrix: symmetric, 1 on the
    diagonal, entries within [-1, 1], positive semidefinite (each within CORRELATION_ATOL)."""
    from ..tolerances import CORRELATION_ATOL as tol

    def fail(message: str, bad: np.ndarray) -> None:
        n = int(np.flatnonzero(bad)[0])
        raise JumpcheckError(
            f"not a correlation matrix: {message}", field=path or None, index=() if single else (n,)
        )

    asymmetric = np.abs(arr - np.swapaxes(arr, 1, 2)).max(axis=(1, 2)) > tol
    if asymmetric.any():
        fail("not symmetric", asymmetric)
    diagonal = np.abs(np.einsum("nii->ni", arr) - 1.0).max(axis=1) > tol
    if diagonal.any():
        fail("the diagonal must be 1", diagonal)
    large = np.abs(arr).max(axis=(1, 2)) > 1.0 + tol
    if large.any():
        fail("an entry beyond [-1, 1]", large)
    negative = np.linalg.eigvalsh(0.5 * (arr + np.swapaxes(arr, 1, 2)))[:, 0] < -tol
    if negative.any():
        fail("not positive semidefinite (a negative eigenvalue)", negative)


def check_sign(arr: np.ndarray, sign: str | None, path: str, single: bool) -> None:
    """Raise unless every entry is > 0 (``positive``) or >= 0 (``nonnegative``)."""
    if sign is None:
        return
    ok = arr > 0 if sign == "positive" else arr >= 0
    if not ok.all():
        bad = tuple(np.argwhere(~ok)[0][1 if single else 0 :])
        message = "must be > 0" if sign == "positive" else "must be >= 0"
        raise JumpcheckError(message, field=path or None, index=bad)


def grid(ndim: int, doc: str, *, required: bool = False, increasing: bool = False) -> Field:
    """An array with ``ndim`` axes of its own (no sample axis), e.g. fields on nodes × frames."""
    return Field("grid", doc, required, sign="increasing" if increasing else None, ndim=ndim)


def _numbers(value: Any) -> np.ndarray:
    """``value`` as a finite float64 array of any shape (an entry's error carries its index)."""
    arr = numbers(value)
    if arr.size == 0:
        raise JumpcheckError("empty array")
    bad = first_non_finite(arr) if arr.ndim else (None if np.isfinite(arr) else ())
    if bad is not None:
        raise JumpcheckError("not a finite number", index=bad)
    return arr


def _grid_value(value: Any, f: Field) -> np.ndarray:
    arr = _numbers(value)
    if arr.ndim != f.ndim:
        shape = "×".join(map(str, arr.shape)) or "a single number"
        raise JumpcheckError(f"expected an array with {f.ndim} axes, got shape {shape}")
    if f.ndim == 3 and arr.shape[2] not in (2, 3):
        raise JumpcheckError(f"a vector needs 2 or 3 components, got {arr.shape[2]}")
    if f.sign == "increasing":
        steps = np.diff(arr)
        if (steps <= 0).any():
            i = int(np.argmax(steps <= 0)) + 1
            raise JumpcheckError(
                f"must be strictly increasing ({float(arr[i])!r} after {float(arr[i - 1])!r})",
                index=(i,),
            )
    if f.ndim == 3 and arr.shape[2] == 2:
        arr = np.concatenate([arr, np.zeros((*arr.shape[:2], 1))], axis=2)
    return arr


def _grid(value: Any, f: Field, path: str) -> np.ndarray:
    try:
        return _grid_value(value, f)
    except JumpcheckError as err:
        raise err.within(path) from None


def named_vector(doc: str, choices: tuple[str, ...]) -> Field:
    """A field that is one of ``choices`` (a name) or a vector per sample (or broadcast). A choice
    that ends in ``:`` is a prefix: ``"arm:"`` admits ``"arm:NAME"`` for any non-empty NAME."""
    return Field("named_vector", doc, choices=choices)


def _prefixed(value: str, choices: tuple[str, ...]) -> bool:
    return any(c.endswith(":") and value.startswith(c) and len(value) > len(c) for c in choices)


def _named_vector(value: Any, f: Field, path: str) -> str | np.ndarray:
    if isinstance(value, str):
        if value not in f.choices and not _prefixed(value, f.choices):
            names = ", ".join(repr(c + "NAME" if c.endswith(":") else c) for c in f.choices)
            raise JumpcheckError(f"must be one of {names} or a velocity, got {value!r}", field=path)
        return value
    return _array(value, Field("vector"), path)


def _zero_d(value: Any) -> Any:
    """A 0-d numeric array (an NPZ member) as the number it holds."""
    numeric = isinstance(value, (np.ndarray, np.generic)) and value.dtype.kind in "fiu"
    if numeric and np.ndim(value) == 0:
        return value.item()
    return value


def _value(value: Any, f: Field, path: str) -> Any:
    if f.kind in ARRAY_KINDS:
        return _array(value, f, path)
    if f.kind == "grid":
        return _grid(value, f, path)
    if f.kind == "info":
        if not isinstance(value, dict):
            raise JumpcheckError(f"expected an object, got {_kind_name(value)}", field=path)
        return value
    if f.kind == "block":
        return validate(value, f.inner, path)
    if f.kind == "map":
        if not isinstance(value, dict):
            raise JumpcheckError(f"expected an object, got {_kind_name(value)}", field=path)
        return {k: validate(v, f.inner, _join(path, k)) for k, v in value.items()}
    if f.kind == "named_vector":
        return _named_vector(value, f, path)
    if f.kind == "units":
        from ..units import parse

        return parse(value, path)
    return _scalar(value, f, path)


def _scalar(value: Any, f: Field, path: str) -> Any:
    """A literal, bool, str or tolerance field: Python values only (an array, even one holding a
    single value, is not a literal or a tolerance), so that the lean validator and the pydantic
    models, which both call this, accept exactly the same values."""
    value = _zero_d(value)
    if f.kind == "literal":
        if isinstance(value, (bool, np.ndarray, list, dict)) or value not in f.choices:
            choices = " or ".join(repr(c) for c in f.choices)
            raise JumpcheckError(f"must be {choices}, got {_shown(value)}", field=path)
        return value
    if f.kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise JumpcheckError(f"expected true or false, got {_kind_name(value)}", field=path)
        return bool(value)
    if f.kind == "str":
        from ..limits import DEFAULT

        if not isinstance(value, str):
            raise JumpcheckError(f"expected a string, got {_kind_name(value)}", field=path)
        if len(value) > DEFAULT.string_chars:
            raise JumpcheckError(f"a text of {len(value)} characters, too long", field=path)
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            raise JumpcheckError("not valid Unicode text (a lone surrogate)", field=path) from None
        return value
    if f.kind == "tol":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise JumpcheckError(f"expected a number >= 0, got {_kind_name(value)}", field=path)
        try:
            number = float(value)
        except OverflowError:
            number = float("inf")
        if not (math.isfinite(number) and number >= 0):
            raise JumpcheckError(f"expected a finite number >= 0, got {_shown(value)}", field=path)
        return number
    raise AssertionError(f.kind)


def _shown(value: Any) -> str:
    """A value as a message shows it: short, one line, no numpy reprs."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {'×'.join(map(str, value.shape)) or '()'}"
    if isinstance(value, (list, dict)):
        return _kind_name(value)
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, int) and len(str(abs(value))) > 20:
        return f"an integer of {len(str(abs(value)))} digits"
    from ..limits import shown

    return shown(value) if isinstance(value, str) else repr(value)


def validate(tree: Any, block: Block, path: str = "") -> Any:
    """Validate a JSON-like tree against ``block``; a Record, or JumpcheckError."""
    if not isinstance(tree, dict):
        raise JumpcheckError(f"expected an object, got {_kind_name(tree)}", field=path or None)
    for key in tree:
        if key not in block.fields:
            raise JumpcheckError(block.unknown(key), field=_join(path, str(key)))
    values = {}
    for name, f in block.fields.items():
        if name in tree and tree[name] is not None:
            values[name] = _value(tree[name], f, _join(path, name))
        elif f.required:
            raise JumpcheckError(missing_message(f), field=_join(path, name))
        else:
            values[name] = f.default
    record = block.record(**values)
    if block.finish is not None:
        block.finish(record)
    return record


def missing_message(f: Field) -> str:
    """The message for a missing required field; a missing block says what it holds."""
    if f.kind == "block" and f.block is not None:
        return f"required field is missing (an object with {', '.join(f.block.fields)})"
    return "required field is missing"


def walk(obj: Any, block: Block, prefix: str = "") -> Iterator[tuple[str, np.ndarray]]:
    """Every array of a validated block (Record or pydantic model) with its dotted path."""
    for name, f in block.fields.items():
        value = getattr(obj, name, None)
        if value is None:
            continue
        if f.kind in ARRAY_KINDS or (f.kind == "named_vector" and isinstance(value, np.ndarray)):
            yield prefix + name, value
        elif f.kind == "block":
            yield from walk(value, f.inner, prefix + name + ".")
        elif f.kind == "map":
            for key, item in value.items():
                yield from walk(item, f.inner, f"{prefix}{name}.{key}.")


def as_tree(obj: Any, block: Block) -> dict[str, Any]:
    """A validated block back as a plain tree (fields left at None are left out)."""
    out: dict[str, Any] = {}
    for name, f in block.fields.items():
        value = getattr(obj, name, None)
        if value is None:
            continue
        if f.kind == "block":
            out[name] = as_tree(value, f.inner)
        elif f.kind == "map":
            out[name] = {k: as_tree(v, f.inner) for k, v in value.items()}
        else:
            out[name] = value
    return out


def set_samples(doc: Any, block: Block) -> int:
    """Check that every array has N or 1 samples; record and return N."""
    first: tuple[str, int] | None = None
    for path, arr in walk(doc, block):
        n = arr.shape[0]
        if n == 1:
            continue
        if first is None:
            first = (path, n)
        elif n != first[1]:
            raise JumpcheckError(f"has {n} samples, but {first[0]} has {first[1]}", field=path)
    n = first[1] if first else 1
    object.__setattr__(doc, "n_samples", n)
    return n


# ---- pydantic models generated from the tables -------------------------------------------------
_NUMBER = {"type": "number"}
_SINGLE = {
    "scalar": (),
    "vector": ((2, 3),),
    "pair": ((2, 2),),
    "frame": ((2, 2), (2, 3)),
    "matrix": ((2, 2), (2, 2)),
    "correlation": ((2, 3), (2, 3)),
    "points": ((1, None),),
    "points_vector": ((1, None), (2, 3)),
    "points_pair": ((1, None), (2, 2)),
    "points_frame": ((1, None), (2, 2), (2, 3)),
    "points_matrix": ((1, None), (2, 2), (2, 2)),
    "hessian": ((2, 2), (2, 2), (2, 3)),
}


def _array_schema(f: Field) -> dict[str, Any]:
    leaf: dict[str, Any] = dict(_NUMBER)
    if f.sign == "positive":
        leaf["exclusiveMinimum"] = 0
    elif f.sign == "nonnegative":
        leaf["minimum"] = 0
    single = leaf
    for lo, hi in reversed(_SINGLE[f.kind]):
        bounds = {"minItems": lo, **({} if hi is None else {"maxItems": hi})}
        single = {"type": "array", "items": single, **bounds}
    many = {"type": "array", "items": single, "minItems": 1}
    return {"anyOf": [leaf, single, many] if f.every_component else [single, many]}


def _pydantic_error(err: JumpcheckError) -> Exception:
    """A JumpcheckError as pydantic's error; the index travels in its context (pydantic adds the field)."""
    from pydantic_core import PydanticCustomError

    return PydanticCustomError("jumpcheck", "{msg}", {"msg": err.message, "index": err.index})


def _annotation(f: Field) -> Any:
    """The pydantic annotation of a field: its type, the lean validator's check, and its JSON
    schema (one builder per kind)."""
    if f.kind in ARRAY_KINDS:
        return _array_annotation(f)
    builder = _ANNOTATIONS.get(f.kind)
    if builder is None:
        raise AssertionError(f.kind)
    return builder(f)


def _checked(validate: Callable[[Any, Field], Any], f: Field) -> Callable[[Any], Any]:
    """``validate(value, f)`` as a pydantic validator: a JumpcheckError becomes pydantic's error
    with the same message and index."""

    def check(value: Any) -> Any:
        try:
            return validate(value, f)
        except JumpcheckError as err:
            raise _pydantic_error(err) from None

    return check


def _validated(kind: Any, check: Callable[[Any], Any], schema: dict[str, Any]) -> Any:
    from typing import Annotated

    from pydantic import PlainValidator, WithJsonSchema

    return Annotated[kind, PlainValidator(check), WithJsonSchema(schema)]


def _array_annotation(f: Field) -> Any:
    return _validated(np.ndarray, _checked(lambda v, f: _array(v, f, ""), f), _array_schema(f))


def _grid_annotation(f: Field) -> Any:
    schema: dict[str, Any] = dict(_NUMBER)
    for _ in range(f.ndim):
        schema = {"type": "array", "items": schema, "minItems": 1}
    return _validated(np.ndarray, _checked(_grid_value, f), schema)


def _named_vector_annotation(f: Field) -> Any:
    names = [c for c in f.choices if not c.endswith(":")]
    prefixes = [{"type": "string", "pattern": f"^{c}.+"} for c in f.choices if c.endswith(":")]
    schema = {"anyOf": [{"enum": names}, *prefixes, _array_schema(Field("vector"))]}
    return _validated(Any, _checked(lambda v, f: _named_vector(v, f, ""), f), schema)


def _units_annotation(f: Field) -> Any:
    from ..units import BASES, QUANTITIES, SYSTEMS, parse

    def check_units(value: Any) -> Any:
        try:
            return parse(value, "")
        except JumpcheckError as err:
            from pydantic_core import PydanticCustomError

            # the key within units (".length") travels as a suffix of the field's location
            context = {"msg": err.message, "index": err.index, "suffix": err.field or ""}
            raise PydanticCustomError("jumpcheck", "{msg}", context) from None

    names = {"enum": ["system", *BASES, *QUANTITIES]}
    schema = {
        "anyOf": [
            {"enum": list(SYSTEMS)},
            {"type": "object", "propertyNames": names, "additionalProperties": {"type": "string"}},
        ]
    }
    return _validated(Any, check_units, schema)


def _literal_annotation(f: Field) -> Any:
    # a plain Literal: pydantic's discriminated unions need one (the body); the model's
    # before-validator keeps booleans out, as the lean validator does (True == 1)
    from typing import Literal

    return Literal[f.choices]


def _scalar_annotation(f: Field) -> Any:
    return _validated(Any, _checked(lambda v, f: _scalar(v, f, ""), f), _scalar_schema(f))


def _block_annotation(f: Field) -> Any:
    return pydantic_model(f.inner)


def _map_annotation(f: Field) -> Any:
    # dict[str, Model] of a model made at run time
    return types.GenericAlias(dict, (str, pydantic_model(f.inner)))


#: field kind -> its pydantic annotation (array kinds: :func:`_array_annotation`)
_ANNOTATIONS: dict[str, Callable[[Field], Any]] = {
    "grid": _grid_annotation,
    "info": lambda f: dict[str, Any],
    "block": _block_annotation,
    "map": _map_annotation,
    "named_vector": _named_vector_annotation,
    "units": _units_annotation,
    "literal": _literal_annotation,
    "bool": _scalar_annotation,
    "str": _scalar_annotation,
    "tol": _scalar_annotation,
}


def _scalar_schema(f: Field) -> dict[str, Any]:
    if f.kind == "literal":
        return {"enum": list(f.choices)} if len(f.choices) > 1 else {"const": f.choices[0]}
    if f.kind == "bool":
        return {"type": "boolean"}
    if f.kind == "str":
        return {"type": "string"}
    return {"type": "number", "minimum": 0}


@cache
def pydantic_model(block: Block) -> type[BaseModel]:
    """The pydantic v2 model of ``block`` (generated once, cached)."""
    from pydantic import ConfigDict, create_model, model_validator
    from pydantic import Field as PydField

    fields: dict[str, Any] = {}
    for name, f in block.fields.items():
        annotation = _annotation(f)
        if f.required:
            fields[name] = (annotation, PydField(description=f.doc or None))
        else:
            fields[name] = (annotation | None, PydField(f.default, description=f.doc or None))
    validators: dict[str, Any] = {}
    literals = [name for name, f in block.fields.items() if f.kind == "literal"]
    if literals:

        def _no_booleans(cls: Any, data: Any, names: tuple[str, ...] = tuple(literals)) -> Any:
            if isinstance(data, dict) and any(isinstance(data.get(n), (bool, np.bool_)) for n in names):
                data = {
                    k: ("(a boolean)" if k in names and isinstance(v, (bool, np.bool_)) else v)
                    for k, v in data.items()
                }
            return data

        # model_validator makes a function whose first argument is cls a classmethod
        validators["no_booleans"] = model_validator(mode="before")(_no_booleans)
    if block.finish is not None:

        def _finish(self: Any, finish: Callable[[Any], None] = block.finish) -> Any:
            finish(self)
            return self

        validators["finish"] = model_validator(mode="after")(_finish)
    return create_model(
        block.name,
        __config__=ConfigDict(extra="forbid", arbitrary_types_allowed=True, frozen=True),
        __doc__=block.doc,
        __validators__=validators,
        **fields,
    )
