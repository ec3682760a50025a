"""Verdicts on measured data (docs/reference/spec.md §9): the error model, the equivalence rule, the count of frames,
the physical (Galilean-invariant) scales of the supplies, and the default mode of extracted
documents."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import sympy as sp

import jumpcheck
from jumpcheck.bodies import for_document
from jumpcheck.documents import parse
from jumpcheck.exact import chains
from jumpcheck.report import Status
from jumpcheck.verdicts import FALSE_ALARM, P_BEYOND, FrameCounts, binomial_tail, equivalence
from tests.helpers import SAMPLES

# ---- the rule and the count, against their definitions ----


@pytest.mark.parametrize(
    ("deviation", "u", "tau", "status", "tau_pass", "tau_fail"),
    [
        (0.01, 0.01, 0.05, Status.PASS, 0.04, None),
        (0.01, 0.02, 0.05, Status.INCONCLUSIVE, 0.07, None),
        (0.10, 0.01, 0.05, Status.FAIL, 0.13, 0.07),
        (0.10, 0.02, 0.05, Status.INCONCLUSIVE, 0.16, 0.04),
        (0.0, 0.0, 0.0, Status.PASS, 0.0, None),
    ],
)
def test_equivalence_rule(deviation, u, tau, status, tau_pass, tau_fail):
    got, p, f = equivalence(deviation, u, tau)
    assert got == status
    assert p == pytest.approx(tau_pass, abs=1e-15)
    assert (f is None) == (tau_fail is None)
    if tau_fail is not None:
        assert f == pytest.approx(tau_fail, abs=1e-15)
        # the largest tau that fails fails, the smallest that passes passes
        assert equivalence(deviation, u, f * (1 - 1e-9))[0] == Status.FAIL
    assert equivalence(deviation, u, p)[0] == Status.PASS


def test_a_measurement_that_cannot_tell_is_never_a_fail():
    rng = np.random.default_rng(3)
    for _ in range(2000):
        d, u, tau = rng.uniform(0, 1, 3)
        status, _, _ = equivalence(d, u, tau)
        if d - 3 * u <= tau:
            assert status != Status.FAIL


@pytest.mark.parametrize(
    ("k", "n", "p"), [(0, 10, 0.1), (3, 10, 0.1), (6, 25, 0.042), (25, 25, 0.5), (1, 400, P_BEYOND)]
)
def test_binomial_tail_against_the_explicit_sum(k, n, p):
    explicit = sum(math.comb(n, j) * p**j * (1 - p) ** (n - j) for j in range(k, n + 1))
    assert binomial_tail(k, n, p) == pytest.approx(explicit, rel=1e-12, abs=1e-300)


def test_calibrated_chance_is_the_normal_tail_at_three_sigma():
    assert P_BEYOND == pytest.approx(0.0026997960632601866, rel=1e-12)


def _counts(beyond_frames, n=400, batch=16):
    c = FrameCounts(n, batch)
    beyond = np.zeros(n, dtype=bool)
    beyond[list(beyond_frames)] = True
    c.add(0, beyond, ~beyond)
    return c


def test_one_frame_of_hundreds_does_not_fail():
    status, s = _counts([123]).status()
    assert status == Status.PASS
    assert s["frames_beyond"] == 1 and s["batches_beyond"] == 1
    assert s["frames_expected"] == pytest.approx(400 * P_BEYOND)
    assert s["p_value"] > FALSE_ALARM


def test_frames_beyond_in_many_batches_fail():
    # one frame beyond in each of 8 of the 25 batches of 16 frames: p ~ 1e-6
    status, s = _counts([16 * b + 3 for b in range(0, 25, 3)]).status()
    assert status == Status.FAIL
    p_batch = 1 - (1 - P_BEYOND) ** 16
    assert s["p_value"] == pytest.approx(binomial_tail(9, 25, p_batch), rel=1e-12)
    assert s["p_value"] < FALSE_ALARM


def test_counting_does_not_depend_on_the_chunking():
    rng = np.random.default_rng(5)
    beyond = rng.uniform(size=1000) < 0.02
    within = ~beyond & (rng.uniform(size=1000) < 0.9)
    whole = FrameCounts(1000, 16)
    whole.add(0, beyond, within)
    parts = FrameCounts(1000, 16)
    for start in range(0, 1000, 128):
        parts.add(start, beyond[start : start + 128], within[start : start + 128])
    assert whole.summary() == parts.summary()


# ---- physical scales ----


def _cayley_state(v=2.0, mu=1.3, n=5):
    """Cayley's pick-up (docs/reference/spec.md §3) along a random direction: plus side lifted at speed v under
    tension mu v², minus side the heap at rest."""
    rng = np.random.default_rng(11)
    t = rng.normal(size=(n, 3))
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    doc = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": mu},
        "jump": {"s0_dot": (-v * np.ones(n)).tolist()},
        "plus": {
            "X": np.zeros((n, 3)).tolist(),
            "X_s": t.tolist(),
            "X_t": (v * t).tolist(),
            "sigma": (mu * v * v * np.ones(n)).tolist(),
        },
        "minus": {"reservoir": True},
    }
    return doc


def _scales(doc, agent="mean"):
    parsed = parse(doc)
    body = for_document(parsed)
    ev = body.evaluate(body.state(parsed))
    return ev.scales(agent), ev.supplies(agent)


def test_cayley_scales_are_those_of_the_derivation():
    v, mu = 2.0, 1.3
    scales, sup = _scales(_cayley_state(v, mu), agent="minus")
    assert np.allclose(scales["P"], 2 * mu * v**2, rtol=1e-14)
    assert np.allclose(scales["E"], mu * v**3, rtol=1e-14)
    assert np.allclose(sup["E"].value, 0.5 * mu * v**3, rtol=1e-14)
    # the agent at rest with the heap: A = E + P·(<X_t> - 0), |<X_t>| = v/2
    assert np.allclose(scales["A"], mu * v**3 + 2 * mu * v**2 * v / 2, rtol=1e-14)


def _random_string(rng, n=64):
    """A string state with mass conserved and arbitrary limits."""

    def vec():
        return rng.normal(size=(n, 3))

    X_s = vec()
    X_s2 = vec()
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": 0.7},
        "jump": {"s0_dot": rng.normal(size=n).tolist(), "t": rng.uniform(0, 1, n).tolist()},
        "plus": {
            "X": vec().tolist(),
            "X_s": X_s.tolist(),
            "X_t": vec().tolist(),
            "sigma": rng.uniform(0, 3, n).tolist(),
        },
        "minus": {
            "X": vec().tolist(),
            "X_s": X_s2.tolist(),
            "X_t": vec().tolist(),
            "sigma": rng.uniform(0, 3, n).tolist(),
        },
    }


@pytest.mark.parametrize("agent", ["mean", "plus", "minus", "discontinuity"])
def test_physical_scales_are_galilean_invariant(agent):
    rng = np.random.default_rng(7)
    doc = _random_string(rng)
    base, _ = _scales(doc, agent)
    for C in ([1e4, 0, 0], [0, -3e3, 7e3], [1.0, 2.0, 3.0]):
        boosted = copy.deepcopy(doc)
        for side in ("plus", "minus"):
            boosted[side]["X_t"] = (np.asarray(doc[side]["X_t"]) + C).tolist()
        got, _ = _scales(boosted, agent)
        for key in ("P", "E", "A", "D"):
            assert np.allclose(got[key], base[key], rtol=1e-9 * 1e4, atol=0), key
        # W is the frame's power: its scale is not invariant
    assert not np.allclose(_scales(boosted, agent)[0]["W"], base["W"])


def test_E_is_the_mean_force_times_the_velocity_jump():
    """The identity the scale of E rests on (docs/reference/spec.md, notes on §9), derived
    symbolically: with one mass flux m on both sides, E = <f>·[[X_t]]."""
    m = sp.Symbol("m")
    fp, fm, vp, vm = (sp.Matrix(sp.symbols(f"{n}1:4")) for n in ("fp", "fm", "vp", "vm"))
    P = (fp - fm) + m * (vp - vm)
    W = (fp.dot(vp) + m / 2 * vp.dot(vp)) - (fm.dot(vm) + m / 2 * vm.dot(vm))
    E = W - P.dot(vp + vm) / 2
    assert sp.expand(E - ((fp + fm) / 2).dot(vp - vm)) == 0


def test_sheet_and_elastica_have_physical_scales():
    for name in ("sheet-fold-steady.json", "elastica-rolling.json"):
        parsed = jumpcheck.load(str(SAMPLES / name))
        body = for_document(parsed)
        ev = body.evaluate(body.state(parsed))
        scales = ev.scales("mean")
        assert scales is not None and {"P", "E", "W", "D", "A"} <= set(scales)
        assert np.all(np.isfinite(scales["E"])) and np.all(scales["P"] >= 0)


def test_elastica_rolling_E_scale_holds_its_bending_flux():
    """Rolling elastica (docs/reference/spec.md §3): E = -½(B - M s0_dot²) κ² s0_dot; the bending energy flux
    ½ |s0_dot| B κ² is part of its scale."""
    parsed = jumpcheck.load(str(SAMPLES / "elastica-rolling.json"))
    body = for_document(parsed)
    state = body.state(parsed)
    ev = body.evaluate(state)
    scale = ev.scales("mean")["E"]
    E = ev.supplies("mean")["E"].value
    assert np.all(scale >= np.abs(E) - 1e-12)


def _boosted(tree, C):
    """A Galilean boost of a jump tree: X -> X + C t, X_t -> X_t + C on both sides (a reservoir at
    rest gets the velocity C)."""
    out = copy.deepcopy(tree)
    t = np.asarray(tree["jump"].get("t", [0.0]), float)
    for side in ("plus", "minus"):
        block = out[side]
        n = len(np.atleast_1d(tree["jump"]["s0_dot"]))
        X_t = np.asarray(block.get("X_t", np.zeros((n, 3))), float)
        block["X_t"] = (X_t + np.asarray(C)).tolist()
        if "X" in block:
            block["X"] = (np.asarray(block["X"], float) + t[:, None] * np.asarray(C)).tolist()
    return out


def test_a_declared_E_one_percent_off_is_judged_alike_in_every_frame():
    """Cause 3 of the verdicts issue: on the terms' scale a 1 % wrong E passed in a fast frame
    and failed at rest. On the invariant scale the verdict does not depend on the frame."""
    tree = json.loads((SAMPLES / "string-peel.json").read_text())
    tree.pop("supplies", None)
    E = np.asarray(jumpcheck.check(tree, per_sample=True).cases[0].supplies["E"].values)
    for rtol, expected in ((1e-3, Status.FAIL), (0.05, Status.PASS)):
        statuses = []
        for C in ((0, 0, 0), (1e4, 0, 0), (0, 3e3, -2e3)):
            case = jumpcheck.check(_boosted(tree, C), expect={"E": 1.01 * E}, rtol=rtol).cases[0]
            statuses.append(case.check("energy").status)
        assert statuses == [expected] * 3, (rtol, statuses)


def test_exact_anchors_still_pass_when_boosted():
    """The rounding floor: a boosted exact document still passes its declared supplies."""
    tree = json.loads((SAMPLES / "string-cayley.json").read_text())
    for C in ((1e4, -2e4, 3e3), (0, 0, 1e3)):
        case = jumpcheck.check(_boosted(tree, C)).cases[0]
        assert case.check("momentum").status == Status.PASS
        assert case.check("energy").status == Status.PASS


def _measured_table():
    """The exact landing on a table (P = -mu v^2 e, W != E) as a measured document: four copies of
    the sample's 16 states, a small δ on the falling side's velocity and an extraction record."""
    tree = json.loads((SAMPLES / "string-table.json").read_text())
    tree.pop("supplies", None)

    def tile(v):
        a = np.asarray(v, float)
        return np.tile(a, (4,) + (1,) * (a.ndim - 1)).tolist()

    tree["jump"] = {"s0_dot": tile(tree["jump"]["s0_dot"]), "t": (0.01 * np.arange(64)).tolist()}
    for key in ("X", "X_s", "X_t", "sigma"):
        tree["plus"][key] = tile(tree["plus"][key])
    tree["plus"]["uncertainty"] = {"X_t": np.full((64, 3), 1e-6).tolist()}
    tree["extraction"] = {"from": "fields", "frame_index": list(range(100, 164))}
    return tree


def test_declared_E_equal_to_W_over_the_record_says_so():
    tree = _measured_table()
    base = jumpcheck.check(tree, per_sample=True).cases[0]
    W, E = base.supplies["W"].values, base.supplies["E"].values
    assert np.abs(W - E).min() > 0.01  # the frame's power differs from the invariant one
    case = jumpcheck.check(tree, expect={"E": W}).to_dict()["cases"][0]
    energy = next(c for c in case["checks"] if c["id"] == "energy")
    assert energy["status"] == "fail"
    assert case["declared"]["E_matches"] == "W"
    assert "declare it as W" in energy["reason"]
    ok = jumpcheck.check(tree, expect={"E": E}).to_dict()["cases"][0]
    assert ok["declared"]["E_matches"] == "E"
    assert next(c for c in ok["checks"] if c["id"] == "energy")["status"] == "pass"
    # declared as W, it is compared with W and passes
    as_W = jumpcheck.check(tree, expect={"W": W}).cases[0]
    assert as_W.check("energy").status == Status.PASS


def test_an_inconclusive_W_is_not_a_match():
    """Per sample: a declared E that fails where W is only inconclusive matches neither (the
    hint fired on an inconclusive W)."""
    tree = _measured_table()
    base = jumpcheck.check(tree, per_sample=True).cases[0]
    W, E = base.supplies["W"].values, base.supplies["E"].values
    # W's band made wider than the tolerance: W's comparison can only be inconclusive
    tree["plus"]["uncertainty"] = {"X_t": np.full((64, 3), 0.05).tolist()}
    case = jumpcheck.check(tree, expect={"E": W + 0.0}, over="sample", rtol=1e-6).to_dict()["cases"][0]
    energy = next(c for c in case["checks"] if c["id"] == "energy")
    # E = <sigma X_s>·[[X_t]] = 0 without tension: exact, so the declaration fails against it
    assert np.abs(E).max() < 1e-12 and energy["status"] == "fail"
    assert case["declared"]["E_matches"] == "neither"
    assert "declare it as W" not in energy.get("reason", "")


# ---- extracted documents: the default mode ----


@pytest.fixture(scope="module")
def cayley_extracted():
    run = chains.cayley()
    ex = jumpcheck.extract(run.tree)
    E_true = 0.5 / (1 + run.measured["strain"])
    return ex.tree, E_true


def test_extracted_cayley_truth_passes_and_twenty_percent_off_fails(cayley_extracted):
    tree, E_true = cayley_extracted
    truth = jumpcheck.check(tree, expect={"P": [0, 0, 0], "E": E_true}).cases[0]
    assert truth.check("momentum").status == Status.PASS
    assert truth.check("energy").status == Status.PASS
    for off in (1.2, 0.8, 1.5):
        case = jumpcheck.check(tree, expect={"P": [0, 0, 0], "E": off * E_true}).cases[0]
        assert case.check("energy").status == Status.FAIL, off
    d = truth.check("energy").to_dict()
    # mu v³ with the strained density, the scale of the derivation
    assert d["scale"] == pytest.approx(2 * E_true, rel=0.02)
    assert d["tau"] == pytest.approx(0.05 * d["scale"], rel=1e-9)
    assert d["tau_pass"] <= d["tau"]
    assert d["u"] == pytest.approx(math.hypot(d["u_stat"], d["u_sys"]), rel=1e-12)
    assert d["tau_pass"] == pytest.approx(d["deviation"] + 3 * d["u"], rel=1e-12)
    assert "frames_beyond" in d and "p_value" in d
    E = truth.to_dict()["supplies"]["E"]
    assert E["u_stat"] == E["stderr"] and E["u_sys"] > 0
    assert E["u"] == pytest.approx(math.hypot(E["u_stat"], E["u_sys"]))


def test_the_strict_per_frame_rule_stays_available(cayley_extracted):
    tree, E_true = cayley_extracted
    default = jumpcheck.check(tree, expect={"E": E_true}).cases[0].check("energy")
    strict = jumpcheck.check(tree, expect={"E": E_true}, over="sample").cases[0].check("energy")
    assert default.measurement is not None and "tau_pass" in default.measurement
    assert strict.measurement is None or "tau_pass" not in strict.measurement
    assert strict.worst_sample is not None


def test_rtol_sets_the_record_checks_too(cayley_extracted):
    tree, _ = cayley_extracted
    loose = jumpcheck.check(tree, rtol=0.5).cases[0].check("bulk_momentum")
    tight = jumpcheck.check(tree, rtol=1e-6).cases[0].check("bulk_momentum")
    assert loose.rtol == 0.5 and tight.rtol == 1e-6
    assert jumpcheck.check(tree).cases[0].check("bulk_momentum").rtol == 0.05


def test_worst_is_a_frame_of_the_fields():
    run = chains.kink(frames=160)
    tree = jumpcheck.extract(run.tree, {"frames": "40:150"}).tree
    report = jumpcheck.check(tree, over="sample", rtol=1e-12)
    case = report.cases[0]
    frames = tree["extraction"]["frame_index"]
    d = case.to_dict()
    for c in d["checks"]:
        if c["applicable"] and c.get("worst_sample") is not None:
            assert c["worst_frame"] == frames[c["worst_sample"]]
            assert c["worst_frame"] >= 40
    text = str(report)
    assert "frame " in text


def test_position_of_a_front_at_the_origin_is_judged():
    """Cause 6: a front at X = 0 left position with no tolerance (its scale was |X|)."""
    run = chains.kink(frames=120)
    tree = copy.deepcopy(run.tree)
    X = np.asarray(tree["fields"]["X"], float)
    ex = jumpcheck.extract(tree).tree
    mid = len(ex["jump"]["s0_dot"]) // 2
    X0 = 0.5 * (np.asarray(ex["plus"]["X"])[mid] + np.asarray(ex["minus"]["X"])[mid])
    tree["fields"]["X"] = (X - X0).tolist()
    shifted = jumpcheck.extract(tree).tree
    assert shifted["extraction"]["resolution"]["h"] == pytest.approx(
        float(np.median(np.diff(np.asarray(tree["fields"]["s"], float))))
    )
    a = jumpcheck.check(ex).cases[0].check("position")
    b = jumpcheck.check(shifted).cases[0].check("position")
    assert a.status == b.status == Status.PASS
