"""The package type-checks under the [tool.mypy] settings in pyproject.toml (strict)."""

import subprocess
import sys

import pytest

from tests.helpers import ROOT


@pytest.mark.slow
def test_mypy_reports_no_errors():
    """``mypy`` over the files [tool.mypy] names: 0 errors (about 30 s without its cache)."""
    out = subprocess.run(
        [sys.executable, "-m", "mypy"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout.startswith("Success: no issues found"), out.stdout
