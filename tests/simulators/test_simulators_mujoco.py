"""The MuJoCo recorder against the simulator's own numbers and against the physics.

Real MuJoCo runs (tests/helpers/mujoco_chains.py and small models here), no mocks:
what is recorded is compared with what MuJoCo reports by other routes — the
anchor's constraint force (``efc_force``), force sensors, ``mj_objectVelocity``,
site positions, its energy — and with closed forms (a spinning dumbbell).
Then the documents are checked by jumpcheck: the kink's speed is sqrt(σ/μ) and
P = E = 0; the landing's F_ext = μv², E = 0, D = ½μv³.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import jumpcheck
from jumpcheck.documents import extracted_tree as extract_document
from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError
from jumpcheck.extraction import Settings
from tests.helpers.mujoco_chains import (
    LINK,
    MASS,
    MU,
    kinetic_energy,
    kink_run,
    kink_xml,
    landing_run,
    links_xml,
)

mujoco = pytest.importorskip("mujoco")

from jumpcheck.adapters.mujoco import ChainRecorder, replay  # noqa: E402

pytestmark = pytest.mark.simulators

# long, low-degree windows clear of the discontinuity, and the time fits these were tuned with
TUNED = Settings(degree=1, window=20, gap=5, time_degree=2, time_window=13)


# -- a chain held at its root: connect, weld, a joint limit -------------------------------------

HOLDS = {
    # the root link is free (a free joint) and held at its origin by an equality to the world
    "connect": ('<freejoint name="root"/>', '<connect body1="link0" anchor="0 0 0"/>'),
    "weld": ('<freejoint name="root"/>', '<weld body1="link0" anchor="0 0 0"/>'),
    # ... or slides along the chain, and its limit holds it (a force through the joint)
    "joint limit": ('<joint name="root" type="slide" axis="1 0 0" limited="true" range="-1 0"/>', ""),
    # ... or is held at its origin by a connect to a body of its own (not the world)
    "connect to a body": ('<freejoint name="root"/>', '<connect body1="link0" body2="post" anchor="0 0 0"/>'),
}


@pytest.mark.parametrize("hold", HOLDS)
def test_root_link_held_by_a_constraint_carries_the_pull(hold):
    """Ten hinged links along +x, the first held by ``hold``, the last pulled along +x by a known
    force F (``xfrc_applied``) and damped to rest: every link carries F, the root link included
    (it was recorded at F/2 when the hold was a connect: its far end's force with nothing at its
    near end). The anchor's own constraint force is F too."""
    n, pull = 10, 0.7
    joint, equality = HOLDS[hold]
    body = links_xml(n, joint='type="hinge" axis="0 0 1" damping="1e-4"')
    body = body.replace('<joint name="j0" type="hinge" axis="0 0 1" damping="1e-4"/>', joint, 1)
    post = '<body name="post"><geom size="0.001" contype="0" conaffinity="0" mass="1"/></body>'
    xml = f"""<mujoco><option timestep="1e-4" gravity="0 0 0" integrator="implicitfast"/>
      <worldbody>{body}{post}</worldbody><equality>{equality}</equality></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.xfrc_applied[model.body(f"link{n - 1}").id, :3] = [pull, 0.0, 0.0]
    for _ in range(2000):
        mujoco.mj_step(model, data)
    recorder = ChainRecorder(model, "link*")
    recorder.record(data)
    sigma = recorder.document()["fields"]["sigma"][0]
    np.testing.assert_allclose(sigma, pull, rtol=1e-5)
    if equality:
        rows = recorder.frame_data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        np.testing.assert_allclose(np.abs(recorder.frame_data.efc_force[rows][0]), pull, rtol=1e-6)


def test_a_contact_is_taken_where_it_acts():
    """A chain pushed (compressed) onto a wall at its root: the contact acts at the root's near
    end, so the root link carries the push like every other link (−F, not −F/2)."""
    n, pull = 6, 0.4
    body = links_xml(n, joint='type="hinge" axis="0 0 1" damping="1e-4"', geom='contype="1" conaffinity="0"')
    body = body.replace(
        '<joint name="j0" type="hinge" axis="0 0 1" damping="1e-4"/>',
        '<joint name="root" type="slide" axis="1 0 0"/>',
        1,
    )
    # a wall normal to the chain just behind its root: the root's capsule end (radius 2 mm) rests on it
    wall = '<geom type="box" pos="-0.0021 0 0" size="0.0001 0.05 0.05" contype="0" conaffinity="1"/>'
    xml = f"""<mujoco><option timestep="1e-4" gravity="0 0 0" integrator="implicitfast"/>
      <worldbody>{wall}{body}</worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.xfrc_applied[model.body(f"link{n - 1}").id, :3] = [-pull, 0.0, 0.0]  # pushed onto the wall
    for _ in range(3000):
        mujoco.mj_step(model, data)
    recorder = ChainRecorder(model, "link*")
    recorder.record(data)
    assert recorder.frame_data.ncon >= 1
    sigma = recorder.document()["fields"]["sigma"][0]
    # compression: the contact at the root's near end balances the push, every link carries −pull
    np.testing.assert_allclose(sigma, -pull, rtol=1e-5)


