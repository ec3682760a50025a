"""From a tree (see :mod:`jumpcheck.readers`) to a validated document model.

A document may be given as a path (any container; ``FILE::/GROUP`` for a group
of a hierarchical one), as a tree (nested dicts of numpy arrays, lists and
numbers: the spec's tree), as an ``xarray.Dataset`` or ``DataTree``, as a
generated pydantic model, or already validated. Arrays of files and Datasets
in other layouts are found through a mapping of roles to names
(:class:`jumpcheck.containers._layout.RoleMap`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ._types import Document
from .errors import JumpcheckError
from .formats._spec import missing_message
from .formats.fields import is_fields
from .limits import DEFAULT, Limits

if TYPE_CHECKING:
    from pydantic import BaseModel, ValidationError

    from .bodies import Body
    from .containers._layout import RoleMap
    from .extraction import Extraction
    from .extraction.sheet import SheetExtraction
    from .extraction.tip import TipExtraction
    from .formats._spec import Block

KINDS = ("jump", "fields")


def _field(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _message(error: dict[str, Any], block: Block) -> str:
    kind = error["type"]
    if kind == "missing":
        parent = block.at(tuple(error["loc"][:-1]))
        f = parent.fields.get(error["loc"][-1]) if parent is not None else None
        return missing_message(f) if f is not None else "required field is missing"
    if kind == "extra_forbidden":
        parent = block.at(tuple(error["loc"][:-1]))
        return parent.unknown(error["loc"][-1]) if parent is not None else "unknown field"
    msg: str = error["msg"]
    if kind == "jumpcheck":
        return msg
    return msg[0].lower() + msg[1:]


def _lean_order(
    block: Block | None, error: dict[str, Any], entries: dict[tuple[Any, ...], int] | None = None
) -> tuple[int, ...]:
    """Where the lean validator would meet this error: in each block it rejects unknown keys
    before it validates the fields, in their order, and a map's entries in the map's order
    (``entries``: the first error's position for each entry, pydantic validating them in that
    order); the first error of both is then the same."""
    rank: list[int] = []
    loc = list(error["loc"])
    unknown = error["type"] == "extra_forbidden"
    done: list[Any] = []
    while loc and block is not None:
        key = loc.pop(0)
        done.append(key)
        if unknown and not loc:
            rank.append(-1)
            break
        names = list(block.fields)
        rank.append(names.index(key) if key in names else len(names))
        f = block.fields.get(key)
        block = f.block if f is not None else None
        if f is not None and f.kind == "map" and loc:
            done.append(loc.pop(0))
            rank.append((entries or {}).get(tuple(done), 0))
    return tuple(rank)


def _map_entries(errors: list[dict[str, Any]]) -> dict[tuple[Any, ...], int]:
    """For every prefix of every error's location, the position of the first error under it."""
    out: dict[tuple[Any, ...], int] = {}
    for i, error in enumerate(errors):
        loc = tuple(error["loc"])
        for n in range(1, len(loc) + 1):
            out.setdefault(loc[:n], i)
    return out


def from_validation_error(err: ValidationError, source: str | None, block: Block) -> JumpcheckError:
    """A pydantic ValidationError of ``block``'s model as one JumpcheckError (the first
    problem, and a count)."""
    raw: list[dict[str, Any]] = [dict(e) for e in err.errors(include_url=False)]
    entries = _map_entries(raw)
    errors = sorted(raw, key=lambda e: _lean_order(block, e, entries))
    first = errors[0]
    message = _message(first, block)
    if len(errors) > 1:
        message += f" (and {len(errors) - 1} more problem{'s' * (len(errors) > 2)})"
    index = first.get("ctx", {}).get("index", ())
    field = _field(first["loc"]) + first.get("ctx", {}).get("suffix", "")
    return JumpcheckError(message, source=source, field=field or None, index=index)


