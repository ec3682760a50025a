"""Result objects: what was checked and what came out. They only record outcomes.

``Report.to_dict()`` is the JSON report of docs/reference/spec.md §7; renderers format these
objects and nothing else.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from . import _presenter
from ._version import __version__

REPORT_FORMAT = 1

EXIT_OK, EXIT_FAIL, EXIT_INPUT, EXIT_INCONCLUSIVE = 0, 1, 2, 3
#: the supplies that depend on the case's agent: their report names it (docs/reference/spec.md §7)
AGENT_SUPPLIES = ("A", "G")


class Status(StrEnum):
    """A verdict; the values are docs/reference/spec.md §7's strings."""

    PASS = "pass"
    FAIL = "fail"
    #: does not apply (the verdict's reason says why)
    NA = "n/a"
    #: extracted data: the residual lies within its uncertainty, which exceeds the tolerance
    INCONCLUSIVE = "inconclusive"

    @property
    def passed(self) -> bool:
        return self in (Status.PASS, Status.NA)

    @property
    def exit_code(self) -> int:
        """What this status of a case contributes to the exit code (docs/reference/spec.md §8)."""
        return _EXIT[self]


_EXIT = {
    Status.PASS: EXIT_OK,
    Status.NA: EXIT_OK,
    Status.FAIL: EXIT_FAIL,
    Status.INCONCLUSIVE: EXIT_INCONCLUSIVE,
}
_SEVERITY = {EXIT_OK: 0, EXIT_INCONCLUSIVE: 1, EXIT_FAIL: 2, EXIT_INPUT: 3}


def worst_exit(codes: list[int]) -> int:
    """The worst of several exit codes: 2 > 1 > 3 > 0."""
    return max(codes, key=_SEVERITY.__getitem__, default=EXIT_OK)


def plain(value: Any) -> Any:
    """A JSON-ready copy: arrays and numpy scalars become lists and numbers, recursively."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def worst_at(sample: int | None, coordinate: tuple[str, np.ndarray] | None) -> dict[str, float] | None:
    """``{"t": 0.35}``: the coordinate (time, or l along a sheet's line) of a sample, if known."""
    if sample is None or coordinate is None:
        return None
    name, values = coordinate
    values = np.asarray(values)
    if values.ndim != 1 or not values.size:
        return None
    return {name: float(values[min(sample, values.size - 1)])}


def _html(report: Report) -> str:
    """The report as an HTML ``<div>`` for notebooks (the page of ``--format html`` without its
    ``<head>``)."""
    return _presenter.show(report, "html")


def _rendered(report: Report, fmt: str) -> str:
    """``report`` as ``jumpcheck validate`` prints it in format ``fmt``. The renderers build on
    this module, so it does not import them: :mod:`jumpcheck._presenter` calls the presenter
    the package installs (:func:`jumpcheck.render.present`)."""
    return _presenter.show(report, fmt)


@dataclass(frozen=True)
class CheckVerdict:
    """One check of one case."""

    id: str
    equation: str
    status: Status
    rtol: float
    atol: float
    max_residual: float | None = None
    max_scaled_residual: float | None = None
    worst_sample: int | None = None
    reason: str | None = None
    #: largest uncertainty of the residual (extracted data only)
    max_uncertainty: float | None = None
    #: per-sample scaled residuals (with per_sample)
    values: np.ndarray | None = None
    #: measured data (docs/reference/spec.md §9): the tolerance, the error parts and the equivalence verdict's
    #: bounds of a record comparison (tau, tau_pass, tau_fail, u_stat, u_sys, scale, deviation),
    #: and the per-frame counts (frames_beyond, frames_expected, p_value, ...)
    measurement: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))  # a status may be given by its value

    @property
    def passed(self) -> bool:
        return self.status.passed

    @property
    def applicable(self) -> bool:
        return self.status != Status.NA

    def to_dict(
        self, per_sample: bool = False, coordinate: tuple[str, np.ndarray] | None = None
    ) -> dict[str, Any]:
        out: dict[str, Any] = {
            "id": self.id,
            "equation": self.equation,
            "status": self.status.value,
            "passed": self.passed,
            "applicable": self.applicable,
            "max_residual": self.max_residual,
            "max_scaled_residual": self.max_scaled_residual,
            "worst_sample": self.worst_sample,
            "rtol": self.rtol,
            "atol": self.atol,
        }
        where = worst_at(self.worst_sample, coordinate) if self.applicable else None
        if where is not None:
            out["worst_at"] = where
        if self.reason is not None:
            out["reason"] = self.reason
        if self.max_uncertainty is not None:
            out["max_uncertainty"] = self.max_uncertainty
        if self.measurement is not None:
            out.update(plain(self.measurement))
        if per_sample and self.values is not None:
            out["values"] = plain(self.values)
        return out


