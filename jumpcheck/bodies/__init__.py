"""The registry of bodies: name -> :class:`~jumpcheck.bodies._base.Body`."""

from __future__ import annotations

from ._base import Body
from .elastica import Elastica
from .sheet import Sheet
from .string import String

BODIES: dict[str, type[Body]] = {b.name: b for b in (String, Sheet, Elastica)}


def get(name: str) -> type[Body]:
    """The body called ``name`` (KeyError if there is none)."""
    return BODIES[name]


def all_check_ids() -> set[str]:
    """Every check id of every body (for validating --skip and --only)."""
    return {c.id for b in BODIES.values() for c in b.checks}


__all__ = ["BODIES", "Body", "all_check_ids", "get"]
