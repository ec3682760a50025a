"""The command line through click's runner, and once through a real subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from jumpcheck import __version__
from jumpcheck.cli import _parse_expect, main
from jumpcheck.exact import SAMPLES
from jumpcheck.report import worst_exit
from tests.helpers import ROOT
from tests.helpers import SAMPLES as SAMPLE_DIR


def invoke(*args, **kw):
    return CliRunner().invoke(main, list(args), **kw)


def test_version():
    result = invoke("--version")
    assert result.exit_code == 0
    assert __version__ in result.output


def test_validate_text_report():
    result = invoke("validate", str(SAMPLE_DIR / "string-cayley.json"))
    assert result.exit_code == 0
    out = result.output
    assert "Cayley's chain from a heap (string, 16 samples): PASS" in out
    for check_id in ("position", "velocity_compatibility", "inextensibility", "mass", "momentum", "energy"):
        assert check_id in out
    assert "the minus side is a reservoir" in out
    assert "galilean: invariant" in out and "rotation: invariant" in out
    assert "1 file: 1 pass" in out


def test_validate_json_report_has_the_spec_keys():
    result = invoke("validate", str(SAMPLE_DIR / "string-lariat-tension.npz"), "--format", "json")
    assert result.exit_code == 0
    report = json.loads(result.stdout)
    assert set(report) >= {"tool", "version", "report_format", "passed", "cases", "errors"}
    assert report["tool"] == "jumpcheck" and report["report_format"] == 1 and report["passed"]
    case = report["cases"][0]
    assert set(case) >= {
        "source",
        "name",
        "body",
        "n_samples",
        "passed",
        "checks",
        "supplies",
        "invariance",
        "declared",
    }
    assert case["declared"]["E_matches"] == "E"
    check = case["checks"][0]
    assert set(check) >= {
        "id",
        "equation",
        "status",
        "passed",
        "applicable",
        "max_residual",
        "max_scaled_residual",
        "worst_sample",
        "rtol",
        "atol",
    }
    assert set(case["supplies"]) == {"P", "E", "W", "D", "A", "G", "F_ext"}
    assert case["supplies"]["A"]["agent"] == case["supplies"]["G"]["agent"] == "mean"
    assert set(case["supplies"]["P"]) == {"mean", "min", "max"}  # no values without --per-sample
    gal = case["invariance"]["galilean"]
    assert set(gal) >= {"passed", "boosts", "max_change", "W_shift_error"}
    assert set(case["invariance"]["rotation"]) >= {"passed", "max_change"}


def test_per_sample_values():
    result = invoke("validate", str(SAMPLE_DIR / "string-table.json"), "--format", "json", "--per-sample")
    case = json.loads(result.stdout)["cases"][0]
    assert len(case["supplies"]["E"]["values"]) == case["n_samples"] == 16
    assert len(case["supplies"]["P"]["values"][0]) == 3


@pytest.mark.parametrize("sample", list(SAMPLES.values()), ids=lambda s: s.name)
def test_every_shipped_sample_gives_its_expected_exit_code(sample):
    result = invoke("validate", str(SAMPLE_DIR / sample.filename))
    assert result.exit_code == sample.expect, result.output


def test_batch_exit_code_is_the_worst():
    result = invoke("validate", *(str(SAMPLE_DIR / s.filename) for s in SAMPLES.values()))
    assert result.exit_code == worst_exit([s.expect for s in SAMPLES.values()])


def test_expect_option():
    path = str(SAMPLE_DIR / "string-lariat-tension.npz")
    result = invoke("validate", path, "--expect", "P=0,E=0", "--format", "json")
    assert result.exit_code == 1
    checks = {c["id"]: c for c in json.loads(result.stdout)["cases"][0]["checks"]}
    assert checks["momentum"]["status"] == "fail" and checks["energy"]["status"] == "fail"


def test_parse_expect():
    """--expect's texts are read by the parser the library and the configuration share."""
    from jumpcheck.quantities import parse_assignments

    assert parse_assignments(("P=0,E=0",)) == {"P": [0.0], "E": [0.0]}
    assert parse_assignments(("P=1,2,3", "E=-0.5")) == {"P": [1.0, 2.0, 3.0], "E": [-0.5]}
    declared = _parse_expect(None, None, ("P=1,2,3", "E=-0.5", "R=0"))
    assert {k: v.tolist() for k, v in declared.items()} == {
        "P": [[1.0, 2.0, 3.0]],
        "E": [-0.5],
        "R": [[0.0] * 3],
    }


