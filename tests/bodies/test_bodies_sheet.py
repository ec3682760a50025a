"""The sheet body end to end: exact solutions, invariances, orientation, totals, bad input."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import jumpcheck
from jumpcheck.bodies import BODIES
from jumpcheck.bodies.sheet import Sheet
from jumpcheck.documents import parse
from jumpcheck.exact import SAMPLES
from jumpcheck.exact import sheet as ex
from jumpcheck.kernels import sheet as k
from jumpcheck.writers import write_tree
from tests.helpers.sheets import random_tree

SETTINGS = settings(max_examples=20, derandomize=True, deadline=None, database=None)
SEEDS = st.integers(0, 2**32 - 1)
SHEET_SAMPLES = [
    s for s in SAMPLES.values() if s.name.startswith("sheet-") and not s.name.startswith("sheet-tip-")
]
#: the two-sided exact samples (the free edge, a void side, is tested in bodies/test_bodies_free_ends.py)
EXACT = [s for s in SHEET_SAMPLES if s.expect == 0 and not s.build()["plus"].get("void")]

SPEC_ORDER = [
    "position",
    "curve_tangent",
    "curve_curvature",
    "curve_metric",
    "velocity_compatibility",
    "acceleration_compatibility",
    "velocity_compatibility_normal",
    "boundary_velocity",
    "geodesic_curvature",
    "metric",
    "mass",
    "momentum",
    "energy",
    "dissipation",
]


def _supplies(tree):
    return Sheet.evaluate(Sheet.state(parse(tree, "case.json")), checks=False).supplies()


def _case(tree, **options):
    report = jumpcheck.check(tree, **options)
    (case,) = report.cases
    return case


def _swap_sides(tree):
    out = dict(tree)
    out["plus"], out["minus"] = tree["minus"], tree["plus"]
    return out


def _random_exact(seed):
    """A random steady or semi-quiescent configuration on a random geometry, in random
    smooth coordinates and a random place."""
    rng = np.random.default_rng(seed)
    n = 6
    geometry = rng.integers(3)
    if geometry == 0:
        line = ex.fold_line(n, rng.uniform(0.2, 3.0), with_X_ll=True, h=rng.uniform(0.3, 2))
    elif geometry == 1:
        line = ex.plane_cylinder_line(n, rng.uniform(0.2, 2), rng.uniform(0.2, 2.8))
    else:
        line = ex.helix_line(n, rng.uniform(0.2, 2), rng.uniform(-1, 1), rng.uniform(0.5, 2))
    speed = rng.uniform(0.3, 3.0) * rng.choice([-1.0, 1.0])
    motion = (ex.steady, ex.quiescent)[rng.integers(2)](line, speed)
    tree = ex.adapted_document("random", line, motion, rng)
    return ex.general(tree, line, rng), line


# -- the body and its registry ------------------------------------------------------------


def test_sheet_is_registered_with_the_spec_checks_in_order():
    assert BODIES["sheet"] is Sheet
    assert [c.id for c in Sheet.checks] == SPEC_ORDER
    labels = {c.id: c.equation for c in Sheet.checks}
    assert labels["momentum"] == "momentumjumpsurf"
    assert labels["energy"] == "energyjumpsurf"
    assert labels["boundary_velocity"] == "velocityprojtanjumpsurf, velocityprojnormjumpsurf"
    assert labels["velocity_compatibility_normal"] == "velocityjumpsurf2"


# -- exact solutions -----------------------------------------------------------------------


@pytest.mark.parametrize("sample", SHEET_SAMPLES, ids=lambda s: s.name)
def test_sample_gives_its_expected_exit_code(sample):
    assert jumpcheck.check(sample.build()).exit_code == sample.expect


@pytest.mark.parametrize("sample", EXACT, ids=lambda s: s.name)
def test_exact_solution_passes_every_check_and_invariance(sample):
    case = _case(sample.build())
    statuses = {c.id: c.status for c in case.checks}
    assert statuses["momentum"] == statuses["energy"] == "pass"  # declared, so compared
    assert all(s in ("pass", "n/a") for s in statuses.values()), statuses
    assert case.invariance["galilean"].passed and case.invariance["rotation"].passed
    assert case.declared["E_matches"] == "E"


@pytest.mark.parametrize("sample", EXACT, ids=lambda s: s.name)
def test_exact_solution_uses_general_coordinates(sample):
    """No sample can pass by assuming an orthonormal frame."""
    tree = sample.build()
    for label in ("plus", "minus"):
        a = k.metric(tree[label]["X_a"])
        assert np.linalg.norm(a - np.eye(2), axis=(1, 2)).min() > 0.1
        assert np.abs(a[:, 0, 1]).max() > 0.1
        assert np.ptp(a[:, 0, 1]) > 1e-2  # the change of coordinates is not linear
        assert np.abs(tree[label]["sigma"][:, 0, 1]).max() > 1e-2


def test_free_exact_solutions_have_zero_P_and_E():
    for name in ("sheet-fold-steady", "sheet-plane-cylinder-quiescent", "sheet-helix-fold"):
        sup = _supplies(SAMPLES[name].build())
        assert np.abs(sup["P"].value).max() < 1e-14
        assert np.abs(sup["E"].value).max() < 1e-14
        assert np.abs(sup["D"].value).max() < 1e-14


def test_without_stress_the_lariat_needs_a_supply():
    """The exact solutions do not pass by accident: without stress the lariat needs
    P = [[mu V_n X_t]] = -mu T [[X_t]] (V_n = -T, X_t± = T ν±), while E stays
    ½ mu T³ (|ν+|² - |ν-|²) = 0."""
    tree = SAMPLES["sheet-fold-steady"].build()
    for label in ("plus", "minus"):
        tree[label]["sigma"] = np.zeros((1, 2, 2))
    case = _case(tree)
    assert case.check("momentum").status == "fail"
    assert case.check("energy").status == "pass"
    assert case.check("velocity_compatibility").status == "pass"
    X_t_plus, X_t_minus = tree["plus"]["X_t"], tree["minus"]["X_t"]
    T = np.linalg.norm(X_t_plus, axis=-1)[:, None]
    np.testing.assert_allclose(_supplies(tree)["P"].value, -ex.MU * T * (X_t_plus - X_t_minus), atol=1e-14)


def test_helix_fold_exercises_curvature_checks():
    tree = SAMPLES["sheet-helix-fold"].build()
    X_ll = tree["plus"]["X_ll"]
    assert np.linalg.norm(X_ll, axis=-1).min() > 0.1
    geo_plus = k.geometry(X_a=tree["plus"]["X_a"], lam0_l=tree["jump"]["lam0_l"])
    geo_minus = k.geometry(X_a=tree["minus"]["X_a"], lam0_l=tree["jump"]["lam0_l"])
    # folded back: the tangent normals are opposite in space, their components are equal
    np.testing.assert_allclose(geo_plus.nu, -geo_minus.nu, atol=1e-12)
    np.testing.assert_allclose(geo_plus.nu_up, geo_minus.nu_up, rtol=1e-12)
    np.testing.assert_allclose(geo_plus.nu_a, geo_minus.nu_a, rtol=1e-12)
    case = _case(tree)
    assert case.check("curve_curvature").status == "pass"
    assert case.check("geodesic_curvature").status == "pass"
    assert case.check("metric").status == "pass"
    tree["minus"]["X_ll"] = X_ll * 1.01
    assert _case(tree).check("curve_curvature").status == "fail"


def _planar_circle(fold_back: bool):
    """A flat sheet along the circle of radius rho (polar coordinates (r, ψ), l = ψ),
    at rest; folded back on itself along the circle if ``fold_back``."""
    rho, psi = 1.3, np.linspace(0.0, 1.0, 5)
    e_r = np.stack([np.cos(psi), np.sin(psi), 0 * psi], -1)
    e_psi = np.stack([-np.sin(psi), np.cos(psi), 0 * psi], -1)
    zero = np.zeros((1, 3))

    def side(sign):
        return {
            "X": rho * e_r,
            "X_a": np.stack([sign * e_r, rho * e_psi], 1),
            "X_t": zero,
            "sigma": np.zeros((1, 2, 2)),
            "X_ll": -rho * e_r,
        }

    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": 1.0},
        "jump": {"lam0_dot": [0.0, 0.0], "lam0_l": [0.0, 1.0], "l": psi},
        "plus": side(1.0),
        "minus": side(-1.0 if fold_back else 1.0),
    }


def test_geodesic_curvature_must_match_across_the_line():
    flat = _case(_planar_circle(fold_back=False))
    assert flat.check("geodesic_curvature").status == "pass"
    folded = _case(_planar_circle(fold_back=True))
    # folding back along a circle keeps the metric but not the geodesic curvature 1/ρ
    assert folded.check("geodesic_curvature").status == "fail"
    assert folded.check("geodesic_curvature").max_residual == pytest.approx(2 * 1.3)
    assert folded.check("metric").status == "pass"
    assert folded.check("curve_curvature").status == "pass"


def test_curvature_checks_are_not_applicable_without_X_ll():
    case = _case(SAMPLES["sheet-fold-steady"].build())
    for check_id in ("curve_curvature", "geodesic_curvature"):
        verdict = case.check(check_id)
        assert verdict.status == "n/a" and "X_ll" in verdict.reason
    tree = SAMPLES["sheet-helix-fold"].build()
    del tree["minus"]["X_ll"]
    verdict = _case(tree).check("geodesic_curvature")
    assert verdict.status == "n/a" and "minus side" in verdict.reason


def test_extra_tension_gives_the_declared_supplies():
    tree = SAMPLES["sheet-fold-tension"].build()
    case = _case(tree)
    assert case.passed
    assert case.check("momentum").status == "pass" and case.check("energy").status == "pass"
    P = np.asarray(tree["supplies"]["P"])
    assert np.linalg.norm(P, axis=-1).min() == pytest.approx(0.05)
    assert np.min(tree["supplies"]["E"]) > 0.01
    # compared, and failing, when the declaration is wrong
    tree["supplies"]["E"] = 0.0
    assert _case(tree).check("energy").status == "fail"


def test_files_round_trip(tmp_path):
    for name in ("sheet-plane-cylinder-quiescent", "sheet-fold-tension"):
        sample = SAMPLES[name]
        path = tmp_path / sample.filename
        write_tree(sample.build(), path)
        from_file = _case(str(path))
        in_memory = _case(sample.build())
        assert from_file.passed
        assert from_file.totals["E"] == in_memory.totals["E"]
        np.testing.assert_array_equal(from_file.totals["P"], in_memory.totals["P"])
    assert any(s.format == "npz" for s in SHEET_SAMPLES)


# -- the line totals ------------------------------------------------------------------------


def test_totals_integrate_along_the_line():
    """The fold is straight with dS/dl = h s'(l), linear in l: the trapezoid rule is exact."""
    extra = 0.05
    tree = ex.fold_tension(n=40, extra=extra)
    case = _case(tree)
    length = 0.8 * (1.5 + 0.2 * 1.5**2)
    assert case.totals["length"] == pytest.approx(length, rel=1e-13)
    P = np.asarray(tree["supplies"]["P"])[0]
    E = np.asarray(tree["supplies"]["E"])[0]
    np.testing.assert_allclose(case.totals["P"], P * length, rtol=1e-12)
    assert case.totals["E"] == pytest.approx(E * length, rel=1e-12)
    out = case.to_dict()["totals"]
    assert set(out) == {"P", "E", "length"} and len(out["P"]) == 3


