"""JSON documents: the tree is the JSON object itself (SPEC §6.1)."""

from __future__ import annotations

import json
from typing import Any

from ..errors import JumpcheckError


def read(path: str, source: str) -> dict[str, Any]:
    """Read and parse the JSON document at ``path``."""
    with open(path, "rb") as handle:
        return loads(handle.read(), source)


def loads(data: bytes, source: str) -> dict[str, Any]:
    """Parse a JSON document; the top level must be an object.

    orjson parses first (fast); whatever it rejects is parsed again by the
    standard library, which accepts NaN and Infinity (rejected later with
    their field) and says precisely what is wrong with the rest.
    """
    import orjson

    try:
        tree = orjson.loads(data)
    except orjson.JSONDecodeError:
        tree = _loads_slowly(data, source)
    if not isinstance(tree, dict):
        kind = {list: "an array", str: "a string"}.get(type(tree), type(tree).__name__)
        raise JumpcheckError(f"the top level must be a JSON object, not {kind}", source=source)
    return tree


def _loads_slowly(data: bytes, source: str) -> Any:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise JumpcheckError(f"not UTF-8 text (byte {err.start})", source=source) from None
    if not text.strip():
        raise JumpcheckError("empty file", source=source)
    try:
        return json.loads(text)
    except RecursionError:
        raise JumpcheckError("not valid JSON: nested too deeply", source=source) from None
    except json.JSONDecodeError as err:
        raise JumpcheckError(
            f"not valid JSON: {err.msg} at line {err.lineno} column {err.colno}", source=source
        ) from None


def dumps(tree: dict[str, Any]) -> bytes:
    """A tree as indented JSON (numbers in full precision)."""
    import orjson

    from ..report import plain

    return orjson.dumps(plain(tree), option=orjson.OPT_INDENT_2) + b"\n"