# -- the kink (120 links, shared with test_extract_mujoco) ---------------------------------------


@pytest.fixture(scope="module")
def kink():
    return kink_run()


def test_grid_and_mass_per_length_are_the_model_s(kink):
    f = kink.tree["fields"]
    assert kink.tree["params"]["mu"] == MASS / LINK == MU
    np.testing.assert_allclose(f["s"], LINK * np.arange(121), rtol=0, atol=1e-15)
    np.testing.assert_allclose(f["s_sigma"], LINK * (np.arange(120) + 0.5), rtol=0, atol=1e-15)
    assert f["X"].shape == f["X_t"].shape == (367, 121, 3) and f["sigma"].shape == (367, 120)
    np.testing.assert_allclose(f["t"], 0.0009 * np.arange(367), rtol=0, atol=1e-12)
    # rigid links: consecutive nodes one link length apart in every frame
    np.testing.assert_allclose(np.linalg.norm(np.diff(f["X"], axis=1), axis=2), LINK, rtol=1e-12)


def test_at_rest_every_link_carries_the_pull(kink):
    """Frame 0, after settling: σ = σ0 on every link, and the anchor holds σ0."""
    sigma = kink.tree["fields"]["sigma"][0]
    np.testing.assert_allclose(sigma, kink.info["sigma0"], rtol=1e-8)
    np.testing.assert_allclose(
        kink.info["anchor_force"][0], [kink.info["sigma0"], 0, 0], rtol=1e-8, atol=1e-9
    )
    assert np.abs(kink.tree["fields"]["X_t"][0]).max() < 1e-9


def test_last_link_tension_is_the_anchor_force(kink):
    """The anchor's constraint force (efc_force of the connect) is the tension at s = L."""
    first, last = kink.info["clean"]
    anchor = np.linalg.norm(kink.info["anchor_force"], axis=1)[first : last + 1]
    sigma_L = kink.tree["fields"]["sigma"][first : last + 1, -1]
    np.testing.assert_allclose(sigma_L, anchor, rtol=2e-6)


def test_driven_end_tension_balances_the_applied_pull(kink):
    """The driven end (mass m/2, moving steadily) is pulled by σ0 along −x and by the chain along its
    first link: σ X_s·e_x = σ0 while the kink is away from the ends."""
    first, last = kink.info["clean"]
    f = kink.tree["fields"]
    X_s = (f["X"][:, 1] - f["X"][:, 0]) / LINK
    along_x = (f["sigma"][:, 0] * X_s[:, 0])[first : last + 1]
    np.testing.assert_allclose(along_x, kink.info["pull"][first : last + 1], rtol=1e-4)
    # and the driven end moves as prescribed: u along y, drifting along +x at c (1 − cos θ)
    ideal = kink.info["ideal"]
    np.testing.assert_allclose(f["X_t"][first : last + 1, 0, 1], kink.info["u"], rtol=2e-4)
    drift = ideal["kink_speed"] * (1 - np.cos(ideal["theta"]))
    assert abs(np.mean(f["X_t"][first : last + 1, 0, 0]) - drift) < 1e-3 * drift


