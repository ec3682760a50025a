"""From a tree (see :mod:`jumpcheck.readers`) to a validated document model.

A document may be given as a path (any container; ``FILE::/GROUP`` for a group
of a hierarchical one), as a tree (nested dicts of numpy arrays, lists and
numbers: the SPEC's tree), as an ``xarray.Dataset`` or ``DataTree``, as a
generated pydantic model, or already validated. Arrays of files and Datasets
in other layouts are found through a mapping of roles to names
(:class:`jumpcheck.containers._layout.RoleMap`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import JumpcheckError
from .models.fields import is_fields

KINDS = ("jump", "fields")


def _field(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _message(error: dict[str, Any], block) -> str:
    kind = error["type"]
    if kind == "missing":
        return "required field is missing"
    if kind == "extra_forbidden":
        parent = block.at(tuple(error["loc"][:-1]))
        return parent.unknown(error["loc"][-1]) if parent is not None else "unknown field"
    if kind == "jumpcheck":
        return error["msg"]
    return error["msg"][0].lower() + error["msg"][1:]


def from_validation_error(err, source: str | None, block) -> JumpcheckError:
    """A pydantic ValidationError of ``block``'s model as one JumpcheckError (the first
    problem, and a count)."""
    errors = err.errors(include_url=False)
    first = errors[0]
    message = _message(first, block)
    if len(errors) > 1:
        message += f" (and {len(errors) - 1} more problem{'s' * (len(errors) > 2)})"
    index = first.get("ctx", {}).get("index", ())
    return JumpcheckError(message, source=source, field=_field(first["loc"]) or None, index=index)


def _named(tree: dict[str, Any], key: str, choices) -> str:
    """The value of ``tree[key]``, which must be one of ``choices`` (a string)."""
    value = tree.get(key)
    if value is None:
        raise JumpcheckError("required field is missing", field=key)
    if not isinstance(value, str) or value not in choices:
        names = ", ".join(repr(c) for c in choices)
        raise JumpcheckError(f"unknown {key} {value!r} (expected one of {names})", field=key)
    return value


def body_of(tree: dict[str, Any]):
    """The body class named by a tree's ``body`` field."""
    from .bodies import BODIES

    return BODIES[_named(tree, "body", BODIES)]


def block_of(tree: dict[str, Any]):
    """The format (a Block) of a tree: its body's jump document, or its field document."""
    body = body_of(tree)
    if tree.get("kind") != "fields":
        return body.document
    from .extract._recipes import RECIPES
    from .models.fields import fields_block

    if body.name not in RECIPES:
        choices = ", ".join(repr(b) for b in RECIPES)
        raise JumpcheckError(
            f"field documents of a {body.name} are not supported (only {choices})", field="body"
        )
    fields = body.document.fields
    return fields_block(body.name, fields["params"].block, fields["supplies"].block)


def _check_kind(tree: dict[str, Any]) -> None:
    _named(tree, "kind", KINDS)


def parse(tree: dict[str, Any], source: str | None = None):
    """Validate a tree as a jump-state or field document of its ``body`` (an immutable Record)."""
    from .models import validate

    try:
        _check_kind(tree)
        with np.errstate(over="ignore", invalid="ignore"):  # overflow: a failed check, not a warning
            return validate(tree, block_of(tree))
    except JumpcheckError as err:
        raise (err.with_source(source) if source else err) from None


def parse_with_pydantic(tree: dict[str, Any], source: str | None = None):
    """The same validation through the generated pydantic model (an instance of it)."""
    from pydantic import ValidationError

    from .models import pydantic_model

    try:
        _check_kind(tree)
        block = block_of(tree)
        try:
            return pydantic_model(block).model_validate(tree)
        except ValidationError as err:
            raise from_validation_error(err, source, block) from None
    except JumpcheckError as err:
        raise (err.with_source(source) if source else err) from None


