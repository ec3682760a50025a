"""The batched local fits and the tracker, against explicit per-window references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.fields import Fold, Helix, Lariat, frame, sample
from jumpcheck.extraction import Settings, parse_frames, promised_order
from jumpcheck.extraction._fit import (
    TimeDerivative,
    abscissae,
    derivative_powers,
    evaluate,
    evaluate_degrees,
    fit,
    gather,
    groups,
    polynomials,
    time_derivative,
    time_derivative_shifted,
    vander,
)
from jumpcheck.extraction._track import guess, track


def _windows(rng, F=7, w=9, c=2):
    u = np.sort(rng.uniform(0.05, 1.0, (F, w)), axis=1) * rng.uniform(0.01, 10.0, (F, 1))
    y = rng.standard_normal((F, w, c))
    return u, y


@pytest.mark.parametrize("degree", [0, 1, 2, 4])
def test_fit_matches_polyfit_window_by_window(degree):
    rng = np.random.default_rng(1)
    u, y = _windows(rng)
    f = fit(u, y, degree)
    at = rng.uniform(-0.5, 0.5, u.shape[0])
    for i in range(u.shape[0]):
        for c in range(y.shape[2]):
            poly = np.poly1d(np.polyfit(u[i], y[i, :, c], degree))
            for k in range(degree + 2):
                want = poly.deriv(k)(0.0) if k <= degree else 0.0
                assert f.derivative(k)[i, c] == pytest.approx(want, rel=1e-8, abs=1e-10)
            assert f.derivative(1, at)[i, c] == pytest.approx(poly.deriv(1)(at[i]), rel=1e-8, abs=1e-10)


def test_stat_error_is_the_least_squares_covariance():
    rng = np.random.default_rng(2)
    u, y = _windows(rng, F=4, w=11, c=1)
    degree = 2
    f = fit(u, y, degree)
    for i in range(u.shape[0]):
        V = np.vander(u[i], degree + 1, increasing=True)
        coef, *_ = np.linalg.lstsq(V, y[i, :, 0], rcond=None)
        resid = y[i, :, 0] - V @ coef
        s2 = resid @ resid / (u.shape[1] - degree - 1)
        cov = s2 * np.linalg.inv(V.T @ V)
        for k in range(degree + 1):
            want = math.factorial(k) * np.sqrt(cov[k, k])
            assert f.stat_error(k)[i, 0] == pytest.approx(want, rel=1e-7)


def test_stat_error_matches_the_scatter_of_noisy_fits():
    """Over many noisy windows the reported error is the observed spread of the estimates."""
    rng = np.random.default_rng(3)
    F, w = 4000, 12
    u = np.tile(np.linspace(0.1, 1.2, w), (F, 1))
    noise = 0.01
    y = (1.0 + 2.0 * u + noise * rng.standard_normal((F, w)))[..., None]
    f = fit(u, y, 1)
    spread = f.derivative(1)[:, 0].std()
    assert np.median(f.stat_error(1)[:, 0]) == pytest.approx(spread, rel=0.05)


def test_interpolating_fit_has_no_scatter():
    u = np.array([[0.5, 1.0, 1.5]])
    y = np.array([[[1.0], [3.0], [2.0]]])
    f = fit(u, y, 2)
    assert f.stat_error(0)[0, 0] == 0.0


def test_time_derivative_of_a_polynomial_history_is_exact():
    t = np.cumsum(np.random.default_rng(4).uniform(0.5, 1.5, 30)) * 0.01
    A = np.stack([t**2, np.sin(3.0 * t)], axis=1)[:, :, None]
    first = time_derivative(t, A, 3, 2, 1)
    second = time_derivative(t, A, 3, 2, 2)
    assert np.isnan(first[:3]).all()
    assert np.isnan(first[-3:]).all()
    np.testing.assert_allclose(first[3:-3, 0, 0], 2 * t[3:-3], rtol=1e-9)
    np.testing.assert_allclose(second[3:-3, 0, 0], 2.0, rtol=1e-7)
    # a smooth history: a quartic over 7 frames is good to ~ (span)^4 |f^(5)| / 5!
    quartic = time_derivative(t, A, 3, 4, 1)
    np.testing.assert_allclose(quartic[3:-3, 1, 0], 3 * np.cos(3 * t[3:-3]), rtol=1e-5)
    assert np.abs(first[3:-3, 1, 0] - 3 * np.cos(3 * t[3:-3])).max() > 1e-4


@pytest.mark.parametrize("shifted", [False, True])
@pytest.mark.parametrize(("degree", "order"), [(4, 1), (5, 1), (4, 2)])
def test_a_time_derivative_read_where_needed_is_the_stored_one(shifted, degree, order, monkeypatch):
    """:class:`TimeDerivative` computes only the frames and nodes it is asked for, in chunks; each
    kind of read gives the stored derivative's numbers bit for bit, whatever the chunk."""
    rng = np.random.default_rng(27)
    m, n, half = 90, 40, 7
    t = np.cumsum(rng.uniform(0.5, 1.5, m)) * 0.01
    A = rng.standard_normal((m, n + 10, 3))[:, 5 : 5 + n]  # a view, as the reachable nodes are
    stored = (time_derivative_shifted if shifted else time_derivative)(t, A, half, degree, order)
    lazy = TimeDerivative(t, A, half, degree, order, shifted=shifted)
    assert lazy.shape == stored.shape
    frames = np.sort(rng.choice(m, 30, replace=False))
    frames[:2] = (0, m - 1)  # the record's ends: shifted windows, or none
    nodes = rng.integers(0, n - 10, (30, 12))
    for rows in (1 << 20, 1, 7):  # the whole read at once, frame by frame, in chunks of 7 frames
        monkeypatch.setattr("jumpcheck.extraction._fit.HISTORY_BUDGET", rows * 15 * 12 * 3)
        np.testing.assert_array_equal(lazy[frames[:, None], nodes], stored[frames[:, None], nodes])
        run = np.arange(2, m - 2)[:, None]  # consecutive frames: read as slabs of the record
        np.testing.assert_array_equal(lazy[run, nodes[:1] + run // 9], stored[run, nodes[:1] + run // 9])
    np.testing.assert_array_equal(lazy[frames, 3:31], stored[frames, 3:31])
    np.testing.assert_array_equal(lazy[:, 0, 0], stored[:, 0, 0])
    np.testing.assert_array_equal(lazy[half, nodes[0]], stored[half, nodes[0]])
    assert np.isnan(lazy[0, :2]).all() != shifted  # unshifted: no window at the record's ends


def test_helix_derivatives_and_frame():
    h = Helix(0.7, 0.3, frame([1.0, 1.0, 0.0], [0.0, 0.0, 1.0]))
    ell = np.linspace(-1.0, 1.0, 5)
    eps = 1e-6
    for k in range(3):
        numeric = (h.d(ell + eps, k) - h.d(ell - eps, k)) / (2 * eps)
        np.testing.assert_allclose(numeric, h.d(ell, k + 1), atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(h.d(ell, 1), axis=1), 1.0)
    np.testing.assert_allclose(np.linalg.norm(h.d(ell, 2), axis=1), 0.7)
    np.testing.assert_allclose(h.d(np.zeros(1), 1)[0], np.array([1.0, 1.0, 0.0]) / np.sqrt(2), atol=1e-15)
    # the tangent keeps a constant angle with the axis
    np.testing.assert_allclose(h.d(ell, 1) @ h.axis, 0.3 / np.hypot(0.7, 0.3))


def test_guess_brackets_the_kink():
    motion = Lariat()
    tree = sample(motion, 80, frames=9)
    s, X, s0 = tree["fields"]["s"], tree["fields"]["X"], tree["track"]["s0"]
    last_minus, first_plus = guess(s, X, kink_order=1)
    assert (s[last_minus] < s0).all()
    assert (s[first_plus] > s0).all()
    assert (first_plus - last_minus == 2).all()


def test_track_locates_the_kink_below_the_node_spacing():
    errors = []
    for n in (100, 200):
        tree = sample(Lariat(), n, frames=9)
        s, X, s0 = tree["fields"]["s"], tree["fields"]["X"], tree["track"]["s0"]
        found = track(s, X, kink_order=1, degree=2, window=10, gap=1)
        h = s[1] - s[0]
        assert found.found.all()
        err = np.abs(found.s0 - s0)
        assert (err <= 3 * found.uncertainty).all()
        assert found.uncertainty.max() < 0.05 * h
        errors.append(err.max())
    # the meeting point of two quadratic fits errs like their values, O(h^3)
    assert errors[1] < errors[0] / 6


def test_track_reports_no_kink_without_room_for_windows():
    tree = sample(Fold(), 100, frames=3)
    found = track(tree["fields"]["s"], tree["fields"]["X"], 1, 2, window=60, gap=1)
    assert not found.found.any()
    assert np.isnan(found.s0).all()


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("44:302", slice(44, 302)),
        ("::2", slice(None, None, 2)),
        ("7", slice(7, 8)),
        ("-1", slice(-1, None)),
        (":", slice(None, None)),
        ("all", slice(None, None)),
    ],
)
def test_parse_frames(text, want):
    assert parse_frames(text) == want


