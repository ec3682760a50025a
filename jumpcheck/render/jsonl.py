"""JSON Lines: one case object per line (the keys of the JSON report's cases), then one
line per input error (``{"source", "message"}``, as under the JSON report's ``errors``)."""

from __future__ import annotations

from typing import TextIO

from ..report import Report
from ._base import Renderer, RenderOptions


class JsonLinesRenderer(Renderer):
    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        import orjson

        for case in report.cases:
            line = orjson.dumps(case.to_dict(options.per_sample), option=orjson.OPT_SERIALIZE_NUMPY)
            stream.write(line.decode() + "\n")
        for error in report.errors:
            stream.write(orjson.dumps(error.to_dict()).decode() + "\n")


__all__ = [
    "JsonLinesRenderer",
]
