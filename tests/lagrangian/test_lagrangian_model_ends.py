"""Model bodies at free and driven ends (void sides) and their acceleration_compatibility
(docs/reference/spec.md §2.1; docs/how-to/lagrangian.md).

The acceleration identity is derived here with sympy, ``d²/dt² F(s0(t), t)`` for a field F on
each side, and compared with the model body's residual; a further field's identity is checked on
a motion made in the test. The comparison of whole reports with the built-in string and elastica
(free ends, driven ends, exact lariat and Cayley motions) is in test_lagrangian_bodies.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError
from jumpcheck.lagrangian.body import model_body
from jumpcheck.readers import read_tree
from tests.helpers import SAMPLES
from tests.helpers.lagrangian import TWIST


def _second_derivative_along_s0():
    """``d²/dt² F(s0(t), t)`` at a time b, derived by sympy: a function of (F_tt, F_ts, F_ss, F_s,
    s0_dot, s0_ddot). Only second-order jets enter, so F is its Taylor polynomial at (s0(b), b)
    and s0 its own: the result holds for every smooth F and s0."""
    t, a, b = sp.symbols("t a b", real=True)
    F_tt, F_ts, F_ss, F_s, F_t, s0_dot, s0_ddot = sp.symbols(
        "F_tt F_ts F_ss F_s F_t s0_dot s0_ddot", real=True
    )
    s0 = a + s0_dot * (t - b) + s0_ddot * (t - b) ** 2 / 2
    u, v = s0 - a, t - b
    F = F_s * u + F_t * v + F_ss * u**2 / 2 + F_ts * u * v + F_tt * v**2 / 2
    along = sp.expand(F.diff(t, 2).subs(t, b))
    assert along.free_symbols == {F_tt, F_ts, F_ss, F_s, s0_dot, s0_ddot}
    return sp.lambdify((F_tt, F_ts, F_ss, F_s, s0_dot, s0_ddot), along, "math")


def test_the_model_residual_is_the_second_derivative_of_x_along_the_discontinuity():
    """Random jets on both sides: the derived string's acceleration_compatibility residual is,
    per sample and component, the jump of sympy's d²/dt² X(s0(t), t) (an explicit loop)."""
    along = _second_derivative_along_s0()
    rng = np.random.default_rng(21)
    n = 7
    body = model_body("string")
    jets = ("X_tt", "X_ts", "X_ss", "X_s")
    sides = {
        label: {name: rng.normal(size=(n, 3)) for name in (*jets, "X", "X_t")} for label in ("plus", "minus")
    }
    s0_dot, s0_ddot = rng.normal(size=n), rng.normal(size=n)
    state = body._state_class(
        plus=body._side_class(**sides["plus"], sigma=rng.normal(size=n), mu=np.ones(1)),
        minus=body._side_class(**sides["minus"], sigma=rng.normal(size=n), mu=np.ones(1)),
        s0_dot=s0_dot,
        s0_ddot=s0_ddot,
    )
    (got,) = body.evaluate(state).checks["acceleration_compatibility"]
    want = np.empty((n, 3))
    for i in range(n):
        for c in range(3):
            value = {
                label: along(*(sides[label][name][i, c] for name in jets), s0_dot[i], s0_ddot[i])
                for label in sides
            }
            want[i, c] = value["plus"] - value["minus"]
    np.testing.assert_allclose(got.value, want, rtol=1e-12, atol=1e-12)
    assert np.abs(want).min() > 1e-3  # random jets: every component is a real test


def _twist(tmp_path):
    path = tmp_path / "twist.py"
    path.write_text(TWIST)
    return path


def _twisting_motion(n=9):
    """Each side's φ = g(t) + α± (s − s0(t)) + β± (s − s0(t))², continuous at s0 (both g(t));
    its jets at s0 by sympy; g = sin 2t, s0 = 0.3 t + 0.4 t²."""
    s, t = sp.symbols("s t", real=True)
    s0 = sp.Rational(3, 10) * t + sp.Rational(2, 5) * t**2
    g = sp.sin(2 * t)
    times = np.linspace(-0.5, 0.5, n)
    sides = {}
    for label, (a, b) in {"plus": (0.7, -1.1), "minus": (-0.4, 0.9)}.items():
        phi = g + a * (s - s0) + b * (s - s0) ** 2
        jets = {
            "phi": phi,
            "phi_s": phi.diff(s),
            "phi_t": phi.diff(t),
            "phi_ts": phi.diff(t, s),
            "phi_ss": phi.diff(s, 2),
            "phi_tt": phi.diff(t, 2),
        }
        sides[label] = {
            name: np.array([float(e.subs(s, s0).subs(t, ti)) for ti in times]) for name, e in jets.items()
        }
    rates = {
        name: np.array([float(e.subs(t, ti)) for ti in times])
        for name, e in (("s0_dot", s0.diff(t)), ("s0_ddot", s0.diff(t, 2)))
    }
    return sides, rates


