"""A PyElastica rod rolling onto a plane at a known speed: the rolling elastica of
docs/reference/spec.md §3 with the contact moving (s0_dot = c ≠ 0), simulated in the test.

The rod (100 elements, 1 m, EI = B) lies along +x; the part s < s0(t) = s_a + c t is bonded to
the plane y = 0 by a stiff, damped Winkler foundation (:class:`Bond`) that switches on smoothly
in s (a tanh step of width 1.5 elements moving at c: no node is snapped onto the plane), the rest
is bent by an end couple Bκ into an arc that the advancing bond lays down. The free side's steady
motion is the arc translating with the contact: ``X(s, t) = c t e_x + Y(s − c t)``, so
``X_t = c (e_x − X_s)`` (zero at the contact: the material there is at rest, as on the bonded
side), ``X_ts = −c X_ss = −cκ n`` and ``X_tt = c² X_ss``. Its bulk balance (bulkmomentumelastica)
is ``μ c² X_ss = ∂s F``: the arc's internal force is ``F = μc² X_s`` (an axial force μc², the
momentum flux of the material turning round the arc), which the free end must be given
(:class:`EndLoad`, a follower force μc² X_s with the couple). The bonded side at rest then
carries the same axial force (the end node is held), so with n = X_ss/κ the jump conditions give

- momentumjumpelasticatorque: ``R = [[B X_ss + M s0_dot X_ts]] = (B − M c²) κ n``;
- energyjumpelastica: with ``[[X_t]] = 0``, ``X_t = 0`` at the contact and ``[[F]] = 0``,
  ``E = [[B X_ss·X_ts + ½ c (M X_ts·X_ts + B X_ss·X_ss)]] = −Bκ²c + ½ c (M c² κ² + Bκ²)
  = −½ (B − M c²) κ² c``;
- momentumjumpelastica: ``P = [[F + μ c X_t]] = μc² e_x − μc² e_x = 0``

(docs/reference/spec.md §3's rolling anchors; E < 0: the bond does work on the rod, the end
couple takes Bκ²c out while the free arc's bending energy falls by ½Bκ²c). The foundation's
layer (about four elements) is a contact of finite width, which the adaptive extraction
clears on its own. A damping that pulls the motion towards the steady one runs for the first
two seconds only (:class:`Settle`) and is off for every recorded frame: the record is the rod's own
undamped dynamics, with the slow vibration of the free arc that the record mean averages.
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.documents import parse
from jumpcheck.render import get as get_renderer

ea = pytest.importorskip("elastica", reason="pyelastica is in the test extras")

from jumpcheck.adapters.elastica import FieldCallback, RodRecord  # noqa: E402

pytestmark = [pytest.mark.simulators, pytest.mark.slow]

N, LENGTH, RADIUS, DENSITY, YOUNG = 100, 1.0, 0.02, 1000.0, 1e6
KAPPA, SPEED, S_START = 1.5, 0.15, 0.2
DT, T_END, SKIP = 1e-4, 3.4, 100
#: the steering damping's rate and its end; frames from FIRST (t = 2.0) on are recorded free of it
GAMMA, T_SETTLE, FIRST = 8.0, 2.0, 200
H = LENGTH / N
MU = DENSITY * np.pi * RADIUS**2
B = YOUNG * np.pi * RADIUS**4 / 4
#: Winkler stiffness per length: the bond's decay length (4B/k)^¼ is two elements; critically damped
K_BOND = 4 * B / (2 * H) ** 4
D_BOND = 2 * np.sqrt(K_BOND * MU)
#: the width of the bond's step in s
STEP = 1.5 * H


def s_contact(t):
    """Where the bond's step is: s0(t) = s_a + c t."""
    return S_START + SPEED * np.asarray(t, dtype=float)


def _ease(x: float) -> float:
    """A C² step from 1 (x ≤ 0) to 0 (x ≥ 1)."""
    x = min(max(x, 0.0), 1.0)
    return 1.0 - x**3 * (10 + x * (-15 + 6 * x))


def _at_nodes(values: np.ndarray) -> np.ndarray:
    """Element (or voronoi) values at the nodes: the mean of the neighbours, the ends their own."""
    return np.concatenate(
        [values[..., :1], 0.5 * (values[..., 1:] + values[..., :-1]), values[..., -1:]], axis=-1
    )


class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.CallBacks):
    """A PyElastica simulator with the modules this run uses."""


