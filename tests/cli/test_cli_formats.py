"""Every --format, checked by parsing its output (json, csv, xml.etree, workflow commands)."""

from __future__ import annotations

import csv
import io
import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from jumpcheck import render
from jumpcheck.cli import main
from jumpcheck.exact import SAMPLES
from jumpcheck.render.csv import FIXED_COLUMNS
from jumpcheck.render.github import command
from jumpcheck.report import (
    CaseReport,
    CheckVerdict,
    InputError,
    InvarianceVerdict,
    Report,
    SupplyStats,
)
from tests.helpers import SAMPLES as SAMPLE_DIR
from tests.helpers import string_tree


def invoke(*args, **kw):
    return CliRunner().invoke(main, [str(a) for a in args], **kw)


@pytest.fixture
def batch(tmp_path):
    """Every shipped sample, a bad file, and a file whose kink moves at the wrong speed."""
    bad = tmp_path / "broken.json"
    bad.write_text('{"jumpcheck": 1, "kind": "jump", "body": "string", "params": 3}')
    return [SAMPLE_DIR, bad]


def _json_report(paths, *extra):
    result = invoke("validate", *paths, "--format", "json", "--per-sample", *extra)
    return json.loads(result.stdout), result.exit_code


def test_registry_is_what_format_offers():
    result = invoke("validate", "--help")
    choices = re.search(r"--format \[([^\]]+)\]", result.output).group(1).split("|")
    assert choices == list(render.RENDERERS)
    assert choices == ["text", "json", "jsonl", "csv", "junit", "github", "html"]


@pytest.mark.slow
def test_jsonl_lines_are_the_json_reports_cases_then_errors(batch):
    report, code = _json_report(batch)
    result = invoke("validate", *batch, "--format", "jsonl", "--per-sample")
    assert result.exit_code == code == 2
    lines = result.stdout.splitlines()
    assert len(lines) == len(report["cases"]) + len(report["errors"]) == len(SAMPLES) + 1
    parsed = [json.loads(line) for line in lines]
    assert parsed[: len(report["cases"])] == report["cases"]
    assert parsed[len(report["cases"]) :] == report["errors"]
    assert parsed[-1]["source"].endswith("broken.json") and "params" in parsed[-1]["message"]


def test_jsonl_without_per_sample_has_no_values():
    path = SAMPLE_DIR / "string-cayley.json"
    result = invoke("validate", path, "--format", "jsonl")
    (case,) = [json.loads(line) for line in result.stdout.splitlines()]
    assert "values" not in case["supplies"]["E"]
    assert case == json.loads(invoke("validate", path, "--format", "json").stdout)["cases"][0]
    assert case["supplies"]["E"]["mean"] == pytest.approx(case["supplies"]["D"]["mean"])  # Cayley: E = D


def _csv(paths, *extra, **kw):
    result = invoke("validate", *paths, "--format", "csv", *extra, **kw)
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    header = result.stdout.splitlines()[0].split(",")
    return header, rows, result


def _cell(value):
    return None if value == "" else float(value)


@pytest.mark.slow
def test_csv_rows_match_the_json_per_sample_values(batch):
    report, _ = _json_report(batch)
    header, rows, result = _csv(batch)
    assert result.exit_code == 2
    assert len(rows) == sum(c["n_samples"] for c in report["cases"])
    prefixes = {
        "sheet-tip" if s.name.startswith("sheet-tip-") else s.name.split("-")[0] for s in SAMPLES.values()
    }
    assert {r["body"] for r in rows} == {"string", "sheet", "elastica", "sheet-tip"} & prefixes
    assert header[: len(FIXED_COLUMNS)] == list(FIXED_COLUMNS)
    assert header[7:10] == ["P_x", "P_y", "P_z"] and "F_ext_z" in header and "check:energy" in header
    assert {r["agent"] for r in rows} >= {"mean", "minus"}
    by_case = {}
    for row in rows:
        by_case.setdefault(row["source"], []).append(row)
    for case in report["cases"]:
        case_rows = by_case[case["source"]]
        assert [int(r["sample"]) for r in case_rows] == list(range(case["n_samples"]))
        assert {r["case"] for r in case_rows} == {case["name"]}
        assert {r["body"] for r in case_rows} == {case["body"]}
        assert {r["agent"] for r in case_rows} == {case["supplies"]["A"]["agent"]}
        for name, supply in case["supplies"].items():
            values = supply["values"]
            for i, row in enumerate(case_rows):
                if isinstance(values[i], list):
                    got = [_cell(row[f"{name}_{a}"]) for a in "xyz"]
                else:
                    got = _cell(row[name])
                assert got == values[i], (case["source"], name, i)
        for check in case["checks"]:
            column = [_cell(r[f"check:{check['id']}"]) for r in case_rows]
            if check["status"] == "n/a":
                assert column == [None] * case["n_samples"]
            else:
                assert column == check["values"]
                assert max(column) == check["max_scaled_residual"]


