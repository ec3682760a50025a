"""The JSON report of docs/reference/spec.md §7."""

from __future__ import annotations

import orjson

from ..report import CaseReport, RenderedReport, Report
from ._base import PartsRenderer, RenderOptions

_OPTION = orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY
#: where the cases go in the report's skeleton (its ``"cases"`` written empty)
_CASES = '\n  "cases": [],\n'


class JsonRenderer(PartsRenderer):
    """``Report.to_dict()`` indented by two spaces, written as the report's skeleton around
    its cases, each case's object indented as it is inside the ``"cases"`` list: the very
    bytes of the whole report dumped at once."""

    separator = ",\n"

    def part(self, case: CaseReport, options: RenderOptions) -> str:
        text = orjson.dumps(case.to_dict(options.per_sample), option=_OPTION).decode()
        return "\n".join("    " + line for line in text.split("\n"))  # a JSON string holds no "\n"

    def head(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        head = _skeleton(report)[0]
        return head + ('\n  "cases": [\n' if report.cases else _CASES)

    def tail(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        tail = _skeleton(report)[1]
        return ("\n  ],\n" if report.cases else "") + tail + "\n"


def _skeleton(report: Report | RenderedReport) -> tuple[str, str]:
    """The indented report without its cases: what comes before ``"cases"`` and after."""
    head, _, tail = orjson.dumps(report.skeleton(), option=_OPTION).decode().partition(_CASES)
    return head, tail


__all__ = [
    "JsonRenderer",
]