class Bond(ea.NoForces):
    """The plane y = 0 under the part s < s0(t): a damped Winkler foundation on each node (y and z),
    switched on by a smooth step ½(1 − tanh((s − s0(t))/STEP)), each node's share its voronoi length."""

    def __init__(self) -> None:
        super().__init__()
        self.s = np.linspace(0.0, LENGTH, N + 1)
        self.length = np.full(N + 1, H)
        self.length[[0, -1]] = 0.5 * H

    def apply_forces(self, system, time=0.0) -> None:
        on = 0.5 * (1.0 - np.tanh((self.s - s_contact(time)) / STEP)) * self.length
        X, V = system.position_collection, system.velocity_collection
        system.external_forces[1:] -= on * (K_BOND * X[1:] + D_BOND * V[1:])


class EndLoad(ea.NoForces):
    """At the free end: the couple Bκ about z and the follower force μc² X_s of the steady arc."""

    def apply_forces(self, system, time=0.0) -> None:
        system.external_forces[:, -1] += MU * SPEED**2 * system.tangents[:, -1]

    def apply_torques(self, system, time=0.0) -> None:
        system.external_torques[..., -1] += system.director_collection[..., -1] @ np.array(
            [0.0, 0.0, B * KAPPA]
        )


class Settle(ea.NoForces):
    """For t < T_SETTLE only: damp the departure from the steady rolling motion (X_t = c(e_x − X_s),
    ω = −cκ about d1), switched off smoothly; nothing of it acts on a recorded frame."""

    def apply_forces(self, system, time=0.0) -> None:
        rate = GAMMA * _ease(time / T_SETTLE)
        if rate > 0:
            steady = SPEED * (np.array([[1.0], [0.0], [0.0]]) - _at_nodes(system.tangents))
            system.external_forces[:] -= rate * system.mass * (system.velocity_collection - steady)

    def apply_torques(self, system, time=0.0) -> None:
        rate = GAMMA * _ease(time / T_SETTLE)
        if rate > 0:
            steady = np.zeros_like(system.omega_collection)
            steady[0] = -SPEED * _at_nodes(system.kappa[0])
            J = system.mass_second_moment_of_inertia
            system.external_torques[:] -= rate * np.einsum("ije,je->ie", J, system.omega_collection - steady)


def _lay_out(rod) -> None:
    """Start on the steady motion: straight up to node k (s_k = s_a), then an arc of curvature κ
    (element tangents turning by κh, so every element has its rest length), X_t = c(e_x − X_s)."""
    k = round(S_START / H)
    theta = np.where(np.arange(N) >= k, KAPPA * H * (np.arange(N) - k + 0.5), 0.0)
    tangent = np.stack([np.cos(theta), np.sin(theta), np.zeros(N)])
    rod.position_collection[:] = np.concatenate([np.zeros((3, 1)), np.cumsum(H * tangent, axis=1)], axis=1)
    d1 = np.broadcast_to(np.array([[0.0], [0.0], [1.0]]), (3, N))
    rod.director_collection[:] = np.stack([d1, np.cross(tangent, d1, axis=0), tangent])
    rod.velocity_collection[:] = SPEED * (np.array([[1.0], [0.0], [0.0]]) - _at_nodes(tangent))
    rod.omega_collection[0] = -SPEED * _at_nodes(np.diff(theta) / H)


@pytest.fixture(scope="module")
def rolling():
    """The run (34 000 steps, a few seconds) recorded as an elastica every SKIP steps, tracked at s0(t)."""
    rod = ea.CosseratRod.straight_rod(
        N,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        LENGTH,
        RADIUS,
        DENSITY,
        youngs_modulus=YOUNG,
        shear_modulus=YOUNG / 1.5,
    )
    _lay_out(rod)
    simulator = Simulator()
    simulator.append(rod)
    simulator.constrain(rod).using(
        ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
    )
    for forcing in (Bond, EndLoad, Settle):
        simulator.add_forcing_to(rod).using(forcing)
    record = RodRecord()
    simulator.collect_diagnostics(rod).using(FieldCallback, step_skip=SKIP, record=record)
    simulator.finalize()
    ea.integrate(ea.PositionVerlet(), simulator, T_END, round(T_END / DT), progress_bar=False)
    times = record.document()["fields"]["t"]
    tree = record.document(name="PyElastica rod rolling onto a plane", track={"s0": s_contact(times)})
    return tree, record


def anchors() -> dict:
    """docs/reference/spec.md §3, the rolling elastica at c = SPEED: P = 0 (the arc's axial force μc²
    on both sides), R = (B − Mc²)κ n, E = −½(B − Mc²)κ²c."""
    c = SPEED
    M = DENSITY * np.pi * RADIUS**4 / 4
    return {
        "P": [0.0, 0.0, 0.0],
        "R": [0.0, (B - M * c**2) * KAPPA, 0.0],
        "E": -0.5 * (B - M * c**2) * KAPPA**2 * c,
    }


