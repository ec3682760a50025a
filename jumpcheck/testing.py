"""Helpers for simulation test suites.

>>> from jumpcheck.testing import assert_jump_conditions
>>> assert_jump_conditions("out/kink.npz", expect={"P": 0, "E": 0}, rtol=1e-6)  # doctest: +SKIP
>>> assert_jump_conditions(recorder.document(), expect={"P": 0, "E": 0})       # doctest: +SKIP

With pytest, the plugin :mod:`jumpcheck.pytest_plugin` (installed with
jumpcheck) adds the fixture ``jumpcheck_check`` and suite-wide tolerances.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from .quantities import SupplyInfo
from .report import CaseReport, Report


def _number(value: Any) -> str:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        return f"{float(arr):.6g}"
    return "[" + ", ".join(f"{v:.6g}" for v in arr.reshape(-1)) + "]"


def _at(values: np.ndarray, sample: int) -> np.ndarray:
    row: np.ndarray = values[sample if values.shape[0] > 1 else 0]
    return row


def _comparisons(
    case: CaseReport, check_id: str, declared: dict[str, np.ndarray], supplies: Iterable[SupplyInfo]
) -> list[str]:
    """``P: inferred [..], declared [..]`` at the check's worst sample, for each supply it compares."""
    verdict = case.check(check_id)
    lines = []
    m = verdict.measurement or {}
    if "tau_pass" in m:  # measured data: the record's verdict first
        fails = f", fails for τ < {m['tau_fail']:.3g}" if m.get("tau_fail") else ""
        lines.append(
            f"over the record: off the declaration by {m['deviation']:.3g} ± {m['u']:.3g} "
            f"(u_stat {m['u_stat']:.2g}, u_sys {m['u_sys']:.2g}); passes for τ ≥ {m['tau_pass']:.3g}"
            f"{fails}; τ = {m['tau']:.3g}"
        )
    sample = verdict.worst_sample
    if sample is None:
        return lines
    for info in supplies:
        stats = case.supplies.get(info.name)
        if info.check != check_id or info.name not in declared or stats is None or stats.values is None:
            continue
        inferred, wanted = _at(stats.values, sample), _at(np.asarray(declared[info.name]), sample)
        lines.append(
            f"{info.name} at sample {sample}: inferred {_number(inferred)}, declared {_number(wanted)} "
            f"(difference {_number(np.asarray(inferred) - wanted)})"
        )
    return lines


def failures(
    report: Report, declared: dict[str, np.ndarray] | None = None, supplies: Iterable[SupplyInfo] = ()
) -> list[str]:
    """One line per failing (or inconclusive) check and invariance verdict of ``report``'s cases;
    with ``declared`` (name -> values) and per-sample supplies in the report, each supply check
    adds the inferred and the declared value at its worst sample."""
    problems = []
    for case in report.cases:
        for c in case.checks:
            if c.passed:
                continue
            problems.append(
                f"{c.id} [{c.equation or '-'}]: {c.status}, max residual {c.max_residual:.3g} "
                f"(scaled {c.max_scaled_residual:.3g}, rtol {c.rtol:g}, atol {c.atol:g}) "
                f"at sample {c.worst_sample}" + (f" ({c.reason})" if c.reason else "")
            )
            problems.extend("    " + line for line in _comparisons(case, c.id, declared or {}, supplies))
        for kind, v in case.invariance.items():
            if not v.passed:
                problems.append(f"{kind} invariance: {v.reason}")
    return problems


def assert_jump_conditions(document_or_path: Any, **kwargs: Any) -> Report:
    """Check a document and raise AssertionError listing every failing check.

    Takes what :func:`jumpcheck.check` takes: a path, a tree (nested dicts of
    numpy arrays, e.g. a recorder's ``document()``), an xarray Dataset; and
    ``rtol``, ``atol``, ``expect``, ``skip``, ``only``, ``boosts``,
    ``extraction``, ``mapping``, ``limits``, ``model`` ... A failing supply check shows the inferred
    and the declared value at its worst sample. Returns the Report when every
    check passes, so a test can go on to assert supplies.
    """
    __tracebackhide__ = True
    from .api import loader, make_options
    from .bodies import for_document
    from .engine import check_document, declared_supplies
    from .limits import DEFAULT

    extraction, mapping = kwargs.pop("extraction", None), kwargs.pop("mapping", None)
    limits, model = kwargs.pop("limits", DEFAULT), kwargs.pop("model", None)
    options = make_options(**kwargs)
    load = loader(extraction, mapping, limits=limits, strict=options.strict, model=model)
    document, source = load(document_or_path)
    report = Report(cases=[check_document(document, source, options)])
    if report.passed:
        return report
    detailed = make_options(**{**kwargs, "per_sample": True})
    report = Report(cases=[check_document(document, source, detailed)])
    body = for_document(document)
    problems = failures(report, declared_supplies(document, detailed), body.supplies)
    name = report.cases[0].name if report.cases else "document"
    raise AssertionError(f"{name}: jump conditions not satisfied:\n  " + "\n  ".join(problems))


__all__ = [
    "assert_jump_conditions",
    "failures",
]
