"""GitHub Actions workflow commands: an annotation per problem, then a summary line.

``::error file=PATH,title=jumpcheck ID::MESSAGE`` for each failing check or
invariance verdict and for each input error (``title=jumpcheck input``),
``::warning`` for each inconclusive check, then ``jumpcheck: N files: ...``.
Passing cases print nothing, so ``--quiet`` changes nothing here.
"""

from __future__ import annotations

from ..report import CaseReport, RenderedReport, Report, Status
from ._base import PartsRenderer, RenderOptions
from ._common import check_message, invariance_message, safe, summary

#: sources that are not files in the repository (no ``file=`` property)
_NOT_FILES = ("-", "<document>")


def escape_data(text: str) -> str:
    """A workflow command's message: ``%``, CR and LF are encoded, other control characters
    shown as escapes (a message quoting a file cannot start a workflow command of its own)."""
    text = text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
    return safe(text)


def escape_property(text: str) -> str:
    """A workflow command's property value: also ``:`` and ``,``."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def command(level: str, source: str, title: str, message: str) -> str:
    properties = [] if source in _NOT_FILES else [f"file={escape_property(source)}"]
    properties.append(f"title={escape_property(title)}")
    return f"::{level} {','.join(properties)}::{escape_data(message)}"


class GitHubRenderer(PartsRenderer):
    def part(self, case: CaseReport, options: RenderOptions) -> str:
        lines = []
        for c in case.checks:
            if c.status in (Status.FAIL, Status.INCONCLUSIVE):
                level = "error" if c.status == Status.FAIL else "warning"
                message = f"{case.name}: {check_message(c)}"
                lines.append(command(level, case.source, f"jumpcheck {c.id}", message) + "\n")
        for kind, v in case.invariance.items():
            if not v.passed:
                message = f"{case.name}: {invariance_message(kind, v)}"
                lines.append(command("error", case.source, f"jumpcheck {kind}", message) + "\n")
        return "".join(lines)

    def tail(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        lines = [command("error", e.source, "jumpcheck input", e.message) + "\n" for e in report.errors]
        return "".join(lines) + f"jumpcheck: {summary(report)}\n"


__all__ = [
    "GitHubRenderer",
    "command",
    "escape_data",
    "escape_property",
]