@pytest.fixture(scope="module")
def extracted(rolling):
    """The jump document extracted from frame FIRST on (the settled, undamped frames)."""
    tree, _ = rolling
    return jumpcheck.extract(tree, {"frames": f"{FIRST}:"}).tree


def _verdicts(jumps, supplies, **options):
    """The report on the extracted document ``jumps`` with ``supplies`` declared (record mode)."""
    return jumpcheck.check({**jumps, "supplies": supplies}, **options)


@pytest.fixture(scope="module")
def checked(extracted):
    return _verdicts(extracted, anchors())


def test_the_anchors_are_the_paper_s_brackets_of_the_steady_arc():
    """Derived with sympy from the paper's elastica section: the arc translating with the contact,
    X = c t e_x + Y(s − c t) with Y the arc of curvature κ from the contact, satisfies
    bulkmomentumelastica with sigma = μc² − (B − Mc²)κ² (F = μc² X_s), and with the bonded side
    straight, at rest and under the same axial force, momentumjumpelastica,
    momentumjumpelasticatorque and energyjumpelastica give the anchors() used here."""
    sp = pytest.importorskip("sympy")
    s, t, c, kappa, mu, M, B_ = sp.symbols("s t c kappa mu M B", positive=True)
    u = s - c * t
    X = sp.Matrix([c * t + sp.sin(kappa * u) / kappa, (1 - sp.cos(kappa * u)) / kappa])
    d = {
        "X_s": X.diff(s),
        "X_ss": X.diff(s, 2),
        "X_sss": X.diff(s, 3),
        "X_t": X.diff(t),
        "X_ts": X.diff(t, s),
        "X_tts": X.diff(t, 2, s),
    }
    sigma = mu * c**2 - (B_ - M * c**2) * kappa**2
    F = M * d["X_tts"] - B_ * d["X_sss"] + sigma * d["X_s"]
    assert sp.simplify(mu * X.diff(t, 2) - F.diff(s)) == sp.zeros(2, 1)
    plus = {k: v.subs(s, c * t) for k, v in d.items()}
    F_plus = F.subs(s, c * t)
    F_minus = sp.Matrix([mu * c**2, 0])  # the bonded side: X_s = e_x, at rest, sigma = μc²
    P = F_plus + mu * c * plus["X_t"] - F_minus
    R = B_ * plus["X_ss"] + M * c * plus["X_ts"]
    W_plus = (
        B_ * plus["X_ss"].dot(plus["X_ts"])
        + F_plus.dot(plus["X_t"])
        + c
        / 2
        * (
            mu * plus["X_t"].dot(plus["X_t"])
            + M * plus["X_ts"].dot(plus["X_ts"])
            + B_ * plus["X_ss"].dot(plus["X_ss"])
        )
    )
    E = W_plus - P.dot(plus["X_t"]) / 2  # the bonded side's bracket and velocity are zero
    assert sp.simplify(P) == sp.zeros(2, 1)
    assert sp.simplify(R - sp.Matrix([0, (B_ - M * c**2) * kappa])) == sp.zeros(2, 1)
    assert sp.simplify(E + (B_ - M * c**2) * kappa**2 * c / 2) == 0
    values = {c: SPEED, kappa: KAPPA, M: DENSITY * np.pi * RADIUS**4 / 4, B_: B}
    assert float(E.subs(values)) == pytest.approx(anchors()["E"], rel=1e-12)
    assert float(R[1].subs(values)) == pytest.approx(anchors()["R"][1], rel=1e-12)


def test_the_record_is_an_extensible_rolling_elastica(rolling):
    """The document is the elastica's, states that the rod stretches and shears, and by how much:
    the arc's axial force μc² stretches it by μc²/EA; the steady arc has no shear, its vibration a little."""
    tree, record = rolling
    parse(tree)
    assert tree["body"] == "elastica"
    recorder = tree["recorder"]
    assert recorder["extensible"] is True
    stretch = MU * SPEED**2 / (YOUNG * np.pi * RADIUS**2)
    assert 0.5 * stretch < recorder["max_stretch"] < 1e-3
    # the bond's transverse forces shear the rod at the contact (half a percent), nowhere else
    assert 0 < recorder["max_shear"] < 1e-2
    assert 0 < recorder["rms_couple_mismatch"] <= recorder["max_couple_mismatch"] < 0.3
    assert len(record.couples) == record.n_frames
    # the bond does hold the rod: the bonded side is on the plane, the contact advanced by c T
    X = tree["fields"]["X"][-1]
    bonded = tree["fields"]["s"] < s_contact(T_END) - 5 * H
    assert np.abs(X[bonded, 1]).max() < 1e-3 * H
    np.testing.assert_allclose(X[bonded, 0], tree["fields"]["s"][bonded], atol=0.02 * H)


