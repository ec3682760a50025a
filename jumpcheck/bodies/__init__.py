"""The registry of bodies: name -> :class:`~jumpcheck.bodies._base.Body`.

The built-in bodies are imported when first used, so that checking a string
never loads the sheet's or the elastica's modules. :func:`register` adds a
body at run time (a body derived from a model, or a test's own).

A body derived from a model (:mod:`jumpcheck.lagrangian.body`) is registered
as ``model:NAME``; its documents say ``"body": "model"`` and name the model
(``"model": NAME``), and :func:`for_document` finds its body.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import Any

from ..quantities import SupplyInfo
from ._base import Body, sample_coordinate

#: built-in body name -> "module:Class" within this package
_BUILTIN = {
    "string": "string:String",
    "sheet": "sheet:Sheet",
    "elastica": "elastica:Elastica",
    "sheet-tip": "tip:SheetTip",
}
#: bodies registered at run time
_ADDED: dict[str, type[Body]] = {}
#: the ``body`` of a model's documents, and the prefix of the registered names of model bodies
MODEL = "model"
MODEL_PREFIX = "model:"


def model_key(model: str) -> str:
    """The registry name of the body derived from the model called ``model``."""
    return MODEL_PREFIX + model


def is_model(name: str) -> bool:
    """Whether a registry name is a model's body."""
    return name.startswith(MODEL_PREFIX)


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


def for_document(document: Any) -> type[Body]:
    """The body of a validated document (a model's document names its model)."""
    if document.body == MODEL:
        return BODIES[model_key(document.model)]
    return BODIES[document.body]


def document_bodies() -> list[str]:
    """The names a document's ``body`` may take: every body's except the models', then ``model``."""
    return [name for name in BODIES if not is_model(name)] + [MODEL]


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


def all_supplies() -> list[tuple[SupplyInfo, ...]]:
    """The supply table of every body, in registry order."""
    return [b.supplies for b in BODIES.values()]


__all__ = [
    "BODIES",
    "MODEL",
    "Body",
    "all_check_ids",
    "all_supplies",
    "document_bodies",
    "for_document",
    "get",
    "is_model",
    "model_key",
    "register",
    "sample_coordinate",
    "unregister",
]
