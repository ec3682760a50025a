"""The only module that opens input files: a path (or standard input) -> a plain tree.

A tree is nested dicts whose leaves are JSON values or numpy arrays. The
container is chosen by the file's leading bytes, else by its suffix, else
JSON (see :mod:`jumpcheck.containers`). Every failure is a
:class:`~jumpcheck.errors.JumpcheckError` naming the file.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING, Any

from .containers import CONTAINERS, Container, by_magic, by_suffix
from .errors import JumpcheckError

if TYPE_CHECKING:
    from .containers._layout import RoleMap

STDIN = "-"
#: bytes read to recognise a container by its content
_MAGIC_BYTES = 8


def read_tree(path: str | os.PathLike[str], roles: RoleMap | None = None) -> dict[str, Any]:
    """Read ``path`` (``-`` for standard input) into a tree; ``roles`` map the arrays of
    hierarchical files in other layouts (see :mod:`jumpcheck.containers._layout`)."""
    source = os.fspath(path)
    if source == STDIN:
        data = sys.stdin.buffer.read()
        container = by_magic(data[:_MAGIC_BYTES]) or CONTAINERS["json"]
        if container.hierarchical:
            return container.implementation(source).loads(data, source, roles=roles)
        return container.implementation(source).loads(data, source)
    source, group = split_group(source)
    if os.path.isdir(source):
        return _read_directory(source, os.fspath(path), group, roles)
    try:
        with open(source, "rb") as handle:
            head = handle.read(_MAGIC_BYTES)
        container = by_magic(head, prefer=by_suffix(source)) or by_suffix(source) or CONTAINERS["json"]
        if container.hierarchical:
            return container.implementation(source).read(source, os.fspath(path), group=group, roles=roles)
        if group is not None:
            raise JumpcheckError(f"{container.name} files have no groups (::{group})", source=source)
        return container.implementation(source).read(source, source)
    except FileNotFoundError:
        raise JumpcheckError("no such file", source=source) from None
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=source) from None


# ---- hierarchical containers: FILE::/GROUP, and documents that are directories ----------------
#: separates a file from the group inside it: ``run.h5::/particles/chain``
GROUP_SEPARATOR = "::"


def split_group(source: str) -> tuple[str, str | None]:
    """``("run.h5", "/group")`` for ``run.h5::/group`` (unless a file has that whole name)."""
    if GROUP_SEPARATOR not in source or os.path.exists(source):
        return source, None
    file, _, group = source.rpartition(GROUP_SEPARATOR)
    return file, group or "/"


def _directory_container(source: str) -> Container:
    container = by_suffix(source.rstrip("/" + os.sep))
    if container is None or not container.directory:
        raise JumpcheckError("is a directory, not a file", source=source)
    return container


def _read_directory(source: str, label: str, group: str | None, roles: RoleMap | None) -> dict[str, Any]:
    """A document that is a directory (a Zarr store)."""
    container = _directory_container(source)
    return container.implementation(label).read(source, label, group=group, roles=roles)