def test_csv_coordinate_and_undefined_cells():
    _, rows, _ = _csv([SAMPLE_DIR / "string-bad-compatibility.json"])
    ts = [float(r["t"]) for r in rows]
    assert ts == sorted(ts) and ts[0] == 0.0 and ts[-1] == 1.0
    assert {r["l"] for r in rows} == {""}
    tree = string_tree(**{"jump.s0_dot": [0.0, -2.0]})  # no t; G undefined at zero speed
    _, rows, result = _csv(["-"], input=json.dumps(tree))
    assert result.exit_code in (0, 1)
    assert [r["t"] for r in rows] == ["", ""]
    assert rows[0]["G"] == "" and rows[1]["G"] != ""
    assert rows[0]["E"] != ""


def _case(source, *, supplies, checks, coordinate=None, n=2):
    return CaseReport(
        source=source,
        name=source,
        body="string",
        n_samples=n,
        checks=checks,
        supplies=supplies,
        invariance={"galilean": InvarianceVerdict("galilean", True, {"P": 0.0})},
        coordinate=coordinate,
    )


def _supply(name, values, defined=None):
    values = np.asarray(values, dtype=float)
    return SupplyStats(
        name, values.mean(axis=0), values.min(axis=0), values.max(axis=0), len(values), values, defined
    )


def test_csv_columns_are_the_union_in_a_fixed_order():
    a = _case(
        "a",
        coordinate=("t", np.array([0.0, 0.5])),
        supplies={"E": _supply("E", [1.0, 2.0]), "P": _supply("P", [[1, 2, 3], [4, 5, 6]])},
        checks=[
            CheckVerdict("mass", "", "pass", 1e-9, 1e-12, 0.0, 0.0, 0, values=np.array([0.0, 0.25])),
            CheckVerdict("position", "", "n/a", 1e-9, 1e-12, reason="reservoir"),
        ],
    )
    b = _case(
        "b",
        coordinate=("l", np.array([1.0])),
        n=2,
        supplies={
            "R": _supply("R", [[0, 0, 1], [0, 0, 2]]),
            "Z": _supply("Z", [7.0, 8.0]),
            "E": _supply("E", [3.0, 4.0]),
        },
        checks=[
            CheckVerdict("zeta", "", "fail", 1e-9, 1e-12, 1.0, 0.5, 1, values=np.array([0.1, 0.5])),
            CheckVerdict("position", "", "pass", 1e-9, 1e-12, 0.0, 0.0, 0, values=np.zeros(2)),
        ],
    )
    text = render.get("csv").render(Report([b, a]))
    header, *rows = list(csv.reader(io.StringIO(text)))
    assert header == [
        *FIXED_COLUMNS,
        "P_x",
        "P_y",
        "P_z",
        "E",
        "R_x",
        "R_y",
        "R_z",
        "Z",
        "check:position",
        "check:mass",
        "check:zeta",
    ]
    assert render.get("csv").render(Report([a, b])).splitlines()[0] == ",".join(header)
    cells = [dict(zip(header, r, strict=True)) for r in rows]
    assert [(c["source"], c["sample"]) for c in cells] == [("b", "0"), ("b", "1"), ("a", "0"), ("a", "1")]
    assert [c["l"] for c in cells] == ["1.0", "1.0", "", ""]  # a broadcast coordinate
    assert [c["t"] for c in cells] == ["", "", "0.0", "0.5"]
    assert [c["P_y"] for c in cells] == ["", "", "2.0", "5.0"]
    assert [c["R_z"] for c in cells] == ["1.0", "2.0", "", ""]
    assert [c["check:position"] for c in cells] == ["0.0", "0.0", "", ""]  # n/a in a
    assert [c["check:zeta"] for c in cells] == ["0.1", "0.5", "", ""]


def test_csv_numbers_round_trip_exactly():
    a = _case("a", supplies={"E": _supply("E", [1 / 3, -2.5e-300])}, checks=[])
    rows = list(csv.DictReader(io.StringIO(render.get("csv").render(Report([a])))))
    assert [float(r["E"]) for r in rows] == [1 / 3, -2.5e-300]


def _junit(paths, *extra):
    result = invoke("validate", *paths, "--format", "junit", *extra)
    return ET.fromstring(result.stdout.encode()), result


def _int(element, name):
    value = element.get(name)
    assert value is not None and re.fullmatch(r"\d+", value), (element.tag, name, value)
    return int(value)