def test_kinetic_energy_is_mujoco_s(kink):
    """½∫μ|X_t|² ds from the recorded nodes = MuJoCo's kinetic energy of the links (energy enabled,
    less the driven end and the slides' armature)."""
    recorded = kinetic_energy(kink.tree)
    assert kink.chain_kinetic.max() > 5e-3
    np.testing.assert_allclose(recorded, kink.chain_kinetic, rtol=0, atol=1e-9 * kink.chain_kinetic.max())
    np.testing.assert_allclose(kink.energy[:, 0], 0.0, atol=1e-15)  # no gravity, no springs


#: record-mean |P|/σ and |E|/(σ u) that extraction reaches today: 0.02 % and 0.11 % with the adaptive
#: defaults (3.2 % and 2.3 % with the fixed windows they replaced: the wake biased them), 0.11 % and
#: 0.25 % with long linear windows clear of the kink
FREE_KINK = {"defaults": (Settings(), 0.005, 0.005), "tuned": (TUNED, 0.005, 0.005)}


@pytest.mark.parametrize("name", list(FREE_KINK))
def test_kink_speed_is_sqrt_sigma_over_mu_and_the_kink_is_free(kink, name):
    """Extracted on the clean frames: s0_dot = sqrt(σ/μ) within 0.1 % (measured: 0.05 %, 0.03 %);
    P = 0 and E = 0 on the record mean; nothing fails with P = 0, E = 0 declared at 5 %."""
    base, P_limit, E_limit = FREE_KINK[name]
    first, last = kink.info["clean"]
    settings = Settings(**{**base.__dict__, "frames": slice(first, last + 1)})
    case = jumpcheck.check(kink.tree, expect={"P": 0, "E": 0}, rtol=0.05, extraction=settings).cases[0]
    assert {c.status for c in case.checks} <= {"pass", "inconclusive", "n/a"}
    extracted = parse(extract_document(parse(kink.tree), "<kink>", settings))
    s0_dot = np.mean(extracted.jump.s0_dot)
    assert abs(s0_dot / np.sqrt(np.mean(extracted.minus.sigma) / MU) - 1) < 1e-3
    assert abs(s0_dot / np.sqrt(np.mean(extracted.plus.sigma) / MU) - 1) < 1e-3
    assert abs(s0_dot / kink.info["ideal"]["kink_speed"] - 1) < 1.5e-3
    sigma0, u = kink.info["sigma0"], kink.info["u"]
    assert np.linalg.norm(case.supplies["P"].mean) < P_limit * sigma0
    assert abs(case.supplies["E"].mean) < E_limit * sigma0 * u


# -- a landing: a chain falling onto a plane --------------------------------------------------------


@pytest.fixture(scope="module")
def landing():
    return landing_run()


def test_landing_energy_and_free_fall(landing):
    """Kinetic energy as MuJoCo's; the falling part, away from the pile, falls freely: no tension."""
    recorded = kinetic_energy(landing.tree)
    np.testing.assert_allclose(
        recorded, landing.chain_kinetic, rtol=0, atol=1e-9 * landing.chain_kinetic.max()
    )
    f = landing.tree["fields"]
    v = landing.info["v"]
    s0 = landing.tree["track"]["s0"]
    # once the pile has 10 links (the first impact sends a pulse up the chain), more than 20 above it
    piled = s0 < f["s"][-1] - 10 * LINK
    falling = piled[:, None] & (f["s_sigma"][None, :] < s0[:, None] - 20 * LINK)
    assert falling.sum() > 5000
    # mostly: the pile's whipped links now and then send a pulse of a few % of μv² up the chain
    scaled = np.abs(f["sigma"][falling]) / (MU * v**2)
    assert np.median(scaled) < 1e-3 and np.percentile(scaled, 99) < 0.01
    top = f["X_t"][:, 0]
    np.testing.assert_allclose(top[:, 2], -v, rtol=2e-3)