@pytest.mark.parametrize("text", ["", "a:b", "1:2:3:4", "::0", "1.5"])
def test_parse_frames_rejects(text):
    with pytest.raises(JumpcheckError) as info:
        parse_frames(text)
    assert info.value.location == "frames"


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        (Settings(degree=0), "degree"),
        (Settings(window=2), "window"),
        (Settings(gap=-1), "gap"),
        (Settings(time_window=8), "time_window"),
        (Settings(time_degree=0), "time_degree"),
        (Settings(time_degree=4, time_window=5), "time_window"),
    ],
)
def test_settings_are_checked(settings, field):
    with pytest.raises(JumpcheckError) as info:
        settings.resolve("string")
    assert info.value.location == field


def test_promised_order():
    # the adaptive default reaches the order of its highest candidate degree, 4 (and time degree 4)
    assert promised_order("string") == 4
    assert promised_order("string", Settings(degree=3, time_degree=3)) == 3
    assert promised_order("string", Settings(degree=3, time_degree=2), velocities=False) == 2
    assert promised_order("string", Settings(degree=1, window=8, time_degree=1, time_window=9)) == 1


def test_peel_supplies_worked_by_hand_agree_with_the_elastica_kernels():
    from jumpcheck.bodies import get
    from jumpcheck.documents import parse
    from jumpcheck.exact.fields import Peel

    motion = Peel()
    t = np.linspace(-0.4, 0.4, 9)
    body = get("elastica")
    doc = parse(motion.limits(t))
    ev = body.evaluate(body.state(doc))
    supplies = ev.supplies()
    declared = motion.supplies(t)
    for name in ("P", "R", "E"):
        np.testing.assert_allclose(supplies[name].value, declared[name], atol=1e-14)
    # the exact limits are an inextensible motion with a continuous tangent
    for check in ("position", "velocity_compatibility", "inextensibility", "inextensibility_derivatives"):
        assert max(np.abs(j.value).max() for j in ev.checks[check]) < 1e-14
    # the contact absorbs ½ (B - M s0_dot²) κ² per unit length peeled
    G = declared["E"] / np.abs(motion.s0(t)[1])
    p = motion.params
    np.testing.assert_allclose(G, 0.5 * (p["B"] - p["M"] * motion.s0(t)[1] ** 2) * 0.8**2)


