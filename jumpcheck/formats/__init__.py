"""jumpcheck's input formats, one module per body.

Each body module defines its blocks as tables of fields (:mod:`._spec`);
:func:`document_block` of a body validates at run time without pydantic, and
:func:`pydantic_model` gives the equivalent pydantic v2 model, e.g.
``jumpcheck.formats.pydantic_model(jumpcheck.formats.string.DOCUMENT)``.
"""

from ._spec import Block, Field, Record, pydantic_model, validate

__all__ = ["Block", "Field", "Record", "pydantic_model", "validate"]
