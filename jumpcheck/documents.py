"""From a tree (see :mod:`jumpcheck.readers`) to a validated document model."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .errors import JumpcheckError

KINDS = ("jump", "fields")


def _field(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _message(error: dict[str, Any]) -> str:
    kind = error["type"]
    if kind == "missing":
        return "required field is missing"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind == "jumpcheck":
        return error["msg"]
    return error["msg"][0].lower() + error["msg"][1:]


def from_validation_error(err, source: str | None) -> JumpcheckError:
    """A pydantic ValidationError as one JumpcheckError (the first problem, and a count)."""
    errors = err.errors(include_url=False)
    first = errors[0]
    field = _field(first["loc"])
    message = _message(first)
    if message.startswith("["):
        index, _, message = message.partition(": ")
        field += index
    if len(errors) > 1:
        message += f" (and {len(errors) - 1} more problem{'s' * (len(errors) > 2)})"
    return JumpcheckError(message, source=source, field=field or None)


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
    from .extract import RECIPES
    from .models.fields import fields_block

    if body.name not in RECIPES:
        choices = ", ".join(repr(b) for b in RECIPES)
        raise JumpcheckError(
            f"field documents of a {body.name} are not supported (only {choices})", field="body"
        )
    return fields_block(body.name, body.document.fields["params"].block)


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
        try:
            return pydantic_model(block_of(tree)).model_validate(tree)
        except ValidationError as err:
            raise from_validation_error(err, source) from None
    except JumpcheckError as err:
        raise (err.with_source(source) if source else err) from None


def load(path: str | os.PathLike[str]):
    """Read and validate the document at ``path`` (``-`` for standard input)."""
    from .readers import read_tree

    source = os.fspath(path)
    return parse(read_tree(source), source)
