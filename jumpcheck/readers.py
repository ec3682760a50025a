"""The only module that opens input files: a path (or standard input) -> a plain tree.

A tree is nested dicts whose leaves are JSON values or numpy arrays. The
container is chosen by the file's leading bytes, else by its suffix, else
JSON (see :mod:`jumpcheck.containers`). Every failure is a
:class:`~jumpcheck.errors.JumpcheckError` naming the file.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from .containers import CONTAINERS, by_magic, by_suffix
from .errors import JumpcheckError

STDIN = "-"
#: bytes read to recognise a container by its content
_MAGIC_BYTES = 8


def read_tree(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read ``path`` (``-`` for standard input) into a tree."""
    source = os.fspath(path)
    if source == STDIN:
        data = sys.stdin.buffer.read()
        container = by_magic(data[:_MAGIC_BYTES]) or CONTAINERS["json"]
        return container.implementation(source).loads(data, source)
    if os.path.isdir(source):
        raise JumpcheckError("is a directory, not a file", source=source)
    try:
        with open(source, "rb") as handle:
            head = handle.read(_MAGIC_BYTES)
        container = by_magic(head) or by_suffix(source) or CONTAINERS["json"]
        return container.implementation(source).read(source, source)
    except FileNotFoundError:
        raise JumpcheckError("no such file", source=source) from None
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=source) from None
