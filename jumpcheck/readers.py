"""The only module that opens input files: a path (or standard input) -> a plain tree.

A tree is nested dicts whose leaves are JSON values or numpy arrays. The
container is chosen by the file's leading bytes, else by its suffix, else
JSON (see :mod:`jumpcheck.containers`). Every failure is a
:class:`~jumpcheck.errors.JumpcheckError` naming the file.
"""

from __future__ import annotations

import os
import stat
import sys
from typing import Any

from .containers import CONTAINERS, by_magic, by_suffix
from .errors import JumpcheckError
from .limits import DEFAULT, Limits

STDIN = "-"
#: bytes read to recognise a container by its content
_MAGIC_BYTES = 8


def read_tree(path: str | os.PathLike[str], limits: Limits = DEFAULT) -> dict[str, Any]:
    """Read ``path`` (``-`` for standard input) into a tree.

    Only regular files are opened (following symbolic links): a FIFO or a
    device could block or never end; ``-`` reads a stream.
    """
    source = os.fspath(path)
    if source == STDIN:
        data = sys.stdin.buffer.read(limits.json_bytes + 1)
        container = by_magic(data[:_MAGIC_BYTES]) or CONTAINERS["json"]
        return container.implementation(source).loads(data, source, limits)
    try:
        mode = os.stat(source).st_mode
        if stat.S_ISDIR(mode):
            raise JumpcheckError("is a directory, not a file", source=source)
        if not stat.S_ISREG(mode):
            raise JumpcheckError(
                "is not a regular file (a FIFO, a socket or a device); use '-' to read a stream",
                source=source,
            )
        with open(source, "rb") as handle:
            head = handle.read(_MAGIC_BYTES)
        container = by_magic(head) or by_suffix(source) or CONTAINERS["json"]
        return container.implementation(source).read(source, source, limits)
    except FileNotFoundError:
        raise JumpcheckError("no such file", source=source) from None
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=source) from None
