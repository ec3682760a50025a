"""What every renderer shares: its options, and ``render`` in terms of ``write``."""

from __future__ import annotations

import io
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TextIO

from ..report import Report


@dataclass(frozen=True)
class RenderOptions:
    """How to format a report (copied from the command line)."""

    #: include per-sample values (formats that need them always get them)
    per_sample: bool = False
    #: colour (the text format only)
    color: bool = False
    #: only problems and the summary (human-oriented formats only; see docs/reference/output-formats.md)
    quiet: bool = False


class Renderer(ABC):
    """A format. Subclasses implement :meth:`write`, which streams into a text file.

    Streaming lets ``-o FILE`` go straight into the temporary file that
    :func:`jumpcheck.writers.atomic_open` renames into place, so a large
    per-sample report is never held in memory twice.
    """

    #: whether the format shows per-sample values (the engine then keeps them)
    needs_per_sample: bool = False

    @abstractmethod
    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        """Write the report of this format into ``stream``."""

    def render(
        self, report: Report, *, per_sample: bool = False, color: bool = False, quiet: bool = False
    ) -> str:
        """The whole report as one string."""
        buffer = io.StringIO()
        self.write(report, buffer, RenderOptions(per_sample, color, quiet))
        return buffer.getvalue()
