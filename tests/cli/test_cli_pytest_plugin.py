"""The pytest plugin (issue 14, item 4), run on real test suites with pytester: the fixture
jumpcheck_check, its failure report (inferred against declared values, no jumpcheck frames), and
the suite-wide options --jumpcheck-rtol / jumpcheck_rtol."""

from __future__ import annotations

import json

import pytest

from tests.helpers import SAMPLES, string_tree

pytest_plugins = ["pytester"]


#: hypothesis's plugin costs most of an in-process run's time, and these suites do not use it
QUIET = ("-p", "no:hypothesispytest", "-p", "no:cacheprovider")


def _run(pytester: pytest.Pytester, *args: str) -> pytest.RunResult:
    return pytester.runpytest(*QUIET, *args)


def _suite(pytester: pytest.Pytester, body: str) -> None:
    pytester.makepyfile(test_sim=f"SAMPLES = {str(SAMPLES)!r}\n\n" + body)


def test_the_plugin_is_registered_by_its_entry_point(pytester):
    result = _run(pytester, "--help")
    result.stdout.fnmatch_lines(["*jump conditions (jumpcheck)*", "*--jumpcheck-rtol=*"])
    pytester.makepyfile("def test_fixture(jumpcheck_check):\n    assert callable(jumpcheck_check)\n")
    assert _run(pytester).ret == 0


def test_a_failing_document_shows_inferred_against_declared_and_hides_jumpcheck(pytester):
    _suite(
        pytester,
        (
            "def test_cayley(jumpcheck_check):\n"
            "    report = jumpcheck_check(SAMPLES + '/string-cayley.json')\n"
            "    assert report.cases[0].supplies['E'].mean > 0\n\n"
            "def test_tension(jumpcheck_check):\n"
            "    jumpcheck_check(SAMPLES + '/string-lariat-tension.npz', expect={'P': 0, 'E': 0})\n"
        ),
    )
    result = _run(pytester)
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(
        [
            "*lariat with extra tension: jump conditions not satisfied:",
            # the worst sample on P's physical scale (docs/reference/spec.md §9)
            "*momentum [[]momentumjump[]]: fail, max residual 0.05 *at sample 14",
            "*P at sample 14: inferred [[]-0.0380353, 0.0172994, 0.0274599[]], declared [[]0, 0, 0[]]*",
            "*energy [[]energyjump[]]: fail*",
            "*E at sample 11: inferred 0.0291201, declared 0 *",
        ]
    )
    text = result.stdout.str()
    assert "jumpcheck_check(SAMPLES + '/string-lariat-tension.npz'" in text  # the test's own line
    for hidden in ("testing.py", "pytest_plugin.py", "def assert_jump_conditions", "def __call__"):
        assert hidden not in text


def test_bad_input_fails_the_test_with_one_line(pytester):
    _suite(pytester, "def test_missing(jumpcheck_check):\n    jumpcheck_check(SAMPLES + '/nope.h5')\n")
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([f"*jumpcheck: {SAMPLES}/nope.h5: no such file*"])
    assert "Traceback" not in result.stdout.str() and "readers.py" not in result.stdout.str()


def test_suite_wide_tolerances(pytester):
    """A kink whose tension is off by 1e-6: fails at the default rtol, passes at 1e-3 from the
    command line or the ini file; a test's own rtol wins over both."""
    doc = string_tree(**{"plus.sigma": 4.0 + 4e-6})
    pytester.makefile(".json", case=json.dumps(doc))
    pytester.makepyfile(
        test_sim=(
            "def test_default(jumpcheck_check):\n"
            "    jumpcheck_check('case.json', expect={'P': 0})\n\n"
            "def test_strict(jumpcheck_check):\n"
            "    jumpcheck_check('case.json', expect={'P': 0}, rtol=1e-9)\n"
        )
    )
    _run(pytester).assert_outcomes(failed=2)
    _run(pytester, "--jumpcheck-rtol=1e-3").assert_outcomes(passed=1, failed=1)
    pytester.makeini("[pytest]\njumpcheck_rtol = 1e-3\n")
    _run(pytester).assert_outcomes(passed=1, failed=1)
    _run(pytester, "--jumpcheck-rtol=1e-12").assert_outcomes(failed=2)
    pytester.makeini("[pytest]\njumpcheck_rtol = loose\n")
    result = _run(pytester)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["*jumpcheck_rtol = 'loose': expected a float*"])
