"""Record checks: what the fields the limits came from say about them (``CheckInfo.record``).

A jump document extracted from fields (:mod:`jumpcheck.extraction`) keeps its
extraction record, in memory or in the file ``jumpcheck extract`` writes. A
record check reads that record instead of running the body's kernels:
:func:`evaluate` gives, once per case, a :class:`RecordCheck` whose
:meth:`~RecordCheck.chunk` hands the engine residual components and their
uncertainties chunk by chunk, as a body's check does, so that tolerances,
``inconclusive`` and the report work as for every other check; or the reason
the check does not apply (a document that was not extracted).

**bulk_momentum** (string: bulkmomentum, ``mu X_tt - ∂s(sigma X_s) = 0``;
elastica: bulkmomentumelastica). The record gives, per fitted side and used
frame, the root-mean-square of the bulk residual over the nodes of the side's
tangent window (``residual``, a force per length), of the sum of the norms of
its terms (``scale``), of its uncertainty, and the window's reach from the
discontinuity (``length``). The check compares the imbalance over the window,
as a force, with the forces of the jump:

    r = residual · length,    scale = scale_P + scale · length,    δ = uncertainty · length,

with ``scale_P`` the momentum jump's own scale (docs/reference/spec.md §5: the norms of
``sigma X_s`` and ``mu s0_dot X_t`` on both sides, and of the elastica's
bending and rotary terms), one component per side. By the triangle
inequality ``|∫ r ds| ≤ length · rms|r|`` over the window: ``r`` bounds the
force that the balance of the window's material leaves unexplained, which is
what may enter the extrapolated limits (a window whose imbalance is a tenth
of the jump's forces cannot give P to better than about a tenth). Against
the residual's own terms instead, a side at rest and straight has nothing to
compare with: its terms vanish, and the ripples of a discrete chain that lie
below what the windows resolve leave it at 0.75 of their own scale (a MuJoCo
chain) while the imbalance is 10⁻⁵ of the jump's forces.

Frames without a residual (NaN: the window, moved past the nodes the
discontinuity sweeps during the time fits, runs off the body) count as
satisfied and are counted in the reason; so are windows that straddle a
second corner (``straddles``), whose limits extrapolate across another
discontinuity.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import JumpcheckError
from .kernels._jump import Jump

SIDES = ("plus", "minus")

#: the entries of a side's bulk_momentum record: numbers per frame (NaN or null where unavailable)
_NUMBERS = ("residual", "scale", "uncertainty", "length")


@dataclass(frozen=True)
class RecordCheck:
    """One record check of a case: per component (one per side), the residual, its own scale
    and its uncertainty per sample (n,), and what the reason says about the record."""

    residuals: list[np.ndarray]
    scales: list[np.ndarray]
    deltas: list[np.ndarray]
    #: added per chunk to each component's scale: the supply whose scale it is (None: nothing)
    supply_scale: str | None
    reason: str | None

    def chunk(
        self, start: int, stop: int, supplies: Mapping[str, Jump]
    ) -> tuple[list[Jump], list[np.ndarray]]:
        """The residual components and their uncertainties of samples ``start:stop``."""
        m = stop - start
        extra: np.ndarray | float = 0.0
        if self.supply_scale is not None:
            extra = np.broadcast_to(supplies[self.supply_scale].scale, (m,))
        parts = [
            Jump(r[start:stop], s[start:stop] + extra)
            for r, s in zip(self.residuals, self.scales, strict=True)
        ]
        return parts, [d[start:stop] for d in self.deltas]


def evaluate(check_id: str, document: Any, n: int) -> RecordCheck | str:
    """The record check ``check_id`` of a validated jump document of ``n`` samples, or the reason
    it does not apply; a malformed record is a JumpcheckError naming the entry."""
    extraction = getattr(document, "extraction", None)
    if extraction is None:
        return "not extracted from fields (no fit windows)"
    return RECORD_CHECKS[check_id](extraction, n)


def _numbers(value: Any, field: str, n: int) -> np.ndarray:
    """A record's column of ``n`` non-negative numbers, NaN where it gives null."""
    arr = np.asarray(value, dtype=object) if not isinstance(value, np.ndarray) else value
    if arr.dtype == object:
        kinds = set(map(type, arr.ravel().tolist()))
        if not kinds <= {int, float, type(None)}:
            raise JumpcheckError("expected numbers (or null where there is none)", field=field)
        arr = arr.astype(float)
    elif arr.dtype.kind not in "fiu":
        raise JumpcheckError(f"expected numbers, got an array of dtype {arr.dtype}", field=field)
    arr = np.asarray(arr, dtype=float)
    if arr.shape != (n,):
        raise JumpcheckError(f"expected one number per sample ({n}), got shape {arr.shape}", field=field)
    bad = np.flatnonzero(np.isinf(arr) | (arr < 0))
    if bad.size:
        raise JumpcheckError("expected a number >= 0 (or null)", field=field, index=(int(bad[0]),))
    return arr


