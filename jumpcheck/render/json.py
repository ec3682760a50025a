"""The JSON report of SPEC §7."""

from __future__ import annotations

from ..report import Report


class JsonRenderer:
    needs_per_sample = False

    def render(self, report: Report, *, per_sample: bool, color: bool) -> str:
        import orjson

        data = report.to_dict(per_sample)
        return orjson.dumps(data, option=orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY).decode() + "\n"