def _named(tree: dict[str, Any], key: str, choices: Sequence[str]) -> str:
    """The value of ``tree[key]``, which must be one of ``choices`` (a string)."""
    value = tree.get(key)
    if value is None:
        raise JumpcheckError("required field is missing", field=key)
    if not isinstance(value, str) or value not in choices:
        from .limits import shown
        from .quantities import suggest

        names = ", ".join(repr(c) for c in choices)
        what = shown(value) if isinstance(value, str) else f"of type {type(value).__name__}"
        hint = suggest(value, choices) if isinstance(value, str) and len(value) < 100 else ""
        raise JumpcheckError(f"unknown {key} {what}{hint} (expected one of {names})", field=key)
    return value


def body_of(tree: dict[str, Any], models: tuple[str, ...] = ()) -> type[Body]:
    """The body class named by a tree's ``body`` field.

    A model's document (``"body": "model"``) names a built-in model or one of ``models``, the
    models named on the command line or in the configuration (trusted: loaded when given); a
    document that names no model is read as the first of ``models``.
    """
    from .bodies import BODIES, MODEL, document_bodies

    if isinstance(tree.get("body"), str) and tree["body"] == MODEL:
        from .lagrangian import require_sympy

        require_sympy()  # one line naming jumpcheck[models] on an install without it
        from .lagrangian.body import document_body

        try:
            return document_body(tree.get("model"), models)
        except JumpcheckError as err:
            if err.source is None:
                raise
            # a model file (the configuration's, loaded now) that fails: named after the document
            raise JumpcheckError(f"{err.source}: {err.message}", field=err.field, index=err.index) from None
    return BODIES[_named(tree, "body", document_bodies())]


def block_of(tree: dict[str, Any], models: tuple[str, ...] = ()) -> Block:
    """The format (a Block) of a tree: its body's jump document, or its field document."""
    return format_of(body_of(tree, models), tree.get("kind"))


def format_of(body: type[Body], kind: str | None) -> Block:
    """The format (a Block) of ``body``'s documents of ``kind`` (``"fields"``, else jump)."""
    if kind != "fields":
        return body.document
    if getattr(body, "name", None) == "sheet-tip":  # fields on a polar mesh around the tip
        from .extraction.tip import DOCUMENT as TIP_FIELDS

        return TIP_FIELDS
    if getattr(body, "name", None) == "sheet":  # fields at material nodes, the line's track
        from .extraction.sheet import DOCUMENT as SHEET_FIELDS

        return SHEET_FIELDS
    from .extraction._recipes import recipe_for
    from .formats.fields import fields_block

    recipe = recipe_for(body)  # a body whose fields cannot be extracted says so here
    fields = body.document.fields
    model = getattr(body, "model_name", None)
    if model is None:
        return fields_block(body.name, fields["params"].inner, fields["supplies"].inner)
    from .lagrangian.body import ModelBody, model_fields

    assert issubclass(body, ModelBody), "a body with a model_name is a model's"
    return model_fields(body, recipe)


def _check_kind(tree: dict[str, Any]) -> None:
    _named(tree, "kind", KINDS)


def parse(tree: dict[str, Any], source: str | None = None, models: tuple[str, ...] = ()) -> Document:
    """Validate a tree as a jump-state or field document of its ``body`` (an immutable Record);
    ``models``: the trusted models a model document may name (see :func:`body_of`)."""
    from .formats import validate

    try:
        _check_kind(tree)
        with np.errstate(over="ignore", invalid="ignore"):  # overflow: a failed check, not a warning
            return validate(tree, block_of(tree, models))
    except JumpcheckError as err:
        raise (err.with_source(source) if source else err) from None


def check_names(skeleton: dict[str, Any], models: tuple[str, ...] = ()) -> None:
    """Refuse the unknown fields of a document from its names alone, before a container reads
    any of its arrays (``skeleton``: the tree with every array as None; see
    :func:`jumpcheck.containers._layout.skeleton`). A document whose body or kind is not
    known yet (a model's document, a missing or bad ``body``) is left to :func:`parse`."""
    from .bodies import MODEL

    body, kind = skeleton.get("body"), skeleton.get("kind")
    if not isinstance(body, str) or body == MODEL or not isinstance(kind, str) or kind not in KINDS:
        return
    try:
        block = block_of({"body": body, "kind": kind}, models)
    except JumpcheckError:
        return
    _known(skeleton, block, "")


