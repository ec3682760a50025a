"""The elastica kernels against an independent sympy rendering of the seed's
equations (section "A point discontinuity in an elastica"), evaluated sample by
sample; and the properties the equations must have."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from jumpcheck.bodies._base import bracket
from jumpcheck.bodies.elastica import Elastica
from jumpcheck.bodies.string import String, StringSide, StringState
from jumpcheck.kernels import elastica as k
from jumpcheck.kernels.supplies import Kinematics, energy
from tests.helpers.elastica_states import VECTORS, random_state, reversed_orientation

SEEDS = st.integers(0, 2**32 - 1)
RUNS = settings(derandomize=True, max_examples=15, deadline=None)


# --- the seed's equations in sympy ---------------------------------------------------------


def _vec(name: str) -> sp.Matrix:
    return sp.Matrix(sp.symbols(f"{name}_0:3", real=True))


class _SymSide:
    def __init__(self, tag: str):
        for f in VECTORS:
            setattr(self, f, _vec(f"{f}{tag}"))
        self.sigma = sp.Symbol(f"sigma{tag}", real=True)
        self.mu = sp.Symbol(f"mu{tag}", real=True)

    def symbols(self) -> list[sp.Symbol]:
        return [*(c for f in VECTORS for c in getattr(self, f)), self.sigma, self.mu]


PLUS, MINUS = _SymSide("p"), _SymSide("m")
c, M, B = sp.symbols("s0_dot M B", real=True)
ARGS = [*PLUS.symbols(), *MINUS.symbols(), c, M, B]


def _F(s: _SymSide) -> sp.Matrix:
    return M * s.X_tts - B * s.X_sss + s.sigma * s.X_s


def _momentum(s):  # momentumjumpelastica, one side
    return _F(s) + s.mu * c * s.X_t


def _torque(s):  # momentumjumpelasticatorque, one side
    return B * s.X_ss + M * c * s.X_ts


def _power(s):  # left side of energyjumpelastica, one side
    return (
        B * s.X_ss.dot(s.X_ts)
        + _F(s).dot(s.X_t)
        + c / 2 * (s.mu * s.X_t.dot(s.X_t) + M * s.X_ts.dot(s.X_ts) + B * s.X_ss.dot(s.X_ss))
    )


P_SYM = _momentum(PLUS) - _momentum(MINUS)
R_SYM = _torque(PLUS) - _torque(MINUS)
W_SYM = _power(PLUS) - _power(MINUS)
E_SYM = W_SYM - P_SYM.dot(PLUS.X_t + MINUS.X_t) / 2
# the three smooth-tangent equations ending in energyjumpelasticasmooth, X_s = X_s+
P_SMOOTH_SYM = (
    (M * PLUS.X_tts - B * PLUS.X_sss)
    - (M * MINUS.X_tts - B * MINUS.X_sss)
    + (PLUS.sigma - MINUS.sigma) * PLUS.X_s
)
E_SMOOTH_SYM = (B * PLUS.X_ss.dot(PLUS.X_ts) - B * MINUS.X_ss.dot(MINUS.X_ts)) + c / 2 * (
    (M * PLUS.X_ts.dot(PLUS.X_ts) + B * PLUS.X_ss.dot(PLUS.X_ss))
    - (M * MINUS.X_ts.dot(MINUS.X_ts) + B * MINUS.X_ss.dot(MINUS.X_ss))
)
INEXT_SYM = [
    PLUS.X_s.dot(PLUS.X_ss),
    PLUS.X_s.dot(PLUS.X_ts),
    PLUS.X_s.dot(PLUS.X_tts) + PLUS.X_ts.dot(PLUS.X_ts),
    PLUS.X_s.dot(PLUS.X_sss) + PLUS.X_ss.dot(PLUS.X_ss),
]


@pytest.fixture(scope="module")
def reference():
    """sympy expressions -> plain-float functions of one sample."""
    exprs = {
        "P": P_SYM,
        "R": R_SYM,
        "W": [W_SYM],
        "E": [E_SYM],
        "P_smooth": P_SMOOTH_SYM,
        "E_smooth": [E_SMOOTH_SYM],
        "inext": INEXT_SYM,
    }
    return {name: sp.lambdify(ARGS, list(e), modules="math") for name, e in exprs.items()}


def _sample_args(state, i: int) -> list[float]:
    out: list[float] = []
    for side in (state.plus, state.minus):
        out += [float(x) for f in VECTORS for x in getattr(side, f)[i]]
        out += [float(side.sigma[i]), float(side.mu[i])]
    return [*out, float(state.s0_dot[i]), float(state.M[i]), float(state.B[i])]


def _per_sample(fn, state) -> np.ndarray:
    n = state.s0_dot.shape[0]
    return np.array([np.ravel(np.asarray(fn(*_sample_args(state, i)), float)) for i in range(n)])


def _close(kernel_value: np.ndarray, reference_value: np.ndarray, scale: np.ndarray) -> None:
    ref = reference_value.reshape(kernel_value.shape)
    err = np.abs(kernel_value - ref).reshape(len(ref), -1).max(axis=1)
    assert (err <= 1e-13 * (1.0 + scale)).all(), err


# --- kernels against the reference ---------------------------------------------------------


@RUNS
@given(seed=SEEDS)
def test_momentum_torque_energy_match_the_seed_equations(reference, seed):
    state = random_state(np.random.default_rng(seed))
    params = {"s0_dot": state.s0_dot, "M": state.M, "B": state.B}
    P, R, W = (
        bracket(kernel, state.plus, state.minus, **params) for kernel in (k.momentum, k.torque, k.energy)
    )
    E = energy(P, W, Kinematics.of(X_t_plus=state.plus.X_t, X_t_minus=state.minus.X_t, w=0, speed=0))
    for name, got in (("P", P), ("R", R), ("W", W), ("E", E)):
        _close(got.value, _per_sample(reference[name], state), got.scale)
    assert np.abs(P.value).max() > 0.1 and np.abs(R.value).max() > 0.1


@RUNS
@given(seed=SEEDS)
def test_smooth_forms_match_the_seed_equations(reference, seed):
    state = random_state(np.random.default_rng(seed), smooth=True)
    tangent = 0.5 * (state.plus.X_s + state.minus.X_s)
    Ps = bracket(k.momentum_smooth, state.plus, state.minus, tangent=tangent, M=state.M, B=state.B)
    Es = bracket(k.bending_energy, state.plus, state.minus, s0_dot=state.s0_dot, M=state.M, B=state.B)
    _close(Ps.value, _per_sample(reference["P_smooth"], state), Ps.scale)
    _close(Es.value, _per_sample(reference["E_smooth"], state), Es.scale)


@RUNS
@given(seed=SEEDS)
def test_inextensibility_derivatives_match(reference, seed):
    state = random_state(np.random.default_rng(seed))
    s = state.plus
    got = k.inextensibility_derivatives(X_s=s.X_s, X_ss=s.X_ss, X_sss=s.X_sss, X_ts=s.X_ts, X_tts=s.X_tts)
    ref = _per_sample(reference["inext"], state)
    for i, component in enumerate(got):
        _close(component.value, ref[:, i], component.scale)
    norm = np.linalg.norm
    np.testing.assert_allclose(got[0].scale, norm(s.X_s, axis=1) * norm(s.X_ss, axis=1))
    np.testing.assert_allclose(
        got[2].scale,
        norm(s.X_s, axis=1) * norm(s.X_tts, axis=1) + norm(s.X_ts, axis=1) ** 2,
    )
    np.testing.assert_allclose(
        got[3].scale,
        norm(s.X_s, axis=1) * norm(s.X_sss, axis=1) + norm(s.X_ss, axis=1) ** 2,
    )


def test_scales_are_the_sums_of_the_term_norms():
    """docs/reference/spec.md §5: the torque's scale is |B X_ss±| + |M s0_dot X_ts±| summed over sides."""
    state = random_state(np.random.default_rng(7))
    R = bracket(k.torque, state.plus, state.minus, s0_dot=state.s0_dot, M=state.M, B=state.B)
    norm = np.linalg.norm
    want = sum(
        state.B * norm(s.X_ss, axis=1) + np.abs(state.M * state.s0_dot) * norm(s.X_ts, axis=1)
        for s in (state.plus, state.minus)
    )
    np.testing.assert_allclose(R.scale, want, rtol=1e-14)


