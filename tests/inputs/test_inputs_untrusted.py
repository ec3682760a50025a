"""Untrusted input in CI (issue 13): one test per class of hostile input the campaign found.

Crashes become one-line input errors (exit 2), hangs and unbounded reads are refused before
they start, outputs respect what they write onto, and a file cannot make itself pass.
"""

from __future__ import annotations

import io
import json
import os
import stat
import struct
import subprocess
import sys
import threading
import zipfile

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.containers.npz import dumps as tree_to_npz
from jumpcheck.documents import parse, parse_with_pydantic
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import string as exact
from jumpcheck.limits import Limits
from jumpcheck.readers import read_tree
from tests.helpers import ROOT, string_tree


def _validate(*args, **kw):
    return CliRunner().invoke(main, ["validate", *map(str, args), "--no-config"], **kw)


def _one_line(result, *words):
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output, result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def _npz_bytes(tree=None, compression=zipfile.ZIP_STORED) -> bytearray:
    tree = tree or exact.fold()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression) as archive:
        for key, value in _flat(tree):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(value))
            archive.writestr(key + ".npy", member.getvalue())
    return bytearray(buffer.getvalue())


def _flat(tree, prefix=""):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flat(value, f"{prefix}{key}/")
        else:
            yield prefix + key, value


def _central(data: bytearray) -> list[int]:
    return [i for i in range(len(data) - 4) if data[i : i + 4] == b"PK\x01\x02"]


# --- crashes that are now one line -------------------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda d, at: d.__setitem__(at + 8, d[at + 8] | 0x1), "encrypted"),
        (lambda d, at: d.__setitem__(at + 8, d[at + 8] | 0x20), "patched data"),
        (lambda d, at: struct.pack_into("<H", d, at + 10, 6), "compression method 6"),
        (lambda d, at: struct.pack_into("<H", d, at + 10, 9), "compression method 9"),
        (lambda d, at: struct.pack_into("<H", d, at + 10, 99), "compression method 99"),
    ],
    ids=["encrypted", "patched", "method-6", "method-9", "method-99"],
)
def test_zip_members_zipfile_cannot_read(tmp_path, edit, words):
    data = _npz_bytes()
    edit(data, _central(data)[0])
    (tmp_path / "x.npz").write_bytes(data)
    _one_line(_validate(tmp_path / "x.npz"), str(tmp_path / "x.npz"), words)


def test_a_corrupted_deflate_stream(tmp_path):
    data = _npz_bytes(compression=zipfile.ZIP_DEFLATED)
    at = data.find(b"PK\x03\x04") + 30 + len("jumpcheck.npy") + 5
    data[at : at + 8] = b"\xff" * 8
    (tmp_path / "x.npz").write_bytes(data)
    _one_line(_validate(tmp_path / "x.npz"), "jumpcheck")


def test_a_npy_header_length_of_20(tmp_path):
    data = _npz_bytes()
    at = data.find(b"\x93NUMPY")
    struct.pack_into("<H", data, at + 8, 20)
    (tmp_path / "x.npz").write_bytes(data)
    _one_line(_validate(tmp_path / "x.npz"), "jumpcheck")


def test_a_declared_shape_of_a_trillion_rows_allocates_nothing(tmp_path):
    data = bytes(_npz_bytes())
    # rewrite one member's header with a huge shape
    buffer = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(data)) as source, zipfile.ZipFile(buffer, "w") as target:
        for info in source.infolist():
            member = source.read(info)
            if info.filename == "plus/X.npy":
                member = member.replace(b"(16, 3)", b"(1000000000000, 3)")
            target.writestr(info.filename, member)
    (tmp_path / "x.npz").write_bytes(buffer.getvalue())
    line = _one_line(_validate(tmp_path / "x.npz"), "plus.X", "declares shape 1000000000000×3")
    assert "holds" in line


