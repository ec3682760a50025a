"""The PyElastica recorder on real Cosserat-rod runs: a rod pulled from rest, a clamped rod bent by
an end couple, a pre-stressed rod.

Pulled: a straight rod along +x, its first node and director held (OneEndFixedBC), its
last node pulled along +x by EndpointForces ramped to F, with uniform
analytical damping. The tension front runs to the fixed end, reflects and is
damped out: at the end every element carries F. Throughout the run the
recorded tension is the axial part of the force PyElastica itself computes for
the recorded state (``compute_internal_forces_and_torques`` at that instant, its
``internal_forces`` summed from the fixed end), the kinetic energy is the rod's
own ``compute_translational_energy()``, and s, s_sigma and mu are the rod's rest
lengths and ρA.

Bent: the first third of a rod clamped straight (the bonded side, at rest), the
rest bent by an end couple C into an arc of curvature κ = C/B: the rolling
elastica of docs/reference/spec.md §3 with the contact at rest (s0_dot = 0), R = Bκ n, E = 0, and
P = 0 (no end force: F = 0 on both sides, the free side's multiplier is −Bκ²).
"""

from __future__ import annotations

import numpy as np
import pytest

from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError

ea = pytest.importorskip("elastica", reason="pyelastica is in the test extras")

from jumpcheck.adapters.elastica import FieldCallback, RodRecord  # noqa: E402

pytestmark = pytest.mark.simulators

N, LENGTH, RADIUS, DENSITY, YOUNG = 40, 0.5, 0.005, 1000.0, 1e6
FORCE = 0.5
DT, T_END, SKIP = 2e-5, 0.25, 50


class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping, ea.CallBacks):
    """A PyElastica simulator with the modules this run uses."""


class Probe(ea.CallBackBaseClass):
    """What PyElastica reports at the same steps: the nodes' internal forces, the rod's energy."""

    def __init__(self, step_skip: int, out: dict) -> None:
        super().__init__()
        self.step_skip, self.out = step_skip, out

    def make_callback(self, system, time, current_step: int) -> None:
        if current_step % self.step_skip == 0:
            # PyElastica's own forces at this instant (the integrator recomputes them before use)
            system.compute_internal_forces_and_torques(time)
            self.out.setdefault("internal_forces", []).append(system.internal_forces.copy())
            self.out.setdefault("tangents", []).append(system.tangents.copy())
            self.out.setdefault("kinetic", []).append(system.compute_translational_energy())


@pytest.fixture(scope="module")
def pulled():
    simulator = Simulator()
    rod = ea.CosseratRod.straight_rod(
        N,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        LENGTH,
        RADIUS,
        DENSITY,
        youngs_modulus=YOUNG,
        shear_modulus=YOUNG / 3,
    )
    simulator.append(rod)
    simulator.constrain(rod).using(
        ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
    )
    simulator.add_forcing_to(rod).using(
        ea.EndpointForces, np.zeros(3), np.array([FORCE, 0.0, 0.0]), ramp_up_time=2e-3
    )
    simulator.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=120.0, time_step=DT)
    record = RodRecord(body="string")
    simulator.collect_diagnostics(rod).using(FieldCallback, step_skip=SKIP, record=record)
    probe: dict = {}
    simulator.collect_diagnostics(rod).using(Probe, step_skip=SKIP, out=probe)
    simulator.finalize()
    ea.integrate(ea.PositionVerlet(), simulator, T_END, round(T_END / DT), progress_bar=False)
    return record.document(name="PyElastica rod pulled from rest"), probe, rod


def test_grid_and_mass_per_length_are_the_rod_s(pulled):
    tree, _, rod = pulled
    f = tree["fields"]
    np.testing.assert_allclose(f["s"], np.linspace(0, LENGTH, N + 1), rtol=0, atol=1e-15)
    np.testing.assert_allclose(f["s_sigma"], (np.arange(N) + 0.5) * LENGTH / N, rtol=0, atol=1e-15)
    assert tree["params"]["mu"] == pytest.approx(DENSITY * np.pi * RADIUS**2, rel=1e-15)
    assert f["t"].size == round(T_END / DT) // SKIP + 1  # t = 0 and every SKIP steps
    np.testing.assert_allclose(np.diff(f["t"]), SKIP * DT, rtol=1e-9)
    np.testing.assert_array_equal(f["X"][-1], rod.position_collection.T)
    np.testing.assert_array_equal(f["X_t"][-1], rod.velocity_collection.T)
    parse(tree)