@dataclass(frozen=True)
class SupplyStats:
    """Summary of one supply over the samples where it is defined."""

    name: str
    mean: Any
    min: Any
    max: Any
    n_defined: int
    values: np.ndarray | None = None
    #: mask of defined samples, for supplies such as G that are not defined everywhere
    defined: np.ndarray | None = None
    #: largest uncertainty (extracted data only)
    uncertainty: Any = None
    #: per-sample uncertainties (extracted data, with per_sample)
    uncertainty_values: np.ndarray | None = None
    #: records (extracted data): the standard error of the mean from batch means, the number of
    #: independent samples the record is worth, and the number of batches
    stderr: Any = None
    n_eff: Any = None
    batches: int | None = None
    #: measured data (docs/reference/spec.md §9): the systematic part of the record mean's uncertainty (the
    #: mean per-frame δ, not divided by √n, and for P and E the bulk imbalance); ``u`` combines it with
    #: the statistical part ``stderr`` in quadrature
    u_sys: Any = None

    @property
    def u(self) -> Any:
        """``√(stderr² + u_sys²)`` component-wise (None unless both are known)."""
        if self.u_sys is None or self.stderr is None:
            return None
        return np.sqrt(np.square(self.stderr) + np.square(self.u_sys))

    def to_dict(self, per_sample: bool = False, agent: str | None = None) -> dict[str, Any]:
        out: dict[str, Any] = {
            "mean": plain(self.mean),
            "min": plain(self.min),
            "max": plain(self.max),
        }
        if agent is not None:
            out["agent"] = agent
        if self.defined is not None:
            out["n_defined"] = self.n_defined
        if self.uncertainty is not None:
            out["uncertainty"] = plain(self.uncertainty)
        if self.batches is not None:
            out["stderr"] = plain(self.stderr)
            out["n_eff"] = plain(self.n_eff)
            out["batches"] = self.batches
        if self.u_sys is not None:
            out["u_stat"] = plain(self.stderr)
            out["u_sys"] = plain(self.u_sys)
            out["u"] = plain(self.u)
        if per_sample and self.values is not None:
            values = self.values.tolist()
            if self.defined is not None:
                values = [v if d else None for v, d in zip(values, self.defined.tolist(), strict=True)]
            out["values"] = values
            if self.uncertainty_values is not None:
                out["uncertainty_values"] = plain(self.uncertainty_values)
        return out


@dataclass(frozen=True)
class InvarianceVerdict:
    """Galilean or rotation invariance of the inferred supplies (docs/reference/spec.md §4)."""

    kind: str
    passed: bool
    max_change: dict[str, float]
    boosts: list[list[float]] | None = None
    W_shift_error: float | None = None
    rotation: list[list[float]] | None = None
    reason: str | None = None
    #: how many samples were evaluated (the rotation check samples long records)
    n_samples: int | None = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"passed": self.passed, "max_change": dict(self.max_change)}
        if self.n_samples is not None:
            out["n_samples"] = self.n_samples
        if self.boosts is not None:
            out["boosts"] = self.boosts
            out["W_shift_error"] = self.W_shift_error
        if self.rotation is not None:
            out["rotation"] = self.rotation
        if self.reason is not None:
            out["reason"] = self.reason
        return out


