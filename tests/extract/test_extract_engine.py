"""Uncertainties in the engine: propagation against an independent reference, and the
pass / fail / inconclusive rule."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import jumpcheck
from jumpcheck.bodies import get
from jumpcheck.documents import parse
from jumpcheck.report import EXIT_FAIL, EXIT_INCONCLUSIVE, EXIT_OK, Report
from jumpcheck.tolerances import COVERAGE
from jumpcheck.uncertainty import Propagation, perturbations, uncertain
from tests.helpers import assert_same_tree, string_tree

STRING = get("string")
FIELDS = ("X", "X_s", "X_t", "sigma")


def _random_case(rng, n=6):
    """A string jump state with every field uncertain, and the δ as arrays."""

    def unit(k):
        v = rng.standard_normal((k, 3))
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": 0.7},
        "jump": {"s0_dot": rng.uniform(-2, 2, n), "uncertainty": {"s0_dot": rng.uniform(0, 0.1, n)}},
    }
    for side in ("plus", "minus"):
        values = {
            "X": rng.standard_normal((n, 3)),
            "X_s": unit(n),
            "X_t": rng.standard_normal((n, 3)),
            "sigma": rng.uniform(0.5, 2.0, n),
        }
        delta = {k: rng.uniform(0, 0.05, v.shape) for k, v in values.items()}
        tree[side] = {**values, "uncertainty": delta}
    return tree


def _reference_P_E(t):
    """P and E of docs/reference/spec.md §2.1 written out directly (not through jumpcheck's kernels)."""
    mu, s0_dot = t["params"]["mu"], t["jump"]["s0_dot"]
    out = {}
    for side in ("plus", "minus"):
        f = t[side]
        out[side] = (
            f["sigma"][:, None] * f["X_s"] + mu * s0_dot[:, None] * f["X_t"],
            f["sigma"] * np.sum(f["X_s"] * f["X_t"], axis=1)
            + 0.5 * mu * s0_dot * np.sum(f["X_t"] ** 2, axis=1),
        )
    P = out["plus"][0] - out["minus"][0]
    W = out["plus"][1] - out["minus"][1]
    E = W - 0.5 * np.sum(P * (t["plus"]["X_t"] + t["minus"]["X_t"]), axis=1)
    return P, E


def _reference_uncertainty(tree, eps=1e-6):
    """Per field Σ_c |∂q/∂x_c| δ_c, fields in quadrature, by central differences of the reference."""
    import copy

    dP2, dE2 = 0.0, 0.0
    inputs = [("jump", "s0_dot")] + [(s, k) for s in ("plus", "minus") for k in FIELDS]
    for block, name in inputs:
        value = np.asarray(tree[block][name], dtype=float)
        delta = np.asarray(tree[block]["uncertainty"][name], dtype=float)
        flat_shape = (value.shape[0], -1)
        field_P, field_E = 0.0, 0.0
        for c in range(value.reshape(flat_shape).shape[1]):
            moved = []
            for sign in (1, -1):
                t = copy.deepcopy(tree)
                v = value.reshape(flat_shape).copy()
                v[:, c] += sign * eps
                t[block][name] = v.reshape(value.shape)
                moved.append(_reference_P_E(t))
            gP = (moved[0][0] - moved[1][0]) / (2 * eps)
            gE = (moved[0][1] - moved[1][1]) / (2 * eps)
            d = delta.reshape(flat_shape)[:, c]
            field_P = field_P + np.abs(gP) * d[:, None]
            field_E = field_E + np.abs(gE) * d
        dP2, dE2 = dP2 + field_P**2, dE2 + field_E**2
    return np.sqrt(dP2), np.sqrt(dE2)


def test_propagation_matches_an_independent_reference():
    tree = _random_case(np.random.default_rng(8))
    doc = parse(tree)
    n = doc.n_samples
    unc = Propagation(STRING, doc).chunk(0, n, n)
    ev = STRING.evaluate(STRING.state(doc)).supplies()
    P_ref, E_ref = _reference_P_E(tree)
    np.testing.assert_allclose(ev["P"].value, P_ref, rtol=1e-12)
    np.testing.assert_allclose(ev["E"].value, E_ref, rtol=1e-12, atol=1e-14)
    dP_ref, dE_ref = _reference_uncertainty(tree)
    np.testing.assert_allclose(unc.supply("P", ev["P"].value), dP_ref, rtol=1e-6)
    # E is quadratic in X_t, so a central difference of size δ is the derivative times δ exactly
    np.testing.assert_allclose(unc.supply("E", ev["E"].value), dE_ref, rtol=1e-6)
    np.testing.assert_allclose(unc.radius("P", ev["P"].value), np.linalg.norm(dP_ref, axis=1), rtol=1e-6)


def _random_correlations(rng, n):
    """n random 3×3 correlation matrices: from random covariances, one of them nearly of rank 1."""
    A = rng.standard_normal((n, 3, 3))
    A[:, :, 0] *= 30.0  # a dominant direction, as a wake's ripple across the body gives
    C = A @ np.swapaxes(A, 1, 2)
    d = np.sqrt(np.einsum("nii->ni", C))
    return C / (d[:, :, None] * d[:, None, :])


def test_correlated_components_propagate_jointly():
    """With a correlation R of a field's errors, var q = Σ_cd Δ_c R_cd Δ_d (J C Jᵀ with C = D R D),
    against the gradients of the written-out reference; the missing correlation's worst case,
    Σ_c |Δ_c|, bounds it; R = I is quadrature."""
    rng = np.random.default_rng(10)
    tree = _random_case(rng)
    n = tree["jump"]["s0_dot"].size
    correlations = {}
    for side in ("plus", "minus"):
        correlations[side] = {name: _random_correlations(rng, n) for name in ("X", "X_s", "X_t")}
        tree[side]["uncertainty"]["correlation"] = correlations[side]
    doc = parse(tree)
    unc = Propagation(STRING, doc).chunk(0, n, n)
    ev = STRING.evaluate(STRING.state(doc)).supplies()
    eps = 1e-6
    varP, varE = 0.0, 0.0
    for block, name in [("jump", "s0_dot")] + [(s, k) for s in ("plus", "minus") for k in FIELDS]:
        value = np.asarray(tree[block][name], dtype=float)
        delta = np.asarray(tree[block]["uncertainty"][name], dtype=float).reshape(n, -1)
        gradients = []
        for c in range(delta.shape[1]):
            moved = []
            for sign in (1, -1):
                t = copy.deepcopy(tree)
                v = value.reshape(n, -1).copy()
                v[:, c] += sign * eps
                t[block][name] = v.reshape(value.shape)
                moved.append(_reference_P_E(t))
            gradients.append([(a - b) / (2 * eps) for a, b in zip(moved[0], moved[1], strict=True)])
        gP = np.stack([g[0] for g in gradients], axis=1) * delta[:, :, None]  # (n, c, 3)
        gE = np.stack([g[1] for g in gradients], axis=1) * delta  # (n, c)
        R = correlations[block][name] if block != "jump" and name in ("X", "X_s", "X_t") else None
        if R is None:  # as alike as can be
            varP, varE = varP + np.abs(gP).sum(axis=1) ** 2, varE + np.abs(gE).sum(axis=1) ** 2
        else:
            varP = varP + np.einsum("ncd,nck,ndk->nk", R, gP, gP)
            varE = varE + np.einsum("ncd,nc,nd->n", R, gE, gE)
    np.testing.assert_allclose(unc.supply("P", ev["P"].value), np.sqrt(varP), rtol=1e-6)
    np.testing.assert_allclose(unc.supply("E", ev["E"].value), np.sqrt(varE), rtol=1e-6)
    worst = Propagation(STRING, parse(_random_case(np.random.default_rng(10)))).chunk(0, n, n)
    assert (unc.supply("E", ev["E"].value) <= worst.supply("E", ev["E"].value) * (1 + 1e-12)).all()
    assert (unc.supply("E", ev["E"].value) < 0.9 * worst.supply("E", ev["E"].value)).any()
    # the radius of a residual: the same, summed over its components
    for side in ("plus", "minus"):
        eye = np.broadcast_to(np.eye(3), (n, 3, 3))
        tree[side]["uncertainty"]["correlation"] = {k: eye for k in ("X", "X_s", "X_t")}
    identity = Propagation(STRING, parse(tree)).chunk(0, n, n)
    # position [[X]]: moved by δ_c in component c of each side's X, so its radius is the quadrature sum
    squares = sum(np.asarray(tree[s]["uncertainty"]["X"]) ** 2 for s in ("plus", "minus"))
    expected = np.sqrt(squares.sum(axis=1))
    np.testing.assert_allclose(identity.check("position", 1)[0], expected, rtol=1e-12)


def test_one_perturbation_pair_per_uncertain_component():
    tree = string_tree(**{"plus.uncertainty": {"X_s": [0.1, 0.0, 0.2], "sigma": 0.1}})
    doc = parse(tree)
    found = {name: len(pairs) for name, pairs, _ in perturbations(STRING, doc)}
    # the zero y component of X_s is not perturbed
    assert found == {"plus.X_s": 2, "plus.sigma": 1}
    assert uncertain(STRING, doc)
    assert not uncertain(STRING, parse(string_tree()))
    assert Propagation.of(STRING, parse(string_tree())) is None


def _case(sigma_plus=4.0, delta_sigma=None, **kwargs):
    tree = string_tree(**{"plus.sigma": sigma_plus, "supplies": {"P": [0, 0, 0]}})
    if delta_sigma is not None:
        tree["plus"]["uncertainty"] = {"sigma": delta_sigma}
    return jumpcheck.check(tree, **kwargs).cases[0]


def test_without_uncertainty_nothing_changes():
    case = _case()
    momentum = case.check("momentum")
    assert momentum.status == "pass"
    assert momentum.max_uncertainty is None
    assert case.supplies["P"].uncertainty is None


@pytest.mark.parametrize(
    ("sigma_plus", "delta", "rtol", "status"),
    [
        # exact residual, but the band 3δ is wider than the tolerance: cannot tell
        (4.0, 1e-3, None, "inconclusive"),
        # exact residual and a band within the tolerance
        (4.0, 1e-3, 1e-2, "pass"),
        # a residual of 0.01 inside its band 3 · 0.01
        (4.01, 1e-2, None, "inconclusive"),
        # a residual of 0.01 well outside its band 3 · 0.001
        (4.01, 1e-3, None, "fail"),
        # a residual beyond the tolerance, with a band within it: the residual decides
        (4.01, 1e-5, 1e-4, "fail"),
        # a small residual within a tolerance that also holds the band
        (4.0001, 1e-5, 1e-2, "pass"),
    ],
)
def test_status_rule(sigma_plus, delta, rtol, status):
    case = _case(sigma_plus, delta, rtol=rtol)
    momentum = case.check("momentum")
    assert momentum.status == status
    assert momentum.max_uncertainty == pytest.approx(delta)
    expected_exit = {"pass": EXIT_OK, "inconclusive": EXIT_INCONCLUSIVE, "fail": EXIT_FAIL}[status]
    assert case.exit_code == expected_exit


def test_the_band_is_coverage_times_delta():
    # a residual of exactly 0.01 (|X_s| = 1): inside 3δ for δ just above 0.01 / 3, outside below
    assert _case(4.01, 1.01e-2 / COVERAGE).check("momentum").status == "inconclusive"
    assert _case(4.01, 0.99e-2 / COVERAGE).check("momentum").status == "fail"


def test_supply_uncertainties_are_reported():
    case = _case(4.0, 1e-3)
    P = case.supplies["P"]
    # δP = |X_s+| δσ+ along X_s+, which is x in sample 0 and y in sample 1
    np.testing.assert_allclose(P.uncertainty, [1e-3, 1e-3, 0.0])
    E = case.supplies["E"]
    # E = W - ½ P·(X_t+ + X_t-): δE = |X_s·X_t - ½ X_s·(X_t+ + X_t-)| δσ = |2 - 1| δσ
    assert E.uncertainty == pytest.approx(1e-3)
    assert case.supplies["G"].uncertainty == pytest.approx(1e-3 / 2)


def test_per_sample_uncertainties_in_the_json_report():
    tree = string_tree(**{"plus.uncertainty": {"sigma": [1e-3, 2e-3]}})
    report = jumpcheck.check(tree, per_sample=True)
    out = json.loads(json.dumps(report.to_dict(per_sample=True)))
    P = out["cases"][0]["supplies"]["P"]
    np.testing.assert_allclose(P["uncertainty_values"], [[1e-3, 0, 0], [0, 2e-3, 0]])
    checks = {c["id"]: c for c in out["cases"][0]["checks"]}
    # sigma does not enter |X_s| - 1: its uncertainty is zero there, and the check passes
    assert checks["inextensibility"]["status"] == "pass"
    assert checks["inextensibility"]["max_uncertainty"] == 0.0
    assert checks["momentum"]["status"] == "n/a"


def test_worst_exit_over_cases():
    inconclusive = jumpcheck.check(string_tree(**{"plus.uncertainty": {"X_s": [1e-3, 1e-3, 0]}}))
    failed = jumpcheck.check(string_tree(**{"plus.sigma": 5.0}), expect={"P": 0})
    assert inconclusive.exit_code == EXIT_INCONCLUSIVE
    assert failed.exit_code == EXIT_FAIL
    assert (inconclusive + failed).exit_code == EXIT_FAIL
    assert Report(inconclusive.cases + inconclusive.cases).exit_code == EXIT_INCONCLUSIVE
    assert inconclusive.cases[0].status == "inconclusive"
    assert not inconclusive.passed


def test_fields_are_extracted_on_the_fly_and_say_so():
    from jumpcheck.exact.fields import Fold, sample

    report = jumpcheck.check(sample(Fold(), 60, frames=25))
    case = report.cases[0]
    info = case.extraction
    assert info["on_the_fly"] is True
    assert info["from"] == "fields"
    assert info["settings"]["window"] == "adaptive"
    assert info["frames"]["used"] == case.n_samples
    assert info["frames"]["total"] == 25
    assert len(info["track"]["s0"]) == case.n_samples
    json.dumps(report.to_dict())
    assert all(c.max_uncertainty is not None for c in case.checks if c.status != "n/a")


def test_uncertainties_do_not_depend_on_the_chunking():
    tree = _random_case(np.random.default_rng(9), n=2600)
    tree["supplies"] = {"P": [0, 0, 0]}
    whole = jumpcheck.check(tree, per_sample=True).cases[0]
    chunked = jumpcheck.check(tree, per_sample=True, chunk_size=1024).cases[0]
    for name in ("P", "E", "G"):
        np.testing.assert_array_equal(
            whole.supplies[name].uncertainty_values, chunked.supplies[name].uncertainty_values
        )
        np.testing.assert_array_equal(whole.supplies[name].uncertainty, chunked.supplies[name].uncertainty)
    for a, b in zip(whole.checks, chunked.checks, strict=True):
        assert (a.status, a.max_uncertainty, a.worst_sample) == (b.status, b.max_uncertainty, b.worst_sample)


def test_a_smaller_ladder_scans_more_frames_at_once_with_the_same_result(monkeypatch):
    """With every setting given the ladder is one window, and the scan takes CHUNK_GROWTH times
    more frames per chunk than the default ladder's: the extraction is the one scanned in the
    default ladder's chunks, every array of it bit for bit."""
    from jumpcheck.exact.fields import Lariat, sample
    from jumpcheck.extraction import Settings, _extract

    doc = parse(sample(Lariat(), 120, frames=600, nodes_per_frame=0.02, noise=1e-4, seed=4))
    settings = Settings(degree=2, window=20, gap=5)
    calls = []
    scan = _extract._scan_chunk
    monkeypatch.setattr(_extract, "_scan_chunk", lambda *a: calls.append(a[5].size) or scan(*a))
    together = jumpcheck.extract(doc, settings).tree
    assert max(calls) == 600  # one chunk per side and group
    calls.clear()
    monkeypatch.setattr(_extract, "CHUNK_GROWTH", 1)
    apart = jumpcheck.extract(doc, settings).tree
    assert max(calls) == 128  # the default ladder's chunks
    assert_same_tree(together, apart)