def test_tension_is_the_force_pyelastica_applies(pulled):
    """Element e's force is the sum of the internal forces on nodes 0 … e (node i gets n_i − n_{i−1})."""
    tree, probe, _ = pulled
    sigma = tree["fields"]["sigma"]
    forces = np.cumsum(np.array(probe["internal_forces"])[:, :, :-1], axis=2)
    expected = np.einsum("kie,kie->ke", forces, np.array(probe["tangents"]))
    scale = np.abs(expected).max()
    # a run, not a static state: the front has not reached the fixed end in frame 10, and overshoots later
    assert abs(sigma[10, 0]) < 0.05 * FORCE < 0.5 * FORCE < sigma[10, -1]
    assert scale > 1.1 * FORCE
    # every frame, the first (t = 0, before PyElastica has evaluated a force) included
    np.testing.assert_allclose(sigma, expected, rtol=0, atol=1e-10 * scale)


def test_settled_rod_carries_the_end_force(pulled):
    tree, _, _ = pulled
    f = tree["fields"]
    np.testing.assert_allclose(f["sigma"][-1], FORCE, rtol=1e-4)
    # extended by F/(EA), uniformly, and at rest
    strain = FORCE / (YOUNG * np.pi * RADIUS**2)
    np.testing.assert_allclose(f["X"][-1, :, 0], f["s"] * (1 + strain), rtol=1e-4, atol=1e-12)
    assert np.abs(f["X_t"][-1]).max() < 1e-4


def test_kinetic_energy_is_the_rod_s(pulled):
    """½ ∫ mu |X_t|² ds with each element's mass split between its nodes, as PyElastica lumps it."""
    tree, probe, _ = pulled
    f = tree["fields"]
    h = np.diff(f["s"])
    v2 = np.sum(f["X_t"] ** 2, axis=2)
    recorded = 0.25 * tree["params"]["mu"] * np.sum(h * (v2[:, :-1] + v2[:, 1:]), axis=1)
    reference = np.array(probe["kinetic"])
    assert reference.max() > 1e-5
    np.testing.assert_allclose(recorded, reference, rtol=0, atol=1e-12 * reference.max())


def test_bad_use():
    with pytest.raises(JumpcheckError, match="positive integer") as info:
        FieldCallback(step_skip=0)
    assert info.value.field == "step_skip"
    with pytest.raises(JumpcheckError) as info:
        RodRecord(mu=-1.0)
    assert info.value.field == "params.mu"
    callback = FieldCallback(step_skip=2)
    with pytest.raises(JumpcheckError, match="no frame recorded"):
        callback.document()
    rod = ea.CosseratRod.straight_rod(
        4,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        1.0,
        0.01,
        1000.0,
        youngs_modulus=1e6,
        shear_modulus=1e6 / 3,
    )
    callback.make_callback(rod, 0.0, 0)
    callback.make_callback(rod, 0.1, 1)  # skipped
    assert callback.record.n_frames == 1
    with pytest.raises(JumpcheckError, match="not after the previous one"):
        callback.make_callback(rod, 0.0, 2)
    rod.position_collection[0, 2] = np.nan
    with pytest.raises(JumpcheckError, match="not finite") as info:
        callback.make_callback(rod, 0.2, 4)
    assert info.value.field == "fields.X"


