"""Continuity across blocks: the adaptive choice changes from block to block of frames, the
extracted limits do not step there (the choices are blended with a partition of unity).

The statistic: the largest frame-to-frame change of a series at a block boundary against the
largest inside the blocks. On the simulated kink below (bending joints with dashpots, whose
choices differ most between blocks) it was 1.55 for E and 4.97 for the moving side's X_t with
the choice switched at the boundaries (the RMS at boundaries 6.5 and 26 times the RMS inside);
blended, 0.13 and 0.26 (RMS 0.68 and 1.08).
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck import extract
from jumpcheck.exact.chains import Chain, kink
from jumpcheck.extraction import _extract
from jumpcheck.extraction._adapt import blocks_of


@pytest.fixture(scope="module")
def run():
    chain = Chain(n_links=120, length=1.2, mu=0.08, bending=0.5, bending_damping=1.0)
    return kink(chain, frames=200, seed=22, track="exact")


def _ratio(x: np.ndarray) -> float:
    """The largest change at a block boundary over the largest inside the blocks."""
    d = np.abs(np.diff(x, axis=0))
    if d.ndim > 1:
        d = np.linalg.norm(d, axis=1)
    b = blocks_of(x.shape[0], _extract.DEFAULTS["string"].block)
    edge = b[1:] != b[:-1]
    return float(d[edge].max() / d[~edge].max())


def _series(tree):
    E = jumpcheck.check(tree, per_sample=True).cases[0].supplies["E"].values
    return np.asarray(E), tree["plus"]["X_t"]


def test_the_weights_are_a_partition_of_unity():
    block_id = blocks_of(100, 32)  # three blocks of 34, 34 and 32 frames
    neighbour, weight = _extract.blend_weights(block_id)
    centres = [np.mean(np.flatnonzero(block_id == b)) for b in range(3)]
    for f in range(100):
        b = block_id[f]
        # the hat functions of the centres, computed one frame at a time
        hats = np.zeros(3)
        for k, c in enumerate(centres):
            if f <= centres[0]:
                hats[0] = 1.0
            elif f >= centres[-1]:
                hats[-1] = 1.0
            elif k > 0 and centres[k - 1] <= f <= c:
                hats[k] = (f - centres[k - 1]) / (c - centres[k - 1])
                hats[k - 1] = 1 - hats[k]
        assert hats.sum() == pytest.approx(1.0)
        assert 1 - weight[f] == pytest.approx(hats[b])
        if weight[f] > 0:
            assert weight[f] == pytest.approx(hats[neighbour[f]])
    # continuous across each edge: the neighbour's weight there is about one half on both sides
    edges = np.flatnonzero(np.diff(block_id)) + 1
    assert np.all(np.abs(weight[edges] - 0.5) < 0.05) and np.all(np.abs(weight[edges - 1] - 0.5) < 0.05)


def test_the_limits_do_not_step_at_block_boundaries(run, monkeypatch):
    E, X_t = _series(extract(run.tree).tree)
    assert _ratio(E) <= 1.0
    assert _ratio(X_t) <= 1.0
    # the choice switched at the boundaries (the blend left out): they step
    monkeypatch.setattr(_extract, "_blend", lambda *args: None)
    E_switched, X_t_switched = _series(extract(run.tree).tree)
    assert _ratio(E_switched) > 1.2
    assert _ratio(X_t_switched) > 3.0
    # and the blend moves nothing far from the boundaries by more than the limits' own errors
    assert np.median(np.abs(E - E_switched)) < 1e-3 * 1.2
