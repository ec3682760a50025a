"""The paper's kinematics completed and supplies that mean what users read into them (docs/reference/spec.md §2-§4):
derivations checked with sympy, and hand-computed states for mass in flux form, the agent's
absorbed power A and release rate G, passive discontinuities and the boosted subsample."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import jumpcheck
from jumpcheck.exact import SAMPLES
from jumpcheck.exact import string as exact

# --- derivations (sympy) -----------------------------------------------------------------------
s, t = sp.symbols("s t", real=True)
s0 = sp.Function("s0")(t)
X = sp.Matrix([sp.Function(f"X{i}")(s, t) for i in range(3)])


def test_the_derivatives_of_unit_length_are_the_four_identities():
    """X_s·X_s = 1 for all s, t: its ∂s, ∂t, ∂t² and ∂s² (halved) are the identities of
    ``inextensibility_derivatives``."""
    X_s = X.diff(s)
    half = X_s.dot(X_s) / 2
    identities = {
        "X_s·X_ss": X_s.dot(X.diff(s, 2)),
        "X_s·X_ts": X_s.dot(X.diff(s, t)),
        "X_s·X_tts + X_ts·X_ts": X_s.dot(X.diff(s, t, t)) + X.diff(s, t).dot(X.diff(s, t)),
        "X_s·X_sss + X_ss·X_ss": X_s.dot(X.diff(s, 3)) + X.diff(s, 2).dot(X.diff(s, 2)),
    }
    derived = [half.diff(s), half.diff(t), half.diff(t, 2), half.diff(s, 2)]
    for got, want in zip(derived, identities.values(), strict=True):
        assert sp.simplify(got - want) == 0


def test_the_tangent_rate_condition_is_the_time_derivative_of_a_continuous_tangent():
    """d/dt X_s(s0(t), t) = X_ts + s0_dot X_ss: where [[X_s]] = 0 for all t, [[X_ts + s0_dot X_ss]] = 0."""
    along = X.diff(s).subs(s, s0)
    want = (X.diff(s, t) + s0.diff(t) * X.diff(s, 2)).subs(s, s0)
    assert sp.simplify(along.diff(t) - want) == sp.zeros(3, 1)


def test_the_sheets_mass_flux_is_the_papers_in_coordinates():
    """|X_l| ν_a = sqrt(a) ε_ab ∂lλ0^b, so mu V_n |X_l| = mu sqrt(a) (λ̇^1 λ_l^2 - λ̇^2 λ_l^1)."""
    X1 = sp.Matrix(sp.symbols("a1:4", real=True))
    X2 = sp.Matrix(sp.symbols("b1:4", real=True))
    l1, l2, d1, d2 = sp.symbols("l1 l2 d1 d2", real=True)
    X_l = l1 * X1 + l2 * X2
    normal = X1.cross(X2)
    sqrt_a = sp.sqrt(normal.dot(normal))
    nu_times_length = X_l.cross(normal / sqrt_a)  # |X_l| ν = X_l × N
    V_n_times_length = d1 * X1.dot(nu_times_length) + d2 * X2.dot(nu_times_length)
    assert sp.simplify(V_n_times_length - sqrt_a * (d1 * l2 - d2 * l1)) == 0


# --- mass in flux form ---------------------------------------------------------------------------


def test_a_knot_joins_ropes_of_different_density():
    """s0_dot = 0: [[mu]] s0_dot = 0 although [[mu]] = 0.15, and a boost changes nothing."""
    case = jumpcheck.check(SAMPLES["string-knot"].build(), boosts=[(300.0, -50.0, 10.0)]).cases[0]
    assert case.check("mass").status == "pass" and case.check("mass").max_residual == 0.0
    assert case.passed
    galilean = case.invariance["galilean"]
    assert galilean.passed and galilean.max_change["P"] < 1e-12 * 300


def test_a_moving_density_jump_fails_mass_and_invariance_by_the_mass_flux():
    tree = SAMPLES["string-bad-mass-flux"].build()
    C = np.array([0.0, 40.0, 0.0])
    case = jumpcheck.check(tree, boosts=[C]).cases[0]
    s0_dot = np.abs(tree["jump"]["s0_dot"])
    jump_mu = tree["plus"]["mu"] - tree["minus"]["mu"]
    assert case.check("mass").max_residual == pytest.approx(abs(jump_mu) * s0_dot.max(), rel=1e-14)
    # ΔP = [[mu]] s0_dot C exactly: the largest boost is |C| = 40 or the velocity scale
    largest = max(np.linalg.norm(b) for b in case.invariance["galilean"].boosts)
    assert case.invariance["galilean"].max_change["P"] == pytest.approx(
        abs(jump_mu) * s0_dot.max() * largest, rel=1e-9
    )
    assert not case.invariance["galilean"].passed


def _flat_sheet(lam0_dot, mu_plus, mu_minus):
    """A flat sheet in orthonormal coordinates, the line along λ² (ν = e_1 on the plus side)."""
    e = np.eye(3)
    frame = [e[0], e[1]]
    side = {"X": [0, 0, 0], "X_a": frame, "X_t": [0, 0, 0], "sigma": [[0, 0], [0, 0]]}
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {},
        "jump": {"lam0_dot": lam0_dot, "lam0_l": [0.0, 1.0]},
        "plus": {**side, "mu": mu_plus},
        "minus": {**side, "mu": mu_minus},
    }


def test_a_sheet_junction_conserves_mass_unless_the_line_moves_through_material():
    # the line slides along itself (or not at all): nothing crosses it, different densities are fine
    for lam0_dot in ([0.0, 0.0], [0.0, 2.5]):
        case = jumpcheck.check(_flat_sheet(lam0_dot, 2.0, 0.5)).cases[0]
        assert case.check("mass").status == "pass" and case.invariance["galilean"].passed
    # moving at V_n = 0.8 through material: mass created at [[mu]] V_n |X_l| = 1.5 · 0.8 per unit l
    case = jumpcheck.check(_flat_sheet([0.8, 0.3], 2.0, 0.5)).cases[0]
    assert case.check("mass").status == "fail"
    assert case.check("mass").max_residual == pytest.approx(1.5 * 0.8, rel=1e-15)


# --- the agent, A and G (docs/reference/spec.md §3) ----------------------------------------------------------------


@pytest.mark.parametrize("name", ["string-cayley", "string-table"])
def test_the_reservoir_is_the_default_agent(name):
    """Cayley's chain and the table: A = ½μv³ and G = ½μv², the kinetic energy per length lost."""
    tree = SAMPLES[name].build()
    case = jumpcheck.check(tree, per_sample=True).cases[0]
    v = np.abs(tree["jump"]["s0_dot"])
    assert case.agent == "minus"
    np.testing.assert_allclose(case.supplies["A"].values, 0.5 * exact.MU * v**3, rtol=1e-13)
    np.testing.assert_allclose(case.supplies["G"].values, 0.5 * exact.MU * v**2, rtol=1e-13)
    # with the mean material velocity as the agent, A is E (zero for the table)
    mean = jumpcheck.check(tree, per_sample=True, agent="mean").cases[0]
    np.testing.assert_array_equal(mean.supplies["A"].values, mean.supplies["E"].values)


