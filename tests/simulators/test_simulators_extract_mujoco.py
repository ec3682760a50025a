"""Extraction on real simulator output: a kink running into a resting MuJoCo chain.

The run is made here (tests/helpers/mujoco_chains.py: 120 links, 0.33 s, the
parameters of the run the extraction was developed on) and recorded with
jumpcheck.adapters.mujoco.ChainRecorder. The kink runs towards +s into the
resting (plus) side: the semi-quiescent solution, so P = 0 and E = 0 in the
ideal limit, the tension is 1.2100 N and the kink speed (ds0/dt > 0) 3.8892
m/s. ``measured`` values are the run's own, without jumpcheck: the kink speed
from a line fit of the corner's track over the clean frames, the tension
averaged more than 10 links away from the kink.
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck import extract
from jumpcheck.documents import parse
from jumpcheck.exact.study import _supplies
from jumpcheck.extraction import Settings
from tests.helpers.mujoco_chains import kink_run

pytestmark = pytest.mark.simulators

SETTINGS = {
    "defaults": Settings(),
    # the wake behind the kink ripples: long, low-degree windows clear of the kink average it
    "tuned": Settings(degree=1, window=20, gap=5),
}


@pytest.fixture(scope="module")
def run():
    return kink_run()


@pytest.fixture(scope="module")
def document(run):
    return parse(run.tree)


@pytest.fixture(scope="module")
def clean(run):
    first, last = run.info["clean"]
    return slice(first, last + 1)


@pytest.fixture(scope="module", params=list(SETTINGS))
def extracted(request, document, clean):
    settings = SETTINGS[request.param]
    settings = Settings(**{**settings.__dict__, "frames": clean})
    return request.param, extract(document, settings)


def test_the_run_is_the_documented_one(run, clean):
    """The clean frames (kink away from both ends) are 44–301, as in the development run."""
    assert (clean.start, clean.stop - 1) == (44, 301)
    ideal = run.info["ideal"]
    assert abs(ideal["tension"] - 1.2100417) < 1e-6 and abs(ideal["kink_speed"] - 3.8891543) < 1e-6


def test_clean_frames_are_used(extracted, clean):
    _, result = extracted
    frames = result.info["frames"]
    assert frames["selected"] == clean.stop - clean.start == 258
    # a frame is only skipped when its windows run off the chain's ends
    assert set(frames.get("skipped_because", {})) <= {"space window does not fit"}
    assert frames["used"] >= 200
    assert result.frames.min() >= clean.start and result.frames.max() <= clean.stop - 1


def test_tension_on_the_moving_side(extracted, run):
    _, result = extracted
    ideal = run.info["ideal"]["tension"]
    measured = run.info["tension_moving"]
    sigma = result.tree["minus"]["sigma"]
    delta = result.tree["minus"]["uncertainty"]["sigma"]
    assert abs(np.mean(sigma) - ideal) < 2e-4 * ideal
    # against the tension of the same frame (it rings in time: the record's mean is not each
    # frame's limit, and the adaptive δ is sharp enough to tell, ~2e-5 of σ)
    in_frame = run.info["tension_moving_frames"][result.frames]
    known = np.isfinite(in_frame)
    assert known.sum() >= 150
    assert np.mean(np.abs(sigma - in_frame)[known] <= 3 * delta[known]) >= 0.95
    assert abs(np.mean(sigma) - measured) < 1e-4 * ideal
    assert np.median(delta) < 1e-3 * ideal
    # the resting side carries the same tension
    assert abs(np.mean(result.tree["plus"]["sigma"]) - ideal) < 2e-4 * ideal


def test_kink_speed(extracted, run):
    _, result = extracted
    measured = run.info["kink_speed"]
    ideal = run.info["ideal"]["kink_speed"]
    s0_dot = result.tree["jump"]["s0_dot"]
    delta = result.tree["jump"]["uncertainty"]["s0_dot"]
    # s0 increases: the kink runs into the resting chain at s > s0
    assert (s0_dot > 0).all()
    assert abs(np.mean(s0_dot) - measured) < 1e-3 * measured
    assert abs(np.mean(s0_dot) - ideal) < 1.5e-3 * ideal
    assert np.mean(np.abs(s0_dot - measured) <= 3 * delta) >= 0.95
    assert np.median(delta) < 5e-3 * measured


def test_P_and_E_vanish_within_their_uncertainty(extracted, run):
    name, result = extracted
    sigma = run.info["sigma0"]
    u = run.info["u"]
    P, E, dP, dE = _supplies(result.tree)
    P_norm, P_band = np.linalg.norm(P, axis=1), 3 * np.linalg.norm(dP, axis=1)
    assert np.mean(P_norm <= P_band) >= 0.95
    assert np.mean(np.abs(E) <= 3 * dE) >= 0.95
    # and the bands are informative: (median |P|, median δP) / sigma and median δE / (sigma u)
    P_limit, dP_limit, dE_limit = {"defaults": (0.05, 0.1, 0.15), "tuned": (0.01, 0.03, 0.05)}[name]
    assert np.median(P_norm) < P_limit * sigma
    assert np.median(np.linalg.norm(dP, axis=1)) < dP_limit * sigma
    assert np.median(dE) < dE_limit * sigma * u


def test_the_resting_side_rests(extracted):
    name, result = extracted
    speed = np.linalg.norm(result.tree["plus"]["X_t"], axis=1)
    # against the moving side's 0.5 m/s
    assert np.median(speed) < (0.03 if name == "defaults" else 0.005)


def test_validate_declared_free_kink_is_not_failed(run, clean):
    """With P = 0, E = 0 declared: nothing fails; over the record (the default for measured data,
    at 5 % of P's physical scale) the default fits pass momentum, and so do the tuned ones."""
    report = jumpcheck.check(run.tree, expect={"P": 0, "E": 0}, extraction=Settings(frames=clean))
    case = report.cases[0]
    assert report.exit_code in (0, 3)
    assert {c.status for c in case.checks} <= {"pass", "inconclusive", "n/a"}
    assert case.check("momentum").status == "pass"
    # the strict per-frame rule at the exact data's tolerance cannot tell
    strict = jumpcheck.check(
        run.tree, expect={"P": 0, "E": 0}, extraction=Settings(frames=clean), over="sample", rtol=1e-9
    ).cases[0]
    assert strict.check("momentum").status == "inconclusive"
    tuned = jumpcheck.check(
        run.tree,
        expect={"P": 0, "E": 0},
        rtol=0.05,
        extraction=Settings(degree=1, window=20, gap=5, frames=clean),
    ).cases[0]
    # fixed fits of degree 1 carry a larger δ (4 % of P's physical scale): over the record
    # their P cannot show 5 % of it, and is not failed either
    assert tuned.check("momentum").status in ("pass", "inconclusive")
    assert tuned.check("position").status == "pass"
    assert tuned.check("energy").status in ("pass", "inconclusive")
    P = tuned.supplies["P"]
    assert np.linalg.norm(P.mean) < 0.01 * run.info["sigma0"]
    assert tuned.extraction["track"]["method"] == "given (track.s0)"


def test_a_simulators_suite_checks_the_recorders_document(run, clean, jumpcheck_check):
    """What issue 14 asks a simulator's own tests to be able to write: the recorder's document as
    it is (a tree held in memory), dict settings, the pytest plugin's fixture."""
    settings = {"frames": f"{clean.start}:{clean.stop}"}
    report = jumpcheck_check(
        run.tree, expect={"P": 0}, only=["momentum", "position"], rtol=0.05, extraction=settings
    )
    assert report.cases[0].check("momentum").status == "pass"
    with pytest.raises(
        AssertionError, match=r"momentum \[momentumjump\]: fail[\s\S]*P at sample \d+: inferred"
    ):
        jumpcheck_check(
            run.tree, expect={"P": [0.0, 0.5, 0.0]}, only=["momentum"], rtol=0.05, extraction=settings
        )


def test_the_recorders_document_over_the_record(run, clean):
    """Issue 14's line, as a simulator's suite writes it: the recorder's document, P = 0 and E = 0
    declared, judged over the record (means against their standard errors)."""
    from jumpcheck.testing import assert_jump_conditions

    frames = {"frames": f"{clean.start}:{clean.stop}"}
    report = assert_jump_conditions(
        run.recorder.document(),
        expect={"P": 0, "E": 0},
        over="record",
        rtol=0.05,
        only=["momentum", "energy"],
        extraction=frames,
    )
    case = report.cases[0]
    assert {c.id: c.status for c in case.checks if c.applicable} == {"momentum": "pass", "energy": "pass"}
    assert (
        case.supplies["P"].stderr is not None and np.min(case.supplies["P"].n_eff) > 30
    )  # frames are correlated
    # per sample, the same declarations are not met at this tolerance: the record decides
    with pytest.raises(AssertionError, match=r"momentum \[momentumjump\]"):
        assert_jump_conditions(
            run.recorder.document(),
            expect={"P": 0, "E": 0},
            rtol=1e-2,
            only=["momentum", "energy"],
            extraction=frames,
            over="sample",
        )
    # over the record at 1 % of P's physical scale the measurement cannot tell, and says so
    with pytest.raises(AssertionError, match=r"over the record: off the declaration by .* passes for τ ≥"):
        assert_jump_conditions(
            run.recorder.document(),
            expect={"P": 0, "E": 0},
            rtol=1e-2,
            only=["momentum", "energy"],
            extraction=frames,
        )
