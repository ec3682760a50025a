"""The built-in models, written as a researcher writes a model file."""

__all__ = ["BUILTIN"]

#: built-in model name -> module in jumpcheck.lagrangian.builtin
BUILTIN = {"string": "string", "elastica": "elastica", "extensible-string": "extensible_string"}
