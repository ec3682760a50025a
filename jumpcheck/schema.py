"""The JSON Schemas of jumpcheck's documents, generated from the pydantic models.

Two kinds, each discriminated by ``body``: jump-state documents (SPEC §6.1)
and field documents (SPEC §6.2, for the bodies whose fields can be extracted).
``schemas/`` holds both, kept in step with the models by a test.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Union

#: document kind -> (file name in schemas/, title)
KINDS = {
    "jump": ("jump.schema.json", "jumpcheck jump-state document"),
    "fields": ("fields.schema.json", "jumpcheck field document"),
}


def _blocks(kind: str) -> list:
    from .bodies import BODIES
    from .documents import block_of

    bodies = list(BODIES)
    if kind == "fields":
        from .extract import RECIPES

        bodies = [b for b in bodies if b in RECIPES]
    return [block_of({"kind": kind, "body": b}) for b in bodies]


def document_schema(kind: str = "jump") -> dict[str, Any]:
    """The schema of a document of ``kind`` ("jump" or "fields") of any body."""
    from pydantic import Field, TypeAdapter

    from .models import pydantic_model

    models = tuple(pydantic_model(block) for block in _blocks(kind))
    if len(models) == 1:
        adapter = TypeAdapter(models[0])
    else:
        adapter = TypeAdapter(Annotated[Union[models], Field(discriminator="body")])  # noqa: UP007
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": KINDS[kind][1],
        **adapter.json_schema(),
    }


def jump_schema() -> dict[str, Any]:
    """The schema of a jump-state document of any body."""
    return document_schema("jump")


def schema_json(kind: str = "jump") -> str:
    """The schema as indented JSON text with a final newline."""
    return json.dumps(document_schema(kind), indent=2, ensure_ascii=False) + "\n"
