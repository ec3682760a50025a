"""The optional dependency of models (sympy, the extra ``jumpcheck[models]``)."""

from __future__ import annotations

__all__ = ["require_sympy"]


def require_sympy(source: str | None = None) -> None:
    """Raise :class:`~jumpcheck.errors.MissingExtra` (one line naming ``jumpcheck[models]``)
    when sympy is not installed; called before anything of a model is imported."""
    from ..errors import require

    require("sympy", "models", "models need sympy", source=source)
