"""What the figures share: matplotlib imported on demand, a Figure on the Agg canvas, the
colours of statuses and components, notes wrapped to the figure's width, and the file's bytes.

Every figure is laid out with constrained layout on a grid whose rows have known heights in
inches: the figure's height is their sum, so that a long legend or note gets a row of its own
instead of squeezing the panels. Notes are wrapped here (to a width in characters computed
from the figure's width and the font size), and kept out of the layout engine's reckoning, so
that a text can never collapse the axes.
"""

from __future__ import annotations

import io
import os
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import JumpcheckError
from ...report import Status

FIGURE_FORMATS = ("png", "svg", "pdf")
#: dots per inch of every figure (PNG): 9 inches are 900 pixels
DPI = 100
#: width of every figure, inches
WIDTH = 9.0
#: the colours of a vector's components
COMPONENT_COLORS = ("tab:red", "tab:green", "tab:blue")
AXES = "xyz"
#: the colour of each status (the summary's markers, the circles of the worst samples)
STATUS_COLORS = {
    Status.PASS: "tab:green",
    Status.FAIL: "red",
    Status.INCONCLUSIVE: "darkorange",
    Status.NA: "0.6",
}
#: font sizes (points) of notes and legends
NOTE_SIZE = 7.5
LEGEND_SIZE = 8.0
#: the average width of a character of DejaVu Sans, in ems (generous: text must not overflow)
_CHAR_EM = 0.58
#: a line of text in ems
_LINE_EM = 1.4