def _twist_tree(rng, sides, rates):
    n = rates["s0_dot"].size
    out = {}
    for label, phi in sides.items():
        X_s = rng.normal(size=(n, 3))
        out[label] = {
            "X": np.zeros((n, 3)),
            "X_s": X_s / np.linalg.norm(X_s, axis=1)[:, None],
            "X_t": rng.normal(size=(n, 3)),
            "sigma": rng.normal(size=n),
            **phi,
        }
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "params": {"mu": 1.0, "rho": 0.5, "k": 2.0},
        "jump": rates,
        **out,
    }


def test_a_further_continuous_field_has_its_own_acceleration_compatibility(tmp_path):
    """The twist angle φ of a twisting string is continuous: phi_acceleration_compatibility holds
    on a motion continuous at s0(t) to 1e-12 (it is g''(t) on both sides), fails by |δ| when
    phi_tt+ is off by δ, and follows phi_rate_compatibility in the report."""
    path = _twist(tmp_path)
    sides, rates = _twisting_motion()
    tree = _twist_tree(np.random.default_rng(3), sides, rates)
    case = jumpcheck.check(tree, model=path).cases[0]
    ids = [c.id for c in case.checks]
    assert ids.index("phi_acceleration_compatibility") == ids.index("phi_rate_compatibility") + 1
    assert ids.index("acceleration_compatibility") == ids.index("velocity_compatibility") + 1
    check = case.check("phi_acceleration_compatibility")
    assert check.status == "pass" and check.max_residual <= 1e-12
    assert case.check("phi_rate_compatibility").status == "pass"
    # X gives no X_tt, X_ts, X_ss: the position's is n/a and says what is missing
    assert "plus.X_tt" in case.check("acceleration_compatibility").reason
    delta = 1e-3 * np.arange(1, 10)
    tree["plus"]["phi_tt"] = tree["plus"]["phi_tt"] + delta
    wrong = jumpcheck.check(tree, model=path).cases[0].check("phi_acceleration_compatibility")
    assert wrong.status == "fail" and wrong.max_residual == pytest.approx(delta.max(), rel=1e-9)
    del tree["jump"]["s0_ddot"]
    reason = jumpcheck.check(tree, model=path).cases[0].check("phi_acceleration_compatibility").reason
    assert reason.startswith("needs phi_tt, phi_ts, phi_ss on both sides") and "jump.s0_ddot" in reason


def test_a_free_end_of_a_further_field_model_makes_every_bracket_vanish(tmp_path):
    """At a free end of the twisting string P, W and φ's supply Q vanish: the void side's fluxes
    are zero, so Q = −(k phi_s + rho s0_dot phi_t) of the minus side at a plus void end (the
    derivation's flux, here by hand), and a driven end reports it."""
    path = _twist(tmp_path)
    sides, rates = _twisting_motion()
    tree = _twist_tree(np.random.default_rng(4), sides, rates)
    tree["plus"] = {"void": True, "driven": True}
    case = jumpcheck.check(tree, model=path, per_sample=True).cases[0]
    assert case.declared["end"] == {"side": "plus", "kind": "driven", "vanish": []}
    minus = tree["minus"]
    Q = -(2.0 * minus["phi_s"] + 0.5 * rates["s0_dot"] * minus["phi_t"])
    np.testing.assert_allclose(case.supplies["Q"].values, Q, rtol=1e-12)
    P = -(minus["sigma"][:, None] * minus["X_s"] + rates["s0_dot"][:, None] * minus["X_t"])
    np.testing.assert_allclose(case.supplies["P"].values, P, rtol=1e-12, atol=1e-15)
    for check in ("position", "velocity_compatibility", "phi_continuity", "phi_acceleration_compatibility"):
        assert case.check(check).status == "n/a" and "void" in case.check(check).reason
    assert case.check("inextensibility").status == "pass"  # the material side's constraint
    free = jumpcheck.check({**tree, "plus": {"void": True}}, model=path).cases[0]
    assert free.declared["end"] == {"side": "plus", "kind": "free", "vanish": ["P", "Q", "W"]}
    assert free.check("Q").status == "fail" and free.check("Q").max_residual == pytest.approx(np.abs(Q).max())
    assert model_body(str(path)).void_sides


def test_the_bad_free_end_fails_by_its_tension():
    """string-bad-free-end as the derived string: at s0_dot = 0 the end's flux is σ X_s, so
    momentum fails by max |σ| (|X_s| = 1), exactly as the built-in string's boundarymomentum."""
    tree = read_tree(str(SAMPLES / "string-bad-free-end.json"))
    case = jumpcheck.check({**tree, "body": "model", "model": "string"}).cases[0]
    sigma = np.asarray(tree["minus"]["sigma"], float)
    X_s = np.asarray(tree["minus"]["X_s"], float)
    momentum = case.check("momentum")
    assert momentum.status == "fail" and momentum.equation == "boundarymomentum"
    assert momentum.max_residual == pytest.approx(
        np.max(np.abs(sigma) * np.linalg.norm(X_s, axis=1)), rel=1e-12
    )
    assert case.check("energy").equation == "boundaryenergy"