def test_totals_do_not_depend_on_the_chunking():
    tree = ex.helix_fold(n=2500)
    sup = _supplies(tree)
    dS = np.linalg.norm(k.contract(tree["jump"]["lam0_l"], tree["plus"]["X_a"]), axis=-1)
    whole = _case(tree)
    chunked = _case(tree, chunk_size=1024)
    np.testing.assert_array_equal(whole.totals["P"], chunked.totals["P"])
    assert whole.totals["E"] == chunked.totals["E"]
    assert whole.totals["length"] == chunked.totals["length"]
    l = tree["jump"]["l"]
    assert whole.totals["length"] == pytest.approx(np.trapezoid(dS, l), rel=1e-12)
    np.testing.assert_allclose(
        chunked.totals["P"], np.trapezoid(sup["P"].value * dS[:, None], l, axis=0), atol=1e-15
    )


def test_totals_need_l():
    tree = SAMPLES["sheet-fold-steady"].build()
    del tree["jump"]["l"]
    case = _case(tree)
    assert case.totals is None and "totals" not in case.to_dict()
    assert "totals" not in _case(SAMPLES["string-lariat"].build()).to_dict()


# -- invariance and orientation -------------------------------------------------------------


@SETTINGS
@given(SEEDS)
def test_random_exact_configurations_are_free(seed):
    tree, _ = _random_exact(seed)
    case = _case(tree)
    assert case.passed, [(c.id, c.status) for c in case.checks if not c.passed]
    sup = _supplies(tree)
    assert np.abs(sup["P"].value).max() < 1e-12
    assert np.abs(sup["E"].value).max() < 1e-12


