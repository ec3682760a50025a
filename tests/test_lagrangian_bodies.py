"""The string and elastica derived from their Lagrangians reproduce the hand-written bodies
(issue 17): P, R, E, W, D and the check residuals on every shipped sample of
those bodies (jump documents, and field documents after extraction), and on
random elastica states, to 1e-12 relative to each quantity's scale."""

from __future__ import annotations

import numpy as np
import pytest

from jumpcheck.api import extract_document
from jumpcheck.documents import load, parse
from jumpcheck.kernels.supplies import dissipation, energy
from jumpcheck.lagrangian import jump, kernels, load_model
from jumpcheck.lagrangian.document import side_arrays

from .conftest import SAMPLES
from .elastica_states import random_state

RTOL = 1e-12
SAMPLE_FILES = sorted(
    p
    for p in SAMPLES.iterdir()
    if p.name.startswith(("string-", "elastica-", "fields-string-", "fields-elastica-"))
)


def _handwritten(doc):
    """The hand-written body's supplies and checks: the only calls into jumpcheck.bodies
    (their API is being redesigned, issue 10)."""
    from jumpcheck.bodies import BODIES

    body = BODIES[doc.body]
    evaluation = body.evaluate(body.state(doc))
    return evaluation.supplies(), evaluation.checks


def _document(path):
    doc = load(path)
    if doc.kind == "fields":
        doc = parse(extract_document(doc, str(path)), str(path))
    return doc


def _derived(model, plus, minus, common, reservoir=(False, False)):
    """P, W, E, D, R and the check values from the derived kernels."""
    k = kernels(model)
    p, m = k.side(**plus, **common), k.side(**minus, **common)
    out = {
        name: jump(p[name], m[name]) for name in ("momentum", "energy", "velocity_compatibility", "position")
    }
    if "torque" in p:
        out["torque"] = jump(p["torque"], m["torque"])
    P, W = out["momentum"], out["energy"]
    speeds = [
        side["velocity_compatibility"].value for side, r in zip((p, m), reservoir, strict=True) if not r
    ]
    w = speeds[0] if len(speeds) == 1 else 0.5 * (speeds[0] + speeds[1])
    supplies = {"P": P, "W": W, "E": energy(P, W, plus["X_t"], minus["X_t"]), "D": dissipation(P, W, w)}
    if "torque" in out:
        supplies["R"] = out["torque"]
    return supplies, out, p, m


def _close(got, want, scale, what):
    got, want = np.broadcast_arrays(np.asarray(got, float), np.asarray(want, float))
    err = np.abs(got - want).reshape(got.shape[0], -1).max(axis=1)
    reference = np.maximum(np.broadcast_to(scale, err.shape), 1e-300)
    worst = float((err / reference).max())
    assert worst <= RTOL, f"{what}: relative difference {worst:.3g}"
    return worst


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=[p.name for p in SAMPLE_FILES])
def test_derived_kernels_reproduce_the_handwritten_body(path):
    doc = _document(path)
    model = load_model(doc.body)
    plus, minus, common = side_arrays(kernels(model).derivation, doc)
    reservoir = tuple(bool(getattr(getattr(doc, s), "reservoir", False)) for s in ("plus", "minus"))
    supplies, brackets, p, m = _derived(model, plus, minus, common, reservoir)
    want, checks = _handwritten(doc)

    for name in supplies:
        _close(supplies[name].value, want[name].value, want[name].scale, f"{path.name}: {name}")
    for name in ("P", "R", "D"):
        if name in want and name != "D":
            # vector supplies: the same terms, so the same scale (SPEC §5)
            np.testing.assert_allclose(supplies[name].scale, want[name].scale, rtol=1e-13)
    # scalar terms with a dot product count |c| |u| |w| (the sheet's rule), never less than |c u·w|
    assert (supplies["W"].scale >= want["W"].scale * (1 - 1e-13)).all()

    for check in ("position", "velocity_compatibility"):
        if isinstance(checks[check], str):
            assert any(reservoir), checks[check]
            continue
        (hand,) = checks[check]
        _close(brackets[check].value, hand.value, hand.scale, f"{path.name}: {check}")
        np.testing.assert_allclose(brackets[check].scale, hand.scale, rtol=1e-13)
    sides = [s for s, r in zip((p, m), reservoir, strict=True) if not r]
    for side, hand in zip(sides, checks["inextensibility"], strict=True):
        _close(side["inextensibility"].value, hand.value, hand.scale, f"{path.name}: inextensibility")
        np.testing.assert_allclose(side["inextensibility"].scale, hand.scale, rtol=1e-13)
    if doc.body == "elastica":
        _elastica_checks(model, doc, plus, minus, common, p, m, checks, supplies, path.name)


