"""The vectorized sheet kernels against an independent per-sample reference.

The reference is plain Python arithmetic on lists, one sample at a time, and
takes its tangent normal from the intrinsic formula ``ν_a = √a ε_ab θ^b``
(``θ^b = ∂lλ0^b / |X_l|``, ``ν^a = a^ab ν_b``, ``ν = ν^a X_a``) instead of the
kernel's cross products ``ν = θ × N``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jumpcheck.bodies.sheet import Sheet
from jumpcheck.documents import parse
from jumpcheck.kernels import sheet as k
from tests.helpers.sheets import random_tree

SETTINGS = settings(max_examples=25, derandomize=True, deadline=None, database=None)
SEEDS = st.integers(0, 2**32 - 1)


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _dot(u, v):
    return sum(ui * vi for ui, vi in zip(u, v, strict=True))


def _sub(u, v):
    return [ui - vi for ui, vi in zip(u, v, strict=True)]


def _reference_side(side, lam0_dot, lam0_l):
    X_a, X_t, sigma, mu = side["X_a"], side["X_t"], side["sigma"], side["mu"]
    a = [[_dot(X_a[i], X_a[j]) for j in range(2)] for i in range(2)]
    normal = _cross(X_a[0], X_a[1])
    sqrt_a = math.sqrt(_dot(normal, normal))
    X_l = [lam0_l[0] * X_a[0][c] + lam0_l[1] * X_a[1][c] for c in range(3)]
    length = math.sqrt(_dot(X_l, X_l))
    theta_up = [lam0_l[0] / length, lam0_l[1] / length]
    eps = [[0.0, 1.0], [-1.0, 0.0]]
    nu_a = [sqrt_a * sum(eps[i][j] * theta_up[j] for j in range(2)) for i in range(2)]
    det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    a_inv = [[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]]
    nu_up = [sum(a_inv[i][j] * nu_a[j] for j in range(2)) for i in range(2)]
    nu = [sum(nu_up[i] * X_a[i][c] for i in range(2)) for c in range(3)]
    V_n = sum(lam0_dot[i] * nu_a[i] for i in range(2))
    lam_X = [sum(lam0_dot[i] * X_a[i][c] for i in range(2)) for c in range(3)]
    traction = [sum(nu_a[i] * sigma[i][j] * X_a[j][c] for i in range(2) for j in range(2)) for c in range(3)]
    out = {
        "a": a,
        "sqrt_a": sqrt_a,
        "X_l": X_l,
        "nu": nu,
        "nu_a": nu_a,
        "nu_up": nu_up,
        "V_n": V_n,
        "spatial_velocity": [X_t[c] + lam_X[c] for c in range(3)],
        "line_velocity": [X_t[c] + V_n * nu[c] for c in range(3)],
        "along": _dot(lam_X, X_l),
        "across": _dot(lam_X, nu),
        # the flux form of eq. transport in coordinates: mu sqrt(a) (∂tλ0^1 ∂lλ0^2 - ∂tλ0^2 ∂lλ0^1)
        "mass": mu * sqrt_a * (lam0_dot[0] * lam0_l[1] - lam0_dot[1] * lam0_l[0]),
        "P": [traction[c] + mu * V_n * X_t[c] for c in range(3)],
        "W": _dot(traction, X_t) + 0.5 * mu * V_n * _dot(X_t, X_t),
    }
    if "X_ll" in side:
        out["geodesic"] = _dot(side["X_ll"], nu)
    return out


def reference(tree):
    """Every bracket of every sample, computed one sample at a time."""
    n = len(tree["jump"]["lam0_dot"])
    rows = []
    for i in range(n):
        lam0_dot = tree["jump"]["lam0_dot"][i].tolist()
        lam0_l = tree["jump"]["lam0_l"][i].tolist()
        sides = {}
        for label in ("plus", "minus"):
            side = {key: value[i].tolist() for key, value in tree[label].items()}
            sides[label] = (side, _reference_side(side, lam0_dot, lam0_l))
        (sp, p), (sm, m) = sides["plus"], sides["minus"]
        rows.append(
            {
                "plus": p,
                "minus": m,
                "position": _sub(sp["X"], sm["X"]),
                "curve_tangent": _sub(p["X_l"], m["X_l"]),
                "curve_curvature": _sub(sp["X_ll"], sm["X_ll"]),
                "curve_metric": _dot(p["X_l"], p["X_l"]) - _dot(m["X_l"], m["X_l"]),
                "velocity_compatibility": _sub(p["spatial_velocity"], m["spatial_velocity"]),
                "velocity_compatibility_normal": _sub(p["line_velocity"], m["line_velocity"]),
                "boundary_velocity": [p["along"] - m["along"], p["across"] - m["across"]],
                "geodesic_curvature": p["geodesic"] - m["geodesic"],
                "metric": [[p["a"][r][c] - m["a"][r][c] for c in range(2)] for r in range(2)],
                "mass": p["mass"] - m["mass"],
                "P": _sub(p["P"], m["P"]),
                "W": p["W"] - m["W"],
            }
        )
    return rows


def _evaluate(tree):
    return Sheet.evaluate(Sheet.state(parse(tree, "random.json")))


@SETTINGS
@given(SEEDS)
def test_geometry_matches_the_intrinsic_reference(seed):
    tree = random_tree(seed)
    ref = reference(tree)
    for label in ("plus", "minus"):
        geo = k.geometry(X_a=tree[label]["X_a"], lam0_l=tree["jump"]["lam0_l"])
        for key in ("a", "sqrt_a", "X_l", "nu", "nu_a", "nu_up"):
            expected = np.array([r[label][key] for r in ref])
            np.testing.assert_allclose(getattr(geo, key), expected, rtol=1e-9, atol=1e-12)
        # the Darboux frame is orthonormal and right-handed: ν × θ = N
        np.testing.assert_allclose(np.cross(geo.nu, geo.theta), geo.N, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(geo.nu, axis=-1), 1.0, rtol=1e-12)
        V_n = k.normal_speed(lam0_dot=tree["jump"]["lam0_dot"], nu_a=geo.nu_a)
        np.testing.assert_allclose(V_n, [r[label]["V_n"] for r in ref], rtol=1e-9, atol=1e-12)


VECTOR_CHECKS = (
    "position",
    "curve_tangent",
    "curve_curvature",
    "velocity_compatibility",
    "velocity_compatibility_normal",
)
SCALAR_CHECKS = ("curve_metric", "geodesic_curvature", "mass")


@SETTINGS
@given(SEEDS)
def test_every_check_matches_the_reference(seed):
    tree = random_tree(seed)
    ref = reference(tree)
    checks = _evaluate(tree).checks
    for check_id in (*VECTOR_CHECKS, *SCALAR_CHECKS):
        (component,) = checks[check_id]
        expected = np.array([r[check_id] for r in ref])
        np.testing.assert_allclose(component.value, expected, rtol=1e-9, atol=1e-12)
    along, across = checks["boundary_velocity"]
    expected = np.array([r["boundary_velocity"] for r in ref])
    np.testing.assert_allclose(along.value, expected[:, 0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(across.value, expected[:, 1], rtol=1e-9, atol=1e-12)
    (metric,) = checks["metric"]
    np.testing.assert_allclose(metric.value, [r["metric"] for r in ref], rtol=1e-9, atol=1e-12)


@SETTINGS
@given(SEEDS)
def test_momentum_and_energy_brackets_match_the_reference(seed):
    tree = random_tree(seed)
    ref = reference(tree)
    ev = _evaluate(tree)
    np.testing.assert_allclose(ev.brackets["P"].value, [r["P"] for r in ref], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(ev.brackets["W"].value, [r["W"] for r in ref], rtol=1e-9, atol=1e-12)
    sup = ev.supplies()
    X_t_sum = tree["plus"]["X_t"] + tree["minus"]["X_t"]
    E = np.array([r["W"] - 0.5 * _dot(r["P"], X_t_sum[i].tolist()) for i, r in enumerate(ref)])
    np.testing.assert_allclose(sup["E"].value, E, rtol=1e-9, atol=1e-12)
    w = np.array(
        [
            [
                (p + m) / 2
                for p, m in zip(r["plus"]["line_velocity"], r["minus"]["line_velocity"], strict=True)
            ]
            for r in ref
        ]
    )
    np.testing.assert_allclose(ev.kinematics.w, w, rtol=1e-9, atol=1e-12)
    speed = [(abs(r["plus"]["V_n"]) + abs(r["minus"]["V_n"])) / 2 for r in ref]
    np.testing.assert_allclose(ev.kinematics.speed, speed, rtol=1e-9, atol=1e-12)


@SETTINGS
@given(SEEDS)
def test_scales_bound_their_residuals(seed):
    """A scale is a sum of norms of the terms, so it is never below the residual."""
    ev = _evaluate(random_tree(seed))
    applied = [result for result in ev.checks.values() if not isinstance(result, str)]
    components = [c for result in applied for c in result] + [ev.brackets["P"], ev.brackets["W"]]
    for c in components:
        assert np.all(c.residual <= c.scale * (1 + 1e-12))
        assert np.all(c.scale > 0)


def test_reference_metric_residual_per_side():
    tree = random_tree(3)
    a = np.array([[2.0, 0.3], [0.3, 1.5]])
    tree["params"]["a"] = a
    _, plus_ref, minus_ref = _evaluate(tree).checks["metric"]
    for component, label in ((plus_ref, "plus"), (minus_ref, "minus")):
        X_a = tree[label]["X_a"]
        expected = np.einsum("nai,nbi->nab", X_a, X_a) - a
        np.testing.assert_allclose(component.value, expected, rtol=1e-12, atol=1e-14)


def test_a_hand_computed_static_fold():
    """A right-angle fold, orthonormal coordinates, at rest: P = s+ e_z - s- e_x."""
    e_x, e_y, e_z = np.eye(3)
    s_plus, s_minus = 0.7, 0.4
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": 1.0},
        "jump": {"lam0_dot": [0.0, 0.0], "lam0_l": [0.0, 1.0]},
        # plus: N = e_z × e_y = -e_x, ν = e_y × (-e_x) = e_z
        "plus": {"X": [0, 0, 0], "X_a": [e_z, e_y], "X_t": [0, 0, 0], "sigma": [[s_plus, 0.0], [0.0, 0.0]]},
        # minus: N = e_x × e_y = e_z, ν = e_y × e_z = e_x
        "minus": {"X": [0, 0, 0], "X_a": [e_x, e_y], "X_t": [0, 0, 0], "sigma": [[s_minus, 0.0], [0.0, 0.0]]},
    }
    ev = _evaluate(tree)
    np.testing.assert_allclose(ev.brackets["P"].value, [s_plus * e_z - s_minus * e_x], atol=1e-15)
    np.testing.assert_allclose(ev.brackets["W"].value, [0.0], atol=1e-15)


def test_a_hand_computed_lariat_through_a_right_angle():
    """T = 2, mu = 0.5, sigma^nn = mu T² = 2: every bracket side vanishes, P = 0, W = 0."""
    e_x, e_y, e_z = np.eye(3)
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": 0.5},
        "jump": {"lam0_dot": [-2.0, 0.0], "lam0_l": [0.0, 1.0]},
        "plus": {"X": [0, 0, 0], "X_a": [e_z, e_y], "X_t": 2 * e_z, "sigma": [[2.0, 0.0], [0.0, 5.0]]},
        "minus": {"X": [0, 0, 0], "X_a": [e_x, e_y], "X_t": 2 * e_x, "sigma": [[2.0, 0.0], [0.0, -1.0]]},
    }
    ev = _evaluate(tree)
    assert np.abs(ev.brackets["P"].value).max() == pytest.approx(0.0, abs=1e-15)
    assert ev.brackets["W"].value[0] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(ev.kinematics.w, [[0.0, 0.0, 0.0]], atol=1e-15)
    assert ev.kinematics.speed[0] == pytest.approx(2.0)
