"""Wording shared by the renderers: numbers, the one-line summary, a check's verdict."""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from ..report import CaseReport, CheckVerdict, InvarianceVerdict, RenderedReport, Report, Status, worst_at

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


def summary(report: Report | RenderedReport) -> str:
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


def sample_label(case: CaseReport, sample: int) -> str:
    """A sample's index, with its time (or l along a sheet's line) when the document gives it;
    for extracted data the frame of the fields it came from (what ``plot --frame`` takes)."""
    frame = case.frame_of(sample)
    label = f"frame {frame}" if frame is not None else str(sample)
    where = worst_at(sample, case.coordinate)
    if not where:
        return label
    ((name, value),) = where.items()
    return f"{label} ({name}={num(value)})"


def worst_label(case: CaseReport, c: CheckVerdict) -> str:
    """The worst sample of a check, labelled as :func:`sample_label` does; "" where none applies."""
    return sample_label(case, c.worst_sample) if c.worst_sample is not None and c.applicable else ""


def diagnostics(info: dict[str, Any]) -> list[str]:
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


def extraction_line(info: dict[str, Any]) -> str:
    """Settings, frames used and skipped, and how s0 was found, on one line."""
    settings = _table(info, "settings")
    parts = [f"{str(k).replace('_', ' ')} {settings[k]}" for k in settings if str(settings[k]) != ""]
    frames = _table(info, "frames")
    if frames:
        parts.append(f"{frames.get('used')} of {frames.get('selected')} frames used")
        parts += [f"{n} skipped: {why}" for why, n in _table(frames, "skipped_because").items()]
    track = _table(info, "track")
    if "method" in track:
        parts.append(f"{track.get('symbol', 's0')} {track['method']}")
    recorder = _table(info, "recorder")
    if recorder.get("extensible") is True:
        sizes = ((what, recorder.get(f"max_{what}")) for what in ("stretch", "shear"))
        size = "".join(f", {what} up to {num(v)}" for what, v in sizes if isinstance(v, (int, float)))
        parts.append(f"recorded by {recorder.get('simulator', 'a recorder')}: extensible data{size}")
    return "; ".join(str(p) for p in parts)