@pytest.mark.parametrize("settings", [Settings(), TUNED], ids=["defaults", "tuned"])
def test_landing_force_and_dissipation(landing, settings):
    """The pile (a reservoir) stops the chain: F_ext = μv² up the chain, E = 0, D = ½μv³: record means
    within 10 %, the adaptive defaults' within 1 %, their standard errors under 2 %. (The standard
    error is statistical: the discrete chain's own bias, ~0.5 % here, is not in it.)"""
    v = landing.info["v"]
    # from frame 12: the first impact, before a pile forms, is no steady landing (fixed windows take
    # it at face value; the adaptive δ weighs it down in the record's means)
    settings = Settings(**{**settings.__dict__, "frames": slice(12, None)})
    case = jumpcheck.check(landing.tree, extraction=settings).cases[0]
    assert case.extraction["frames"]["used"] >= 300
    F_ext, D, E = (case.supplies[name] for name in ("F_ext", "D", "E"))
    force, power = MU * v**2, 0.5 * MU * v**3
    assert np.hypot(F_ext.mean[0], F_ext.mean[1]) < 0.01 * force
    for stats, expected, scale in ((F_ext, force, force), (D, power, power), (E, 0.0, power)):
        mean, stderr = np.asarray(stats.mean).reshape(-1)[-1], np.asarray(stats.stderr).reshape(-1)[-1]
        assert stderr < 0.02 * scale, stats.name
        assert abs(mean - expected) < (0.01 if settings.adaptive else 0.1) * scale, stats.name


# -- a 3-D chain on ball joints, against MuJoCo's own routes ------------------------------------------


def ball_chain_xml(n: int = 12) -> str:
    """A chain hanging from a ball joint at the origin, links along x, gravity on, a force sensor at
    each link's joint and a site at the free tip."""
    links = links_xml(n, joint='type="ball"')
    for i in range(n):
        links = links.replace(
            f'<joint name="j{i}" type="ball"/>', f'<joint name="j{i}" type="ball"/><site name="f{i}"/>', 1
        )
    links = links.replace("</body>", f'<site name="tip" pos="{LINK} 0 0"/></body>', 1)
    sensors = "".join(f'<force site="f{i}"/>' for i in range(n))
    return f"""
<mujoco><option timestep="1e-4" gravity="0 0 -9.81" integrator="Euler" solver="Newton" tolerance="1e-12">
  <flag energy="enable"/></option>
  <worldbody>{links}</worldbody><sensor>{sensors}</sensor></mujoco>"""


@pytest.fixture(scope="module")
def ball_chain():
    n = 12
    model = mujoco.MjModel.from_xml_string(ball_chain_xml(n))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(20240611)
    data.qvel[:] = rng.normal(scale=3.0, size=model.nv)
    by_site = ChainRecorder(model, [f"link{i}" for i in range(n)], end="tip")
    by_pattern = ChainRecorder(model, "link*")
    frames = []
    for step in range(600):
        mujoco.mj_step(model, data)
        if step % 100 == 99:
            by_site.record(data)
            by_pattern.record(data)
            d = by_site.frame_data
            velocity = np.empty((n + 1, 6))
            for i in range(n):
                mujoco.mj_objectVelocity(model, d, mujoco.mjtObj.mjOBJ_XBODY, by_site.ids[i], velocity[i], 0)
            mujoco.mj_objectVelocity(model, d, mujoco.mjtObj.mjOBJ_SITE, model.site("tip").id, velocity[n], 0)
            sites = d.site_xpos[[model.site(f"f{i}").id for i in range(n)]]
            frames.append(
                {
                    "velocity": velocity,
                    "sensor": d.sensordata.reshape(n, 3).copy(),
                    "site_xmat": d.site_xmat[[model.site(f"f{i}").id for i in range(n)]]
                    .reshape(n, 3, 3)
                    .copy(),
                    "nodes": np.vstack([sites, d.site_xpos[model.site("tip").id]]),
                    "energy": d.energy.copy(),
                }
            )
    return by_site.document(), by_pattern.document(), frames


