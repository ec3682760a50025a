"""Batches: directory and glob expansion, -j workers, worst exit code, progress, colour."""

from __future__ import annotations

import io
import json
import multiprocessing
import os
import re
import shutil
import sys

import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck import batch, commands
from jumpcheck.batch import expand, worker_count
from jumpcheck.cli import main
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import SAMPLES
from jumpcheck.render import progress
from jumpcheck.report import CaseReport, CheckVerdict, InvarianceVerdict, Report
from tests.helpers import SAMPLES as SAMPLE_DIR
from tests.helpers import string_tree


def invoke(*args, **kw):
    return CliRunner().invoke(main, [str(a) for a in args], **kw)


@pytest.fixture
def tree(tmp_path):
    """runs/ with nested documents, a non-document, a bad file and a failing case."""
    runs = tmp_path / "runs"
    (runs / "b" / "deep").mkdir(parents=True)
    (runs / "a").mkdir()
    shutil.copy(SAMPLE_DIR / "string-lariat.json", runs / "b" / "deep" / "z.json")
    shutil.copy(SAMPLE_DIR / "string-fold.npz", runs / "b" / "fold.NPZ")
    shutil.copy(SAMPLE_DIR / "string-bad-compatibility.json", runs / "a" / "bad-speed.json")
    shutil.copy(SAMPLE_DIR / "string-cayley.json", runs / "top.json")
    (runs / "a" / "broken.json").write_text("{")
    (runs / "notes.txt").write_text("not a document")
    (runs / ".cache").mkdir()
    (runs / ".cache" / "old.json").write_text("{")  # hidden: passed over, as glob does
    (runs / ".partial.json").write_text("{")
    return runs


def test_directory_is_every_document_below_it_sorted(tree):
    expansion = expand([tree])
    assert expansion.errors == []
    assert [p.removeprefix(f"{tree}/") for p in expansion.paths] == [
        "a/bad-speed.json",
        "a/broken.json",
        "b/deep/z.json",
        "b/fold.NPZ",
        "top.json",
    ]


def test_globs_recursive_arguments_in_order_duplicates_once(tree):
    expansion = expand([f"{tree}/top.json", f"{tree}/**/*.json", f"{tree}/b", f"{tree}/nothing/*.npz"])
    assert [p.removeprefix(f"{tree}/") if isinstance(p, str) else p.message for p in expansion.items] == [
        "top.json",
        "a/bad-speed.json",
        "a/broken.json",
        "b/deep/z.json",
        "b/fold.NPZ",
        "no files match this pattern",
    ]
    assert expansion.errors[0].source == f"{tree}/nothing/*.npz"
    assert expand([f"{tree}/top.json", f"{tree}/a/../top.json"]).paths == [f"{tree}/top.json"]
    assert expand([f"{tree}/top.json", f"{tree}/./top.json", "-", "-"]).paths == [f"{tree}/top.json", "-"]


def test_a_file_named_through_links_is_checked_once(tree, tmp_path):
    """The same file through a linked file or a linked folder is one file; two files of one
    name in two folders are two."""
    (tmp_path / "linked.json").symlink_to(tree / "top.json")
    (tmp_path / "folder").symlink_to(tree / "b")
    (tmp_path / "deep").symlink_to(tree / "b" / "deep", target_is_directory=True)
    (tmp_path / "copy").mkdir()
    (tmp_path / "copy" / "z.json").write_text((tree / "b" / "deep" / "z.json").read_text())
    paths = expand(
        [
            tree / "top.json",
            tmp_path / "linked.json",
            tree / "b",
            tmp_path / "folder",
            tmp_path / "deep" / "z.json",
            tmp_path / "copy",
        ]
    ).paths
    assert paths == [
        f"{tree}/top.json",
        f"{tree}/b/deep/z.json",
        f"{tree}/b/fold.NPZ",
        f"{tmp_path}/copy/z.json",
    ]
    assert expand(["-", "-"]).paths == ["-"]
    assert expand([f"{tree}/*.txt"]).errors[0].message == "no files match this pattern"


def test_a_pattern_matching_nothing_is_an_error_but_the_rest_are_checked(tree):
    result = invoke("validate", f"{tree}/top.json", f"{tree}/*.nope", "--format", "json")
    assert result.exit_code == 2
    report = json.loads(result.stdout)
    assert [c["passed"] for c in report["cases"]] == [True]
    assert report["errors"] == [{"source": f"{tree}/*.nope", "message": "no files match this pattern"}]
    assert result.stderr == f"{tree}/*.nope: no files match this pattern\n"


