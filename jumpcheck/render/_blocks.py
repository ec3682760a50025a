"""The text report's layout: lines and tables of (text, style) cells, and their two drawings.

A renderer builds its output once as :data:`Block` s and draws it with
:func:`draw_rich` when the output is coloured (rich is imported there only),
and with :func:`draw_plain` otherwise. Data (names, reasons, paths) is never
parsed as markup.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, TextIO

from ._common import safe

__all__ = ["Block", "Cell", "Line", "Table", "draw_plain", "draw_rich"]

Cell = tuple[str, str]  # (text, rich style; "" for none)
Line = list[Cell]


@dataclass
class Table:
    """Columns (header, ``"left"`` or ``"right"``) and rows of cells."""

    columns: list[tuple[str, Literal["left", "right"]]]
    rows: list[list[Cell]] = field(default_factory=list)


Block = Line | Table


def draw_plain(blocks: list[Block], stream: TextIO) -> None:
    """The blocks as plain aligned text (pipes, files, CI logs)."""
    for block in blocks:
        if isinstance(block, Table):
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


def draw_rich(blocks: list[Block], stream: TextIO) -> None:
    """The blocks with rich, in colour."""
    from rich.console import Console
    from rich.table import Table as RichTable
    from rich.text import Text

    console = Console(file=stream, force_terminal=True, width=110, highlight=False)
    for block in blocks:
        if isinstance(block, Table):
            table = RichTable(show_edge=False, pad_edge=False, box=None, header_style="bold")
            for header, justify in block.columns:
                table.add_column(header, justify=justify)
            for row in block.rows:
                table.add_row(*(Text(safe(t), style=s) for t, s in row))
            console.print(table)
        else:
            console.print(Text.assemble(*((safe(t), s) for t, s in block)) if block else "")
