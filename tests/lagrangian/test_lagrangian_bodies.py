"""The string and elastica derived from their Lagrangians reproduce the hand-written bodies through
the engine (issue 17): ``jumpcheck.check`` of a sample read as a model document (``"body":
"model"``, ``"model": "string"``) against ``jumpcheck.check`` of the sample itself, on every shipped
sample of those bodies (jump documents, and field documents after extraction): every check's
status, reason, worst sample and residuals, every supply (P, R, E, W, D, A, G, F_ext) per sample,
the uncertainties of extracted data and both invariance verdicts, to 1e-12 relative to the scale
of each quantity (the scales come from the hand-written body, evaluated directly)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import jumpcheck
from jumpcheck import record_checks
from jumpcheck.bodies import BODIES
from jumpcheck.bodies._base import components
from jumpcheck.documents import extracted_tree, load, parse
from jumpcheck.exact import fields as exact
from jumpcheck.lagrangian import jump, kernels, load_model
from jumpcheck.lagrangian.body import model_body
from jumpcheck.readers import read_tree
from jumpcheck.report import Status
from tests.helpers import SAMPLES
from tests.helpers.elastica_states import random_state

RTOL = 1e-12
#: every sample of the two bodies, the free ends (void sides) and the accelerations included
SAMPLE_FILES = sorted(
    p
    for p in SAMPLES.iterdir()
    if p.name.startswith(("string-", "elastica-", "fields-string-", "fields-elastica-"))
)


def _tree(path):
    """The sample as a jump-state tree (a field document extracted with the default settings)."""
    tree = read_tree(str(path))
    if tree["kind"] == "fields":
        tree = extracted_tree(load(path), str(path))
    return tree


def as_model(tree):
    """The same document read as a document of the built-in model of the same name (its void
    side, X_tt, X_ts, X_ss and s0_ddot as they are)."""
    return {**tree, "body": "model", "model": tree["body"]}


def _scales(tree, agent, velocity=None):
    """Reference scales from the hand-written body, evaluated directly: per check (the largest
    scale of its residuals, a declared supply's magnitude included) and per supply (per sample)."""
    doc = parse(tree)
    body = BODIES[doc.body]
    state = body.state(doc)
    if agent == "velocity":  # the agent's velocity: the command line's, else the document's
        given = velocity if velocity is not None else tree["jump"]["agent"]
        state = dataclasses.replace(state, V_agent=np.atleast_2d(np.asarray(given, float)))
    evaluation = body.evaluate(state)
    supplies = evaluation.supplies(agent)
    checks = {
        check: max(float(np.max(c.scale)) for c in components(result))
        for check, result in evaluation.checks.items()
        if not isinstance(result, str)
    }
    declared = {}
    if doc.supplies is not None:
        declared = {s.name: getattr(doc.supplies, s.name) for s in body.supplies if s.declarable}
    for s in body.supplies:
        if s.check is not None and s.name in supplies:
            target = declared.get(s.name)
            size = float(np.max(np.abs(target))) if target is not None else 0.0
            checks[s.check] = max(checks.get(s.check, 0.0), float(np.max(supplies[s.name].scale)) + size)
    checks["dissipation"] = float(np.max(supplies["A"].scale))
    for c in body.checks:  # record checks: the scales the extraction record gives them
        found = record_checks.evaluate(c.id, doc, doc.n_samples) if c.record else "n/a"
        if not isinstance(found, str):
            parts, _ = found.chunk(0, doc.n_samples, supplies)
            checks[c.id] = max(float(np.max(p.scale)) for p in parts)
    speed = np.abs(doc.jump.s0_dot)
    per_sample = {name: q.scale for name, q in supplies.items()}
    per_sample["G"] = np.divide(supplies["A"].scale, speed, out=np.zeros_like(speed), where=speed > 0)
    per_sample["F_ext"] = supplies["P"].scale
    return checks, per_sample


#: a declared supply is compared on its physical scale (docs/reference/spec.md §9), which is smaller than the
#: terms it is summed from (at most ROUNDING / rtol of them: 7e4 at rtol 1e-9), so the two
#: implementations' rounding of a supply, divided by it, differs by up to that much more
SUPPLY_RTOL = 1e-10
#: a record verdict's mean is weighted by 1/δ², and δ (a difference of perturbed evaluations)
#: carries the implementations' rounding relative to itself into the weights
RECORD_RTOL = 1e-9


def _close(got, want, scale, what, rtol=RTOL):
    got, want = np.broadcast_arrays(np.asarray(got, float), np.asarray(want, float))
    err = np.abs(got - want).reshape(got.shape[0], -1).max(axis=1) if got.ndim else np.abs(got - want)
    reference = np.maximum(np.broadcast_to(scale, np.shape(err)), 1e-300)
    worst = float(np.max(err / reference))
    assert worst <= rtol, f"{what}: relative difference {worst:.3g}"
    return worst


def compare_cases(hand, derived, check_scales, supply_scales, what: str) -> float:
    """Assert that two case reports agree; return the worst relative difference seen."""
    worst = 0.0
    assert derived.n_samples == hand.n_samples and derived.agent == hand.agent
    assert [c.id for c in derived.checks] == [c.id for c in hand.checks], what
    for h, d in zip(hand.checks, derived.checks, strict=True):
        where = f"{what}: {h.id}"
        assert (d.status, d.reason, d.equation) == (h.status, h.reason, h.equation), where
        if h.status == Status.NA:
            continue
        scale = check_scales[h.id]
        record = h.measurement is not None and "tau_pass" in h.measurement
        supply = h.id in ("momentum", "energy", "torque", "dissipation")
        tight = RECORD_RTOL if record else SUPPLY_RTOL if supply else RTOL
        worst = max(worst, _close(d.max_residual, h.max_residual, scale, where, tight))
        worst = max(worst, _close(d.max_scaled_residual, h.max_scaled_residual, 1.0, where, tight))
        per = SUPPLY_RTOL if supply else RTOL
        worst = max(worst, _close(d.values, h.values, 1.0, where + " (per sample)", per))
        if h.status == Status.FAIL and d.worst_sample != h.worst_sample:  # a tie within 1e-12
            _close(h.values[d.worst_sample], h.values[h.worst_sample], h.values[h.worst_sample], where)
        if h.max_uncertainty is not None:
            worst = max(worst, _close(d.max_uncertainty, h.max_uncertainty, scale, where + " (δ)"))
    assert list(derived.supplies) == list(hand.supplies), what
    for name, h in hand.supplies.items():
        d, scale = derived.supplies[name], supply_scales[name]
        where = f"{what}: supply {name}"
        assert d.n_defined == h.n_defined, where
        if h.defined is not None:
            assert (d.defined == h.defined).all(), where
        worst = max(worst, _close(d.values, h.values, scale, where))
        if h.mean is not None:
            worst = max(worst, _close(d.mean, h.mean, np.max(scale), where + " (mean)"))
        if h.uncertainty_values is not None:
            worst = max(worst, _close(d.uncertainty_values, h.uncertainty_values, scale, where + " (δ)"))
    for kind in ("galilean", "rotation"):
        h, d = hand.invariance[kind], derived.invariance[kind]
        assert (d.passed, d.n_samples, d.reason is None) == (h.passed, h.n_samples, h.reason is None), kind
        assert d.boosts == h.boosts
        if not h.passed:  # where it passes, both changes are rounding (within the tolerance)
            for name, change in h.max_change.items():
                _close(d.max_change[name], change, max(change, np.max(supply_scales[name])), f"{kind} {name}")
    assert derived.declared == hand.declared, what
    return worst


def _checked(tree, **options):
    hand = jumpcheck.check(tree, per_sample=True, **options).cases[0]
    derived = jumpcheck.check(as_model(tree), per_sample=True, **options).cases[0]
    return hand, derived


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=[p.name for p in SAMPLE_FILES])
def test_the_derived_body_reproduces_the_handwritten_one_through_the_engine(path):
    tree = _tree(path)
    hand, derived = _checked(tree)
    assert derived.body == f"model:{tree['body']}" and hand.body == tree["body"]
    checks, supplies = _scales(tree, hand.agent)
    compare_cases(hand, derived, checks, supplies, path.name)
    # the JSON reports have the same keys and the same words (every status, reason, agent)
    assert _shape(derived.to_dict()) == _shape(hand.to_dict())