@pytest.mark.slow
@pytest.mark.parametrize("jobs", ["2", "0"])
def test_parallel_report_is_the_serial_report(tree, jobs):
    args = [tree, SAMPLE_DIR, "--format", "json", "--per-sample"]
    serial = invoke("validate", *args)
    parallel = invoke("validate", *args, "-j", jobs)
    assert serial.exit_code == parallel.exit_code == 2
    assert serial.stdout == parallel.stdout
    assert (
        serial.stderr == parallel.stderr == f"{tree}/a/broken.json: not valid JSON: "
        "Expecting property name enclosed in double quotes at line 1 column 2\n"
    )
    report = json.loads(parallel.stdout)
    assert len(report["cases"]) == 4 + len(SAMPLES) and len(report["errors"]) == 1
    assert [c["passed"] for c in report["cases"][:4]] == [False, True, True, True]


def test_parallel_reads_stdin_in_the_parent(tree):
    text = (SAMPLE_DIR / "string-cayley.json").read_text()
    result = invoke("validate", f"{tree}/b", "-", "-j", "2", "--format", "json", input=text)
    sources = [c["source"] for c in json.loads(result.stdout)["cases"]]
    assert sources == [f"{tree}/b/deep/z.json", f"{tree}/b/fold.NPZ", "-"]
    assert result.exit_code == 0


def test_check_many_library(tree):
    serial = jumpcheck.check_many([tree], per_sample=True)
    parallel = jumpcheck.check_many(tree, jobs=2, per_sample=True)  # a single path is fine too
    assert serial.to_dict(True) == parallel.to_dict(True)
    assert serial.exit_code == 2 and [e.source for e in serial.errors] == [f"{tree}/a/broken.json"]
    seen = []
    jumpcheck.check_many([tree], jobs=2, progress=lambda done, total: seen.append((done, total)))
    assert sorted(seen) == [(i, 5) for i in range(1, 6)]
    with pytest.raises(JumpcheckError, match="unknown check id"):
        jumpcheck.check_many([tree], skip=["nonsense"])


def test_pool_tasks_are_consecutive_files_and_stdin_is_one_of_its_own():
    paths = [f"f{i}.json" for i in range(40)]
    tasks = batch._tasks(paths, workers=2)
    assert [p for task in tasks for p in task] == paths  # every file once, in order
    assert [len(task) for task in tasks] == [3] * 13 + [1]  # ⌈40 / 16⌉ files a task
    assert max(len(t) for t in batch._tasks(paths * 1000, workers=2)) == batch.CHUNK_FILES
    mixed = batch._tasks(["a", "b", "-", "c", "d", "e"], workers=1)
    assert mixed == [["a"], ["b"], ["-"], ["c"], ["d"], ["e"]]
    tasks = batch._tasks([*paths[:20], "-", *paths[20:]], workers=2)
    stdin = tasks.index(["-"])  # no task reaches across standard input
    assert tasks[stdin - 1][-1] == paths[19] and tasks[stdin + 1][0] == paths[20]


def _small_folder(tmp_path, count):
    folder = tmp_path / "many"
    folder.mkdir()
    for i in range(count):
        tree = string_tree(name=f"case {i}", **{"params.mu": 1.0 + 0.25 * i})
        (folder / f"case{i:03d}.json").write_text(json.dumps(tree))
    return folder


def test_parallel_tasks_of_several_files_give_the_serial_report(tmp_path):
    folder = _small_folder(tmp_path, 37)  # ⌈37 / 16⌉ = 3 files a task, the last one short
    (folder / "case010.json").write_text("{")
    serial = invoke("validate", folder, "--format", "jsonl")
    parallel = invoke("validate", folder, "--format", "jsonl", "-j", "2")
    assert serial.exit_code == parallel.exit_code == 2
    assert serial.stdout == parallel.stdout and serial.stderr == parallel.stderr
    names = [json.loads(line)["name"] for line in parallel.stdout.splitlines() if '"name"' in line]
    assert names == [f"case {i}" for i in range(37) if i != 10]
    seen = []
    jumpcheck.check_many([folder], jobs=2, progress=lambda done, total: seen.append((done, total)))
    assert sorted(seen) == [(i, 37) for i in range(1, 38)]


