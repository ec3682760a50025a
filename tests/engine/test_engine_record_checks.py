"""The record check bulk_momentum (jumpcheck.record_checks): the bulk balance over each side's fit window,
as a force, against the forces of the jump.

Routh's lariat solves its bulk equations (its imbalance is what the fits leave, 10⁻⁶ of the
jump's forces); a simulated kink leaves its wake's ripples within their band (inconclusive, never
a failure); a tension that grows along a straight chain at rest cannot be balanced and fails; given
windows that reach past a second kink are named in the reason. A hand-written jump document has no
fit windows: n/a. A reference evaluation of the scaled residual from the record and the momentum
jump's terms (written out here, not through jumpcheck's kernels) checks the values.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck import extract
from jumpcheck.cli import main
from jumpcheck.documents import extracted_tree, parse
from jumpcheck.exact.chains import Chain, kink
from jumpcheck.exact.fields import Fold, Lariat, sample
from jumpcheck.extraction import Settings
from jumpcheck.tolerances import BULK_MOMENTUM_RTOL
from jumpcheck.writers import write_tree
from tests.helpers import SAMPLES, string_tree


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def lariat():
    return sample(Lariat(), 100, frames=31)


@pytest.fixture(scope="module")
def chain():
    """A coarse simulated kink (80 links, the simulator's own track), extracted."""
    return extracted_tree(parse(kink(Chain(80, 0.8, 0.08), frames=200, seed=11).tree), "chain")


@pytest.fixture(scope="module")
def graded():
    """The same run with a tension that grows by half along the chain (not a solution), extracted."""
    tree = kink(Chain(80, 0.8, 0.08), frames=200, seed=11).tree
    f = tree["fields"]
    f["sigma"] = f["sigma"] * (1 + 0.5 * f["s_sigma"] / f["s_sigma"][-1])[None, :]
    return extracted_tree(parse(tree), "graded")


def _reference(jump_tree) -> float:
    """max over frames and sides of residual·length / (scale_P + scale·length), with scale_P the
    sum of |sigma X_s| and |mu s0_dot X_t| over both sides (docs/reference/spec.md §5), from the tree itself."""
    mu, s0_dot = np.asarray(jump_tree["params"]["mu"]), np.asarray(jump_tree["jump"]["s0_dot"])
    scale_P = 0.0
    for side in ("plus", "minus"):
        limits = jump_tree[side]
        if limits.get("reservoir"):
            continue
        sigma, X_s, X_t = (np.asarray(limits[k]) for k in ("sigma", "X_s", "X_t"))
        scale_P = scale_P + np.abs(sigma) * np.linalg.norm(X_s, axis=1)
        scale_P = scale_P + np.abs(mu * s0_dot) * np.linalg.norm(X_t, axis=1)
    worst = 0.0
    for record in jump_tree["extraction"]["bulk_momentum"].values():
        r, scale, length = (np.asarray(record[k], dtype=float) for k in ("residual", "scale", "length"))
        ratio = r * length / (scale_P + scale * length)
        worst = max(worst, float(np.nanmax(ratio)))
    return worst


def test_the_lariat_passes_with_the_value_of_its_record(lariat):
    case = jumpcheck.check(lariat, per_sample=True).cases[0]
    bulk = case.check("bulk_momentum")
    assert (bulk.status, bulk.equation, bulk.reason) == ("pass", "bulkmomentum", None)
    assert (bulk.rtol, bulk.values.shape) == (BULK_MOMENTUM_RTOL, (case.n_samples,))
    tree = extract(parse(lariat)).tree
    assert bulk.max_scaled_residual == pytest.approx(_reference(tree), rel=1e-9)
    assert 1e-8 < bulk.max_scaled_residual < 1e-5
    assert bulk.max_uncertainty is not None and bulk.max_residual <= 3 * bulk.max_uncertainty


def test_a_simulated_kink_is_within_its_band(chain):
    """The wake's ripples leave the moving side's imbalance within its band: inconclusive, and
    what the windows resolve (outside the band) is well inside the tolerance."""
    case = jumpcheck.check(chain, per_sample=True).cases[0]
    bulk = case.check("bulk_momentum")
    assert bulk.status == "inconclusive"
    assert bulk.max_scaled_residual == pytest.approx(_reference(chain), rel=1e-9)
    assert bulk.max_scaled_residual < 2 * BULK_MOMENTUM_RTOL
    assert "holds a second corner" not in bulk.reason and "no residual in" in bulk.reason


def test_a_tension_that_cannot_be_balanced_fails(graded):
    case = jumpcheck.check(graded).cases[0]
    bulk = case.check("bulk_momentum")
    assert bulk.status == "fail" and case.status == "fail"
    assert bulk.max_scaled_residual == pytest.approx(_reference(graded), rel=1e-9)
    assert bulk.max_scaled_residual > 2 * BULK_MOMENTUM_RTOL
    # a per-check tolerance (here the file's) lets it through
    tolerant = {**graded, "tolerance": {"checks": {"bulk_momentum": {"rtol": 0.5}}}}
    assert jumpcheck.check(tolerant).cases[0].check("bulk_momentum").status != "fail"


def test_given_windows_past_a_second_kink_are_named():
    run = kink(Chain(n_links=120, length=1.2, mu=0.08), turn=(0.03, -0.3), track="exact", frames=100, seed=24)
    case = jumpcheck.check(run.tree, extraction=Settings(degree=1, window=30, gap=5)).cases[0]
    bulk = case.check("bulk_momentum")
    assert bulk.status in ("inconclusive", "fail")
    assert bulk.reason.startswith("the minus window holds a second corner in 37 of 63 frames (frames 21-75)")
    assert "--window or --gap" in bulk.reason


def test_not_applicable_without_an_extraction():
    for tree in (
        string_tree(),
        str(SAMPLES / "elastica-rolling.json"),
        {**string_tree(), "body": "model", "model": "string"},
    ):
        bulk = jumpcheck.check(tree).cases[0].check("bulk_momentum")
        assert (bulk.status, bulk.reason) == ("n/a", "not extracted from fields (no fit windows)")
    # a reservoir side has no residual; a record from before the windows' length is n/a too
    tree = extracted_tree(parse(sample(Lariat(), 60, frames=21)), "x")
    del tree["extraction"]["bulk_momentum"]["plus"]["length"]
    assert "predates" in jumpcheck.check(tree).cases[0].check("bulk_momentum").reason
    del tree["extraction"]["bulk_momentum"]
    assert "no bulk_momentum" in jumpcheck.check(tree).cases[0].check("bulk_momentum").reason


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_an_extracted_file_keeps_the_check(tmp_path, lariat, suffix):
    on_the_fly = jumpcheck.check(lariat).cases[0].check("bulk_momentum")
    write_tree(extracted_tree(parse(lariat), "x"), tmp_path / f"jumps{suffix}")
    written = jumpcheck.check(tmp_path / f"jumps{suffix}").cases[0].check("bulk_momentum")
    assert written.status == on_the_fly.status == "pass"
    assert written.max_scaled_residual == on_the_fly.max_scaled_residual
    assert written.worst_sample == on_the_fly.worst_sample


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda b: b["plus"].update(residual=b["plus"]["residual"][:-1]),
            "extraction.bulk_momentum.plus.residual: expected one number per sample (21), got shape (20,)",
        ),
        (
            lambda b: b["plus"]["scale"].__setitem__(2, -1.0),
            "extraction.bulk_momentum.plus.scale[2]: expected a number >= 0 (or null)",
        ),
        (
            lambda b: b["minus"]["residual"].__setitem__(0, "x"),
            "extraction.bulk_momentum.minus.residual: expected numbers (or null where there is none)",
        ),
        (
            lambda b: b["minus"]["straddles"].__setitem__(0, "yes"),
            "extraction.bulk_momentum.minus.straddles: expected one boolean per sample (21)",
        ),
        (
            lambda b: b.update(middle={}),
            "extraction.bulk_momentum: expected an object with a plus and/or minus side",
        ),
        (lambda b: b["plus"].pop("scale"), "extraction.bulk_momentum.plus: missing scale"),
    ],
)
def test_a_malformed_record_is_one_line(tmp_path, edit, message):
    tree = json.loads(
        json.dumps(extracted_tree(parse(sample(Lariat(), 60, frames=21)), "x"), default=lambda a: a.tolist())
    )
    edit(tree["extraction"]["bulk_momentum"])
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(tree))
    result = invoke("validate", path)
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines() == [f"{path}: {message}"]


