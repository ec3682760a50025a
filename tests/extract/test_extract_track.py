"""The robust track: outlier frames flagged and placed, segments fitted apart; what the extraction
says of a discontinuity too near an end, and of a stretched body read as the inextensible string.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from jumpcheck import extract
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.chains import Chain, kink
from jumpcheck.extraction._robust import place_outliers, robust_track, theil_sen
from jumpcheck.extraction._speed import rate
from tests.helpers import SAMPLES, assert_same_tree

H = 0.01


@pytest.fixture(scope="module")
def kink_run():
    return kink(Chain(n_links=120, length=1.2, mu=0.08), frames=150, track=None, seed=23)


def test_theil_sen_against_an_explicit_loop():
    rng = np.random.default_rng(40)
    tau = np.sort(rng.uniform(0, 1, 30))
    z = 2.0 * tau + 0.01 * rng.standard_normal(30)
    z[[4, 17]] += 1.0  # two outliers
    for shift in (-5, 0, 5):
        value, slope = theil_sen(tau, z, 5, shift)
        for i in range(30):
            a = int(np.clip(i - 5 + shift, 0, 30 - 11))
            tt, zz = tau[a : a + 11], z[a : a + 11]
            pairs = [(zz[q] - zz[p]) / (tt[q] - tt[p]) for p in range(11) for q in range(p + 1, 11)]
            b = np.median(pairs)
            assert slope[i] == pytest.approx(b, rel=1e-12)
            assert value[i] == pytest.approx(np.median(zz - b * (tt - tau[i])), rel=1e-12, abs=1e-15)


def test_jumps_to_another_feature_are_flagged_and_the_speed_recovered():
    rng = np.random.default_rng(41)
    t = np.linspace(0.0, 0.2, 200)
    c = 3.9
    s0 = 0.2 + c * t + 0.05 * H * rng.standard_normal(t.size)
    bad = np.array([30, 31, 32, 100, 150])
    s0[bad] += np.array([35, 35, 36, -20, 12]) * H  # the locator jumps to other corners
    found = np.ones(t.size, dtype=bool)
    robust = robust_track(t, s0, found, np.arange(t.size), H)
    assert np.flatnonzero(robust.outliers).tolist() == bad.tolist()
    assert (robust.segment == 0).all()
    # a speed fit through them is pulled away (and its δ with it); over the inliers it is right
    # and ten times as sharp, and placed at the outliers
    through = rate(t, s0, np.zeros_like(t), found, np.arange(t.size), given=True)
    assert np.abs(through.s0_dot - c).min() > 0.05
    inliers = rate(t, s0, np.zeros_like(t), found & ~robust.outliers, np.arange(t.size), given=True)
    placed = place_outliers(t, robust, inliers.s0, inliers.s0_delta, inliers.s0_dot, inliers.delta)
    s0_fit, ds0_fit, s0_dot, delta = placed
    assert np.isfinite(s0_dot).all()
    assert (np.abs(s0_dot - c) <= 3 * delta).all()
    assert np.median(delta) < 0.1 * np.median(through.delta)
    assert (np.abs(s0_fit - (0.2 + c * t)) <= 3 * ds0_fit + 1e-12).all()
    assert np.abs(s0_fit[bad] - (0.2 + c * t[bad])).max() < 0.1 * H


def test_a_clean_track_has_no_outliers_and_one_segment():
    t = np.linspace(0.0, 0.2, 200)
    s0 = 0.2 + 3.9 * t + 2.0 * t**2  # exact, accelerating
    robust = robust_track(t, s0, np.ones(t.size, bool), np.arange(t.size), H)
    assert not robust.outliers.any()
    assert (robust.segment == 0).all()


def test_a_reflected_kink_is_a_second_segment():
    # out at +c to the end, unseen near it, back at -c: one fit through both would average them
    t = np.linspace(0.0, 0.3, 300)
    s0 = np.where(t < 0.15, 0.2 + 3.9 * t, 0.2 + 3.9 * 0.3 - 3.9 * t)
    found = np.abs(t - 0.15) > 0.03
    robust = robust_track(t, s0, found, np.arange(t.size), H)
    assert not robust.outliers.any()
    assert set(robust.segment[found & (t < 0.15)]) == {0}
    assert set(robust.segment[found & (t > 0.15)]) == {1}


def test_a_located_kink_with_glitch_frames(kink_run):
    """A kink located by jumpcheck, where in five frames a node far from it is displaced by 1.5
    links (a corner that turns the chords more than the kink): before the robust track those
    frames were placed on the glitch (87 nodes off) and the speed came out at -163 for 3.89."""
    tree = copy.deepcopy(kink_run.tree)
    X, s = tree["fields"]["X"], tree["fields"]["s"]
    true = kink_run.answer["s0"]
    bad = [40, 41, 42, 90, 120]
    for i in bad:
        node = int(np.searchsorted(s, true[i])) + (35 if true[i] < 0.6 else -35)
        X[i, node, 1] += 1.5 * H
    result = extract(tree)
    track = result.info["track"]
    assert track["outliers"] == bad
    assert [result.frames[k] for k in track["outlier_samples"]] == bad
    assert len(track["segments"]) == 1
    jump = result.tree["jump"]
    speed = kink_run.answer["s0_dot"][result.frames]
    error = np.abs(jump["s0_dot"] - speed)
    assert (error <= 3 * jump["uncertainty"]["s0_dot"]).all()
    assert np.mean(jump["s0_dot"]) == pytest.approx(speed[0], rel=0.005)
    # the glitch frames are placed on the fitted track, within a fifth of a link
    at = np.isin(result.frames, bad)
    assert np.abs(jump["s0"][at] - true[result.frames[at]]).max() < 0.2 * H


def _cut(tree, nodes: int):
    """The document with the body cut to its first ``nodes`` nodes."""
    out = copy.deepcopy(tree)
    f = out["fields"]
    f["s"], f["s_sigma"] = f["s"][:nodes], f["s_sigma"][: nodes - 1]
    f["X"], f["X_t"], f["sigma"] = f["X"][:, :nodes], f["X_t"][:, :nodes], f["sigma"][:, : nodes - 1]
    return out


def test_a_kink_too_near_the_end_is_said_to_be(kink_run):
    # cut to 115 nodes, the kink ends 10 nodes from the last one
    tree = _cut(kink_run.tree, 115)
    result = extract(tree)
    skipped = result.info["frames"]["skipped_because"]
    assert skipped == {"discontinuity too near an end": 16}
    (message,) = [m for m in result.info["diagnostics"]["messages"] if "too near" in m]
    assert "in 16 frames (134-149) the discontinuity is 10-18 nodes from the end s = 1.14" in message
    assert "need 19 nodes on each side" in message
    assert "--gap 1 --window 17 would fit" in message
    # only such frames: the one-line error says so, with the distance and what would fit
    with pytest.raises(JumpcheckError) as error:
        extract(tree, {"frames": "145:150"})
    text = str(error.value)
    assert "no discontinuity found" not in text
    assert "discontinuity too near an end" in text
    assert "10-13 nodes from the end s = 1.14" in text
    assert "--gap 1 --window 12 would fit" in text


def test_a_stretched_chain_read_as_the_inextensible_string_gets_a_hint():
    run = kink(
        Chain(n_links=120, length=1.2, mu=0.08, stiffness=30.0),
        frames=150,
        model="extensible-string",
        track="exact",
        seed=23,
    )
    tree = copy.deepcopy(run.tree)
    tree["body"] = "string"
    del tree["model"]
    tree["params"] = {"mu": tree["params"]["mu"]}
    result = extract(tree)
    (hint,) = [m for m in result.info["diagnostics"]["messages"] if "extensible-string" in m]
    # the stretch T / EA of the links (T = 1.2 / cos θ, EA = 30 · 1.2)
    eps = float(hint.split("plus |X_s| − 1 = ")[1].split(" ")[0])
    assert eps == pytest.approx(1.0 / 30, rel=0.02)
    assert "minus |X_s| − 1" in hint
    assert "--model extensible-string" in hint
    # the same run as the inextensible string it approximates: no hint
    approximated = kink(
        Chain(n_links=120, length=1.2, mu=0.08, stiffness=30.0), frames=150, track="exact", seed=23
    )
    messages = extract(approximated.tree).info["diagnostics"]["messages"]
    assert not [m for m in messages if "extensible" in m]


def _untracked(name: str):
    """A shipped field sample without its track, so that the tracker places the discontinuity."""
    from jumpcheck.containers import npz
    from jumpcheck.documents import parse

    path = str(SAMPLES / f"{name}.npz")
    tree = npz.read(path, path)
    tree.pop("track", None)
    return parse(tree)


@pytest.mark.parametrize(
    "name",
    [
        "fields-string-lariat-tracked",  # positions only: X_t from time fits, fitted apart from X
        "fields-string-fold",  # velocities at the nodes (with X), the tension at its own points
        "fields-elastica-peel-tracked",  # placed by X_s and X_ss
    ],
)
def test_the_placing_pass_fits_only_what_places_and_decides_frames(name, monkeypatch):
    """The tracker's track is placed again where the adaptive fits of X and X_s meet. That pass
    leaves out every limit fitted together with those two (the same windows fit in the same
    frames), and keeps the others, which decide frames of their own: the extraction is the one
    whose placing pass fits every limit, bit for bit."""
    from jumpcheck.extraction import _extract

    doc = _untracked(name)
    only = _extract._only
    dropped: list[set[str]] = []

    def spy(sources, plan, names):
        kept = only(sources, plan, names)
        dropped.append(set(plan) - set(kept[1]))
        return kept

    monkeypatch.setattr(_extract, "_only", spy)
    lean = extract(doc).tree
    assert dropped and dropped[0], "the placing pass leaves out the limits fitted with X"
    if name == "fields-string-fold":
        assert "X_t" in dropped[0] and "sigma" not in dropped[0]
    monkeypatch.setattr(_extract, "_only", lambda sources, plan, names: (sources, plan))
    full = extract(doc).tree
    assert_same_tree(lean, full)
