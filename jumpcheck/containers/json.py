"""JSON documents: the tree is the JSON object itself (docs/reference/spec.md §6.1).

Hostile input meets limits before it costs anything (:class:`~jumpcheck.limits.Limits`):
the file's size is checked before it is read; an object may not repeat a key
(orjson would keep the last silently, so that a failing block followed by a
good one passed); integers may not have thousands of digits; texts anywhere in
the tree's objects are bounded in length and must be valid Unicode.
"""

from __future__ import annotations

import json
import os
import re
from typing import Any, BinaryIO

from ..errors import JumpcheckError
from ..limits import DEFAULT, Limits, shown

#: a JSON string (escapes included) and, when it is a key, the ":" after it
_STRING = re.compile(rb'"(?:[^"\\]|\\.)*+"(\s*:)?')


def read(path: str, source: str, limits: Limits = DEFAULT) -> dict[str, Any]:
    """Read and parse the JSON document at ``path``."""
    with open(path, "rb") as handle:
        return read_open(handle, b"", source, limits)


def read_open(handle: BinaryIO, head: bytes, source: str, limits: Limits = DEFAULT) -> dict[str, Any]:
    """Parse the JSON document of an open file whose first bytes, ``head``, were read already
    (to recognise its container): the file is opened once."""
    size = os.fstat(handle.fileno()).st_size
    _check_size(size, source, limits)
    from ._bytes import read_stream

    # the file's size, not the limit: a limit of a terabyte must not allocate one
    return loads(head + read_stream(handle, min(size, limits.json_bytes) + 1 - len(head)), source, limits)


def _check_size(size: int, source: str, limits: Limits) -> None:
    if size > limits.json_bytes:
        raise JumpcheckError(
            f"a JSON document of {size} bytes, more than limits.json_bytes = {limits.json_bytes} "
            "(write large records as NPZ, or raise the limit)",
            source=source,
        )


def loads(data: bytes, source: str, limits: Limits = DEFAULT) -> dict[str, Any]:
    """Parse a JSON document; the top level must be an object.

    orjson parses first (fast); whatever it rejects is parsed again by the
    standard library, which accepts NaN and Infinity (rejected later with
    their field) and says precisely what is wrong with the rest.
    """
    import orjson

    _check_size(len(data), source, limits)
    try:
        tree = orjson.loads(data)
    except orjson.JSONDecodeError:
        tree = _loads_slowly(data, source, limits)
    if not isinstance(tree, dict):
        kinds: dict[type, str] = {list: "an array", str: "a string"}
        kind = kinds.get(type(tree), type(tree).__name__)
        raise JumpcheckError(f"the top level must be a JSON object, not {kind}", source=source)
    if not _plainly_unique(tree, data, limits):
        _check_keys(data, source, limits)
    check_texts(tree, source, limits)
    return tree


#: where a key may end: a quote, then the colon (a string that holds ``":`` counts once more)
_KEY_END = re.compile(rb'"\s*:')


def _plainly_unique(tree: dict[str, Any], data: bytes, limits: Limits) -> bool:
    """Whether the parsed tree shows at once what :func:`_check_keys` would find in the text: the
    objects reached through objects and lists of objects are as many as the text's ``{`` and
    hold as many keys as the text has places where a key may end (so no key was repeated and no
    object missed), nested at most ``limits.json_depth`` deep. False leaves the question to
    :func:`_check_keys` (strings that hold ``{`` or ``":``, objects inside lists of lists)."""
    keys = objects = 0
    stack: list[tuple[dict[str, Any], int]] = [(tree, 1)]
    while stack:
        node, level = stack.pop()
        if level > limits.json_depth:
            return False
        objects += 1
        keys += len(node)
        for value in node.values():
            if isinstance(value, dict):
                stack.append((value, level + 1))
            elif isinstance(value, list) and value and isinstance(value[0], dict):
                stack.extend((item, level + 1) for item in value if isinstance(item, dict))
    return objects == data.count(b"{") and keys == len(_KEY_END.findall(data))


class _TooManyDigits(ValueError):
    pass


