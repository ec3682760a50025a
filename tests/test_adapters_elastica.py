"""The PyElastica recorder on a real Cosserat-rod run: a rod pulled from rest.

A straight rod along +x, its first node and director held (OneEndFixedBC), its
last node pulled along +x by EndpointForces ramped to F, with uniform
analytical damping. The tension front runs to the fixed end, reflects and is
damped out: at the end every element carries F. Throughout the run the
recorded tension is the axial part of the force PyElastica itself applies to
the nodes (``internal_forces``, summed from the fixed end), the kinetic energy
is the rod's own ``compute_translational_energy()``, and s, s_sigma and mu are
the rod's rest lengths and ρA.
"""

from __future__ import annotations

import numpy as np
import pytest

from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError

ea = pytest.importorskip("elastica", reason="pyelastica is in the test extras")

from jumpcheck.adapters.elastica import FieldCallback, RodRecord  # noqa: E402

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
            self.out.setdefault("internal_forces", []).append(system.internal_forces.copy())
            self.out.setdefault("tangents", []).append(system.tangents.copy())
            self.out.setdefault("kinetic", []).append(system.compute_translational_energy())


@pytest.fixture(scope="module")
def pulled():
    simulator = Simulator()
    rod = ea.CosseratRod.straight_rod(
        N, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]),
        LENGTH, RADIUS, DENSITY, youngs_modulus=YOUNG, shear_modulus=YOUNG / 3,
    )
    simulator.append(rod)
    simulator.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
    simulator.add_forcing_to(rod).using(
        ea.EndpointForces, np.zeros(3), np.array([FORCE, 0.0, 0.0]), ramp_up_time=2e-3
    )
    simulator.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=120.0, time_step=DT)
    record = RodRecord()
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
    np.testing.assert_allclose(sigma[1:], expected[1:], rtol=0, atol=1e-10 * scale)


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
        4, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), 1.0, 0.01, 1000.0,
        youngs_modulus=1e6, shear_modulus=1e6 / 3,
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