def load(item: Any, *, mapping: Any = None):
    """Read and validate a document: a path (``-`` for standard input), a tree or an xarray
    Dataset (see the module docstring); ``mapping`` maps roles to the names of the arrays of
    files in other layouts (``{"X": "position", "X_t": "velocity", "sigma": "tension"}``)."""
    return validated(item, mapping)[0]


#: the source label of a document given as a tree or a model rather than a file
IN_MEMORY = "<document>"


def _roles(mapping: Any):
    from .containers._layout import RoleMap

    return RoleMap.of(mapping)


def _tree_of(item: Mapping, roles) -> dict[str, Any]:
    """A tree given in memory: the SPEC's tree as it is, arrays in another layout through roles."""
    from .containers import _layout

    tree = dict(item)
    if roles and not any(k in tree for k in ("body", "kind", "jumpcheck")):
        return _layout.tree(_layout.from_dict(tree), IN_MEMORY, roles)
    return tree


def validated(item: Any, mapping: Any = None) -> tuple[Any, str]:
    """(validated document, source label) of a path, a tree, an xarray Dataset, a pydantic
    model or a document; ``mapping`` (roles to names, or a RoleMap) for other layouts."""
    if isinstance(item, (str, os.PathLike)):
        from .readers import read_tree

        source = os.fspath(item)
        return parse(read_tree(source, _roles(mapping)), source), source
    from .containers.netcdf import is_xarray

    if is_xarray(item):  # before Mapping: a Dataset is one
        from .containers.netcdf import tree_of

        return parse(tree_of(item, IN_MEMORY, _roles(mapping)), IN_MEMORY), IN_MEMORY
    if isinstance(item, Mapping):
        return parse(_tree_of(item, _roles(mapping)), IN_MEMORY), IN_MEMORY
    if hasattr(item, "model_dump"):  # an instance of a generated pydantic model
        return parse(item.model_dump(exclude_none=True), IN_MEMORY), IN_MEMORY
    return item, IN_MEMORY


def _extract(document: Any, source: str, settings):
    from .extract._extract import extract

    if not is_fields(document):
        raise JumpcheckError(
            f"expected a field document (kind 'fields'), got kind {document.kind!r}",
            source=source,
            field="kind",
        )
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return extract(document, settings)
    except JumpcheckError as err:
        raise err.with_source(source) from None


def extracted_tree(document: Any, source: str, settings=None) -> dict[str, Any]:
    """The jump-state tree extracted from a validated field document (uncertainties included)."""
    result = _extract(document, source, settings)
    result.tree["extraction"]["source"] = source
    return result.tree


def extraction(item: Any, settings: Any = None, mapping: Any = None):
    """Extract a field document given in any form :func:`validated` takes; ``settings`` are
    :class:`jumpcheck.extract.Settings` or a dict of them (``{"window": 20, "frames": "44:302"}``).

    Returns the :class:`jumpcheck.extract.Extraction`; its ``tree`` is the jump-state tree,
    whose ``extraction.source`` names the input (unless it was a validated document).
    """
    document, source = validated(item, mapping)
    result = _extract(document, source, settings)
    if document is not item:
        result.tree["extraction"]["source"] = source
    return result


@dataclass(frozen=True)
class Loader:
    """How the items of a check become validated jump-state documents.

    A path is read, a tree validated; a field document is extracted on the
    fly with ``extraction`` (:class:`jumpcheck.extract.Settings` or a dict,
    None for the defaults), and the jump document then carries the extraction
    record, which the report shows.
    """

    extraction: Any = None
    #: how arrays of files in other layouts map onto fields (a RoleMap, or None)
    roles: Any = None

    def __call__(self, item: Any) -> tuple[Any, str]:
        document, source = validated(item, self.roles)
        if is_fields(document):
            tree = extracted_tree(document, source, self.extraction)
            tree["extraction"]["on_the_fly"] = True
            document = parse(tree, source)
        return document, source
