"""GitHub Actions workflow commands: an annotation per problem, then a summary line.

``::error file=PATH,title=jumpcheck ID::MESSAGE`` for each failing check or
invariance verdict and for each input error (``title=jumpcheck input``),
``::warning`` for each inconclusive check, then ``jumpcheck: N files: ...``.
Passing cases print nothing, so ``--quiet`` changes nothing here.
"""

from __future__ import annotations

from typing import TextIO

from ..report import Report, Status
from ._base import Renderer, RenderOptions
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


class GitHubRenderer(Renderer):
    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        for case in report.cases:
            for c in case.checks:
                if c.status in (Status.FAIL, Status.INCONCLUSIVE):
                    level = "error" if c.status == Status.FAIL else "warning"
                    message = f"{case.name}: {check_message(c)}"
                    stream.write(command(level, case.source, f"jumpcheck {c.id}", message) + "\n")
            for kind, v in case.invariance.items():
                if not v.passed:
                    message = f"{case.name}: {invariance_message(kind, v)}"
                    stream.write(command("error", case.source, f"jumpcheck {kind}", message) + "\n")
        for error in report.errors:
            stream.write(command("error", error.source, "jumpcheck input", error.message) + "\n")
        stream.write(f"jumpcheck: {summary(report)}\n")


__all__ = [
    "GitHubRenderer",
    "command",
    "escape_data",
    "escape_property",
]