def test_3d_nodes_and_velocities_are_mujoco_s(ball_chain):
    """Nodes are the joint sites and the tip site; velocities are mj_objectVelocity's at those points."""
    tree, same, frames = ball_chain
    f = tree["fields"]
    for k, frame in enumerate(frames):
        np.testing.assert_allclose(f["X"][k], frame["nodes"], rtol=0, atol=1e-14)
        np.testing.assert_allclose(f["X_t"][k], frame["velocity"][:, 3:], rtol=0, atol=1e-12)
    assert np.abs(f["X_t"]).max() > 0.1  # it moves, in three dimensions
    assert np.abs(f["X"][..., 1]).max() > 1e-3 and np.abs(f["X"][..., 2]).max() > 1e-3
    # the tip from the site or from the repeated link offset: the same document
    for key in ("X", "X_t", "sigma", "s", "s_sigma"):
        np.testing.assert_allclose(same["fields"][key], f[key], rtol=0, atol=1e-14)


def test_3d_tension_from_the_force_sensors(ball_chain):
    """Each joint's force sensor (the force on the child from its parent, in the site frame) gives the
    axial force at the link's near end; the free tip carries none. The link's tension is their mean
    plus the centrifugal part of a dumbbell, m/4 · l |ω × X_s|²."""
    tree, _, frames = ball_chain
    f = tree["fields"]
    for k, frame in enumerate(frames):
        force = np.einsum("nij,nj->ni", frame["site_xmat"], frame["sensor"])  # to world axes
        X_s = np.diff(f["X"][k], axis=0) / LINK
        near = -np.einsum("ic,ic->i", force, X_s)
        far = np.append(-np.einsum("ic,ic->i", force[1:], X_s[:-1]), 0.0)
        omega = frame["velocity"][:-1, :3]
        centrifugal = MASS * LINK / 4 * np.sum(np.cross(omega, X_s) ** 2, axis=1)
        expected = 0.5 * (near + far) + centrifugal
        np.testing.assert_allclose(f["sigma"][k], expected, rtol=1e-9, atol=1e-12)
        assert centrifugal.max() > 1e-3 * np.abs(expected).max()  # the term is exercised


def test_3d_potential_energy_from_the_nodes(ball_chain):
    """MuJoCo's potential energy is m g z at the links' centres, the midpoints of their nodes."""
    tree, _, frames = ball_chain
    X = tree["fields"]["X"]
    centres = 0.5 * (X[:, :-1, 2] + X[:, 1:, 2])
    potential = MASS * 9.81 * centres.sum(axis=1)
    np.testing.assert_allclose(potential, [fr["energy"][0] for fr in frames], rtol=1e-12, atol=1e-15)


