"""The adaptive choice of gap, window and degree, against references and on fields built to need it.

The window fits of every degree at once are checked against per-window
``numpy.polyfit``; the scan of a uniform grid against the general one; the
jitter against series of known variance; the choice on a smooth field with
a disturbance of known length next to the discontinuity (it must step over
it), on exact and on noisy data (it must pick high degrees and short windows,
or low degrees and long windows); the batch-means standard error against an
AR(1) series whose standard error is known in closed form.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

from jumpcheck import extract
from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.fields import Fold, Lariat, sample
from jumpcheck.extraction import Settings, record_mean
from jumpcheck.extraction import _adapt as adapt
from jumpcheck.extraction._fit import evaluate, fit, polynomials
from jumpcheck.extraction._track import CHORD, corner_indicator, guess, second_corners


@pytest.mark.parametrize("uniform", [True, False])
def test_polynomials_of_every_degree_match_polyfit(uniform):
    rng = np.random.default_rng(5)
    F, w, c = 6, 11, 2
    if uniform:
        r = (np.arange(w)[None, :] + rng.uniform(0, 1, (F, 1))) * 0.07
    else:
        r = np.sort(rng.uniform(0.02, 1.0, (F, w)), axis=1)
    y = rng.standard_normal((F, w, c))
    poly = polynomials(r, y, 5)
    at = rng.uniform(0.0, 1.2, (F, 3))
    for p in range(6):
        reference = fit(r, y, p)
        for k in range(3):
            np.testing.assert_allclose(
                poly.derivatives(k)[:, p], reference.derivative(k), rtol=1e-8, atol=1e-9
            )
            stat = np.sqrt(poly.s2()[:, p] * poly.variance_factor(k)[:, p, None])
            np.testing.assert_allclose(stat, reference.stat_error(k), rtol=1e-6)
        for i in range(F):
            for comp in range(c):
                ref = np.poly1d(np.polyfit(r[i], y[i, :, comp], p))
                value, _ = evaluate(poly, 1, at, p)
                np.testing.assert_allclose(value[i, :, comp], ref.deriv(1)(at[i]), rtol=1e-7, atol=1e-8)


@pytest.mark.parametrize("side", ["plus", "minus"])
def test_the_uniform_scan_is_the_general_one(side):
    rng = np.random.default_rng(6)
    n, m = 90, 7
    coords = np.linspace(0.0, 1.0, n)
    values = np.cumsum(rng.standard_normal((m, n, 2)), axis=1) * 0.05 + np.sin(3 * coords)[None, :, None]
    frames = np.arange(m)
    s0 = rng.uniform(0.35, 0.65, m)
    ladder = adapt.Ladder((0, 1, 3, 8, 27), (6, 9, 19, 40), (1, 2, 3))
    stop = np.full(m, np.inf if side == "plus" else -np.inf)
    shape = (5, 4, 4, m, 2)
    results = []
    for scan in (adapt._scan_uniform, adapt._scan_general):
        out = {k: (np.full(shape, np.nan), np.full(shape, np.nan)) for k in (0, 1)}
        fits = np.zeros((5, 4, m), dtype=bool)
        scan(adapt._Job(coords, values, frames, s0, s0, s0, side, [0, 1], ladder, out, fits, stop))
        results.append((out, fits))
    (a, fa), (b, fb) = results
    np.testing.assert_array_equal(fa, fb)
    assert fa.any() and not fa.all()
    for k in (0, 1):
        for x, y in zip(a[k], b[k], strict=True):
            np.testing.assert_array_equal(np.isfinite(x), np.isfinite(y))
            ok = np.isfinite(y)
            np.testing.assert_allclose(x[ok], y[ok], rtol=1e-8, atol=1e-10)


def test_the_uniform_scan_measures_the_residuals_of_an_exact_fit_as_zero():
    """A polynomial of the top degree is fitted exactly: its residual standard error is the
    rounding of the residuals themselves (~1e-16 of the values), not the rounding of the
    difference of two O(1) sums of squares (~1e-8), which set the choice on smooth data."""
    n, m = 120, 3
    coords = np.linspace(0.0, 1.0, n)
    values = np.stack([1.0 + coords - 2 * coords**2 + 0.7 * coords**3, np.cos(0.2) + 0 * coords], axis=-1)
    values = np.broadcast_to(values, (m, n, 2)).copy()
    ladder = adapt.Ladder((0, 3), (9, 19, 40), (1, 2))
    shape = (2, 3, 3, m, 2)
    out = {0: (np.full(shape, np.nan), np.full(shape, np.nan))}
    s0 = np.full(m, 0.3)
    job = adapt._Job(
        coords,
        values,
        np.arange(m),
        s0,
        s0,
        s0,
        "plus",
        [0],
        ladder,
        out,
        np.zeros((2, 3, m), bool),
        np.full(m, np.inf),
    )
    adapt._scan_uniform(job)
    value, stat = out[0]
    # the cubic is exact at the top degree (the ladder's highest candidate, 2, plus one)
    top = stat[:, :, -1]
    assert np.isfinite(top).all()
    assert top.max() < 1e-14, top.max()
    np.testing.assert_allclose(value[:, :, -1, :, 0], 1.0 + 0.3 - 2 * 0.09 + 0.7 * 0.027, rtol=1e-12)


def test_the_choice_does_not_depend_on_rounding():
    """Changing the last bits of exact smooth fields (as another machine's BLAS kernels round
    differently) keeps every adaptive choice and moves P by no more than rounding amplified."""
    tree = sample(Lariat(), 200, frames=31)
    rng = np.random.default_rng(3)
    other = {**tree, "fields": dict(tree["fields"])}
    X = np.asarray(tree["fields"]["X"])
    other["fields"]["X"] = X * (1.0 + 4e-16 * rng.choice([-1.0, 1.0], X.shape))
    results = [extract(parse(t)).tree for t in (tree, other)]
    (a, b) = (r["extraction"]["adaptive"] for r in results)
    for side in ("plus", "minus"):
        for limit, choice in a[side].items():
            for key in ("gap", "window", "degree"):
                np.testing.assert_array_equal(
                    choice[key], b[side][limit][key], err_msg=f"{side}.{limit}.{key}"
                )
    from jumpcheck.exact.study import _supplies

    P_a, P_b = (_supplies(r)[0] for r in results)
    np.testing.assert_allclose(P_a, P_b, rtol=0, atol=1e-9)


def _blocked_series(series):
    """A (F, c) series as the single block of one candidate: (1, 1, 1, c, 1, F) and its mask
    (1, 1, 1, 1, F)."""
    F = series.shape[0]
    x = adapt._blocked(series[None, None, None], 1, F)
    assert x.shape == (1, 1, 1, series.shape[1], 1, F)
    return x, adapt._blocked_mask(np.ones((1, 1, 1, F), dtype=bool), 1, F)


def test_jitter_measures_independent_noise_and_ignores_smooth_trends():
    rng = np.random.default_rng(7)
    F = 400
    t = np.linspace(0.0, 1.0, F)
    trend = np.stack([np.sin(3 * t), t**2], axis=1)
    noise = 0.01 * rng.standard_normal((F, 2))

    def jitter(series):
        x, m = _blocked_series(series)
        d1, d3 = np.diff(x, axis=-1), np.diff(x, n=3, axis=-1)
        return np.sqrt(adapt._jitter2(d1, adapt._first_mask(m), d3, adapt._third_mask(m)))[0, 0, 0, 0]

    np.testing.assert_allclose(jitter(trend + noise), 0.01, rtol=0.15)
    assert (jitter(trend) < 1e-4).all()
    # errors correlated from frame to frame (red noise) are seen more fully by first differences
    red = np.zeros(F)
    z = rng.standard_normal(F)
    for i in range(1, F):
        red[i] = 0.7 * red[i - 1] + np.sqrt(1 - 0.7**2) * z[i]
    third_only = np.sqrt(np.mean(np.diff(red, n=3) ** 2) / 20)
    first = np.sqrt(np.var(np.diff(red), ddof=1) / 2)
    seen = jitter(np.stack([red, red], axis=1))[0]
    # AR(1) at 0.7: var(Δe) / 2 = 0.3 var(e), var(Δ³e) / 20 = 0.21 var(e)
    assert seen == pytest.approx(first, rel=1e-6)
    assert seen > 1.1 * third_only


def _disturbed(n=300, frames=64, length=20, amplitude=0.05, noise=0.0, seed=0):
    """A straight moving segment on the minus side whose velocity, within ``length`` nodes of the
    discontinuity, is disturbed by a decaying ripple; its limit is the undisturbed velocity."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 3.0, n)
    h = s[1] - s[0]
    t = np.arange(frames) * 0.5 * h
    s0 = 2.0 - 0.5 * t / 0.5
    V = np.array([0.3, -0.4, 0.2])
    ell = s[None, :] - s0[:, None]
    ripple = amplitude * np.exp(ell / (length * h / 3)) * np.cos(ell / h * 2.1 + 7 * t[:, None])
    X_t = np.where((ell < 0)[..., None], V + ripple[..., None] * np.array([1.0, 0.5, 0.0]), 0.0)
    X_t = X_t + noise * rng.standard_normal(X_t.shape)
    return s, X_t, s0, V


