"""acceleration_compatibility (docs/reference/spec.md §2.1): the time derivative of eq. ``compatibility`` along
``s = s0(t)``, ``[[X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s]] = 0``.

The identity is derived symbolically; the exact motions of :mod:`jumpcheck.exact.fields` (with
their second derivatives worked out here from ``X = Γ(s - s0(t))`` and the like) satisfy it; a
fit that is wrong at second order fails it by the amount derived in the test.
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.exact import fields as exact
from jumpcheck.kernels import string as k

TOL = 1e-12


def test_the_formula_is_the_time_derivative_of_compatibility():
    """d/dt [X_t + s0_dot X_s] at s = s0(t), for any X(s, t) and s0(t)."""
    sp = pytest.importorskip("sympy")
    s, t = sp.symbols("s t", real=True)
    s0 = sp.Function("s0")(t)
    X = sp.Function("X")
    w = (X(s, t).diff(t) + s0.diff(t) * X(s, t).diff(s)).subs(s, s0)
    formula = (
        X(s, t).diff(t, 2)
        + 2 * s0.diff(t) * X(s, t).diff(s, t)
        + s0.diff(t) ** 2 * X(s, t).diff(s, 2)
        + s0.diff(t, 2) * X(s, t).diff(s)
    ).subs(s, s0)
    assert sp.simplify(sp.expand(w.diff(t).doit() - formula.doit())) == 0


def _with_acceleration(tree, sides):
    """``tree`` (exact limits) with each side's X_tt, X_ts, X_ss and jump.s0_ddot added."""
    for label, extra in sides.items():
        tree[label].update({name: np.asarray(v).tolist() for name, v in extra.items()})
    return tree


class _AcceleratingLariat(exact.Lariat):
    """The lariat's shape with the flow speeding up, s0 = s_mid - T t - ½ a t²: the kinematics
    of X = Γ(s - s0(t)) (the tension μT² + μ ṫ ell would make it solve its bulk equation; only
    the kinematics enter here)."""

    def s0(self, t):
        return exact._quadratic(t, 0.5 * self.length, -self.T, -0.8)


def _flow(curve, ell, s0_dot, s0_ddot):
    """X = Γ(s - s0(t)): X_ss = Γ'', X_ts = -s0_dot Γ'', X_tt = s0_dot² Γ'' - s0_ddot Γ'."""
    d1, d2 = curve.d(ell, 1), curve.d(ell, 2)
    return {
        "X_ss": d2,
        "X_ts": -s0_dot[:, None] * d2,
        "X_tt": (s0_dot**2)[:, None] * d2 - s0_ddot[:, None] * d1,
    }


@pytest.mark.parametrize("motion", [exact.Lariat(), _AcceleratingLariat()], ids=["steady", "accelerating"])
def test_lariat(motion):
    t = np.linspace(-0.4, 0.4, 9)
    _, s0_dot, s0_ddot = motion.s0(t)
    ell = np.zeros_like(t)
    tree = motion.limits(t)
    tree["jump"]["s0_ddot"] = s0_ddot.tolist()
    tree = _with_acceleration(
        tree, {lab: _flow(motion.curves[lab], ell, s0_dot, s0_ddot) for lab in ("plus", "minus")}
    )
    case = jumpcheck.check(tree).cases[0]
    check = case.check("acceleration_compatibility")
    assert check.status == "pass" and check.equation == "compatibility"
    assert check.max_residual <= TOL
    # each side's value is zero on its own: the corner is fixed in space
    for label in ("plus", "minus"):
        side = {**_flow(motion.curves[label], ell, s0_dot, s0_ddot), "X_s": motion.curves[label].d(ell, 1)}
        assert np.abs(k.spatial_acceleration(**side, s0_dot=s0_dot, s0_ddot=s0_ddot).value).max() <= TOL
    assert case.invariance["galilean"].passed and case.invariance["rotation"].passed


def test_fold_with_an_accelerating_front():
    """The semi-quiescent fold (its front's speed oscillates): plus at rest on the helix Γ,
    minus X = Γ(s) - (s - s0(t)) D, so X_tt- = s0_ddot D, X_ts- = 0, X_ss± = Γ''; both sides give
    the front's acceleration s0_dot² Γ'' + s0_ddot Γ'."""
    motion = exact.Fold()
    t = np.linspace(-0.5, 0.5, 11)
    s0, s0_dot, s0_ddot = motion.s0(t)
    u = s0 - 0.5 * motion.length
    d1, d2 = motion.helix.d(u, 1), motion.helix.d(u, 2)
    zero = np.zeros_like(d1)
    tree = motion.limits(t)
    tree["jump"]["s0_ddot"] = s0_ddot.tolist()
    tree = _with_acceleration(
        tree,
        {
            "plus": {"X_tt": zero, "X_ts": zero, "X_ss": d2},
            "minus": {"X_tt": s0_ddot[:, None] * motion.D, "X_ts": zero, "X_ss": d2},
        },
    )
    case = jumpcheck.check(tree).cases[0]
    assert case.check("acceleration_compatibility").status == "pass"
    assert np.abs(s0_ddot).max() > 1.0  # the front does accelerate
    plus = k.spatial_acceleration(X_tt=zero, X_ts=zero, X_ss=d2, X_s=d1, s0_dot=s0_dot, s0_ddot=s0_ddot)
    expected = (s0_dot**2)[:, None] * d2 + s0_ddot[:, None] * d1
    assert np.abs(plus.value - expected).max() <= TOL


