"""PyElastica recorder: a Cosserat rod as an elastica's field document (docs/reference/spec.md §2.3, §6.2).

>>> import elastica as ea
>>> from jumpcheck.adapters.elastica import FieldCallback, RodRecord
>>> record = RodRecord()
>>> simulator.collect_diagnostics(rod).using(FieldCallback, step_skip=200, record=record)  # doctest: +SKIP
>>> simulator.finalize()                                                                     # doctest: +SKIP
>>> ea.integrate(ea.PositionVerlet(), simulator, final_time, total_steps)                    # doctest: +SKIP
>>> record.save("rod.npz")                                                                   # doctest: +SKIP

PyElastica builds the callback itself (from the class and its arguments), so
the frames go into a :class:`RodRecord` the script keeps; the callback's own
``document()``/``save()`` give the same. Per kept step:

- ``fields.X``, ``fields.X_t``: the nodes' ``position_collection`` and
  ``velocity_collection`` (3 × (n+1) in PyElastica, (n+1) × 3 here);
- ``fields.s``: the nodes' arc length in the rest state, the cumulative
  ``rest_lengths`` (s is a material coordinate; a stretched rod is longer);
- ``fields.sigma`` at ``fields.s_sigma`` (the elements' rest midpoints);
- ``params``: ``mu = density · volume / rest_lengths`` (ρA), and for the
  elastica ``B`` (the bending stiffness EI: ``bend_matrix[0, 0]``) and ``M``
  (the rotary inertia per length ρI: ``mass_second_moment_of_inertia[0, 0] /
  rest_lengths``), each one value for the rod;
- ``recorder``: what the document was recorded from, and that a Cosserat rod
  is extensible and shearable: its largest stretch ``|dilatation − 1|`` and
  shear over the record; and how far the internal couple (``B κ`` of the
  directors) is from ``B X_s × X_ss`` of the recorded midline
  (``max_couple_mismatch``, ``rms_couple_mismatch``, relative to the largest
  couple: the shear's gradient). The field document has no couple field: for
  the Kirchhoff rod the couple is ``B X_s × X_ss``, which extraction takes
  from ``fields.X`` (momentumjumpelasticatorque); ``RodRecord.couples`` keeps
  the directors' couple per frame.

The internal force and couple are evaluated at the recorded state itself, with
PyElastica's constitutive laws (:func:`internal_force`: ``n = Qᵀ S (σ_strain −
σ_rest) / dilatation``, and the couple's curvature ``κ`` from consecutive
directors as in ``_compute_bending_twist_strains``): so positions, velocities
and forces belong to one instant, and the frame at t = 0, before PyElastica
has evaluated any force, carries the rod's pre-stress (a rod whose rest lengths
differ from its lengths is recorded under that tension, not at 0).

An elastica's internal force is ``F = M X_tts − B X_sss + sigma X_s`` (docs/reference/spec.md
§2.3, momentumjumpelastica), and ``sigma`` is the inextensibility multiplier,
not the axial force: with ``X_s·X_sss = −κ²`` and ``X_s·X_tts = −|X_ts|²``,
``F·X_s = sigma + Bκ² − M|X_ts|²``, so the recorded ``sigma`` is the rod's
axial force ``n·X_s`` less ``Bκ²`` plus ``M|X_ts|²`` (``|X_ts|²`` from the
elements' angular velocity about their normals, ``ω1² + ω2²``). ``body="string"``
records the string's document instead (``sigma`` the axial force, no B or M).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ._frames import Frames

try:
    from elastica._rotations import _inv_rotate
    from elastica.callback_functions import CallBackBaseClass
except ImportError as err:  # pragma: no cover - exercised only without the extra
    raise ImportError('the PyElastica recorder needs pyelastica: pip install "jumpcheck[elastica]"') from err

#: elements whose masses per rest length (or stiffnesses) differ by more than this are not one body
MU_RTOL = 1e-9
BODIES = ("elastica", "string")


def internal_force(rod: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(n, tangents, strain)`` at the rod's current state: the internal force of each element in
    the lab frame (e × 3), its unit tangent, and the shear/stretch strain σ − σ_rest (3 × e, the
    material frame), with PyElastica's law ``n = Qᵀ S (σ − σ_rest) / dilatation`` (as
    ``_compute_internal_shear_stretch_stresses_from_model`` and ``_compute_internal_forces``)."""
    X = np.asarray(rod.position_collection, dtype=float)
    Q = np.asarray(rod.director_collection, dtype=float)
    dx = np.diff(X, axis=1)
    lengths = np.linalg.norm(dx, axis=0)
    tangents = dx / lengths
    dilatation = lengths / np.asarray(rod.rest_lengths, dtype=float)
    strain = dilatation * np.einsum("jie,ie->je", Q, tangents)
    strain[2] -= 1.0
    strain -= np.asarray(rod.rest_sigma, dtype=float)
    stress = np.einsum("ije,je->ie", np.asarray(rod.shear_matrix, dtype=float), strain)
    n = np.einsum("jie,je->ei", Q, stress) / dilatation[:, None]
    return n, tangents.T, strain


