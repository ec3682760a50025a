"""The human-readable report: a table of checks per case, supplies, invariance.

The layout is built once, as lines and tables of (text, style) cells, and
drawn in one of two ways: with rich when the output is coloured (a terminal,
or ``--color always``), and as plain aligned text otherwise (pipes, files, CI
logs), which keeps rich's import off the path where nobody sees colours.
Data (names, reasons, paths) is never parsed as markup.
"""

from __future__ import annotations

import io
from typing import Literal, TextIO

import numpy as np

from ..report import AGENT_SUPPLIES, CaseReport, CheckVerdict, RenderedReport, Report, Status
from ._base import CaseParts, PartsRenderer, RenderOptions
from ._blocks import Block, Table, draw_plain, draw_rich
from ._common import diagnostics, extraction_line, safe, sample_label, summary, units_line, worst_label
from ._common import num as _num

_STATUS_STYLE = {
    Status.PASS: "green",
    Status.FAIL: "bold red",
    Status.NA: "dim",
    Status.INCONCLUSIVE: "yellow",
}


class TextRenderer(PartsRenderer):
    """A table per case; with ``quiet``, only the cases that did not pass, their
    failing or inconclusive checks and invariance verdicts, errors and the summary.

    Plain text is each case's part drawn on its own (its tables aligned within it), then the
    tail; coloured text is drawn at once, with rich."""

    def write(self, report: Report | RenderedReport, stream: TextIO, options: RenderOptions) -> None:
        if not options.color:
            super().write(report, stream, options)
            return
        if not isinstance(report, Report):  # parts() gives workers none to render in colour
            raise TypeError("a coloured text report is drawn from the cases' reports")
        blocks: list[Block] = []
        for case in report.cases:
            blocks += _blocks(case, options)
        draw_rich(blocks + _tail(report), stream)

    def parts(self, options: RenderOptions) -> CaseParts | None:
        return None if options.color else CaseParts(self, options)

    def part(self, case: CaseReport, options: RenderOptions) -> str:
        return _plain(_blocks(case, options))

    def tail(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        return _plain(_tail(report))


def _blocks(case: CaseReport, options: RenderOptions) -> list[Block]:
    if options.quiet and case.status == Status.PASS:
        return []
    return _case(case, options.quiet, options.per_sample)


def _tail(report: Report | RenderedReport) -> list[Block]:
    """The errors, the configuration and the summary."""
    blocks: list[Block] = [[("error", "bold red"), (f" {e.source}: {e.message}", "")] for e in report.errors]
    if report.configuration is not None:
        blocks.append([(f"configuration: {safe(report.configuration)}", "")])
    blocks.append([(summary(report), "")])
    return blocks


def _plain(blocks: list[Block]) -> str:
    buffer = io.StringIO()
    draw_plain(blocks, buffer)
    return buffer.getvalue()


#: with --per-sample, how many of the worst samples of each failing check are listed
WORST_SHOWN = 5


def _worst_samples(case: CaseReport) -> list[Block]:
    """``--per-sample``: the worst samples of each failing or inconclusive check, by scaled residual."""
    out: list[Block] = []
    for c in case.checks:
        if c.status.passed or c.values is None:
            continue
        values = np.asarray(c.values, dtype=float)
        worst = np.argsort(-values, kind="stable")[:WORST_SHOWN]
        shown = [f"{sample_label(case, int(i))} {_num(values[i])}" for i in worst]
        out.append([(f"  worst samples of {c.id} (scaled residual): " + ", ".join(shown), "")])
    return out


def _case(case: CaseReport, quiet: bool, per_sample: bool = False) -> list[Block]:
    """One file's section: its header, units and extraction lines, the checks' table, its worst
    samples (``per_sample``), its supplies and its invariance lines (``quiet``: failures only)."""
    samples = f"{case.n_samples} sample{'s' * (case.n_samples != 1)}"
    out: list[Block] = [
        [
            (case.source, "bold"),
            (f" — {case.name} ({case.body}, {samples}): ", ""),
            (case.status.upper(), _STATUS_STYLE.get(case.status, "")),
        ]
    ]
    if case.units:
        out.append([(f"  units: {units_line(case.units)}", "")])
    if case.extraction is not None:
        out.append([(f"  extracted from raw fields: {extraction_line(case.extraction)}", "")])
        out += [[(f"    {message}", "yellow")] for message in diagnostics(case.extraction)]
    out.append(_checks_table(case, quiet))
    if per_sample:
        out += _worst_samples(case)
    if not quiet:
        out.append(_supplies(case))
    out += _invariance(case, quiet)
    if case.declared and "E_matches" in case.declared:
        out.append([(f"  declared E matches: {case.declared['E_matches']}", "")])
    out.append([])
    return out


def _checks_table(case: CaseReport, quiet: bool) -> Table:
    """One row per check (``quiet``: those not passing): residuals, the worst sample, the status
    and a note (the check's reason or its uncertainty)."""
    checks = Table(
        [
            ("check", "left"),
            ("equation", "left"),
            ("max residual", "right"),
            ("max scaled", "right"),
            ("worst", "right"),
            ("status", "left"),
            ("note", "left"),
        ]
    )
    for c in case.checks:
        if quiet and c.status.passed:
            continue
        note = c.reason or _uncertainty_note(c)
        checks.rows.append(
            [
                (c.id, ""),
                (c.equation or "—", ""),
                (_num(c.max_residual), ""),
                (_num(c.max_scaled_residual), ""),
                (worst_label(case, c), ""),
                (c.status, _STATUS_STYLE[c.status]),
                (note, "dim"),
            ]
        )
    return checks


def _invariance(case: CaseReport, quiet: bool) -> list[Block]:
    """A line per invariance test (``quiet``: those failing): the largest changes of the supplies
    and the samples tested, with its reason when it fails."""
    out: list[Block] = []
    for kind, v in case.invariance.items():
        if quiet and v.passed:
            continue
        changes = ", ".join(f"Δ{k} {_num(x)}" for k, x in v.max_change.items())
        extra = f", W shift error {_num(v.W_shift_error)}" if v.W_shift_error is not None else ""
        if v.n_samples is not None and v.n_samples < case.n_samples:
            verb = "boosted" if kind == "galilean" else "rotated"
            extra += f"; {verb} {v.n_samples} of {case.n_samples} samples"
        out.append(
            [
                (f"  {kind}: ", ""),
                ("invariant", "green") if v.passed else ("NOT invariant", "bold red"),
                (f" (max {changes}{extra})", ""),
            ]
        )
        if v.reason:
            out.append([(f"    {v.reason}", "red")])
    return out


def _supplies(case: CaseReport) -> Table:
    """Mean (± its standard error, for records), min and max of each supply, and the largest
    per-frame uncertainty δ of extracted data, in a column of its own (it is not the mean's)."""
    record = any(s.batches is not None for s in case.supplies.values())
    extracted = any(s.uncertainty is not None for s in case.supplies.values())
    columns: list[tuple[str, Literal["left", "right"]]] = [
        ("supply", "left"),
        ("mean ± standard error" if record else "mean", "right"),
        ("min", "right"),
        ("max", "right"),
    ]
    if extracted:
        columns.append(("δ per frame (max)", "right"))
    units = case.units or {}
    if units:
        columns.insert(1, ("unit", "left"))
    table = Table(columns)
    for name, s in case.supplies.items():
        unit = [(units.get(name, ""), "")] if units else []
        if name in AGENT_SUPPLIES and case.agent is not None:
            name = f"{name} (agent {case.agent})"
        if s.n_defined == 0:
            blank = [("", "")] * (len(columns) - 2 - len(unit))
            table.rows.append([(name, ""), *unit, ("undefined (zero speed)", ""), *blank])
            continue
        mean = _num(s.mean)
        if s.stderr is not None:
            mean += f" ± {_num(s.stderr)}"
        row = [(name, ""), *unit, (mean, ""), (_num(s.min), ""), (_num(s.max), "")]
        if extracted:
            row.append((_num(s.uncertainty) if s.uncertainty is not None else "", "dim"))
        table.rows.append(row)
    return table


def _uncertainty_note(c: CheckVerdict) -> str:
    if c.max_uncertainty is None:
        return ""
    return f"uncertainty δ up to {_num(c.max_uncertainty)}"


__all__ = [
    "WORST_SHOWN",
    "TextRenderer",
]
