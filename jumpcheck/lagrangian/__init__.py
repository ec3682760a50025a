"""Jump conditions derived from a Lagrangian density (issue 17).

A *model* (a small trusted Python module, see :mod:`jumpcheck.lagrangian.model`)
declares a body's fields, parameters, density and constraints; :func:`derive`
applies the seed paper's method to it (vary the one-sided action with a moving
boundary, time derivative first) and :func:`kernels` turns the result into
vectorized numpy functions of named one-sided arrays.

Importing this package does not import sympy; the names below load it on
first use (sympy is the optional extra ``jumpcheck[models]``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._extra import require_sympy as require_sympy  # re-exported: the CLI and documents call it
from .builtin import BUILTIN

__all__ = [
    "BUILTIN",
    "Derivation",
    "Kernels",
    "Model",
    "Term",
    "derive",
    "document_block",
    "dot",
    "equations_latex",
    "equations_text",
    "jump",
    "kernels",
    "load_model",
    "norm",
]

if TYPE_CHECKING:
    from ..kernels._jump import Term, jump
    from .codegen import Kernels, kernels
    from .derivation import Derivation, derive
    from .document import document_block
    from .loader import load_model
    from .model import Model, dot, norm
    from .render import equations_latex, equations_text

_LAZY = {
    # the one kernel convention (jumpcheck.kernels._jump): the generated kernels return Terms
    "Term": "..kernels._jump",
    "jump": "..kernels._jump",
    "Kernels": "codegen",
    "kernels": "codegen",
    "Derivation": "derivation",
    "derive": "derivation",
    "document_block": "document",
    "load_model": "loader",
    "Model": "model",
    "dot": "model",
    "norm": "model",
    "equations_latex": "render",
    "equations_text": "render",
}


#: the lazy names whose modules work without sympy
_WITHOUT_SYMPY = {"Term", "jump", "load_model"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        if name not in _WITHOUT_SYMPY:
            require_sympy()
        module = _LAZY[name]
        relative = module if module.startswith(".") else f".{module}"
        return getattr(importlib.import_module(relative, __name__), name)
    raise AttributeError(f"module 'jumpcheck.lagrangian' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