@pytest.mark.parametrize(("length", "noise"), [(20, 0.0), (20, 1e-3), (0, 0.0)])
def test_the_choice_steps_over_a_disturbance_and_its_delta_covers_the_error(length, noise):
    s, X_t, s0, V = _disturbed(length=max(length, 1), amplitude=0.05 if length else 0.0, noise=noise)
    ladder = Settings().resolve("string").ladder("string")
    frames = np.arange(s0.size)
    scan = adapt.scan(s, X_t, frames, s0, s0, s0, "minus", [0], ladder)[0]
    choice = adapt.choose(scan, ladder, adapt.blocks_of(frames.size), {"X_t": slice(0, 3)})["X_t"]
    gap = np.array(ladder.gaps)[choice.gap]
    error = np.linalg.norm(choice.value - V, axis=1)
    delta = np.linalg.norm(choice.delta, axis=1)
    assert np.mean(error <= 3 * delta) >= 0.95
    if length:
        # the ripple decays over a third of its length: the chosen gap leaves most of it behind
        assert gap.min() >= 0.6 * length
        assert np.median(error) < 0.005 * np.linalg.norm(V)
    else:
        # nothing to step over: the nearest nodes serve, and exact data give the exact limit
        assert gap.max() <= 3
        assert error.max() < 1e-10


