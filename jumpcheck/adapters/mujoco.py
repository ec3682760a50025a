"""MuJoCo recorder: a chain of rigid bodies as a string's field document (docs/reference/spec.md §6.2).

>>> import mujoco
>>> from jumpcheck.adapters.mujoco import ChainRecorder
>>> recorder = ChainRecorder(model, bodies="link*")        # doctest: +SKIP
>>> for step in range(n_steps):                           # doctest: +SKIP
...     mujoco.mj_step(model, data)
...     if step % 20 == 0:
...         recorder.record(data)
>>> recorder.save("fields.npz")                           # doctest: +SKIP

The chain is a list of bodies, each the child of the one before (a kinematic
tree from the root of the chain towards its tip), each with its joint at its
own origin. Body ``b[i]`` is link ``i``: it runs from its origin (node ``i``)
to the origin of ``b[i+1]`` (node ``i+1``); the last link ends at the point
``end`` (a site on the last body), or, for a uniform chain, at the last body's
offset repeated once more. So a chain of n links has n + 1 nodes:

- ``fields.s``: arc length at the nodes, the cumulative link lengths from 0;
- ``fields.X``, ``fields.X_t``: position and velocity of the nodes (the
  material points at the joints), from ``xpos``/``xmat`` and the bodies'
  spatial velocities ``cvel``;
- ``fields.sigma`` at ``fields.s_sigma`` (the link midpoints): the tension of
  each link at its centre. At the near end of link i the force on it from its
  parent is ``F = cfrc_int[b[i], 3:]`` (after :func:`mujoco.mj_rnePostConstraint`;
  the last three components of a "c-frame" spatial force are the force in
  world axes, whatever the reference point), and a string pulls the part
  beyond a point back with ``-sigma X_s``, so the axial force there is
  ``-F·X_s``. At the far end the force from the next link is
  ``-cfrc_int[b[i+1], 3:]``; at the last link's far end it is the external
  force on the last body, ``cfrc_ext[b[-1], 3:]``, taken as acting at its tip.
  The forces that hold the chain are taken where they act (:func:`held`):
  contacts, ``connect`` and ``weld`` equalities; one on the near half of its
  link adds to the near end's force, one on the far half to the far end's (a
  root link held at its origin by a ``connect`` carries the full load, not
  half of it). Joint limits and joint forces act through the joints and are
  in ``cfrc_int``; applied body forces (``xfrc_applied``) stay with the far
  end of the last link and are split evenly on other links. The
  tension at the centre is the mean of the two plus the centrifugal part
  ``J |ω × X_s|²``: each half of a link spinning at ω pulls on the other with
  ω² times the first moment J of its mass about the centre. The link's mass
  is taken as two equal point masses at ±d from its centre along it, with
  ``m d² = I⊥`` (its inertia about a transverse axis through the centre of
  mass), so ``J = ½ √(m I⊥)``: exact for a beaded chain (mass lumped at the
  joints, d = l/2, where sigma is the tension of the massless rod between the
  beads); for a uniform rod (d = l/√12) J is 15 % above the rod's own m l/8,
  an error in a term that is itself of order m ω² l;
- ``params.mu``: the links' mass over their length (they must agree, or give
  ``mu``).

Each frame is evaluated on a private ``MjData``: the state and inputs of the
caller's ``data`` are copied (``mj_getState``/``mj_setState``,
``mjSTATE_INTEGRATION``), then ``mj_forward`` and ``mj_rnePostConstraint`` are
run, so positions, velocities and forces belong to one instant, ``data.time``
(after ``mj_step`` the derived fields of ``data`` still belong to the start of
the step), and the simulation itself is left untouched.
"""

from __future__ import annotations

import fnmatch
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ._frames import Frames

try:
    import mujoco
except ImportError as err:  # pragma: no cover - exercised only without the extra
    raise ImportError('the MuJoCo recorder needs mujoco: pip install "jumpcheck[mujoco]"') from err

#: links whose masses per length differ by more than this are not one string
MU_RTOL = 1e-9

_ANGULAR = {int(mujoco.mjtJoint.mjJNT_BALL), int(mujoco.mjtJoint.mjJNT_HINGE)}
_CONNECT, _WELD = int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)
_SITE = int(mujoco.mjtObj.mjOBJ_SITE)


def _name(model: Any, body: int) -> str:
    return model.body(body).name or f"#{body}"