def test_the_couple_is_b_kappa_of_the_midline(rolling):
    """On the free arc, clear of the bond's layer, the recorded couple (the directors' Bκ) is B times
    the curvature of the recorded midline (its tangents' turning over h, computed here from fields.X):
    the Kirchhoff rod's couple, which the elastica's B X_ss carries; and it is the end couple Bκ e_z."""
    tree, record = rolling
    s, X = tree["fields"]["s"], tree["fields"]["X"]
    tangents = np.diff(X, axis=1)
    turning = np.diff(np.unwrap(np.arctan2(tangents[..., 1], tangents[..., 0]), axis=1), axis=1) / H
    couples = np.array(record.couples)
    arc = (s[1:-1][None, :] > s_contact(tree["fields"]["t"])[:, None] + 6 * H)[FIRST:]
    z = couples[FIRST:, :, 2][arc]
    np.testing.assert_allclose(z, B * turning[FIRST:][arc], rtol=0, atol=5e-3 * B * KAPPA)
    np.testing.assert_allclose(np.abs(couples[FIRST:, :, :2][arc]).max(), 0.0, atol=1e-12)
    assert abs(z.mean() - B * KAPPA) < 0.02 * B * KAPPA


def test_record_means_match_the_rolling_elastica(checked):
    """R, E and P against docs/reference/spec.md §3 in record mode (docs/reference/spec.md §9):
    not one fails, R and E pass, and the measurement resolves them (δ well below the anchors)."""
    (case,) = checked.cases
    frames = case.extraction["frames"]
    # the inextensible elastica's extraction uses most frames of the extensible rod's record
    assert (
        frames["used"] >= 0.9 * frames["selected"]
        and frames["selected"] == round(T_END / (DT * SKIP)) + 1 - FIRST
    )
    R, P, E = (case.supplies[k] for k in ("R", "P", "E"))
    expected = anchors()
    R_anchor = expected["R"][1]
    # R to 1 % (its direction is turned by the bond's layer: the free arc begins about half an
    # element past the step's centre, the track), resolved to a fraction of a percent
    assert np.abs(np.asarray(R.mean) - expected["R"]).max() <= 0.015 * R_anchor
    assert np.asarray(R.uncertainty).max() < 0.005 * R_anchor
    assert abs(E.mean - expected["E"]) <= 3 * E.uncertainty and E.uncertainty < 0.08 * abs(expected["E"])
    # P = 0: within 3 % of Bκ², the size of its terms (the free side's −B X_sss and sigma X_s)
    assert np.abs(np.asarray(P.mean)).max() <= 0.03 * B * KAPPA**2
    assert case.check("torque").status.value == "pass"
    assert case.check("energy").status.value == "pass"
    assert case.check("momentum").status.value in ("pass", "inconclusive")
    # the report's extraction line says the data are extensible, and by how much
    assert case.extraction["recorder"]["max_shear"] > 0
    text = get_renderer("text").render(checked)
    assert "recorded by PyElastica: extensible data, stretch up to" in text and ", shear up to" in text


def test_wrong_rolling_anchors_fail(extracted):
    """The measurement tells the anchor from its near misses: E of the wrong sign (the contact moving
    the other way), E without the ½ (the bending energy's flux left out) and R without the free
    side's curvature (R = 0, as for a straight rod) all fail."""
    right = anchors()
    for wrong, check_id in (
        ({**right, "E": -right["E"]}, "energy"),
        ({**right, "E": 2 * right["E"]}, "energy"),
        ({**right, "R": [0.0, 0.0, 0.0]}, "torque"),
    ):
        (case,) = _verdicts(extracted, wrong).cases
        assert case.check(check_id).status.value == "fail", (check_id, wrong)


def test_the_contact_curvature_condition(extracted):
    """With the plane as the agent (the bonded side), G = A/|c| = −½(B − Mc²)κ²: at M = 0 the
    contact-curvature condition ½Bκ² = w of adhesion (docs/reference/spec.md §3), here negative: the
    bond lays the rod down against its bending, so it does the work ½Bκ² per length laid."""
    (case,) = _verdicts(extracted, anchors(), agent="minus").cases
    G = case.supplies["G"]
    M = DENSITY * np.pi * RADIUS**4 / 4
    expected = -0.5 * (B - M * SPEED**2) * KAPPA**2
    assert abs(G.mean - expected) <= 3 * G.uncertainty and G.uncertainty < 0.08 * abs(expected)


def test_bulk_balance_holds(checked):
    """bulkmomentumelastica over each side's window, with the recorded multiplier sigma: not failed."""
    bulk = checked.cases[0].check("bulk_momentum")
    assert bulk.status.value == "pass" and bulk.max_scaled_residual < 0.1