def _flags(value: Any, field: str, n: int) -> np.ndarray:
    """A record's column of ``n`` booleans (0 and 1 as some containers store them)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "biu" or arr.shape != (n,) or not np.isin(arr, (0, 1)).all():
        raise JumpcheckError(f"expected one boolean per sample ({n})", field=field)
    return arr.astype(bool)


def _frames(mask: np.ndarray, frames: np.ndarray) -> str:
    """``frames 12-100`` (the first and last frame of a mask), by the record's frame index."""
    at = frames[mask]
    return f"frame {at[0]}" if at.size == 1 else f"frames {at[0]}-{at[-1]}"


def bulk_momentum(extraction: Mapping[str, Any], n: int) -> RecordCheck | str:
    """The bulk momentum balance over each fitted side's window (see the module docstring)."""
    where = "extraction.bulk_momentum"
    record = extraction.get("bulk_momentum")
    if record is None:
        return "the extraction record has no bulk_momentum (extract the fields again with this jumpcheck)"
    if not isinstance(record, Mapping) or not set(record) <= set(SIDES):
        raise JumpcheckError("expected an object with a plus and/or minus side", field=where)
    if not record:
        return "no side was fitted (a reservoir has no bulk residual)"
    index = extraction.get("frame_index")
    given = isinstance(index, (list, np.ndarray)) and np.size(index) == n
    frames = np.asarray(index) if given else np.arange(n)
    residuals, scales, deltas, notes, gaps = [], [], [], [], []
    for side in (s for s in SIDES if s in record):
        entry = record[side]
        if not isinstance(entry, Mapping):
            raise JumpcheckError("expected an object", field=f"{where}.{side}")
        if "length" not in entry:
            return "the record predates the windows' length (extract the fields again with this jumpcheck)"
        missing = [k for k in (*_NUMBERS, "straddles") if k not in entry]
        if missing:
            raise JumpcheckError(f"missing {', '.join(missing)}", field=f"{where}.{side}")
        residual, scale, delta, length = (_numbers(entry[k], f"{where}.{side}.{k}", n) for k in _NUMBERS)
        straddles = _flags(entry["straddles"], f"{where}.{side}.straddles", n)
        known = np.isfinite(residual) & np.isfinite(length) & np.isfinite(scale)
        residuals.append(np.where(known, residual * length, 0.0))
        scales.append(np.where(known, scale * length, 0.0))
        deltas.append(np.where(known & np.isfinite(delta), delta * length, 0.0))
        if straddles.any():
            notes.append(
                f"the {side} window holds a second corner in {int(straddles.sum())} of {n} frames "
                f"({_frames(straddles, frames)}): its limits extrapolate across another discontinuity; "
                "a shorter --window or --gap, or the adaptive choice, stops short of it"
            )
        gaps.append((side, int((~known).sum())))
    if all(count == n for _, count in gaps):
        return "no frame has a bulk residual: every window runs off the body"
    unknown = [f"{count} of {n} frames ({side})" for side, count in gaps if count]
    if unknown:
        notes.append(
            f"no residual in {', '.join(unknown)}: the window runs off the body or into a second corner"
        )
    return RecordCheck(residuals, scales, deltas, "P", "; ".join(notes) or None)


def bulk_force(document: Any, n: int) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]] | None:
    """Per fitted side and sample, the bulk imbalance over the fit window as a force
    (``residual · length``, 0 where a frame has none), its own scale (``scale · length``) and
    its uncertainty, or None when the extraction record has none. The imbalance bounds the
    force the windows' material leaves unexplained, which may enter the extrapolated limits:
    beyond what ``bulk_momentum`` accepts, it is a systematic part of P's uncertainty (docs/reference/spec.md
    §9)."""
    extraction = getattr(document, "extraction", None)
    if extraction is None:
        return None
    check = bulk_momentum(extraction, n)
    if isinstance(check, str):
        return None
    return check.residuals, check.scales, check.deltas


#: record check id -> how it is made from a document's extraction record
RECORD_CHECKS: dict[str, Callable[[Mapping[str, Any], int], RecordCheck | str]] = {
    "bulk_momentum": bulk_momentum,
}


__all__ = [
    "RECORD_CHECKS",
    "SIDES",
    "RecordCheck",
    "bulk_force",
    "bulk_momentum",
    "evaluate",
]
