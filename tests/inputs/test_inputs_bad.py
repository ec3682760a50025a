"""Bad input: exit code 2, one line naming the file and the field, never a traceback."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest
from click.testing import CliRunner

from jumpcheck.cli import main
from tests.helpers import DELETE, string_tree


def _run(args, **kw):
    return CliRunner().invoke(main, ["validate", *args], **kw)


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text) if isinstance(text, str) else path.write_bytes(text)
    return str(path)


def _json(tree):
    return json.dumps(tree, default=lambda a: a.tolist(), allow_nan=True)


CASES = {
    "truncated": ('{"jumpcheck": 1, "kind": "jump", "bo', "not valid JSON"),
    "top-level array": ("[1, 2, 3]", "the top level must be a JSON object, not an array"),
    "deeply nested array": ("[" * 100000 + "]" * 100000, "not valid JSON: nested too deeply"),
    "deeply nested object": ('{"a":' * 100000 + "1" + "}" * 100000, "not valid JSON: nested too deeply"),
    "nan": (
        _json(string_tree(**{"plus.X": [[0, 0, 0], [0, float("nan"), 0]]})),
        "plus.X[1][1]: not a finite number",
    ),
    "infinity": (_json(string_tree(**{"plus.sigma": float("inf")})), "plus.sigma: not a finite number"),
    "string for number": (
        _json(string_tree(**{"minus.X_t": [0, "fast", 0]})),
        "minus.X_t[1]: expected a number, got 'fast'",
    ),
    "4 components": (
        _json(string_tree(**{"plus.X": [0, 0, 0, 0]})),
        "plus.X: a vector needs 2 or 3 components, got 4",
    ),
    "sample mismatch": (
        _json(string_tree(**{"jump.s0_dot": [1.0, 2.0, 3.0]})),
        "plus.X_s: has 2 samples, but jump.s0_dot has 3",
    ),
    "empty array": (_json(string_tree(**{"jump.s0_dot": []})), "jump.s0_dot: empty array"),
    "missing field": (_json(string_tree(**{"plus.X_s": DELETE})), "plus.X_s: required field is missing"),
    "unknown body": (_json(string_tree(body="rope")), "body: unknown body 'rope'"),
    "unknown kind": (_json(string_tree(kind="state")), "kind: unknown kind 'state'"),
    "mu not positive": (_json(string_tree(**{"params.mu": -1.0})), "params.mu: must be > 0"),
    "unknown field": (_json(string_tree(**{"plus.X_sss": [0, 0, 0]})), "plus.X_sss: unknown field"),
    "two reservoirs": (
        _json(string_tree(plus={"reservoir": True}, minus={"reservoir": True})),
        "minus.reservoir: at most one side",
    ),
    "wrong version": (_json(string_tree(jumpcheck=2)), "jumpcheck: must be 1, got 2"),
    "empty file": ("", "empty file"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_json(tmp_path, case):
    text, message = CASES[case]
    path = _write(tmp_path, "bad.json", text)
    result = _run([path])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"{path}: ")
    assert message in lines[0]
    assert "Traceback" not in result.output + result.stderr


def test_missing_file_and_directory_without_documents(tmp_path):
    (tmp_path / "notes.txt").write_text("not a document")
    result = _run([str(tmp_path / "nope.json"), str(tmp_path)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert lines == [
        f"{tmp_path / 'nope.json'}: no such file",
        f"{tmp_path}: no documents (.json, .npz, .h5, .hdf5, .zarr, .nc) in this directory",
    ]


def test_corrupt_npz(tmp_path):
    path = _write(tmp_path, "bad.npz", b"PK\x03\x04garbage-not-a-zip")
    result = _run([path])
    assert result.exit_code == 2
    assert "not a readable NPZ file" in result.stderr


def test_npz_with_pickled_object_array(tmp_path):
    buffer = io.BytesIO()
    np.savez(
        buffer,
        **{
            "jumpcheck": np.array(1),
            "kind": np.array("jump"),
            "body": np.array("string"),
            "plus/X": np.array([{"evil": 1}], dtype=object),
        },
    )
    path = _write(tmp_path, "pickled.npz", buffer.getvalue())
    result = _run([path])
    assert result.exit_code == 2
    assert f"{path}: plus.X: object (pickled) arrays are not accepted" in result.stderr


def test_npz_member_truncated(tmp_path):
    from jumpcheck.containers.npz import dumps as tree_to_npz
    from jumpcheck.exact import string as exact

    data = tree_to_npz(exact.fold())
    path = _write(tmp_path, "cut.npz", data[: len(data) // 2])
    result = _run([path])
    assert result.exit_code == 2
    assert path in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_a_bad_file_does_not_stop_the_batch(tmp_path):
    good = "samples/string-lariat.json"
    bad = _write(tmp_path, "bad.json", "{")
    failing = "samples/string-bad-compatibility.json"
    result = _run([good, bad, failing, "--format", "json"])
    assert result.exit_code == 2
    report = json.loads(result.stdout)
    assert [c["source"] for c in report["cases"]] == [good, failing]
    assert [c["passed"] for c in report["cases"]] == [True, False]
    assert report["errors"] == [
        {
            "source": bad,
            "message": "not valid JSON: Expecting property name enclosed in double quotes at line 1 column 2",
        }
    ]


def test_zip_that_is_not_npz(tmp_path):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.writestr("readme.txt", "hello")
    path = _write(tmp_path, "x.npz", buffer.getvalue())
    result = _run([path])
    assert result.exit_code == 2
    assert path in result.stderr


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"plus.tension": 1.0}, "plus.tension: unknown field (did you mean 'sigma'?)"),
        ({"plus.sigam": 1.0}, "plus.sigam: unknown field (did you mean 'sigma'?)"),
        ({"minus.x_t": [0, 0, 0]}, "minus.x_t: unknown field (did you mean 'X_t'?)"),
        ({"params.density": 1.0}, "params.density: unknown field (did you mean 'mu'?)"),
        ({"jump.speed": 1.0}, "jump.speed: unknown field (did you mean 's0_dot'?)"),
        ({"unit": "SI"}, "unit: unknown field (did you mean 'units'?)"),
    ],
)
def test_unknown_keys_name_the_nearest_valid_key(tmp_path, overrides, message):
    path = _write(tmp_path, "case.json", _json(string_tree(**overrides)))
    result = _run([path])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert result.stderr.splitlines() == [f"{path}: {message}"]


def test_a_long_unknown_key_gets_no_suggestion(tmp_path):
    """A key of thousands of characters (within limits.string_chars) gets no suggestion: a long
    untrusted name is not compared character by character with every field."""
    tree = string_tree()
    tree["plus"]["sigma" * 800] = 1.0
    path = _write(tmp_path, "case.json", _json(tree))
    result = _run([path])
    assert result.exit_code == 2 and "unknown field" in result.stderr and "did you mean" not in result.stderr


def test_a_declared_supply_the_body_does_not_have_is_an_input_error(tmp_path):
    """``--expect R=0`` on a string (no torque supply) is exit 2, not silently dropped; on an elastica
    it is checked; in the file it is an unknown field with the body's supplies."""
    string = _write(tmp_path, "string.json", _json(string_tree()))
    result = _run([string, "--expect", "R=0"])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        f"{string}: --expect: a string has no supply R (it declares P, E or W)"
    ]
    assert _run([string, "--expect", "P=0"]).exit_code in (0, 1)
    in_file = _write(tmp_path, "declared.json", _json(string_tree(supplies={"R": [0, 0, 0]})))
    result = _run([in_file])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        f"{in_file}: supplies.R: unknown field (a string declares P, E or W)"
    ]
    from tests.helpers.elastica_states import ROLLING

    elastica = _write(tmp_path, "elastica.json", _json(ROLLING))
    assert _run([elastica, "--expect", "R=0,0.99955"]).exit_code == 0
    # a batch: the string is the one input error, the elastica is still checked
    both = _run([string, elastica, "--expect", "R=0,0.99955", "--format", "json"])
    report = json.loads(both.stdout)
    assert both.exit_code == 2 and [e["source"] for e in report["errors"]] == [string]
    assert [c["source"] for c in report["cases"]] == [elastica] and report["cases"][0]["passed"]