def test_a_bare_npy_file_named_npz(tmp_path):
    np.save(tmp_path / "x.npy", np.zeros((4, 3)))
    os.rename(tmp_path / "x.npy", tmp_path / "x.npz")
    _one_line(_validate(tmp_path / "x.npz"), "a single .npy array, not an NPZ archive")


@pytest.mark.parametrize("where", ["a value", "an unknown key"])
def test_an_integer_of_4301_digits(tmp_path, where):
    text = json.dumps(string_tree(), default=lambda a: a.tolist())
    big = "1" * 4301
    text = (
        text.replace('"mu": 1.0', f'"mu": {big}')
        if where == "a value"
        else "{" + f'"junk": {big}, ' + text[1:]
    )
    (tmp_path / "x.json").write_text(text)
    _one_line(_validate(tmp_path / "x.json"), "an integer of 4301 digits")


def test_a_tolerance_of_ten_to_the_400(tmp_path):
    text = json.dumps({**string_tree(), "tolerance": {"rtol": "BIG"}})
    (tmp_path / "x.json").write_text(text.replace('"BIG"', "1" + "0" * 400))
    _one_line(_validate(tmp_path / "x.json"), "an integer of 401 digits")
    (tmp_path / "x.json").write_text(text.replace('"BIG"', "1e400"))
    _one_line(_validate(tmp_path / "x.json"), "tolerance.rtol", "finite number")
    with pytest.raises(JumpcheckError, match="finite number >= 0"):
        jumpcheck.check({**string_tree(), "tolerance": {"rtol": 10**400}})
    # a scalar for every component of a declared vector supply, beyond float64 (both validators)
    for validate in (parse, parse_with_pydantic):
        with pytest.raises(JumpcheckError, match=r"supplies\.P: a number too large for a float"):
            validate({**string_tree(), "supplies": {"P": 10**400}}, "x")


def test_a_lone_surrogate_in_the_name(tmp_path):
    (tmp_path / "x.json").write_bytes(
        json.dumps({**string_tree(), "name": "A"}).replace('"name": "A"', '"name": "\\ud800"').encode()
    )
    _one_line(_validate(tmp_path / "x.json"), "name", "lone surrogate")
    with pytest.raises(JumpcheckError, match="lone surrogate"):
        jumpcheck.check({**string_tree(), "name": "\ud800"})


@pytest.mark.parametrize(
    "value",
    [np.array([1, 1]), np.array([], dtype=int), np.zeros((), dtype="V4")],
    ids=["[1, 1]", "[]", "void"],
)
def test_npz_version_members_that_are_not_a_version(tmp_path, value):
    tree = {**exact.fold(), "jumpcheck": value}
    (tmp_path / "x.npz").write_bytes(tree_to_npz(tree))
    _one_line(_validate(tmp_path / "x.npz"), "jumpcheck")


def test_a_configuration_nested_50000_deep(tmp_path, monkeypatch):
    (tmp_path / ".git").mkdir()
    (tmp_path / "jumpcheck.toml").write_text("x = " + "[" * 50_000 + "]" * 50_000 + "\n")
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["validate", str(ROOT / "samples" / "string-cayley.json")])
    _one_line(result, "jumpcheck.toml", "not valid TOML")


def test_messages_show_arrays_by_their_shape(tmp_path):
    with pytest.raises(JumpcheckError) as err:
        jumpcheck.check({**string_tree(), "tolerance": {"rtol": np.zeros((3, 3))}})
    assert err.value.message == "expected a number >= 0, got an array of shape 3×3"


@pytest.mark.parametrize(
    "bad",
    [{"jumpcheck": [1]}, {"jumpcheck": True}, {"tolerance": {"atol": b"1e-09"}}],
    ids=["list", "true", "bytes"],
)
def test_the_validators_agree_where_they_did_not(bad):
    from jumpcheck.documents import parse, parse_with_pydantic

    tree = {**string_tree(), **bad}
    locations = []
    for validate in (parse, parse_with_pydantic):
        with pytest.raises(JumpcheckError) as err:
            validate(tree, "x.json")
        locations.append(err.value.location)
    assert locations[0] == locations[1] == next(iter(bad)) + (".atol" if "tolerance" in bad else "")


