"""MuJoCo chains built and run by the tests (not a test module): a kink and a landing.

Each run is made once per test session (``functools.cache``) and recorded with
:class:`jumpcheck.adapters.mujoco.ChainRecorder`; beside the field document it
keeps, frame by frame, what the simulator itself reports (its energy, the
anchor's constraint force, the driven end's velocity) and the measurements a
physicist would make without jumpcheck (the kink's track by a line fit, its
speed, the tension on each side), which the tests compare with.

**Kink** (the parameters of the MuJoCo run the extraction was developed on, made here): a
horizontal chain of 120 rigid 1 cm links along +x, mass lumped at the joints
(each link a dumbbell: mass m at its centre, inertia m l²/4 about it), hinge
joints about z (the motion is planar; ball joints give the same result at
twelve times the cost, see test_adapters_mujoco), no gravity, no damping. s = 0
is the driven end, a point body of mass m/2 on two slides; s = L is held by a
``connect`` equality to the world. The driven end is pulled with a constant
σ0 along −x; from t = 0 its y slide (armature 10⁴ kg) is ramped smoothly to
speed u and then coasts. A kink runs towards +s into the resting chain: the
semi-quiescent solution, P = 0 and E = 0, with tension T = σ0/cos θ on both
sides and speed c = sqrt(T/μ), where u = c sin θ.

**Landing**: a vertical chain of hinge-jointed links falls at a uniform speed
v (no gravity) onto a frictional plane; links collide with the plane only. The
pile (s > s0) is at rest: F_ext = μv² up the chain, E = 0, D = ½μv³ ideally.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="mujoco is in the test extras")

from jumpcheck.adapters.mujoco import ChainRecorder  # noqa: E402

MU = 0.08
LINK = 0.01
MASS = MU * LINK


def links_xml(n: int, *, joint: str, geom: str = 'contype="0" conaffinity="0"', axis: str = "1 0 0") -> str:
    """n nested link bodies ``link0`` … along ``axis``, each a dumbbell of mass MASS and length LINK."""
    inertia = MASS * LINK**2 / 4
    along = np.array([float(c) for c in axis.split()])
    end = " ".join(f"{c * LINK:g}" for c in along)
    centre = " ".join(f"{c * LINK / 2:g}" for c in along)
    # axial inertia small but positive, transverse m l²/4 (the dumbbell), in the body frame
    diag = [inertia] * 3
    diag[int(np.argmax(np.abs(along)))] = inertia * 1e-3
    bodies = "".join(
        f'<body name="link{i}" pos="{"0 0 0" if i == 0 else end}"><joint name="j{i}" {joint}/>'
        f'<inertial pos="{centre}" mass="{MASS}" diaginertia="{diag[0]:g} {diag[1]:g} {diag[2]:g}"/>'
        f'<geom type="capsule" fromto="0 0 0 {end}" size="0.002" mass="0" {geom}/>'
        for i in range(n)
    )
    return bodies + "</body>" * n


def kink_xml(n: int = 120, dt: float = 5e-5, joint: str = 'type="hinge" axis="0 0 1"') -> str:
    """The kink model: driven end on two slides, anchored far end (see the module docstring)."""
    return f"""
<mujoco model="kink">
  <option timestep="{dt}" gravity="0 0 0" integrator="Euler" solver="Newton" tolerance="1e-12"
          iterations="100"><flag energy="enable"/></option>
  <worldbody>
    <body name="driver">
      <joint name="drive_x" type="slide" axis="1 0 0"/>
      <joint name="drive_y" type="slide" axis="0 1 0" armature="1e4"/>
      <inertial pos="0 0 0" mass="{MASS / 2}" diaginertia="1e-10 1e-10 1e-10"/>
      {links_xml(n, joint=joint)}
    </body>
  </worldbody>
  <equality>
    <connect name="anchor" body1="link{n - 1}" anchor="{LINK} 0 0" solref="{4 * dt} 1"
             solimp="0.99 0.999 0.001"/>
  </equality>