#: the file whose check kills its worker process (test_a_worker_that_dies_costs_only_its_file)
_FATAL: list[str] = []
_REAL_CHECK_FILE = batch.check_file


def _dies_on_fatal(path, options, loader=None):
    """check_file, but the process exits on the fatal file (a crash in a library, the OOM
    killer); at module level, so that the pool can send it to a worker of its own."""
    if path in _FATAL:
        os._exit(9)
    return _REAL_CHECK_FILE(path, options, loader)


_REAL_READ = batch._read


def _dies_reading_fatal(path, loader):
    """batch._read, but the process exits on the fatal file (the tasks of a pool read their
    files, then check them together)."""
    if path in _FATAL:
        os._exit(9)
    return _REAL_READ(path, loader)


def test_a_worker_that_dies_costs_only_its_file(tmp_path, monkeypatch):
    if multiprocessing.get_start_method() != "fork":
        pytest.skip("the patched check_file reaches the workers by fork only")
    folder = _small_folder(tmp_path, 20)  # 2 files a task: case004 and case005 are one
    fatal = str(folder / "case005.json")
    monkeypatch.setattr(batch, "check_file", _dies_on_fatal)
    monkeypatch.setattr(batch, "_read", _dies_reading_fatal)
    monkeypatch.setattr(sys.modules[__name__], "_FATAL", [fatal])
    report = jumpcheck.check_many([folder], jobs=2)
    assert [c.name for c in report.cases] == [f"case {i}" for i in range(20) if i != 5]
    assert [e.source for e in report.errors] == [fatal]
    assert "the process checking it died" in report.errors[0].message


def _case(status):
    check = CheckVerdict("momentum", "momentumjump", status, 1e-9, 1e-12, 0.0, 0.0, 0)
    galilean = InvarianceVerdict("galilean", True, {"P": 0.0})
    return CaseReport("x.json", "x", "string", 1, [check], {}, {"galilean": galilean})


@pytest.mark.parametrize(
    ("statuses", "errors", "code"),
    [
        (["pass"], 0, 0),
        (["pass", "inconclusive"], 0, 3),
        (["inconclusive", "fail"], 0, 1),
        (["pass", "fail", "inconclusive"], 1, 2),
        ([], 1, 2),
        (["n/a", "pass"], 0, 0),
    ],
)
def test_exit_code_is_the_worst(statuses, errors, code):
    from jumpcheck.report import InputError

    report = Report([_case(s) for s in statuses], [InputError("bad.json", "no such file")] * errors)
    assert report.exit_code == code


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_exit_code_of_real_batches(tree, jobs):
    """2 > 1 > 3 > 0, with a field document whose noise makes its checks inconclusive."""
    noisy = SAMPLE_DIR / "fields-string-fold-noisy.npz"
    assert SAMPLES["fields-string-fold-noisy"].expect == 3
    assert invoke("validate", f"{tree}/top.json", f"{tree}/b", "-j", jobs).exit_code == 0
    assert invoke("validate", f"{tree}/top.json", noisy, "-j", jobs).exit_code == 3
    assert invoke("validate", noisy, f"{tree}/a/bad-speed.json", "-j", jobs).exit_code == 1
    assert invoke("validate", noisy, f"{tree}/a", "-j", jobs).exit_code == 2


def test_worker_count():
    assert worker_count(3) == 3
    assert worker_count(0) >= 1
    with pytest.raises(JumpcheckError):
        worker_count(-1)
    assert invoke("validate", SAMPLE_DIR, "-j", "-1").exit_code == 2


def test_progress_bar_only_on_a_terminal_for_long_batches(tmp_path, monkeypatch):
    for i in range(progress.MIN_FILES):
        shutil.copy(SAMPLE_DIR / "string-lariat.json", tmp_path / f"case{i:02}.json")
    plain = invoke("validate", tmp_path, "--format", "json")
    assert plain.exit_code == 0 and plain.stderr == ""  # not a terminal: no bar
    monkeypatch.setattr(commands, "_isatty", lambda stream: True)
    shown = invoke("validate", tmp_path, "--format", "json")
    assert "checking" in shown.stderr and f"{progress.MIN_FILES}/{progress.MIN_FILES}" in shown.stderr
    assert shown.stdout == plain.stdout
    assert invoke("validate", tmp_path, "--format", "json", "--quiet").stderr == ""
    short = invoke("validate", *sorted(tmp_path.iterdir())[:3], "--format", "json")
    assert short.stderr == ""


