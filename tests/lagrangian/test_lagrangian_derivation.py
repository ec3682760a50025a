"""The derivation against the seed paper, term by term (issue 17).

The paper's equations are written here independently, in components (three
real symbols per vector); each derived one-sided expression is turned into
components and its additive terms are matched one to one with the paper's,
every pair differing by an expression that sympy simplifies to zero.
"""

from __future__ import annotations

import sympy as sp

from jumpcheck.lagrangian import load_model
from jumpcheck.lagrangian.derivation import derive
from jumpcheck.lagrangian.model import Vec
from tests.helpers.lagrangian import components, is_zero, vec

mu, M, B, sigma, sigma_s, c = sp.symbols("mu M B sigma sigma_s s0_dot", real=True)


X_s, X_t, X_ss, X_ts, X_sss, X_tts, X_tt, X_ttss, X_ssss = (
    vec(n) for n in ("X_s", "X_t", "X_ss", "X_ts", "X_sss", "X_tts", "X_tt", "X_ttss", "X_ssss")
)


def terms_of(model, condition):
    return [
        components(model, Vec({t.vector: t.coefficient}) if t.vector else t.coefficient)
        for t in condition.terms
    ]


def assert_term_by_term(derived, paper):
    """Each derived term equals exactly one of the paper's, and none is left over."""
    left = list(paper)
    for term in derived:
        match = next((k for k, p in enumerate(left) if is_zero(term - p)), None)
        assert match is not None, f"derived term {term.T if hasattr(term, 'T') else term} is not the paper's"
        left.pop(match)
    assert not left, f"the paper's terms {left} were not derived"


def test_string_momentumjump_and_energyjump_term_by_term():
    model = load_model("string")
    d = derive(model)
    momentum, energy = d.conditions["momentum"], d.conditions["energy"]
    # eq. momentumjump: [[sigma X_s + mu s0_dot X_t]] = P
    assert_term_by_term(terms_of(model, momentum), [sigma * X_s, mu * c * X_t])
    # eq. energyjump: [[sigma X_s·X_t + ½ mu s0_dot X_t·X_t]] = E + ½ P·(X_t+ + X_t−)
    assert_term_by_term(terms_of(model, energy), [sigma * X_s.dot(X_t), mu * c * X_t.dot(X_t) / 2])
    assert (momentum.equation, energy.equation) == ("momentumjump", "energyjump")
    # eq. compatibility, and the bulk eq. bulkmomentum: mu X_tt − ∂s(sigma X_s) = 0
    assert_term_by_term(terms_of(model, d.conditions["velocity_compatibility"]), [X_t, c * X_s])
    assert is_zero(components(model, d.bulk["X"]) - (mu * X_tt - (sigma_s * X_s + sigma * X_ss)))


def test_string_energy_is_the_temporal_noether_current():
    """Π = π_0·X_t − s0_dot ℒ with the constraint term dropped (the paper's boundaryenergy)."""
    model = load_model("string")
    d = derive(model)
    on_shell = mu * X_t.dot(X_t) / 2
    current = components(model, d.fluxes["X"][0]).dot(X_t) - c * on_shell
    assert is_zero(current - components(model, d.conditions["energy"].expression))
    # boundaryenergy: [sigma X_s + ½ mu s0_dot X_t]·X_t
    assert is_zero(current - (sigma * X_s + mu * c * X_t / 2).dot(X_t))


