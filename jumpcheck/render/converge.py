"""The readable report of ``jumpcheck converge``: the runs, each supply's series and verdicts.

Built as the text report's blocks and drawn the same way (rich with colours, else plain
aligned text); data from files is never parsed as markup.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, TextIO

import numpy as np

from ._blocks import Table, draw_plain, draw_rich
from ._common import num

if TYPE_CHECKING:
    from ..resolution import ConvergenceReport, Series

_STYLE = {"pass": "green", "fail": "bold red", "inconclusive": "yellow"}


def _component(series: Series, j: int) -> str:
    if series.kind != "vector":
        return series.name
    return f"{series.name}[{'xyz'[j] if j < 3 else j}]"


def _order(x: float) -> str:
    return "—" if not np.isfinite(x) else f"{x:.3g}"


def _series_rows(series: Series, coarser: bool) -> list[list[tuple[str, str]]]:
    rows = []
    comps = series.values.shape[1]
    for j in range(comps):
        finest = num(float(series.values[0, j]))
        if series.stderr is not None:
            finest += f" ± {num(float(series.stderr[0, j]))}"
        rel = series.gci_relative[j]
        gci = num(float(series.gci[j])) + (f" ({rel:.2%})" if rel is not None and rel < 10 else "")
        indicators = (series.asymptotic_ratio[j], series.asymptotic_ratio_coarse[j])
        ratios = [x for x in indicators if np.isfinite(x)]
        asym = {True: "yes", False: "no", None: "—"}[series.asymptotic[j]]
        if ratios:
            asym += " (" + ", ".join(f"{x:.3g}" for x in ratios) + ")"
        conv = series.convergence[j]
        style = "yellow" if conv in ("oscillatory", "diverging") else ""
        verdict = ("", "")
        if j == 0 and series.verdict is not None:
            verdict = (series.verdict["status"], _STYLE[series.verdict["status"]])
        rows.append(
            [
                (_component(series, j), ""),
                (finest, ""),
                (_order(float(series.order[j])), ""),
                (conv, style),
                (num(float(series.extrapolated[j])), ""),
                (gci, ""),
                (asym, ""),
                *([(", ".join(_order(float(c["order"][j])) for c in series.coarser), "")] if coarser else []),
                verdict,
            ]
        )
    return rows


def _verdict_line(series: Series) -> list[tuple[str, str]]:
    v = series.verdict
    assert v is not None, "a verdict line is drawn for a series with a verdict"
    fail = "no τ" if v["tau_fail"] is None else f"τ < {num(v['tau_fail'])}"
    text = (
        f" {series.name}: |extrapolated − declared| = {num(v['deviation'])}, u = {num(v['uncertainty'])}, "
        f"τ = {num(v['tolerance'])} (rtol {num(v['rtol'])} × scale {num(v['scale'])}, "
        f"atol {num(v['atol'])}); "
        f"would pass for τ ≥ {num(v['tau_pass'])}, fail for {fail}"
    )
    if v.get("reason"):
        text += f"; {v['reason']}"
    return [(v["status"], _STYLE[v["status"]]), (text, "")]


def blocks(report: ConvergenceReport) -> list[Any]:
    """The text report of a resolution series: the title, the runs' table, the supplies' table,
    the verdicts, the notes and the closing status line."""
    fs = {s.safety_factor for s in report.supplies.values()}
    what = (
        f"order observed from the three finest runs (Celik et al. 2008), Fs = {num(min(fs, default=1.25))}"
        if len(report.runs) >= 3
        else f"order {num(report.order)} assumed (two runs), Fs = 3"
    )
    title = [("resolution series", "bold"), (f" of {len(report.runs)} runs, finest first; {what}", "")]
    out: list[Any] = [title, _runs_table(report), [], _supplies_table(report), []]
    for series in report.supplies.values():
        if series.verdict is not None:
            out.append(_verdict_line(series))
    for note in report.notes:
        out.append([("note", "dim"), (f" {note}", "")])
    out.append(_status_line(report))
    return out


def _runs_table(report: ConvergenceReport) -> Table:
    """One row per run, finest first: its spacing h, the ratio r to the finer run, nodes, samples."""
    runs = Table(
        [
            ("run", "right"),
            ("h", "right"),
            ("r", "right"),
            ("nodes", "right"),
            ("samples", "right"),
            ("source", "left"),
        ]
    )
    ratios = ["—", *(f"{r:.3g}" for r in report.ratios)]
    for i, run in enumerate(report.runs):
        runs.rows.append(
            [
                (str(i + 1), ""),
                (num(run.h), ""),
                (ratios[i], ""),
                (str(run.nodes or "—"), ""),
                (str(run.samples), ""),
                (run.source, ""),
            ]
        )
    return runs


def _supplies_table(report: ConvergenceReport) -> Table:
    """One row (or more) per supply: the finest value, the observed order, the extrapolation,
    GCI_fine, the asymptotic-range check, the coarser triples' orders (4 runs or more), the verdict."""
    record = any(s.stderr is not None for s in report.supplies.values())
    finest = "finest ± standard error" if record else "finest"
    coarser = len(report.runs) >= 4
    more: list[tuple[str, Literal["left", "right"]]] = [("p, coarser triples", "right")] if coarser else []
    table = Table(
        [
            ("supply", "left"),
            (finest, "right"),
            ("order p", "right"),
            ("convergence", "left"),
            ("extrapolated", "right"),
            ("GCI_fine", "right"),
            ("asymptotic", "left"),
            *more,
            ("verdict", "left"),
        ]
    )
    for series in report.supplies.values():
        table.rows += _series_rows(series, coarser)
    return table


def _status_line(report: ConvergenceReport) -> list[tuple[str, str]]:
    """The closing line: the series' status (or that nothing was declared) and the coverage."""
    declared = sum(s.verdict is not None for s in report.supplies.values())
    status = report.status.value if declared else "no declared supply: nothing to verify"
    return [
        ("converge: ", ""),
        (status, _STYLE.get(status, "")),
        (
            f" ({declared} declared suppl{'y' if declared == 1 else 'ies'}, coverage k = "
            f"{num(report.coverage)})",
            "",
        ),
    ]


def write(report: ConvergenceReport, stream: TextIO, color: bool = False) -> None:
    (draw_rich if color else draw_plain)(blocks(report), stream)


def render(report: ConvergenceReport, color: bool = False) -> str:
    import io

    buffer = io.StringIO()
    write(report, buffer, color)
    return buffer.getvalue()


def write_json(report: ConvergenceReport, stream: TextIO) -> None:
    import orjson

    option = orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY
    stream.write(orjson.dumps(report.to_dict(), option=option).decode() + "\n")


#: the formats of ``jumpcheck converge --format``
FORMATS = ("text", "json")


def write_format(report: ConvergenceReport, fmt: str, stream: TextIO, color: bool = False) -> None:
    if fmt == "json":
        write_json(report, stream)
    else:
        write(report, stream, color)


__all__ = [
    "FORMATS",
    "blocks",
    "render",
    "write",
    "write_format",
    "write_json",
]
