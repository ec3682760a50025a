"""The code stays clean under the ruff settings in pyproject.toml."""

import subprocess
import sys

import pytest

from tests.helpers import ROOT

pytest.importorskip("ruff", reason="ruff is in the test extras")


def test_ruff_check_is_clean():
    out = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "--no-cache", "jumpcheck", "tests", "benchmarks"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