@pytest.mark.slow
def test_junit_structure_and_counts(batch):
    report, _ = _json_report(batch)
    root, result = _junit(batch)
    assert result.exit_code == 2
    assert result.stdout.startswith('<?xml version="1.0" encoding="UTF-8"?>')
    assert root.tag == "testsuites"
    suites = root.findall("testsuite")
    assert len(suites) == len(report["cases"]) + len(report["errors"])
    totals = dict.fromkeys(("tests", "failures", "errors", "skipped"), 0)
    for suite in suites:
        testcases = suite.findall("testcase")
        assert list(suite) == [*suite.findall("properties"), *testcases]
        counts = {
            "tests": len(testcases),
            "failures": sum(t.find("failure") is not None for t in testcases),
            "errors": sum(t.find("error") is not None for t in testcases),
            "skipped": sum(t.find("skipped") is not None for t in testcases),
        }
        for key, value in counts.items():
            assert _int(suite, key) == value
            totals[key] += value
        for t in testcases:
            assert t.get("classname") == suite.get("name") and t.get("name")
            assert len(list(t)) <= 1
    for key, value in totals.items():
        assert _int(root, key) == value
    failing = sum(c["status"] == "fail" for case in report["cases"] for c in case["checks"])
    failing += sum(not v["passed"] for case in report["cases"] for v in case["invariance"].values())
    assert totals["errors"] == 1 and totals["failures"] == failing >= 2
    assert totals["skipped"] == sum(  # n/a, and inconclusive (JUnit has no third outcome)
        c["status"] in ("n/a", "inconclusive") for case in report["cases"] for c in case["checks"]
    )
    for case, suite in zip(report["cases"], suites, strict=False):
        assert suite.get("name") == f"{case['source']}::{case['name']}"
        names = [t.get("name") for t in suite.findall("testcase")]
        assert names == [c["id"] for c in case["checks"]] + list(case["invariance"])
        assert list(case["invariance"])[:2] == ["galilean", "rotation"]


def test_junit_failure_carries_the_numbers():
    path = SAMPLE_DIR / "string-bad-compatibility.json"
    report, _ = _json_report([path])
    checks = {c["id"]: c for c in report["cases"][0]["checks"]}
    root, result = _junit([path])
    assert result.exit_code == 1
    (suite,) = root.findall("testsuite")
    testcases = {t.get("name"): t for t in suite.findall("testcase")}
    failure = testcases["velocity_compatibility"].find("failure")
    c = checks["velocity_compatibility"]
    message = failure.get("message")
    assert f"max residual {c['max_residual']:.3g}" in message
    assert f"max scaled residual {c['max_scaled_residual']:.3g}" in message
    assert f"worst sample {c['worst_sample']}" in message and "rtol 1e-09, atol 1e-12" in message
    assert f"max residual: {c['max_residual']!r}" in failure.text
    assert testcases["mass"].find("skipped").get("message") == checks["mass"]["reason"]
    assert testcases["energy"].find("failure") is None and list(testcases["energy"]) == []


def test_junit_error_suite_and_unsafe_characters(tmp_path):
    tree = string_tree(name='kink\x01 <&> "quoted"')
    weird = tmp_path / "weird.json"
    weird.write_text(json.dumps(tree))
    root, result = _junit([weird, tmp_path / "missing.json"])
    assert result.exit_code == 2
    first, second = root.findall("testsuite")
    assert first.get("name") == f'{weird}::kink\ufffd <&> "quoted"'
    assert second.get("name") == str(tmp_path / "missing.json")
    (testcase,) = second.findall("testcase")
    error = testcase.find("error")
    assert error.get("message") == "no such file" and _int(second, "errors") == 1


def _annotations(text):
    pattern = re.compile(r"^::(error|warning) (?:file=([^,]*),)?title=([^:]*)::(.*)$")
    found, plain = [], []
    for line in text.splitlines():
        match = pattern.match(line)
        (found if match else plain).append(match.groups() if match else line)
    return found, plain


@pytest.mark.slow
def test_github_annotations(batch):
    report, _ = _json_report(batch)
    result = invoke("validate", *batch, "--format", "github")
    assert result.exit_code == 2
    found, plain = _annotations(result.stdout)
    expected = []
    for case in report["cases"]:
        levels = {"fail": "error", "inconclusive": "warning"}
        expected += [
            (levels[c["status"]], case["source"], f"jumpcheck {c['id']}")
            for c in case["checks"]
            if c["status"] in levels
        ]
        expected += [
            ("error", case["source"], f"jumpcheck {kind}")
            for kind, v in case["invariance"].items()
            if not v["passed"]
        ]
    expected.append(("error", str(batch[1]), "jumpcheck input"))
    assert [(level, f, title) for level, f, title, _ in found] == expected
    bad = str(SAMPLE_DIR / "string-bad-compatibility.json")
    (first,) = [m for _, f, title, m in found if f == bad and title.endswith("velocity_compatibility")]
    assert "max scaled residual 0.0452" in first and "worst sample 12" in first
    assert first.startswith("lariat with a wrong kink speed (fails): velocity_compatibility")
    statuses = [c["status"] for c in report["cases"]]
    counts = ", ".join(f"{statuses.count(st)} {st}" for st in dict.fromkeys(statuses))
    assert plain == [f"jumpcheck: {len(SAMPLES) + 1} files: {counts}, 1 unreadable"]
    assert "fail" in counts and "pass" in counts
    inconclusive = any(c["status"] == "inconclusive" for case in report["cases"] for c in case["checks"])
    assert ("warning" in {level for level, *_ in found}) == inconclusive


