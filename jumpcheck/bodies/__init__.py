"""The registry of bodies: name -> :class:`~jumpcheck.bodies._base.Body`.

The built-in bodies are imported when first used, so that checking a string
never loads the sheet's or the elastica's modules. :func:`register` adds a
body at run time (a body derived from a model, or a test's own).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping

from ._base import Body

#: built-in body name -> "module:Class" within this package
_BUILTIN = {"string": "string:String", "sheet": "sheet:Sheet", "elastica": "elastica:Elastica"}
#: bodies registered at run time
_ADDED: dict[str, type[Body]] = {}


class _Bodies(Mapping[str, type[Body]]):
    """A read-only mapping that imports a built-in body's module on first access."""

    def __getitem__(self, name: str) -> type[Body]:
        if name in _ADDED:
            return _ADDED[name]
        module, _, cls = _BUILTIN[name].partition(":")
        return getattr(importlib.import_module(f".{module}", __name__), cls)

    def __iter__(self) -> Iterator[str]:
        yield from _BUILTIN
        yield from (name for name in _ADDED if name not in _BUILTIN)

    def __len__(self) -> int:
        return len(_BUILTIN) + sum(name not in _BUILTIN for name in _ADDED)


BODIES: Mapping[str, type[Body]] = _Bodies()


def get(name: str) -> type[Body]:
    """The body called ``name`` (KeyError if there is none)."""
    return BODIES[name]


def register(body: type[Body]) -> type[Body]:
    """Add ``body`` under ``body.name`` (replacing a body registered earlier under that name)."""
    if body.name in _BUILTIN:
        raise ValueError(f"{body.name!r} is a built-in body")
    _ADDED[body.name] = body
    return body


def unregister(name: str) -> None:
    """Remove a body added with :func:`register`."""
    _ADDED.pop(name, None)


def all_check_ids() -> set[str]:
    """Every check id of every body (for validating --skip and --only)."""
    return {c.id for b in BODIES.values() for c in b.checks}


def all_supplies() -> list[tuple]:
    """The supply table of every body, in registry order."""
    return [b.supplies for b in BODIES.values()]


__all__ = ["BODIES", "Body", "all_check_ids", "all_supplies", "get", "register", "unregister"]