def test_kendalls_peel_with_inertia():
    """Agent = the bonded side: A = c(1 - cos θ)(σ - μc²), G = (σ - μc²)(1 - cos θ), while
    E = ½σc(1 - cos θ) and D = σc (derived by hand in exact.string.peel)."""
    tree = SAMPLES["string-peel"].build()
    case = jumpcheck.check(tree, per_sample=True).cases[0]
    assert case.passed and case.agent == "minus"
    c = -tree["jump"]["s0_dot"]
    sigma, mu = tree["plus"]["sigma"], exact.MU
    cos = np.einsum("ij,ij->i", tree["plus"]["X_s"], tree["minus"]["X_s"])
    sup = case.supplies
    np.testing.assert_allclose(sup["A"].values, c * (1 - cos) * (sigma - mu * c**2), rtol=1e-12)
    np.testing.assert_allclose(sup["G"].values, (sigma - mu * c**2) * (1 - cos), rtol=1e-12)
    np.testing.assert_allclose(sup["E"].values, 0.5 * sigma * c * (1 - cos), rtol=1e-12)
    np.testing.assert_allclose(sup["D"].values, sigma * c, rtol=1e-12)


def test_the_peel_on_a_substrate_moving_at_ten_thousand_is_the_same_peel():
    rest = jumpcheck.check(SAMPLES["string-peel"].build(), per_sample=True).cases[0]
    moving_tree = SAMPLES["string-peel-moving-substrate"].build()
    moving = jumpcheck.check(moving_tree, per_sample=True).cases[0]
    assert moving.passed
    U = moving_tree["minus"]["X_t"][0]
    assert np.linalg.norm(U) == pytest.approx(1e4)
    for name in ("P", "E", "D", "A", "G"):
        scale = 1e-12 * max(1.0, np.abs(rest.supplies[name].values).max()) * 1e4
        np.testing.assert_allclose(moving.supplies[name].values, rest.supplies[name].values, atol=scale)
    np.testing.assert_allclose(
        moving.supplies["W"].values - rest.supplies["W"].values,
        rest.supplies["P"].values @ U,
        rtol=1e-9,
    )