@dataclass(frozen=True)
class CaseReport:
    """Everything about one case (one document)."""

    source: str
    name: str
    body: str
    n_samples: int
    checks: list[CheckVerdict]
    supplies: dict[str, SupplyStats]
    invariance: dict[str, InvarianceVerdict]
    declared: dict[str, Any] | None = None
    #: how the jump states were obtained from raw fields (extracted data only)
    extraction: dict[str, Any] | None = None
    #: per-sample coordinate (t for strings and elastica, l for sheets)
    coordinate: tuple[str, np.ndarray] | None = None
    #: integrals along the line (sheets with jump.l): ∫ P dS, ∫ E dS and the length ∫ dS
    totals: dict[str, Any] | None = None
    #: a sheet tip's arms that report on themselves: ``arms.NAME.line``, whether a line arm's
    #: supplies per length have a point limit (docs/reference/tips.md §3.4, §7)
    arms: dict[str, Any] | None = None
    #: who applies -P, for A and G: plus, minus, mean, discontinuity or velocity (docs/reference/spec.md §3)
    agent: str | None = None
    #: the document's units, per quantity (``system`` first when one is named); None: not given
    units: dict[str, str] | None = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks) and all(v.passed for v in self.invariance.values())

    @property
    def status(self) -> Status:
        """fail if a check or an invariance failed; else inconclusive if a check was; else pass."""
        failed = any(c.status == Status.FAIL for c in self.checks)
        if failed or not all(v.passed for v in self.invariance.values()):
            return Status.FAIL
        if any(c.status == Status.INCONCLUSIVE for c in self.checks):
            return Status.INCONCLUSIVE
        return Status.PASS

    @property
    def exit_code(self) -> int:
        return self.status.exit_code

    @property
    def checked(self) -> bool:
        """Whether anything was checked: an applicable check, or an invariance verdict."""
        return bool(self.invariance) or any(c.applicable for c in self.checks)

    def _agent_of(self, supply: str) -> str | None:
        """The agent a supply depends on (A and G), else None."""
        return self.agent if supply in AGENT_SUPPLIES else None

    def __str__(self) -> str:
        """This case as the text report shows it."""
        return _rendered(Report([self]), "text")

    def _repr_html_(self) -> str:
        return _html(Report([self]))

    def frame_of(self, sample: int | None) -> int | None:
        """The frame of the fields a sample of extracted data came from
        (``extraction.frame_index``), else None."""
        index = (self.extraction or {}).get("frame_index") if isinstance(self.extraction, dict) else None
        if sample is None or not isinstance(index, list) or not 0 <= sample < len(index):
            return None
        frame = index[sample]
        return int(frame) if isinstance(frame, (int, np.integer)) else None

    def check(self, check_id: str) -> CheckVerdict:
        """The verdict of ``check_id`` (KeyError if it was not run)."""
        for c in self.checks:
            if c.id == check_id:
                return c
        raise KeyError(check_id)

    def _check_dict(self, c: CheckVerdict, per_sample: bool) -> dict[str, Any]:
        out = c.to_dict(per_sample, self.coordinate)
        frame = self.frame_of(c.worst_sample) if c.applicable else None
        if frame is not None:
            out["worst_frame"] = frame
        return out

    def to_dict(self, per_sample: bool = False) -> dict[str, Any]:
        out: dict[str, Any] = {
            "source": self.source,
            "name": self.name,
            "body": self.body,
            "n_samples": self.n_samples,
            "passed": self.passed,
            "status": self.status.value,
            "checks": [self._check_dict(c, per_sample) for c in self.checks],
            "supplies": {k: v.to_dict(per_sample, self._agent_of(k)) for k, v in self.supplies.items()},
            "invariance": {k: v.to_dict() for k, v in self.invariance.items()},
        }
        out["declared"] = self.declared if self.declared is not None else {"supplies": []}
        if self.extraction is not None:
            out["extraction"] = self.extraction
        if self.totals is not None:
            out["totals"] = {k: plain(v) for k, v in self.totals.items()}
        if self.arms is not None:
            out["arms"] = plain(self.arms)
        if self.units is not None:
            out["units"] = dict(self.units)
        return out


