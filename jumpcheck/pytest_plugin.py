"""The pytest plugin (entry point ``pytest11``, installed with jumpcheck).

A fixture that checks a document and fails the test with the failing checks::

    def test_kink(jumpcheck_check, recorder):
        report = jumpcheck_check(recorder.document(), expect={"P": 0, "E": 0})
        assert report.cases[0].supplies["E"].mean > 0

``jumpcheck_check(document, **options)`` takes what
:func:`jumpcheck.testing.assert_jump_conditions` takes (a path, a tree, an
xarray Dataset; ``rtol``, ``atol``, ``expect``, ``extraction``, ``mapping``
...). On failure the test fails with one line per failing check and, for
supply checks, the inferred and the declared value at the worst sample; the
plugin's and jumpcheck's own frames are hidden from the traceback. Bad input
fails the test with jumpcheck's one-line message.

Options for the whole suite (a test's own keyword arguments win):
``--jumpcheck-rtol``, ``--jumpcheck-atol``, ``--jumpcheck-invariance``, or
the ini keys ``jumpcheck_rtol``, ``jumpcheck_atol`` and
``jumpcheck_invariance`` (the command line wins over the ini file).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from .report import Report

_OPTIONS = {
    "rtol": ("--jumpcheck-rtol", float, "Relative tolerance of jumpcheck_check (default 1e-9)."),
    "atol": ("--jumpcheck-atol", float, "Absolute tolerance of jumpcheck_check (default 1e-12)."),
    "invariance": ("--jumpcheck-invariance", str, "sampled (default) or all: which samples are boosted."),
}


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("jumpcheck", "jump conditions (jumpcheck)")
    for name, (flag, kind, help_text) in _OPTIONS.items():
        extra = {"choices": ("sampled", "all")} if name == "invariance" else {}
        group.addoption(flag, type=kind, default=None, dest=f"jumpcheck_{name}", help=help_text, **extra)
        parser.addini(f"jumpcheck_{name}", help_text, default=None)


_SUITE = pytest.StashKey[dict[str, Any]]()


def pytest_configure(config: pytest.Config) -> None:
    """Read the suite's options once, at start-up (a bad ini value is a usage error)."""
    config.stash[_SUITE] = _suite_options(config)


def _suite_options(config: pytest.Config) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, (_, kind, _) in _OPTIONS.items():
        value = config.getoption(f"jumpcheck_{name}")
        if value is None:
            text = config.getini(f"jumpcheck_{name}")
            if text not in (None, ""):
                try:
                    value = kind(text)
                except ValueError:
                    message = f"jumpcheck_{name} = {text!r}: expected a {kind.__name__}"
                    raise pytest.UsageError(message) from None
        if value is not None:
            out[name] = value
    return out


class JumpcheckCheck:
    """The ``jumpcheck_check`` fixture's value: call it with a document and options."""

    def __init__(self, defaults: dict[str, Any]) -> None:
        #: the suite's options (``--jumpcheck-rtol`` ...), under each call's own
        self.defaults = defaults

    def __call__(self, document: Any, **options: Any) -> Report:
        __tracebackhide__ = True
        from .errors import JumpcheckError
        from .testing import assert_jump_conditions

        try:
            return assert_jump_conditions(document, **{**self.defaults, **options})
        except JumpcheckError as err:
            pytest.fail(f"jumpcheck: {err}", pytrace=False)


@pytest.fixture
def jumpcheck_check(request: pytest.FixtureRequest) -> JumpcheckCheck:
    """Check a document's jump conditions; fail the test, showing the failing checks, if they
    do not hold (see :mod:`jumpcheck.pytest_plugin`)."""
    return JumpcheckCheck(request.config.stash[_SUITE])


__all__ = [
    "JumpcheckCheck",
    "jumpcheck_check",
    "pytest_addoption",
    "pytest_configure",
]