def _model_tree(**sides):
    tree = read_tree(str(SAMPLES / "string-whip-tip.json"))
    return {**tree, "body": "model", "model": "string", **sides}


@pytest.mark.parametrize(
    ("sides", "field", "message"),
    [
        ({"plus": {"void": True, "X": [0.0, 0.0, 0.0]}}, "plus.X", "a void side has no material"),
        ({"plus": {"void": True, "X_tt": [0.0, 0.0, 0.0]}}, "plus.X_tt", "a void side has no material"),
        ({"plus": {"void": True, "mu": 1.0}}, "plus.mu", "a void side has no material"),
        (
            {"plus": {"void": True, "reservoir": True}},
            "plus.reservoir",
            r"reservoir \(material at rest\) or void",
        ),
        ({"plus": {"void": True}, "minus": {"void": True}}, "minus.void", "at most one side may be void"),
        # a heap at rest with nothing beyond it: no material at the end (it used to crash both)
        (
            {"plus": {"void": True}, "minus": {"reservoir": True}},
            "minus.reservoir",
            "needs material on the minus",
        ),
        ({"plus": {"driven": True}}, "plus.driven", "only a void side"),
    ],
)
def test_void_sides_of_a_model_are_validated_as_the_built_in_bodies(sides, field, message):
    tree = _model_tree(**sides)
    with pytest.raises(JumpcheckError, match=message) as err:
        parse(tree)
    assert err.value.field == field
    if field != "plus.X_tt":  # the built-in string's validation says the same
        with pytest.raises(JumpcheckError, match=message) as hand:
            parse({k: v for k, v in tree.items() if k != "model"} | {"body": "string"})
        assert hand.value.field == field


def test_a_void_side_may_not_be_the_agent():
    tree = _model_tree()
    tree["jump"] = {**tree["jump"], "agent": "plus"}
    with pytest.raises(JumpcheckError, match="it has no material to move with") as err:
        parse(tree)
    assert err.value.field == "jump.agent"


def test_schema_and_equations_list_void_sides_and_accelerations():
    runner = CliRunner()
    result = runner.invoke(main, ["schema", "--model", "elastica"])
    assert result.exit_code == 0
    side = json.loads(result.stdout)["$defs"]["ModelElasticaSide"]["properties"]
    assert {"void", "driven", "X_tt"} <= set(side)
    assert "acceleration_compatibility" in side["X_tt"]["description"]
    text = runner.invoke(main, ["equations", "--model", "elastica"]).stdout
    line = next(x for x in text.splitlines() if x.startswith("acceleration_compatibility "))
    assert line.split(None, 1)[1].startswith("[[X_tt + 2 s0_dot X_ts + s0_dot² X_ss + s0_ddot X_s]] = 0")
    assert "a side may be void" in text
    latex = runner.invoke(main, ["equations", "--model", "elastica", "--latex"]).stdout
    assert r"\tag{acceleration\_compatibility, compatibility}" in latex


def test_a_field_that_may_jump_has_no_acceleration_compatibility(tmp_path):
    """φ declared free to jump (``continuous=()``): no continuity, no rate and no acceleration
    check of φ, and no φ_tt field; X keeps its own."""
    path = tmp_path / "slipping.py"
    text = TWIST.replace('"twisting-string"', '"slipping-twist"')
    path.write_text(text.replace('supplies=("Q",))', 'supplies=("Q",), continuous=())'))
    body = model_body(str(path))
    ids = [c.id for c in body.checks]
    assert "acceleration_compatibility" in ids and "Q" in ids
    assert not [i for i in ids if i.startswith("phi_")]
    side = body.document.fields["plus"].inner.fields
    assert {"X_tt", "X_ts", "X_ss"} <= set(side) and "phi_tt" not in side and "phi_ss" not in side


def test_a_negative_bulk_term_reads_with_one_sign(tmp_path):
    """The twist with a restoring potential −½ k φ²: its Euler–Lagrange equation
    ∂t(∂ℒ/∂φ_t) + ∂s(∂ℒ/∂φ_s) − ∂ℒ/∂φ = 0 reads ρ φ_tt − ∂s(k φ_s) + k φ = 0, each term with
    one sign (no "− −k phi", no "∂s(−k phi_s)"), and the bulk lines align."""
    path = tmp_path / "restoring.py"
    text = TWIST.replace('"twisting-string"', '"restoring-twist"')
    path.write_text(text.replace("- k / 2 * phi.s**2)", "- k / 2 * phi.s**2 - k / 2 * phi.value**2)"))
    out = CliRunner().invoke(main, ["equations", "--model", str(path)])
    assert out.exit_code == 0, out.output
    bulk = [x for x in out.stdout.splitlines() if x.startswith("bulk (")]
    assert bulk[1] == "bulk (phi)  ∂t(phi_t rho) + k phi − ∂s(k phi_s) = 0"
    # every equation starts in column 12, as the density's does ("density     ℒ = ...")
    assert all(x[11] == " " and x[12] != " " for x in bulk) and "− −" not in out.stdout
