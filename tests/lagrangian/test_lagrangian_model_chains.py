"""Simulated discrete chains with and without the inextensible approximation (issue 17).

The kink of jumpcheck.exact.chains (200 stiff links, EA = 1000 σ0, the MuJoCo scenario) is
recorded twice from the same seeded simulation: as the inextensible string it approximates
(arc length stretched by the steady strain ε, density mu / (1 + ε): the approximation), and as
it is, for the built-in model ``extensible-string`` (rest length, the links' stiffness as EA,
their tension as sigma). Checked as the extensible string, the record needs no inextensibility
tolerance: its checks pass at the 2 % the extraction honours, as the string's do on the
approximated record, and the law gives the tension from the extracted stretch. Read as the
inextensible string, the same record shows its stretch: ``|X_s| − 1 = ε = T / EA``, the amount
the stiffness predicts, where the approximated record shows at most ε/25.

(Cayley's chain is checked as the inextensible string only: the extensible string has no
reservoir side, whose unstretched state a heap's fields do not give.)
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import jumpcheck
from jumpcheck import extract
from jumpcheck.exact.chains import Chain, kink
from jumpcheck.report import Status

#: these tests read the per-frame bands (``over="sample"``, the strict rule; the record rule of
#: measured data is tested in tests/verdicts/test_verdicts_equivalence.py), at the default tolerance of measured data:
#: the physical scale of P (docs/reference/spec.md §9) is about a tenth of its terms' sizes, which 0.02 was of
RTOL = 0.05
CHAIN = Chain(n_links=200, length=2.0, mu=0.08)


@pytest.fixture(scope="module")
def runs():
    """(approximated run, its extraction), (elastic run, its extraction)."""
    approximated = kink(CHAIN, seed=22)
    elastic = kink(CHAIN, seed=22, model="extensible-string")
    return (approximated, extract(approximated.tree)), (elastic, extract(elastic.tree))


def _stretch(tree, side):
    return np.linalg.norm(np.asarray(tree[side]["X_s"]), axis=1) - 1.0


@pytest.mark.slow
def test_the_elastic_record_is_the_chain_as_it_is(runs):
    (approximated, _), (elastic, _) = runs
    eps = elastic.measured["strain"]
    T = elastic.answer["plus"]["sigma"][0]
    assert elastic.tree["params"] == {"mu": CHAIN.mu, "EA": 1000.0 * 1.2}  # stiffness × sigma0
    assert eps == pytest.approx(T / elastic.tree["params"]["EA"], rel=1e-12)
    f, g = elastic.tree["fields"], approximated.tree["fields"]
    assert f["s"][-1] == pytest.approx(CHAIN.length) and g["s"][-1] == pytest.approx(CHAIN.length * (1 + eps))
    np.testing.assert_array_equal(f["X"], g["X"])  # one simulation, two descriptions
    np.testing.assert_allclose(elastic.answer["s0_dot"], approximated.answer["s0_dot"] / (1 + eps))
    # the link tensions at their midpoints are the steady tension far from the kink
    behind = f["s_sigma"][None, :] < elastic.answer["s0"][:, None] - 0.3
    assert np.median(f["sigma"][behind]) == pytest.approx(T, rel=2e-3)


def test_checked_as_the_extensible_string_without_an_inextensibility_tolerance(runs):
    _, (elastic, result) = runs
    T = elastic.answer["plus"]["sigma"][0]
    eps = elastic.measured["strain"]
    # the extracted stretch is the strain the stiffness gives
    for side in ("plus", "minus"):
        assert np.median(_stretch(result.tree, side)) == pytest.approx(eps, rel=0.005), side
    assert np.median(result.tree["jump"]["s0_dot"]) == pytest.approx(elastic.answer["s0_dot"][0], rel=1e-4)
    case = jumpcheck.check(result.tree, rtol=RTOL, per_sample=True, over="sample").cases[0]
    assert case.body == "model:extensible-string"
    status = {c.id: c.status for c in case.checks}
    assert "inextensibility" not in status
    # per frame the worst frame's band (3δ of P, 3 % of its physical scale) exceeds 5 % of it
    assert [k for k, v in status.items() if v is Status.PASS] == [
        "position",
        "velocity_compatibility",
        "energy",
    ]
    assert status["momentum"] is Status.INCONCLUSIVE
    assert Status.FAIL not in status.values()
    # over the record (the default for measured data) the mean of P is 0.08 % of its scale,
    # with u 0.7 %: it passes
    assert jumpcheck.check(result.tree).cases[0].check("momentum").status is Status.PASS
    # the recorded tension against the law sigma = EA (|X_s| − 1): the fit of the stretch limits it,
    # as EA δλ (inconclusive, not failed, at 2 %)
    law = case.check("constitutive")
    assert law.status is Status.INCONCLUSIVE and law.max_residual < 0.05 * T
    # P = 0 (the continuum's answer) within 3δ at every frame; its error and δ are 0.1 % and 0.2 % of T
    P = case.supplies["P"]
    error, radius = np.linalg.norm(P.values, axis=1), np.linalg.norm(P.uncertainty_values, axis=1)
    assert (error <= 3 * radius).all()
    assert np.median(error) < 0.002 * T and np.median(radius) < 0.003 * T
    # the record mean of P (batch means over the frames): zero within 3 standard errors, and 2 % of T
    assert P.batches is not None
    assert np.linalg.norm(P.mean) < 0.02 * T and (np.abs(P.mean) < 3 * np.asarray(P.stderr)).all()


def test_without_the_recorded_tension_the_law_gives_it_from_the_stretch(runs):
    _, (elastic, result) = runs
    T = elastic.answer["plus"]["sigma"][0]
    EA = elastic.tree["params"]["EA"]
    for side in ("plus", "minus"):
        assert np.median(EA * _stretch(result.tree, side)) == pytest.approx(T, rel=0.005), side
    bare = copy.deepcopy(result.tree)
    for side in ("plus", "minus"):
        bare[side].pop("sigma")
        bare[side]["uncertainty"].pop("sigma")
    case = jumpcheck.check(bare, rtol=RTOL, over="sample").cases[0]
    assert case.check("constitutive").status is Status.NA
    assert Status.FAIL not in [c.status for c in case.checks]
    # P now carries EA times the stretch's uncertainty: consistent, but no longer 2 % of T
    assert case.check("momentum").status is Status.INCONCLUSIVE


def test_read_as_the_inextensible_string_the_stretch_shows_by_the_strain(runs):
    (_, approximate), (elastic, result) = runs
    eps = elastic.measured["strain"]
    rest = copy.deepcopy(result.tree)
    rest["body"] = "string"
    rest.pop("model")
    rest["params"] = {"mu": elastic.tree["params"]["mu"]}
    tight = {"inextensibility": (0.0, 0.25 * eps)}
    case = jumpcheck.check(rest, rtol=RTOL, check_tolerances=tight, over="sample").cases[0]
    inextensibility = case.check("inextensibility")
    assert inextensibility.status is Status.FAIL
    assert inextensibility.max_residual == pytest.approx(eps, rel=0.005)
    for side in ("plus", "minus"):
        assert np.median(_stretch(rest, side)) == pytest.approx(eps, rel=0.005)
    # the approximation: in the strained arc length the string's |X_s| − 1 is a small part of ε
    # (within the band of the tangent's fits, 3δ up to 2.4 ε at the worst frame: not a failure)
    case = jumpcheck.check(approximate.tree, rtol=RTOL, check_tolerances=tight, over="sample").cases[0]
    assert case.check("inextensibility").status is Status.INCONCLUSIVE
    assert case.check("inextensibility").max_residual < eps / 25
    case = jumpcheck.check(approximate.tree, rtol=RTOL, over="sample").cases[0]
    status = {c.id: c.status for c in case.checks}
    assert [k for k, v in status.items() if v is Status.PASS] == [
        "position",
        "velocity_compatibility",
        "inextensibility",
        "energy",
    ]
    assert jumpcheck.check(approximate.tree).cases[0].check("momentum").status is Status.PASS