def _random_jacobian(rng, n, sign=1.0):
    while True:
        K = rng.uniform(-2, 2, (n, 2, 2))
        det = np.linalg.det(K)
        if (sign * det > 0.3).all():
            return K


@SETTINGS
@given(SEEDS)
def test_a_change_of_coordinates_keeps_P_and_E(seed):
    """Same physical data in coordinates λ'(λ), for arbitrary (not exact) data too."""
    rng = np.random.default_rng(seed)
    for tree in (_random_exact(seed)[0], random_tree(seed)):
        n = len(tree["jump"]["lam0_dot"])
        before = _supplies(tree)
        after = _supplies(ex.change_coordinates(tree, _random_jacobian(rng, n)))
        for name in ("P", "E", "W", "D"):
            np.testing.assert_allclose(
                after[name].value, before[name].value, rtol=1e-9, atol=1e-11 * before[name].scale.max()
            )


@SETTINGS
@given(SEEDS)
def test_stress_along_the_line_does_not_change_P_or_E(seed):
    """sigma^ab += c± θ^a θ^b (different on each side): ν_a θ^a = 0 on each side, so the
    traction ν_a sigma^ab X_b, and hence P and W, do not change at all."""
    rng = np.random.default_rng(seed)
    tree, _ = _random_exact(seed)
    before = _supplies(tree)
    lam0_l = tree["jump"]["lam0_l"]
    changed = copy.deepcopy(tree)
    for label in ("plus", "minus"):
        changed[label]["sigma"] = tree[label]["sigma"] + rng.uniform(-5, 5) * np.einsum(
            "na,nb->nab", lam0_l, lam0_l
        )
    after = _supplies(changed)
    for name in ("P", "W", "E"):
        np.testing.assert_allclose(after[name].value, before[name].value, atol=1e-12)


