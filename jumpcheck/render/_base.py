"""What every renderer shares: its options, and ``render`` in terms of ``write``."""

from __future__ import annotations

import io
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TextIO

from ..report import CaseReport, RenderedCase, RenderedReport, Report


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

    def parts(self, options: RenderOptions) -> CaseParts | None:
        """How a worker process renders its cases' parts of this report, or None when the
        format (with these options) needs every case's report at once (csv's columns, junit's
        counts, the html page, colour)."""
        return None


class PartsRenderer(Renderer):
    """A format whose output is each case's part, in order, between a head and a tail that
    depend only on the run's outcome (the cases' statuses, the errors, the configuration).

    The worker processes of ``jumpcheck validate -j N`` render their cases' parts
    (:meth:`part`, called by :class:`CaseParts`) and send back these strings, which cost far
    less to pickle than the reports; the parent writes the :class:`~jumpcheck.report.RenderedReport`
    byte for byte as it writes the run's :class:`~jumpcheck.report.Report`.
    """

    #: written between two cases' parts
    separator: str = ""

    def parts(self, options: RenderOptions) -> CaseParts | None:
        return CaseParts(self, options)

    @abstractmethod
    def part(self, case: CaseReport, options: RenderOptions) -> str:
        """One case's part of the output."""

    def head(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        """What comes before the cases' parts."""
        return ""

    @abstractmethod
    def tail(self, report: Report | RenderedReport, options: RenderOptions) -> str:
        """What comes after the cases' parts (the errors, the summary)."""

    def write(self, report: Report | RenderedReport, stream: TextIO, options: RenderOptions) -> None:
        stream.write(self.head(report, options))
        cases: Sequence[CaseReport | RenderedCase] = report.cases
        for i, case in enumerate(cases):
            if i:
                stream.write(self.separator)
            stream.write(case.text if isinstance(case, RenderedCase) else self.part(case, options))
        stream.write(self.tail(report, options))


@dataclass(frozen=True)
class CaseParts:
    """A case's report as a worker sends it back: its part of the output of ``renderer`` with
    ``options``, and what the run's outcome needs of it (picklable: plain values)."""

    renderer: PartsRenderer
    options: RenderOptions

    def __call__(self, case: CaseReport) -> RenderedCase:
        return RenderedCase(case.source, case.status, case.checked, self.renderer.part(case, self.options))