def _shape(tree):
    """A report's keys, strings and booleans (numbers left out; the body named as the sample's)."""
    if isinstance(tree, dict):
        return {k: _shape(v) for k, v in tree.items() if k != "body"}
    if isinstance(tree, list):
        return [_shape(v) for v in tree]
    return tree if isinstance(tree, (str, bool)) or tree is None else "number"


AGENTS = [
    ("string-peel.json", {"agent": "plus"}),
    ("string-peel.json", {"agent": "discontinuity", "passive": True}),
    ("string-table.json", {"agent": [0.3, -1.0, 2.0], "boosts": [(1e4, 0, 0)]}),
    ("string-peel-moving-substrate.npz", {"invariance": "all"}),
    ("elastica-rolling.json", {"agent": "minus", "passive": True, "expect": {"R": 0}}),
    ("elastica-kink.npz", {"agent": "velocity-given", "invariance": "all"}),
    ("elastica-smooth-contact.json", {"expect": {"P": 0, "E": 0, "W": 0}, "rtol": 1e-6}),
    ("fields-string-fold-noisy.npz", {"passive": True, "agent": "minus"}),
]


@pytest.mark.parametrize(("name", "options"), AGENTS, ids=[f"{n}-{sorted(o)}" for n, o in AGENTS])
def test_agents_boosts_declarations_and_passive_discontinuities_agree(name, options):
    tree = _tree(SAMPLES / name)
    if options.get("agent") == "velocity-given":
        n = len(tree["jump"]["s0_dot"])
        tree["jump"] = {**tree["jump"], "agent": np.random.default_rng(3).normal(size=(n, 3))}
        options = {k: v for k, v in options.items() if k != "agent"}
    hand, derived = _checked(tree, **options)
    assert derived.agent == hand.agent
    checks, supplies = _scales(tree, hand.agent, options.get("agent"))
    compare_cases(hand, derived, checks, supplies, name)


