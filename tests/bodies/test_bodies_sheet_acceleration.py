"""acceleration_compatibility of a sheet (docs/reference/spec.md §2.1, §2.2): the time derivative of eq.
``velocityjumpsurf`` along the line ``λ0(l, t)`` at fixed l,
``[[X_tt + 2 lam0_dot^a X_ta + lam0_dot^a lam0_dot^b X_ab + lam0_ddot^a X_a]] = 0``.

The identity is derived here with sympy; the exact motions (a fold the sheet flows through, and a
peel with a curved front, each steady and accelerating) are written in closed form, every field
is differentiated symbolically, and each side's kernel value must equal the line point's
acceleration ``d²/dt² X(λ0(l, t), t)`` to 1e-12; a fit that is wrong at second order fails by the
amount derived here."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import jumpcheck
from jumpcheck.bodies.sheet import Sheet
from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError
from jumpcheck.kernels import sheet as k

TOL = 1e-12
L1, L2, T, ELL = sp.symbols("lambda1 lambda2 t l", real=True)


def test_the_formula_is_the_time_derivative_of_velocityjumpsurf():
    """d/dt [X_t + ∂tλ0^a ∂aX] at λ = λ0(l, t), for any X(λ, t) and λ0(l, t): both sides involve
    derivatives up to the second only, so a generic quadratic X (symbolic coefficients, each
    component) and a generic quadratic λ0 stand for any smooth ones."""
    variables = (L1, L2, T)
    monomials = [L1**i * L2**j * T**m for i in range(3) for j in range(3) for m in range(3) if i + j + m <= 2]
    X = sp.Matrix([sum(sp.Symbol(f"c{q}_{p}") * mono for p, mono in enumerate(monomials)) for q in range(3)])
    lam = [
        sum(
            sp.Symbol(f"g{a}_{p}") * ELL**i * T**m
            for p, (i, m) in enumerate([(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)])
        )
        for a in range(2)
    ]
    at = {L1: lam[0], L2: lam[1]}
    coordinates = variables[:2]
    velocity = (
        X.diff(T) + sum((lam[a].diff(T) * X.diff(coordinates[a]) for a in range(2)), sp.zeros(3, 1))
    ).subs(at)
    formula = (
        X.diff(T, 2)
        + 2 * sum((lam[a].diff(T) * X.diff(T, coordinates[a]) for a in range(2)), sp.zeros(3, 1))
        + sum(
            (
                lam[a].diff(T) * lam[b].diff(T) * X.diff(coordinates[a], coordinates[b])
                for a in range(2)
                for b in range(2)
            ),
            sp.zeros(3, 1),
        )
        + sum((lam[a].diff(T, 2) * X.diff(coordinates[a]) for a in range(2)), sp.zeros(3, 1))
    ).subs(at)
    assert (velocity.diff(T) - formula).expand() == sp.zeros(3, 1)
    # and it is d²/dt² of the line's position X(λ0(l, t), t)
    assert (X.subs(at).diff(T, 2) - formula).expand() == sp.zeros(3, 1)


def _front(speed, accel):
    """s0(t) = speed t + ½ accel t²: steady when accel = 0."""
    return speed * T + sp.Rational(1, 2) * accel * T**2


def fold(speed=-1.3, accel=0.0, alpha=2.1, rho=0.7):
    """A sheet flowing through a straight fold line at λ1 = s0(t): the minus side straight at
    angle ``alpha``, the plus side an arc of radius ``rho`` (both unit speed in λ1), every
    material point moving along its arm (the lariat's kinematics, X = Γ±(λ1 - s0(t)) + λ2 e_y)."""
    s0 = _front(speed, accel)
    u = L1 - s0
    minus = sp.Matrix([u * sp.cos(alpha), L2, u * sp.sin(alpha)])
    plus = sp.Matrix([rho * sp.sin(u / rho), L2, rho * (1 - sp.cos(u / rho))])
    return plus, minus, (s0, ELL)


def peel(speed=0.8, accel=0.0, theta=2.0, kappa=0.3, slide=0.5):
    """A sheet peeled off a substrate at rest along a curved front ``λ1 = f = s0(t) + kappa (λ2 -
    slide t)²`` that also slides along itself: the bonded side ``X = (λ1, λ2, 0)``, the peeled
    side ``X = (f, λ2, 0) + (f - λ1) q`` with ``q = (-cos θ, 0, sin θ)``, so that both meet on the
    front at every instant; the line ``λ0(l, t) = (s0 + kappa l², l + slide t)``."""
    s0 = _front(speed, accel)
    f = s0 + kappa * (L2 - slide * T) ** 2
    q = sp.Matrix([-sp.cos(theta), 0, sp.sin(theta)])
    plus = sp.Matrix([f, L2, 0]) + (f - L1) * q
    minus = sp.Matrix([L1, L2, 0])
    return plus, minus, (s0 + kappa * ELL**2, ELL + slide * T)


#: where along the line (l) and when (t) the motions are sampled
LS, TS = np.linspace(-0.6, 0.9, 4), np.array([0.0, 0.4, 1.1])


def document(motion, ls=LS, ts=TS):
    """The sheet jump document of ``motion`` at every (l, t), each field differentiated from the
    closed form; and each side's line acceleration ``d²/dt² X(λ0(l, t), t)`` there."""
    plus, minus, lam0 = motion
    lam0 = sp.Matrix(lam0)
    at = {L1: lam0[0], L2: lam0[1]}
    grid_l, grid_t = (a.ravel() for a in np.meshgrid(ls, ts))
    n = grid_l.size

    def vectors(expr):  # a column of sympy expressions at the line -> (n, rows)
        column = sp.Matrix(expr).subs(at)
        parts = [sp.lambdify((ELL, T), e, "numpy")(grid_l, grid_t) for e in column]
        return np.stack([np.broadcast_to(np.asarray(p, dtype=float), (n,)) for p in parts], -1)

    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "name": "sheet acceleration",
        "params": {"mu": 0.3},
        "jump": {
            "lam0_dot": vectors(lam0.diff(T)),
            "lam0_l": vectors(lam0.diff(ELL)),
            "lam0_ddot": vectors(lam0.diff(T, 2)),
            "t": grid_t,
        },
    }
    accelerations = {}
    for label, X in (("plus", plus), ("minus", minus)):
        derivative = [X.diff(L1), X.diff(L2)]
        tree[label] = {
            "X": vectors(X),
            "X_a": np.stack([vectors(d) for d in derivative], 1),
            "X_t": vectors(X.diff(T)),
            "sigma": np.tile([[0.5, 0.1], [0.1, 0.2]], (n, 1, 1)),
            "X_tt": vectors(X.diff(T, 2)),
            "X_ta": np.stack([vectors(d.diff(T)) for d in derivative], 1),
            "X_ab": np.stack([np.stack([vectors(d.diff(c)) for c in (L1, L2)], 1) for d in derivative], 1),
        }
        accelerations[label] = vectors(X.subs(at).diff(T, 2))
    return tree, accelerations


