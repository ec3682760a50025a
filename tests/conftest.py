"""Fixtures shared by every test (helpers live in :mod:`tests.helpers`)."""

from __future__ import annotations

import os

import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """With ``JUMPCHECK_NO_SKIPS=1`` (as ``.ci/run`` sets it) a skipped test fails: CI installs
    every extra, so a test of an integration that skips there would hide that it never ran."""
    report = yield
    if report.skipped and os.environ.get("JUMPCHECK_NO_SKIPS") == "1" and not hasattr(report, "wasxfail"):
        report.outcome = "failed"
        report.longrepr = f"skipped, but JUMPCHECK_NO_SKIPS=1: {report.longrepr}"
    return report


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector):
    """The same for a module that skips as a whole (a module-level ``importorskip``)."""
    report = yield
    if report.skipped and os.environ.get("JUMPCHECK_NO_SKIPS") == "1":
        report.outcome = "failed"
        report.longrepr = f"skipped, but JUMPCHECK_NO_SKIPS=1: {report.longrepr}"
    return report