def test_null_residuals_are_frames_without_one(tmp_path, lariat):
    tree = json.loads(json.dumps(extracted_tree(parse(lariat), "x"), default=lambda a: a.tolist()))
    record = tree["extraction"]["bulk_momentum"]["plus"]
    record["residual"][0] = None  # as JSON writes NaN
    path = tmp_path / "jumps.json"
    path.write_text(json.dumps(tree))
    bulk = jumpcheck.check(path).cases[0].check("bulk_momentum")
    assert bulk.status == "pass"
    assert bulk.reason == (
        f"no residual in 1 of {len(record['residual'])} frames (plus): the window runs off the body or into a "
        "second corner"
    )


def test_skip_only_and_the_configured_tolerance(tmp_path, graded):
    path = tmp_path / "graded.npz"
    write_tree(graded, path)
    skipped = json.loads(invoke("validate", path, "--skip", "bulk_momentum", "--format", "json").stdout)
    assert "bulk_momentum" not in {c["id"] for c in skipped["cases"][0]["checks"]}
    only = json.loads(invoke("validate", path, "--only", "bulk_momentum", "--format", "json").stdout)
    assert [c["id"] for c in only["cases"][0]["checks"]] == ["bulk_momentum"]
    # --rtol sets it like every other check (docs/reference/spec.md §9), and so does a per-check setting
    assert invoke("validate", path, "--only", "bulk_momentum").exit_code == 1
    assert invoke("validate", path, "--only", "bulk_momentum", "--rtol", "0.5").exit_code in (0, 3)
    (tmp_path / "jumpcheck.toml").write_text("[checks.bulk_momentum]\nrtol = 0.5\n")
    configured = invoke(
        "validate",
        path,
        "--only",
        "bulk_momentum",
        "--config",
        tmp_path / "jumpcheck.toml",
        "--format",
        "json",
    )
    assert configured.exit_code in (0, 3)
    (bulk,) = [c for c in json.loads(configured.stdout)["cases"][0]["checks"] if c["id"] == "bulk_momentum"]
    assert bulk["rtol"] == 0.5 and bulk["status"] != "fail"