@pytest.mark.parametrize("bad", ["Q=1", "P=x", "E=1,2", "1,2"])
def test_bad_expect_is_a_usage_error(bad):
    result = invoke("validate", str(SAMPLE_DIR / "string-lariat.json"), "--expect", bad)
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_boost_skip_only_and_tolerances():
    path = str(SAMPLE_DIR / "string-bad-compatibility.json")
    result = invoke(
        "validate",
        path,
        "--boost",
        "10,0,0",
        "--boost",
        "0,-5",
        "--only",
        "position",
        "--only",
        "galilean",
        "--format",
        "json",
    )
    assert result.exit_code == 0
    case = json.loads(result.stdout)["cases"][0]
    assert [c["id"] for c in case["checks"]] == ["position"]
    assert list(case["invariance"]) == ["galilean"]  # --only and --skip name the invariance verdicts too
    assert case["invariance"]["galilean"]["boosts"][-2:] == [[10.0, 0.0, 0.0], [0.0, -5.0, 0.0]]
    assert invoke("validate", path, "--rtol", "0.1").exit_code == 0
    assert invoke("validate", path, "--skip", "nonsense").exit_code == 2
    # a run that checks nothing cannot pass
    nothing = invoke("validate", path, "--only", "position", "--skip", "position")
    assert nothing.exit_code == 2 and "nothing was checked" in nothing.stderr
    assert invoke("validate", path, "--boost", "1,2,3,4").exit_code == 2


def test_stdin(tmp_path):
    text = (SAMPLE_DIR / "string-cayley.json").read_text()
    result = invoke("validate", "-", "--format", "json", input=text)
    assert result.exit_code == 0
    assert json.loads(result.stdout)["cases"][0]["source"] == "-"


def test_output_file(tmp_path):
    out = tmp_path / "report.json"
    result = invoke("validate", str(SAMPLE_DIR / "string-cayley.json"), "--format", "json", "-o", str(out))
    assert result.exit_code == 0 and result.output == ""
    assert json.loads(out.read_text())["passed"] is True


def test_equations():
    result = invoke("equations", "string")
    assert result.exit_code == 0
    assert "momentum" in result.output and "[momentumjump]" in result.output
    assert "[energyjump]" in result.output and "[compatibility]" in result.output
    assert invoke("equations", "rope").exit_code == 2


def test_sample_list_and_write(tmp_path):
    result = invoke("sample", "--list")
    assert result.exit_code == 0
    assert all(name in result.output for name in SAMPLES)
    out = tmp_path / "c.npz"
    assert invoke("sample", "string-cayley", "-o", str(out)).exit_code == 0
    assert invoke("validate", str(out)).exit_code == 0
    stdout = invoke("sample", "string-fold")
    assert json.loads(stdout.output)["body"] == "string"
    assert invoke("sample", "nope").exit_code == 2


def test_help_has_examples():
    result = invoke("validate", "--help")
    assert "Examples:" in result.output and "--expect" in result.output


def test_real_subprocess():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "jumpcheck",
            "validate",
            "samples/string-bad-compatibility.json",
            "samples/string-lariat.json",
            "missing.json",
            "--format",
            "json",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "missing.json: no such file"
    report = json.loads(proc.stdout)
    assert [c["passed"] for c in report["cases"]] == [False, True]