@SETTINGS
@given(SEEDS)
def test_shear_normal_to_the_line(seed):
    """sigma^ab += d± (ν^a θ^b + θ^a ν^b) adds d± θ to each side's traction: P changes by
    [[d]] θ (nothing when d+ = d-), while E does not change, because θ·[[X_t]] =
    -∂tλ0^a [[θ·X_a]] = 0 when the metric is continuous."""
    rng = np.random.default_rng(seed)
    tree, _ = _random_exact(seed)
    before = _supplies(tree)
    geo = k.geometry(X_a=tree["plus"]["X_a"], lam0_l=tree["jump"]["lam0_l"])
    theta_up = tree["jump"]["lam0_l"] / np.linalg.norm(geo.X_l, axis=-1)[:, None]
    shear = np.einsum("na,nb->nab", geo.nu_up, theta_up)
    shear = shear + np.swapaxes(shear, 1, 2)
    d_plus, d_minus = rng.uniform(-2, 2, 2)
    for dp, dm in ((d_plus, d_plus), (d_plus, d_minus)):
        changed = copy.deepcopy(tree)
        changed["plus"]["sigma"] = tree["plus"]["sigma"] + dp * shear
        changed["minus"]["sigma"] = tree["minus"]["sigma"] + dm * shear
        after = _supplies(changed)
        np.testing.assert_allclose(after["P"].value - before["P"].value, (dp - dm) * geo.theta, atol=1e-12)
        np.testing.assert_allclose(after["E"].value, before["E"].value, atol=1e-12)


