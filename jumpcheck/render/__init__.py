"""Renderers: the only place that formats output. A registry of name -> class.

A renderer turns a :class:`~jumpcheck.report.Report` into text of one
format. ``--format`` takes its choices from :data:`RENDERERS`, so adding a
format is adding a module and a line here; the command line does not change.
Renderer modules are imported only when used (rich is heavy).
"""

from __future__ import annotations

import importlib

from ._base import Renderer, RenderOptions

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


__all__ = ["RENDERERS", "RenderOptions", "Renderer", "get"]
