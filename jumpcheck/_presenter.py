"""How a result object shows itself (``str(report)``, a notebook's ``_repr_html_``), without
:mod:`jumpcheck.report` depending on the renderers, which build on it.

:func:`show` calls the presenter given to :func:`install`. The package
(``jumpcheck/__init__.py``, which runs before any of its modules) installs
:func:`jumpcheck.render.present`, imported at its first use: ``import jumpcheck``
loads no renderer.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["Presenter", "install", "show"]

#: ``presenter(report, fmt)``: the report (a :class:`~jumpcheck.report.Report`) as ``fmt``
#: (``"text"``, or ``"html"`` for a notebook's fragment)
Presenter = Callable[[Any, str], str]

_installed: list[Presenter] = []


def install(presenter: Presenter) -> None:
    """Use ``presenter`` to show reports from now on."""
    _installed[:] = [presenter]


def show(report: Any, fmt: str) -> str:
    """``report`` as text (``fmt="text"``, as ``jumpcheck validate`` prints it) or as an HTML
    fragment (``"html"``)."""
    if not _installed:  # jumpcheck/__init__.py installs one before any module of jumpcheck runs
        raise RuntimeError("no presenter installed for jumpcheck reports")
    return _installed[0](report, fmt)