# --- hangs and memory ----------------------------------------------------------------------------


def test_a_fifo_is_refused_directly_and_in_a_batch(tmp_path):
    os.mkfifo(tmp_path / "x.json")
    _one_line(_validate(tmp_path / "x.json"), "not a regular file")
    (tmp_path / "good.json").write_text((ROOT / "samples" / "string-cayley.json").read_text())
    result = _validate(tmp_path)
    assert result.exit_code == 2 and "1 pass" in result.stdout and "not a regular file" in result.stderr


def test_a_link_to_an_endless_device_is_refused(tmp_path):
    os.symlink("/dev/zero", tmp_path / "z.json")
    _one_line(_validate(tmp_path / "z.json"), "not a regular file")


def test_a_zip_bomb_is_refused_before_it_inflates(tmp_path):
    tree = {**exact.fold(), "plus": {**exact.fold()["plus"], "X": np.zeros((200_000, 3))}}
    (tmp_path / "bomb.npz").write_bytes(tree_to_npz(tree, compressed=True))
    assert (tmp_path / "bomb.npz").stat().st_size < 100_000
    with pytest.raises(JumpcheckError, match=r"inflates to 4800128 bytes, more than limits\.inflated_bytes"):
        read_tree(tmp_path / "bomb.npz", Limits(inflated_bytes=1 << 20))
    assert read_tree(tmp_path / "bomb.npz")["plus"]["X"].shape == (200_000, 3)


def test_a_long_text_in_an_array_is_refused_before_numpy_sees_it(tmp_path):
    (tmp_path / "x.json").write_text(json.dumps(string_tree(**{"plus.sigma": [1.0, "y" * 1_000_000]})))
    line = _one_line(_validate(tmp_path / "x.json"), "plus.sigma[1]: expected a number, got 'yyy")
    assert len(line) < 200


def test_fortran_order_and_deflated_members_stay_out_of_memory(tmp_path, monkeypatch):
    """Large members that cannot be mapped in place are spilled to a mapped temporary file;
    Fortran-order mapped members release their pages column by column."""
    from jumpcheck.containers import _spill

    monkeypatch.setattr(_spill, "SPILL_MIN_BYTES", 1 << 16)
    n = 50_000
    tree = exact.fold(n)
    tree["plus"]["X_t"] = np.asfortranarray(tree["plus"]["X_t"])
    (tmp_path / "deflated.npz").write_bytes(tree_to_npz(tree, compressed=True))
    read = read_tree(tmp_path / "deflated.npz")
    assert isinstance(read["plus"]["X"], np.memmap)
    assert read["plus"]["X_t"].flags.f_contiguous
    np.testing.assert_array_equal(read["plus"]["X_t"], tree["plus"]["X_t"])
    report = jumpcheck.check(tmp_path / "deflated.npz")
    assert report.cases[0].n_samples == n and report.exit_code == 0


def test_a_json_document_above_the_limit(tmp_path):
    (tmp_path / "x.json").write_text(json.dumps(string_tree()))
    with pytest.raises(JumpcheckError, match=r"more than limits\.json_bytes = 100"):
        jumpcheck.check(tmp_path / "x.json", limits=Limits(json_bytes=100))


def test_a_ten_megabyte_body_is_not_echoed(tmp_path):
    (tmp_path / "x.json").write_text(json.dumps({**string_tree(), "body": "rope" * 2_500_000}))
    line = _one_line(_validate(tmp_path / "x.json"))
    assert len(line) < 400


# --- outputs ---------------------------------------------------------------------------------------
SAMPLE = ROOT / "samples" / "string-cayley.json"