def _loads_slowly(data: bytes, source: str, limits: Limits) -> Any:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise JumpcheckError(f"not UTF-8 text (byte {err.start})", source=source) from None
    if not text.strip():
        raise JumpcheckError("empty file", source=source)

    def integer(digits: str) -> int:
        if len(digits.lstrip("-")) > limits.integer_digits:
            raise _TooManyDigits(len(digits.lstrip("-")))
        return int(digits)

    try:
        return json.loads(text, parse_int=integer)
    except RecursionError:
        raise JumpcheckError("not valid JSON: nested too deeply", source=source) from None
    except _TooManyDigits as err:
        raise JumpcheckError(
            f"an integer of {err.args[0]} digits, more than limits.integer_digits = {limits.integer_digits}",
            source=source,
        ) from None
    except json.JSONDecodeError as err:
        raise JumpcheckError(
            f"not valid JSON: {err.msg} at line {err.lineno} column {err.colno}", source=source
        ) from None
    except ValueError as err:  # e.g. Python's own cap on the digits of an integer
        raise JumpcheckError(f"not valid JSON: {err}", source=source) from None


def _check_keys(data: bytes, source: str, limits: Limits) -> None:
    """No object repeats a key (scanned in the raw text: the parsed tree has lost them),
    and objects nest at most ``limits.json_depth`` deep (what reads the tree recurses).

    The text is valid JSON (it parsed), so only braces and strings matter: the next ``{``,
    ``}`` and ``"`` are each found with ``bytes.find`` (memchr speed over the numbers that
    make up most of a document; each search resumes where the last of its kind stopped), and a
    string is matched whole, braces and quotes inside it skipped.
    """
    end = len(data)

    def following(char: bytes, start: int) -> int:
        found = data.find(char, start)
        return end if found < 0 else found

    scopes: list[set[str]] = []
    opening, closing, quote = following(b"{", 0), following(b"}", 0), following(b'"', 0)
    while True:
        here = min(opening, closing, quote)
        if here >= end:
            return
        if here == quote:
            match = _STRING.match(data, quote)
            assert match is not None, "the text parsed: a quote outside strings opens one"
            after = match.end()
            if match.group(1) and scopes:
                text = data[quote + 1 : match.start(1) - 1]
                # a key without escapes is its UTF-8 bytes (the document parsed: they are valid)
                key = json.loads(data[quote : match.start(1)]) if b"\\" in text else text.decode()
                if key in scopes[-1]:
                    raise JumpcheckError(f"the key {shown(key)} appears twice in one object", source=source)
                scopes[-1].add(key)
            quote = following(b'"', after)
            if opening < after:
                opening = following(b"{", after)
            if closing < after:
                closing = following(b"}", after)
        elif here == opening:
            scopes.append(set())
            if len(scopes) > limits.json_depth:
                raise JumpcheckError(
                    f"objects nested more than limits.json_depth = {limits.json_depth} deep", source=source
                )
            opening = following(b"{", here + 1)
        else:
            if scopes:
                scopes.pop()
            closing = following(b"}", here + 1)


def check_texts(tree: Any, source: str, limits: Limits, path: str = "") -> None:
    """Texts in the tree's objects (keys and values): bounded, valid Unicode (also the trees
    of hierarchical containers)."""
    named = isinstance(tree, dict)
    items = tree.items() if named else enumerate(tree)
    for key, value in items:
        for text in (key, value):
            if isinstance(text, str) and not _fine(text, limits):
                _check_text(text, source, _where(path, key, named), limits)
        nested = isinstance(value, list) and value and isinstance(value[0], (dict, str))
        if isinstance(value, dict) or nested:
            check_texts(value, source, limits, _where(path, key, named))


def _where(path: str, key: Any, named: bool) -> str:
    return f"{path}.{key}".lstrip(".") if named else f"{path}[{key}]"


def _fine(text: str, limits: Limits) -> bool:
    """Whether :func:`_check_text` passes ``text`` (asked first: the message's field is made
    only for a text that fails)."""
    if len(text) > limits.string_chars:
        return False
    if text.isascii():
        return True
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _check_text(text: str, source: str, where: str, limits: Limits) -> None:
    if len(text) > limits.string_chars:
        raise JumpcheckError(
            f"a text of {len(text)} characters, more than limits.string_chars = {limits.string_chars}",
            source=source,
            field=where,
        )
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        message = "not valid Unicode text (a lone surrogate)"
        raise JumpcheckError(message, source=source, field=where) from None


def dumps(tree: dict[str, Any]) -> bytes:
    """A tree as indented JSON (numbers in full precision)."""
    import orjson

    from ..report import plain

    return orjson.dumps(plain(tree), option=orjson.OPT_INDENT_2) + b"\n"


__all__ = [
    "check_texts",
    "dumps",
    "loads",
    "read",
]