def test_every_format_shows_it(tmp_path, graded):
    path = tmp_path / "graded.npz"
    write_tree(graded, path)
    text = invoke("validate", path).stdout
    assert any(line.startswith("bulk_momentum ") and " fail" in line for line in text.splitlines())
    csv = invoke("validate", path, "--format", "csv").stdout.splitlines()
    assert "check:bulk_momentum" in csv[0].split(",")
    junit = invoke("validate", path, "--format", "junit").stdout
    assert 'name="bulk_momentum">\n      <failure message="bulk_momentum [bulkmomentum] failed' in junit
    github = invoke("validate", path, "--format", "github").stdout
    assert "title=jumpcheck bulk_momentum::" in github
    html = invoke("validate", path, "--format", "html").stdout
    assert "bulk_momentum" in html
    jsonl = json.loads(invoke("validate", path, "--format", "jsonl").stdout.splitlines()[0])
    assert "bulk_momentum" in {c["id"] for c in jsonl["checks"]}
    equations = invoke("equations", "string").stdout
    assert "bulk_momentum" in equations and "[bulkmomentum]" in equations


def test_manufactured_fields_say_they_do_not_solve_their_bulk():
    """The fold's fields are made for their limits (a helix at rest under tension is not in
    equilibrium); its documents set the check's tolerance to 1, without which it fails."""
    tree = sample(Fold(), 60, frames=25)
    assert tree["tolerance"] == {"checks": {"bulk_momentum": {"rtol": 1.0}}}
    assert jumpcheck.check(tree).cases[0].check("bulk_momentum").status == "pass"
    del tree["tolerance"]
    bulk = jumpcheck.check(tree).cases[0].check("bulk_momentum")
    assert bulk.status == "fail" and bulk.max_scaled_residual > 0.05
    assert "tolerance" not in sample(Lariat(), 60, frames=21)


def test_the_elastica_checks_its_own_bulk_balance():
    """The peel's record is the elastica's balance (bulkmomentumelastica); its manufactured fields
    do not solve it, and its document's tolerance of 1 says so."""
    case = jumpcheck.check(SAMPLES / "fields-elastica-peel.npz").cases[0]
    bulk = case.check("bulk_momentum")
    assert (bulk.equation, bulk.rtol, bulk.status) == ("bulkmomentumelastica", 1.0, "pass")
    assert 0.05 < bulk.max_scaled_residual < 1.0