def test_output_onto_a_device_writes_it_and_keeps_it():
    assert _validate(SAMPLE, "-o", "/dev/null").exit_code == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_output_through_a_symlink_replaces_its_target(tmp_path):
    (tmp_path / "real.json").write_text("old")
    os.symlink(tmp_path / "real.json", tmp_path / "link.json")
    assert _validate(SAMPLE, "--format", "json", "-o", tmp_path / "link.json").exit_code == 0
    assert os.path.islink(tmp_path / "link.json")
    assert json.loads((tmp_path / "real.json").read_text())["passed"] is True


def test_output_into_a_fifo_is_written_directly(tmp_path):
    os.mkfifo(tmp_path / "pipe")
    got = []
    reader = threading.Thread(target=lambda: got.append((tmp_path / "pipe").read_text()))
    reader.start()
    assert _validate(SAMPLE, "--format", "json", "-o", tmp_path / "pipe").exit_code == 0
    reader.join(10)
    assert json.loads(got[0])["passed"] is True and stat.S_ISFIFO(os.stat(tmp_path / "pipe").st_mode)


def test_output_onto_a_hard_link_and_a_private_file(tmp_path):
    (tmp_path / "a.json").write_text("old")
    os.link(tmp_path / "a.json", tmp_path / "b.json")
    os.chmod(tmp_path / "a.json", 0o600)
    assert _validate(SAMPLE, "--format", "json", "-o", tmp_path / "a.json").exit_code == 0
    assert json.loads((tmp_path / "b.json").read_text())["passed"] is True  # both links see it
    assert stat.S_IMODE(os.stat(tmp_path / "a.json").st_mode) == 0o600
    if os.geteuid() == 0:  # as root, an existing file keeps its owner too
        os.chown(tmp_path / "b.json", 12345, 12345)
        os.unlink(tmp_path / "a.json")
        assert _validate(SAMPLE, "--format", "json", "-o", tmp_path / "b.json").exit_code == 0
        assert (os.stat(tmp_path / "b.json").st_uid, os.stat(tmp_path / "b.json").st_gid) == (12345, 12345)