MOTIONS = {
    "fold steady": lambda: fold(),
    "fold accelerating": lambda: fold(accel=0.9),
    "peel steady": lambda: peel(),
    "peel accelerating": lambda: peel(accel=-1.7),
}


@pytest.mark.parametrize("name", MOTIONS)
def test_exact_folds_and_peels_have_one_acceleration_for_the_line(name):
    tree, accelerations = document(MOTIONS[name]())
    state = Sheet.state(parse(tree))
    for label in ("plus", "minus"):
        side = getattr(state, label)
        one = k.spatial_acceleration(
            X_tt=side.X_tt,
            X_ta=side.X_ta,
            X_ab=side.X_ab,
            X_a=side.X_a,
            lam0_dot=state.lam0_dot,
            lam0_ddot=state.lam0_ddot,
        )
        value = sum(one.values)
        assert np.abs(value - accelerations[label]).max() <= TOL * max(1.0, np.abs(value).max())
    (residual,) = Sheet.evaluate(state).checks["acceleration_compatibility"]
    assert np.abs(residual.value).max() <= TOL * residual.scale.max()
    check = jumpcheck.check(tree).cases[0].check("acceleration_compatibility")
    assert check.status.value == "pass" and check.max_residual <= TOL
    assert residual.scale.min() > 0.1  # the terms are not zero one by one
    if "accelerating" in name:
        assert np.abs(tree["jump"]["lam0_ddot"]).max() > 0.1
    if name == "peel accelerating":  # the front accelerates in space (the fold's line stays put)
        assert np.abs(accelerations["plus"]).max() > 0.1


def test_a_fit_wrong_at_second_order_is_caught():
    """A bias ``d`` of the plus side's ∂1∂1X moves its line acceleration by ``(∂tλ0^1)² d``;
    one of its ∂t∂1X by ``2 ∂tλ0^1 d``: the check fails by exactly those."""
    d = np.array([0.0, 0.0, 0.02])
    for field, factor in (("X_ab", lambda u: u**2), ("X_ta", lambda u: 2 * np.abs(u))):
        tree, _ = document(MOTIONS["peel accelerating"]())
        if field == "X_ab":
            tree["plus"]["X_ab"][:, 0, 0] += d
        else:
            tree["plus"]["X_ta"][:, 0] += d
        check = jumpcheck.check(tree).cases[0].check("acceleration_compatibility")
        expected = (factor(tree["jump"]["lam0_dot"][:, 0]) * np.linalg.norm(d)).max()
        assert check.status.value == "fail"
        assert abs(check.max_residual - expected) <= TOL * 10


def test_without_the_second_derivatives_the_check_does_not_apply():
    tree, _ = document(MOTIONS["fold steady"]())
    del tree["minus"]["X_ab"], tree["jump"]["lam0_ddot"]
    check = jumpcheck.check(tree).cases[0].check("acceleration_compatibility")
    assert check.status.value == "n/a" and "minus.X_ab" in check.reason and "jump.lam0_ddot" in check.reason


def test_second_derivatives_that_do_not_commute_are_rejected():
    tree, _ = document(MOTIONS["fold steady"]())
    tree["plus"]["X_ab"][2, 0, 1] += [0.0, 0.1, 0.0]
    with pytest.raises(JumpcheckError) as err:
        parse(tree)
    assert err.value.field == "plus.X_ab" and err.value.index == (2,)
