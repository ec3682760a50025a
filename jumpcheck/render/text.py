"""The human-readable report: a rich table of checks per case, supplies, invariance."""

from __future__ import annotations

from typing import Any, TextIO

from ..report import CaseReport, Report
from ._base import Renderer, RenderOptions
from ._common import num as _num
from ._common import summary

_STATUS_STYLE = {"pass": "green", "fail": "bold red", "n/a": "dim", "inconclusive": "yellow"}


class TextRenderer(Renderer):
    """A table per case; with ``quiet``, only the cases that did not pass, their
    failing or inconclusive checks and invariance verdicts, errors and the summary."""

    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        from rich.console import Console

        console = Console(
            file=stream,
            force_terminal=options.color,
            no_color=not options.color,
            width=110,
            highlight=False,
        )
        for case in report.cases:
            if options.quiet and case.status == "pass":
                continue
            self._case(console, case, options.quiet)
        for error in report.errors:
            console.print(f"[bold red]error[/] {error.source}: {error.message}")
        console.print(summary(report))

    def _case(self, console, case: CaseReport, quiet: bool) -> None:
        from rich.table import Table

        style = _STATUS_STYLE.get(case.status, "")
        console.print(
            f"[bold]{case.source}[/] — {case.name} ({case.body}, {case.n_samples} "
            f"sample{'s' * (case.n_samples != 1)}): [{style}]{case.status.upper()}[/]"
        )
        if case.extraction is not None:
            console.print(f"  extracted from raw fields: {_extraction_line(case.extraction)}")
        table = Table(show_edge=False, pad_edge=False, box=None, header_style="bold")
        for col, justify in (
            ("check", "left"),
            ("equation", "left"),
            ("max residual", "right"),
            ("max scaled", "right"),
            ("worst", "right"),
            ("status", "left"),
            ("note", "left"),
        ):
            table.add_column(col, justify=justify)
        for c in case.checks:
            if quiet and c.status in ("pass", "n/a"):
                continue
            status = f"[{_STATUS_STYLE[c.status]}]{c.status}[/]"
            worst = "" if c.worst_sample is None else str(c.worst_sample)
            table.add_row(
                c.id,
                c.equation or "—",
                _num(c.max_residual),
                _num(c.max_scaled_residual),
                worst,
                status,
                f"[dim]{c.reason}[/]" if c.reason else _uncertainty_note(c),
            )
        console.print(table)
        if not quiet:
            self._supplies(console, case)
        for kind, v in case.invariance.items():
            if quiet and v.passed:
                continue
            verdict = "[green]invariant[/]" if v.passed else "[bold red]NOT invariant[/]"
            changes = ", ".join(f"Δ{k} {_num(x)}" for k, x in v.max_change.items())
            extra = f", W shift error {_num(v.W_shift_error)}" if v.W_shift_error is not None else ""
            console.print(f"  {kind}: {verdict} (max {changes}{extra})")
            if v.reason:
                console.print(f"    [red]{v.reason}[/]")
        if case.declared and "E_matches" in case.declared:
            console.print(f"  declared E matches: {case.declared['E_matches']}")
        console.print()

    @staticmethod
    def _supplies(console, case: CaseReport) -> None:
        from rich.table import Table

        supplies = Table(show_edge=False, pad_edge=False, box=None, header_style="bold")
        for col in ("supply", "mean", "min", "max"):
            supplies.add_column(col, justify="left" if col == "supply" else "right")
        for name, s in case.supplies.items():
            if s.n_defined == 0:
                supplies.add_row(name, "undefined (zero speed)", "", "")
                continue
            mean = _num(s.mean)
            if s.uncertainty is not None:
                mean += f" ± {_num(s.uncertainty)}"
            supplies.add_row(name, mean, _num(s.min), _num(s.max))
        console.print(supplies)


def _uncertainty_note(c) -> str:
    if c.max_uncertainty is None:
        return ""
    return f"[dim]uncertainty δ up to {_num(c.max_uncertainty)}[/]"


def _extraction_line(info: dict[str, Any]) -> str:
    """Settings, frames used and skipped, and how s0 was found, on one line."""
    settings = info.get("settings", {})
    parts = [f"{k.replace('_', ' ')} {settings[k]}" for k in settings if settings[k] != ""]
    frames = info.get("frames", {})
    if frames:
        parts.append(f"{frames.get('used')} of {frames.get('selected')} frames used")
        parts += [f"{n} skipped: {why}" for why, n in frames.get("skipped_because", {}).items()]
    track = info.get("track", {})
    if "method" in track:
        parts.append(f"s0 {track['method']}")
    return "; ".join(str(p) for p in parts)
