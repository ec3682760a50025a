"""The only module that writes files: trees in any container, reports as text.

Every write is atomic: a temporary file in the target's folder, then a rename,
so an interrupted run never leaves a partial file behind.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from .containers import CONTAINERS, by_suffix


@contextmanager
def atomic_open(path: str | os.PathLike[str], *, text: bool = True) -> Iterator[IO[Any]]:
    """A handle on a temporary file beside ``path``, renamed onto it when the block ends.

    If the block raises (a renderer fails half-way, the disk fills up), the
    temporary file is removed and ``path`` is left as it was. Text is UTF-8 and
    written as given (no newline translation).
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        mode = {"mode": "w", "encoding": "utf-8", "newline": ""} if text else {"mode": "wb"}
        with os.fdopen(fd, **mode) as handle:
            yield handle
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    with atomic_open(path, text=False) as handle:
        handle.write(data)


def write_tree(tree: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Write a tree in the container its suffix names (JSON when none does): through the
    container's own ``write(tree, path)`` when it has one (a Zarr store is a directory), else
    its ``dumps`` and an atomic write."""
    container = by_suffix(path) or CONTAINERS["json"]
    module = container.implementation(os.fspath(path))
    if hasattr(module, "write"):
        module.write(tree, path)
    else:
        atomic_write(path, module.dumps(tree))