def test_temporary_files_of_killed_runs_are_removed_and_sigterm_cleans_up(tmp_path):
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True
    ).stdout.strip()
    stale = tmp_path / f".report.json.jumpcheck-{dead}.tmp"
    stale.write_text("partial")
    assert _validate(SAMPLE, "-o", tmp_path / "report.json").exit_code == 0
    assert not stale.exists() and (tmp_path / "report.json").exists()
    before = (tmp_path / "report.json").read_text()
    # SIGTERM in the middle of a write: the temporary file goes, the old report stays
    code = (
        "import os, signal, sys\n"
        "from jumpcheck.writers import atomic_open\n"
        f"with atomic_open({str(tmp_path / 'report.json')!r}) as handle:\n"
        "    handle.write('half')\n"
        "    os.kill(os.getpid(), signal.SIGTERM)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 128 + 15
    assert [p.name for p in tmp_path.iterdir()] == ["report.json"]
    assert (tmp_path / "report.json").read_text() == before


def test_an_unreadable_path_among_others_is_reported_and_the_others_checked(tmp_path):
    result = _validate(SAMPLE, tmp_path / "missing.json", ROOT / "samples" / "string-lariat.json")
    assert result.exit_code == 2 and "2 pass" in result.stdout
    assert result.stderr.strip() == f"{tmp_path / 'missing.json'}: no such file"


# --- a file that cannot pass itself ----------------------------------------------------------------
BAD = ROOT / "samples" / "string-bad-compatibility.json"


def test_strict_documents_cannot_loosen_tolerances(tmp_path):
    tree = json.loads(BAD.read_text())
    tree["tolerance"] = {"rtol": 1.0, "atol": 1.0}
    (tmp_path / "loose.json").write_text(json.dumps(tree))
    assert _validate(tmp_path / "loose.json").exit_code == 0  # the file's own block applies
    assert _validate(tmp_path / "loose.json", "--strict").exit_code == 1
    tree["tolerance"] = {"checks": {"position": {"rtol": 1e-12}}}  # tightening is allowed
    (tmp_path / "tight.json").write_text(json.dumps(tree))
    case = jumpcheck.check(tmp_path / "tight.json", strict=True).cases[0]
    assert case.check("position").rtol == 1e-12 and case.check("momentum").rtol == 1e-9


def test_strict_documents_cannot_bring_uncertainties(tmp_path):
    extracted = jumpcheck.documents.extracted_tree(
        jumpcheck.documents.load(ROOT / "samples" / "fields-string-fold-wrong-tension.npz"), "x"
    )
    with pytest.raises(JumpcheckError, match="strict: a document may not bring its own uncertainties"):
        jumpcheck.check(extracted, strict=True)
    assert jumpcheck.check(extracted).exit_code in (1, 3)
    # its own extraction of a field document is jumpcheck's, so strict allows it
    case = jumpcheck.check(ROOT / "samples" / "fields-string-fold.npz", strict=True).cases[0]
    assert case.extraction["on_the_fly"] and case.check("momentum").max_uncertainty is not None


def test_unknown_check_ids_in_a_files_tolerances(tmp_path):
    with pytest.raises(JumpcheckError) as err:
        jumpcheck.check({**string_tree(), "tolerance": {"checks": {"momentm": {"rtol": 1.0}}}})
    assert err.value.location == "tolerance.checks.momentm" and "did you mean 'momentum'" in err.value.message


def test_duplicate_keys_are_an_error(tmp_path):
    good = json.dumps(string_tree())
    bad_first = good.replace('"plus": {', '"plus": {"sigma": -100.0, ', 1)
    (tmp_path / "x.json").write_text(bad_first)
    _one_line(_validate(tmp_path / "x.json"), "the key 'sigma' appears twice in one object")


def _repeated_key_by_regex(data: bytes, depth: int = 64):
    """An independent reference for the scan of repeated keys (which finds braces and quotes
    with bytes.find): one regular expression over every token, as the scan was written before;
    the first repeated key, "depth", or None."""
    import re

    tokens = re.compile(rb'[^{}"]*+(?:([{}])|("(?:[^"\\]|\\.)*+")(\s*:)?|\Z)')
    scopes: list[set] = []
    for match in tokens.finditer(data):
        if match.group(1) == b"{":
            scopes.append(set())
            if len(scopes) > depth:
                return "depth"
        elif match.group(1) == b"}":
            scopes.pop()
        elif match.group(3) and scopes:
            key = json.loads(match.group(2))
            if key in scopes[-1]:
                return key
            scopes[-1].add(key)
    return None


def test_the_scan_for_repeated_keys_agrees_with_a_regular_expression():
    from jumpcheck.containers.json import _check_keys

    rng = np.random.default_rng(11)
    texts = ["a", "b", "{", "}", 'q"', "x\\", '{"a": 1}', "é", "a b"]

    def value(level):
        kind = rng.integers(0, 5 if level < 4 else 3)
        if kind == 0:
            return float(rng.standard_normal())
        if kind == 1:
            return str(rng.choice(texts))
        if kind == 2:
            return [value(level + 1) for _ in range(rng.integers(0, 3))]
        if kind == 3:
            return obj(level + 1)
        return None

    def obj(level):
        keys = [str(rng.choice(texts)) for _ in range(rng.integers(0, 4))]
        body = ", ".join(f"{json.dumps(k)}: {json.dumps(value(level))}" for k in keys)
        return json.loads("{" + body + "}") if len(set(keys)) == len(keys) else _Raw("{" + body + "}")

    class _Raw(str):
        pass

    found = {"repeated": 0, "none": 0}
    for _ in range(600):
        keys = [str(rng.choice(texts)) for _ in range(rng.integers(1, 5))]
        parts = []
        for k in keys:
            v = value(1)
            parts.append(
                f"{json.dumps(k)}:{' ' * int(rng.integers(0, 2))}{v if isinstance(v, _Raw) else json.dumps(v)}"
            )
        data = ("{" + ", ".join(parts) + "}").encode()
        expected = _repeated_key_by_regex(data)
        try:
            _check_keys(data, "x", Limits())
            got = None
        except JumpcheckError as err:
            got = err.message
        if expected is None:
            assert got is None, data
            found["none"] += 1
        else:
            assert got is not None and repr(expected) in got, (data, got)
            found["repeated"] += 1
    assert min(found.values()) > 100, found


@pytest.mark.parametrize("depth", [65, 1020, 5000])
def test_objects_nested_deeply(tmp_path, depth):
    """orjson parses 1020 levels, the standard library ~1000: either way one line, not a RecursionError."""
    deep = '{"a": ' * depth + "1" + "}" * depth
    (tmp_path / "x.json").write_text(json.dumps({**string_tree(), "meta": "DEEP"}).replace('"DEEP"', deep))
    line = _one_line(_validate(tmp_path / "x.json"), "x.json")
    assert "nested more than limits.json_depth = 64 deep" in line or "nested too deeply" in line
    (tmp_path / "y.json").write_text(
        json.dumps({**string_tree(), "meta": "DEEP"}).replace('"DEEP"', deep[:-1])
    )
    assert _validate(tmp_path / "y.json").exit_code == 2


@pytest.mark.parametrize("ragged", [False, True], ids=["uniform", "ragged"])
def test_lists_nested_deeply(tmp_path, ragged):
    """Lists nested 1,000 deep (orjson parses them) are one line, from the file or from a tree:
    the checks of the entries have no recursion of their own to exhaust."""
    deep: object = 1.0
    for _ in range(1000):
        deep = [deep]
    value = [1.0, deep] if ragged else deep
    message = "ragged array" if ragged else "lists nested more than 8 deep"
    with pytest.raises(JumpcheckError, match=message):
        jumpcheck.check({**string_tree(), "jump": {**string_tree()["jump"], "s0_dot": value}})
    text = json.dumps({**string_tree(), "jump": "DEEP"}, default=lambda a: a.tolist())
    deep_text = "[" * 1000 + "1.0" + "]" * 1000
    deep_text = f"[1.0, {deep_text}]" if ragged else deep_text
    (tmp_path / "x.json").write_text(text.replace('"DEEP"', f'{{"s0_dot": {deep_text}, "t": [0.0]}}'))
    _one_line(_validate(tmp_path / "x.json"), "jump.s0_dot", message)


def test_headers_that_claim_half_the_rows(tmp_path):
    buffer = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(bytes(_npz_bytes()))) as source, zipfile.ZipFile(buffer, "w") as target:
        for info in source.infolist():
            member = source.read(info)
            if info.filename.startswith(("plus/", "minus/")) and b"(16, 3)" in member:
                member = member.replace(b"(16, 3)", b"(8, 3) ", 1)
            target.writestr(info.filename, member)
    (tmp_path / "x.npz").write_bytes(buffer.getvalue())
    _one_line(_validate(tmp_path / "x.npz"), "declares shape 8×3", "holds 384 bytes")


