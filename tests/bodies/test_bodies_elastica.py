"""The elastica through the engine: the adhesion anchor, the smooth-tangent form,
declared supplies, invariance, and the exact samples."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import jumpcheck
from jumpcheck.bodies import BODIES
from jumpcheck.bodies._base import boost, rotate
from jumpcheck.bodies.elastica import KINKED, Elastica
from jumpcheck.documents import parse
from jumpcheck.exact import SAMPLES
from jumpcheck.exact import elastica as exact
from jumpcheck.invariance import proper_rotation
from jumpcheck.writers import write_tree
from tests.helpers import edited
from tests.helpers.elastica_states import rolling_tree

ELASTICA_SAMPLES = [s for s in SAMPLES.values() if s.name.startswith("elastica-")]


def _case(tree, **kwargs):
    return jumpcheck.check(tree, per_sample=True, **kwargs).cases[0]


def _statuses(case) -> dict[str, str]:
    return {c.id: c.status for c in case.checks}


def _state(tree):
    return Elastica.state(parse(tree))


def _norm(v):
    return np.linalg.norm(v, axis=-1)


def test_registered_with_the_checks_of_spec_2_3():
    assert BODIES["elastica"] is Elastica
    assert [c.id for c in Elastica.checks] == [
        "position",
        "velocity_compatibility",
        "acceleration_compatibility",
        "inextensibility",
        "inextensibility_derivatives",
        "tangent_rate_compatibility",
        "mass",
        "momentum",
        "torque",
        "energy",
        "energy_smooth",
        "bulk_momentum",
        "dissipation",
    ]
    labels = {c.id: c.equation for c in Elastica.checks}
    assert labels["momentum"] == "momentumjumpelastica"
    assert labels["torque"] == "momentumjumpelasticatorque"
    assert labels["energy"] == "energyjumpelastica"
    assert labels["energy_smooth"] == "energyjumpelasticasmooth"


# --- the adhesion anchor: a contact rolling along a substrate (docs/reference/spec.md §3) ---------------------


def test_rolling_anchor_by_hand():
    """B = 2, M = 0.01, κ = 0.5, c = ±0.3: E = -½(B - Mc²)κ² c = ∓0.07496625,
    G = E / |c|, R = (B - Mc²)κ n = 0.99955 e_y, P = (B - Mc²)κ² X_s = 0.499775 e_x."""
    case = _case(rolling_tree())
    assert case.passed and case.exit_code == 0
    assert _statuses(case)["torque"] == "pass"
    assert _statuses(case)["tangent_rate_compatibility"] == "pass"
    assert case.declared["E_matches"] == "E"
    sup = case.supplies
    np.testing.assert_allclose(sup["E"].values, [-0.07496625, 0.07496625], rtol=1e-14)
    np.testing.assert_allclose(sup["G"].values, [-0.2498875, 0.2498875], rtol=1e-14)
    np.testing.assert_allclose(sup["R"].values, [[0, 0.99955, 0]] * 2, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(sup["P"].values, [[0.499775, 0, 0]] * 2, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(sup["F_ext"].values, [[-0.499775, 0, 0]] * 2, rtol=1e-14, atol=1e-16)
    # at M = 0 the release rate is the contact-curvature condition of adhesion, |G| = ½ B κ²
    still = _case(rolling_tree(**{"params.M": 0.0, "supplies": None}))
    np.testing.assert_allclose(np.abs(still.supplies["G"].values), 0.5 * 2.0 * 0.25, rtol=1e-15)


def test_rolling_with_the_sign_of_the_state_at_rest_fails():
    case = _case(rolling_tree(**{"supplies.E": [0.075, -0.075]}))
    assert _statuses(case)["energy"] == "fail"
    assert case.declared["E_matches"] == "neither"


def test_a_contact_moving_while_both_sides_rest_is_inadmissible():
    """The former adhesion anchor: both sides at rest with X_ts = 0 while the contact moves.
    [[X_ts + s0_dot X_ss]] = -s0_dot κ n, so tangent_rate_compatibility fails by |s0_dot| κ."""
    at_rest = rolling_tree(**{"plus.X_ts": [0, 0], "plus.X_tts": [0, 0], "supplies": None})
    check = _case(at_rest).check("tangent_rate_compatibility")
    assert check.status == "fail"
    assert check.max_residual == pytest.approx(0.3 * 0.5, rel=1e-15)
    assert check.max_scaled_residual == pytest.approx(1.0)  # nothing on the other side to cancel it
    tree = SAMPLES["elastica-bad-static-contact"].build()
    case = _case(tree)
    kappa = _norm(tree["plus"]["X_ss"])
    c = np.abs(tree["jump"]["s0_dot"])
    assert case.check("tangent_rate_compatibility").max_residual == pytest.approx(
        (c * kappa).max(), rel=1e-14
    )
    assert [v.id for v in case.checks if v.status == "fail"] == ["tangent_rate_compatibility"]


def test_a_drum_peel_without_the_drums_spin_fails():
    """Tape wound on a drum of radius r (curvature κ = 1/r) spinning at Ω, peeled off straight
    at the drum's tangent: the wound material rotates with the drum, X_t- = Ω r t and
    X_ts- = Ω n (the tangent turns at the drum's rate), while the straight arm moves along
    itself. Leaving the spin out (X_ts- = 0) fails tangent_rate_compatibility by |Ω - c κ|."""
    r, Omega, mu, B = 0.5, 2.0, 0.1, 0.3
    c = Omega * r  # the contact stays put in space: material leaves the drum at the peel speed
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "elastica",
        "name": "drum peel",
        "params": {"mu": mu, "M": 0.0, "B": B},
        # minus: on the drum (s < s0), plus: the free straight arm; material moves to +s: s0_dot = -c
        "jump": {"s0_dot": -c},
        "minus": {
            "X": [0, 0],
            "X_s": [1, 0],
            "X_ss": [0, 1 / r],
            "X_sss": [-1 / r**2, 0],
            "X_t": [c, 0],
            "X_ts": [0, Omega],
            "X_tts": [-(Omega**2), 0],
            "sigma": 1.0,
        },
        "plus": {
            "X": [0, 0],
            "X_s": [1, 0],
            "X_ss": [0, 0],
            "X_sss": [0, 0],
            "X_t": [c, 0],
            "X_ts": [0, 0],
            "X_tts": [0, 0],
            "sigma": 1.0 + 0.5 * B / r**2,
        },
    }
    case = _case(tree)
    assert case.check("tangent_rate_compatibility").status == "pass"
    assert case.check("inextensibility_derivatives").status == "pass"
    spin_left_out = edited(tree, **{"minus.X_ts": [0, 0], "minus.X_tts": [0, 0]})
    bad = _case(spin_left_out).check("tangent_rate_compatibility")
    assert bad.status == "fail" and bad.max_residual == pytest.approx(Omega, rel=1e-15)
    # and the energy it would report has the other sign
    E, E_bad = case.supplies["E"].mean, _case(spin_left_out).supplies["E"].mean
    assert E * E_bad < 0


def test_rolling_contact_sample_reproduces_the_anchor():
    """The sample, with its substrate as the agent, in random orientations of E³."""
    tree = SAMPLES["elastica-rolling"].build()
    case = _case(tree)
    assert case.passed and case.agent == "minus"
    c = np.asarray(tree["jump"]["s0_dot"])
    kappa = _norm(tree["plus"]["X_ss"])
    stiffness = exact.B_BEND - exact.M_ROT * c**2
    E = case.supplies["E"].values
    np.testing.assert_allclose(E, -0.5 * stiffness * kappa**2 * c, rtol=1e-13)
    np.testing.assert_allclose(case.supplies["A"].values, E, rtol=1e-13)  # the substrate is at rest
    np.testing.assert_allclose(case.supplies["G"].values, E / np.abs(c), rtol=1e-13)
    assert (E * c < 0).all()
    # the tangent stays continuous as the contact moves; in the state at rest it does not
    assert _norm(_turning_jump(tree)).max() < 1e-14
    assert _norm(_turning_jump(SAMPLES["elastica-bad-static-contact"].build())).min() > 0.05


def _turning_jump(tree):
    """``[[X_ts + s0_dot X_ss]]``, the rate at which the tangent jump [[X_s]] grows."""
    c = np.asarray(tree["jump"]["s0_dot"])[:, None]
    plus, minus = (
        np.asarray(tree[side]["X_ts"]) + c * np.asarray(tree[side]["X_ss"]) for side in ("plus", "minus")
    )
    return plus - minus


# --- the smooth-tangent form (energyjumpelasticasmooth) ------------------------------------


def test_smooth_contact_agrees_with_the_general_form():
    case = _case(SAMPLES["elastica-smooth-contact"].build())
    smooth = case.check("energy_smooth")
    assert smooth.status == "pass"
    assert smooth.max_scaled_residual < 1e-14
    assert smooth.max_residual < 1e-13
    assert case.passed


def test_smooth_form_does_not_apply_at_a_kink():
    case = _case(SAMPLES["elastica-kink"].build())
    smooth = case.check("energy_smooth")
    assert (smooth.status, smooth.reason) == ("n/a", KINKED)
    assert smooth.passed


def _turn_tangent(tree, eps):
    """Tilt X_s+ by ``eps`` (radians) in its plane, keeping it a unit vector."""
    X_s = np.asarray(tree["plus"]["X_s"])
    n = np.asarray(tree["plus"]["X_ss"]) / _norm(tree["plus"]["X_ss"])[:, None]
    tree["plus"]["X_s"] = np.cos(eps) * X_s + np.sin(eps) * n
    return tree


@pytest.mark.parametrize(("eps", "status"), [(1e-7, "n/a"), (1e-13, "pass")])
def test_continuity_of_the_tangent_is_judged_with_the_default_tolerances(eps, status):
    tree = _turn_tangent(SAMPLES["elastica-smooth-contact"].build(), eps)
    assert _case(tree).check("energy_smooth").status == status


def test_smooth_form_fails_when_the_velocity_jumps():
    tree = SAMPLES["elastica-smooth-contact"].build()
    tree["plus"]["X_t"] = tree["plus"]["X_t"] + 1e-3
    statuses = _statuses(_case(tree))
    assert statuses["velocity_compatibility"] == "fail"
    assert statuses["energy_smooth"] == "fail"


def test_smooth_form_fails_when_mass_is_not_conserved():
    tree = SAMPLES["elastica-smooth-contact"].build()
    tree["plus"]["mu"], tree["minus"]["mu"] = exact.MU, 1.5 * exact.MU
    case = _case(tree)
    statuses = _statuses(case)
    assert statuses["mass"] == "fail"
    assert statuses["energy_smooth"] == "fail"
    galilean = case.invariance["galilean"]
    assert not galilean.passed
    assert "mass is not conserved" in galilean.reason


def test_one_kink_anywhere_makes_the_smooth_form_not_apply():
    """Applicability is per case, whatever the chunking."""
    smooth = SAMPLES["elastica-smooth-contact"].build()
    kinked = SAMPLES["elastica-kink"].build()
    tree = {k: v for k, v in smooth.items() if k != "supplies"}
    reps = 2048 // len(smooth["jump"]["s0_dot"])

    def tiled(block, key):
        return np.concatenate([np.asarray(block[key])] * reps)

    tree["jump"] = {"s0_dot": tiled(smooth["jump"], "s0_dot")}
    for side in ("plus", "minus"):
        tree[side] = {key: tiled(smooth[side], key) for key in smooth[side]}
        for key in tree[side]:
            tree[side][key][2000] = np.asarray(kinked[side][key])[0]
    tree["jump"]["s0_dot"][2000] = kinked["jump"]["s0_dot"][0]
    for chunk_size in (1024, 4096):
        case = _case(tree, chunk_size=chunk_size)
        assert case.check("energy_smooth").status == "n/a"
        assert _statuses(case)["velocity_compatibility"] == "pass"
    for side in ("plus", "minus"):
        for key in tree[side]:
            tree[side][key][2000] = tree[side][key][0]
    tree["jump"]["s0_dot"][2000] = tree["jump"]["s0_dot"][0]
    assert _case(tree, chunk_size=1024).check("energy_smooth").status == "pass"


# --- declared supplies ----------------------------------------------------------------------


def test_declared_torque_is_checked():
    tree = SAMPLES["elastica-kink"].build()
    assert _statuses(_case(tree))["torque"] == "pass"
    tree["supplies"]["R"] = 1.001 * tree["supplies"]["R"]
    statuses = _statuses(_case(tree))
    assert statuses["torque"] == "fail"
    assert statuses["momentum"] == statuses["energy"] == "pass"
    del tree["supplies"]["R"]
    torque = _case(tree).check("torque")
    assert torque.status == "n/a" and "no R declared" in torque.reason


def test_expected_torque_from_options():
    assert _case(rolling_tree(), expect={"R": 0}).check("torque").status == "fail"
    tree = rolling_tree(**{"params.B": 0.0, "params.M": 0.0, "supplies.P": [0, 0], "supplies.E": 0.0})
    case = _case(tree, expect={"R": 0})
    assert _statuses(case)["torque"] == "pass"
    assert case.passed


def test_kink_supplies_are_all_non_zero():
    case = _case(SAMPLES["elastica-kink"].build())
    for name in ("P", "R"):
        assert _norm(case.supplies[name].values).min() > 1e-3
    assert np.abs(case.supplies["E"].values).min() > 1e-4
    assert case.passed


def test_broken_inextensibility_is_caught():
    tree = SAMPLES["elastica-bad-inextensibility"].build()
    case = _case(tree)
    statuses = _statuses(case)
    assert statuses.pop("inextensibility_derivatives") == "fail"
    assert set(statuses.values()) <= {"pass", "n/a"}
    # without the centripetal term X_s·X_tts + X_ts·X_ts = |X_ts|²
    spin2 = max(_norm(tree[side]["X_ts"]).max() ** 2 for side in ("plus", "minus"))
    assert case.check("inextensibility_derivatives").max_residual == pytest.approx(spin2, rel=1e-12)


# --- invariance -----------------------------------------------------------------------------


def test_report_invariance_includes_the_torque():
    case = _case(SAMPLES["elastica-kink"].build(), boosts=[(3.0, -1.0, 2.0)])
    galilean, rotation = case.invariance["galilean"], case.invariance["rotation"]
    assert galilean.passed and rotation.passed
    assert set(galilean.max_change) == {"P", "E", "D", "A", "R"}
    assert "R" in rotation.max_change
    assert len(galilean.boosts) == 4
    assert max(galilean.max_change.values()) < 1e-12
    assert galilean.W_shift_error < 1e-12


def test_boost_moves_only_position_and_velocity():
    state = _state(SAMPLES["elastica-kink"].build())
    C = np.array([0.7, -1.3, 2.1])
    boosted = boost(state, C, state.t)
    for side, moved in ((state.plus, boosted.plus), (state.minus, boosted.minus)):
        np.testing.assert_array_equal(moved.X_t, side.X_t + C)
        np.testing.assert_array_equal(moved.X, side.X + state.t[:, None] * C)
        for name in ("X_s", "X_ss", "X_sss", "X_ts", "X_tts"):
            np.testing.assert_array_equal(getattr(moved, name), getattr(side, name))
    a = Elastica.evaluate(state).supplies()
    b = Elastica.evaluate(boosted).supplies()
    for name in ("P", "E", "R", "D"):
        np.testing.assert_allclose(b[name].value, a[name].value, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b["W"].value - a["W"].value, a["P"].value @ C, rtol=1e-12)
    assert np.abs(a["P"].value @ C).min() > 1e-3


def test_rotation_turns_P_and_R_and_keeps_scalars():
    state = _state(SAMPLES["elastica-smooth-contact"].build())
    Q = proper_rotation(7)
    a = Elastica.evaluate(state).supplies()
    b = Elastica.evaluate(rotate(state, Q)).supplies()
    for name in ("P", "R"):
        np.testing.assert_allclose(b[name].value, a[name].value @ Q.T, atol=1e-13)
    for name in ("E", "W", "D"):
        np.testing.assert_allclose(b[name].value, a[name].value, rtol=1e-12, atol=1e-13)


def test_boosting_without_conserved_mass_changes_P():
    state = _state(SAMPLES["elastica-kink"].build())
    state = dataclasses.replace(state, minus=dataclasses.replace(state.minus, mu=2 * state.plus.mu))
    C = np.array([1.0, 0.0, 0.0])
    a = Elastica.evaluate(state).supplies()["P"].value
    b = Elastica.evaluate(boost(state, C, state.t)).supplies()["P"].value
    # P changes by [[mu]] s0_dot C
    np.testing.assert_allclose(b - a, ((-state.plus.mu) * state.s0_dot)[:, None] * C, atol=1e-13)


# --- the exact samples ----------------------------------------------------------------------


def test_samples_cover_both_formats_and_a_failure():
    assert {s.format for s in ELASTICA_SAMPLES} == {"json", "npz"}
    failing = {s.name for s in ELASTICA_SAMPLES if s.expect == 1}
    assert failing == {
        "elastica-bad-inextensibility",
        "elastica-bad-static-contact",
        "elastica-bad-curvature-derivative",
    }


@pytest.mark.parametrize("sample", ELASTICA_SAMPLES, ids=lambda s: s.name)
def test_sample_outcome_from_its_file(sample, tmp_path):
    tree = sample.build()
    assert jumpcheck.check(tree).exit_code == sample.expect
    path = tmp_path / sample.filename
    write_tree(tree, path)
    report = jumpcheck.check(path)
    assert report.exit_code == sample.expect
    assert report.cases[0].body == "elastica"
    assert report.cases[0].n_samples == exact.N


@pytest.mark.parametrize("sample", ELASTICA_SAMPLES, ids=lambda s: s.name)
def test_sample_states_are_inextensible_motions(sample):
    """Even the failing samples keep |X_s| = 1 and X_s·X_ss = X_s·X_ts = 0, and all but the one
    built to break it keep ∂s(X_s·X_ss) = X_ss·X_ss + X_s·X_sss = 0 (there it is κ² = |X_ss|²)."""
    state = _state(sample.build())
    for side in (state.plus, state.minus):
        np.testing.assert_allclose(_norm(side.X_s), 1.0, rtol=1e-15)
        assert np.abs(np.sum(side.X_s * side.X_ss, axis=1)).max() < 1e-14
        assert np.abs(np.sum(side.X_s * side.X_ts, axis=1)).max() < 1e-14
        curl = np.sum(side.X_ss * side.X_ss + side.X_s * side.X_sss, axis=1)
        if sample.name == "elastica-bad-curvature-derivative":
            np.testing.assert_allclose(curl, _norm(side.X_ss) ** 2, rtol=1e-13)
        else:
            assert np.abs(curl).max() < 1e-13