def axial_force(rod: Any) -> np.ndarray:
    """The tension of each element at the rod's current state: ``n · tangent``."""
    n, tangents, _ = internal_force(rod)
    axial: np.ndarray = np.einsum("ei,ei->e", n, tangents)
    return axial


def curvature(rod: Any) -> np.ndarray:
    """The curvature vector κ at the voronoi points (3 × (e − 1), material frame), from
    consecutive directors as PyElastica's ``_compute_bending_twist_strains``."""
    Q = np.ascontiguousarray(rod.director_collection, dtype=float)
    kappa: np.ndarray = _inv_rotate(Q) / np.asarray(rod.rest_voronoi_lengths, dtype=float)
    return kappa


def midline_curvature(rod: Any) -> np.ndarray:
    """The curvature vector of the midline X at the voronoi points (lab frame, (e − 1) × 3), per
    rest length: the turning angle of consecutive element tangents about their common normal, over
    ``rest_voronoi_lengths`` — the ``X_s × X_ss`` the elastica sees in the node positions alone."""
    X = np.asarray(rod.position_collection, dtype=float)
    dx = np.diff(X, axis=1)
    t = (dx / np.linalg.norm(dx, axis=0)).T
    cross = np.cross(t[:-1], t[1:])
    sin = np.linalg.norm(cross, axis=1)
    angle = np.arctan2(sin, np.einsum("vi,vi->v", t[:-1], t[1:]))
    per_sin = np.divide(angle, sin, out=np.ones_like(angle), where=sin > 0)
    kappa: np.ndarray = cross * (per_sin / np.asarray(rod.rest_voronoi_lengths, dtype=float))[:, None]
    return kappa


def _one(values: np.ndarray, what: str, field: str, keyword: str) -> float:
    values = np.asarray(values, dtype=float)
    if values.max() - values.min() > MU_RTOL * abs(values).max():
        raise JumpcheckError(
            f"the rod's {what} varies ({values.min():.6g} … {values.max():.6g}): an elastica has one; "
            f"give RodRecord({keyword}=...)",
            field=field,
        )
    return float(values.ravel()[0])


def mass_per_length(rod: Any) -> float:
    """ρA of the rod at rest (one value, or JumpcheckError naming ``params.mu``)."""
    per_element = np.broadcast_to(rod.density * rod.volume / rod.rest_lengths, rod.rest_lengths.shape)
    return _one(per_element, "mass per length", "params.mu", "mu")


def bending_stiffness(rod: Any) -> float:
    """EI of the rod (``bend_matrix[0, 0] = bend_matrix[1, 1]`` at every voronoi point)."""
    bend = np.asarray(rod.bend_matrix, dtype=float)
    return _one(np.concatenate([bend[0, 0], bend[1, 1]]), "bending stiffness", "params.B", "B")


def rotary_inertia(rod: Any) -> float:
    """ρI per length (``mass_second_moment_of_inertia[0, 0] / rest_lengths``, both axes)."""
    J = np.asarray(rod.mass_second_moment_of_inertia, dtype=float)
    rest = np.asarray(rod.rest_lengths, dtype=float)
    return _one(np.concatenate([J[0, 0] / rest, J[1, 1] / rest]), "rotary inertia", "params.M", "M")