</mujoco>"""


def ideal_kink(sigma0: float, u: float, mu: float = MU) -> dict[str, float]:
    """Steady kink with the end pulled by sigma0 along −x and moved at u: T = sigma0/cos θ,
    c = sqrt(T/mu), u = c sin θ (fixed point in θ)."""
    theta = 0.0
    for _ in range(100):
        theta = np.arcsin(u / np.sqrt(sigma0 / np.cos(theta) / mu))
    tension = sigma0 / np.cos(theta)
    return {"theta": theta, "tension": tension, "kink_speed": float(np.sqrt(tension / mu))}


def corner_track(s: np.ndarray, X: np.ndarray, skip_end: int = 2, skip_kink: int = 6) -> np.ndarray:
    """s0 per frame: where a line fitted to the moving segment meets the rest line y = 0.

    The moving segment runs from ``skip_end`` nodes past the driven end to
    ``skip_kink`` nodes before the node of largest (5-node mean) turning angle;
    a point x on the rest line is the material point s = L − (x_anchor − x).
    Frames with fewer than 3 nodes to fit take that node's s.
    """
    n = X.shape[1]
    links = np.diff(X, axis=1)
    links /= np.linalg.norm(links, axis=2, keepdims=True)
    turn = np.arccos(np.clip(np.einsum("mic,mic->mi", links[:, :-1], links[:, 1:]), -1, 1))
    padded = np.pad(turn, ((0, 0), (2, 2)))
    smooth = np.lib.stride_tricks.sliding_window_view(padded, 5, axis=1).mean(axis=2)
    rough = 1 + np.argmax(smooth, axis=1)
    nodes = np.arange(n)
    w = ((nodes >= skip_end) & (nodes <= rough[:, None] - skip_kink)).astype(float)
    x, y = X[..., 0], X[..., 1]
    S, Sx, Sy = w.sum(1), (w * x).sum(1), (w * y).sum(1)
    Sxx, Sxy = (w * x * x).sum(1), (w * x * y).sum(1)
    ok = S >= 3
    S = np.where(ok, S, 1.0)
    slope = (S * Sxy - Sx * Sy) / np.where(ok, S * Sxx - Sx**2, 1.0)
    x_corner = -(Sy - slope * Sx) / S / np.where(ok, slope, 1.0)
    return np.where(ok, s[-1] - (X[:, -1, 0] - x_corner), s[rough])


@dataclass
class Run:
    """A recorded run: the field document and the simulator's own numbers, per frame."""

    tree: dict[str, Any]
    recorder: ChainRecorder
    #: per frame: data.energy (potential, kinetic)
    energy: np.ndarray
    #: per frame: the chain's kinetic energy from MuJoCo's energy, less what is not the chain
    chain_kinetic: np.ndarray
    #: anything else the scenario reports (anchor force, clean frames, ideal values …)
    info: dict[str, Any] = field(default_factory=dict)


@functools.cache
def kink_run(
    n: int = 120,
    dt: float = 5e-5,
    frame: float = 0.0009,
    t_end: float = 0.33,
    sigma0: float = 1.2,
    u: float = 0.5,
    ramp: float = 0.002,
) -> Run:
    """The kink scenario, recorded every ``frame`` seconds from t = 0 (a few seconds of CPU)."""
    model = mujoco.MjModel.from_xml_string(kink_xml(n, dt))
    data = mujoco.MjData(model)
    x, y = model.joint("drive_x").dofadr[0], model.joint("drive_y").dofadr[0]
    driver = model.body("driver").id
    data.qfrc_applied[x] = -sigma0
    for _ in range(round(0.01 / dt)):  # settle under the pull
        mujoco.mj_step(model, data)
    data.time = 0.0
    # the y slide carries its armature and everything on it: a force M a gives it the ramp
    inertia_y = model.dof_armature[y] + model.body_subtreemass[driver]
    recorder = ChainRecorder(model, "link*")
    energy, chain_kinetic, anchor, pull, end_velocity = [], [], [], [], []

    def keep() -> None:
        recorder.record(data)
        d = recorder.frame_data
        energy.append(d.energy.copy())
        slides = d.qvel[[x, y]]
        armature = 0.5 * (model.dof_armature[[x, y]] * slides**2).sum()
        chain_kinetic.append(d.energy[1] - armature - 0.5 * model.body_mass[driver] * (slides**2).sum())
        anchor.append(d.efc_force[:3].copy())
        pull.append(-d.qfrc_applied[x])
        end_velocity.append(slides.copy())

    keep()
    every = round(frame / dt)
    for k in range(round(t_end / dt)):
        tau = data.time
        ramping = tau < ramp
        data.qfrc_applied[y] = inertia_y * u / ramp * (1 - np.cos(2 * np.pi * tau / ramp)) if ramping else 0.0
        mujoco.mj_step(model, data)
        if (k + 1) % every == 0:
            keep()

    tree = recorder.document(name="MuJoCo kink into a resting chain")
    f = tree["fields"]
    s0 = corner_track(f["s"], f["X"])
    tree["track"] = {"s0": s0}
    L = f["s"][-1]
    clean = np.flatnonzero((f["t"] >= 2 * ramp) & (s0 >= 15 * LINK) & (s0 <= L - 15 * LINK))
    first, last = int(clean[0]), int(clean[-1])
    t_clean, s0_clean = f["t"][first : last + 1], s0[first : last + 1]
    speed = np.polyfit(t_clean, s0_clean, 1)[0]
    # tension more than 10 links from s0 (and 5 from the driven end), over the clean frames
    ss = f["s_sigma"][None, :]
    near = s0[first : last + 1, None]
    sigma = f["sigma"][first : last + 1]
    far = (ss < near - 10 * LINK) & (ss > 5 * LINK)
    moving = sigma[far].mean()
    resting = sigma[ss > near + 10 * LINK].mean()
    # the same in each frame (the tension rings in time): NaN while the kink is too near the start
    with np.errstate(invalid="ignore"):
        moving_frames = np.full(f["t"].shape, np.nan)
        moving_frames[first : last + 1] = np.where(far, sigma, 0.0).sum(axis=1) / far.sum(axis=1)
    info = {
        "sigma0": sigma0,
        "u": u,
        "ideal": ideal_kink(sigma0, u),
        "clean": (first, last),
        "kink_speed": float(speed),
        "tension_moving": float(moving),
        "tension_moving_frames": moving_frames,
        "tension_resting": float(resting),
        "anchor_force": np.array(anchor),
        "pull": np.array(pull),
        "end_velocity": np.array(end_velocity),
    }
    return Run(tree, recorder, np.array(energy), np.array(chain_kinetic), info)


