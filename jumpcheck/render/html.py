"""HTML: the text report's content as tables, for pages (``--format html``) and notebooks
(``Report._repr_html_``).

``--format html`` writes a whole page: ``<!DOCTYPE html>``, ``<meta charset="utf-8">``, a title
and its own small style sheet, so that a browser renders it from a file with no network (no
script, font or style is fetched). A notebook gets :func:`fragment`, the same content as one
``<div>`` to embed. Every text from a file is escaped. Per case: its verdict, the units and
the extraction line when it has them, the checks with their uncertainty column (extracted
data), the supplies with their unit and per-frame δ, the invariance verdicts.
"""

from __future__ import annotations

from collections.abc import Set
from html import escape
from typing import Any, TextIO

from ..report import AGENT_SUPPLIES, CaseReport, Report, Status
from ._base import Renderer, RenderOptions
from ._common import diagnostics, extraction_line, num, summary, units_line, worst_label

_COLOURS = {
    Status.PASS: "#1a7f37",
    Status.FAIL: "#cf222e",
    Status.NA: "#6e7781",
    Status.INCONCLUSIVE: "#9a6700",
}
#: the page's own style sheet (inline: nothing is fetched)
STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #1f2328; }
table { border-collapse: collapse; margin: 0.4em 0 1em; }
th, td { border: 1px solid #d0d7de; padding: 0.2em 0.6em; vertical-align: top; }
th { background: #f6f8fa; text-align: left; }
td.number { text-align: right; font-variant-numeric: tabular-nums; }
p.extraction, p.units { color: #57606a; margin: 0.2em 0; }
"""


def _status(status: Status) -> str:
    return f'<span style="color:{_COLOURS[status]};font-weight:bold">{escape(status.value)}</span>'


def _table(header: list[str], rows: list[list[str]], numbers: Set[int] = frozenset()) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>"
        + "".join(
            f"<td class='number'>{cell}</td>" if i in numbers else f"<td>{cell}</td>"
            for i, cell in enumerate(row)
        )
        + "</tr>"
        for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _case(case: CaseReport, quiet: bool) -> str:
    samples = f"{case.n_samples} sample{'s' * (case.n_samples != 1)}"
    parts = [
        f"<h2>{escape(case.source)}</h2><p>{escape(case.name)} ({escape(case.body)}, {samples}): "
        f"{_status(case.status)}</p>"
    ]
    if case.units:
        parts.append(f"<p class='units'>units: {escape(units_line(case.units))}</p>")
    if case.extraction is not None:
        parts.append(
            f"<p class='extraction'>extracted from raw fields: {escape(extraction_line(case.extraction))}</p>"
        )
        parts += [f"<p class='extraction'>{escape(m)}</p>" for m in diagnostics(case.extraction)]
    extracted = any(c.max_uncertainty is not None for c in case.checks)
    header = ["check", "equation", "max residual", "max scaled", "worst"]
    header += ["uncertainty δ (max)"] if extracted else []
    header += ["status", "note"]
    rows = []
    for c in case.checks:
        if quiet and c.status.passed:
            continue
        row = [
            escape(c.id),
            escape(c.equation or "—"),
            escape(num(c.max_residual)),
            escape(num(c.max_scaled_residual)),
            escape(worst_label(case, c)),
        ]
        if extracted:
            row.append(escape(num(c.max_uncertainty)) if c.max_uncertainty is not None else "")
        row += [_status(c.status), escape(c.reason or "")]
        rows.append(row)
    parts.append(_table(header, rows, {2, 3, 4, 5} if extracted else {2, 3, 4}))
    if not quiet:
        parts.append(_supplies(case))
    for kind, v in case.invariance.items():
        if quiet and v.passed:
            continue
        changes = ", ".join(f"Δ{k} {num(x)}" for k, x in v.max_change.items())
        verdict = "invariant" if v.passed else "NOT invariant"
        style = _COLOURS[Status.PASS if v.passed else Status.FAIL]
        reason = escape(" — " + v.reason) if v.reason else ""
        parts.append(
            f"<p>{escape(kind)}: <span style='color:{style};font-weight:bold'>{verdict}</span> "
            f"(max {escape(changes)}){reason}</p>"
        )
    if case.declared and "E_matches" in case.declared:
        parts.append(f"<p>declared E matches: {escape(str(case.declared['E_matches']))}</p>")
    return "".join(parts)


def _supplies(case: CaseReport) -> str:
    record = any(s.batches is not None for s in case.supplies.values())
    extracted = any(s.uncertainty is not None for s in case.supplies.values())
    units = case.units or {}
    header = [
        "supply",
        *(["unit"] if units else []),
        "mean ± standard error" if record else "mean",
        "min",
        "max",
    ]
    header += ["δ per frame (max)"] if extracted else []
    rows: list[list[str]] = []
    for name, s in case.supplies.items():
        label = f"{name} (agent {case.agent})" if name in AGENT_SUPPLIES and case.agent else name
        row = [escape(label), *([escape(units.get(name, ""))] if units else [])]
        if s.n_defined == 0:
            rows.append([*row, "undefined (zero speed)", "", "", *([""] if extracted else [])])
            continue
        mean = num(s.mean) + (f" ± {num(s.stderr)}" if s.stderr is not None else "")
        row += [escape(mean), escape(num(s.min)), escape(num(s.max))]
        if extracted:
            row.append(escape(num(s.uncertainty)) if s.uncertainty is not None else "")
        rows.append(row)
    first = 2 if units else 1
    return _table(header, rows, set(range(first, len(header))))


def fragment(report: Report, options: RenderOptions | None = None) -> str:
    """The report as one ``<div>`` (for notebooks and pages of one's own)."""
    options = options or RenderOptions()
    parts = ["<div class='jumpcheck-report'>"]
    for case in report.cases:
        if not (options.quiet and case.status == Status.PASS):
            parts.append(_case(case, options.quiet))
    for error in report.errors:
        line = f"{escape(error.source)}: {escape(error.message)}"
        parts.append(f"<p style='color:#cf222e'>error {line}</p>")
    parts.append(f"<p>{escape(summary(report))}</p></div>")
    return "".join(parts)


def _title(report: Report) -> str:
    cases: list[Any] = report.cases
    if len(cases) == 1 and not report.errors:
        return f"jumpcheck: {cases[0].source}"
    return f"jumpcheck: {summary(report)}"


class HtmlRenderer(Renderer):
    """A whole page (``--format html``); see :func:`fragment` for a ``<div>`` alone."""

    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        stream.write(
            '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f"<title>{escape(_title(report))}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        )
        stream.write(fragment(report, options))
        stream.write("\n</body>\n</html>\n")


__all__ = [
    "STYLE",
    "HtmlRenderer",
    "fragment",
]