def body_ids(model: Any, bodies: str | Sequence[str | int]) -> np.ndarray:
    """Body ids of ``bodies``: a glob pattern over body names (ids in tree order), or a list
    of names or ids in the order given."""
    if isinstance(bodies, str):
        names = [model.body(i).name for i in range(model.nbody)]
        ids = [i for i in range(1, model.nbody) if fnmatch.fnmatchcase(names[i], bodies)]
        if not ids:
            raise JumpcheckError(f"no body name matches {bodies!r}", field="bodies")
        return np.array(ids)
    ids = []
    for item in bodies:
        if isinstance(item, str):
            try:
                ids.append(model.body(item).id)
            except KeyError:
                raise JumpcheckError(f"the model has no body named {item!r}", field="bodies") from None
        elif not isinstance(item, bool) and isinstance(item, (int, np.integer)):
            if not 1 <= item < model.nbody:
                raise JumpcheckError(
                    f"body id {item} is not a body of the model (1 … {model.nbody - 1})", field="bodies"
                )
            ids.append(int(item))
        else:
            raise JumpcheckError(f"expected body names or ids, got {item!r}", field="bodies")
    if not ids:
        raise JumpcheckError("no body given", field="bodies")
    return np.array(ids)


class ChainRecorder(Frames):
    """Record a chain of MuJoCo bodies, one kept frame at a time, as a string's field document.

    ``bodies``: a glob pattern over body names (``"link*"``: the matching bodies in
    id order, which is tree order), or a list of body names or ids, ordered from
    the root of the chain towards its tip. ``end``: a site (name or id) on the
    last body at the free end of the last link; without it the last link is
    taken to repeat the last body's offset from its parent (exact for a chain
    of identical links). ``mu``: the mass per length, instead of the links'
    own mass over length.
    """

    def __init__(
        self,
        model: Any,
        bodies: str | Sequence[str | int],
        *,
        end: str | int | None = None,
        mu: float | None = None,
    ) -> None:
        ids = body_ids(model, bodies)
        _check_chain(model, ids)
        end_local = _end_offset(model, ids, end)
        offsets = np.vstack([model.body_pos[ids[1:]], end_local[None, :]])
        lengths = np.linalg.norm(offsets, axis=1)
        if not (lengths > 0).all():
            link = int(np.flatnonzero(lengths <= 0)[0])
            raise JumpcheckError(f"link {link} ({_name(model, ids[link])!r}) has zero length", field="bodies")
        s = np.concatenate([[0.0], np.cumsum(lengths)])
        super().__init__(s, s[:-1] + 0.5 * lengths, _mass_per_length(model, ids, lengths, mu))
        self.model = model
        #: the chain's body ids, root first
        self.ids = ids
        #: the link lengths
        self.lengths = lengths
        self._end_local = end_local
        self._roots = model.body_rootid[ids]
        self._J = _half_moment(model, ids, offsets / lengths[:, None])
        #: link index of each body of the model (-1: not a link)
        self._link_of = np.full(model.nbody, -1)
        self._link_of[ids] = np.arange(ids.size)
        self._scratch = mujoco.MjData(model)
        self._spec = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        self._state = np.empty(mujoco.mj_stateSize(model, self._spec))

    @property
    def frame_data(self) -> Any:
        """The recorder's own MjData at the last recorded frame (``mj_forward`` and
        ``mj_rnePostConstraint`` done): any other output of the simulator at the same instant."""
        return self._scratch

    def record(self, data: Any) -> None:
        """Record the current instant of ``data`` (call after ``mj_step``, once per kept frame)."""
        if data.qpos.shape[0] != self.model.nq or data.qvel.shape[0] != self.model.nv:
            raise JumpcheckError("belongs to another model (its qpos/qvel sizes differ)", field="data")
        mujoco.mj_getState(self.model, data, self._state, self._spec)
        mujoco.mj_setState(self.model, self._scratch, self._state, self._spec)
        self._evaluate()

    def _evaluate(self) -> None:
        """Forward dynamics and body forces of the scratch data's state, appended as a frame."""
        d = self._scratch
        mujoco.mj_forward(self.model, d)
        mujoco.mj_rnePostConstraint(self.model, d)
        self.append(d.time, *self.frame(d))

    def frame(self, d: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(X, X_t, sigma)`` of a data on which ``mj_forward`` and ``mj_rnePostConstraint`` ran."""
        ids = self.ids
        origin = d.xpos[ids]
        tip = origin[-1] + d.xmat[ids[-1]].reshape(3, 3) @ self._end_local
        X = np.vstack([origin, tip])
        # c-frame spatial velocity [ω, v] about subtree_com of the tree root: p moves at v + ω × (p - c)
        omega, v = d.cvel[ids, :3], d.cvel[ids, 3:]
        com = d.subtree_com[self._roots]
        owner = np.append(np.arange(ids.size), ids.size - 1)
        X_t = v[owner] + np.cross(omega[owner], X - com[owner])
        X_s = np.diff(X, axis=0) / self.lengths[:, None]
        near = d.cfrc_int[ids, 3:]
        # the forces that hold the chain where they act: each on the half of its link it acts on
        link, force, point = held(self.model, d)
        mine = self._link_of[link]
        ours = mine >= 0
        mine, force, point = mine[ours], force[ours], point[ours]
        along = np.einsum("kc,kc->k", point - X[mine], X_s[mine]) / self.lengths[mine]
        halves = np.zeros_like(near)  # Σ on the near half − Σ on the far half
        np.add.at(halves, mine, np.sign(0.5 - along)[:, None] * force)
        located = np.zeros_like(near)
        np.add.at(located, mine, force)
        # what cfrc_ext has besides them (applied forces): on the last link at its tip, as before
        rest = d.cfrc_ext[ids[-1], 3:] - located[-1]
        far = np.vstack([near[1:], -rest])
        spin = np.cross(omega, X_s)
        axial = np.einsum("ic,ic->i", near + far + halves, X_s)
        sigma = -0.5 * axial + self._J * np.einsum("ic,ic->i", spin, spin)
        return X, X_t, sigma


def held(model: Any, d: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The point forces of the constraints that hold bodies, as ``mj_rnePostConstraint`` adds them
    to ``cfrc_ext``: ``(body, force, point)`` per force (world frame). Contacts (``mj_contactForce``
    at the contact point: the force of geom1 on geom2, and its opposite), ``connect`` and ``weld``
    equalities (``efc_force`` on body1 at its anchor, its opposite on body2 at its own). Joint
    limits, joint equalities and applied joint forces act through the joints: they are in
    ``cfrc_int``."""
    bodies, forces, points = [], [], []
    frame = np.empty(6)
    for i in range(d.ncon):
        contact = d.contact[i]
        if contact.efc_address < 0 or contact.geom[0] < 0 or contact.geom[1] < 0:
            continue  # excluded, or a flex's contact
        mujoco.mj_contactForce(model, d, i, frame)
        f = contact.frame.reshape(3, 3).T @ frame[:3]
        b1, b2 = model.geom_bodyid[contact.geom]
        bodies += [b1, b2]
        forces += [-f, f]
        points += [contact.pos.copy(), contact.pos.copy()]
    rows = np.flatnonzero(d.efc_type == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY))
    seen = set()
    for row in rows:
        eq = int(d.efc_id[row])
        kind = model.eq_type[eq]
        if eq in seen or kind not in (_CONNECT, _WELD):
            continue
        seen.add(eq)
        f = d.efc_force[row : row + 3].copy()
        data = model.eq_data[eq]
        for which, sign in ((0, 1.0), (1, -1.0)):
            obj = (model.eq_obj1id, model.eq_obj2id)[which][eq]
            if model.eq_objtype[eq] == _SITE:
                body, point = model.site_bodyid[obj], d.site_xpos[obj].copy()
            else:
                # connect: anchor of body1 in data[0:3], of body2 in data[3:6]; weld: the reverse
                local = data[3 * (which if kind == _CONNECT else 1 - which) :][:3]
                body, point = obj, d.xpos[obj] + d.xmat[obj].reshape(3, 3) @ local
            bodies.append(body)
            forces.append(sign * f)
            points.append(point)
    if not bodies:
        return np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros((0, 3))
    return np.array(bodies, dtype=int), np.array(forces), np.array(points)