def test_elastica_conditions_term_by_term():
    model = load_model("elastica")
    d = derive(model)
    F_terms = [M * X_tts, -B * X_sss, sigma * X_s]
    # eq. momentumjumpelastica: [[M X_tts − B X_sss + sigma X_s + mu s0_dot X_t]] = P
    assert_term_by_term(terms_of(model, d.conditions["momentum"]), [*F_terms, mu * c * X_t])
    # eq. momentumjumpelasticatorque: [[B X_ss + M s0_dot X_ts]] = R
    assert_term_by_term(terms_of(model, d.conditions["torque"]), [B * X_ss, M * c * X_ts])
    # eq. energyjumpelastica
    assert_term_by_term(
        terms_of(model, d.conditions["energy"]),
        [
            B * X_ss.dot(X_ts),
            *(f.dot(X_t) for f in F_terms),
            c / 2 * mu * X_t.dot(X_t),
            c / 2 * M * X_ts.dot(X_ts),
            c / 2 * B * X_ss.dot(X_ss),
        ],
    )
    # the smooth forms (the three equations ending in energyjumpelasticasmooth)
    assert_term_by_term(terms_of(model, d.conditions["momentum_smooth"]), F_terms)
    assert_term_by_term(
        terms_of(model, d.conditions["energy_smooth"]),
        [B * X_ss.dot(X_ts), c / 2 * M * X_ts.dot(X_ts), c / 2 * B * X_ss.dot(X_ss)],
    )
    labels = {n: d.conditions[n].equation for n in ("momentum", "torque", "energy", "energy_smooth")}
    assert labels == {
        "momentum": "momentumjumpelastica",
        "torque": "momentumjumpelasticatorque",
        "energy": "energyjumpelastica",
        "energy_smooth": "energyjumpelasticasmooth",
    }
    # eq. bulkmomentumelastica: mu X_tt − ∂s(M X_tts − B X_sss + sigma X_s) = 0
    bulk = mu * X_tt - (M * X_ttss - B * X_ssss + sigma_s * X_s + sigma * X_ss)
    assert is_zero(components(model, d.bulk["X"]) - bulk)


def test_smooth_forms_equal_the_full_conditions_when_tangent_and_velocity_are_continuous():
    """Two-sided, in components: with X_s− = X_s+, X_t− = X_t+ and one mu, the derived smooth P and E
    equal P and E = [[Π]] − ½ P·(X_t+ + X_t−); without continuous velocity they do not."""
    model = load_model("elastica")
    d = derive(model)
    names = ("momentum", "energy", "momentum_smooth", "energy_smooth")
    sides = {}
    for tag in ("p", "m"):
        reps = {}
        for s in ("X_s", "X_t", "X_ss", "X_ts", "X_sss", "X_tts"):
            for k in range(3):
                reps[sp.Symbol(f"{s}_{k}", real=True)] = sp.Symbol(f"{s}{tag}_{k}", real=True)
        reps[sigma] = sp.Symbol(f"sigma{tag}", real=True)
        sides[tag] = {n: components(model, d.conditions[n].expression).xreplace(reps) for n in names}
    jump = {n: sides["p"][n] - sides["m"][n] for n in names}
    X_t_p, X_t_m = (sp.Matrix(sp.symbols(f"X_t{tag}_0:3", real=True)) for tag in ("p", "m"))
    E = jump["energy"] - jump["momentum"].dot(X_t_p + X_t_m) / 2
    same = {
        sp.Symbol(f"{f}m_{k}", real=True): sp.Symbol(f"{f}p_{k}", real=True)
        for f in ("X_s", "X_t")
        for k in range(3)
    }
    assert is_zero((jump["momentum_smooth"] - jump["momentum"]).xreplace(same))
    assert is_zero((jump["energy_smooth"] - E).xreplace(same))
    tangent_only = {k: v for k, v in same.items() if k.name.startswith("X_s")}
    assert not is_zero((jump["energy_smooth"] - E).xreplace(tangent_only))


def test_constraint_derivatives_are_those_the_fields_determine():
    """D_s, D_t, D_t², D_s² of ½(X_s·X_s − 1); D_s D_t needs X_tss, which no side gives."""
    model = load_model("elastica")
    d = derive(model)
    got = {
        n.split(".")[1]: components(model, c.expression)
        for n, c in d.conditions.items()
        if "derivatives" in n
    }
    want = {
        "s": X_s.dot(X_ss),
        "t": X_s.dot(X_ts),
        "tt": X_s.dot(X_tts) + X_ts.dot(X_ts),
        "ss": X_s.dot(X_sss) + X_ss.dot(X_ss),
    }
    assert got.keys() == want.keys()
    assert all(is_zero(got[k] - want[k]) for k in want)
    assert not any("derivatives" in n for n in derive(load_model("string")).conditions)


def test_side_fields_follow_from_the_conditions():
    assert derive(load_model("string")).side_fields == ("X", "X_s", "X_t", "sigma")
    assert derive(load_model("elastica")).side_fields == (
        "X",
        "X_s",
        "X_t",
        "X_ss",
        "X_ts",
        "X_sss",
        "X_tts",
        "sigma",
    )
    extensible = derive(load_model("extensible-string"))
    assert (extensible.side_fields, extensible.optional_side_fields) == (("X", "X_s", "X_t"), ("sigma",))