def test_exact_smooth_data_choose_high_degrees_and_noisy_data_low_ones():
    exact = extract(parse(sample(Lariat(), 200, frames=31)))
    noisy = extract(parse(sample(Lariat(), 200, frames=61, noise=1e-2, seed=3)))
    for side in ("plus", "minus"):
        clean, rough = exact.info["adaptive"][side]["X_s"], noisy.info["adaptive"][side]["X_s"]
        assert min(clean["degree"]) == 4
        assert max(clean["window"]) <= 13
        assert max(rough["degree"]) <= 2
        assert min(rough["window"]) >= 4 * max(clean["window"])


def test_given_settings_fix_the_choice():
    doc = parse(sample(Fold(), 100, frames=31))
    result = extract(doc, Settings(degree=1, window=20, gap=5))
    for side in ("plus", "minus"):
        for record in result.info["adaptive"][side].values():
            assert set(record["degree"]) == {1}
            assert set(record["window"]) == {20}
            assert set(record["gap"]) == {5}
    assert result.info["settings"]["degree"] == 1
    adaptive = extract(doc, Settings(gap=2))
    assert all(set(r["gap"]) == {2} for r in adaptive.info["adaptive"]["plus"].values())
    assert adaptive.info["settings"]["window"] == "adaptive"
    assert adaptive.info["settings"]["gap"] == 2


