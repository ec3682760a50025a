"""CSV: one row per sample per case, ready for ``pandas.read_csv``.

Columns, always in this order:

- ``source``, ``case``, ``body``, ``agent`` (who applies -P, for A and G),
  ``sample`` (0-based index), ``t``, ``l`` (the case's coordinate, empty when
  the document does not give it);
- every supply component present in any case, the supplies every body
  has first, then the bodies' own (in the order of their supply tables):
  ``P_x``, ``P_y``, ``P_z``, ``E``, ``W``, ``D``, ``G``, ``F_ext_x`` ...,
  ``R_x`` ...; empty where a case lacks the supply or it is undefined (G at
  zero speed);
- ``check:<id>`` for every check run in any case, in the bodies' registry
  order: the per-sample scaled residual ``|r|/scale``, empty where the check
  is ``n/a``.

Numbers are written in the shortest form that reads back to the same float.
Input errors have no samples and so no rows (they are on standard error).
"""

from __future__ import annotations

import csv
from collections.abc import Iterator
from typing import TYPE_CHECKING, TextIO

import numpy as np

from ..report import CaseReport, Report, SupplyStats

if TYPE_CHECKING:
    from ..quantities import SupplyInfo
from ._base import Renderer, RenderOptions

FIXED_COLUMNS = ("source", "case", "body", "agent", "sample", "t", "l")
COORDINATES = ("t", "l")
_AXES = ("x", "y", "z")


def _supply_columns(name: str, values: np.ndarray) -> list[str]:
    shape = values.shape[1:]
    if not shape:
        return [name]
    if shape == (3,):
        return [f"{name}_{a}" for a in _AXES]
    return [f"{name}_" + "_".join(map(str, i)) for i in np.ndindex(*shape)]


def _per_sample(case: CaseReport, s: SupplyStats) -> bool:
    return s.values is not None and s.values.shape[:1] == (case.n_samples,)


def _orders(bodies: set[str]) -> tuple[list[str], list[str]]:
    """Check ids and supply names in the registry's order of bodies, then each body's order
    (supplies: those every body has first, then the bodies' own)."""
    from ..bodies import BODIES
    from ..quantities import shared_first

    checks: list[str] = []
    rows: dict[str, SupplyInfo] = {}
    for name in BODIES:
        if name in bodies:
            checks.extend(c.id for c in BODIES[name].checks if c.id not in checks)
            rows.update({s.name: s for s in BODIES[name].supplies if s.name not in rows})
    return checks, [s.name for s in shared_first(rows.values())]


def columns(report: Report) -> list[str]:
    """The header: fixed columns, the union of supply components, the union of checks."""
    supplies: dict[str, list[str]] = {}
    check_ids: set[str] = set()
    for case in report.cases:
        for name, s in case.supplies.items():
            if s.values is not None and _per_sample(case, s) and name not in supplies:
                supplies[name] = _supply_columns(name, s.values)
        check_ids.update(c.id for c in case.checks)
    check_order, supply_order = _orders({case.body for case in report.cases})
    names = [n for n in supply_order if n in supplies] + sorted(set(supplies) - set(supply_order))
    checks = [i for i in check_order if i in check_ids] + sorted(check_ids - set(check_order))
    return [
        *FIXED_COLUMNS,
        *(col for n in names for col in supplies[n]),
        *(f"check:{i}" for i in checks),
    ]


_CHUNK = 4096


def _case_matrix(case: CaseReport, header: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """This case's numbers for the columns after ``sample`` (samples x columns), and
    the mask of cells that hold a value (the others are written empty)."""
    n = case.n_samples
    index = {col: j for j, col in enumerate(header[len(FIXED_COLUMNS) - len(COORDINATES) :])}
    values = np.zeros((n, len(index)))
    present = np.zeros((n, len(index)), dtype=bool)

    def put(col: str, column: np.ndarray, defined: np.ndarray | None = None) -> None:
        j = index[col]
        values[:, j] = np.broadcast_to(column, (n,))
        present[:, j] = True if defined is None else defined

    if case.coordinate is not None:
        put(*case.coordinate)
    for name, s in case.supplies.items():
        if s.values is not None and _per_sample(case, s):
            flat = s.values.reshape(n, -1)
            for j, col in enumerate(_supply_columns(name, s.values)):
                put(col, flat[:, j], s.defined)
    for c in case.checks:
        if c.values is not None:
            put(f"check:{c.id}", c.values)
    return values, present


def rows(report: Report, header: list[str]) -> Iterator[list[str]]:
    """One row per sample per case, in the header's column order."""
    for case in report.cases:
        values, present = _case_matrix(case, header)
        label = [_cell(case.source), _cell(case.name), _cell(case.body), _cell(case.agent or "")]
        for start in range(0, case.n_samples, _CHUNK):
            block = values[start : start + _CHUNK].tolist()
            mask = present[start : start + _CHUNK].tolist()
            for i, (numbers, defined) in enumerate(zip(block, mask, strict=True)):
                cells = [repr(v) if d else "" for v, d in zip(numbers, defined, strict=True)]
                yield [*label, str(start + i), *cells]


#: first characters that make a spreadsheet read a cell as a formula
_FORMULA = ("=", "+", "-", "@", "\t", "\r")


def _cell(text: str) -> str:
    """A text cell as a spreadsheet must not run it: a leading formula character is quoted."""
    return "'" + text if text.startswith(_FORMULA) else text


class CsvRenderer(Renderer):
    needs_per_sample = True

    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        header = columns(report)
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows(report, header))


__all__ = [
    "COORDINATES",
    "FIXED_COLUMNS",
    "CsvRenderer",
    "columns",
    "rows",
]
