"""Renderers: the only place that formats output. A registry of name -> class.

A renderer turns a :class:`~jumpcheck.report.Report` into text of one
format. ``--format`` takes its choices from :data:`RENDERERS`, so adding a
format is adding a module and a line here; the command line does not change.
Renderer modules are imported only when used (rich is heavy).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from ._base import CaseParts, PartsRenderer, Renderer, RenderOptions

if TYPE_CHECKING:
    from ..report import Report

#: format name -> "module:Class" (imported lazily)
RENDERERS: dict[str, str] = {
    "text": "jumpcheck.render.text:TextRenderer",
    "json": "jumpcheck.render.json:JsonRenderer",
    "jsonl": "jumpcheck.render.jsonl:JsonLinesRenderer",
    "csv": "jumpcheck.render.csv:CsvRenderer",
    "junit": "jumpcheck.render.junit:JUnitRenderer",
    "github": "jumpcheck.render.github:GitHubRenderer",
    "html": "jumpcheck.render.html:HtmlRenderer",
}


def get(name: str) -> Renderer:
    """An instance of the renderer registered as ``name``."""
    module, _, cls = RENDERERS[name].partition(":")
    renderer: Renderer = getattr(importlib.import_module(module), cls)()
    return renderer


def present(report: Report, fmt: str) -> str:
    """``str(report)`` (``fmt="text"``) and a notebook's ``_repr_html_`` (``"html"``: the page of
    ``--format html`` without its ``<head>``); ``jumpcheck`` installs this function as the
    reports' presenter (:mod:`jumpcheck._presenter`)."""
    if fmt == "html":
        from .html import fragment

        return fragment(report)
    return get(fmt).render(report)


__all__ = ["RENDERERS", "CaseParts", "PartsRenderer", "RenderOptions", "Renderer", "get", "present"]