def test_github_escapes_and_no_file_for_stdin():
    line = command("error", "out/a,b:c.json", "jumpcheck x", "50% off\nnext line")
    assert line == "::error file=out/a%2Cb%3Ac.json,title=jumpcheck x::50%25 off%0Anext line"
    assert command("warning", "-", "jumpcheck x", "m") == "::warning title=jumpcheck x::m"


def test_github_warns_for_inconclusive():
    check = CheckVerdict(
        "momentum", "momentumjump", "inconclusive", 1e-9, 1e-12, 1e-6, 1e-7, 3, max_uncertainty=1e-5
    )
    case = _case("run.json", supplies={}, checks=[check])
    found, plain = _annotations(render.get("github").render(Report([case])))
    assert found == [
        (
            "warning",
            "run.json",
            "jumpcheck momentum",
            "run.json: momentum [momentumjump] inconclusive: max residual 1e-06, max scaled "
            "residual 1e-07, worst sample 3; tolerance rtol 1e-09, atol 1e-12; uncertainty 1e-05",
        )
    ]
    assert plain == ["jumpcheck: 1 file: 1 inconclusive"]
    root = ET.fromstring(render.get("junit").render(Report([case])))
    skipped = root.find("testsuite/testcase/skipped")
    assert skipped.get("message").startswith("inconclusive: momentum")


def test_quiet_text_shows_only_problems(batch):
    batch = [*SAMPLE_DIR.glob("string-*"), batch[1]]
    loud = invoke("validate", *batch)
    quiet = invoke("validate", *batch, "--quiet")
    assert quiet.exit_code == loud.exit_code == 2
    assert "string-cayley.json" in loud.stdout and "string-cayley.json" not in quiet.stdout
    assert "string-bad-compatibility.json" in quiet.stdout
    assert "velocity_compatibility" in quiet.stdout and "inextensibility" not in quiet.stdout
    assert "supply" not in quiet.stdout and "supply" in loud.stdout
    strings = [x for x in SAMPLES.values() if x.name.startswith("string-")]
    fails = sum(x.expect == 1 for x in strings)
    total, _, parts = quiet.stdout.rstrip().splitlines()[-1].partition(": ")
    assert total == f"{len(strings) + 1} files"
    assert set(parts.split(", ")) == {f"{fails} fail", f"{len(strings) - fails} pass", "1 unreadable"}
    assert quiet.stderr == loud.stderr and "broken.json" in quiet.stderr


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["json", "jsonl", "csv", "junit", "github"])
def test_quiet_leaves_machine_formats_alone(batch, fmt):
    assert (
        invoke("validate", *batch, "--format", fmt, "--quiet").stdout
        == invoke("validate", *batch, "--format", fmt).stdout
    )


def test_every_format_renders_an_empty_report():
    for name in render.RENDERERS:
        text = render.get(name).render(Report([], [InputError("x.json", "no such file")]))
        assert "x.json" in text or name == "csv", name
    assert render.get("csv").render(Report()).strip() == ",".join(FIXED_COLUMNS)


def test_a_string_batch_does_not_import_the_other_bodies(tmp_path):
    """CSV's column order and configuration both respect the bodies' lazy registry."""
    import subprocess
    import sys

    from tests.helpers import ROOT

    (tmp_path / ".git").mkdir()
    (tmp_path / "jumpcheck.toml").write_text("rtol = 1e-8\n")
    code = (
        "import io, sys\n"
        "from jumpcheck.commands import ValidateRequest, execute_validate\n"
        f"request = ValidateRequest(paths=({str(SAMPLE_DIR / 'string-cayley.json')!r},), format='csv')\n"
        "assert execute_validate(request, io.StringIO(), sys.stderr) == 0\n"
        "print(sorted(m for m in sys.modules if m.startswith('jumpcheck.bodies.')))\n"
    )
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env, check=True
    )
    assert out.stdout.strip() == "['jumpcheck.bodies._base', 'jumpcheck.bodies.string']"