def test_chunking_gives_the_same_model_report():
    """A long record in chunks of 1024 samples: the same report as in one chunk."""
    rng = np.random.default_rng(8)
    state = random_state(rng, n=3000)
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "model": "elastica",
        "params": {"mu": 0.7, "M": state.M, "B": state.B},
        "jump": {"s0_dot": state.s0_dot, "t": state.t},
        "plus": {
            f: getattr(state.plus, f) for f in ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts", "sigma")
        },
        "minus": {
            f: getattr(state.minus, f) for f in ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts", "sigma")
        },
    }
    whole = jumpcheck.check(tree, per_sample=True).cases[0]
    chunked = jumpcheck.check(tree, per_sample=True, chunk_size=1024).cases[0]
    assert whole.to_dict() == chunked.to_dict()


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
    """Every term non-zero and no constraint imposed: the model body's brackets and residuals are
    the hand-written body's, as polynomials are, with the same scales."""
    from jumpcheck.bodies.elastica import Elastica

    rng = np.random.default_rng(seed)
    state = random_state(rng, n=64)
    # and the further limits of acceleration_compatibility, at random too
    state = dataclasses.replace(
        state,
        plus=dataclasses.replace(state.plus, X_tt=rng.normal(size=(64, 3))),
        minus=dataclasses.replace(state.minus, X_tt=rng.normal(size=(64, 3))),
        s0_ddot=rng.normal(size=64),
    )
    want = Elastica.evaluate(state)
    assert not isinstance(want.checks["acceleration_compatibility"], str)
    body = model_body("elastica")
    plus, minus, _ = _state_arrays(state)
    model_state = body._state_class(
        plus=body._side_class(**plus, X_tt=state.plus.X_tt),
        minus=body._side_class(**minus, X_tt=state.minus.X_tt),
        s0_dot=state.s0_dot,
        s0_ddot=state.s0_ddot,
        t=state.t,
    )
    got = body.evaluate(model_state)
    for agent in ("mean", "plus", "discontinuity"):
        g, w = got.supplies(agent), want.supplies(agent)
        for name in ("P", "R", "W", "E", "D", "A"):
            _close(g[name].value, w[name].value, w[name].scale, name)
            np.testing.assert_allclose(g[name].scale, w[name].scale, rtol=1e-13)
    for check, result in want.checks.items():
        if isinstance(result, str):
            assert got.checks[check] == result
            continue
        for a, b in zip(components(got.checks[check]), components(result), strict=True):
            _close(a.value, b.value, b.scale, check)
            np.testing.assert_allclose(a.scale, b.scale, rtol=1e-13)
    assert np.abs(got.brackets["R"].value).max() > 0.1 and np.abs(got.supplies()["E"].value).max() > 0.1


def test_mass_is_checked_in_flux_form():
    """docs/reference/spec.md §2.1: ``[[mu]] s0_dot = 0``. A splice of ropes of different density that does not move
    through the material (s0_dot = 0) conserves mass; one that moves does not."""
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


# --- acceleration_compatibility and free ends: the same reports as the hand-written bodies ----------


def _flow(curve, s0_dot, s0_ddot):
    """X = Γ(s − s0(t)) at s = s0: X_ss = Γ'', X_ts = −s0_dot Γ'', X_tt = s0_dot² Γ'' − s0_ddot Γ'
    (differentiating X(s, t) = Γ(s − s0(t)) twice)."""
    zero = np.zeros_like(s0_dot)
    d1, d2 = curve.d(zero, 1), curve.d(zero, 2)
    return {
        "X_ss": d2,
        "X_ts": -s0_dot[:, None] * d2,
        "X_tt": (s0_dot**2)[:, None] * d2 - s0_ddot[:, None] * d1,
    }


class _AcceleratingLariat(exact.Lariat):
    """The lariat's shape with the flow speeding up, s0 = s_mid − T t − ½ 0.8 t²."""

    def s0(self, t):
        return exact._quadratic(t, 0.5 * self.length, -self.T, -0.8)