def matplotlib() -> tuple[Any, Any]:
    """(Figure, FigureCanvasAgg), or the one-line error saying which extra to install."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise JumpcheckError('jumpcheck plot needs matplotlib: pip install "jumpcheck[plot]"') from None
    return Figure, FigureCanvasAgg


def require() -> None:
    """Nothing when matplotlib can be imported; else the one-line error saying how to install it."""
    matplotlib()


def new_figure(height: float, width: float = WIDTH) -> Any:
    """A Figure of ``width`` × ``height`` inches (to a pixel) on its own Agg canvas (never
    pyplot's state)."""
    Figure, FigureCanvasAgg = matplotlib()
    # a whole number of pixels, so that the PNG's size is the figure's size
    fig = Figure(figsize=(round(width * DPI) / DPI, round(height * DPI) / DPI), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def figure_format(path: str | os.PathLike[str]) -> str:
    """The figure format of ``path`` from its suffix (png, svg or pdf)."""
    kind = Path(path).suffix.lower().lstrip(".")
    if kind not in FIGURE_FORMATS:
        shown = f"'.{kind}'" if kind else "no suffix"
        raise JumpcheckError(
            f"unknown figure format {shown} (use .png, .svg or .pdf)", source=os.fspath(path)
        )
    return kind


def image(fig: Any, kind: str = "png") -> bytes:
    """A figure as a PNG, SVG or PDF file's bytes (the same bytes for the same figure).

    A PNG has a palette of at most PNG_COLORS colours: every colour an artist was drawn with
    (exactly), then the image's most frequent ones (antialiased edges, overlapping bands);
    each pixel takes the nearest. It looks the same at a third of the size of full colour.
    """
    buffer = io.BytesIO()
    fig.savefig(buffer, format=kind, metadata=_METADATA[kind])
    if kind != "png":
        return buffer.getvalue()
    from PIL import Image  # matplotlib's own dependency

    buffer.seek(0)
    with Image.open(buffer) as full:
        pixels = np.asarray(full.convert("RGB"))
    flat = pixels.reshape(-1, 3).astype(np.int64)
    keys, inverse, counts = np.unique(
        flat[:, 0] << 16 | flat[:, 1] << 8 | flat[:, 2], return_inverse=True, return_counts=True
    )
    colors = _palette(fig, keys, counts)
    # each colour of the image to the nearest of the palette (PIL's own mapping is approximate)
    unique = np.stack([keys >> 16, (keys >> 8) & 255, keys & 255], axis=1)
    nearest = np.empty(keys.size, dtype=np.uint8)
    for start in range(0, keys.size, 4096):
        d = ((unique[start : start + 4096, None, :] - colors[None, :, :].astype(np.int64)) ** 2).sum(axis=2)
        nearest[start : start + 4096] = np.argmin(d, axis=1)
    indexed = Image.fromarray(nearest[inverse].reshape(pixels.shape[:2]), mode="P")
    indexed.putpalette(colors.ravel().tolist())
    out = io.BytesIO()
    indexed.save(out, format="png", optimize=True)
    return out.getvalue()


#: the most colours of a PNG's palette
PNG_COLORS = 256


def _palette(fig: Any, keys: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """(k, 3) uint8, k <= PNG_COLORS: the artists' colours (over white, by their alpha), then
    the image's most frequent colours (``keys``: 0xRRGGBB, with their ``counts``)."""
    from matplotlib.colors import to_rgba_array

    exact: dict[int, None] = {}
    for artist in fig.findobj():
        for getter in (
            "get_color",
            "get_markerfacecolor",
            "get_markeredgecolor",
            "get_facecolor",
            "get_edgecolor",
        ):
            method = getattr(artist, getter, None)
            if method is None:
                continue
            try:
                rgba = to_rgba_array(method())
            except (TypeError, ValueError):  # not a colour ("auto", a cycle marker, ...)
                continue
            for r, g, b, a in rgba.tolist():
                if a > 0:
                    red, green, blue = (round(255 * (a * c + 1 - a)) for c in (r, g, b))
                    exact[red << 16 | green << 8 | blue] = None
    chosen = list(exact)[:PNG_COLORS]
    have = set(chosen)
    for key in keys[np.argsort(-counts, kind="stable")].tolist():
        if len(chosen) >= PNG_COLORS:
            break
        if key not in have:
            chosen.append(key)
            have.add(key)
    code = np.array(chosen, dtype=np.int64)
    return np.stack([code >> 16, (code >> 8) & 255, code & 255], axis=1).astype(np.uint8)


#: no software version or date, so that a PNG of the same case is the same file
_METADATA: dict[str, dict[str, Any]] = {
    "png": {"Software": None},
    "svg": {"Date": None},
    "pdf": {"CreationDate": None},
}


def wrap(paragraphs: list[str], width: float, size: float = NOTE_SIZE) -> list[str]:
    """Paragraphs wrapped into lines that fit ``width`` inches at ``size`` points."""
    chars = max(20, int(width * 72 / (size * _CHAR_EM)))
    lines: list[str] = []
    for text in paragraphs:
        lines.extend(textwrap.wrap(text, chars, break_on_hyphens=False) or [""])
    return lines


def text_height(lines: int, size: float = NOTE_SIZE) -> float:
    """Inches taken by ``lines`` lines of text at ``size`` points."""
    return lines * size * _LINE_EM / 72


@dataclass(frozen=True)
class LegendLayout:
    """How a legend of ``labels`` fits a width: its columns, rows and height in inches."""

    ncols: int
    rows: int
    height: float
    size: float = LEGEND_SIZE

    @classmethod
    def of(cls, labels: list[str], width: float, size: float = LEGEND_SIZE) -> LegendLayout:
        if not labels:
            return cls(1, 0, 0.0, size)
        em = size / 72
        # handle (2 em), its gap (0.8 em), the text and the gap to the next column (2 em)
        widths = [len(label) * _CHAR_EM * em + 4.8 * em for label in labels]
        if sum(widths) <= width - 0.2:  # one row
            return cls(len(labels), 1, 2.45 * em, size)
        ncols = max(1, min(len(labels), int((width - 0.2) / max(widths))))
        rows = -(-len(labels) // ncols)
        return cls(ncols, rows, rows * 1.75 * em + 0.7 * em, size)


def split(fig: Any, body: float, notes: float) -> tuple[Any, Any | None]:
    """The figure cut into a subfigure of ``body`` inches for the panels and one of ``notes``
    inches below it (None when there are no notes); each is laid out on its own."""
    if notes <= 0:
        return fig, None
    top, bottom = fig.subfigures(2, 1, height_ratios=(body, notes))
    return top, bottom


def notes_panel(
    sub: Any, height: float, handles: list[Any], labels: list[str], lines: list[str], legend: LegendLayout
) -> None:
    """Fill a notes subfigure of ``height`` inches: a legend at the top, then lines of text,
    both left out of the layout (their room was reserved by the subfigure's height)."""
    if handles:
        box = sub.legend(
            handles,
            labels,
            loc="upper center",
            bbox_to_anchor=(0.5, 1.0),
            ncols=legend.ncols,
            fontsize=legend.size,
            frameon=False,
            borderaxespad=0.2,
        )
        box.set_in_layout(False)
    if lines:
        top = 1.0 - (legend.height + NOTE_PAD) / height
        text = sub.text(
            0.015, top, "\n".join(lines), va="top", ha="left", fontsize=NOTE_SIZE, linespacing=1.15
        )
        text.set_in_layout(False)


def notes_height(legend: LegendLayout, lines: list[str]) -> float:
    """The height of a notes subfigure holding ``legend`` and ``lines`` (0 when empty)."""
    if not legend.rows and not lines:
        return 0.0
    return legend.height + NOTE_PAD + text_height(len(lines)) + NOTE_PAD


#: inches around the notes
NOTE_PAD = 0.08
#: the width the notes may use, inches
NOTE_WIDTH = WIDTH - 0.3