def _at_elements(voronoi: np.ndarray) -> np.ndarray:
    """Values at the e − 1 voronoi points, at the e elements: the mean of the two neighbours (the end
    elements take their one neighbour's)."""
    if voronoi.size == 0:
        return np.zeros(1)
    return np.concatenate([voronoi[:1], 0.5 * (voronoi[1:] + voronoi[:-1]), voronoi[-1:]])


class RodRecord(Frames):
    """The frames of one Cosserat rod, filled by :class:`FieldCallback` (or by :meth:`add`).

    ``body``: ``"elastica"`` (default: B, M and the multiplier sigma) or ``"string"`` (the axial
    force as sigma). The grid (s from the rest lengths), mu, B and M are read from the rod at the
    first frame; ``mu``, ``B``, ``M`` set them instead.
    """

    def __init__(
        self,
        mu: float | None = None,
        *,
        body: str = "elastica",
        B: float | None = None,
        M: float | None = None,
    ) -> None:
        super().__init__(np.zeros(0), np.zeros(0), np.nan)
        if body not in BODIES:
            raise JumpcheckError(f"must be 'elastica' or 'string', got {body!r}", field="body")
        for name, value, sign in (("mu", mu, "positive"), ("B", B, "nonnegative"), ("M", M, "nonnegative")):
            ok = value is None or (np.isfinite(value) and (value > 0 if sign == "positive" else value >= 0))
            if not ok:
                raise JumpcheckError(f"must be a {sign} number, got {value!r}", field=f"params.{name}")
        self.body = body
        self._given = {"mu": mu, "B": B, "M": M}
        self.B = self.M = np.nan
        #: per frame: the internal couple at the voronoi points, lab frame ((e − 1) × 3)
        self.couples: list[np.ndarray] = []
        self._stretch = self._shear = 0.0
        #: |couple − B X_s × X_ss| over the record: its largest value and sum of squares (with their
        #: count), and the largest |couple|
        self._couple_gap = self._couple_sq = self._couple_max = 0.0
        self._couple_count = 0

    def add(self, rod: Any, time: float) -> None:
        """Record ``rod`` at ``time``."""
        if self.n_frames == 0:
            rest = np.asarray(rod.rest_lengths, dtype=float)
            self.s = np.concatenate([[0.0], np.cumsum(rest)])
            self.s_sigma = self.s[:-1] + 0.5 * rest
            given = self._given
            self.mu = float(given["mu"]) if given["mu"] is not None else mass_per_length(rod)
            if self.body == "elastica":
                if np.abs(np.asarray(rod.rest_kappa)[:2]).max(initial=0.0) > 0:
                    raise JumpcheckError(
                        "the rod is naturally curved (rest_kappa ≠ 0): an elastica is naturally straight",
                        field="rest_kappa",
                    )
                self.B = float(given["B"]) if given["B"] is not None else bending_stiffness(rod)
                self.M = float(given["M"]) if given["M"] is not None else rotary_inertia(rod)
        X = np.asarray(rod.position_collection).T
        if X.shape[0] != self.s.shape[0]:
            raise JumpcheckError(
                f"has {X.shape[0]} nodes, but the first frame had {self.s.shape[0]}: one record per rod",
                field="fields.X",
            )
        if not np.isfinite(X).all():
            raise JumpcheckError(
                f"the rod's positions are not finite at t = {time!r} (a diverged run?)", field="fields.X"
            )
        n, tangents, strain = internal_force(rod)
        sigma = np.einsum("ei,ei->e", n, tangents)
        self._stretch = max(self._stretch, float(np.abs(strain[2] + np.asarray(rod.rest_sigma)[2]).max()))
        self._shear = max(self._shear, float(np.abs(strain[:2]).max()))
        if self.body == "elastica":
            kappa = curvature(rod)
            Q = np.asarray(rod.director_collection, dtype=float)
            # the couple B κ at the voronoi points, in the lab frame (the frame of the element before)
            couple = np.einsum("jiv,jv->vi", Q[..., :-1], self.B * kappa)
            self.couples.append(couple)
            gap = np.linalg.norm(couple - self.B * midline_curvature(rod), axis=1)
            self._couple_gap = max(self._couple_gap, float(gap.max(initial=0.0)))
            self._couple_sq += float(np.sum(gap**2))
            self._couple_count += gap.size
            self._couple_max = max(self._couple_max, float(np.linalg.norm(couple, axis=1).max(initial=0.0)))
            bending = self.B * _at_elements(kappa[0] ** 2 + kappa[1] ** 2)
            omega = np.asarray(rod.omega_collection, dtype=float)
            sigma = sigma - bending + self.M * (omega[0] ** 2 + omega[1] ** 2)
        self.append(time, X, np.asarray(rod.velocity_collection).T, sigma)

    def document(self, **extra: Any) -> dict[str, Any]:
        """The field-document tree of the frames so far (see :meth:`Frames.document`): an
        elastica's (params mu, M, B) unless the record was made with ``body="string"``."""
        tree = super().document(**extra)
        tree["recorder"] = {
            "simulator": "PyElastica",
            "body": self.body,
            "extensible": True,
            "max_stretch": self._stretch,
            "max_shear": self._shear,
            "note": "a Cosserat rod is extensible and shearable: |X_s| = dilatation; "
            + (
                "sigma = n·X_s − Bκ² + M|X_ts|² (the elastica's multiplier)"
                if self.body == "elastica"
                else "sigma = n·X_s (the axial force)"
            ),
        }
        if self.body == "elastica":
            tree["body"] = "elastica"
            tree["params"] = {"mu": self.mu, "M": self.M, "B": self.B}
            scale = self._couple_max if self._couple_max > 0 else 1.0
            rms = np.sqrt(self._couple_sq / max(self._couple_count, 1))
            tree["recorder"]["max_couple_mismatch"] = self._couple_gap / scale
            tree["recorder"]["rms_couple_mismatch"] = float(rms) / scale
            tree["recorder"]["note"] += (
                "; the internal couple is B κ (the Kirchhoff rod's): it is B X_s × X_ss of the recorded X "
                "up to the shear's gradient (couple_mismatch: the directors' curvature against the "
                "midline's, relative to the largest couple), so it is no field of its own (it is kept on "
                "RodRecord.couples)"
            )
        return tree


