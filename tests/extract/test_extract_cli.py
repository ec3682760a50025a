"""`jumpcheck extract` and `jumpcheck validate` on field documents."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from jumpcheck.cli import main
from jumpcheck.documents import load
from jumpcheck.exact import SAMPLES
from jumpcheck.readers import read_tree
from tests.helpers import SAMPLES as SAMPLE_DIR

FOLD = str(SAMPLE_DIR / "fields-string-fold.npz")


def invoke(*args, **kw):
    return CliRunner().invoke(main, list(args), **kw)


@pytest.mark.parametrize("suffix", [".npz", ".json"])
def test_extract_writes_a_jump_document_with_uncertainties(tmp_path, suffix):
    out = tmp_path / f"jumps{suffix}"
    result = invoke("extract", FOLD, "-o", str(out), "--window", "14", "--gap", "2")
    assert result.exit_code == 0, result.output
    # s0_dot comes from a fit of the whole track, so no frame is lost to a time window
    assert f"{out}: 41 samples from 41 frames" in result.output
    doc = load(out)
    assert doc.kind == "jump"
    assert doc.n_samples == 41
    assert doc.plus.uncertainty.X_s.shape == (41, 3)
    assert (doc.jump.uncertainty.s0_dot > 0).all()
    info = read_tree(out)["extraction"]
    assert int(np.asarray(info["settings"]["window"])) == 14
    assert int(np.asarray(info["settings"]["gap"])) == 2
    assert int(np.asarray(info["frames"]["used"])) == 41


def test_extracted_file_checks_like_the_fields(tmp_path):
    out = tmp_path / "jumps.npz"
    assert invoke("extract", FOLD, "-o", str(out)).exit_code == 0
    direct = invoke("validate", FOLD, "--format", "json")
    via_file = invoke("validate", str(out), "--format", "json")
    assert direct.exit_code == via_file.exit_code == 0
    a, b = (json.loads(r.stdout)["cases"][0] for r in (direct, via_file))
    assert [c["status"] for c in a["checks"]] == [c["status"] for c in b["checks"]]
    np.testing.assert_allclose(a["supplies"]["P"]["mean"], b["supplies"]["P"]["mean"])
    np.testing.assert_allclose(a["supplies"]["E"]["uncertainty"], b["supplies"]["E"]["uncertainty"])
    assert a["extraction"]["on_the_fly"] is True
    assert "on_the_fly" not in b["extraction"]
    assert b["extraction"]["settings"]["degree"] == "adaptive"


def test_extract_to_stdout_pipes_into_validate():
    extracted = invoke("extract", FOLD, "--frames", "10:30")
    assert extracted.exit_code == 0
    tree = json.loads(extracted.stdout)
    assert tree["kind"] == "jump"
    assert tree["extraction"]["frames"]["selected"] == 20
    checked = invoke("validate", "-", "--format", "json", input=extracted.stdout)
    assert checked.exit_code == 0, checked.output
    assert json.loads(checked.stdout)["cases"][0]["n_samples"] == tree["extraction"]["frames"]["used"]


@pytest.mark.parametrize("fmt", ["npz", "hdf5", "nc"])
def test_extract_to_stdout_in_a_binary_container_pipes_into_validate(fmt):
    """`jumpcheck extract run.npz -o - --format npz | jumpcheck validate -` (issue 16)."""
    extracted = CliRunner().invoke(main, ["extract", FOLD, "-o", "-", "--format", fmt, "--frames", "10:30"])
    assert extracted.exit_code == 0, extracted.stderr
    data = extracted.stdout_bytes
    assert data[:4] == (b"PK\x03\x04" if fmt == "npz" else b"\x89HDF")
    as_json = invoke("extract", FOLD, "--frames", "10:30")
    checked, reference = (
        invoke("validate", "-", "--format", "json", input=given) for given in (data, as_json.stdout)
    )
    assert checked.exit_code == reference.exit_code == 0, checked.output
    a, b = (json.loads(r.stdout)["cases"][0] for r in (checked, reference))
    assert a["n_samples"] == b["n_samples"] == 20
    np.testing.assert_allclose(a["supplies"]["P"]["mean"], b["supplies"]["P"]["mean"], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (
            ["--format", "zarr"],
            "a zarr store is a directory and cannot go to standard output: give -o NAME.zarr",
        ),
        (["--format", "npz", "-o", "x.json"], "--format npz, but the suffix of x.json says json"),
        (["--format", "npzz"], "unknown format 'npzz' (did you mean 'npz'?)"),
    ],
)
def test_extract_format_errors_are_one_line(args, words, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke("extract", FOLD, *args)
    assert result.exit_code == 2 and result.stderr.strip().splitlines() == [
        next(line for line in result.stderr.splitlines() if words in line)
    ], result.stderr
    assert not (tmp_path / "x.json").exists()


def test_validate_options_reach_the_extraction():
    result = invoke(
        "validate",
        FOLD,
        "--format",
        "json",
        "--degree",
        "3",
        "--window",
        "10",
        "--gap",
        "1",
        "--time-degree",
        "3",
        "--time-window",
        "9",
        "--frames",
        "::2",
    )
    assert result.exit_code == 0, result.output
    settings = json.loads(result.stdout)["cases"][0]["extraction"]["settings"]
    assert settings == {
        "degree": 3,
        "window": 10,
        "gap": 1,
        "time_degree": 3,
        "time_window": 9,
        "frames": "::2",
    }


def test_text_report_says_the_states_were_extracted():
    result = invoke("validate", FOLD)
    assert result.exit_code == 0
    assert "extracted from raw fields: degree adaptive; window adaptive; gap adaptive" in result.output
    assert "s0 given (track.s0)" in result.output
    assert "uncertainty δ up to" in result.output
    assert " ± " in result.output


def test_inconclusive_exit_code():
    result = invoke("validate", str(SAMPLE_DIR / "fields-string-fold-noisy.npz"))
    assert result.exit_code == 3
    assert "INCONCLUSIVE" in result.output


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--frames", "a:b"], "frames"),
        (["--window", "2"], "window: must be at least degree + 2"),
        (["--time-window", "8"], "time_window: must be odd"),
        (["--window", "200"], "fields: no frame where the windows fit"),
    ],
)
def test_bad_settings_are_input_errors(args, words):
    result = invoke("extract", FOLD, *args)
    assert result.exit_code == 2
    assert words in result.output
    assert "Traceback" not in result.output


def test_extract_needs_a_field_document():
    result = invoke("extract", str(SAMPLE_DIR / "string-cayley.json"))
    assert result.exit_code == 2
    assert "kind: expected a field document" in result.output


def test_validate_reports_bad_settings_per_file():
    result = invoke("validate", FOLD, str(SAMPLE_DIR / "string-cayley.json"), "--window", "200")
    # the field document cannot be extracted (exit 2); the jump document checks as usual
    assert result.exit_code == 2
    assert "no frame where the windows fit" in result.output
    assert "1 pass" in result.output


def test_field_samples_are_registered():
    names = {s.name for s in SAMPLES.values() if s.name.startswith("fields-")}
    assert {"fields-string-fold", "fields-string-cayley", "fields-string-lariat-tracked"} <= names
    assert {f"fields-string-lariat-n{n}" for n in (50, 100, 200, 400)} <= names
    for name in names:
        assert (SAMPLE_DIR / f"{name}.npz").stat().st_size < 1_000_000