def test_the_ladder_keeps_only_what_fits():
    ladder = adapt.Ladder(adapt.GAPS, adapt.WINDOWS, (1, 2, 3, 4))
    trimmed, gaps, windows = ladder.trim(40)
    assert max(trimmed.windows) + min(trimmed.gaps) <= 40
    assert max(trimmed.gaps) + min(trimmed.windows) <= 40
    assert [ladder.gaps[i] for i in gaps] == list(trimmed.gaps)
    assert [ladder.windows[j] for j in windows] == list(trimmed.windows)
    allowed = ladder.allowed()
    # room for the next degree's check, and no gap beyond twice the window
    p4 = ladder.degrees.index(4)
    assert not allowed[:, ladder.windows.index(6), p4].any()
    assert not allowed[ladder.gaps.index(40), ladder.windows.index(13)].any()


def test_record_mean_standard_error_knows_correlated_frames():
    rng = np.random.default_rng(11)
    N, rho, runs = 1200, 0.9, 60
    within = []
    errors = []
    for _ in range(runs):
        z = rng.standard_normal(N)
        e = np.zeros(N)
        e[0] = z[0]
        for i in range(1, N):
            e[i] = rho * e[i - 1] + np.sqrt(1 - rho**2) * z[i]
        mean, se, _ = record_mean(2.0 + e)
        within.append(abs(mean - 2.0) <= 2 * se)
        errors.append(se)
    # the AR(1) mean's standard error, sqrt((1 + rho) / (1 - rho) / N)
    exact = np.sqrt((1 + rho) / (1 - rho) / N)
    assert np.median(errors) == pytest.approx(exact, rel=0.3)
    assert np.mean(within) >= 0.85
    # independent frames of unequal precision: the inverse-variance mean, its error sqrt(1 / Σ δ⁻²)
    delta = np.where(np.arange(400) < 200, 0.1, 1.0)
    values = 1.0 + delta * rng.standard_normal(400)
    mean, se, _ = record_mean(values, delta)
    assert se == pytest.approx(np.sqrt(1 / np.sum(delta**-2.0)), rel=0.3)
    assert abs(mean - 1.0) < 3 * se
    vector_mean, _, _ = record_mean(np.stack([values, 2 * values], axis=1), np.stack([delta, delta], axis=1))
    np.testing.assert_allclose(vector_mean, [mean, 2 * mean])
    with pytest.raises(JumpcheckError):
        record_mean(values, -delta)


def _polyline(frames=3, n=121, corners=((0.5, 0.4),)):
    """Unit-speed planar polylines with corners (position along s, turning angle)."""
    s = np.linspace(0.0, 1.2, n)
    angle = sum(np.where(s > where, turn, 0.0) for where, turn in corners)
    step = np.stack([np.cos(angle), np.sin(angle), 0 * s], axis=1)
    X = np.concatenate([[np.zeros(3)], np.cumsum(0.5 * (step[1:] + step[:-1]) * np.diff(s)[:, None], axis=0)])
    return s, np.repeat(X[None], frames, axis=0)


def test_second_corners_are_found_and_smooth_curves_have_none():
    s, X = _polyline(corners=((0.5, 0.4), (0.8, 0.5)))
    s0 = np.full(3, 0.5)
    plus, minus = second_corners(s, X, s0, kink_order=1)
    np.testing.assert_allclose(plus, 0.8, atol=0.015)
    assert np.isneginf(minus).all()
    # a weaker second corner (a fifth of the turning) is part of the scenery
    s, X = _polyline(corners=((0.5, 0.4), (0.8, 0.08)))
    assert np.isposinf(second_corners(s, X, s0, 1)[0]).all()
    # the chords see the corner where a single node's turning would not choose it
    last_minus, first_plus = guess(s, X, 1)
    assert (s[last_minus] < 0.5).all() and (s[first_plus] > 0.5).all()
    assert corner_indicator(s, X, 1)[:, 0].max() == 0.0


