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
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from types import ModuleType

from ..errors import JumpcheckError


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

    def implementation(self, source: str | None = None) -> ModuleType:
        """The container's module; a missing optional dependency is a JumpcheckError."""
        if self.requires is not None:
            try:
                importlib.import_module(self.requires)
            except ImportError:
                raise JumpcheckError(
                    f"reading {self.name} needs {self.requires}: pip install \"jumpcheck[{self.extra}]\"",
                    source=source,
                ) from None
        return importlib.import_module(self.module)


CONTAINERS: dict[str, Container] = {
    "json": Container("json", (".json",), (), "jumpcheck.containers.json"),
    "npz": Container("npz", (".npz",), (b"PK\x03\x04",), "jumpcheck.containers.npz"),
}


def suffixes() -> tuple[str, ...]:
    """Every suffix of every container (the documents a directory holds)."""
    return tuple(s for c in CONTAINERS.values() for s in c.suffixes)


def by_suffix(path: str | os.PathLike[str]) -> Container | None:
    """The container whose suffix ends ``path``, or None."""
    name = os.fspath(path).lower()
    return next((c for c in CONTAINERS.values() if name.endswith(c.suffixes)), None)


def by_magic(head: bytes) -> Container | None:
    """The container whose leading bytes ``head`` starts with, or None."""
    return next((c for c in CONTAINERS.values() if any(head.startswith(m) for m in c.magic)), None)


def files_pattern() -> str:
    """The regular expression of document file names (the pre-commit hook's ``files``)."""
    ends = sorted(s.lstrip(".") for s in suffixes())
    return r"\.(" + "|".join(ends) + ")$"


__all__ = ["CONTAINERS", "Container", "by_magic", "by_suffix", "files_pattern", "suffixes"]
