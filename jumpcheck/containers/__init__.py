"""The registry of containers: the file formats that hold a document's tree.

A container is a name, the suffixes and leading bytes ("magic") that identify
it, and a module with ``read(path, source, limits) -> tree``, ``loads(data,
source, limits) -> tree`` (from bytes, for standard input) and
``dumps(tree) -> bytes``; ``limits`` is a :class:`jumpcheck.limits.Limits`. The
reader, the batch expansion (which files below a directory are documents),
the writers and the pre-commit hook's file pattern all read this table, so a
new container is one module and one line here. Containers whose library is an
optional extra name it: using one without it is a one-line error saying what
to install.

Two flags extend the contract:

- ``hierarchical``: the container holds groups (HDF5, Zarr, netCDF). Its
  ``read`` and ``loads`` also take the keywords ``group`` (the path of the
  group to read, from ``FILE::/GROUP``) and ``roles`` (a
  :class:`._layout.RoleMap`: how arrays of files in other layouts map onto
  the document's fields); :mod:`._layout` turns its groups into the tree.
- ``names``: its ``read`` and ``loads`` also take the keyword ``names``: a
  check of a document's member names (:data:`._layout.Names`), run on the
  names, attributes and declared shapes before any array is read, so that an
  unknown member is refused before it costs anything (hierarchical containers
  and NPZ).
- ``directory``: a document of this container is a directory (a Zarr store),
  not a file. It has ``read`` and ``write(tree, path)`` instead of ``loads``
  and ``dumps``; batch expansion takes such a directory as one document and
  does not look inside it. Any container may define ``write(tree, path)``
  (writing atomically); :func:`jumpcheck.writers.write_tree` uses it when
  there is one and ``dumps`` otherwise.

When two containers share leading bytes (a netCDF-4 file is an HDF5 file),
the one the suffix names wins.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from types import ModuleType
from typing import BinaryIO

from ..errors import JumpcheckError

#: the leading bytes of every HDF5 file (netCDF-4 files included)
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


@dataclass(frozen=True)
class Container:
    name: str
    #: file name endings (lower case) that select this container
    suffixes: tuple[str, ...]
    #: leading bytes of a file of this container (empty: not recognisable by content)
    magic: tuple[bytes, ...]
    #: the module implementing read, loads and dumps
    module: str
    #: the optional dependency it needs, and the extra that installs it
    requires: str | None = None
    extra: str | None = None
    #: holds groups: read(..., group=, roles=) (see the module docstring)
    hierarchical: bool = False
    #: a document is a directory (read and write, no loads and dumps)
    directory: bool = False
    #: read and loads take names= (see the module docstring)
    names: bool = False

    def implementation(self, source: str | None = None) -> ModuleType:
        """The container's module; a missing optional dependency is a JumpcheckError."""
        if self.requires is not None:
            try:
                importlib.import_module(self.requires)
            except ImportError:
                raise JumpcheckError(
                    f'reading {self.name} needs {self.requires}: pip install "jumpcheck[{self.extra}]"',
                    source=source,
                ) from None
        return importlib.import_module(self.module)


CONTAINERS: dict[str, Container] = {
    "json": Container("json", (".json",), (), "jumpcheck.containers.json"),
    "npz": Container("npz", (".npz",), (b"PK\x03\x04",), "jumpcheck.containers.npz", names=True),
    "hdf5": Container(
        "hdf5",
        (".h5", ".hdf5"),
        (HDF5_MAGIC,),
        "jumpcheck.containers.hdf5",
        "h5py",
        "hdf5",
        hierarchical=True,
        names=True,
    ),
    "zarr": Container(
        "zarr",
        (".zarr",),
        (),
        "jumpcheck.containers.zarr",
        "zarr",
        "zarr",
        hierarchical=True,
        directory=True,
        names=True,
    ),
    "netcdf": Container(
        "netcdf",
        (".nc",),
        (b"CDF\x01", b"CDF\x02", b"CDF\x05", HDF5_MAGIC),
        "jumpcheck.containers.netcdf",
        "xarray",
        "xarray",
        hierarchical=True,
        names=True,
    ),
}


def suffixes() -> tuple[str, ...]:
    """Every suffix of every container (the documents a directory holds)."""
    return tuple(s for c in CONTAINERS.values() for s in c.suffixes)


def by_suffix(path: str | os.PathLike[str]) -> Container | None:
    """The container whose suffix ends ``path``, or None."""
    name = os.fspath(path).lower()
    return next((c for c in CONTAINERS.values() if name.endswith(c.suffixes)), None)


def by_magic(head: bytes, prefer: Container | None = None) -> Container | None:
    """The container whose leading bytes ``head`` starts with, or None; ``prefer`` (the one a
    suffix names) when it is one of several that match."""
    found = [c for c in CONTAINERS.values() if any(head.startswith(m) for m in c.magic)]
    return prefer if prefer in found else next(iter(found), None)


def read_stream(stream: BinaryIO, most: int) -> bytes:
    """At most ``most`` bytes of ``stream``, read a block at a time (never a buffer of ``most``
    bytes allocated up front: a limit may be far larger than memory)."""
    blocks: list[bytes] = []
    left = most
    while left > 0:
        block = stream.read(min(left, 1 << 20))
        if not block:
            break
        blocks.append(block)
        left -= len(block)
    return b"".join(blocks)


def directories() -> tuple[str, ...]:
    """The suffixes of containers whose documents are directories (``.zarr``)."""
    return tuple(s for c in CONTAINERS.values() if c.directory for s in c.suffixes)


def files_pattern() -> str:
    """The regular expression of document file names (the pre-commit hook's ``files``; a
    directory is no file pre-commit could pass)."""
    ends = sorted(s.lstrip(".") for c in CONTAINERS.values() if not c.directory for s in c.suffixes)
    return r"\.(" + "|".join(ends) + ")$"


__all__ = [
    "CONTAINERS",
    "HDF5_MAGIC",
    "Container",
    "by_magic",
    "by_suffix",
    "directories",
    "files_pattern",
    "read_stream",
    "suffixes",
]
