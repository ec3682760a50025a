"""Helpers for simulation test suites.

>>> from jumpcheck.testing import assert_jump_conditions
>>> assert_jump_conditions("out/kink.npz", expect={"P": 0, "E": 0}, rtol=1e-6)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

from .report import Report


def assert_jump_conditions(document_or_path: Any, **kwargs: Any) -> Report:
    """Check a document and raise AssertionError listing every failing check.

    Takes what :func:`jumpcheck.check` takes (``rtol``, ``atol``, ``expect``,
    ``skip``, ``only``, ``boosts`` ...). Returns the Report when every check
    passes, so a test can go on to assert supplies.
    """
    from .api import check

    report = check(document_or_path, **kwargs)
    problems = []
    for case in report.cases:
        for c in case.checks:
            if not c.passed:
                problems.append(
                    f"{c.id} [{c.equation or '-'}]: {c.status}, max residual {c.max_residual:.3g} "
                    f"(scaled {c.max_scaled_residual:.3g}, rtol {c.rtol:g}, atol {c.atol:g}) "
                    f"at sample {c.worst_sample}"
                )
        for kind, v in case.invariance.items():
            if not v.passed:
                problems.append(f"{kind} invariance: {v.reason}")
    if problems:
        name = report.cases[0].name if report.cases else "document"
        raise AssertionError(f"{name}: jump conditions not satisfied:\n  " + "\n  ".join(problems))
    return report