def _known(tree: dict[str, Any], block: Block, path: str) -> None:
    for key, value in tree.items():
        where = f"{path}.{key}" if path else str(key)
        f = block.fields.get(key)
        if f is None:
            raise JumpcheckError(block.unknown(key), field=where)
        if not isinstance(value, dict) or f.block is None:
            continue
        if f.kind == "map":
            for name, item in value.items():
                if isinstance(item, dict):
                    _known(item, f.block, f"{where}.{name}")
        else:
            _known(value, f.block, where)


def parse_with_pydantic(
    tree: dict[str, Any], source: str | None = None, models: tuple[str, ...] = ()
) -> BaseModel:
    """The same validation through the generated pydantic model (an instance of it)."""
    from pydantic import ValidationError

    from .formats import pydantic_model

    try:
        _check_kind(tree)
        block = block_of(tree, models)
        try:
            return pydantic_model(block).model_validate(tree)
        except ValidationError as err:
            raise from_validation_error(err, source, block) from None
    except JumpcheckError as err:
        raise (err.with_source(source) if source else err) from None


def load(
    item: Any, limits: Limits = DEFAULT, models: tuple[str, ...] = (), *, mapping: Any = None
) -> Document:
    """Read and validate a document: a path (``-`` for standard input) read within ``limits``,
    a tree or an xarray Dataset (see the module docstring); ``mapping`` maps roles to the names
    of the arrays of files in other layouts (``{"X": "position", "X_t": "velocity", "sigma":
    "tension"}``); ``models`` are the models a model document may name."""
    return validated(item, limits, models, mapping)[0]


#: the source label of a document given as a tree or a model rather than a file
IN_MEMORY = "<document>"


def _roles(mapping: Any) -> RoleMap:
    from .containers._layout import RoleMap

    return RoleMap.of(mapping)


def _tree_of(item: Mapping[str, Any], roles: RoleMap) -> dict[str, Any]:
    """A tree given in memory: the spec's tree as it is, arrays in another layout through roles."""
    from .containers import _layout

    tree = dict(item)
    if roles and not any(k in tree for k in ("body", "kind", "jumpcheck")):
        return _layout.tree(_layout.from_dict(tree), IN_MEMORY, roles)
    return tree


def validated(
    item: Any, limits: Limits = DEFAULT, models: tuple[str, ...] = (), mapping: Any = None
) -> tuple[Any, str]:
    """(validated document, source label) of a path, a tree, an xarray Dataset, a pydantic
    model or a document; ``mapping`` (roles to names, or a RoleMap) for other layouts."""
    if isinstance(item, (str, os.PathLike)):
        from .readers import read_tree

        source = os.fspath(item)
        tree = read_tree(source, limits, _roles(mapping), names=lambda names: check_names(names, models))
        return parse(tree, source, models), source
    from .containers.netcdf import is_xarray

    if is_xarray(item):  # before Mapping: a Dataset is one
        from .containers.netcdf import tree_of

        return parse(tree_of(item, IN_MEMORY, _roles(mapping), limits=limits), IN_MEMORY, models), IN_MEMORY
    if isinstance(item, Mapping):
        return parse(_tree_of(item, _roles(mapping)), IN_MEMORY, models), IN_MEMORY
    if hasattr(item, "model_dump"):  # an instance of a generated pydantic model
        return parse(item.model_dump(exclude_none=True), IN_MEMORY, models), IN_MEMORY
    return item, IN_MEMORY


def _extract(document: Any, source: str, settings: Any) -> Extraction | TipExtraction | SheetExtraction:
    from .extraction._extract import extract

    if not is_fields(document):
        raise JumpcheckError(
            f"expected a field document (kind 'fields'), got kind {document.kind!r}",
            source=source,
            field="kind",
        )
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            if document.body == "sheet-tip":
                from .extraction.tip import extract_document

                return extract_document(document, settings)
            if document.body == "sheet":
                from .extraction.sheet import extract_document as extract_sheet

                return extract_sheet(document, settings)
            return extract(document, settings)
    except JumpcheckError as err:
        raise err.with_source(source) from None


