"""Extraction converges at the promised order; its uncertainties cover the true errors.

Manufactured motions (jumpcheck.exact.fields) are sampled at n = 50, 100,
200, 400 nodes with the frame interval following the node spacing; the
extracted P and E are compared with the exact ones at the same frames.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from jumpcheck.exact.fields import Cayley, Fold, Lariat, Peel
from jumpcheck.exact.study import compare, convergence
from jumpcheck.extraction import Settings, promised_order

FRAMES = 31
# every fit setting fixed (gap and window as the fixed defaults before the adaptive ones), so that
# the order is the method's
LINEAR = Settings(degree=1, window=8, gap=3, time_degree=1, time_window=9)
CUBIC = Settings(degree=3, window=16, gap=3, time_degree=3, time_window=13)
QUINTIC = Settings(degree=5, window=16, time_degree=5, time_window=17)

CASES = {
    "lariat, velocities fitted": (Lariat, {"X_t": False}, Settings()),
    "lariat, tracked": (Lariat, {"track": False}, Settings()),
    "lariat, cubic": (Lariat, {}, CUBIC),
    "cayley": (Cayley, {}, Settings()),
    "cayley, linear, velocities fitted": (Cayley, {"X_t": False}, LINEAR),
    "fold, tension at links": (Fold, {"sigma_at_links": True}, Settings()),
    "elastica peel": (Peel, {}, Settings()),
    "elastica peel, velocities fitted, tracked": (Peel, {"X_t": False, "track": False}, Settings()),
    "elastica peel, degree 5": (Peel, {}, QUINTIC),
}


@pytest.fixture(scope="module", params=list(CASES))
def study(request):
    motion, options, settings = CASES[request.param]
    result = convergence(motion(), settings, frames=FRAMES, **options)
    order = promised_order(motion.body, settings, velocities=options.get("X_t", True))
    return request.param, result, order


def test_P_converges_at_the_promised_order(study):
    name, result, order = study
    assert all(f >= 9 for f in result["frames"]), result["frames"]
    errors = result["error_P"]
    assert all(b < a for a, b in itertools.pairwise(errors)), errors
    assert result["order_P"] >= order - 0.3, (name, result)
    # and not by luck of a vanishing error: the error is well above rounding (1e-16 of P's
    # scale, about 1; the extraction's smallest errors at n = 400 are 6e-10)
    assert errors[-1] > 1e-11


def test_E_converges_at_the_promised_order(study):
    name, result, order = study
    if name.startswith("fold"):
        # (X_s+ + X_s-) ⊥ [[X_s]] on the mirrored helix, so E does not see the fit errors
        assert max(result["error_E"]) < 1e-12
        return
    assert result["order_E"] >= order - 0.3, (name, result)
    assert result["error_E"][-1] > 2e-14  # ~100 times rounding (the peel's E reaches 2e-13)


def test_orders_follow_the_degree():
    """Degree 1 converges at first order and degree 3 at third: the order is the method's."""
    linear = convergence(Lariat(), LINEAR, frames=FRAMES)
    cubic = convergence(Lariat(), CUBIC, frames=FRAMES)
    assert linear["order_P"] == pytest.approx(1.0, abs=0.15)
    assert cubic["order_P"] == pytest.approx(3.0, abs=0.3)


def test_promised_orders_of_the_elastica():
    # X_sss from a quartic errs like h^2; a quintic gains one order, and the adaptive default's
    # highest candidate is a quintic
    assert promised_order("elastica", Settings(degree=4, window=14, gap=2)) == 2
    assert promised_order("elastica", QUINTIC) == 3
    assert promised_order("elastica") == 3


def test_exact_data_errors_lie_within_their_uncertainty():
    for motion in (Lariat(), Fold(), Cayley(), Peel()):
        c = compare(motion, 100, frames=FRAMES)
        assert (c.error_P <= 3 * c.radius_P).all()
        assert (c.error_E <= 3 * c.dE + 1e-15).all()


NOISY = {
    "lariat": (Lariat, {}),
    "lariat, velocities fitted": (Lariat, {"X_t": False}),
    "lariat, tracked": (Lariat, {"track": False}),
    "fold": (Fold, {"sigma_at_links": True}),
    "fold, tracked": (Fold, {"track": False}),
    "cayley": (Cayley, {}),
}

#: the elastica needs X_sss: noise is amplified by ~h^-3, so it is tested at lower noise
NOISY_ELASTICA = {
    "peel": (Peel, {}),
    "peel, velocities fitted": (Peel, {"X_t": False}),
    "peel, tracked": (Peel, {"track": False}),
}


@pytest.mark.parametrize(
    ("name", "noise"),
    [(name, noise) for name in NOISY for noise in (1e-4, 1e-3)]
    + [(name, noise) for name in NOISY_ELASTICA for noise in (1e-6, 1e-5)],
)
def test_noisy_errors_fall_inside_the_3_delta_band(name, noise):
    motion, options = {**NOISY, **NOISY_ELASTICA}[name]
    c = compare(motion(), 100, frames=101, noise=noise, seed=20240611, **options)
    assert c.t.size >= 80
    cover_P, cover_E = c.coverage(3.0)
    assert cover_P >= 0.95, (cover_P, cover_E)
    assert cover_E >= 0.95, (cover_P, cover_E)
    # the band is informative, not inflated: typical errors are a sizeable part of δ
    assert np.median(c.error_P / c.radius_P) > 0.1
    # and noise does show: the uncertainty grows with it
    quiet = compare(motion(), 100, frames=101, **options)
    assert np.median(c.radius_P) > np.median(quiet.radius_P)
