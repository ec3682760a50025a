"""Extraction on real simulator output: a kink running into a resting MuJoCo chain.

The data (shared/data/mujoco_kink_fields.npz and its truth file) sit beside the
repository, at ``<repo>/../shared/data``; ``JUMPCHECK_SHARED_DATA`` points
elsewhere. The kink runs towards +s into the resting (plus) side: the
semi-quiescent solution, so P = 0 and E = 0 in the ideal limit, the tension is
1.2100 N and the kink speed (ds0/dt > 0) 3.8892 m/s; the simulator measured 3.8880.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

import jumpcheck
from jumpcheck.documents import load
from jumpcheck.exact.study import _supplies
from jumpcheck.extract import Settings, extract

from .conftest import ROOT

DATA = Path(os.environ.get("JUMPCHECK_SHARED_DATA", ROOT.parent / "shared" / "data"))
FIELDS = DATA / "mujoco_kink_fields.npz"
TRUTH = DATA / "mujoco_kink_truth.json"

pytestmark = pytest.mark.skipif(
    not (FIELDS.exists() and TRUTH.exists()),
    reason=f"MuJoCo data not found at {DATA} (set JUMPCHECK_SHARED_DATA to the shared/data folder)",
)

SETTINGS = {
    "defaults": Settings(),
    # the wake behind the kink ripples: long, low-degree windows clear of the kink average it
    "tuned": Settings(degree=1, window=20, gap=5),
}


@pytest.fixture(scope="module")
def truth():
    return json.loads(TRUTH.read_text())


@pytest.fixture(scope="module")
def document():
    return load(FIELDS)


@pytest.fixture(scope="module", params=list(SETTINGS))
def extracted(request, document, truth):
    clean = truth["measured"]["clean_frames"]
    settings = SETTINGS[request.param]
    frames = slice(clean["first"], clean["last"] + 1)
    settings = Settings(**{**settings.__dict__, "frames": frames})
    return request.param, extract(document, settings)


def test_clean_frames_are_used(extracted, truth):
    _, result = extracted
    clean = truth["measured"]["clean_frames"]
    frames = result.info["frames"]
    assert frames["selected"] == clean["last"] - clean["first"] + 1 == 258
    # a frame is only skipped when its windows run off the chain's ends
    assert set(frames["skipped_because"]) <= {"space window does not fit"}
    assert frames["used"] >= 200
    assert result.frames.min() >= clean["first"] and result.frames.max() <= clean["last"]


def test_tension_on_the_moving_side(extracted, truth):
    _, result = extracted
    ideal = truth["theory"]["steady_state_with_end_force_balance"]["tension_N"]
    measured = truth["measured"]["tension"]["moving_side_mean_N"]
    sigma = result.tree["minus"]["sigma"]
    delta = result.tree["minus"]["uncertainty"]["sigma"]
    assert abs(np.mean(sigma) - ideal) < 2e-4 * ideal
    assert np.mean(np.abs(sigma - measured) <= 3 * delta) >= 0.95
    assert np.median(delta) < 1e-3 * ideal
    # the resting side carries the same tension
    assert abs(np.mean(result.tree["plus"]["sigma"]) - ideal) < 2e-4 * ideal


def test_kink_speed(extracted, truth):
    _, result = extracted
    measured = truth["measured"]["kink_speed"]["line"]["speed"]
    ideal = truth["theory"]["steady_state_with_end_force_balance"]["kink_speed"]
    s0_dot = result.tree["jump"]["s0_dot"]
    delta = result.tree["jump"]["uncertainty"]["s0_dot"]
    # s0 increases: the kink runs into the resting chain at s > s0
    assert (s0_dot > 0).all()
    assert abs(np.mean(s0_dot) - measured) < 1e-3 * measured
    assert abs(np.mean(s0_dot) - ideal) < 1.5e-3 * ideal
    assert np.mean(np.abs(s0_dot - measured) <= 3 * delta) >= 0.95
    assert np.median(delta) < 5e-3 * measured


def test_P_and_E_vanish_within_their_uncertainty(extracted, truth):
    name, result = extracted
    sigma = truth["parameters"]["sigma0_N"]
    u = truth["parameters"]["u_m_per_s"]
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


def test_validate_declared_free_kink_is_not_failed(document, truth):
    """With P = 0, E = 0 declared: nothing fails; at 5 % tolerance the tuned fits pass momentum."""
    clean = truth["measured"]["clean_frames"]
    frames = slice(clean["first"], clean["last"] + 1)
    report = jumpcheck.check(
        FIELDS, expect={"P": 0, "E": 0}, extraction=Settings(frames=frames)
    )
    case = report.cases[0]
    assert report.exit_code == 3
    assert {c.status for c in case.checks} <= {"pass", "inconclusive", "n/a"}
    assert case.check("momentum").status == "inconclusive"
    tuned = jumpcheck.check(
        FIELDS,
        expect={"P": 0, "E": 0},
        rtol=0.05,
        extraction=Settings(degree=1, window=20, gap=5, frames=frames),
    ).cases[0]
    assert tuned.check("momentum").status == "pass"
    assert tuned.check("position").status == "pass"
    assert tuned.check("energy").status in ("pass", "inconclusive")
    P = tuned.supplies["P"]
    assert np.linalg.norm(P.mean) < 0.01 * truth["parameters"]["sigma0_N"]
    assert tuned.extraction["track"]["method"] == "given (track.s0)"