def _reverse_l(tree):
    out = copy.deepcopy(tree)
    out["jump"]["lam0_l"] = -tree["jump"]["lam0_l"]
    out["jump"]["l"] = -tree["jump"]["l"]
    return out


def _reverse_coordinates(tree):
    """λ' = (λ², λ¹): the orientation of the coordinates, hence N, flips."""
    n = len(tree["jump"]["lam0_dot"])
    return ex.change_coordinates(tree, np.broadcast_to([[0.0, 1.0], [1.0, 0.0]], (n, 2, 2)))


@SETTINGS
@given(SEEDS)
def test_orientation_reversal_keeps_P_and_E(seed):
    """Reversing l (θ -> -θ) or the coordinates (N -> -N) turns ν = θ × N around, so the
    sides swap; reversing both leaves ν and the sides as they were. P, E, the totals and
    every check stay the same."""
    rng = np.random.default_rng(seed)
    tree, _ = _random_exact(seed)
    tree["supplies"] = {"P": rng.normal(size=3), "E": rng.normal()}  # so P, E checks fail
    reference = _case(tree)
    before = _supplies(tree)
    variants = {
        "l": _swap_sides(_reverse_l(tree)),
        "coordinates": _swap_sides(_reverse_coordinates(tree)),
        "both": _reverse_coordinates(_reverse_l(tree)),
    }
    for name, variant in variants.items():
        after = _supplies(variant)
        for key in ("P", "E", "W", "D"):
            np.testing.assert_allclose(after[key].value, before[key].value, atol=1e-12, err_msg=name)
        case = _case(variant)
        assert [(c.id, c.status) for c in case.checks] == [(c.id, c.status) for c in reference.checks]
        np.testing.assert_allclose(case.totals["P"], reference.totals["P"], atol=1e-12)
        assert case.totals["E"] == pytest.approx(reference.totals["E"], abs=1e-12)
        assert case.totals["length"] == pytest.approx(reference.totals["length"], rel=1e-12)


def test_the_plus_side_is_the_one_nu_points_into():
    """Labelling the sides the other way round flips the sign of P and E."""
    tree = SAMPLES["sheet-fold-tension"].build()
    before, after = _supplies(tree), _supplies(_swap_sides(tree))
    np.testing.assert_allclose(after["P"].value, -before["P"].value, atol=1e-15)
    np.testing.assert_allclose(after["E"].value, -before["E"].value, atol=1e-15)
    assert not _case(_swap_sides(tree)).passed
    # reversing l alone, without swapping the blocks, does the same
    np.testing.assert_allclose(_supplies(_reverse_l(tree))["P"].value, -before["P"].value, atol=1e-15)


# -- metric jumps and the reference metric --------------------------------------------------


