"""HTML: the text report's content as tables, for notebooks (``Report._repr_html_``) and pages.

Every text from a file is escaped. The document is a fragment (no ``<html>``), so that it can
be embedded.
"""

from __future__ import annotations

from html import escape
from typing import TextIO

from ..report import AGENT_SUPPLIES, CaseReport, Report, Status
from ._base import Renderer, RenderOptions
from ._common import num, summary

_COLOURS = {
    Status.PASS: "#1a7f37", Status.FAIL: "#cf222e", Status.NA: "#6e7781", Status.INCONCLUSIVE: "#9a6700",
}


def _status(status: Status) -> str:
    return f'<span style="color:{_COLOURS[status]};font-weight:bold">{escape(status.value)}</span>'


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th style='text-align:left'>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell}</td>" for cell in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _case(case: CaseReport, quiet: bool) -> str:
    title = (
        f"<p><b>{escape(case.source)}</b> — {escape(case.name)} ({escape(case.body)}, "
        f"{case.n_samples} samples): {_status(case.status)}</p>"
    )
    checks = [
        [
            escape(c.id), escape(c.equation or "—"), escape(num(c.max_residual)),
            escape(num(c.max_scaled_residual)), "" if c.worst_sample is None else str(c.worst_sample),
            _status(c.status), escape(c.reason or ""),
        ]
        for c in case.checks
        if not (quiet and c.status.passed)
    ]
    header = ["check", "equation", "max residual", "max scaled", "worst", "status", "note"]
    parts = [title, _table(header, checks)]
    if not quiet:
        supplies = []
        for name, s in case.supplies.items():
            label = f"{name} (agent {case.agent})" if name in AGENT_SUPPLIES and case.agent else name
            mean = num(s.mean) + (f" ± {num(s.stderr)}" if s.stderr is not None else "")
            supplies.append([escape(label), escape(mean), escape(num(s.min)), escape(num(s.max))])
        parts.append(_table(["supply", "mean", "min", "max"], supplies))
    for kind, v in case.invariance.items():
        changes = ", ".join(f"Δ{k} {num(x)}" for k, x in v.max_change.items())
        verdict = _status(Status.PASS if v.passed else Status.FAIL)
        reason = escape(" — " + v.reason) if v.reason else ""
        parts.append(f"<p>{escape(kind)}: {verdict} (max {escape(changes)}){reason}</p>")
    return "".join(parts)


class HtmlRenderer(Renderer):
    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        stream.write("<div class='jumpcheck-report'>")
        for case in report.cases:
            if not (options.quiet and case.status == Status.PASS):
                stream.write(_case(case, options.quiet))
        for error in report.errors:
            line = f"{escape(error.source)}: {escape(error.message)}"
            stream.write(f"<p style='color:#cf222e'>error {line}</p>")
        stream.write(f"<p>{escape(summary(report))}</p></div>\n")