def test_the_squares_the_norms_were_taken_of_give_the_same_terms():
    """The body hands the kernels each vector's square (X_t_sq, X_ss_sq, X_ts_sq) with its norm,
    formed once per side: every bracket and identity is the same, bit for bit, as the kernels
    forming X_t·X_t, X_ss·X_ss and X_ts·X_ts themselves."""
    from jumpcheck.bodies.elastica import _Limits

    state = random_state(np.random.default_rng(11), n=64)
    given = _Limits(state.plus), _Limits(state.minus)
    params = {"s0_dot": state.s0_dot, "M": state.M, "B": state.B}
    for kernel in (k.energy, k.bending_energy):
        ours = bracket(kernel, *given, **params)
        alone = bracket(kernel, state.plus, state.minus, **params)
        np.testing.assert_array_equal(ours.value, alone.value)
        np.testing.assert_array_equal(ours.scale, alone.scale)
    limits = given[0]
    assert limits.X_ts_sq is limits.X_ts_sq  # formed once
    np.testing.assert_array_equal(limits.X_ts_norm, np.sqrt(limits.X_ts_sq))
    s = state.plus
    alone = k.inextensibility_derivatives(X_s=s.X_s, X_ss=s.X_ss, X_sss=s.X_sss, X_ts=s.X_ts, X_tts=s.X_tts)
    ours = k.inextensibility_derivatives(
        X_s=s.X_s,
        X_ss=s.X_ss,
        X_sss=s.X_sss,
        X_ts=s.X_ts,
        X_tts=s.X_tts,
        X_ss_sq=limits.X_ss_sq,
        X_ts_sq=limits.X_ts_sq,
        X_ss_norm=limits.X_ss_norm,
    )
    for a, b in zip(ours, alone, strict=True):
        np.testing.assert_array_equal(a.value, b.value)
        np.testing.assert_array_equal(a.scale, b.scale)