def test_the_crc_of_a_mapped_member_is_verified(tmp_path):
    tree = exact.fold(60_000)  # members of 1.4 MB: memory-mapped
    data = bytearray(tree_to_npz(tree))
    at = data.find(b"\x93NUMPY", data.find(b"plus/X.npy"))
    data[at + 500_000] ^= 0xFF
    (tmp_path / "x.npz").write_bytes(data)
    _one_line(_validate(tmp_path / "x.npz"), "plus.X", "CRC-32")


def test_a_run_that_checks_nothing_is_an_error(tmp_path, monkeypatch):
    (tmp_path / ".git").mkdir()
    ids = [c.id for c in jumpcheck.bodies.get("string").checks] + ["galilean", "rotation"]
    (tmp_path / "jumpcheck.toml").write_text(f"skip = {json.dumps(ids)}\n")
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["validate", str(SAMPLE)])
    assert result.exit_code == 2 and "nothing was checked" in result.stderr


def test_text_output_escapes_control_characters_from_files(tmp_path):
    tree = json.loads(SAMPLE.read_text())
    tree["name"] = "evil\n1 file: 1 pass\x1b[32m"
    (tmp_path / "x.json").write_text(json.dumps(tree))
    text = _validate(tmp_path / "x.json").stdout
    assert "\x1b" not in text and "evil\\n1 file: 1 pass\\x1b[32m" in text
    assert text.count("1 file: 1 pass") == 2  # the forged one is inside the case's line, escaped
    github = _validate(tmp_path / "x.json", "--format", "github", "--expect", "E=0").stdout
    assert all(line.startswith(("::", "jumpcheck:")) for line in github.splitlines())
    assert "\x1b" not in github


