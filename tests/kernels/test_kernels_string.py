"""String kernels (seed section "A point discontinuity in a string") against an
explicit per-sample reference, the physical anchors of docs/reference/spec.md §3, and properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import jumpcheck
from jumpcheck.bodies.string import String
from jumpcheck.documents import parse
from jumpcheck.exact import string as exact
from tests.helpers import string_tree


# ---- an independent reference: the paper's equations, one sample at a time -----------------
def _dot(a, b):
    return sum(x * y for x, y in zip(a, b, strict=True))


def reference(plus, minus, mu_p, mu_m, s0_dot):
    """P, W, E, D of eqs. momentumjump and energyjump, with plain Python floats."""
    P = [0.0, 0.0, 0.0]
    W = 0.0
    for side, sign, mu in ((plus, 1.0, mu_p), (minus, -1.0, mu_m)):
        sigma, X_s, X_t = side["sigma"], side["X_s"], side["X_t"]
        for i in range(3):
            P[i] += sign * (sigma * X_s[i] + mu * s0_dot * X_t[i])
        W += sign * (sigma * _dot(X_s, X_t) + 0.5 * mu * s0_dot * _dot(X_t, X_t))
    mean_v = [plus["X_t"][i] + minus["X_t"][i] for i in range(3)]
    E = W - 0.5 * _dot(P, mean_v)
    w = [
        0.5 * (plus["X_t"][i] + s0_dot * plus["X_s"][i] + minus["X_t"][i] + s0_dot * minus["X_s"][i])
        for i in range(3)
    ]
    D = W - _dot(P, w)
    compat = [
        plus["X_t"][i] + s0_dot * plus["X_s"][i] - minus["X_t"][i] - s0_dot * minus["X_s"][i]
        for i in range(3)
    ]
    return P, W, E, D, compat


def _random_tree(rng, n):
    def side():
        return {
            "X": rng.standard_normal((n, 3)),
            "X_s": rng.standard_normal((n, 3)),
            "X_t": rng.standard_normal((n, 3)),
            "sigma": rng.standard_normal(n),
            "mu": rng.uniform(0.5, 2.0, n),
        }

    return string_tree(**{"jump.s0_dot": rng.standard_normal(n), "plus": side(), "minus": side()})


def test_kernels_match_the_reference_loop(rng):
    n = 40
    tree = _random_tree(rng, n)
    ev = String.evaluate(String.state(parse(tree)))
    sup = ev.supplies()
    for j in range(n):
        pick = {k: tree["plus"][k][j].tolist() for k in ("X_s", "X_t", "sigma")}
        pick_m = {k: tree["minus"][k][j].tolist() for k in ("X_s", "X_t", "sigma")}
        P, W, E, D, compat = reference(
            pick, pick_m, tree["plus"]["mu"][j], tree["minus"]["mu"][j], tree["jump"]["s0_dot"][j]
        )
        np.testing.assert_allclose(sup["P"].value[j], P, rtol=1e-13, atol=1e-13)
        assert sup["W"].value[j] == pytest.approx(W, rel=1e-12, abs=1e-13)
        assert sup["E"].value[j] == pytest.approx(E, rel=1e-12, abs=1e-13)
        assert sup["D"].value[j] == pytest.approx(D, rel=1e-12, abs=1e-13)
        np.testing.assert_allclose(ev.checks["velocity_compatibility"][0].value[j], compat, atol=1e-13)
    for k, label in ((0, "plus"), (1, "minus")):
        lengths = np.linalg.norm(tree[label]["X_s"], axis=1)
        np.testing.assert_allclose(ev.checks["inextensibility"][k].value, lengths - 1.0)
    s0_dot = tree["jump"]["s0_dot"]
    np.testing.assert_allclose(
        ev.checks["mass"][0].value, (tree["plus"]["mu"] - tree["minus"]["mu"]) * s0_dot
    )
    np.testing.assert_allclose(
        ev.checks["mass"][0].scale, (tree["plus"]["mu"] + tree["minus"]["mu"]) * np.abs(s0_dot)
    )


def test_F_ext_is_minus_P_in_the_report(rng):
    case = jumpcheck.check(_random_tree(rng, 50), per_sample=True).cases[0]
    P, F = case.supplies["P"], case.supplies["F_ext"]
    np.testing.assert_array_equal(F.values, -P.values)
    np.testing.assert_array_equal(F.mean, -P.mean)
    np.testing.assert_array_equal(F.min, -P.max)
    np.testing.assert_array_equal(F.max, -P.min)


def test_scale_is_the_sum_of_term_norms():
    tree = string_tree()
    ev = String.evaluate(String.state(parse(tree)))
    # sample 0: |sigma X_s| = 4 and |mu s0_dot X_t| = 4 on each side
    assert ev.brackets["P"].scale[0] == pytest.approx(16.0)
    # energy bracket terms: sigma X_s·X_t = 8, ½ mu s0_dot X_t·X_t = -4 on each side
    assert ev.brackets["W"].scale[0] == pytest.approx(24.0)


def test_the_energy_bracket_with_the_square_of_X_t_given_is_the_same():
    """The body forms X_t·X_t once per side (its norm is the root of it) and hands it to the
    energy kernel: W is the same, bit for bit, as the kernel forming it itself."""
    from jumpcheck.bodies._base import bracket
    from jumpcheck.bodies.string import _Limits
    from jumpcheck.kernels import string as k

    doc = parse(exact.lariat(n=50, seed=3))
    state = String.state(doc)
    given = _Limits.of(state.plus), _Limits.of(state.minus)
    ours = bracket(k.energy, *given, s0_dot=state.s0_dot)
    alone = bracket(k.energy, state.plus, state.minus, s0_dot=state.s0_dot)
    np.testing.assert_array_equal(ours.value, alone.value)
    np.testing.assert_array_equal(ours.scale, alone.scale)
    np.testing.assert_array_equal(given[0].X_t_norm, np.sqrt(given[0].X_t_sq))


# ---- physical anchors (docs/reference/spec.md §3) ----------------------------------------------------------------
def test_cayley_anchor():
    mu, v = 0.3, 2.5
    tree = string_tree(
        **{
            "params.mu": mu,
            "jump.s0_dot": -v,
            "plus": {"X": [0, 0, 1], "X_s": [0, 0, 1], "X_t": [0, 0, v], "sigma": mu * v**2},
            "minus": {"reservoir": True},
        }
    )
    case = jumpcheck.check(tree).cases[0]
    np.testing.assert_allclose(case.supplies["P"].mean, 0.0, atol=1e-15)
    assert case.supplies["E"].mean == pytest.approx(0.5 * mu * v**3, rel=1e-14)
    assert case.supplies["D"].mean == pytest.approx(0.5 * mu * v**3, rel=1e-14)
    assert case.supplies["G"].mean == pytest.approx(0.5 * mu * v**2, rel=1e-14)
    assert case.check("position").status == "n/a"
    assert case.passed


def test_table_anchor():
    mu, v = 0.08, 3.0
    tree = string_tree(
        **{
            "params.mu": mu,
            "jump.s0_dot": v,
            "plus": {"X": [0, 0, 0], "X_s": [0, 0, 1], "X_t": [0, 0, -v], "sigma": 0.0},
            "minus": {"reservoir": True},
        }
    )
    case = jumpcheck.check(tree).cases[0]
    np.testing.assert_allclose(case.supplies["F_ext"].mean, [0, 0, mu * v**2], rtol=1e-14)
    assert case.supplies["E"].mean == pytest.approx(0.0, abs=1e-15)
    assert case.supplies["D"].mean == pytest.approx(0.5 * mu * v**3, rel=1e-14)


def test_peg_force_is_minus_P():
    """A frictionless peg under a string of tension sigma: P = sigma [[X_s]], F_ext = -P."""
    sigma = 2.0
    a, b = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    tree = string_tree(
        **{
            "jump.s0_dot": 0.0,
            "plus": {"X": [0, 0, 0], "X_s": b, "X_t": [0, 0, 0], "sigma": sigma},
            "minus": {"X": [0, 0, 0], "X_s": a, "X_t": [0, 0, 0], "sigma": sigma},
        }
    )
    case = jumpcheck.check(tree).cases[0]
    np.testing.assert_allclose(case.supplies["P"].mean, sigma * (b - a))
    np.testing.assert_allclose(case.supplies["F_ext"].mean, -sigma * (b - a))
    assert case.supplies["G"].n_defined == 0


# ---- exact solutions with random geometry (hypothesis, derandomized) ---------------------------
unit_angles = st.tuples(st.floats(0.2, math.pi - 0.2), st.floats(0, 2 * math.pi))


def _unit(theta, phi):
    return np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])


@settings(max_examples=60, derandomize=True, deadline=None)
@given(
    a=unit_angles, b=unit_angles, speed=st.floats(0.1, 50.0), mu=st.floats(0.01, 10.0), steady=st.booleans()
)
def test_random_lariats_and_folds_are_free(a, b, speed, mu, steady):
    X_s_m, X_s_p = _unit(*a), _unit(*b)
    sigma = mu * speed**2
    if steady:  # Routh's lariat: X_t = T X_s, s0_dot = -T
        X_t_p, X_t_m = speed * X_s_p, speed * X_s_m
    else:  # semi-quiescent: plus side at rest, X_t- = -U [[X_s]]
        X_t_p, X_t_m = np.zeros(3), -speed * (X_s_p - X_s_m)
    tree = string_tree(
        **{
            "params.mu": mu,
            "jump.s0_dot": -speed,
            "plus": {"X": [1, 2, 3], "X_s": X_s_p, "X_t": X_t_p, "sigma": sigma},
            "minus": {"X": [1, 2, 3], "X_s": X_s_m, "X_t": X_t_m, "sigma": sigma},
            "supplies": {"P": [0, 0, 0], "E": 0.0},
        }
    )
    report = jumpcheck.check(tree)
    case = report.cases[0]
    assert report.passed, [(c.id, c.status, c.max_scaled_residual) for c in case.checks]
    assert all(c.status in ("pass", "n/a") for c in case.checks)
    assert case.check("momentum").status == "pass"
    assert case.check("energy").status == "pass"


# ---- properties ------------------------------------------------------------------------------
def _supplies(tree):
    return String.evaluate(String.state(parse(tree))).supplies()


def _reverse(tree):
    """s -> -s: swap the sides, flip X_s and s0_dot."""
    out = {**tree, "plus": dict(tree["minus"]), "minus": dict(tree["plus"]), "jump": dict(tree["jump"])}
    for side in ("plus", "minus"):
        if "X_s" in out[side]:
            out[side]["X_s"] = -np.asarray(out[side]["X_s"])
    out["jump"]["s0_dot"] = -np.asarray(tree["jump"]["s0_dot"])
    return out


@pytest.mark.parametrize(
    "builder", [exact.lariat, exact.fold, exact.cayley, exact.table, lambda: exact.lariat(extra_tension=0.3)]
)
def test_reversing_s_leaves_P_E_D_G_unchanged(builder):
    tree = builder()
    a, b = jumpcheck.check(tree).cases[0], jumpcheck.check(_reverse(tree)).cases[0]
    for name in ("P", "E", "D", "G"):
        np.testing.assert_allclose(b.supplies[name].mean, a.supplies[name].mean, rtol=1e-12, atol=1e-15)
    sa, sb = _supplies(tree), _supplies(_reverse(tree))
    for name in ("P", "E", "D"):
        np.testing.assert_allclose(sb[name].value, sa[name].value, rtol=1e-12, atol=1e-15)


def test_random_data_reversal_and_nonzero_supplies(rng):
    tree = _random_tree(rng, 30)
    sa, sb = _supplies(tree), _supplies(_reverse(tree))
    assert np.abs(sa["P"].value).max() > 0.1  # not a trivial case
    for name in ("P", "E", "D", "W"):
        np.testing.assert_allclose(sb[name].value, sa[name].value, rtol=1e-12, atol=1e-14)


@settings(max_examples=25, derandomize=True, deadline=None)
@given(C=st.tuples(*[st.floats(-100, 100)] * 3), seed=st.integers(0, 2**16))
def test_boosts_shift_W_by_P_dot_C(C, seed):
    from jumpcheck.bodies._base import boost

    rng = np.random.default_rng(seed)
    tree = _random_tree(rng, 12)
    tree["plus"]["mu"] = tree["minus"]["mu"]  # mass conserved
    tree["jump"]["t"] = rng.uniform(0, 5, 12)
    state = String.state(parse(tree))
    a = String.evaluate(state).supplies()
    b = String.evaluate(boost(state, np.array(C), state.t)).supplies()
    scale = lambda q: 1e-12 * (a[q].scale + b[q].scale) + 1e-12  # noqa: E731
    for q in ("P", "E", "D"):
        assert (np.abs(b[q].value - a[q].value).reshape(12, -1).max(axis=1) <= scale(q)).all()
    shift = b["W"].value - a["W"].value - a["P"].value @ np.array(C)
    assert (
        np.abs(shift)
        <= 1e-12 * (a["W"].scale + b["W"].scale + np.linalg.norm(a["P"].value, axis=1) * np.linalg.norm(C))
        + 1e-12
    ).all()


@settings(max_examples=25, derandomize=True, deadline=None)
@given(seed=st.integers(0, 2**16))
def test_rotations_rotate_P_and_keep_scalars(seed):
    from jumpcheck.bodies._base import rotate
    from jumpcheck.invariance import proper_rotation

    rng = np.random.default_rng(seed)
    Q = proper_rotation(seed)
    assert np.linalg.det(Q) == pytest.approx(1.0)
    state = String.state(parse(_random_tree(rng, 10)))
    a = String.evaluate(state).supplies()
    b = String.evaluate(rotate(state, Q)).supplies()
    np.testing.assert_allclose(b["P"].value, a["P"].value @ Q.T, rtol=1e-12, atol=1e-12)
    for q in ("E", "W", "D"):
        np.testing.assert_allclose(b[q].value, a[q].value, rtol=1e-12, atol=1e-12)


def test_mass_jump_fails_mass_and_galilean_invariance():
    tree = exact.lariat()
    tree["plus"]["mu"] = 0.1
    tree["minus"]["mu"] = 0.08
    case = jumpcheck.check(tree).cases[0]
    s0 = np.abs(tree["jump"]["s0_dot"])
    assert case.check("mass").status == "fail"
    assert case.check("mass").max_residual == pytest.approx(0.02 * s0.max())
    gal = case.invariance["galilean"]
    assert not gal.passed
    # a boost C changes P by [[mu]] s0_dot C: up to 0.02 · max|s0_dot| · |C|
    assert gal.max_change["P"] == pytest.approx(
        0.02 * (s0 * max(np.linalg.norm(b) for b in gal.boosts)).max(), rel=1e-9
    )
    assert "mass is not conserved" in gal.reason
    assert case.invariance["rotation"].passed
    assert not case.passed
    assert jumpcheck.check(tree).exit_code == 1
