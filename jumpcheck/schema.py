"""The JSON Schema of jump-state documents, generated from the pydantic models."""

from __future__ import annotations

import json
from typing import Annotated, Any, Union


def jump_schema() -> dict[str, Any]:
    """The schema of a jump-state document of any body, discriminated by ``body``."""
    from pydantic import Field, TypeAdapter

    from .bodies import BODIES
    from .models import pydantic_model

    models = tuple(pydantic_model(b.document) for b in BODIES.values())
    if len(models) == 1:
        adapter = TypeAdapter(models[0])
    else:
        adapter = TypeAdapter(Annotated[Union[models], Field(discriminator="body")])  # noqa: UP007
    out = adapter.json_schema()
    out = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "jumpcheck jump-state document",
        **out,
    }
    return out


def schema_json() -> str:
    """The schema as indented JSON text with a final newline."""
    return json.dumps(jump_schema(), indent=2, ensure_ascii=False) + "\n"