def test_csv_text_cells_are_not_formulas(tmp_path):
    tree = json.loads(SAMPLE.read_text())
    tree["name"] = '=HYPERLINK("http://x")'
    (tmp_path / "x.json").write_text(json.dumps(tree))
    rows = _validate(tmp_path / "x.json", "--format", "csv").stdout.splitlines()
    assert rows[1].split(",")[1].startswith("'=HYPERLINK") or "'=HYPERLINK" in rows[1]


def test_no_message_advises_unpickling(tmp_path):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        member = io.BytesIO()
        np.lib.format.write_array(member, np.array([{"evil": 1}], dtype=object), allow_pickle=True)
        archive.writestr("plus/X.npy", member.getvalue())
    (tmp_path / "x.npz").write_bytes(buffer.getvalue())
    line = _one_line(_validate(tmp_path / "x.npz"), "object (pickled) arrays are not accepted")
    assert "allow_pickle" not in line


def test_an_unexpected_exception_is_an_internal_error_with_exit_2(tmp_path, monkeypatch):
    """The one boundary: a bug becomes a one-line error naming the file, and the batch goes on."""
    from jumpcheck.bodies import sheet

    def broken(cls, state, *, checks=True):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(sheet.Sheet, "evaluate", classmethod(broken))
    sheet_sample = ROOT / "samples" / "sheet-fold-steady.json"
    result = _validate(sheet_sample, SAMPLE)
    assert result.exit_code == 2 and "1 pass" in result.stdout
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"{sheet_sample}: internal error (ZeroDivisionError: a bug); please report")
    with pytest.raises(JumpcheckError, match="internal error"):
        jumpcheck.check(sheet_sample)


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ('{"a": 1, "b": {"c": 2, "c": 3}}', "c"),
        ('{"a": [{"c": 2}, {"c": 2, "c": 3}]}', "c"),
        ('{"a" : 1, "a": 2}', "a"),  # spaces before the colon
        ('{"a": [[{"c": 1, "c": 2}]]}', "c"),  # an object in a list of lists
        ('{"x": "q\\":", "a" : 1, "a": 2}', "a"),  # a string that holds '":'
        ('{"x": "{", "a": 1, "a": 2}', "a"),  # a string that holds '{'
    ],
)
def test_duplicate_keys_anywhere_are_found(text, key):
    """The parsed tree's quick count of keys and objects never passes a repeated key: what it
    cannot tell is left to the scan of the text."""
    from jumpcheck.containers.json import loads

    with pytest.raises(JumpcheckError, match=f"the key '{key}' appears twice in one object"):
        loads(text.encode(), "x.json")