@pytest.mark.parametrize("degree", [0, 1, 3, 6])
def test_vander_and_derivative_powers_match_an_explicit_loop(degree):
    rng = np.random.default_rng(11)
    x = rng.uniform(-2.0, 2.0, (5, 4))
    V = vander(x, degree)
    assert V.shape == (5, 4, degree + 1)
    for q in range(degree + 1):
        np.testing.assert_allclose(V[..., q], x**q, rtol=4e-16 * (q + 1), atol=0)
    for k in range(degree + 2):
        D = derivative_powers(x, degree, k)
        for q in range(degree + 1):
            want = math.perm(q, k) * x ** (q - k) if q >= k else np.zeros_like(x)
            np.testing.assert_allclose(D[..., q], want, rtol=4e-16 * (q + 1), atol=0, err_msg=f"k={k} q={q}")


@pytest.mark.parametrize("uniform", [True, False])
def test_polynomials_match_polyfit_with_their_residual_sums(uniform):
    rng = np.random.default_rng(12)
    F, w, c, degree = 6, 11, 2, 3
    r = np.tile(np.linspace(0.1, 1.3, w), (F, 1))
    if not uniform:
        r = np.sort(rng.uniform(0.1, 1.3, (F, w)), axis=1)
    y = rng.standard_normal((F, w, c))
    poly = polynomials(r, y, degree)
    for i in range(F):
        for j in range(c):
            for p in range(degree + 1):
                coef = np.polyfit(r[i], y[i, :, j], p)
                sse = np.sum((np.polyval(coef, r[i]) - y[i, :, j]) ** 2)
                assert poly.sse[i, p, j] == pytest.approx(sse, rel=1e-10)
                value = poly.derivatives(0, np.zeros(F))[i, p, j]
                assert value == pytest.approx(np.polyval(coef, 0.0), rel=1e-9, abs=1e-12)


