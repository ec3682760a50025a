"""JSON Lines: one case object per line (the keys of the JSON report's cases), then one
line per input error (``{"source", "message"}``, as under the JSON report's ``errors``)."""

from __future__ import annotations

from ..report import CaseReport, RenderedReport, Report
from ._base import PartsRenderer, RenderOptions


class JsonLinesRenderer(PartsRenderer):
    def part(self, case: CaseReport, options: RenderOptions) -> str:
        import orjson

        return (
            orjson.dumps(case.to_dict(options.per_sample), option=orjson.OPT_SERIALIZE_NUMPY).decode() + "\n"
        )

    def tail(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        import orjson

        return "".join(orjson.dumps(error.to_dict()).decode() + "\n" for error in report.errors)


__all__ = [
    "JsonLinesRenderer",
]
