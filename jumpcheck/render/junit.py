"""JUnit XML, the test-report format CI servers (GitLab, Jenkins, Azure, GitHub
test-report actions) read.

``<testsuites>`` holds one ``<testsuite>`` per case, named ``SOURCE::CASE``,
with one ``<testcase>`` per check (``name`` = check id) and one per invariance
verdict (``galilean``, ``rotation``). A failing check carries ``<failure>``
with the residual, the scaled residual, the worst sample and the tolerance; an
``n/a`` check is ``<skipped>`` with its reason; an inconclusive one is
``<skipped>`` too, its message starting with ``inconclusive:`` (JUnit has no
third outcome, and exit code 3 already tells CI). Each input error is a
testsuite named after the file with one testcase holding an ``<error>``.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from typing import TextIO

from ..report import CaseReport, InputError, Report, Status
from ._base import Renderer, RenderOptions
from ._common import check_details, check_message, invariance_message

#: characters XML 1.0 cannot hold, even escaped (they may come from file contents)
_INVALID_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
_COUNTS = ("tests", "failures", "errors", "skipped")


def _clean(text: str) -> str:
    return _INVALID_XML.sub("\ufffd", text)


def _element(tag: str, parent: ET.Element | None = None, **attrs: str) -> ET.Element:
    clean = {k: _clean(v) for k, v in attrs.items()}
    return ET.Element(tag, clean) if parent is None else ET.SubElement(parent, tag, clean)


def _suite(parent: ET.Element, name: str, counts: dict[str, int]) -> ET.Element:
    return _element("testsuite", parent, name=name, **{k: str(counts[k]) for k in _COUNTS})


def _case_suite(parent: ET.Element, case: CaseReport) -> dict[str, int]:
    name = f"{case.source}::{case.name}"
    counts = dict.fromkeys(_COUNTS, 0)
    # (testcase name, child element or None, message, text of the failure)
    outcomes: list[tuple[str, str | None, str, str]] = []
    for c in case.checks:
        if c.status == Status.FAIL:
            outcomes.append((c.id, "failure", check_message(c), check_details(c)))
        elif c.status == Status.NA:
            outcomes.append((c.id, "skipped", c.reason or "does not apply", ""))
        elif c.status == Status.INCONCLUSIVE:
            outcomes.append((c.id, "skipped", "inconclusive: " + check_message(c), ""))
        else:
            outcomes.append((c.id, None, "", ""))
    for kind, v in case.invariance.items():
        message = invariance_message(kind, v)
        outcomes.append((kind, None if v.passed else "failure", message, message))
    counts["tests"] = len(outcomes)
    counts["failures"] = sum(o[1] == "failure" for o in outcomes)
    counts["skipped"] = sum(o[1] == "skipped" for o in outcomes)
    suite = _suite(parent, name, counts)
    properties = _element("properties", suite)
    described = {"body": case.body, "n_samples": str(case.n_samples), "status": case.status}
    if case.agent is not None:
        described["agent"] = case.agent
    for key, value in described.items():
        _element("property", properties, name=key, value=value)
    for check_id, outcome, message, details in outcomes:
        testcase = _element("testcase", suite, classname=name, name=check_id)
        if outcome == "failure":
            _element("failure", testcase, message=message, type=check_id).text = _clean(details)
        elif outcome == "skipped":
            _element("skipped", testcase, message=message)
    return counts


def _error_suite(parent: ET.Element, error: InputError) -> dict[str, int]:
    counts = {"tests": 1, "failures": 0, "errors": 1, "skipped": 0}
    suite = _suite(parent, error.source, counts)
    testcase = _element("testcase", suite, classname=error.source, name="input")
    node = _element("error", testcase, message=error.message, type="input")
    node.text = _clean(f"{error.source}: {error.message}")
    return counts


class JUnitRenderer(Renderer):
    def write(self, report: Report, stream: TextIO, options: RenderOptions) -> None:
        root = _element("testsuites", name="jumpcheck")
        totals = dict.fromkeys(_COUNTS, 0)
        for counts in [_case_suite(root, c) for c in report.cases] + [
            _error_suite(root, e) for e in report.errors
        ]:
            for key in _COUNTS:
                totals[key] += counts[key]
        for key in _COUNTS:
            root.set(key, str(totals[key]))
        ET.indent(root)
        stream.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        stream.write(ET.tostring(root, encoding="unicode"))
        stream.write("\n")


__all__ = [
    "JUnitRenderer",
]
