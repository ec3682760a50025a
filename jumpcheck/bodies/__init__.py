"""The registry of bodies: name -> :class:`~jumpcheck.bodies._base.Body`.

Bodies are imported when first used, so that checking a string never loads
the sheet's or the elastica's modules.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping

from ._base import Body

#: body name -> "module:Class" within this package
_REGISTRY = {"string": "string:String", "sheet": "sheet:Sheet", "elastica": "elastica:Elastica"}


class _Bodies(Mapping[str, type[Body]]):
    """A read-only mapping that imports a body's module on first access."""

    def __getitem__(self, name: str) -> type[Body]:
        module, _, cls = _REGISTRY[name].partition(":")
        return getattr(importlib.import_module(f".{module}", __name__), cls)

    def __iter__(self) -> Iterator[str]:
        return iter(_REGISTRY)

    def __len__(self) -> int:
        return len(_REGISTRY)


BODIES: Mapping[str, type[Body]] = _Bodies()


def get(name: str) -> type[Body]:
    """The body called ``name`` (KeyError if there is none)."""
    return BODIES[name]


def all_check_ids() -> set[str]:
    """Every check id of every body (for validating --skip and --only)."""
    return {c.id for b in BODIES.values() for c in b.checks}


__all__ = ["BODIES", "Body", "all_check_ids", "get"]