def _elastica_checks(model, doc, plus, minus, common, p, m, checks, supplies, name):
    # the hand-written body checks three derivatives of X_s·X_s = 1 per side; the derivation finds a
    # fourth that the document's fields determine, X_s·X_sss + X_ss·X_ss = 0 (SPEC §2.3 lists it)
    hand = checks["inextensibility_derivatives"]
    derived = [side[f"inextensibility_derivatives.{s}"] for side in (p, m) for s in ("s", "t", "tt")]
    for got, want in zip(derived, hand, strict=True):
        _close(got.value, want.value, want.scale, f"{name}: inextensibility_derivatives")
        np.testing.assert_allclose(got.scale, want.scale, rtol=1e-13)
    for side in (p, m):
        fourth = side["inextensibility_derivatives.ss"]
        if not name.startswith("fields-") and "bad" not in name:  # exact states (extracted ones are fits)
            assert (np.abs(fourth.value) <= 1e-9 * fourth.scale + 1e-12).all()
    if isinstance(checks["energy_smooth"], str):
        return
    mean = {f: 0.5 * (plus[f] + minus[f]) for f in ("X_s", "X_t")}
    k = kernels(model)
    smooth = ("momentum_smooth", "energy_smooth")
    sp_, sm_ = k.side(smooth, **{**plus, **mean}, **common), k.side(smooth, **{**minus, **mean}, **common)
    P_smooth, E_smooth = (
        jump(sp_["momentum_smooth"], sm_["momentum_smooth"]),
        jump(sp_["energy_smooth"], sm_["energy_smooth"]),
    )
    want_P, want_E = checks["energy_smooth"]
    _close(P_smooth.value - supplies["P"].value, want_P.value, want_P.scale, f"{name}: energy_smooth (P)")
    _close(E_smooth.value - supplies["E"].value, want_E.value, want_E.scale, f"{name}: energy_smooth (E)")


def _state_arrays(state):
    common = {"s0_dot": state.s0_dot}
    sides = []
    for s in (state.plus, state.minus):
        sides.append(
            {f: getattr(s, f) for f in ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts", "sigma", "mu")}
            | {"M": state.M, "B": state.B}
        )
    return sides[0], sides[1], common


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_derived_elastica_on_random_states(seed):
    """Every term non-zero and no constraint imposed: the brackets agree as polynomials do."""
    from jumpcheck.bodies.elastica import Elastica

    state = random_state(np.random.default_rng(seed), n=64)
    want = Elastica.evaluate(state).supplies()
    supplies, *_ = _derived(load_model("elastica"), *_state_arrays(state))
    for name in ("P", "R", "W", "E", "D"):
        _close(supplies[name].value, want[name].value, want[name].scale, name)
    assert np.abs(supplies["R"].value).max() > 0.1 and np.abs(supplies["E"].value).max() > 0.1


def test_mass_is_checked_in_flux_form():
    """SPEC §2.1: ``[[mu]] s0_dot = 0``. A splice of ropes of different density that does not move
    through the material (s0_dot = 0) conserves mass; the hand-written body's ``[[mu]]`` fails it."""
    k = kernels(load_model("string"))
    n = 3
    side = {
        "X": np.zeros((n, 3)),
        "X_s": np.tile([1.0, 0, 0], (n, 1)),
        "X_t": np.zeros((n, 3)),
        "sigma": np.ones(n),
    }
    s0_dot = np.array([0.0, 0.5, -2.0])
    p = k.side(**side, mu=np.full(n, 2.0), s0_dot=s0_dot)
    m = k.side(**side, mu=np.full(n, 0.5), s0_dot=s0_dot)
    mass = jump(p["mass"], m["mass"])
    np.testing.assert_allclose(mass.value, [0.0, 0.75, -3.0])
    np.testing.assert_allclose(mass.scale, [0.0, 1.25, 5.0])