def extracted_tree(document: Any, source: str, settings: Any = None) -> dict[str, Any]:
    """The jump-state tree extracted from a validated field document (uncertainties included)."""
    result = _extract(document, source, settings)
    result.tree["extraction"]["source"] = source
    tree: dict[str, Any] = result.tree
    return tree


def trusted_models(model: Any) -> tuple[str, ...]:
    """The models a check or an extraction is given (a built-in model's name or a model file's
    path, or several; None: none), loaded and registered so that their check ids and supplies
    are known: the only model files ever loaded."""
    if model is None:
        return ()
    specs = (model,) if isinstance(model, (str, os.PathLike)) else tuple(model)
    if not specs:  # no model: nothing of jumpcheck.lagrangian (nor sympy) is imported
        return ()
    from .lagrangian import require_sympy

    require_sympy()
    from .lagrangian.body import model_body

    for spec in specs:
        model_body(os.fspath(spec))
    return tuple(os.fspath(spec) for spec in specs)


def extraction(
    item: Any,
    settings: Any = None,
    mapping: Any = None,
    limits: Limits = DEFAULT,
    model: Any = None,
) -> Extraction | TipExtraction | SheetExtraction:
    """Extract a field document given in any form :func:`validated` takes; ``settings`` are
    :class:`jumpcheck.extraction.Settings` or a dict of them (``{"window": 20, "frames": "44:302"}``);
    ``model``: the models a model's field document may name (see :func:`trusted_models` and
    :func:`body_of`; a built-in model needs none).

    Returns the :class:`jumpcheck.extraction.Extraction`; its ``tree`` is the jump-state tree,
    whose ``extraction.source`` names the input (unless it was a validated document).
    """
    document, source = validated(item, limits, trusted_models(model), mapping)
    result = _extract(document, source, settings)
    if document is not item:
        result.tree["extraction"]["source"] = source
    return result


@dataclass(frozen=True)
class Loader:
    """How the items of a check become validated jump-state documents.

    A path is read within ``limits``, a tree validated; a field document is
    extracted on the fly with ``extraction`` (:class:`jumpcheck.extraction.Settings`
    or a dict, None for the defaults), and the jump document then carries the
    extraction record, which the report shows. With ``strict``, a jump document
    may not bring uncertainty blocks of its own (they turn failures into
    inconclusive verdicts); those of an extraction done here are jumpcheck's
    own. ``models`` are the models named on the command line or in the
    configuration (built-in names or model files' paths: the only model files
    ever loaded), which a model document may name; they travel with the loader
    into worker processes. ``roles`` map the arrays of files in other layouts
    onto fields (a RoleMap, or None).
    """

    extraction: Any = None
    limits: Limits = DEFAULT
    strict: bool = False
    models: tuple[str, ...] = ()
    roles: Any = None

    def __call__(self, item: Any) -> tuple[Any, str]:
        document, source = validated(item, self.limits, self.models, self.roles)
        if is_fields(document):
            tree = extracted_tree(document, source, self.extraction)
            tree["extraction"]["on_the_fly"] = True
            return parse(tree, source, self.models), source
        if self.strict:
            _refuse_uncertainty(document, source)
        return document, source


def _refuse_uncertainty(document: Any, source: str) -> None:
    for label in ("jump", "plus", "minus"):
        block = getattr(document, label, None)
        if getattr(block, "uncertainty", None) is not None:
            raise JumpcheckError(
                "strict: a document may not bring its own uncertainties (they make failures "
                "inconclusive); jumpcheck computes them when it extracts a field document",
                source=source,
                field=f"{label}.uncertainty",
            )


__all__ = [
    "IN_MEMORY",
    "KINDS",
    "Loader",
    "block_of",
    "body_of",
    "check_names",
    "extracted_tree",
    "extraction",
    "format_of",
    "from_validation_error",
    "load",
    "parse",
    "parse_with_pydantic",
    "trusted_models",
    "validated",
]
