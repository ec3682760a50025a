"""`import jumpcheck` stays light: neither click nor rich (nor pydantic, matplotlib or a simulator)."""

import subprocess
import sys

from tests.helpers import ROOT

HEAVY = (
    "click",
    "rich",
    "pydantic",
    "matplotlib",
    "mujoco",
    "elastica",
    "numba",
    "h5py",
    "zarr",
    "xarray",
    "dask",
    "distributed",
)


def test_import_is_light():
    code = f"import sys, jumpcheck; print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_adapters_package_imports_no_simulator():
    """The simulators are imported only by their own adapter modules."""
    code = (
        "import sys, jumpcheck.adapters, jumpcheck.adapters._frames, jumpcheck.api; "
        f"print(sorted(m for m in {HEAVY[3:]!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_lazy_public_api():
    import jumpcheck

    assert callable(jumpcheck.check) and callable(jumpcheck.load)
    assert jumpcheck.check_many.__module__ == "jumpcheck.api"
    assert jumpcheck.Report.__name__ == "Report"
    assert issubclass(jumpcheck.JumpcheckError, Exception)


def test_plain_text_report_does_not_import_rich(tmp_path):
    """Text to a pipe is drawn without rich (its import is the largest start-up cost)."""
    code = (
        "import sys\n"
        "from jumpcheck.cli import main\n"
        "try:\n"
        "    main(['validate', 'samples/string-cayley.json'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "sys.stderr.write(str('rich' in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stderr.strip() == "False"
    assert "string-cayley.json — Cayley's chain from a heap (string, 16 samples): PASS" in out.stdout


def test_batches_import_dask_only_on_a_cluster(tmp_path):
    """A serial or -j batch (the command line included) does not import dask."""
    code = (
        "import sys, jumpcheck\n"
        "from jumpcheck.cli import main\n"
        "jumpcheck.check_many(['samples/string-cayley.json'], jobs=2)\n"
        "try:\n"
        "    main(['validate', 'samples/', '-j', '2', '--format', 'json', '-o', sys.argv[1]])\n"
        "except SystemExit:\n"
        "    pass\n"
        "print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "r.json")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == "[]"
