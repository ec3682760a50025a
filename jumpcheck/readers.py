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
from typing import TYPE_CHECKING, Any

from .containers import CONTAINERS, Container, by_magic, by_suffix, read_stream
from .errors import JumpcheckError
from .limits import DEFAULT, Limits

if TYPE_CHECKING:
    from .containers._layout import Names, RoleMap

STDIN = "-"
#: bytes read to recognise a container by its content
_MAGIC_BYTES = 8


def read_tree(
    path: str | os.PathLike[str],
    limits: Limits = DEFAULT,
    roles: RoleMap | None = None,
    names: Names | None = None,
) -> dict[str, Any]:
    """Read ``path`` (``-`` for standard input) into a tree.

    Only regular files are opened (following symbolic links): a FIFO or a
    device could block or never end; ``-`` reads a stream. A directory is read
    only when it is a directory container's (a ``.zarr`` store). ``roles`` map
    the arrays of hierarchical files in other layouts (see
    :mod:`jumpcheck.containers._layout`); ``FILE::/GROUP`` selects a group. ``names`` checks
    a document's member names before any of its arrays is read (containers that can).
    """
    source = os.fspath(path)
    if source == STDIN:
        data = read_stream(sys.stdin.buffer, limits.json_bytes + 1)
        container = by_magic(data[:_MAGIC_BYTES]) or CONTAINERS["json"]
        reader = container.implementation(source)
        tree: dict[str, Any] = reader.loads(data, source, limits, **_keywords(container, roles, names))
        return tree
    source, group = split_group(source)
    if os.path.isdir(source):
        return _read_directory(source, os.fspath(path), group, limits, roles, names)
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
            container = by_magic(head, prefer=by_suffix(source)) or by_suffix(source) or CONTAINERS["json"]
            reader = container.implementation(source)
            if hasattr(reader, "read_open") and group is None and not _keywords(container, roles, names):
                opened: dict[str, Any] = reader.read_open(handle, head, source, limits)  # opened once
                return opened
        if container.hierarchical:
            keywords = _keywords(container, roles, names)
            grouped: dict[str, Any] = reader.read(source, os.fspath(path), limits, group=group, **keywords)
            return grouped
        if group is not None:
            raise JumpcheckError(f"{container.name} files have no groups (::{group})", source=source)
        flat: dict[str, Any] = reader.read(source, source, limits, **_keywords(container, roles, names))
        return flat
    except FileNotFoundError:
        raise JumpcheckError("no such file", source=source) from None
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=source) from None


def _keywords(container: Container, roles: RoleMap | None, names: Names | None) -> dict[str, Any]:
    """The keywords a container's read and loads take beyond (path, source, limits)."""
    out: dict[str, Any] = {"roles": roles} if container.hierarchical else {}
    if container.names:
        out["names"] = names
    return out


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


def _read_directory(
    source: str, label: str, group: str | None, limits: Limits, roles: RoleMap | None, names: Names | None
) -> dict[str, Any]:
    """A document that is a directory (a Zarr store)."""
    container = _directory_container(source)
    tree: dict[str, Any] = container.implementation(label).read(
        source, label, limits, group=group, **_keywords(container, roles, names)
    )
    return tree


__all__ = [
    "GROUP_SEPARATOR",
    "STDIN",
    "read_tree",
    "split_group",
]
