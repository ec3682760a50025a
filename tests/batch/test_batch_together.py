"""Small documents checked together (one stacked evaluation, split per document) report exactly
what each reports checked alone: byte for byte, on a mixed folder generated here (seeded)."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from jumpcheck import engine
from jumpcheck.batch import check_file, check_files, expand
from jumpcheck.documents import Loader
from jumpcheck.engine import Options
from jumpcheck.render import RENDERERS, RenderOptions
from jumpcheck.report import Report
from tests.helpers import SAMPLES

#: samples whose variants join groups of several documents (string and sheet layouts)
VARIED = (
    "string-lariat.json",
    "string-cayley.json",
    "string-bad-free-end.json",
    "string-bad-landing-passive.json",
    "string-table.json",
    "sheet-fold-steady.json",
    "sheet-free-edge.json",
    "sheet-metric-jump.json",
    "elastica-rolling.json",
    "sheet-tip-peel.json",
)


def _varied(tree, n, rng, scale):
    """``tree`` with every per-sample array (``n`` rows) of its sides and jump perturbed."""
    for block in ("plus", "minus", "jump"):
        for key, value in tree.get(block, {}).items():
            if not isinstance(value, list):
                continue
            a = np.asarray(value)
            if a.dtype.kind == "f" and a.ndim >= 1 and a.shape[0] == n and n > 3:
                tree[block][key] = (a * (1.0 + scale * rng.standard_normal(a.shape))).tolist()
    return tree


def _string(rng, n, **extra):
    def side():
        X_s = rng.standard_normal((n, 3))
        X_s /= np.linalg.norm(X_s, axis=1, keepdims=True)
        return {
            "X": rng.standard_normal((n, 3)).tolist(),
            "X_s": X_s.tolist(),
            "X_t": rng.standard_normal((n, 3)).tolist(),
            "sigma": rng.uniform(0.5, 2.0, n).tolist(),
        }

    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": 0.08},
        "jump": {"s0_dot": rng.standard_normal(n).tolist()},
        "plus": side(),
        "minus": side(),
    }
    for path, value in extra.items():
        node = tree
        *parents, leaf = path.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return tree


def _mixed(folder, seed=27):
    """Good and failing documents of several bodies, layouts, sizes, tolerances and declared
    supplies (per file), with unreadable and invalid files among them."""
    rng = np.random.default_rng(seed)
    folder.mkdir()
    for name in VARIED:
        tree = json.loads((SAMPLES / name).read_text())
        n = Loader()(str(SAMPLES / name))[0].n_samples
        for k, scale in enumerate((0.0, 1e-12, 1e-6)):
            (folder / f"{name[:-5]}-{k}.json").write_text(
                json.dumps(_varied(json.loads(json.dumps(tree)), n, rng, scale))
            )
    for i in range(32):
        n = (8, 16)[i % 2]
        extra = {}
        if i % 3 == 0:
            extra["tolerance.rtol"] = 1e-6
        if i % 4 == 1:
            extra["supplies.P"] = rng.standard_normal(3).tolist()
        if i % 4 == 2:
            extra["supplies.E"] = rng.standard_normal(n).tolist()
        if i % 5 == 0:
            extra["jump.passive"] = True
        if i % 7 == 3:
            extra["plus.sigma"] = 1.5  # one value for every sample: broadcast
        if i % 6 == 5:
            extra["jump.t"] = np.linspace(0.0, 1.0, n).tolist()
        if i % 8 == 6:  # the agent's velocity: one for every sample, or one per sample
            extra["jump.agent"] = rng.standard_normal(3 if i < 12 else (n, 3)).tolist()
        tree = _string(rng, n, **extra)
        if i == 11:  # overflows float64: non-finite residuals fail with a reason
            tree["plus"]["X_t"][3] = [1e300, 1e300, 1e300]
        if i == 13:  # the same scale-free residual in two documents: ties of worst samples
            tree["minus"] = tree["plus"]
        (folder / f"random-{i:02d}.json").write_text(json.dumps(tree))
    (folder / "one-sample.json").write_text(json.dumps(_string(rng, 1)))
    (folder / "long.json").write_text(json.dumps(_string(rng, 1030)))
    (folder / "broken.json").write_text('{"jumpcheck": 1, "kind": "jump", "body": ')
    (folder / "bad-field.json").write_text(json.dumps(_string(rng, 16, **{"plus.sigma": "taut"})))
    (folder / "bad-agent.json").write_text(json.dumps(_string(rng, 16, **{"jump.agent": "nobody"})))
    return folder


OPTIONS = {
    "default": Options(),
    "passive": Options(passive=True),
    "expect": Options(expect={"E": np.array([0.25])}),
    "agent": Options(agent="plus"),
    "no rotation": Options(skip=frozenset({"rotation"})),
    "only momentum": Options(only=frozenset({"momentum", "galilean"})),
    "all boosted": Options(invariance="all", boosts=((0.5, -1.0, 2.0),)),
}


def _text(results):
    cases = [r for r in results if hasattr(r, "checks")]
    errors = [r for r in results if not hasattr(r, "checks")]
    report = Report(cases, errors)
    return json.dumps(report.to_dict(), sort_keys=False), report.exit_code


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    return expand([_mixed(tmp_path_factory.mktemp("together") / "docs")]).paths


@pytest.mark.parametrize("label", list(OPTIONS))
def test_together_reports_what_each_reports_alone(mixed, label, monkeypatch):
    options = OPTIONS[label]
    sizes = []
    run = engine._run_together

    def counted(cases):
        sizes.append(len(cases))
        run(cases)

    monkeypatch.setattr(engine, "_run_together", counted)
    together = check_files(mixed, options, Loader())
    alone = [check_file(path, options, Loader()) for path in mixed]
    assert _text(together) == _text(alone)
    # the stacked path did run, on groups of several documents
    assert max(sizes) >= 3
    assert sum(sizes) >= 20
    # the bad files are reported, and the others still checked
    errors = {r.source.rsplit("/", 1)[-1] for r in together if not hasattr(r, "checks")}
    assert {"broken.json", "bad-field.json", "bad-agent.json"} <= errors
    assert len(together) - len(errors) >= 40


def test_a_failing_group_falls_back_to_each_alone(mixed, monkeypatch):
    """An evaluation that raises for a group changes no report: each is checked alone."""

    def broken(cases):
        raise FloatingPointError("a group's evaluation failed")

    monkeypatch.setattr(engine, "_run_together", broken)
    options = Options()
    assert _text(check_files(mixed, options, Loader())) == _text(
        [check_file(p, options, Loader()) for p in mixed]
    )


def test_groups_share_layout_and_tolerances(tmp_path):
    """Documents of one layout form one group; another tolerance or size starts another."""
    rng = np.random.default_rng(3)
    folder = tmp_path / "docs"
    folder.mkdir()
    for i in range(6):
        extra = {"tolerance.rtol": 1e-6} if i >= 4 else {}
        (folder / f"d{i}.json").write_text(json.dumps(_string(rng, 16 if i != 3 else 12, **extra)))
    loaded = [Loader()(p) for p in expand([folder]).paths]
    keys = [engine._stack_key(engine._Case(engine.for_document(d), d, Options(), None)) for d, _ in loaded]
    assert keys[0] == keys[1] == keys[2] != keys[3]
    assert keys[4] == keys[5] != keys[0]


def test_a_large_document_is_checked_before_the_next_file_is_read(tmp_path, monkeypatch):
    """Only documents small enough to be checked together wait for their group: a large one is
    checked as soon as it is read, so a task of many large files holds one of them at a time."""
    rng = np.random.default_rng(5)
    folder = tmp_path / "docs"
    folder.mkdir()
    for i, n in enumerate((16, engine._TOGETHER_BELOW, 16, engine._TOGETHER_BELOW + 6)):
        (folder / f"d{i}.json").write_text(json.dumps(_string(rng, n)))
    paths = expand([folder]).paths
    log = []
    loader = Loader()

    def reading(path):
        log.append(("read", path.rsplit("/", 1)[-1]))
        return loader(path)

    def checking(document, source, options):
        log.append(("check", source.rsplit("/", 1)[-1]))
        return engine.check_document(document, source, options)

    monkeypatch.setattr("jumpcheck.batch.check_document", checking)
    results = check_files(paths, Options(), reading)
    for large in ("d1.json", "d3.json"):
        at = log.index(("read", large))
        assert log[at + 1] == ("check", large)
    assert _text(results) == _text([check_file(p, Options(), Loader()) for p in paths])


def _invoke(*args):
    from click.testing import CliRunner

    from jumpcheck.cli import main

    return CliRunner().invoke(main, [str(a) for a in args])


#: the command lines compared serially and with -j 2: every format, and the options that change
#: what a format writes (quiet, per-sample values, a configuration file's line in the text)
RUNS = [[f] for f in RENDERERS] + [
    ["text", "--quiet"],
    ["text", "--per-sample"],
    ["github", "--quiet"],
    ["jsonl", "--per-sample"],
    ["json", "--per-sample", "--skip", "rotation"],
    ["text", "--color", "always"],
]


@pytest.fixture(scope="module")
def mixed_folder(mixed):
    return mixed[0].rsplit("/", 1)[0]


@pytest.mark.parametrize("run", RUNS, ids=" ".join)
def test_workers_write_what_a_serial_run_writes(mixed_folder, run):
    """``-j 2`` writes the serial run's report byte for byte, its error lines and exit code,
    whether its workers send back each case rendered (a format of parts) or its report."""
    fmt, *extra = run
    args = ["validate", mixed_folder, "--format", fmt, "--no-config", *extra]
    serial = _invoke(*args)
    parallel = _invoke(*args, "-j", "2")
    assert serial.exit_code == parallel.exit_code == 2  # the unreadable files
    assert serial.stderr == parallel.stderr
    assert serial.stderr.count("\n") == 6  # one line per unreadable file
    assert serial.stdout == parallel.stdout
    assert len(serial.stdout) > 2000


@pytest.mark.parametrize("fmt", ["text", "json", "jsonl", "github"])
def test_workers_send_back_rendered_parts(mixed, fmt):
    """A format of parts: every case comes back from the workers as its part of the output (not
    its report), and the renderer writes them as it writes the serial run's Report."""
    from jumpcheck.batch import check_batch, render_batch
    from jumpcheck.render import RenderOptions, get
    from jumpcheck.report import RenderedCase

    renderer = get(fmt)
    options = RenderOptions(quiet=fmt == "text")
    parts = renderer.parts(options)
    assert parts is not None
    expansion = expand(mixed)
    rendered = render_batch(expansion, Options(), Loader(), parts, jobs=2)
    report = check_batch(expansion, Options(), Loader())
    assert all(isinstance(c, RenderedCase) for c in rendered.cases)
    assert [c.source for c in rendered.cases] == [c.source for c in report.cases]
    assert [c.status for c in rendered.cases] == [c.status for c in report.cases]
    assert {c.status for c in report.cases} == {"pass", "fail"}
    assert rendered.errors == report.errors
    assert (rendered.exit_code, rendered.passed) == (report.exit_code, report.passed) == (2, False)
    written = io.StringIO()
    renderer.write(rendered, written, options)
    assert written.getvalue() == renderer.render(report, quiet=options.quiet)


