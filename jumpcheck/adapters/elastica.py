"""PyElastica recorder: a Cosserat rod as a string's field document (SPEC §6.2).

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
- ``fields.sigma`` at ``fields.s_sigma`` (the elements' rest midpoints): the
  axial force of each element. PyElastica's ``internal_stress`` is the
  shear/stretch force S(σ_strain − σ_rest) in the material frame (rows
  d1, d2, d3 of ``director_collection``); the force in the lab frame is
  ``Qᵀ internal_stress / dilatation`` (the cross section shrinks as the element
  stretches, see ``_compute_internal_forces``), and its component along the
  element's tangent is the tension;
- ``params.mu``: ``density · volume / rest_lengths`` (ρA at rest), one value
  for the rod.

The stress, dilatation and tangents are those of PyElastica's last force
evaluation: with ``PositionVerlet`` that is half a step before the positions
and velocities the callback sees (an O(dt) lag). The document is a string's:
bending and shear stiffness are not in it, so it describes rods whose bending
is negligible at the scale of the fit windows.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ._frames import Frames

try:
    from elastica import CallBackBaseClass
except ImportError as err:  # pragma: no cover - exercised only without the extra
    raise ImportError('the PyElastica recorder needs pyelastica: pip install "jumpcheck[elastica]"') from err

#: elements whose masses per rest length differ by more than this are not one string
MU_RTOL = 1e-9


def axial_force(rod) -> np.ndarray:
    """The tension of each element: ``(Qᵀ internal_stress / dilatation) · tangent``."""
    lab = np.einsum("jie,je->ie", rod.director_collection, rod.internal_stress) / rod.dilatation
    return np.einsum("ie,ie->e", lab, rod.tangents)


def mass_per_length(rod) -> float:
    """ρA of the rod at rest (one value, or JumpcheckError naming ``params.mu``)."""
    per_element = np.broadcast_to(rod.density * rod.volume / rod.rest_lengths, rod.rest_lengths.shape)
    if per_element.max() - per_element.min() > MU_RTOL * per_element.max():
        raise JumpcheckError(
            f"the rod's mass per length varies ({per_element.min():.6g} … {per_element.max():.6g}): "
            "a string has one mu; give RodRecord(mu=...)",
            field="params.mu",
        )
    return float(per_element[0])


class RodRecord(Frames):
    """The frames of one Cosserat rod, filled by :class:`FieldCallback` (or by :meth:`add`).

    The grid (s from the rest lengths) and mu are read from the rod at the
    first frame; ``mu`` sets the mass per length instead.
    """

    def __init__(self, mu: float | None = None) -> None:
        super().__init__(np.zeros(0), np.zeros(0), np.nan)
        if mu is not None and not (np.isfinite(mu) and mu > 0):
            raise JumpcheckError(f"must be a positive number, got {mu!r}", field="params.mu")
        self._mu_given = mu

    def add(self, rod, time: float) -> None:
        """Record ``rod`` at ``time``."""
        if self.n_frames == 0:
            rest = np.asarray(rod.rest_lengths, dtype=float)
            self.s = np.concatenate([[0.0], np.cumsum(rest)])
            self.s_sigma = self.s[:-1] + 0.5 * rest
            self.mu = float(self._mu_given) if self._mu_given is not None else mass_per_length(rod)
        X = np.asarray(rod.position_collection).T
        if X.shape[0] != self.s.shape[0]:
            raise JumpcheckError(
                f"has {X.shape[0]} nodes, but the first frame had {self.s.shape[0]}: one record per rod",
                field="fields.X",
            )
        if not np.isfinite(X).all():
            raise JumpcheckError(f"the rod's positions are not finite at t = {time!r} (a diverged run?)",
                                 field="fields.X")
        self.append(time, X, np.asarray(rod.velocity_collection).T, axial_force(rod))


class FieldCallback(CallBackBaseClass):
    """Record a rod every ``step_skip`` steps into ``record`` (a :class:`RodRecord`; a new one by
    default, reachable as ``.record``), for ``simulator.collect_diagnostics(rod).using(...)``."""

    def __init__(self, step_skip: int = 1, record: RodRecord | None = None) -> None:
        super().__init__()
        if not isinstance(step_skip, (int, np.integer)) or isinstance(step_skip, bool) or step_skip < 1:
            raise JumpcheckError(f"must be a positive integer, got {step_skip!r}", field="step_skip")
        self.step_skip = int(step_skip)
        self.record = record if record is not None else RodRecord()

    def make_callback(self, system, time, current_step: int) -> None:
        """Called by PyElastica after every step (and once at t = 0): keep every ``step_skip``-th."""
        if current_step % self.step_skip == 0:
            self.record.add(system, time)

    def document(self, **extra: Any) -> dict[str, Any]:
        """The field-document tree of the frames recorded so far (see :meth:`Frames.document`)."""
        return self.record.document(**extra)

    def save(self, path: str | os.PathLike[str], **extra: Any) -> None:
        """Write :meth:`document` to ``path`` (NPZ for ``.npz``, JSON otherwise)."""
        self.record.save(path, **extra)