class FieldCallback(CallBackBaseClass[Any]):
    """Record a rod every ``step_skip`` steps into ``record`` (a :class:`RodRecord`; a new one by
    default, reachable as ``.record``), for ``simulator.collect_diagnostics(rod).using(...)``."""

    def __init__(self, step_skip: int = 1, record: RodRecord | None = None) -> None:
        super().__init__()
        # a caller's value is checked, whatever its annotation says
        if not isinstance(step_skip, (int, np.integer)) or isinstance(step_skip, bool) or step_skip < 1:  # type: ignore[redundant-expr]
            raise JumpcheckError(f"must be a positive integer, got {step_skip!r}", field="step_skip")
        self.step_skip = int(step_skip)
        self.record = record if record is not None else RodRecord()

    def make_callback(self, system: Any, time: float, current_step: int) -> None:
        """Called by PyElastica after every step (and once at t = 0): keep every ``step_skip``-th."""
        if current_step % self.step_skip == 0:
            self.record.add(system, time)

    def document(self, **extra: Any) -> dict[str, Any]:
        """The field-document tree of the frames recorded so far (see :meth:`Frames.document`)."""
        return self.record.document(**extra)

    def save(self, path: str | os.PathLike[str], **extra: Any) -> None:
        """Write :meth:`document` to ``path`` (NPZ for ``.npz``, JSON otherwise)."""
        self.record.save(path, **extra)


__all__ = [
    "BODIES",
    "MU_RTOL",
    "FieldCallback",
    "RodRecord",
    "axial_force",
    "bending_stiffness",
    "curvature",
    "internal_force",
    "mass_per_length",
    "rotary_inertia",
]
