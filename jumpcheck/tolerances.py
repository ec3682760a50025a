"""Tolerances: the defaults, and how layers of settings combine (docs/reference/spec.md §5).

A check passes when ``|r| <= atol + rtol * scale`` for every sample. Settings
come in layers, command line > the file's ``tolerance`` block > configuration
> defaults; a per-check value beats a global one from any layer. A check with
a default of its own (:data:`CHECK_DEFAULTS`) takes it where no layer gives a
value: a global ``--rtol`` sets it too (docs/reference/spec.md §9: tolerances apply to every
check alike, record checks included).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

RTOL = 1e-9
ATOL = 1e-12
#: the default rtol of measured data (a document extracted from fields, docs/reference/spec.md §9), on the
#: physical scale of each supply and on the terms' scale of every other check
MEASURED_RTOL = 0.05
#: a declared supply's tolerance is never below the rounding of the terms its value is summed
#: from: ``ROUNDING`` times the sum of their norms (docs/reference/spec.md §5), added to the physical scale's
#: share
ROUNDING = 64 * 2.220446049250313e-16

#: input validation of sheet frames: ``|X_1 × X_2| > RANK_RTOL · |X_1| |X_2|``
RANK_RTOL = 1e-9
#: input validation of 2×2 tensors: ``|s^12 - s^21| <= SYMMETRY_RTOL · |s|``
SYMMETRY_RTOL = 1e-9
#: input validation of correlation matrices: symmetric, unit diagonal, |entries| <= 1 and no
#: eigenvalue below 0, each to within this
CORRELATION_ATOL = 1e-9

#: bulk_momentum (jumpcheck.record_checks): the bulk imbalance over a fit window, as a force, within 5 %
#: of the jump's forces. Discrete chains that solve their equations stay within 2.5 % wherever the
#: imbalance is resolved (outside its band: 8 simulated kinks, 4 Cayley chains but for one frame of
#: start-up ringing the time fits do not follow, at 17 %; MuJoCo 3e-5); fields that do not solve
#: them (the manufactured fold, peel and Cayley fields) reach 8.5-38 %. docs/explanation/extraction.md
#: gives the figures.
BULK_MOMENTUM_RTOL = 0.05

#: checks whose tolerance is not the global one by default: check id -> (rtol, atol)
CHECK_DEFAULTS: dict[str, tuple[float, float]] = {"bulk_momentum": (BULK_MOMENTUM_RTOL, ATOL)}

#: on extracted data, a residual is "within its uncertainty" when ``|r| <= COVERAGE · δ``;
#: δ is a one-standard-deviation-like estimate, so the band is 3δ
COVERAGE = 3.0


@dataclass(frozen=True)
class ToleranceLayer:
    """One layer of settings; ``None`` leaves the value to the layer below."""

    rtol: float | None = None
    atol: float | None = None
    checks: Mapping[str, tuple[float | None, float | None]] = field(default_factory=dict)

    @classmethod
    def from_model(cls, model: Any) -> ToleranceLayer:
        """From a document's ``tolerance`` block (or ``None``)."""
        if model is None:
            return cls()
        return cls(model.rtol, model.atol, {k: (v.rtol, v.atol) for k, v in model.checks.items()})


@dataclass(frozen=True)
class Tolerances:
    """Resolved settings: layers, highest precedence first; and a layer that may only tighten
    what the others give (a document's own ``tolerance`` block under ``--strict``)."""

    layers: tuple[ToleranceLayer, ...] = ()
    tightening: ToleranceLayer | None = None
    #: check id -> (rtol, atol), as resolved (a case asks for each check's several times)
    _resolved: dict[str, tuple[float, float]] = field(default_factory=dict, compare=False, repr=False)

    def then(self, lower: ToleranceLayer) -> Tolerances:
        """These settings with ``lower`` beneath them."""
        return Tolerances((*self.layers, lower), self.tightening)

    def for_check(self, check_id: str) -> tuple[float, float]:
        """``(rtol, atol)`` for ``check_id``."""
        known = self._resolved.get(check_id)
        if known is None:
            known = self._resolved[check_id] = self._for_check(check_id)
        return known

    def _for_check(self, check_id: str) -> tuple[float, float]:
        rtol, atol = self._pick(check_id, 0, RTOL), self._pick(check_id, 1, ATOL)
        if self.tightening is not None:
            own = Tolerances((self.tightening,))
            rtol, atol = min(rtol, own._pick(check_id, 0, rtol)), min(atol, own._pick(check_id, 1, atol))
        return rtol, atol

    def _pick(self, check_id: str, which: int, default: float) -> float:
        for layer in self.layers:
            per = layer.checks.get(check_id)
            own = None if per is None else per[which]
            if own is not None:
                return own
        for layer in self.layers:
            value = (layer.rtol, layer.atol)[which]
            if value is not None:
                return value
        if check_id in CHECK_DEFAULTS:
            return CHECK_DEFAULTS[check_id][which]
        return default


__all__ = [
    "ATOL",
    "BULK_MOMENTUM_RTOL",
    "CHECK_DEFAULTS",
    "CORRELATION_ATOL",
    "COVERAGE",
    "MEASURED_RTOL",
    "RANK_RTOL",
    "ROUNDING",
    "RTOL",
    "SYMMETRY_RTOL",
    "ToleranceLayer",
    "Tolerances",
]