def test_formats_of_whole_reports_are_not_rendered_by_workers():
    """csv (its columns), junit (its counts), html (one page) and coloured text need every
    case's report at once: their workers send back the reports."""
    from jumpcheck.render import RenderOptions, get

    assert [f for f in RENDERERS if get(f).parts(RenderOptions()) is None] == ["csv", "junit", "html"]
    assert get("text").parts(RenderOptions(color=True)) is None


def test_an_empty_json_report_of_parts_is_the_whole_one():
    """No case at all: the JSON report's skeleton alone (``"cases": []``), as Report.to_dict()."""
    from jumpcheck.render import get
    from jumpcheck.report import InputError, RenderedReport

    errors = [InputError("a.json", 'not "valid"\nJSON \u2028')]
    whole = get("json").render(Report([], errors))
    written = io.StringIO()
    get("json").write(RenderedReport([], errors), written, RenderOptions())
    assert written.getvalue() == whole
    assert json.loads(whole)["cases"] == []


@pytest.mark.parametrize("per_sample", [False, True])
def test_a_report_of_parts_is_the_report_written_at_once(mixed, per_sample):
    """The formats of parts against the report written at once: the JSON report is
    ``Report.to_dict()`` dumped whole, JSON Lines each case's and error's object, and the text
    every case's blocks and the tail drawn in one go."""
    import orjson

    from jumpcheck.batch import check_batch, render_batch
    from jumpcheck.render import get, text

    report = check_batch(expand(mixed), Options(per_sample=per_sample), Loader())
    options = RenderOptions(per_sample=per_sample)
    whole = orjson.dumps(report.to_dict(per_sample), option=orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY)
    lines = [orjson.dumps(c.to_dict(per_sample), option=orjson.OPT_SERIALIZE_NUMPY) for c in report.cases]
    lines += [orjson.dumps(e.to_dict()) for e in report.errors]
    blocks = [b for c in report.cases for b in text._blocks(c, options)] + text._tail(report)
    expected = {
        "json": whole.decode() + "\n",
        "jsonl": "".join(line.decode() + "\n" for line in lines),
        "text": text._plain(blocks),
    }
    for fmt, reference in expected.items():
        renderer = get(fmt)
        assert renderer.render(report, per_sample=per_sample) == reference, fmt
        parts = renderer.parts(options)
        assert parts is not None
        rendered = render_batch(expand(mixed), Options(per_sample=per_sample), Loader(), parts, jobs=1)
        written = io.StringIO()
        renderer.write(rendered, written, options)
        assert written.getvalue() == reference, fmt
