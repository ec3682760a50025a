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

from .elastica_states import adhesion_tree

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
        "inextensibility",
        "inextensibility_derivatives",
        "mass",
        "momentum",
        "torque",
        "energy",
        "energy_smooth",
    ]
    labels = {c.id: c.equation for c in Elastica.checks}
    assert labels["momentum"] == "momentumjumpelastica"
    assert labels["torque"] == "momentumjumpelasticatorque"
    assert labels["energy"] == "energyjumpelastica"
    assert labels["energy_smooth"] == "energyjumpelasticasmooth"


# --- the adhesion anchor (SPEC §3) -------------------------------------------------------


def test_adhesion_anchor_by_hand():
    """B = 2, κ = 0.5, s0_dot = ±0.3: E = ½Bκ² s0_dot = ±0.075, G = ±½Bκ² = ±0.25, R = Bκ n."""
    case = _case(adhesion_tree())
    assert case.passed and case.exit_code == 0
    assert _statuses(case)["torque"] == "pass"
    assert case.declared["E_matches"] == "E"
    sup = case.supplies
    np.testing.assert_allclose(sup["E"].values, [0.075, -0.075], rtol=1e-15)
    np.testing.assert_allclose(sup["G"].values, [0.25, -0.25], rtol=1e-15)
    np.testing.assert_allclose(sup["R"].values, [[0, 1, 0], [0, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(sup["P"].values, [[0.5, 0, 0], [0.5, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(sup["F_ext"].values, [[-0.5, 0, 0], [-0.5, 0, 0]], atol=1e-15)


def test_adhesion_with_the_wrong_sign_of_E_fails():
    case = _case(adhesion_tree(**{"supplies.E": [-0.075, 0.075]}))
    assert _statuses(case)["energy"] == "fail"
    assert case.declared["E_matches"] == "neither"


def test_adhesion_sample_reproduces_the_anchor():
    tree = SAMPLES["elastica-adhesion"].build()
    case = _case(tree)
    assert case.passed
    B = exact.B_BEND
    s0_dot = np.asarray(tree["jump"]["s0_dot"])
    X_ss = np.asarray(tree["plus"]["X_ss"])
    kappa = _norm(X_ss)
    n = np.column_stack([X_ss / kappa[:, None], np.zeros(len(kappa))])
    assert (s0_dot > 0).any() and (s0_dot < 0).any()
    np.testing.assert_allclose(case.supplies["E"].values, 0.5 * B * kappa**2 * s0_dot, rtol=1e-13)
    np.testing.assert_allclose(np.abs(case.supplies["G"].values), 0.5 * B * kappa**2, rtol=1e-13)
    np.testing.assert_allclose(case.supplies["R"].values, B * kappa[:, None] * n, atol=1e-14)


def test_rolling_contact_has_the_opposite_sign():
    """The same contact geometry with the free material turning as it is laid down
    (X_ts+ = -s0_dot X_ss+) has E = -½(B - M s0_dot²)κ² s0_dot."""
    tree = SAMPLES["elastica-rolling"].build()
    case = _case(tree)
    assert case.passed
    c = np.asarray(tree["jump"]["s0_dot"])
    kappa = _norm(tree["plus"]["X_ss"])
    stiffness = exact.B_BEND - exact.M_ROT * c**2
    E = case.supplies["E"].values
    np.testing.assert_allclose(E, -0.5 * stiffness * kappa**2 * c, rtol=1e-13)
    assert (E * c < 0).all()
    # the tangent stays continuous as the contact moves; in the state at rest it does not
    assert _norm(_turning_jump(tree)).max() < 1e-14
    assert _norm(_turning_jump(SAMPLES["elastica-adhesion"].build())).min() > 0.05


def _turning_jump(tree):
    """``[[X_ts + s0_dot X_ss]]``, the rate at which the tangent jump [[X_s]] grows."""
    c = np.asarray(tree["jump"]["s0_dot"])[:, None]
    plus, minus = (
        np.asarray(tree[side]["X_ts"]) + c * np.asarray(tree[side]["X_ss"])
        for side in ("plus", "minus")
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
    assert _case(adhesion_tree(), expect={"R": 0}).check("torque").status == "fail"
    tree = adhesion_tree(**{"params.B": 0.0, "supplies.P": [0, 0], "supplies.E": 0.0})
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
    assert set(galilean.max_change) == {"P", "E", "D", "R"}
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
    assert [s.expect for s in ELASTICA_SAMPLES].count(1) == 1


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
    """Even the failing sample keeps |X_s| = 1 and X_s·X_ss = X_s·X_ts = 0."""
    state = _state(sample.build())
    for side in (state.plus, state.minus):
        np.testing.assert_allclose(_norm(side.X_s), 1.0, rtol=1e-15)
        assert np.abs(np.sum(side.X_s * side.X_ss, axis=1)).max() < 1e-14
        assert np.abs(np.sum(side.X_s * side.X_ts, axis=1)).max() < 1e-14
        # the identity the check does not cover: ∂s(X_s·X_ss) = X_ss·X_ss + X_s·X_sss = 0
        curl = np.sum(side.X_ss * side.X_ss + side.X_s * side.X_sss, axis=1)
        assert np.abs(curl).max() < 1e-13
