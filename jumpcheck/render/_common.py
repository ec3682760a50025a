"""Wording shared by the renderers: numbers, the one-line summary, a check's verdict."""

from __future__ import annotations

import re
from typing import Any

from ..report import CheckVerdict, InvarianceVerdict, Report, Status

#: control characters (C0, DEL, C1): from a file, they could fake lines or colours in a terminal
_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f]")


def safe(text: str) -> str:
    """``text`` with control characters shown as escapes (``\\n``, ``\\x1b``), so that a name
    or a message taken from a file prints as one line of plain text."""
    return _CONTROL.sub(lambda m: repr(m.group(0))[1:-1], text)


def num(x: Any) -> str:
    """A number (or vector) in 3 significant digits; ``—`` for None."""
    if x is None:
        return "—"
    if hasattr(x, "tolist"):
        x = x.tolist()
    if isinstance(x, (list, tuple)):
        return "(" + ", ".join(num(v) for v in x) + ")"
    return f"{x:.3g}" if x != 0 else "0"


def summary(report: Report) -> str:
    """``3 files: 2 pass, 1 fail, 1 unreadable``."""
    counts: dict[str, int] = {}
    for case in report.cases:
        counts[case.status] = counts.get(case.status, 0) + 1
    parts = [f"{n} {status}" for status, n in counts.items()]
    if report.errors:
        parts.append(f"{len(report.errors)} unreadable")
    total = len(report.cases) + len(report.errors)
    return f"{total} file{'s' * (total != 1)}: " + (", ".join(parts) or "nothing checked")


def check_message(c: CheckVerdict) -> str:
    """Why a check failed (or is inconclusive): the residual, scaled residual, worst
    sample and tolerance."""
    equation = f" [{c.equation}]" if c.equation else ""
    verb = "failed" if c.status == Status.FAIL else c.status.value
    text = (
        f"{c.id}{equation} {verb}: max residual {num(c.max_residual)}, "
        f"max scaled residual {num(c.max_scaled_residual)}, worst sample {c.worst_sample}; "
        f"tolerance rtol {c.rtol:g}, atol {c.atol:g}"
    )
    if c.max_uncertainty is not None:
        text += f"; uncertainty {num(c.max_uncertainty)}"
    if c.reason:
        text += f" ({c.reason})"
    return text


def invariance_message(kind: str, v: InvarianceVerdict) -> str:
    """Why an invariance verdict failed: the largest changes and the reason."""
    changes = ", ".join(f"Δ{k} {num(x)}" for k, x in v.max_change.items())
    text = f"{kind} invariance failed: max {changes}"
    if v.W_shift_error is not None:
        text += f", W shift error {num(v.W_shift_error)}"
    if v.reason:
        text += f" ({v.reason})"
    return text


def check_details(c: CheckVerdict) -> str:
    """The numbers of a verdict in full precision, one ``key: value`` per line."""
    lines = [
        f"check: {c.id}",
        f"equation: {c.equation or '-'}",
        f"status: {c.status}",
        f"max residual: {c.max_residual!r}",
        f"max scaled residual: {c.max_scaled_residual!r}",
        f"worst sample: {c.worst_sample}",
        f"rtol: {c.rtol!r}",
        f"atol: {c.atol!r}",
    ]
    if c.max_uncertainty is not None:
        lines.append(f"max uncertainty: {c.max_uncertainty!r}")
    if c.reason:
        lines.append(f"note: {c.reason}")
    return "\n".join(lines)


def units_line(units: dict[str, str]) -> str:
    """``SI (length m, mass kg, time s)``, or the base units and the quantities given their own."""
    system = units.get("system")
    base = [f"{name} {units[name]}" for name in ("length", "mass", "time") if name in units]
    if system:
        return f"{system}" + (f" ({', '.join(base)})" if base else "")
    return ", ".join(base) or "per quantity"
