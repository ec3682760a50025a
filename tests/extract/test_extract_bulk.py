"""Bulk momentum residuals over the one-sided windows (bulkmomentum, bulkmomentumelastica).

Routh's lariat solves the string's bulk equations exactly (material flowing
along a fixed curve at the speed whose momentum flux is the tension): its
residual is what the fits leave, within its uncertainty, and falls with the
grid. The manufactured peel's fields do not solve the elastica's equations
away from the contact (only its limits are exact): the residual is of the
order of the terms, far outside the band. A reference evaluation of
``mu X_tt - sigma X_ss`` from the motion's closed form checks the string's.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from jumpcheck import extract
from jumpcheck.documents import parse
from jumpcheck.exact.fields import Cayley, Lariat, Peel, sample
from jumpcheck.extraction import _extract
from jumpcheck.readers import read_tree
from jumpcheck.writers import write_tree
from tests.helpers import assert_same_tree


def _bulk(tree, side):
    b = extract(parse(tree)).info["bulk_momentum"][side]
    return {k: np.asarray(v) for k, v in b.items()}


@pytest.mark.parametrize("velocities", [True, False])
def test_the_lariat_solves_its_bulk_equations(velocities):
    residuals = []
    for n in (100, 200):
        tree = sample(Lariat(), n, frames=31, X_t=velocities)
        for side in ("plus", "minus"):
            b = _bulk(tree, side)
            assert b["residual"].shape == b["scale"].shape == b["uncertainty"].shape
            ok = np.isfinite(b["residual"])
            assert ok.mean() >= 0.9
            assert (b["residual"][ok] <= 3 * b["uncertainty"][ok]).all()
            assert (b["residual"][ok] / b["scale"][ok]).max() < 1e-3
            assert not b["straddles"].any()
            residuals.append(np.nanmax(b["residual"] / b["scale"]))
    assert max(residuals[2:]) < max(residuals[:2])


def test_the_reference_balance_of_the_lariat_vanishes():
    """mu X_tt = sigma X_ss on each side, from the closed form (an independent check of the
    equation the residual evaluates)."""
    motion = Lariat()
    ell = np.linspace(-0.5, 0.5, 11)
    t = np.zeros_like(ell)
    for label in ("plus", "minus"):
        curve = motion.curves[label]
        _, s0_dot, _ = motion.s0(t)
        X_tt = s0_dot[:, None] ** 2 * curve.d(ell, 2)
        sigma = motion.side(label, ell, t)["sigma"]
        np.testing.assert_allclose(0.08 * X_tt - sigma[:, None] * curve.d(ell, 2), 0.0, atol=1e-15)


def test_fields_that_do_not_solve_the_bulk_equations_are_seen():
    b = _bulk(sample(Peel(), 100, frames=31), "plus")
    ok = np.isfinite(b["residual"])
    assert (b["residual"][ok] > 3 * b["uncertainty"][ok]).all()
    assert np.median(b["residual"][ok] / b["scale"][ok]) > 0.1


def test_a_reservoir_side_has_no_bulk_residual_and_the_record_is_plain(tmp_path):
    tree = sample(Cayley(), 60, frames=25)
    result = extract(parse(tree))
    bulk = result.info["bulk_momentum"]
    assert set(bulk) == {"plus"}
    assert len(bulk["plus"]["residual"]) == result.frames.size
    json.dumps(result.info)
    # the extraction record travels in NPZ files too (columns, no objects)
    write_tree(result.tree, tmp_path / "jumps.npz")
    back = read_tree(tmp_path / "jumps.npz")["extraction"]
    np.testing.assert_allclose(np.asarray(back["bulk_momentum"]["plus"]["scale"]), bulk["plus"]["scale"])
    assert (
        list(np.asarray(back["adaptive"]["plus"]["X_s"]["window"]))
        == result.info["adaptive"]["plus"]["X_s"]["window"]
    )


@pytest.mark.parametrize("settings", [None, {"degree": 2, "window": 12, "gap": 3}])
def test_refits_and_time_weights_shared_between_limits_and_sides_change_nothing(settings, monkeypatch):
    """The refits that limits of one source share when they chose alike, and the time fits' weights
    that both sides' bulk balances share, are the numbers each would make alone."""
    doc = parse(sample(Lariat(), 120, frames=41, noise=1e-4, seed=4))
    shared = []
    real = _extract._shared_refits

    def counted(out, plan):
        caches = real(out, plan)
        shared.append(len(caches))
        return caches

    monkeypatch.setattr(_extract, "_shared_refits", counted)
    together = extract(doc, settings).tree
    if settings is not None:  # every limit of a source chose alike: they share their refits
        assert min(shared) >= 2
    monkeypatch.setattr(_extract, "_shared_refits", lambda out, plan: {})
    monkeypatch.setattr(_extract, "time_weights", lambda *args: None)  # each side makes its own
    alone = extract(doc, settings).tree
    assert_same_tree(together, alone)
