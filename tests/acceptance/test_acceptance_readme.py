"""The README's Quick start and .ci/run agree, and the documented sample exists."""

import re

from tests.helpers import ROOT


def _quick_start():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"^## Quick start\s*```sh\n(.*?)```", text, re.S | re.M).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_quick_start_has_two_commands():
    install, tests = _quick_start()
    sample = re.search(r"jumpcheck validate (\S+)", install).group(1)
    assert (ROOT / sample).exists()
    assert "pytest" in tests


def test_ci_runs_the_readme_test_command():
    _, tests = _quick_start()
    assert tests in (ROOT / ".ci" / "run").read_text().splitlines()
