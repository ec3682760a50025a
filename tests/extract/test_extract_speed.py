"""The track's speed from fits over as many frames as the track supports.

A constant speed is fitted by one line through the whole record, however the
track wobbles below its resolution; an accelerating track by short windows of
higher degree, converging fast; every δ covers the error.
"""

from __future__ import annotations

import numpy as np
import pytest

from jumpcheck.exact.fields import Fold, sample
from jumpcheck.extraction._speed import RESOLUTION, WINDOW_BUDGET, _longest, _rows, rate


def _rate(t, s0, frames=None):
    frames = np.arange(t.size) if frames is None else frames
    return rate(t, s0, np.zeros_like(t), np.isfinite(s0), frames, given=True)


def test_a_constant_speed_is_one_line_through_the_whole_record():
    rng = np.random.default_rng(31)
    t = np.linspace(0.0, 0.3, 300)
    c = 3.9
    # a track that jitters from frame to frame and wobbles slowly, both below a tenth of a link
    wobble = 2e-4 * np.sin(2 * np.pi * t / 0.1) * np.exp(-t / 0.2)
    s0 = 0.1 + c * t + wobble + 5e-5 * rng.standard_normal(t.size)
    speed = _rate(t, s0)
    assert speed.half.min() >= t.size // 2
    assert np.ptp(speed.s0_dot) == 0.0
    error = np.abs(speed.s0_dot - c)
    assert error.max() < 2e-4 * c
    assert (error <= 3 * speed.delta).all()
    runs = speed.describe(np.arange(t.size))["runs"]
    assert runs["window"] == [t.size]
    assert runs["degree"] == [1]


def test_a_local_fit_scatters_where_the_whole_record_does_not():
    rng = np.random.default_rng(32)
    t = np.linspace(0.0, 0.3, 300)
    s0 = 3.9 * t + 2e-4 * rng.standard_normal(t.size)
    whole = _rate(t, s0).s0_dot
    local = np.array([np.polyfit(t[i - 6 : i + 7], s0[i - 6 : i + 7], 2)[1] for i in range(6, 294)])
    assert np.std(local) > 50 * np.std(whole - 3.9 * 0 - whole.mean() + 1e-12)
    assert abs(whole.mean() - 3.9) < 0.1 * np.std(local)


def test_an_accelerating_track_converges_fast():
    errors = []
    for n in (100, 200, 400):
        tree = sample(Fold(), n, frames=41)
        t, s0 = tree["fields"]["t"], tree["track"]["s0"]
        speed = _rate(t, s0)
        exact = Fold().s0(t)[1]
        error = np.abs(speed.s0_dot - exact)
        assert (error <= 3 * speed.delta + 1e-12).all()
        errors.append(error.max())
    # at least third order in the frame interval (which follows the node spacing)
    order = np.polyfit(np.log([1.0, 0.5, 0.25]), np.log(errors), 1)[0]
    assert order >= 3.0
    assert errors[-1] < 1e-6 * 1.2


def test_a_noisy_accelerating_track_is_covered():
    rng = np.random.default_rng(33)
    tree = sample(Fold(), 100, frames=101)
    t, s0 = tree["fields"]["t"], tree["track"]["s0"]
    noisy = s0 + 2e-5 * rng.standard_normal(t.size)
    speed = _rate(t, noisy)
    error = np.abs(speed.s0_dot - Fold().s0(t)[1])
    assert np.mean(error <= 3 * speed.delta) >= 0.95
    assert np.median(speed.delta) < 5 * np.median(error)


def test_only_the_selected_frames_enter_the_fit():
    t = np.linspace(0.0, 1.0, 50)
    s0 = np.where(t < 0.5, 2.0 * t, 1.0 + 5.0 * (t - 0.5))
    speed = _rate(t, s0, np.arange(25))
    assert np.isnan(speed.s0_dot[25:]).all()
    np.testing.assert_allclose(speed.s0_dot[:25], 2.0, rtol=1e-9)


def test_too_few_frames_give_no_speed():
    speed = _rate(np.array([0.0]), np.array([1.0]))
    assert np.isnan(speed.s0_dot).all()
    with pytest.raises(AssertionError):
        np.testing.assert_array_equal(speed.s0_dot, 0.0)


def test_each_frame_keeps_the_fit_of_its_window_evaluated_at_the_frame():
    """The slope, value and curvature in each frame are those of np.polyfit over the frame's
    window of the half-width kept there (distinct windows thinned as _windows does)."""
    rng = np.random.default_rng(35)
    K = 400
    tau = np.sort(rng.uniform(0.0, 2.0, K))
    z = 0.3 + 1.1 * tau + 0.4 * np.sin(3.0 * tau) + 1e-3 * rng.standard_normal(K)
    nu2 = (1e-3) ** 2 * RESOLUTION**2
    rows = _rows(tau, z, nu2, [1, 3])
    for q in (1, 3):
        out = _longest(tau, q, rows[q])
        assert (out["degree"] == q).all()
        for j in range(0, K, 7):
            H = int(out["half"][j])
            w = min(2 * H + 1, K)
            thin = max(1, (K - w + 1) // min(256, max(16, WINDOW_BUDGET // w)))
            start = min((int(np.clip(j - H, 0, K - w)) // thin) * thin, K - w)
            tt, zz = tau[start : start + w] - tau[start], z[start : start + w]
            poly = np.polynomial.Polynomial.fit(tt, zz, q)
            at = tau[j] - tau[start]
            assert out["value"][j] == pytest.approx(poly(at), rel=1e-9)
            assert out["slope"][j] == pytest.approx(poly.deriv(1)(at), rel=1e-7, abs=1e-9)
            assert out["curvature"][j] == pytest.approx(poly.deriv(2)(at), rel=1e-6, abs=1e-7)
