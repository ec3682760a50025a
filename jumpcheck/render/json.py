"""The JSON report of docs/reference/spec.md §7."""

from __future__ import annotations

from typing import TextIO

from ..report import Report
from ._base import Renderer, RenderOptions


class JsonRenderer(Renderer):
    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        import orjson

        data = report.to_dict(options.per_sample)
        option = orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY
        stream.write(orjson.dumps(data, option=option).decode() + "\n")


__all__ = [
    "JsonRenderer",
]