def kinetic_energy(tree: dict[str, Any]) -> np.ndarray:
    """½ ∫ mu |X_t|² ds per frame from a recorded chain: each link's mass split between its two nodes
    (exact for dumbbell links)."""
    f = tree["fields"]
    h = np.diff(f["s"])
    v2 = np.sum(f["X_t"] ** 2, axis=2)
    return 0.25 * tree["params"]["mu"] * np.sum(h * (v2[:, :-1] + v2[:, 1:]), axis=1)


def landing_xml(n: int = 100, dt: float = 1e-4, radius: float = 0.002, gap: float = 0.0005) -> str:
    """The landing model: a vertical chain (s = 0 at the top) above a frictional plane."""
    geom = 'contype="1" conaffinity="0" friction="1" solref="0.002 1"'
    links = links_xml(n, joint='type="hinge" axis="0 1 0"', geom=geom, axis="0 0 -1")
    # the top link also slides in x and z: the chain is free in its plane
    top = '<joint name="j0" type="hinge" axis="0 1 0"/>'
    slides = '<joint name="x" type="slide" axis="1 0 0"/><joint name="z" type="slide" axis="0 0 1"/>'
    links = links.replace(top, slides + top, 1)
    return f"""
<mujoco model="landing">
  <option timestep="{dt}" gravity="0 0 0" integrator="Euler" solver="Newton" tolerance="1e-10"
          iterations="50" cone="elliptic"><flag energy="enable"/></option>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1" contype="0" conaffinity="1" friction="1"
          solref="0.002 1"/>
    <body name="top" pos="0 0 {n * LINK + radius + gap}">{links}</body>
  </worldbody>
</mujoco>"""


@functools.cache
def landing_run(
    n: int = 100,
    v: float = 2.0,
    dt: float = 1e-4,
    frame: float = 0.001,
    zigzag: float = 0.05,
    radius: float = 0.002,
) -> Run:
    """The landing scenario: the chain falls at v, every link tilted by ±zigzag (a straight chain
    would land as a rigid strut and bounce), recorded every ``frame`` until 3/4 of it has landed.

    The track is where the falling part's line reaches the contact height (the capsules' radius):
    s0 = z(top) − radius; the pile, s > s0, is declared a reservoir.
    """
    model = mujoco.MjModel.from_xml_string(landing_xml(n, dt, radius))
    data = mujoco.MjData(model)
    data.qvel[model.joint("z").dofadr[0]] = -v
    # link directions alternate ±zigzag about the vertical: hinge angles zigzag, −2 zigzag, 2 zigzag, …
    angles = np.where(np.arange(1, n) % 2, 2 * zigzag, -2 * zigzag)
    angles[0] = zigzag
    data.qpos[model.jnt_qposadr[[model.joint(f"j{i}").id for i in range(1, n)]]] = angles
    recorder = ChainRecorder(model, "link*")
    energy, chain_kinetic = [], []

    def keep() -> None:
        recorder.record(data)
        d = recorder.frame_data
        energy.append(d.energy.copy())
        chain_kinetic.append(d.energy[1])

    keep()
    every = round(frame / dt)
    for k in range(round(0.75 * n * LINK / v / dt)):
        mujoco.mj_step(model, data)
        if (k + 1) % every == 0:
            keep()
    tree = recorder.document(name="MuJoCo chain landing on a plane")
    s0 = tree["fields"]["X"][:, 0, 2] - radius
    tree["track"] = {"s0": s0}
    tree["plus"] = {"reservoir": True}
    info = {"v": v, "zigzag": zigzag}
    return Run(tree, recorder, np.array(energy), np.array(chain_kinetic), info)
