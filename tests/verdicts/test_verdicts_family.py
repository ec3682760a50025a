"""Verdicts on simulation output (docs/reference/spec.md §9), shown on a family of simulated chains and on MuJoCo.

The new scenarios first, as physics against their continuum answers: a chain
falling onto a table (jumpcheck.exact.chains.fall: F_ext = μv² up, E = 0,
A = ½μv³ with the table as agent) and a chain laid onto a moving belt
(laydown: P = −μv²(e_belt + e_up), E = 0, A = μv³ with the belt as agent,
derived here with sympy from the brackets of docs/reference/spec.md §2.1 and §3).

Then the verdicts, on the fast subset of jumpcheck.exact.family (QUICK) and
on a MuJoCo kink (with the recorder's track, and tracked by jumpcheck) and a
MuJoCo fall, simulated here: with the truth declared no check fails, in the
default mode and over the record; E declared 50 % off (of its value, or of
its physical scale where it is zero: see jumpcheck.exact.family) never
passes; at least 75 % of the subset is decisive (truth passes, 20 % off
fails).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

import jumpcheck
from jumpcheck.exact.chains import Chain, fall, laydown
from jumpcheck.exact.family import MODES, QUICK, by_name, judge, physical_scales
from jumpcheck.extraction import Settings

# -- the new scenarios, against their continuum answers ----------------------------------------


@pytest.fixture(scope="module")
def falling():
    run = fall(Chain(100, 1.0, 1.0, stiffness=300.0, damping=1.0), frames=120, seed=31)
    return run, jumpcheck.extract(run.tree)


@pytest.fixture(scope="module")
def laid():
    run = laydown(Chain(100, 1.0, 1.0, stiffness=300.0, damping=1.0), belt=1.5, frames=120, seed=32)
    return run, jumpcheck.extract(run.tree)


def _kinetic_rate(run, velocity):
    """The run's own energy balance: the kinetic energy lost per unit time in the frame moving at
    ``velocity`` (the document's frame is rotated: so is the velocity), by a line over the record."""
    f = run.tree["fields"]
    h = np.diff(f["s"])
    relative = f["X_t"] - velocity
    v2 = np.sum(relative**2, axis=2)
    # the nodes' masses: mu h, half at the ends
    mass = run.tree["params"]["mu"] * 0.5 * (np.pad(h, (0, 1)) + np.pad(h, (1, 0)))
    kinetic = 0.5 * v2 @ mass
    return -np.polyfit(f["t"], kinetic, 1)[0]


def test_the_fall_lands_a_free_chain_on_a_resting_pile(falling):
    run, _ = falling
    f = run.tree["fields"]
    mu, v = 1.0, 1.0
    s0 = run.tree["track"]["s0"]
    assert np.polyfit(f["t"], s0, 1)[0] == pytest.approx(-v, rel=1e-3)
    air = f["s"][None, :] < s0[:, None] - 0.02
    pile = f["s"][None, :] > s0[:, None] + 0.05
    up = -run.answer["minus"]["X_s"][0]
    # the falling part: free, at v along the chain, no tension; the pile at rest
    np.testing.assert_allclose(f["X_t"][air], np.broadcast_to(-v * up, f["X_t"][air].shape), atol=1e-9)
    assert np.abs(f["sigma"]).max() < 1e-6 * mu * v**2
    assert np.abs(f["X_t"][pile]).max() < 1e-3 * v
    # the kinetic energy lost per unit time, the table the agent: ½μv³ (docs/reference/spec.md §3), to a landing in 75
    assert _kinetic_rate(run, 0.0) == pytest.approx(0.5 * mu * v**3, rel=0.015)


def test_the_fall_s_supplies_within_their_stated_uncertainty(falling):
    run, result = falling
    mu, v = 1.0, 1.0
    case = jumpcheck.check(result.tree, expect={"P": run.tree["supplies"]["P"], "E": 0.0}).cases[0]
    assert case.agent == "plus"  # the reservoir, by default
    F_ext, E, A, G = (case.supplies[name] for name in ("F_ext", "E", "A", "G"))
    up = -run.answer["minus"]["X_s"][0]
    # F_ext = +μv² upward within 3 standard errors and the per-frame δ, and 1e-6 of μv²
    for stats, expected, scale in (
        (F_ext, mu * v**2 * up, mu * v**2),
        (E, 0.0, 0.5 * mu * v**3),
        (A, 0.5 * mu * v**3, 0.5 * mu * v**3),
        (G, 0.5 * mu * v**2, 0.5 * mu * v**2),
    ):
        error = np.abs(np.asarray(stats.mean) - expected)
        assert np.all(error <= 3 * np.asarray(stats.stderr) + 3 * np.asarray(stats.uncertainty)), stats.name
        assert np.all(error < 1e-6 * scale), stats.name
    assert np.dot(F_ext.mean, up) == pytest.approx(mu * v**2, rel=1e-6)


def test_the_laydown_answer_from_the_brackets():
    """P, E, W, A(belt), G and D of the lay-down, from docs/reference/spec.md §2.1 and §3 with sympy, against the
    closed forms of jumpcheck.exact.chains.laydown (belt along x, up along z, s0_dot = −v)."""
    U, v, mu = sp.symbols("U v mu", positive=True)
    s0_dot = -v
    X_s = {"plus": sp.Matrix([1, 0, 0]), "minus": sp.Matrix([0, 0, -1])}
    X_t = {"plus": sp.Matrix([U, 0, 0]), "minus": sp.Matrix([U - v, 0, -v])}
    sigma = {"plus": 0, "minus": 0}
    # compatibility: the landing point moves with w = X_t + s0_dot X_s on both sides
    w = X_t["plus"] + s0_dot * X_s["plus"]
    assert sp.simplify(w - (X_t["minus"] + s0_dot * X_s["minus"])) == sp.zeros(3, 1)

    def jump(f):
        return f("plus") - f("minus")

    P = jump(lambda k: sigma[k] * X_s[k] + mu * s0_dot * X_t[k])
    mean_velocity = (X_t["plus"] + X_t["minus"]) / 2
    E = jump(lambda k: sigma[k] * X_s[k].dot(X_t[k]) + mu * s0_dot * X_t[k].dot(X_t[k]) / 2) - P.dot(
        mean_velocity
    )
    W = E + P.dot(mean_velocity)
    A = W - P.dot(sp.Matrix([U, 0, 0]))
    assert sp.simplify(P - (-mu * v**2 * sp.Matrix([1, 0, 1]))) == sp.zeros(3, 1)
    assert sp.simplify(E) == 0
    assert sp.simplify(W + mu * v**2 * (U - v)) == 0
    assert sp.simplify(A - mu * v**3) == 0
    assert sp.simplify(A / v - mu * v**2) == 0  # G = A / |s0_dot|
    assert sp.simplify(W - P.dot(w)) == 0  # D = A(w)
    # the physical scales of docs/reference/spec.md §9: |[[X_t]]| = √2 v
    dv = sp.sqrt(jump(lambda k: X_t[k]).dot(jump(lambda k: X_t[k])))
    assert sp.simplify(mu * v * dv - sp.sqrt(2) * mu * v**2) == 0
    assert sp.simplify(mu * v * dv**2 / 2 - mu * v**3) == 0
    run = laydown(Chain(40, 0.4, 1.0, stiffness=100.0), belt=1.5, frames=20, landed=10, seed=1)
    along, up = run.answer["plus"]["X_s"][0], -run.answer["minus"]["X_s"][0]
    numbers = {U: 1.5, v: 1.0, mu: 1.0}
    np.testing.assert_allclose(
        run.answer["P"][0], float(P[0].subs(numbers)) * along + float(P[2].subs(numbers)) * up
    )
    assert run.answer["A"][0] == pytest.approx(float(A.subs(numbers)))
    assert physical_scales(run.answer, 1.0) == pytest.approx((np.sqrt(2.0), 1.0))


def test_the_laydown_lays_the_chain_out_on_the_belt(laid):
    run, _ = laid
    f = run.tree["fields"]
    v, belt, mu = 1.0, 1.5, 1.0
    s0 = run.tree["track"]["s0"]
    assert np.polyfit(f["t"], s0, 1)[0] == pytest.approx(-v, rel=1e-3)
    along = run.answer["plus"]["X_s"][0]
    far = f["s"][None, :] > s0[:, None] + 0.2
    air = f["s"][None, :] < s0[:, None] - 0.02
    np.testing.assert_allclose(f["X_t"][far], np.broadcast_to(belt * along, f["X_t"][far].shape), atol=1e-6)
    np.testing.assert_allclose(
        f["X_t"][air], np.broadcast_to(run.answer["minus"]["X_t"][0], f["X_t"][air].shape), atol=1e-9
    )
    # laid out straight along the belt at the links' length, and free of tension there: each landing
    # sends a pulse of tension a few links along the belt, and the grip holds it
    links = np.diff(f["X"], axis=1)
    beyond = f["s_sigma"][None, :] > s0[:, None] + 0.2
    np.testing.assert_allclose(links[beyond] / 0.01, np.broadcast_to(along, links[beyond].shape), atol=1e-4)
    near = (f["s_sigma"][None, :] > s0[:, None]) & (f["s_sigma"][None, :] < s0[:, None] + 0.03)
    assert f["sigma"][near].max() > 1.0 * mu * v**2
    assert np.abs(f["sigma"][beyond]).max() < 1e-3 * mu * v**2
    # the kinetic energy lost per unit time in the belt's frame: A = μv³
    assert _kinetic_rate(run, belt * along) == pytest.approx(mu * v**3, rel=0.015)


def test_the_laydown_s_supplies_within_their_stated_uncertainty(laid):
    run, result = laid
    mu, v = 1.0, 1.0
    case = jumpcheck.check(
        result.tree, expect={"P": run.tree["supplies"]["P"], "E": 0.0}, agent="plus"
    ).cases[0]
    P, E, A, G = (case.supplies[name] for name in ("P", "E", "A", "G"))
    for stats, expected, scale in (
        (P, run.answer["P"][0], mu * v**2),
        (E, 0.0, mu * v**3),
        (A, mu * v**3, mu * v**3),
        (G, mu * v**2, mu * v**2),
    ):
        error = np.abs(np.asarray(stats.mean) - expected)
        assert np.all(error <= 3 * np.asarray(stats.stderr) + 3 * np.asarray(stats.uncertainty)), stats.name
        assert np.all(error < 1e-3 * scale), stats.name


def test_the_landings_are_seeded_and_have_no_joints():
    chain = Chain(40, 0.4, 1.0, stiffness=100.0)
    a, b, c = (laydown(chain, frames=20, landed=10, fraction=0.1, seed=s, noise=1e-3) for s in (4, 4, 5))
    np.testing.assert_array_equal(a.tree["fields"]["X"], b.tree["fields"]["X"])
    assert not np.array_equal(a.tree["fields"]["X"], c.tree["fields"]["X"])
    with pytest.raises(ValueError, match="bending"):
        fall(Chain(40, 0.4, 1.0, bending=0.1), frames=20, landed=10)
    with pytest.raises(ValueError, match="landed"):
        fall(chain, frames=20, landed=40)


# -- verdicts on the family's fast subset ----------------------------------------------------------


@functools.cache
def _row(name):
    return judge(by_name(name))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", QUICK)
def test_the_truth_never_fails(name, mode):
    row = _row(name)
    assert row["truth_fails"][mode] == [], row["verdicts"][mode]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", QUICK)
def test_E_half_off_never_passes(name, mode):
    assert _row(name)["verdicts"][mode][0.5] != "pass"


def test_most_cases_are_decisive():
    """Truth passes and 20 % off fails, in the default mode, in at least 75 % of the subset."""
    rows = [_row(name) for name in QUICK]
    decisive = [r["case"] for r in rows if r["decisive"]]
    assert len(decisive) >= 0.75 * len(rows), {r["case"]: r["verdicts"]["default"] for r in rows}


# -- MuJoCo: a kink and a fall, simulated here ---------------------------------------------------------


def _mujoco():
    pytest.importorskip("mujoco", reason="mujoco is in the test extras")
    from tests.helpers import mujoco_chains

    return mujoco_chains


@pytest.fixture(scope="module")
def mujoco_kink():
    """The recorder's kink (tests/helpers/mujoco_chains.py), extracted with the defaults on its clean
    frames (the kink more than 15 links from both ends): P = 0, E = 0."""
    chains = _mujoco()
    run = chains.kink_run()
    first, last = run.info["clean"]
    result = jumpcheck.extract(run.tree, Settings(frames=slice(first, last + 1)))
    ideal = run.info["ideal"]
    T, c, theta, mu = ideal["tension"], ideal["kink_speed"], ideal["theta"], chains.MU
    # the physical scale of E (docs/reference/spec.md §9): the moving side's velocity is the jump of X_t
    jump = np.hypot(c * (1 - np.cos(theta)), run.info["u"])
    scale_E = T * np.cos(theta / 2) * jump + 0.5 * mu * c * jump**2
    return result, {"P": [0.0, 0.0, 0.0], "E": 0.0}, scale_E


@pytest.fixture(scope="module")
def mujoco_kink_tracked(mujoco_kink):
    """The same kink without the recorder's track: jumpcheck tracks it (docs/reference/spec.md §9, a robust track)."""
    run = _mujoco().kink_run()
    first, last = run.info["clean"]
    tree = {key: value for key, value in run.tree.items() if key != "track"}
    result = jumpcheck.extract(tree, Settings(frames=slice(first, last + 1)))
    assert result.info["track"]["method"].startswith("tracked")
    return result, *mujoco_kink[1:]


@pytest.fixture(scope="module")
def mujoco_fall():
    """The recorder's fall onto a plane, from frame 12 (a pile has formed): F_ext = μv² up the chain."""
    chains = _mujoco()
    run = chains.landing_run()
    result = jumpcheck.extract(run.tree, Settings(frames=slice(12, None)))
    v = run.info["v"]
    force = chains.MU * v**2
    return result, {"P": [0.0, 0.0, -force], "E": 0.0}, 0.5 * chains.MU * v**3


@pytest.mark.simulators
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("which", ["mujoco_kink", "mujoco_kink_tracked", "mujoco_fall"])
def test_mujoco_truth_never_fails_and_half_off_never_passes(which, mode, request):
    result, truth, scale_E = request.getfixturevalue(which)
    over = {} if mode == "default" else {"over": mode}
    case = jumpcheck.check(result.tree, expect=truth, **over).cases[0]
    assert [c.id for c in case.checks if c.status.value == "fail"] == [], str(case)
    off = jumpcheck.check(result.tree, expect={**truth, "E": 0.5 * scale_E}, **over).cases[0]
    assert off.check("energy").status.value != "pass"