class _AcceleratingCayley(exact.Cayley):
    """Cayley's chain drawn ever faster: s0 = s_mid - v t - ½ a t²."""

    def s0(self, t):
        return exact._quadratic(t, 0.5 * self.length, -self.v, -1.3)


def test_cayley_with_an_accelerating_pick_up():
    """The chain leaves a heap at rest through a pick-up point fixed in space: the chain side's
    spatial velocity and acceleration of that point vanish, X_t + s0_dot X_s = 0 and
    X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s = 0, while v = -s0_dot grows. With the heap a
    reservoir (no second side to match) the document's check is n/a."""
    motion = _AcceleratingCayley()
    t = np.linspace(-0.5, 0.5, 11)
    _, s0_dot, s0_ddot = motion.s0(t)
    ell = np.zeros_like(t)
    chain = _flow(motion.curve, ell, s0_dot, s0_ddot)
    X_s = motion.curve.d(ell, 1)
    value = k.spatial_acceleration(**chain, X_s=X_s, s0_dot=s0_dot, s0_ddot=s0_ddot)
    assert np.abs(value.value).max() <= TOL * value.scale.max()
    assert np.ptp(s0_dot) > 1.0
    tree = motion.limits(t)
    tree["jump"]["s0_ddot"] = s0_ddot.tolist()
    tree = _with_acceleration(tree, {"plus": chain})
    case = jumpcheck.check(tree).cases[0]
    check = case.check("acceleration_compatibility")
    assert check.status == "n/a" and "reservoir" in check.reason


def test_a_second_order_fit_that_is_wrong_is_caught():
    """X_ss of the fold's plus side from a least-squares parabola in s over a window of 1.2 on
    the helix (too wide for its curvature 0.5 and torsion 0.45): its error δ enters the residual
    as s0_dot² δ exactly, and fails; the first-order limits (X, X_s, X_t) stay exact, so
    velocity_compatibility still passes."""
    motion = exact.Fold()
    t = np.linspace(-0.5, 0.5, 11)
    s0, s0_dot, s0_ddot = motion.s0(t)
    u = s0 - 0.5 * motion.length
    d2 = motion.helix.d(u, 2)
    ell = np.linspace(0.0, 1.2, 25)
    fitted = np.empty_like(d2)
    for i, ui in enumerate(u):  # the reference: a plain loop of polynomial fits
        values = motion.helix.d(ui + ell, 0)
        fitted[i] = [2.0 * np.polyfit(ell, values[:, c], 2)[0] for c in range(3)]
    delta = fitted - d2
    zero = np.zeros_like(d2)
    tree = motion.limits(t)
    tree["jump"]["s0_ddot"] = s0_ddot.tolist()
    tree = _with_acceleration(
        tree,
        {
            "plus": {"X_tt": zero, "X_ts": zero, "X_ss": fitted},
            "minus": {"X_tt": s0_ddot[:, None] * motion.D, "X_ts": zero, "X_ss": d2},
        },
    )
    case = jumpcheck.check(tree).cases[0]
    check = case.check("acceleration_compatibility")
    assert check.status == "fail"
    expected = np.max(s0_dot**2 * np.linalg.norm(delta, axis=1))
    assert check.max_residual == pytest.approx(expected, rel=1e-9)
    assert np.linalg.norm(delta, axis=1).min() > 1e-3  # the fit is wrong at second order
    assert case.check("velocity_compatibility").status == "pass"


def test_elastica_peel_with_an_accelerating_contact():
    """The elastica peeled from a straight bond (its contact's speed oscillates): the bond
    X = origin + (s - s_mid) e is at rest; the tape X = drift(s0) + Γ(s - s0) has
    X_tt = s0_ddot (e - Γ') + s0_dot² Γ''. Both sides give the contact's acceleration s0_ddot e."""
    motion = exact.Peel()
    t = np.linspace(-0.5, 0.5, 11)
    _, s0_dot, s0_ddot = motion.s0(t)
    ell = np.zeros_like(t)
    d1, d2 = motion.curve.d(ell, 1), motion.curve.d(ell, 2)
    tree = motion.limits(t)
    tree["jump"]["s0_ddot"] = s0_ddot.tolist()
    tree["plus"]["X_tt"] = (s0_ddot[:, None] * (motion.e - d1) + (s0_dot**2)[:, None] * d2).tolist()
    tree["minus"]["X_tt"] = np.zeros((t.size, 3)).tolist()
    case = jumpcheck.check(tree).cases[0]
    check = case.check("acceleration_compatibility")
    assert check.status == "pass" and check.max_residual <= TOL
    side = {name: np.asarray(tree["minus"][name]) for name in ("X_tt", "X_ts", "X_ss", "X_s")}
    value = k.spatial_acceleration(**side, s0_dot=s0_dot, s0_ddot=s0_ddot).value
    assert value == pytest.approx(s0_ddot[:, None] * motion.e, abs=TOL)
    # without s0_ddot the check says what is missing
    del tree["jump"]["s0_ddot"]
    reason = jumpcheck.check(tree).cases[0].check("acceleration_compatibility").reason
    assert "jump.s0_ddot" in reason


