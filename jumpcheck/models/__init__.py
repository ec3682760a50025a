"""Pydantic models of jumpcheck's input documents, one module per body."""

from ._base import JumpDocumentBase, Supplies, Tolerance

__all__ = ["JumpDocumentBase", "Supplies", "Tolerance"]