def test_an_agent_given_as_a_velocity_is_boosted_with_the_data():
    """A(V) = W - P·V for a velocity V of the data; Galilean invariance holds because V boosts too."""
    tree = exact.lariat(extra_tension=0.5)
    V = np.array([0.3, -1.2, 2.0])
    case = jumpcheck.check(tree, per_sample=True, agent=V, boosts=[(50.0, 0.0, 0.0)]).cases[0]
    assert case.agent == "velocity"
    W, P = case.supplies["W"].values, case.supplies["P"].values
    np.testing.assert_allclose(case.supplies["A"].values, W - P @ V, rtol=1e-12, atol=1e-14)
    assert case.invariance["galilean"].passed
    assert "A" in case.invariance["galilean"].max_change and "A" in case.invariance["rotation"].max_change
    # given in the file, per sample
    tree["jump"]["agent"] = np.tile(V, (len(tree["jump"]["s0_dot"]), 1))
    again = jumpcheck.check(tree, per_sample=True).cases[0]
    np.testing.assert_array_equal(again.supplies["A"].values, case.supplies["A"].values)


def test_G_does_not_depend_on_the_orientation_of_s():
    tree = SAMPLES["string-peel"].build()
    flipped = {
        **tree,
        "plus": {**tree["minus"], "X_s": -tree["minus"]["X_s"]},
        "minus": {**tree["plus"], "X_s": -tree["plus"]["X_s"]},
        "jump": {**tree["jump"], "s0_dot": -tree["jump"]["s0_dot"], "agent": "plus"},
        "supplies": {"P": tree["supplies"]["P"], "E": tree["supplies"]["E"]},
    }
    a = jumpcheck.check(tree, per_sample=True).cases[0]
    b = jumpcheck.check(flipped, per_sample=True).cases[0]
    assert b.passed
    for name in ("A", "G", "E", "D"):
        np.testing.assert_allclose(b.supplies[name].values, a.supplies[name].values, rtol=1e-12)


# --- passive discontinuities ---------------------------------------------------------------------


def test_a_passive_landing_under_tension_creates_energy():
    tree = SAMPLES["string-bad-landing-passive"].build()
    case = jumpcheck.check(tree, per_sample=True).cases[0]
    v, sigma = tree["jump"]["s0_dot"], tree["plus"]["sigma"]
    A = v * (0.5 * exact.MU * v**2 - sigma)
    np.testing.assert_allclose(case.supplies["A"].values, A, rtol=1e-13)
    check = case.check("dissipation")
    assert check.status == "fail" and check.max_residual == pytest.approx(-A.min(), rel=1e-13)
    assert [c.id for c in case.checks if c.status == "fail"] == ["dissipation"]
    # not declared passive, it is only reported
    tree["jump"]["passive"] = False
    assert jumpcheck.check(tree).cases[0].check("dissipation").status == "n/a"
    assert jumpcheck.check(tree, passive=True).cases[0].check("dissipation").status == "fail"


def test_cayleys_chain_is_passive():
    case = jumpcheck.check(SAMPLES["string-cayley"].build(), passive=True).cases[0]
    assert case.check("dissipation").status == "pass" and case.passed


# --- the boosted subsample (docs/reference/spec.md §4) -------------------------------------------------------------


def _lariat_with_mu(n: int, seed: int):
    tree = exact.lariat(n, seed)
    mu = np.full(n, exact.MU)
    tree["plus"]["mu"], tree["minus"]["mu"] = mu, mu.copy()
    return tree


def test_one_moving_mass_jump_in_a_million_samples_fails_galilean_invariance():
    n = 1_000_000
    tree = _lariat_with_mu(n, seed=21)
    rng = np.random.default_rng(22)
    block = rng.integers(0, n // 1024)
    block += block % 8 == 0  # away from the fixed blocks, which are boosted whole anyway
    i = int(block * 1024 + rng.integers(0, 1024))
    tree["minus"]["mu"][i] *= 1.5
    case = jumpcheck.check(tree).cases[0]
    galilean = case.invariance["galilean"]
    assert case.check("mass").status == "fail" and case.check("mass").worst_sample == i
    assert not galilean.passed and "mass is not conserved" in galilean.reason
    # a fixed block in eight, and the worst samples of every block: far fewer than n
    assert n / 9 < galilean.n_samples < n / 7
    # ΔP = [[mu]] s0_dot C at the one bad sample
    s0_dot, scale = abs(tree["jump"]["s0_dot"][i]), max(np.linalg.norm(b) for b in galilean.boosts)
    assert galilean.max_change["P"] == pytest.approx(0.5 * exact.MU * s0_dot * scale, rel=1e-9)


def test_every_sample_is_boosted_on_request_and_the_choice_does_not_depend_on_the_chunks():
    tree = _lariat_with_mu(20_000, seed=23)
    tree["minus"]["mu"][[5_000, 13_333]] *= 2.0
    sampled = [jumpcheck.check(tree, chunk_size=size).to_dict() for size in (1024, 4096, 50_000)]
    assert sampled[0] == sampled[1] == sampled[2]
    galilean = sampled[0]["cases"][0]["invariance"]["galilean"]
    assert galilean["n_samples"] < 20_000 / 4 and not galilean["passed"]
    every = jumpcheck.check(tree, invariance="all").cases[0].invariance["galilean"]
    assert every.n_samples == 20_000
    assert every.max_change["P"] == pytest.approx(galilean["max_change"]["P"], rel=1e-12)