def test_a_pre_stressed_rod_is_recorded_under_its_tension_at_t_0():
    """Rest lengths 2 % shorter than the rod: at t = 0, before any step (PyElastica's
    internal_stress is still 0), the tension is EA ε / (1 + ε) (the stress over the dilatation),
    not 0; and as an elastica (straight, at rest) the multiplier is the same."""
    strain = 0.02
    for body in ("string", "elastica"):
        rod = ea.CosseratRod.straight_rod(
            10,
            np.zeros(3),
            np.array([1.0, 0.0, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            1.0,
            0.01,
            1000.0,
            youngs_modulus=1e6,
            shear_modulus=1e6 / 3,
        )
        rod.rest_lengths[:] = rod.rest_lengths / (1 + strain)
        assert not rod.internal_stress.any()
        callback = FieldCallback(record=RodRecord(body=body))
        callback.make_callback(rod, 0.0, 0)
        sigma = callback.document()["fields"]["sigma"][0]
        expected = 1e6 * np.pi * 0.01**2 * strain / (1 + strain)
        np.testing.assert_allclose(sigma, expected, rtol=1e-12)
        assert callback.document()["recorder"]["max_stretch"] == pytest.approx(strain, rel=1e-12)


# -- a clamped rod bent by an end couple: the rolling elastica's anchor at s0_dot = 0 ------------

BENT_N, BENT_RADIUS, BENT_YOUNG, CLAMPED, KAPPA = 60, 0.02, 1e8, 20, 1.5
BENT_DT, BENT_END, BENT_SKIP = 2e-5, 1.0, 250


class EndCouple(ea.NoForces):
    """A couple ``couple`` (lab frame) on the last element, ramped over ``ramp``."""

    def __init__(self, couple, ramp: float) -> None:
        super().__init__()
        self.couple, self.ramp = np.asarray(couple, dtype=float), ramp

    def apply_torques(self, system, time=0.0) -> None:
        system.external_torques[..., -1] += system.director_collection[..., -1] @ (
            min(1.0, time / self.ramp) * self.couple
        )


@pytest.fixture(scope="module")
def bent():
    """The rod of 60 elements, its first 20 clamped (positions and directors), bent about z by an end
    couple Bκ, damped to rest; recorded as an elastica every 250 steps (a few seconds)."""
    simulator = Simulator()
    rod = ea.CosseratRod.straight_rod(
        BENT_N,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        1.0,
        BENT_RADIUS,
        DENSITY,
        youngs_modulus=BENT_YOUNG,
        shear_modulus=BENT_YOUNG / 1.5,
    )
    simulator.append(rod)
    B = BENT_YOUNG * np.pi * BENT_RADIUS**4 / 4
    simulator.constrain(rod).using(
        ea.GeneralConstraint,
        constrained_position_idx=tuple(range(CLAMPED + 1)),
        constrained_director_idx=tuple(range(CLAMPED)),
    )
    simulator.add_forcing_to(rod).using(EndCouple, [0.0, 0.0, B * KAPPA], 0.1)
    simulator.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=40.0, time_step=BENT_DT)
    record = RodRecord()
    simulator.collect_diagnostics(rod).using(FieldCallback, step_skip=BENT_SKIP, record=record)
    simulator.finalize()
    ea.integrate(ea.PositionVerlet(), simulator, BENT_END, round(BENT_END / BENT_DT), progress_bar=False)
    # the clamp's edge: the curvature of voronoi point CLAMPED (between the last clamped element and the
    # first free one) acts over its voronoi domain, which begins half an element before node CLAMPED
    h = record.s[1] - record.s[0]
    track = {"s0": np.full(record.n_frames, record.s[CLAMPED] - 0.5 * h)}
    return record.document(name="PyElastica rod bent by an end couple", track=track), record, rod, B


def test_the_record_is_an_elastica_with_the_rod_s_parameters(bent):
    tree, record, rod, B = bent
    assert tree["body"] == "elastica" and tree["kind"] == "fields"
    params = tree["params"]
    assert params["B"] == pytest.approx(B, rel=1e-12)
    assert params["M"] == pytest.approx(DENSITY * np.pi * BENT_RADIUS**4 / 4, rel=1e-12)  # ρI
    assert params["mu"] == pytest.approx(DENSITY * np.pi * BENT_RADIUS**2, rel=1e-12)
    recorder = tree["recorder"]
    assert recorder["extensible"] is True and recorder["body"] == "elastica"
    assert 0 < recorder["max_stretch"] < 1e-3 and 0 < recorder["max_shear"] < 1e-2
    # the directors' couple against B X_s × X_ss of the midline: 2 % at the clamp's edge, 0.06 % overall
    assert recorder["rms_couple_mismatch"] < 2e-3 and recorder["max_couple_mismatch"] < 0.05
    # the couple is PyElastica's own internal couple (material frame, at the voronoi points), in the lab
    couple = np.einsum("jiv,jv->vi", rod.director_collection[..., :-1], rod.internal_couple)
    np.testing.assert_allclose(record.couples[-1], couple, rtol=0, atol=1e-6 * B * KAPPA)
    parse(tree)


def test_the_multiplier_is_the_axial_force_less_b_kappa_squared(bent):
    """At rest with no end force the free side carries no force (n = 0), so sigma = −Bκ² there; the
    clamped side is straight and unstressed: sigma = 0."""
    tree, _, _, B = bent
    sigma = tree["fields"]["sigma"][-1]
    np.testing.assert_allclose(sigma[CLAMPED + 2 : -2], -B * KAPPA**2, rtol=1e-6)
    np.testing.assert_allclose(sigma[: CLAMPED - 1], 0.0, atol=1e-9 * B * KAPPA**2)


def test_record_means_match_the_rolling_elastica_at_rest(bent):
    """docs/reference/spec.md §3 with s0_dot = 0: R = (B − M·0)κ n = Bκ e_y, E = 0, and P = 0; extraction uses most
    frames of the settled record and the bulk balance holds on both sides."""
    import jumpcheck

    tree, _, _, B = bent
    report = jumpcheck.check(tree, extraction={"frames": "100:"})
    (case,) = report.cases
    frames = case.extraction["frames"]
    assert frames["used"] >= 0.9 * frames["selected"]
    R, P, E = (case.supplies[k] for k in ("R", "P", "E"))
    anchor = np.array([0.0, B * KAPPA, 0.0])
    assert np.abs(np.asarray(R.mean) - anchor).max() <= 1e-4 * B * KAPPA
    assert np.abs(np.asarray(P.mean)).max() <= 1e-3 * B * KAPPA**2  # P's terms are of order Bκ²
    assert abs(E.mean) <= 3 * (E.stderr or 0.0) + 1e-3 * E.uncertainty + 1e-9
    bulk = case.check("bulk_momentum")
    assert bulk.status.value == "pass" and bulk.max_scaled_residual < 1e-3