def test_a_metric_jump_fails_metric_mass_and_galilean_invariance():
    report = jumpcheck.check(SAMPLES["sheet-metric-jump"].build())
    case = report.cases[0]
    assert report.exit_code == 1
    assert case.check("metric").status == "fail"
    assert case.check("mass").status == "fail"
    assert report.cases[0].invariance["galilean"].passed is False
    assert "mass" in case.invariance["galilean"].reason
    assert case.invariance["rotation"].passed
    # P changes under a boost C by [[mu V_n]] C, V_n = -T ν_n: [[V_n]] = -1.5 (1.05 - 1)
    boost = np.asarray(case.invariance["galilean"].boosts[0])
    shift = 0.12 * 1.5 * 0.05 * np.linalg.norm(boost)
    assert case.invariance["galilean"].max_change["P"] == pytest.approx(shift, rel=1e-9)


def test_mass_per_side():
    tree = SAMPLES["sheet-fold-steady"].build()
    tree["plus"]["mu"] = 0.12
    tree["minus"]["mu"] = 0.12
    del tree["params"]["mu"]
    assert _case(tree).passed
    tree["minus"]["mu"] = 0.13
    case = _case(tree)
    assert case.check("mass").status == "fail"
    assert case.check("metric").status == "pass"
    assert case.invariance["galilean"].passed is False


def test_reference_metric():
    tree = SAMPLES["sheet-helix-fold"].build()
    assert "a" in tree["params"] and _case(tree).check("metric").status == "pass"
    tree["params"]["a"] = 1.02 * tree["params"]["a"]
    verdict = _case(tree).check("metric")
    assert verdict.status == "fail"
    size = np.sqrt(np.einsum("nab,nab->n", tree["params"]["a"], tree["params"]["a"])).max()
    assert verdict.max_residual == pytest.approx(size * 0.02 / 1.02, rel=1e-9)


# -- bad input ------------------------------------------------------------------------------


def _error(tree) -> jumpcheck.JumpcheckError:
    with pytest.raises(jumpcheck.JumpcheckError) as info:
        parse(tree, "f.json")
    return info.value


def _sample(name="sheet-fold-steady"):
    return SAMPLES[name].build()


def test_asymmetric_sigma_is_rejected():
    tree = _sample()
    tree["plus"]["sigma"] = np.array(tree["plus"]["sigma"])
    tree["plus"]["sigma"][3, 0, 1] += 1e-6
    err = _error(tree)
    assert err.location == "plus.sigma[3]" and "symmetric" in err.message
    assert str(err).startswith("f.json: plus.sigma[3]: ")
    # rounding-level asymmetry is accepted
    tree["plus"]["sigma"][3, 0, 1] = tree["plus"]["sigma"][3, 1, 0] * (1 + 1e-13)
    parse(tree, "f.json")


def test_rank_deficient_frame_is_rejected():
    tree = _sample()
    X_a = np.array(tree["minus"]["X_a"])
    X_a[7, 1] = -2.5 * X_a[7, 0]
    tree["minus"]["X_a"] = X_a
    err = _error(tree)
    assert err.location == "minus.X_a[7]" and "rank 2" in err.message


def test_zero_line_tangent_is_rejected():
    tree = _sample()
    tree["jump"]["lam0_l"] = np.array(tree["jump"]["lam0_l"])
    tree["jump"]["lam0_l"][2] = 0.0
    err = _error(tree)
    assert err.location == "jump.lam0_l[2]" and "X_l" in err.message


@pytest.mark.parametrize(
    ("where", "value", "field", "words"),
    [
        (("plus", "X_a"), np.zeros((24, 3, 3)), "plus.X_a", "frame"),
        (("plus", "X_a"), np.ones((23, 2, 3)), "plus.X_a", "23 samples"),
        (("minus", "sigma"), np.ones((24, 3)), "minus.sigma", "matrix"),
        (("jump", "lam0_dot"), np.ones((24, 3)), "jump.lam0_dot", "pair"),
        (("jump", "l"), [1.0], "jump.l", "one value per sample"),
        (("minus", "X_t"), [0.0, float("nan"), 0.0], "minus.X_t[1]", "finite"),
    ],
)
def test_wrong_shapes_and_values_name_the_field(where, value, field, words):
    tree = _sample()
    tree[where[0]][where[1]] = value
    err = _error(tree)
    assert err.location == field and words in err.message