def test_spinning_dumbbell_tension_is_centripetal():
    """One link (masses m/2 at the pivot and at the tip) spinning at ω about a fixed pivot:
    the rod between the masses carries m/2 · ω² l; the tip moves at ω l."""
    xml = f"""<mujoco><option gravity="0 0 0"/><worldbody><body name="arm">
      <joint type="hinge" axis="0 0 1"/><inertial pos="{LINK / 2} 0 0" mass="{MASS}"
        diaginertia="1e-12 {MASS * LINK**2 / 4} {MASS * LINK**2 / 4}"/>
      <site name="tip" pos="{LINK} 0 0"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    omega = 7.0
    data.qvel[0] = omega
    recorder = ChainRecorder(model, ["arm"], end="tip")
    recorder.record(data)
    f = recorder.document()["fields"]
    np.testing.assert_allclose(f["sigma"][0], [MASS / 2 * omega**2 * LINK], rtol=1e-12)
    np.testing.assert_allclose(f["X_t"][0], [[0, 0, 0], [0, omega * LINK, 0]], atol=1e-15)


# -- replaying a rollout; the command ------------------------------------------------------------------


@pytest.fixture(scope="module")
def rollout_files(tmp_path_factory):
    """A short driven kink (20 links) run with mujoco.rollout, saved, and the same run recorded live."""
    from mujoco import rollout

    folder = tmp_path_factory.mktemp("rollout")
    model_path = folder / "chain.xml"
    model_path.write_text(kink_xml(20, 5e-5))
    model = mujoco.MjModel.from_xml_path(str(model_path))
    data = mujoco.MjData(model)
    x, y = model.joint("drive_x").dofadr[0], model.joint("drive_y").dofadr[0]
    nstep = 400
    control = np.zeros((nstep, model.nv))
    control[:, x] = -1.2
    control[:, y] = np.linspace(0.0, 2e4, nstep)  # push the driven end sideways
    spec = int(mujoco.mjtState.mjSTATE_QFRC_APPLIED)
    physics = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
    initial = np.empty(mujoco.mj_stateSize(model, physics))
    mujoco.mj_getState(model, data, initial, physics)
    state, _ = rollout.rollout(model, data, initial[None], control[None], control_spec=spec)
    np.savez(folder / "states.npz", state=state, control=control, control_spec=spec)
    live = ChainRecorder(model, "link*")
    data = mujoco.MjData(model)
    for k in range(nstep):
        data.qfrc_applied[:] = control[k]
        mujoco.mj_step(model, data)
        live.record(data)
    return model_path, folder / "states.npz", live.document()


def test_replay_gives_the_live_recording(rollout_files):
    model_path, states, live = rollout_files
    tree = replay(model_path, states, "link*")
    assert tree["fields"]["t"].size == 400
    for key in ("t", "X", "X_t", "sigma", "s", "s_sigma"):
        np.testing.assert_allclose(tree["fields"][key], live["fields"][key], rtol=1e-9, atol=1e-12)
    assert np.abs(tree["fields"]["X_t"][-1, 0, 1]) > 0.01  # the end was driven
    parse(tree)  # a valid field document


def test_record_command_writes_the_replay(rollout_files, tmp_path):
    from click.testing import CliRunner

    from jumpcheck.cli import main
    from jumpcheck.documents import load

    model_path, states, live = rollout_files
    out = tmp_path / "fields.npz"
    result = CliRunner().invoke(
        main, ["record", "mujoco", str(model_path), str(states), "--bodies", "link*", "-o", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert "400 frames of 21 nodes" in result.output
    doc = load(out)
    np.testing.assert_allclose(doc.fields.sigma, live["fields"]["sigma"], rtol=1e-9, atol=1e-12)
    names = ",".join(f"link{i}" for i in range(20))
    to_stdout = CliRunner().invoke(
        main, ["record", "mujoco", str(model_path), str(states), "--bodies", names]
    )
    assert to_stdout.exit_code == 0
    tree = json.loads(to_stdout.output)
    np.testing.assert_allclose(tree["fields"]["X"], live["fields"]["X"], rtol=1e-9, atol=1e-12)
    bad = CliRunner().invoke(main, ["record", "mujoco", str(model_path), str(states), "--bodies", "rope*"])
    assert bad.exit_code == 2
    assert "bodies: no body name matches 'rope*'" in bad.output
    missing = CliRunner().invoke(
        main, ["record", "mujoco", str(model_path), str(tmp_path / "none.npz"), "--bodies", "link*"]
    )
    assert missing.exit_code == 2 and "none.npz" in missing.output and "Traceback" not in missing.output


# -- bad input ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_model():
    return mujoco.MjModel.from_xml_string(kink_xml(6, 5e-5))


@pytest.mark.parametrize(
    ("bodies", "message"),
    [
        ("rope*", "no body name matches"),
        (["link0", "link2"], "'link2' is not a child of 'link0'"),
        (["link3", "link2", "link1"], "'link2' is not a child of 'link3'"),
        (["link0", "link0"], "listed twice"),
        (["link0", "cable"], "no body named 'cable'"),
        ([0, 1], "body id 0 is not a body"),
        ([2.5], "expected body names or ids"),
        ([], "no body given"),
    ],
)
def test_bad_bodies_name_the_field(small_model, bodies, message):
    with pytest.raises(JumpcheckError, match=message) as info:
        ChainRecorder(small_model, bodies)
    assert info.value.field == "bodies"


def test_joint_away_from_the_body_origin_is_refused():
    xml = kink_xml(4, 5e-5).replace(
        '<joint name="j2" type="hinge" axis="0 0 1"/>',
        '<joint name="j2" type="hinge" axis="0 0 1" pos="0.002 0 0"/>',
    )
    with pytest.raises(JumpcheckError, match="joint 'j2' of 'link2' is not at the body's origin") as info:
        ChainRecorder(mujoco.MjModel.from_xml_string(xml), "link*")
    assert info.value.field == "bodies"


def test_bad_end_and_mass(small_model):
    with pytest.raises(JumpcheckError, match="no site") as info:
        ChainRecorder(small_model, "link*", end="tip")
    assert info.value.field == "end"
    with pytest.raises(JumpcheckError, match="needs end="):
        ChainRecorder(small_model, ["link0"])
    model = mujoco.MjModel.from_xml_string(kink_xml(6, 5e-5))
    model.body_mass[model.body("link3").id] *= 2
    with pytest.raises(JumpcheckError, match="masses per length differ") as info:
        ChainRecorder(model, "link*")
    assert info.value.field == "params.mu"
    assert ChainRecorder(model, "link*", mu=0.1).mu == 0.1


def test_recording_mistakes(small_model):
    recorder = ChainRecorder(small_model, "link*")
    with pytest.raises(JumpcheckError, match="no frame recorded") as info:
        recorder.document()
    assert info.value.field == "fields.t"
    data = mujoco.MjData(small_model)
    recorder.record(data)
    with pytest.raises(JumpcheckError, match="not after the previous one") as info:
        recorder.record(data)
    assert info.value.field == "fields.t"
    with pytest.raises(JumpcheckError, match="another model") as info:
        recorder.record(mujoco.MjData(mujoco.MjModel.from_xml_string(kink_xml(3, 5e-5))))
    assert info.value.field == "data"
    with pytest.raises(JumpcheckError, match="takes only") as info:
        recorder.document(tracks={"s0": [0.0]})
    assert info.value.field == "tracks"
    tree = recorder.document(track={"s0": [0.02]}, minus={"reservoir": True}, name="one frame")
    assert tree["track"] == {"s0": [0.02]} and tree["name"] == "one frame"
    assert parse(tree).n_samples == 1


def test_replay_bad_files(tmp_path, small_model):
    model_path = tmp_path / "chain.xml"
    model_path.write_text(kink_xml(6, 5e-5))
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body></mujoco>")
    states = tmp_path / "states.npz"
    np.savez(states, state=np.zeros((3, 5)))
    with pytest.raises(JumpcheckError, match="expected rows of") as info:
        replay(model_path, states, "link*")
    assert info.value.field == "state" and info.value.source == str(states)
    with pytest.raises(JumpcheckError) as info:
        replay(broken, states, "link*")
    assert info.value.source == str(broken)
    np.savez(states, qpos=np.zeros((3, 5)), qvel=np.zeros((3, 5)))
    with pytest.raises(JumpcheckError, match="no 'state' array"):
        replay(model_path, states, "link*")
    size = mujoco.mj_stateSize(small_model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    np.savez(states, state=np.zeros((2, 3, size)))
    with pytest.raises(JumpcheckError, match="holds 2 trajectories"):
        replay(model_path, states, "link*")
    np.savez(states, state=np.zeros((3, size)))  # time 0 in every row: a diverged rollout
    with pytest.raises(JumpcheckError, match="time does not increase at row 1"):
        replay(model_path, states, "link*")