def _check_chain(model: Any, ids: np.ndarray) -> None:
    """Each body the child of the one before, with its ball or hinge joints at its origin."""
    if np.unique(ids).size != ids.size:
        raise JumpcheckError("a body is listed twice", field="bodies")
    parents = model.body_parentid[ids[1:]]
    wrong = np.flatnonzero(parents != ids[:-1])
    if wrong.size:
        i = int(wrong[0])
        raise JumpcheckError(
            f"{_name(model, ids[i + 1])!r} is not a child of {_name(model, ids[i])!r}: list the bodies "
            "from the root of the chain towards its tip",
            field="bodies",
        )
    angular = np.isin(model.jnt_type, list(_ANGULAR)) & np.isin(model.jnt_bodyid, ids)
    off = np.flatnonzero(angular & (np.linalg.norm(model.jnt_pos, axis=1) > 0))
    if off.size:
        joint = int(off[0])
        raise JumpcheckError(
            f"joint {model.joint(joint).name or joint!r} of {_name(model, model.jnt_bodyid[joint])!r} is "
            "not at the body's origin: the nodes are taken at the body origins",
            field="bodies",
        )


def _half_moment(model: Any, ids: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """J = ½ √(m I⊥) per link: the first moment of half its mass about its centre, for two equal
    point masses that give its transverse inertia I⊥ (the mean over the two axes normal to the link)."""
    rot = _rotations(model.body_iquat[ids])
    # inertia tensor in the body frame: R diag(I) Rᵀ; moment about the link axis e: eᵀ I e
    tensor = np.einsum("bij,bj,bkj->bik", rot, model.body_inertia[ids], rot)
    about_axis = np.einsum("bi,bij,bj->b", axis, tensor, axis)
    transverse = 0.5 * (np.trace(tensor, axis1=1, axis2=2) - about_axis)
    half: np.ndarray = 0.5 * np.sqrt(model.body_mass[ids] * np.maximum(transverse, 0.0))
    return half


def _rotations(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices (k, 3, 3) of unit quaternions (k, 4), MuJoCo's (w, x, y, z) order."""
    w, x, y, z = (quat / np.linalg.norm(quat, axis=1, keepdims=True)).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def _end_offset(model: Any, ids: np.ndarray, end: str | int | None) -> np.ndarray:
    """The free end of the last link, in the last body's frame."""
    if end is not None:
        try:
            site = model.site(end)
        except (KeyError, IndexError):
            raise JumpcheckError(f"the model has no site {end!r}", field="end") from None
        if model.site_bodyid[site.id] != ids[-1]:
            raise JumpcheckError(
                f"site {end!r} is not on the last body {_name(model, ids[-1])!r}", field="end"
            )
        return np.array(model.site_pos[site.id], dtype=float)
    if ids.size < 2:
        raise JumpcheckError("a chain of one body needs end= (a site at the free end)", field="end")
    pos, quat = model.body_pos[ids[1:]], model.body_quat[ids[1:]]
    uniform = np.allclose(pos, pos[-1], rtol=1e-12, atol=0) and np.allclose(quat, [1, 0, 0, 0], atol=1e-12)
    if not uniform:
        raise JumpcheckError(
            "the links differ, so the last link's length is unknown: give end= (a site at its free end)",
            field="end",
        )
    return np.array(pos[-1], dtype=float)


def _mass_per_length(model: Any, ids: np.ndarray, lengths: np.ndarray, mu: float | None) -> float:
    if mu is not None:
        if not np.isfinite(mu) or mu <= 0:
            raise JumpcheckError(f"must be a positive number, got {mu!r}", field="params.mu")
        return float(mu)
    per_link = model.body_mass[ids] / lengths
    if not (per_link > 0).all():
        raise JumpcheckError("a link has no mass: give mu=", field="params.mu")
    if per_link.max() - per_link.min() > MU_RTOL * per_link.max():
        raise JumpcheckError(
            f"the links' masses per length differ ({per_link.min():.6g} … {per_link.max():.6g}): a string "
            "has one mu; give mu= to choose it",
            field="params.mu",
        )
    # one mu: the chain's mass over its length (the links' common value when they agree exactly)
    same = (per_link == per_link[0]).all()
    return float(per_link[0] if same else model.body_mass[ids].sum() / lengths.sum())


def load_model(path: str | os.PathLike[str]) -> Any:
    """An MjModel from an MJCF/URDF file (or a compiled ``.mjb``), errors as JumpcheckError."""
    source = os.fspath(path)
    try:
        if source.lower().endswith(".mjb"):
            return mujoco.MjModel.from_binary_path(source)
        return mujoco.MjModel.from_xml_path(source)
    except ValueError as err:
        raise JumpcheckError(str(err).strip().splitlines()[0], source=source) from None


def _states(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """The saved rollout's arrays, read by the hardened NPZ reader (no pickles, each member's
    declared size checked before it is inflated, within the default limits)."""
    import stat

    from ..containers.npz import read_arrays

    source = os.fspath(path)
    try:
        if not stat.S_ISREG(os.stat(source).st_mode):
            raise JumpcheckError("is not a regular file (a FIFO, a socket or a device)", source=source)
    except OSError as err:
        raise JumpcheckError(f"cannot read the states: {err.strerror or err}", source=source) from None
    return read_arrays(source)


def _rows(array: np.ndarray, width: int, what: str, field: str) -> np.ndarray:
    """A (rows × width) float array from a rollout output of one trajectory."""
    array = np.asarray(array, dtype=float)
    if array.ndim == 3:
        if array.shape[0] != 1:
            raise JumpcheckError(
                f"holds {array.shape[0]} trajectories: save one (state[i]) per file", field=field
            )
        array = array[0]
    if array.ndim != 2 or array.shape[1] != width:
        raise JumpcheckError(f"has shape {array.shape}, expected rows of {width} ({what})", field=field)
    if not np.isfinite(array).all():
        raise JumpcheckError("has NaN or infinite entries (a diverged run?)", field=field)
    return array


def replay(
    model_path: str | os.PathLike[str],
    states_path: str | os.PathLike[str],
    bodies: str | Sequence[str | int],
    *,
    end: str | int | None = None,
    mu: float | None = None,
) -> dict[str, Any]:
    """The field document of a saved ``mujoco.rollout`` run, replayed through the model.

    ``states_path`` is an NPZ with ``state``: the full physics states
    (``mjSTATE_FULLPHYSICS``, as ``mujoco.rollout.rollout`` returns them;
    ``nstep × nstate``, or ``1 × nstep × nstate``), one frame each. Forces
    depend on the inputs too: ``control`` (rows as ``rollout``'s control, one
    per state or one for all) with ``control_spec`` (an ``mjtState`` bit mask,
    default ``mjSTATE_CTRL``) gives them; row k of ``control`` is applied with
    state k (the inputs of the step that reached it, as :meth:`ChainRecorder.record`
    sees them after ``mj_step``). Without ``control`` the inputs are zero.
    Each frame: ``mj_setState``, ``mj_forward``, ``mj_rnePostConstraint``.
    """
    model = load_model(model_path)
    source = os.fspath(states_path)
    arrays = _states(source)
    key: str | None = next((k for k in ("state", "states") if k in arrays), None)
    if key is None and len(arrays) == 1:
        key = next(iter(arrays))
    if key is None:
        raise JumpcheckError(
            f"no 'state' array (found {', '.join(sorted(arrays)) or 'none'})", source=source, field="state"
        )
    physics = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
    try:
        state = _rows(arrays[key], mujoco.mj_stateSize(model, physics), "mjSTATE_FULLPHYSICS", key)
        control, spec = None, int(mujoco.mjtState.mjSTATE_CTRL)
        if "control_spec" in arrays:
            spec = int(np.asarray(arrays["control_spec"]).reshape(()))
        if "control" in arrays:
            control = _rows(arrays["control"], mujoco.mj_stateSize(model, spec), "control_spec", "control")
            if control.shape[0] not in (1, state.shape[0]):
                raise JumpcheckError(
                    f"has {control.shape[0]} rows: give one, or one per state ({state.shape[0]})",
                    field="control",
                )
        recorder = ChainRecorder(model, bodies, end=end, mu=mu)
        d = recorder._scratch
        for k, row in enumerate(state):
            mujoco.mj_setState(model, d, row, physics)
            if control is not None:
                mujoco.mj_setState(model, d, control[min(k, control.shape[0] - 1)], spec)
            try:
                recorder._evaluate()
            except JumpcheckError as err:
                raise JumpcheckError(
                    f"time does not increase at row {k} (a diverged rollout repeats its last state)",
                    field=key,
                ) from err
    except JumpcheckError as err:
        raise err.with_source(source) from None
    return recorder.document()


__all__ = [
    "MU_RTOL",
    "ChainRecorder",
    "body_ids",
    "held",
    "load_model",
    "replay",
]