def test_other_bad_documents():
    tree = _sample()
    tree["jump"]["l"] = np.array(tree["jump"]["l"])
    tree["jump"]["l"][5] = tree["jump"]["l"][4]
    assert _error(tree).location == "jump.l[5]"
    tree = _sample()
    del tree["params"]["mu"]
    assert _error(tree).location == "params.mu"
    tree = _sample()
    tree["plus"]["reservoir"] = True
    assert _error(tree).location == "plus.reservoir"
    tree = _sample()
    del tree["minus"]["X_a"]
    assert _error(tree).location == "minus.X_a"
    tree = _sample("sheet-helix-fold")
    tree["params"]["a"] = -np.asarray(tree["params"]["a"])
    assert _error(tree).location == "params.a[0]"
    tree = _sample()
    tree["supplies"]["R"] = [0.0, 0.0, 1.0]
    assert _error(tree).location == "supplies.R"
    bad = _sample()
    bad["plus"]["sigma"] = [[1.0, 2.0], [0.0, 1.0]]
    with pytest.raises(jumpcheck.JumpcheckError, match=r"plus\.sigma"):
        jumpcheck.check(bad)


# -- the README's minimal example -----------------------------------------------------------

MINIMAL = {
    "jumpcheck": 1,
    "kind": "jump",
    "body": "sheet",
    "name": "right-angle lariat",
    "params": {"mu": 0.5},
    "jump": {"lam0_dot": [-2.0, 0.0], "lam0_l": [0.0, 1.0], "l": [0.0, 1.0]},
    "plus": {
        "X": [[0, 0, 0], [0, 1, 0]],
        "X_a": [[0, 0, 1], [0, 1, 0]],
        "X_t": [0, 0, 2],
        "sigma": [[2.0, 0.0], [0.0, 0.0]],
    },
    "minus": {
        "X": [[0, 0, 0], [0, 1, 0]],
        "X_a": [[1, 0, 0], [0, 1, 0]],
        "X_t": [2, 0, 0],
        "sigma": [[2.0, 0.0], [0.0, 0.0]],
    },
    "supplies": {"P": [0, 0, 0], "E": 0.0},
}


def test_minimal_example_with_broadcast_fields():
    """Only X has one value per sample; everything else broadcasts."""
    report = jumpcheck.check(copy.deepcopy(MINIMAL), per_sample=True)
    assert report.exit_code == 0
    out = report.to_dict(per_sample=True)["cases"][0]
    assert out["n_samples"] == 2
    assert out["totals"] == {"P": [0.0, 0.0, 0.0], "E": 0.0, "length": 1.0}
    assert out["supplies"]["G"]["n_defined"] == 2 and out["supplies"]["G"]["values"] == [0.0, 0.0]
    statuses = {c["id"]: c["status"] for c in out["checks"]}
    assert statuses["curve_curvature"] == statuses["geodesic_curvature"] == "n/a"
    # a quarter of the tension missing on the plus side: P = -0.5 ν+ = -0.5 e_z
    tree = copy.deepcopy(MINIMAL)
    tree["plus"]["sigma"] = [[1.5, 0.0], [0.0, 0.0]]
    case = _case(tree)
    np.testing.assert_allclose(case.supplies["P"].mean, [0.0, 0.0, -0.5], atol=1e-15)
    np.testing.assert_allclose(case.totals["P"], [0.0, 0.0, -0.5], atol=1e-15)
    assert case.supplies["E"].mean == pytest.approx(-0.5)  # ½ (-0.5 e_z)·(2 e_z - 2 e_x)
