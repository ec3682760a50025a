"""The human-readable report: a table of checks per case, supplies, invariance.

The layout is built once, as lines and tables of (text, style) cells, and
drawn in one of two ways: with rich when the output is coloured (a terminal,
or ``--color always``), and as plain aligned text otherwise (pipes, files, CI
logs), which keeps rich's import off the path where nobody sees colours.
Data (names, reasons, paths) is never parsed as markup.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, TextIO

import numpy as np

from ..report import AGENT_SUPPLIES, CaseReport, CheckVerdict, Report, Status, worst_at
from ._base import Renderer, RenderOptions
from ._common import num as _num
from ._common import safe, summary, units_line

_STATUS_STYLE = {
    Status.PASS: "green",
    Status.FAIL: "bold red",
    Status.NA: "dim",
    Status.INCONCLUSIVE: "yellow",
}

Cell = tuple[str, str]  # (text, rich style; "" for none)
Line = list[Cell]


@dataclass
class _Table:
    columns: list[tuple[str, Literal["left", "right"]]]
    rows: list[list[Cell]] = field(default_factory=list)


Block = Line | _Table


class TextRenderer(Renderer):
    """A table per case; with ``quiet``, only the cases that did not pass, their
    failing or inconclusive checks and invariance verdicts, errors and the summary."""

    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        blocks: list[Block] = []
        for case in report.cases:
            if options.quiet and case.status == Status.PASS:
                continue
            blocks += _case(case, options.quiet, options.per_sample)
        for error in report.errors:
            blocks.append([("error", "bold red"), (f" {error.source}: {error.message}", "")])
        if report.configuration is not None:
            blocks.append([(f"configuration: {safe(report.configuration)}", "")])
        blocks.append([(summary(report), "")])
        (_draw_rich if options.color else _draw_plain)(blocks, stream)


#: with --per-sample, how many of the worst samples of each failing check are listed
WORST_SHOWN = 5


def _at(case: CaseReport, sample: int) -> str:
    """A sample's index, with its time (or l along a sheet's line) when the document gives it;
    for extracted data the frame of the fields it came from (what ``plot --frame`` takes)."""
    frame = case.frame_of(sample)
    label = f"frame {frame}" if frame is not None else str(sample)
    where = worst_at(sample, case.coordinate)
    if not where:
        return label
    ((name, value),) = where.items()
    return f"{label} ({name}={_num(value)})"


def _worst(case: CaseReport, c: CheckVerdict) -> str:
    return _at(case, c.worst_sample) if c.worst_sample is not None and c.applicable else ""


def _worst_samples(case: CaseReport) -> list[Block]:
    """``--per-sample``: the worst samples of each failing or inconclusive check, by scaled residual."""
    out: list[Block] = []
    for c in case.checks:
        if c.status.passed or c.values is None:
            continue
        values = np.asarray(c.values, dtype=float)
        worst = np.argsort(-values, kind="stable")[:WORST_SHOWN]
        shown = [f"{_at(case, int(i))} {_num(values[i])}" for i in worst]
        out.append([(f"  worst samples of {c.id} (scaled residual): " + ", ".join(shown), "")])
    return out


def _case(case: CaseReport, quiet: bool, per_sample: bool = False) -> list[Block]:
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
        out.append([(f"  extracted from raw fields: {_extraction_line(case.extraction)}", "")])
        out += [[(f"    {message}", "yellow")] for message in _diagnostics(case.extraction)]
    checks = _Table(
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
                (_worst(case, c), ""),
                (c.status, _STATUS_STYLE[c.status]),
                (note, "dim"),
            ]
        )
    out.append(checks)
    if per_sample:
        out += _worst_samples(case)
    if not quiet:
        out.append(_supplies(case))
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
    if case.declared and "E_matches" in case.declared:
        out.append([(f"  declared E matches: {case.declared['E_matches']}", "")])
    out.append([])
    return out


def _supplies(case: CaseReport) -> _Table:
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
    table = _Table(columns)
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


def _draw_plain(blocks: list[Block], stream: TextIO) -> None:
    for block in blocks:
        if isinstance(block, _Table):
            texts = [[h for h, _ in block.columns]] + [[safe(t) for t, _ in row] for row in block.rows]
            widths = [max(len(r[i]) for r in texts) for i in range(len(block.columns))]
            for r in texts:
                cells = [
                    t.rjust(w) if justify == "right" else t.ljust(w)
                    for t, w, (_, justify) in zip(r, widths, block.columns, strict=True)
                ]
                stream.write("  ".join(cells).rstrip() + "\n")
        else:
            stream.write("".join(safe(t) for t, _ in block) + "\n")


def _draw_rich(blocks: list[Block], stream: TextIO) -> None:
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    console = Console(file=stream, force_terminal=True, width=110, highlight=False)
    for block in blocks:
        if isinstance(block, _Table):
            table = Table(show_edge=False, pad_edge=False, box=None, header_style="bold")
            for header, justify in block.columns:
                table.add_column(header, justify=justify)
            for row in block.rows:
                table.add_row(*(Text(safe(t), style=s) for t, s in row))
            console.print(table)
        else:
            console.print(Text.assemble(*((safe(t), s) for t, s in block)) if block else "")


def _uncertainty_note(c: CheckVerdict) -> str:
    if c.max_uncertainty is None:
        return ""
    return f"uncertainty δ up to {_num(c.max_uncertainty)}"


def _diagnostics(info: dict[str, Any]) -> list[str]:
    """The extraction's diagnostic messages (plain sentences naming the setting that would help),
    as the record holds them: a list, or an array once read back from a container."""
    messages = _table(info, "diagnostics").get("messages")
    if isinstance(messages, np.ndarray):
        messages = messages.ravel().tolist()
    if isinstance(messages, str):
        messages = [messages]
    return [m for m in messages if isinstance(m, str)] if isinstance(messages, (list, tuple)) else []


def _table(info: Any, key: str) -> dict[str, Any]:
    """``info[key]`` when it is a table (a hand-edited extraction record may hold anything)."""
    value = info.get(key) if isinstance(info, dict) else None
    return value if isinstance(value, dict) else {}


def _extraction_line(info: dict[str, Any]) -> str:
    """Settings, frames used and skipped, and how s0 was found, on one line."""
    settings = _table(info, "settings")
    parts = [f"{str(k).replace('_', ' ')} {settings[k]}" for k in settings if str(settings[k]) != ""]
    frames = _table(info, "frames")
    if frames:
        parts.append(f"{frames.get('used')} of {frames.get('selected')} frames used")
        parts += [f"{n} skipped: {why}" for why, n in _table(frames, "skipped_because").items()]
    track = _table(info, "track")
    if "method" in track:
        parts.append(f"s0 {track['method']}")
    recorder = _table(info, "recorder")
    if recorder.get("extensible") is True:
        stretch = recorder.get("max_stretch")
        size = f", stretch up to {_num(stretch)}" if isinstance(stretch, (int, float)) else ""
        parts.append(f"recorded by {recorder.get('simulator', 'a recorder')}: extensible data{size}")
    return "; ".join(str(p) for p in parts)
