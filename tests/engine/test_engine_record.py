"""Record-level statistics (issue 12 item 4): the mean of each supply over a record with a standard
error that accounts for correlation between frames (batch means), and verdicts over the record."""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.engine import _BatchMeans, batch_size
from jumpcheck.exact import string as exact


def _estimate(x: np.ndarray, chunk: int = 1024):
    means = _BatchMeans(len(x))
    for start in range(0, len(x), chunk):
        means.add(start, x[start : start + chunk], None)
    return means.result(x.shape[1:])


def _ar1(rng, n, phi):
    noise = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = noise[0] / np.sqrt(1 - phi**2)
    for i in range(1, n):  # the reference process itself, not a kernel: a loop is clearest
        x[i] = phi * x[i - 1] + noise[i]
    return x


@pytest.mark.parametrize("phi", [0.0, 0.6, 0.9])
def test_the_standard_error_accounts_for_correlation(phi):
    """For an AR(1) record, Var(mean) -> σ²/n (1 + φ)/(1 - φ): the estimate is within 30 % of it
    on average over independent records, and n_eff is n (1 - φ)/(1 + φ) within the same."""
    rng = np.random.default_rng(42)
    n = 20_000
    ratios, counts = [], []
    for _ in range(20):
        x = _ar1(rng, n, phi)
        _, stderr, n_eff, batches = _estimate(x)
        sigma2 = 1 / (1 - phi**2)
        truth = np.sqrt(sigma2 / n * (1 + phi) / (1 - phi))
        ratios.append(stderr / truth)
        counts.append(n_eff / (n * (1 - phi) / (1 + phi)))
        assert batches == -(-n // batch_size(n))
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.3)
    assert np.mean(counts) == pytest.approx(1.0, abs=0.4)


def test_the_statistics_do_not_depend_on_the_chunking():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((5000, 3))
    results = [_estimate(x, chunk) for chunk in (1024, 2048, 5000)]
    for other in results[1:]:
        for a, b in zip(results[0][:3], other[:3], strict=True):
            np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(results[0][0], x.mean(axis=0), rtol=1e-13)


def test_extracted_records_report_standard_errors():
    case = jumpcheck.check("samples/fields-string-fold-noisy.npz").cases[0]
    P = case.supplies["P"]
    assert P.batches >= 4 and np.all(np.asarray(P.stderr) > 0) and np.all(np.asarray(P.n_eff) >= 1)
    as_json = case.to_dict()["supplies"]["E"]
    assert {"stderr", "n_eff", "batches"} <= set(as_json)
    # exact samples are not records: no standard errors unless asked for
    assert "stderr" not in jumpcheck.check(exact.lariat()).cases[0].to_dict()["supplies"]["E"]


def _noisy_lariat(bias: float, n: int = 400):
    """A lariat with extra tension whose declared P carries zero-mean per-frame noise (and a bias)."""
    rng = np.random.default_rng(5)
    tree = exact.lariat(n, seed=6, extra_tension=0.05)
    tree["supplies"]["P"] = tree["supplies"]["P"] + 1e-3 * rng.standard_normal((n, 3)) + bias
    return tree


def test_declared_supplies_over_the_record():
    noisy = _noisy_lariat(0.0)
    assert jumpcheck.check(noisy, expect=None).cases[0].check("momentum").status == "fail"  # per frame
    over = jumpcheck.check(noisy, over="record").cases[0].check("momentum")
    assert over.status == "inconclusive"  # not within 1e-9, but within 3 standard errors
    assert "over the record" in over.reason
    # the record's deviation against its uncertainty (max_residual is the per-frame view's)
    assert over.measurement["deviation"] < 3 * over.max_uncertainty
    assert jumpcheck.check(noisy, over="record", rtol=1e-2).cases[0].check("momentum").status == "pass"
    biased = jumpcheck.check(_noisy_lariat(1e-2), over="record", rtol=1e-4).cases[0].check("momentum")
    assert biased.status == "fail"
    assert biased.measurement["deviation"] == pytest.approx(np.sqrt(3) * 1e-2, rel=0.05)