@dataclass(frozen=True)
class InputError:
    """A file that could not be checked (bad input): exit code 2."""

    source: str
    message: str

    def to_dict(self) -> dict[str, str]:
        return {"source": self.source, "message": self.message}


@dataclass(frozen=True, slots=True)
class RenderedCase:
    """A case's part of a report, rendered where the case was checked (a worker process of
    ``-j``), with what the run's outcome needs of it: a worker sends this back instead of the
    :class:`CaseReport`, which costs far more to pickle and unpickle."""

    source: str
    status: Status
    #: :attr:`CaseReport.checked`
    checked: bool
    #: the case's part of the report in the run's format (:meth:`jumpcheck.render.PartsRenderer.part`)
    text: str

    @property
    def passed(self) -> bool:
        """:attr:`CaseReport.passed`: no check failed or was inconclusive, every invariance held."""
        return self.status == Status.PASS

    @property
    def exit_code(self) -> int:
        return self.status.exit_code


class _Outcome:
    """What a run's cases and errors decide: whether it passed, its exit code."""

    cases: Sequence[CaseReport | RenderedCase]
    errors: list[InputError]
    configuration: str | None

    @property
    def passed(self) -> bool:
        return not self.errors and all(c.passed for c in self.cases)

    @property
    def checked_nothing(self) -> bool:
        """Cases were read but nothing was checked (every check skipped or not applicable): a
        run that cannot fail is an input error (exit 2), not a pass."""
        return bool(self.cases) and not any(c.checked for c in self.cases)

    @property
    def exit_code(self) -> int:
        codes = [c.exit_code for c in self.cases] + [EXIT_INPUT] * (bool(self.errors) or self.checked_nothing)
        return worst_exit(codes)

    def skeleton(self) -> dict[str, Any]:
        """The JSON report (docs/reference/spec.md §7) with its ``cases`` left empty."""
        return {
            "tool": "jumpcheck",
            "version": __version__,
            "report_format": REPORT_FORMAT,
            "passed": self.passed,
            "cases": [],
            "errors": [e.to_dict() for e in self.errors],
            "configuration": self.configuration,
        }


@dataclass(frozen=True)
class RenderedReport(_Outcome):
    """A run's report whose cases were rendered by the worker processes that checked them
    (``jumpcheck validate -j`` in a format of parts): the renderer writes it out byte for byte
    as it writes the :class:`Report` of the same run."""

    cases: list[RenderedCase] = field(default_factory=list)
    errors: list[InputError] = field(default_factory=list)
    #: the configuration file that applied
    configuration: str | None = None


@dataclass(frozen=True)
class Report(_Outcome):
    """The outcome of a run over one or more files."""

    cases: list[CaseReport] = field(default_factory=list)
    errors: list[InputError] = field(default_factory=list)
    #: the configuration file that applied (the command line's; None: none, as in the library)
    configuration: str | None = None

    def __add__(self, other: Report) -> Report:
        configuration = self.configuration or other.configuration
        return Report(self.cases + other.cases, self.errors + other.errors, configuration)

    def __str__(self) -> str:
        """The text report, as ``jumpcheck validate`` prints it."""
        return _rendered(self, "text")

    def _repr_html_(self) -> str:
        """The report as a notebook shows it."""
        return _html(self)

    def to_dict(self, per_sample: bool = False) -> dict[str, Any]:
        out = self.skeleton()
        out["cases"] = [c.to_dict(per_sample) for c in self.cases]
        return out


__all__ = [
    "AGENT_SUPPLIES",
    "EXIT_FAIL",
    "EXIT_INCONCLUSIVE",
    "EXIT_INPUT",
    "EXIT_OK",
    "REPORT_FORMAT",
    "CaseReport",
    "CheckVerdict",
    "InputError",
    "InvarianceVerdict",
    "RenderedCase",
    "RenderedReport",
    "Report",
    "Status",
    "SupplyStats",
    "plain",
    "worst_at",
    "worst_exit",
]