def test_windows_stop_short_of_a_second_corner():
    s, X = _polyline(frames=3, n=241, corners=((0.6, 0.4), (0.9, 0.5)))
    stop = second_corners(s, X, np.full(3, 0.6), 1)[0]
    ladder = adapt.Ladder(adapt.GAPS, adapt.WINDOWS, (1, 2))
    scan = adapt.scan(
        s, X, np.arange(3), np.full(3, 0.6), np.full(3, 0.6), np.full(3, 0.6), "plus", [1], ladder, stop
    )[1]
    for i, g in enumerate(ladder.gaps):
        for j, w in enumerate(ladder.windows):
            far = 0.6 + (g + w) * (s[1] - s[0])
            if far > stop[0]:
                assert not scan.fits[i, j].any()


def test_the_correlation_of_a_vector_error_from_samples_of_its_parts_directions():
    """One part whose direction samples come from a known covariance: its correlation, within
    sampling error; two parts of different directions combine by their sizes; R is a correlation
    matrix (unit diagonal, positive semidefinite) whatever the samples, and the identity where the
    samples or the sizes say nothing."""
    rng = np.random.default_rng(31)
    F, block = 2000, np.zeros(2000, dtype=int)
    L = np.array([[1.0, 0.0, 0.0], [0.9, 0.3, 0.0], [-0.5, 0.2, 0.4]])
    Sigma = L @ L.T
    want = Sigma / np.sqrt(np.outer(np.diag(Sigma), np.diag(Sigma)))
    samples = rng.standard_normal((F, 3)) @ L.T
    size = np.broadcast_to(np.sqrt(np.diag(Sigma)), (F, 3))
    R = adapt.correlation([(size, samples)], block)
    np.testing.assert_allclose(R[0], want, atol=0.05)
    np.testing.assert_allclose(np.einsum("fii->fi", R), 1.0)
    # a second part, across the first's main direction and four times as large in y
    across = np.zeros((F, 3))
    across[:, 1] = rng.standard_normal(F)
    second = np.zeros((F, 3))
    second[:, 1] = 4.0 * size[:, 1]
    R2 = adapt.correlation([(size, samples), (second, across)], block)
    C = want * np.outer(size[0], size[0]) + np.diag([0.0, 16.0 * size[0, 1] ** 2, 0.0])
    expected = C / np.sqrt(np.outer(np.diag(C), np.diag(C)))
    np.testing.assert_allclose(R2[0], expected, atol=0.05)
    assert np.linalg.eigvalsh(R2).min() >= -1e-12
    # no samples (NaN) or no size: uncorrelated
    none = adapt.correlation([(size, np.full((F, 3), np.nan))], block)
    np.testing.assert_array_equal(none, np.broadcast_to(np.eye(3), (F, 3, 3)))
    zero = adapt.correlation([(np.zeros((F, 3)), samples)], block)
    np.testing.assert_array_equal(zero, np.broadcast_to(np.eye(3), (F, 3, 3)))


@pytest.mark.parametrize("uniform", [True, False])
def test_a_scan_of_some_components_is_the_full_scan_of_those(uniform):
    """Per order, the components wanted: the same numbers as the scan of every component (byte for
    byte), and ``known`` is whether every component of a window is finite."""
    rng = np.random.default_rng(11)
    n, m, c = 80, 9, 4
    coords = np.linspace(0.0, 1.0, n) if uniform else np.sort(rng.uniform(0.0, 1.0, n))
    values = np.cumsum(rng.standard_normal((m, n, c)), axis=1) * 0.05
    values[3, 60, 3] = np.nan  # one component of one node: the windows over it are not known
    frames = np.arange(m)
    s0 = rng.uniform(0.4, 0.6, m)
    ladder = adapt.Ladder((0, 1, 3, 8), (6, 9, 19), (1, 2))
    full = adapt.scan(coords, values, frames, s0, s0, s0, "plus", [0, 1, 2], ladder)
    wanted = {0: np.arange(c), 1: np.array([0, 1, 2]), 2: np.array([2])}
    part = adapt.scan(coords, values, frames, s0, s0, s0, "plus", [0, 1, 2], ladder, components=wanted)
    for k, comps in wanted.items():
        np.testing.assert_array_equal(part[k].value, full[k].value[..., comps])
        np.testing.assert_array_equal(part[k].stat, full[k].stat[..., comps])
        np.testing.assert_array_equal(part[k].fits, full[k].fits)
        finite = np.isfinite(full[k].value).all(axis=(2, 4))
        fits = full[k].fits
        np.testing.assert_array_equal(part[k].known[fits], finite[fits])
    assert not part[0].known[full[0].fits].all()


