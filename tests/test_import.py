"""`import jumpcheck` stays light: neither click nor rich (nor pydantic) at import time."""

import subprocess
import sys

from .conftest import ROOT


def test_import_is_light():
    code = "import sys, jumpcheck; print(sorted(m for m in ('click', 'rich', 'pydantic') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_lazy_public_api():
    import jumpcheck

    assert callable(jumpcheck.check) and callable(jumpcheck.load)
    assert jumpcheck.Report.__name__ == "Report"
    assert issubclass(jumpcheck.JumpcheckError, Exception)