def test_progress_bar_follows_the_colour_setting(tmp_path, monkeypatch):
    """``--color never`` and ``NO_COLOR`` draw the bar without a single SGR (style) code; ``always``
    colours it. Only the cursor codes that redraw the bar remain."""
    for i in range(progress.MIN_FILES):
        shutil.copy(SAMPLE_DIR / "string-lariat.json", tmp_path / f"case{i:02}.json")
    monkeypatch.setattr(commands, "_isatty", lambda stream: True)
    monkeypatch.delenv("NO_COLOR", raising=False)
    sgr = re.compile(r"\x1b\[[0-9;]*m")
    coloured = invoke("validate", tmp_path, "--format", "json", "--color", "always", env={"TERM": "xterm"})
    assert "checking" in coloured.stderr and sgr.search(coloured.stderr)
    for args, env in (
        (["--color", "never"], {"TERM": "xterm"}),
        ([], {"NO_COLOR": "1", "TERM": "xterm"}),
    ):
        plain = invoke("validate", tmp_path, "--format", "json", *args, env=env)
        assert "checking" in plain.stderr and f"{progress.MIN_FILES}/{progress.MIN_FILES}" in plain.stderr
        assert not sgr.search(plain.stderr), plain.stderr


@pytest.mark.parametrize(
    ("mode", "tty", "to_file", "env", "expected"),
    [
        ("auto", True, False, {}, True),
        ("auto", True, False, {"NO_COLOR": "1"}, False),
        ("auto", True, False, {"NO_COLOR": ""}, True),  # the NO_COLOR convention: set and not empty
        ("auto", False, False, {}, False),
        ("auto", True, True, {}, False),
        ("always", False, True, {"NO_COLOR": "1"}, True),
        ("never", True, False, {}, False),
    ],
)
def test_use_color(mode, tty, to_file, env, expected):
    class Stream:
        def isatty(self):
            return tty

    assert commands.use_color(mode, Stream(), to_file=to_file, env=env) is expected


def test_color_option(monkeypatch):
    path = SAMPLE_DIR / "string-cayley.json"
    assert "\x1b[" in invoke("validate", path, "--color", "always").stdout
    assert "\x1b[" not in invoke("validate", path, "--color", "never").stdout
    assert "\x1b[" not in invoke("validate", path).stdout  # auto, not a terminal
    monkeypatch.setattr(commands, "_isatty", lambda stream: True)
    assert "\x1b[" in invoke("validate", path).stdout
    assert "\x1b[" not in invoke("validate", path, env={"NO_COLOR": "1"}).stdout
    assert invoke("validate", path, "--no-color").exit_code == 2  # replaced by --color never
    assert invoke("validate", path, "--color", "sometimes").exit_code == 2


def test_a_dying_worker_of_rendered_parts_costs_only_its_file(tmp_path, monkeypatch):
    """Workers that send back rendered parts (``-j 2 --format jsonl``): the file that kills its
    worker is an internal error, the others' lines are the serial run's."""
    if multiprocessing.get_start_method() != "fork":
        pytest.skip("the patched check_file reaches the workers by fork only")
    from jumpcheck.documents import Loader
    from jumpcheck.engine import Options
    from jumpcheck.render import RenderOptions, get

    folder = _small_folder(tmp_path, 20)
    fatal = str(folder / "case005.json")
    serial = get("jsonl").render(batch.check_batch([folder], Options()))
    monkeypatch.setattr(batch, "check_file", _dies_on_fatal)
    monkeypatch.setattr(batch, "_read", _dies_reading_fatal)
    monkeypatch.setattr(sys.modules[__name__], "_FATAL", [fatal])
    parts = get("jsonl").parts(RenderOptions())
    assert parts is not None
    rendered = batch.render_batch(expand([folder]), Options(), Loader(), parts, jobs=2)
    assert [e.source for e in rendered.errors] == [fatal]
    assert "the process checking it died" in rendered.errors[0].message
    assert rendered.exit_code == 2
    written = io.StringIO()
    get("jsonl").write(rendered, written, RenderOptions())
    lines = written.getvalue().splitlines(keepends=True)
    assert lines[:-1] == [line for line in serial.splitlines(keepends=True) if '"case 5"' not in line]
    assert json.loads(lines[-1])["source"] == fatal
