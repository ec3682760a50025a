"""The extensible string (issue 17): ``ℒ = ½ mu X_t·X_t − U(lambda)``, ``lambda = |X_s|``.

Derived by hand (s the reference arc length, mu per reference length,
sigma = U'(lambda), tangent τ = X_s/lambda):

    π = −∂ℒ/∂X_s + s0_dot ∂ℒ/∂X_t = sigma τ + mu s0_dot X_t
    Π = π·X_t − s0_dot ℒ = sigma τ·X_t + ½ mu s0_dot X_t·X_t + s0_dot U

so ``P = [[sigma τ + mu s0_dot X_t]]`` and ``E = [[sigma τ·X_t + s0_dot (½ mu X_t·X_t + U)]] − ½ P·(X_t+ + X_t−)``.

Exact solutions checked here, symbolically and through the kernels:

- a kink between two straight segments of equal stretch lambda, running into the
  material at rest: with ``[[X_t]] = −s0_dot lambda [[τ]]`` (compatibility),
  ``P = (sigma − mu lambda s0_dot²) [[τ]]``, so a free kink runs at
  ``s0_dot² = sigma/(mu lambda)`` (the transverse wave speed ``σ/(μ/λ)`` in space,
  divided by lambda), and then ``E = 0``; boosted by any C, P and E stay 0;
- a longitudinal shock with a stretch jump: ``[[v]] = −s0_dot [[lambda]]``,
  ``P = 0`` gives ``mu s0_dot² = [[sigma]]/[[lambda]]`` and
  ``E = s0_dot ([[U]] − <sigma> [[lambda]])`` (``<·>`` the mean of the sides): the
  trapezoid rule's error on ``∫ sigma dlambda``. It is 0 for the linear law (the
  trapezoid rule is exact for a linear sigma) and ``−s0_dot K [[lambda]]³/6`` for
  ``U = ½ EA (lambda − 1)² + ⅓ K (lambda − 1)³``.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
import sympy as sp

from jumpcheck.errors import JumpcheckError
from jumpcheck.lagrangian import equations_text, jump, kernels, load_model
from jumpcheck.lagrangian.derivation import derive
from tests.helpers.lagrangian import components, is_zero, mean_energy, vec

HARDENING = textwrap.dedent(
    '''
    """A string whose tension hardens with stretch."""
    from jumpcheck.lagrangian import Model, dot, norm

    model = Model("hardening-string", "An elastic string with a cubic term in U.")
    mu = model.param("mu", "mass per reference length", sign="positive")
    EA = model.param("EA", "axial stiffness", sign="positive")
    K = model.param("K", "hardening modulus")
    X = model.position()
    lam = model.quantity("lambda", norm(X.s), "stretch |X_s|")
    U = model.quantity("U", EA / 2 * (lam - 1) ** 2 + K / 3 * (lam - 1) ** 3, "stored energy")
    sigma = model.law("sigma", U, lam, "tension dU/dlambda")
    model.density(mu / 2 * dot(X.t, X.t) - U)
    '''
)


@pytest.fixture(scope="module")
def hardening(tmp_path_factory):
    path = tmp_path_factory.mktemp("models") / "hardening.py"
    path.write_text(HARDENING)
    return load_model(path)


def test_the_derived_conditions_are_the_hand_derived_ones():
    model = load_model("extensible-string")
    d = derive(model)
    sig, mu, c, EA = sp.symbols("sigma mu s0_dot EA", real=True)
    X_s, X_t = vec("X_s"), vec("X_t")
    norm = sp.sqrt(X_s.dot(X_s))
    stored = EA / 2 * (norm - 1) ** 2
    pi = sig * X_s / norm + mu * c * X_t
    Pi = sig * X_s.dot(X_t) / norm + mu * c * X_t.dot(X_t) / 2 + c * stored
    assert is_zero(components(model, d.conditions["momentum"].expression) - pi)
    assert is_zero(components(model, d.conditions["energy"].expression) - Pi)
    law = model.laws["sigma"].definition.subs(model.quantities["lambda"].symbol, norm)
    assert is_zero(law - sp.diff(stored, X_s[0]) * norm / X_s[0])  # sigma = dU/dlambda
    assert "U s0_dot" in equations_text(model) and "sigma = ∂U/∂lambda = EA (lambda − 1)" in equations_text(
        model
    )


def _kink(theta, lam, c, C=None):
    """The exact kink: X = lambda s e− for s < c t, lambda c t e− + lambda (s − c t) e+ beyond; boosted by C."""
    s, t = sp.symbols("s t", real=True)
    e_m = sp.Matrix([1, 0, 0])
    e_p = sp.Matrix([sp.cos(theta), sp.sin(theta), 0])
    C = sp.zeros(3, 1) if C is None else C
    X_m = lam * s * e_m + C * t
    X_p = lam * c * t * e_m + lam * (s - c * t) * e_p + C * t
    assert is_zero((X_p - X_m).subs(s, c * t))  # [[X]] = 0 along s0(t) = c t
    sides = {}
    for tag, X in (("p", X_p), ("m", X_m)):
        sides[tag] = {
            "X_s": X.diff(s),
            "X_t": X.diff(t),
            "X_ss": X.diff(s, 2),
            "X_tt": X.diff(t, 2),
        }
    return sides, e_p - e_m


def _on(model, x, side, sigma=None):
    """A derived expression evaluated on one side of an exact solution (components substituted)."""
    reps = {sp.Symbol(f"{f}_{k}", real=True): side[f][k] for f in side for k in range(3)}
    out = components(model, x).xreplace(reps)
    return out.xreplace({sp.Symbol("sigma", real=True): sigma}) if sigma is not None else out


def test_a_steady_kink_runs_at_the_transverse_wave_speed_symbolically():
    model = load_model("extensible-string")
    d = derive(model)
    theta, lam = sp.symbols("theta lambda", positive=True)
    mu, sig = sp.symbols("mu sigma", real=True)  # the model's symbols
    c = sp.Symbol("s0_dot", real=True)
    C = sp.Matrix(sp.symbols("C_0:3", real=True))
    for boost in (None, C):
        sides, tau_jump = _kink(theta, lam, c, boost)
        # both sides solve the bulk equation mu X_tt − ∂s(sigma X_s/lambda) = 0 (straight, uniform motion)
        for side in sides.values():
            assert is_zero(sp.simplify(_on(model, d.bulk["X"], side)))
        P = _on(model, d.conditions["momentum"].expression, sides["p"]) - _on(
            model, d.conditions["momentum"].expression, sides["m"]
        )
        assert is_zero(sp.simplify(P - (sig - mu * lam * c**2) * tau_jump))
        W = _on(model, d.conditions["energy"].expression, sides["p"]) - _on(
            model, d.conditions["energy"].expression, sides["m"]
        )
        E = W - P.dot(sides["p"]["X_t"] + sides["m"]["X_t"]) / 2
        free = {sig: mu * lam * c**2}  # s0_dot² = sigma/(mu lambda)
        assert is_zero(sp.simplify(P.xreplace(free)))
        assert sp.simplify(E.xreplace(free)) == 0
    # off the wave speed the kink needs a force: P ∝ [[τ]]
    assert not is_zero(sp.simplify(P.xreplace({sig: 2 * mu * lam * c**2})))


def _numeric_kink(rng, n, boost):
    theta = rng.uniform(0.2, 2.8, n)
    lam = rng.uniform(1.01, 1.3, n)
    EA, mu = 40.0, 0.3
    sigma = EA * (lam - 1)
    c = np.sqrt(sigma / (mu * lam)) * rng.choice([-1.0, 1.0], n)
    e_m = np.tile([1.0, 0.0, 0.0], (n, 1))
    e_p = np.stack([np.cos(theta), np.sin(theta), np.zeros(n)], axis=1)
    C = rng.normal(size=(n, 3)) if boost else np.zeros((n, 3))
    minus = {"X": np.zeros((n, 3)), "X_s": lam[:, None] * e_m, "X_t": C}
    plus = {"X": np.zeros((n, 3)), "X_s": lam[:, None] * e_p, "X_t": C - (c * lam)[:, None] * (e_p - e_m)}
    common = {"s0_dot": c, "mu": np.full(1, mu), "EA": np.full(1, EA)}
    return plus, minus, common, sigma


@pytest.mark.parametrize("boost", [False, True])
def test_a_steady_kink_through_the_kernels(boost):
    k = kernels(load_model("extensible-string"))
    plus, minus, common, sigma = _numeric_kink(np.random.default_rng(17), 200, boost)
    p, m = k.side(**plus, **common), k.side(**minus, **common)
    P, W = jump(p["momentum"], m["momentum"]), jump(p["energy"], m["energy"])
    E = mean_energy(P, W, plus["X_t"], minus["X_t"])
    for j in (
        P,
        E,
        jump(p["velocity_compatibility"], m["velocity_compatibility"]),
        jump(p["mass"], m["mass"]),
    ):
        assert (j.residual <= 1e-12 * j.scale).all()
    assert P.scale.min() > 1.0 and E.scale.min() > 0.1  # the terms that cancel are not small
    assert "constitutive" not in p  # sigma not given: the law gives it
    # given the law's tension, constitutive passes; given another, it fails by the difference
    good = k.side(**plus, sigma=sigma, **common)["constitutive"]
    assert (np.abs(good.value) <= 1e-12 * good.scale).all()
    bad = k.side(**plus, sigma=1.1 * sigma, **common)["constitutive"]
    np.testing.assert_allclose(bad.value, 0.1 * sigma, rtol=1e-9)


def _shock(lam_m, lam_p, v_m, tension, mu, sign):
    """A longitudinal shock along e_x: [[v]] = −s0_dot [[lambda]], P = 0 fixes s0_dot."""
    c = sign * np.sqrt((tension(lam_p) - tension(lam_m)) / (mu * (lam_p - lam_m)))
    v_p = v_m - c * (lam_p - lam_m)
    e = np.array([[1.0, 0.0, 0.0]])
    plus = {"X": np.zeros((1, 3)), "X_s": lam_p * e, "X_t": v_p * e}
    minus = {"X": np.zeros((1, 3)), "X_s": lam_m * e, "X_t": v_m * e}
    return plus, minus, c


def _supplies(model, plus, minus, common):
    k = kernels(model)
    p, m = k.side(**plus, **common), k.side(**minus, **common)
    P, W = jump(p["momentum"], m["momentum"]), jump(p["energy"], m["energy"])
    return (
        P,
        mean_energy(P, W, plus["X_t"], minus["X_t"]),
        jump(p["velocity_compatibility"], m["velocity_compatibility"]),
    )


@pytest.mark.parametrize(("v_m", "sign"), [(0.0, 1.0), (0.0, -1.0), (0.7, -1.0)])
def test_a_longitudinal_shock_with_the_linear_law_dissipates_nothing(v_m, sign):
    EA, mu = 50.0, 0.2
    plus, minus, c = _shock(1.05, 1.2, v_m, lambda lam: EA * (lam - 1), mu, sign)
    np.testing.assert_allclose(c**2, EA / mu)  # the linear law's shock runs at the sound speed
    P, E, compat = _supplies(
        load_model("extensible-string"),
        plus,
        minus,
        {"s0_dot": np.array([c]), "mu": np.full(1, mu), "EA": np.full(1, EA)},
    )
    for j in (P, E, compat):
        assert (j.residual <= 1e-12 * j.scale).all()
    assert E.scale[0] > 1.0


def test_a_longitudinal_shock_in_a_hardening_string_dissipates_the_trapezoid_error(hardening):
    EA, K, mu = 50.0, 400.0, 0.2
    lam_m, lam_p = 1.1, 1.3

    def tension(lam):
        return EA * (lam - 1) + K * (lam - 1) ** 2

    for v_m, sign in ((0.0, -1.0), (0.4, -1.0), (0.0, 1.0)):
        plus, minus, c = _shock(lam_m, lam_p, v_m, tension, mu, sign)
        common = {"s0_dot": np.array([c]), "mu": np.full(1, mu), "EA": np.full(1, EA), "K": np.full(1, K)}
        P, E, compat = _supplies(hardening, plus, minus, common)
        assert (P.residual <= 1e-12 * P.scale).all() and (compat.residual <= 1e-12 * compat.scale).all()
        expected = -c * K * (lam_p - lam_m) ** 3 / 6  # independent: the trapezoid rule's error
        np.testing.assert_allclose(E.value, expected, rtol=1e-11)
        # the shock that runs into the less stretched side (Lax-admissible for hardening) dissipates
        assert (E.value[0] > 0) == (c < 0)


def test_a_stretched_free_string_reduces_to_the_inextensible_one_at_unit_stretch():
    """With |X_s| = 1 and the document's tension, the extensible string's P and W are the string's."""
    rng = np.random.default_rng(5)
    n = 50
    X_s = rng.normal(size=(n, 3))
    X_s /= np.linalg.norm(X_s, axis=1)[:, None]
    side = {"X": np.zeros((n, 3)), "X_s": X_s, "X_t": rng.normal(size=(n, 3)), "sigma": rng.normal(size=n)}
    common = {"s0_dot": rng.normal(size=n), "mu": np.full(1, 0.7)}
    string = kernels(load_model("string")).side(**side, **common)
    extensible = kernels(load_model("extensible-string")).side(**side, **common, EA=np.full(1, 9.0))
    for name in ("momentum", "energy"):
        np.testing.assert_allclose(extensible[name].value, string[name].value, rtol=1e-13, atol=1e-15)


def test_a_model_file_with_its_own_law(hardening):
    d = derive(hardening)
    assert d.optional_side_fields == ("sigma",)
    text = equations_text(hardening)
    assert "sigma = ∂U/∂lambda = " in text and "K" in text and "U s0_dot" in text
    with pytest.raises(JumpcheckError, match="needs X_s"):
        kernels(hardening).side(
            X=np.zeros((1, 3)),
            X_t=np.zeros((1, 3)),
            s0_dot=np.ones(1),
            mu=np.ones(1),
            EA=np.ones(1),
            K=np.ones(1),
        )