# --- the seed's derivations, checked symbolically ------------------------------------------


def test_energy_bracket_is_the_temporal_noether_current():
    """Per side, the energy term is (momentum flux)·X_t + (torque flux)·X_ts - s0_dot ℒ,
    with 2ℒ = mu X_t·X_t + M X_ts·X_ts - B X_ss·X_ss (the constraint term vanishes)."""
    s = PLUS
    lagrangian = (s.mu * s.X_t.dot(s.X_t) + M * s.X_ts.dot(s.X_ts) - B * s.X_ss.dot(s.X_ss)) / 2
    current = _momentum(s).dot(s.X_t) + _torque(s).dot(s.X_ts) - c * lagrangian
    assert sp.expand(current - _power(s)) == 0


def test_smooth_form_follows_when_tangent_and_velocity_are_continuous():
    """With X_s- = X_s+, X_t- = X_t+ and one mu, P and E reduce to the smooth forms."""
    same = {m: p for f in ("X_s", "X_t") for m, p in zip(getattr(MINUS, f), getattr(PLUS, f), strict=True)}
    same[MINUS.mu] = PLUS.mu
    assert (P_SYM - P_SMOOTH_SYM).subs(same).expand() == sp.zeros(3, 1)
    assert sp.expand((E_SYM - E_SMOOTH_SYM).subs(same)) == 0
    # and without continuous velocity they differ (the premise matters)
    tangent_only = {m: p for m, p in zip(MINUS.X_s, PLUS.X_s, strict=True)} | {MINUS.mu: PLUS.mu}
    assert sp.expand((E_SYM - E_SMOOTH_SYM).subs(tangent_only)) != 0


# --- properties ----------------------------------------------------------------------------


@RUNS
@given(seed=SEEDS)
def test_orientation_reversal_keeps_P_and_E_and_flips_R(seed):
    state = random_state(np.random.default_rng(seed))
    a = Elastica.evaluate(state).supplies()
    b = Elastica.evaluate(reversed_orientation(state)).supplies()
    for name in ("P", "E", "W", "D"):
        np.testing.assert_allclose(b[name].value, a[name].value, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b["R"].value, -a["R"].value, rtol=1e-12, atol=1e-12)
    assert np.abs(a["R"].value).max() > 0.1


@RUNS
@given(seed=SEEDS)
def test_without_bending_or_rotary_inertia_it_is_a_string(seed):
    rng = np.random.default_rng(seed)
    state = random_state(rng)
    zero = np.zeros_like(state.M)
    elastica = Elastica.evaluate(
        type(state)(state.plus, state.minus, state.s0_dot, zero, zero, state.t, False)
    )

    def string_side(s):
        return StringSide(X_t=s.X_t, sigma=s.sigma, mu=s.mu, X=s.X, X_s=s.X_s)

    string = String.evaluate(
        StringState(string_side(state.plus), string_side(state.minus), state.s0_dot, state.t, False)
    )
    got, want = elastica.supplies(), string.supplies()
    for name in ("P", "E", "W", "D"):
        np.testing.assert_array_equal(got[name].value, want[name].value)
        np.testing.assert_allclose(got[name].scale, want[name].scale, rtol=1e-14)  # scales: to rounding
    np.testing.assert_array_equal(got["R"].value, 0.0)
