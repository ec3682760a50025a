"""Figures: a case's supplies and residuals, one frame of a field extraction, a batch's summary.

matplotlib is an optional extra (``pip install "jumpcheck[plot]"``); it is
imported only by these modules' functions, when a figure is drawn, with the
Agg canvas and a :class:`matplotlib.figure.Figure` (never pyplot's global
state). Each ``*_figure`` function returns the Figure (to inspect, or to save
with :func:`image`); nothing here reads files or writes them.

- :func:`figure`: one case (a document checked with per-sample values), with
  the :class:`Context` of :func:`context` for declared values, tolerance
  bands and what is zero to rounding;
- :func:`frame_figure`: one frame of a field document's extraction, from
  :func:`jumpcheck.extraction.diagnose`;
- :func:`summary_figure`: every file of a batch's :class:`~jumpcheck.report.Report`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._case import LINEAR_DECADES, ROUNDING, figure, panels
from ._context import Context, context
from ._figure import DPI, FIGURE_FORMATS, WIDTH, figure_format, image, require
from ._frame import frame_figure
from ._summary import summary_figure

if TYPE_CHECKING:
    from ...report import CaseReport


def figure_bytes(case: CaseReport, kind: str = "png", context: Context | None = None) -> bytes:
    """The case's figure as a PNG, SVG or PDF file's bytes."""
    return image(figure(case, context), kind)


__all__ = [
    "DPI",
    "FIGURE_FORMATS",
    "LINEAR_DECADES",
    "ROUNDING",
    "WIDTH",
    "Context",
    "context",
    "figure",
    "figure_bytes",
    "figure_format",
    "frame_figure",
    "image",
    "panels",
    "require",
    "summary_figure",
]