class _AcceleratingCayley(exact.Cayley):
    """Cayley's chain drawn ever faster, s0 = s_mid − v t − ½ 1.3 t²."""

    def s0(self, t):
        return exact._quadratic(t, 0.5 * self.length, -self.v, -1.3)


def _accelerating(motion, sides):
    """The exact limits of ``motion`` at 9 times with jump.s0_ddot and each side's X_tt, X_ts,
    X_ss of the flow X = Γ(s − s0(t))."""
    t = np.linspace(-0.4, 0.4, 9)
    _, s0_dot, s0_ddot = motion.s0(t)
    tree = motion.limits(t)
    tree["jump"]["s0_ddot"] = s0_ddot
    for label in sides:
        curve = motion.curves[label] if hasattr(motion, "curves") else motion.curve
        tree[label].update(_flow(curve, s0_dot, s0_ddot))
    return tree


ACCELERATING = {
    "lariat": (lambda: _accelerating(exact.Lariat(), ("plus", "minus")), "pass"),
    "lariat-accelerating": (lambda: _accelerating(_AcceleratingLariat(), ("plus", "minus")), "pass"),
    # the heap is a reservoir: no second side to match
    "cayley-accelerating": (lambda: _accelerating(_AcceleratingCayley(), ("plus",)), "n/a"),
}


@pytest.mark.parametrize("name", list(ACCELERATING))
def test_acceleration_compatibility_of_the_model_is_the_hand_written_one(name):
    """On the exact lariat (steady and speeding up) and Cayley's accelerating pick-up, the
    derived string reports acceleration_compatibility (and everything else) as the built-in
    string does; on the lariat it holds to 1e-12."""
    make, status = ACCELERATING[name]
    tree = make()
    hand, derived = _checked(tree)
    checks, supplies = _scales(tree, hand.agent)
    compare_cases(hand, derived, checks, supplies, name)
    check = derived.check("acceleration_compatibility")
    assert check.status == status and check.equation == "compatibility"
    if status == "pass":
        assert check.max_residual <= 1e-12
    else:
        assert check.reason == "the minus side is a reservoir: there is no second side to match"


def test_a_wrong_acceleration_fails_the_model_by_the_error():
    """X_tt+ off by δ (a fit wrong at second order): the residual is |δ| exactly, as for the
    built-in string, while velocity_compatibility still passes."""
    tree = _accelerating(_AcceleratingLariat(), ("plus", "minus"))
    delta = np.random.default_rng(11).normal(scale=1e-3, size=(9, 3))
    tree["plus"]["X_tt"] = tree["plus"]["X_tt"] + delta
    hand, derived = _checked(tree)
    checks, supplies = _scales(tree, hand.agent)
    compare_cases(hand, derived, checks, supplies, "wrong X_tt")
    check = derived.check("acceleration_compatibility")
    assert check.status == "fail"
    assert check.max_residual == pytest.approx(np.linalg.norm(delta, axis=1).max(), rel=1e-9)
    assert derived.check("velocity_compatibility").status == "pass"


def _voided(path, label, driven):
    tree = _tree(SAMPLES / path)
    tree[label] = {"void": True, "driven": True} if driven else {"void": True}
    tree.pop("supplies", None)  # a declaration would make a free end a driven one
    if isinstance(tree["jump"].get("agent"), str) and tree["jump"]["agent"] == label:
        del tree["jump"]["agent"]
    return tree


VOIDED = [
    ("string-lariat.json", "plus", False),
    ("string-lariat.json", "minus", True),
    ("string-peel.json", "minus", False),
    ("elastica-rolling.json", "plus", False),
    ("elastica-rolling.json", "minus", True),
    ("fields-string-fold.npz", "plus", False),
]


@pytest.mark.parametrize(("path", "label", "driven"), VOIDED, ids=[f"{p}-{s}-{d}" for p, s, d in VOIDED])
def test_free_and_driven_ends_of_the_model_are_the_hand_written_ones(path, label, driven):
    """A sample with one side made void (free, or driven): the same report, the brackets the
    material side's one-sided fluxes, at a free end P, W (and the elastica's R) declared zero."""
    tree = _voided(path, label, driven)
    hand, derived = _checked(tree)
    checks, supplies = _scales(tree, hand.agent)
    compare_cases(hand, derived, checks, supplies, f"{path} {label} void")
    assert derived.declared["end"] == {
        "side": label,
        "kind": "driven" if driven else "free",
        "vanish": [] if driven else ["P", "R", "W"] if path.startswith("elastica") else ["P", "W"],
    }
    assert {c.id: c.status for c in derived.checks}["position"] == "n/a"