def test_thin_products_in_blocks_are_the_whole_product():
    """The row blocks of :func:`_fit.thin_product` give ``a @ b`` to the last bit."""
    fit_module = importlib.import_module(f"{adapt.__package__}._fit")
    SERIAL_PRODUCT, thin_product = fit_module.SERIAL_PRODUCT, fit_module.thin_product

    rng = np.random.default_rng(2)
    for k, n in ((120, 6), (6, 120), (6, 5)):
        a = rng.standard_normal((3 * SERIAL_PRODUCT // (k * n) + 17, k))
        b = rng.standard_normal((k, n))
        np.testing.assert_array_equal(thin_product(a, b), a @ b)
        np.testing.assert_array_equal(thin_product(a, np.asfortranarray(b)), a @ b)


def test_the_record_of_each_block_against_a_loop_over_blocks():
    """Each block's main choice (the setting most of its frames use, the first in the ladder's
    order of several) and the medians of its error parts, as np.unique and np.median per block."""
    _record = importlib.import_module(f"{adapt.__package__}._extract")._record

    rng = np.random.default_rng(4)
    ladder = adapt.Ladder((0, 1, 3), (6, 9, 19, 40), (1, 2, 3))
    block = np.repeat(np.arange(7), rng.integers(1, 9, 7))
    block = block[block != 2]  # a block whose frames were all left out
    F = block.size
    lim = {
        "frames": np.sort(rng.choice(10 * F, F, replace=False)),
        "block": block,
        "gap": rng.integers(0, 2, F),
        "window": rng.integers(0, 2, F),
        "degree": rng.integers(0, 3, F),
        "settled": rng.uniform(size=7) > 0.5,
        "confirmed": rng.uniform(size=7) > 0.5,
        "dominant": np.array(["noise", "truncation", "plateau"] * 3, dtype=object)[:7],
    }
    for part in ("noise", "truncation", "plateau", "time"):
        lim[part] = rng.standard_normal((F, 3))
    lim["time"][0, 1] = np.nan
    rows = _record(lim, ladder)
    for i, b in enumerate(np.unique(block)):
        here = block == b
        keys = np.stack([lim["gap"][here], lim["window"][here], lim["degree"][here]])
        uniq, counts = np.unique(keys, axis=1, return_counts=True)
        g, w, p = uniq[:, np.argmax(counts)]
        assert rows["frames"][i] == [int(lim["frames"][here][0]), int(lim["frames"][here][-1])]
        assert (rows["gap"][i], rows["window"][i], rows["degree"][i]) == (
            ladder.gaps[g],
            ladder.windows[w],
            ladder.degrees[p],
        )
        for part in ("noise", "truncation", "plateau", "time"):
            expected = float(np.median(np.linalg.norm(lim[part][here], axis=1)))
            assert rows[part][i] == expected or (np.isnan(expected) and np.isnan(rows[part][i]))
        assert rows["settled"][i] == bool(lim["settled"][b])
        assert rows["dominant"][i] == lim["dominant"][b]
    assert np.isnan(rows["time"][0])


def test_time_derivatives_only_where_windows_reach_change_nothing(monkeypatch):
    """The time-derived fields are computed at the nodes a window of the ladder can reach only
    (:func:`_extract._reach`); every extracted number is the same as from the whole body's."""
    _extract = importlib.import_module(f"{adapt.__package__}._extract")

    tree = sample(Lariat(), 400, frames=60, nodes_per_frame=0.3, noise=1e-4, seed=3)
    doc = parse(tree)
    settings = Settings(degree=2, window=12, gap=3)
    part = extract(doc, settings)
    reach = _extract._reach(
        doc.fields.s, doc.track.s0, settings.resolve("string"), settings.ladder("string"), np.arange(60)
    )
    assert 0 < reach.start and reach.stop < 400  # the test means something: nodes were left out
    monkeypatch.setattr(_extract, "_reach", lambda *args: slice(None))
    whole = extract(doc, settings)
    for side in ("plus", "minus"):
        for name in ("X", "X_s", "X_t", "X_tt", "X_ts"):
            np.testing.assert_array_equal(part.tree[side][name], whole.tree[side][name])
            np.testing.assert_array_equal(
                part.tree[side]["uncertainty"][name], whole.tree[side]["uncertainty"][name]
            )


def test_the_bias_of_two_series_is_symmetric_to_the_bit():
    """_gap_plateau takes a gap's change from the gap before from the pairs it compared the other
    way round: that is exact only because _bias2(a, b) and _bias2(b, a) agree bit for bit."""
    rng = np.random.default_rng(12)
    shape = (5, 2, 3, 3, 4, 32)  # (G, W, D, c, blocks, frames)
    a, b = rng.normal(size=shape), rng.normal(size=shape) * 1e-3 + 1.0
    va, vb = rng.random(shape) * 1e-6, rng.random(shape) * 1e-6
    mask = (rng.random((5, 2, 3, 4, 32)) < 0.9).astype(float)
    forward, backward = adapt._bias2(a, b, va, vb, mask), adapt._bias2(b, a, vb, va, mask)
    assert np.isfinite(forward).all() and (forward > 0).all()
    np.testing.assert_array_equal(forward, backward)


@pytest.mark.parametrize(
    ("name", "pruned", "fallback"),
    [
        ("fields-string-lariat-n200.npz", True, False),  # every block's pick stands
        ("fields-string-fold-noisy.npz", True, True),  # frames where a block's best does not fit
        ("fields-elastica-peel.npz", True, True),
    ],
)
def test_leaving_out_candidates_that_cannot_win_changes_nothing(name, pruned, fallback, monkeypatch):
    """The choice measures what sets a candidate apart from its gap's reference only for the
    candidates whose criterion without it does not already exceed, in every block, the best
    reference's; where a frame whose block's best does not fit could have picked one left out,
    it measures them all. The extraction is the one that measures every candidate, bit for bit,
    and both ways are taken on these samples."""
    from jumpcheck.documents import load
    from tests.helpers import SAMPLES, assert_same_tree

    doc = load(str(SAMPLES / name))
    verdicts: list[bool] = []
    unchanged = adapt._unchanged
    monkeypatch.setattr(adapt, "_unchanged", lambda *a: verdicts.append(unchanged(*a)) or verdicts[-1])
    lean = extract(doc).tree
    assert (True in verdicts) == pruned and (False in verdicts) == fallback
    monkeypatch.setattr(adapt, "_unchanged", lambda *a: False)  # every candidate measured
    full = extract(doc).tree
    assert_same_tree(lean, full)


def test_corner_indicator_is_the_turning_between_chords_node_by_node():
    rng = np.random.default_rng(41)
    m, n, k = 3, 40, CHORD
    s = np.cumsum(rng.uniform(0.5, 1.5, n))
    X = np.cumsum(rng.standard_normal((m, n, 3)), axis=1)
    X[1, 20] = X[1, 20 - k]  # a chord of no length turns by nothing it can tell: a right angle
    out = corner_indicator(s, X, 1)
    for f in range(m):
        for i in range(n):
            if i < k or i >= n - k:
                assert out[f, i] == 0.0
                continue
            before, after = X[f, i] - X[f, i - k], X[f, i + k] - X[f, i]
            nb, na = math.sqrt(before @ before), math.sqrt(after @ after)
            cos = 0.0 if nb == 0 or na == 0 else float(before @ after) / (nb * na)
            assert out[f, i] == pytest.approx(math.acos(max(-1.0, min(1.0, cos))), abs=1e-12)
