"""Fronts with inner structure: a discrete chain's pick-up front is a train of tension pulses.

Cayley's chain on stiff links (EA/(mu v²) = 10³, 10⁴) sends a tension pulse down the chain at each
link it picks up; they lie about sqrt(EA/(mu v²)) = 32 and 100 links apart and the tension next to
the front reaches mu v² in few frames. Fits there read between pulses: before the layer
diagnosis, the record-mean E was 0.378 (10³) and 0.133 (10⁴) for a truth of 0.4995 and 0.49995,
with nothing said. Now the layer is measured (the raw tension's frame-to-frame jitter at fixed
distances from the front) and the windows moved beyond it where they fit (10³: E within 0.5 %),
or the layer is reported, the link being picked up left out and the tension's δ widened over the
pulses (10⁴: E = 0.385 +- 0.092).
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck import extract
from jumpcheck.exact.chains import Chain, cayley, kink
from jumpcheck.extraction._layer import INTERMITTENT, profile


def test_the_profile_against_an_explicit_loop():
    rng = np.random.default_rng(50)
    F, k, h = 40, 120, 0.01
    coords = h * (np.arange(k) + 0.5)
    s0 = 0.2 + 0.002 * np.arange(F)
    sigma = 1.0 + 0.02 * rng.standard_normal((F, k))
    # pulses within 7 nodes of the front on the plus side, every other frame
    for f in range(F):
        near = (coords > s0[f]) & (coords < s0[f] + 7 * h)
        sigma[f, near] = 3.0 * (f % 2)
    p = profile(coords, sigma, s0, "plus", h, 0.0)
    for j in (0, 3, 6, 7, 30):
        values = []
        for f in range(F):
            i = int(np.searchsorted(coords, s0[f] + (j + 0.5) * h))
            values.append(sigma[f, i] if i < k else np.nan)
        v = np.array(values)
        steps = np.diff(v)
        steps = steps[np.isfinite(steps)]
        assert p.mean[j] == pytest.approx(np.nanmean(v), rel=1e-12)
        assert p.jitter[j] == pytest.approx(np.sqrt(np.mean(steps**2) / 2), rel=1e-12)
    assert p.thickness == 7.0
    assert p.detected
    assert p.relative()[6] > INTERMITTENT > p.relative()[7]
    # no pulses: no layer
    quiet = profile(coords, 1.0 + 0.02 * rng.standard_normal((F, k)), s0, "plus", h, 0.0)
    assert quiet.thickness == 0.0 and not quiet.detected


def test_the_profile_in_chunks_of_frames_is_the_same_bit_for_bit(monkeypatch):
    """The profile reads the record in chunks of frames (memory bounded); its sums are added in
    the order of one sum over all frames, so that no number changes with the chunk."""
    rng = np.random.default_rng(51)
    F, k, h = 70, 300, 0.01
    coords = h * (np.arange(k) + 0.5)
    s0 = 0.3 + 0.004 * np.arange(F)
    sigma = 1.0 + 0.3 * rng.standard_normal((F + 5, k))
    frames = np.arange(3, F + 3)
    whole = profile(coords, sigma[frames], s0, "minus", h, 0.0)
    for chunk in (1, 8, 69):
        monkeypatch.setattr("jumpcheck.extraction._layer.CHUNK", chunk)
        part = profile(coords, sigma, s0, "minus", h, 0.0, frames)
        for name in ("count", "mean", "jitter"):
            np.testing.assert_array_equal(getattr(part, name), getattr(whole, name))
        assert (part.scale, part.reach, part.contrast) == (whole.scale, whole.reach, whole.contrast)
        assert part.thickness == whole.thickness or (np.isnan(part.thickness) and np.isnan(whole.thickness))


def _E(result):
    E = jumpcheck.check(result.tree, per_sample=True).cases[0].supplies["E"]
    return np.asarray(E.values), np.asarray(E.uncertainty_values), float(E.stderr)


def test_stiff_links_the_windows_move_beyond_the_layer():
    run = cayley(Chain(n_links=300, length=3.0, mu=1.0, stiffness=1e3, damping=1.0))
    result = extract(run.tree)
    layer = result.info["diagnostics"]["layer"]
    assert layer["detected"] and layer["resolved"]
    # the pulses lie 32 links apart; the dashpots smooth them over a few spacings
    assert 32 <= layer["thickness_nodes"] <= 90
    assert "plus.sigma" in layer["quantities"]
    assert min(result.info["adaptive"]["plus"]["sigma"]["gap"]) >= layer["thickness_nodes"]
    skipped = result.info["frames"]["skipped_because"]["no window beyond the layer fits"]
    assert result.frames.size >= 0.5 * 240 and skipped == 240 - result.frames.size
    E, dE, stderr = _E(result)
    truth = run.answer["E"][result.frames]
    assert np.mean(E) == pytest.approx(np.mean(truth), rel=0.01)
    assert abs(np.mean(E) - np.mean(truth)) <= 3 * np.hypot(stderr, np.mean(dE))
    assert any("intermittent" in m for m in result.info["diagnostics"]["messages"])


def test_stiffer_links_the_layer_is_reported_and_the_tension_widened():
    run = cayley(Chain(n_links=300, length=3.0, mu=1.0, stiffness=1e4, damping=1.0), picked=0.3, frames=120)
    result = extract(run.tree)
    layer = result.info["diagnostics"]["layer"]
    assert layer["detected"] and not layer["resolved"]
    assert layer["thickness_nodes"] >= 100  # a lower bound: as far as the frames reach
    assert "plus.sigma" in layer["quantities"]
    assert "more than" in layer["reason"] and "inconclusive" not in layer["reason"]
    assert not result.info["diagnostics"]["settled"]
    E, dE, stderr = _E(result)
    truth = run.answer["E"][result.frames]
    # gaps of 3 nodes or more leave out the link being picked up: the record mean is right within
    # its standard error (0.385 +- 0.092), each frame within 3δ of the pulses it reads
    assert min(result.info["adaptive"]["plus"]["sigma"]["gap"]) >= 3
    assert abs(np.mean(E) - np.mean(truth)) <= 3 * stderr
    assert np.all(np.abs(E - truth) <= 3 * dE)
    report = jumpcheck.check(result.tree, expect={"P": [0, 0, 0], "E": float(np.mean(truth))})
    energy = report.cases[0].check("energy")
    assert energy.status.value == "inconclusive"
    # the bulk balance fails inside the layer: that is the layer, not a verdict
    bulk = report.cases[0].check("bulk_momentum")
    assert bulk.status.value == "inconclusive" and "inner layer" in bulk.reason
    # the verdict says why, with the layer's thickness in nodes (docs/reference/spec.md §9: unresolved fronts)
    assert f"inner layer, about {layer['thickness_nodes']:g} nodes thick" in energy.reason


def test_a_kink_has_no_layer():
    run = kink(Chain(n_links=120, length=1.2, mu=0.08), frames=150, track="exact", seed=23)
    result = extract(run.tree)
    assert "layer" not in result.info["diagnostics"]


def test_noise_alike_at_every_distance_is_no_layer():
    rng = np.random.default_rng(51)
    F, k, h = 60, 200, 0.01
    coords = h * (np.arange(k) + 0.5)
    s0 = 0.2 + 0.002 * np.arange(F)
    noisy = profile(coords, 1.0 + 0.5 * rng.standard_normal((F, k)), s0, "plus", h, 0.0)
    assert not np.isfinite(noisy.thickness)  # loud as far as the frames reach ...
    assert noisy.contrast < 2.0 and not noisy.detected  # ... but no louder next to the front