def test_needs_every_field():
    motion = exact.Lariat()
    tree = motion.limits(np.zeros(1))
    tree["plus"]["X_tt"] = [0.0, 0.0, 0.0]
    check = jumpcheck.check(tree).cases[0].check("acceleration_compatibility")
    assert check.status == "n/a"
    assert "minus.X_tt" in check.reason and "plus.X_ts" in check.reason and "jump.s0_ddot" in check.reason


# --- extracted documents ----------------------------------------------------------------------


def _extracted(motion, n=200, **options):
    from jumpcheck import extract
    from jumpcheck.documents import parse

    return extract(parse(exact.sample(motion, n, **options)))


@pytest.mark.parametrize("velocities", [True, False], ids=["X_t given", "X only"])
def test_extraction_writes_the_second_derivatives_of_the_fold(velocities):
    """Every extracted frame, those at the record's ends included, gets X_tt, X_ts, X_ss with
    their uncertainties and s0_ddot: within a few δ of the exact values (derived above for the
    fold), and the check is not failed by exact fields."""
    motion = exact.Fold()
    result = _extracted(motion, X_t=velocities)
    tree = result.tree
    assert result.info["acceleration"] == {"written": True, "fields": ["X_ss", "X_ts", "X_tt", "s0_ddot"]}
    t = np.asarray(tree["jump"]["t"])
    s0, _, s0_ddot = motion.s0(t)
    u = s0 - 0.5 * motion.length
    exact_limits = {
        "plus": {"X_ss": motion.helix.d(u, 2), "X_ts": 0 * u[:, None], "X_tt": 0 * u[:, None]},
        "minus": {"X_ss": motion.helix.d(u, 2), "X_ts": 0 * u[:, None], "X_tt": s0_ddot[:, None] * motion.D},
    }
    for label, limits in exact_limits.items():
        side = tree[label]
        for name, want in limits.items():
            error = np.abs(np.asarray(side[name]) - want)
            delta = np.asarray(side["uncertainty"][name])
            assert (error <= 3.0 * delta + 1e-9).all(), (label, name, float(error.max()))
            assert delta.max() < 0.05  # a measurement, not a shrug
    error = np.abs(np.asarray(tree["jump"]["s0_ddot"]) - s0_ddot)
    assert (error <= 3.0 * np.asarray(tree["jump"]["uncertainty"]["s0_ddot"]) + 1e-9).all()
    case = jumpcheck.check(tree).cases[0]
    assert case.check("acceleration_compatibility").status in ("pass", "inconclusive")
    if not velocities:  # the ends of the record have no time window for X_t: not extracted
        assert t.size < len(exact.sample(motion, 200)["fields"]["t"])


def test_extraction_with_a_track_fit_wrong_at_second_order_is_caught():
    """The fold's front accelerates (s0_ddot up to U a ω = 1.2); a track fitted by a straight line
    (constant speed, s0_ddot = 0 with no uncertainty) leaves s0_ddot [[X_s]] = s0_ddot D in the
    bracket: the check fails by max |s0_ddot| |D|, beyond the limits' own uncertainty."""
    motion = exact.Fold()
    tree = _extracted(motion).tree
    s0_ddot = np.asarray(tree["jump"]["s0_ddot"])
    tree["jump"]["s0_ddot"] = np.zeros_like(s0_ddot)
    tree["jump"]["uncertainty"]["s0_ddot"] = np.zeros_like(s0_ddot)
    case = jumpcheck.check(tree).cases[0]
    check = case.check("acceleration_compatibility")
    assert check.status == "fail"
    _, _, exact_ddot = motion.s0(np.asarray(tree["jump"]["t"]))
    assert check.max_residual == pytest.approx(np.abs(exact_ddot).max() * np.linalg.norm(motion.D), rel=0.02)
    assert case.check("velocity_compatibility").status != "fail"  # first order is fine


def test_extracted_elastica_peel_gets_the_check():
    motion = exact.Peel()
    result = _extracted(motion)
    assert result.info["acceleration"]["written"]
    tree = result.tree
    t = np.asarray(tree["jump"]["t"])
    _, s0_dot, s0_ddot = motion.s0(t)
    d1, d2 = motion.curve.d(0 * t, 1), motion.curve.d(0 * t, 2)
    want = s0_ddot[:, None] * (motion.e - d1) + (s0_dot**2)[:, None] * d2
    error = np.abs(np.asarray(tree["plus"]["X_tt"]) - want)
    assert (error <= 3.0 * np.asarray(tree["plus"]["uncertainty"]["X_tt"]) + 1e-9).all()
    case = jumpcheck.check(tree).cases[0]
    assert case.check("acceleration_compatibility").status in ("pass", "inconclusive")