def test_groups_are_np_unique_columns_with_their_columns():
    rng = np.random.default_rng(31)
    keys = rng.integers(0, 3, (3, 200))
    mask = rng.random(200) < 0.7
    got = groups(keys, mask)
    want = np.unique(keys[:, mask], axis=1).T
    assert len(got) == len(want)
    for (key, cols), ref in zip(got, want, strict=True):
        np.testing.assert_array_equal(key, ref)
        np.testing.assert_array_equal(cols, np.flatnonzero((keys == ref[:, None]).all(axis=0) & mask))
    assert groups(keys, np.zeros(200, dtype=bool)) == []
    assert sum(cols.size for _, cols in groups(keys)) == 200


@pytest.mark.parametrize("layout", ["stored", "one component", "strided"])
def test_gather_is_the_fancy_index_it_replaces(layout):
    rng = np.random.default_rng(32)
    A = rng.standard_normal((40, 30, 1 if layout == "one component" else 3))
    if layout == "strided":
        A = np.swapaxes(rng.standard_normal((30, 40, 3)), 0, 1)  # not C-contiguous
    frames = rng.integers(0, 40, (12, 1))
    nodes = rng.integers(0, 30, (12, 7))
    out = gather(A, frames, nodes)
    np.testing.assert_array_equal(out, A[frames, nodes])
    assert out.shape == (12, 7, A.shape[2])
    three = gather(A, frames[:, :, None], nodes[:, None, :])  # (frames, times, nodes) as for histories
    np.testing.assert_array_equal(three, A[frames[:, :, None], nodes[:, None, :]])


@pytest.mark.parametrize("uniform", [True, False])
def test_evaluation_without_residuals_and_of_several_degrees_is_the_same(uniform):
    rng = np.random.default_rng(33)
    r, y = _windows(rng, F=5, w=12, c=3)
    if uniform:
        r = np.tile(np.linspace(0.2, 1.4, 12), (5, 1))
    full, bare = polynomials(r, y, 4), polynomials(r, y, 4, residuals=False)
    np.testing.assert_array_equal(bare.coef, full.coef)
    np.testing.assert_array_equal(bare.basis, full.basis)
    assert np.isnan(bare.sse).all()
    at = rng.uniform(0.0, 1.5, (5, 4))
    for k in range(4):
        both = evaluate_degrees(full, k, at, (2, 4))
        for degree, (value, variance) in zip((2, 4), both, strict=True):
            ref_value, ref_variance = evaluate(full, k, at, degree)
            np.testing.assert_array_equal(value, ref_value)
            np.testing.assert_array_equal(variance, ref_variance)
        value, variance = full.derivatives_and_variance(k, at[:, 0])
        np.testing.assert_array_equal(value, full.derivatives(k, at[:, 0]))
        np.testing.assert_array_equal(variance, full.variance_factor(k, at[:, 0]))


@pytest.mark.parametrize("uniform", [True, False])
def test_abscissae_made_once_serve_every_fit_and_part_of_the_windows(uniform):
    rng = np.random.default_rng(34)
    r, y = _windows(rng, F=9, w=10, c=2)
    if uniform:
        r = np.linspace(0.3, 1.2, 10) + 1e-3 * np.arange(9)[:, None]  # the same points in x
    local = abscissae(r)
    assert local.uniform == uniform
    for degree in (1, 3):
        a, b = polynomials(local, y, degree), polynomials(r, y, degree)
        np.testing.assert_array_equal(a.coef, b.coef)
        np.testing.assert_array_equal(a.sse, b.sse)
    for rows in (slice(2, 6), np.arange(9) % 3 == 0):
        part, alone = local.part(rows, r[rows]), abscissae(r[rows])
        assert part.uniform == alone.uniform
        np.testing.assert_array_equal(polynomials(part, y[rows], 2).coef, polynomials(alone, y[rows], 2).coef)
