"""The JSON Schemas of jumpcheck's documents, generated from the pydantic models.

Two kinds, each discriminated by ``body``: jump-state documents (docs/reference/spec.md §6.1)
and field documents (docs/reference/spec.md §6.2, for the bodies whose fields can be extracted).
``schemas/`` holds both, kept in step with the models by a test.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Annotated, Any, Union

if TYPE_CHECKING:
    from .formats._spec import Block
    from .lagrangian.body import ModelBody

#: document kind -> (file name in schemas/, title)
KINDS = {
    "jump": ("jump.schema.json", "jumpcheck jump-state document"),
    "fields": ("fields.schema.json", "jumpcheck field document"),
}


def _blocks(kind: str) -> list[Block]:
    from .bodies import BODIES, is_model
    from .documents import block_of

    bodies = [b for b in BODIES if not is_model(b)]  # a model's documents: document_schema(kind, body)
    if kind == "fields":
        from .extraction import RECIPES

        bodies = [b for b in bodies if b in RECIPES or b in ("sheet-tip", "sheet")]
    return [block_of({"kind": kind, "body": b}) for b in bodies]


def document_schema(kind: str = "jump", body: type[ModelBody] | None = None) -> dict[str, Any]:
    """The schema of a document of ``kind`` ("jump" or "fields") of any built-in body, or of the
    model body ``body`` (see :func:`jumpcheck.lagrangian.body.model_body`)."""
    from pydantic import Field, TypeAdapter

    from .documents import format_of
    from .formats import pydantic_model

    blocks = _blocks(kind) if body is None else [format_of(body, kind)]
    models = tuple(pydantic_model(block) for block in blocks)
    if len(models) == 1:
        adapter: TypeAdapter[Any] = TypeAdapter(models[0])
    else:
        # a union of the models made at run time: a type to pydantic, a value to mypy
        union: Any = Annotated[Union[models], Field(discriminator="body")]  # noqa: UP007
        adapter = TypeAdapter(union)
    schema = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": KINDS[kind][1],
        **adapter.json_schema(),
    }
    if body is not None:
        schema["title"] = f"{KINDS[kind][1]} of the model {body.model_name}"
    return schema


def jump_schema() -> dict[str, Any]:
    """The schema of a jump-state document of any body."""
    return document_schema("jump")


def schema_json(kind: str = "jump", body: type[ModelBody] | None = None) -> str:
    """The schema as indented JSON text with a final newline."""
    return json.dumps(document_schema(kind, body), indent=2, ensure_ascii=False) + "\n"


__all__ = [
    "KINDS",
    "document_schema",
    "jump_schema",
    "schema_json",
]
