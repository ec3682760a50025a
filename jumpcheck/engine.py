"""Evaluate a document: chunked kernels -> verdicts, supply statistics, invariance.

Samples are processed in chunks so that memory stays bounded for long
records; every statistic (max, argmax, min, mean) is exact across chunks, so
the report does not depend on the chunk size. Means are exactly rounded sums
of fixed blocks of samples (``_BLOCK``), whatever the chunking.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import invariance
from .bodies import Body
from .bodies._base import release, rows, take
from .extract import Settings as ExtractSettings
from .kernels._jump import Jump, deviation, magnitude
from .kernels.supplies import release_rate
from .report import CaseReport, CheckVerdict, SupplyStats, plain
from .tolerances import COVERAGE, ToleranceLayer, Tolerances
from .uncertainty import Propagation

_BLOCK = 1024
_OVERFLOW = "the residual is not finite: the inputs overflow float64"
_SUPPLY_ORDER = ["P", "R", "E", "W", "D", "G", "F_ext"]
DEFAULT_CHUNK = 16 * _BLOCK


@dataclass(frozen=True)
class Options:
    """How to check a case (everything the command line can set)."""

    #: tolerances from the command line (above the file's block)
    cli_tolerance: ToleranceLayer = field(default_factory=ToleranceLayer)
    #: tolerances from configuration (below the file's block)
    config_tolerance: ToleranceLayer = field(default_factory=ToleranceLayer)
    #: declared supplies from the command line (name -> value), overriding the file's
    expect: Mapping[str, np.ndarray] = field(default_factory=dict)
    #: declared supplies from configuration, which the file's override
    config_expect: Mapping[str, np.ndarray] = field(default_factory=dict)
    skip: frozenset[str] = frozenset()
    only: frozenset[str] = frozenset()
    boosts: tuple[tuple[float, float, float], ...] = ()
    per_sample: bool = False
    chunk_size: int = DEFAULT_CHUNK
    #: how to extract jump states from field documents (None: the body's defaults)
    extraction: ExtractSettings | None = None


class _CheckAccumulator:
    """Running max residual, max scaled residual and worst sample of one check.

    With uncertainties δ (extracted data) a sample is inconclusive when its
    band ``COVERAGE · δ`` exceeds the tolerance and the residual lies within
    the band; it fails only when the residual exceeds both the tolerance and
    the band; it passes when residual and band are both within the tolerance.
    """

    def __init__(self, rtol: float, atol: float, keep: bool):
        self.rtol, self.atol = rtol, atol
        self.max_r = 0.0
        self.max_scaled = 0.0
        self.worst_ratio = -1.0
        self.worst = 0
        self.max_u: float | None = None
        self.inconclusive = False
        self.nonfinite = False
        self.values: list[np.ndarray] | None = [] if keep else None

    def ratios(
        self, components: list[Jump], n: int, deltas: list[np.ndarray] | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r = np.zeros(n)
        scaled = np.zeros(n)
        ratio = np.zeros(n)
        for i, c in enumerate(components):
            rc = np.broadcast_to(magnitude(c.value), (n,))
            sc = np.broadcast_to(c.scale, (n,))
            bound = self.atol + self.rtol * sc
            if deltas is not None:
                band = COVERAGE * np.broadcast_to(deltas[i], (n,))
                self.inconclusive |= bool(((band > bound) & (rc <= band)).any())
                self.max_u = max(self.max_u or 0.0, float(deltas[i].max()))
                bound = np.maximum(bound, band)
            np.maximum(r, rc, out=r)
            np.maximum(scaled, np.divide(rc, sc, out=np.zeros(n), where=sc > 0), out=scaled)
            q = np.divide(rc, bound, out=np.where(rc > 0, np.inf, 0.0), where=bound > 0)
            # an overflowed residual or scale (inputs too large for float64) fails, never passes
            finite = np.isfinite(rc) & np.isfinite(sc)
            if not finite.all():
                self.nonfinite = True
                q = np.where(finite, q, np.inf)
                r = np.where(np.isfinite(r), r, np.inf)
            np.maximum(ratio, q, out=ratio)
        return r, scaled, ratio

    def add(
        self, offset: int, components: list[Jump], n: int, deltas: list[np.ndarray] | None = None
    ) -> None:
        r, scaled, ratio = self.ratios(components, n, deltas)
        self.max_r = max(self.max_r, float(r.max()))
        self.max_scaled = max(self.max_scaled, float(scaled.max()))
        i = int(np.argmax(ratio))
        if ratio[i] > self.worst_ratio:
            self.worst_ratio, self.worst = float(ratio[i]), offset + i
        if self.values is not None:
            self.values.append(scaled)

    @property
    def passed(self) -> bool:
        """No sample fails (each passes or is inconclusive)."""
        return self.worst_ratio <= 1.0

    @property
    def status(self) -> str:
        if not self.passed:
            return "fail"
        return "inconclusive" if self.inconclusive else "pass"

    def verdict(self, info, reason: str | None = None) -> CheckVerdict:
        return CheckVerdict(
            id=info.id,
            equation=info.equation,
            status=self.status,
            rtol=self.rtol,
            atol=self.atol,
            max_residual=self.max_r,
            max_scaled_residual=self.max_scaled,
            worst_sample=self.worst,
            reason=reason or (_OVERFLOW if self.nonfinite else None),
            max_uncertainty=self.max_u,
            values=np.concatenate(self.values) if self.values else None,
        )


def _block_sums(a: np.ndarray) -> np.ndarray:
    n = a.shape[0]
    full = n // _BLOCK * _BLOCK
    parts = [a[:full].reshape(-1, _BLOCK, *a.shape[1:]).sum(axis=1)]
    if full < n:
        parts.append(a[full:].sum(axis=0, keepdims=True))
    return np.concatenate(parts)


class _StatAccumulator:
    """Exact mean, min and max of one supply over its defined samples."""

    def __init__(self, name: str, keep: bool, masked: bool = False):
        self.name, self.masked = name, masked
        self.sums: list[np.ndarray] = []
        self.count = 0
        self.lo: np.ndarray | None = None
        self.hi: np.ndarray | None = None
        self.values: list[np.ndarray] | None = [] if keep else None
        self.masks: list[np.ndarray] = []
        #: largest uncertainty (per component) and per-sample uncertainties (with keep)
        self.u_max: np.ndarray | None = None
        self.u_values: list[np.ndarray] | None = [] if keep else None

    def add(
        self,
        value: np.ndarray,
        n: int,
        defined: np.ndarray | None = None,
        delta: np.ndarray | None = None,
    ) -> None:
        value = np.broadcast_to(value, (n, *value.shape[1:]))
        if self.values is not None:
            self.values.append(np.array(value))
        if delta is not None:
            self._add_delta(np.broadcast_to(delta, value.shape), defined)
        if defined is not None:
            defined = np.broadcast_to(defined, (n,))
            self.masks.append(np.array(defined))
            shaped = defined.reshape(-1, *([1] * (value.ndim - 1)))
            self.sums.append(_block_sums(np.where(shaped, value, 0.0)))
            self.count += int(defined.sum())
            if not defined.any():
                return
            value = value[defined]
        else:
            self.sums.append(_block_sums(value))
            self.count += n
        lo, hi = value.min(axis=0), value.max(axis=0)
        self.lo = lo if self.lo is None else np.minimum(self.lo, lo)
        self.hi = hi if self.hi is None else np.maximum(self.hi, hi)

    def _add_delta(self, delta: np.ndarray, defined: np.ndarray | None) -> None:
        if self.u_values is not None:
            self.u_values.append(np.array(delta))
        if defined is not None:
            delta = delta[defined]
        if delta.shape[0]:
            top = delta.max(axis=0)
            self.u_max = top if self.u_max is None else np.maximum(self.u_max, top)

    def stats(self) -> SupplyStats:
        mask = np.concatenate(self.masks) if self.masked else None
        u_values = np.concatenate(self.u_values) if self.u_values else None
        if self.count == 0:
            return SupplyStats(self.name, None, None, None, 0, None, mask)
        sums = np.concatenate(self.sums)
        if sums.ndim == 1:
            mean: Any = math.fsum(sums.tolist()) / self.count
        else:
            mean = np.array([math.fsum(col) for col in sums.T.tolist()]) / self.count
        values = np.concatenate(self.values) if self.values is not None else None
        return SupplyStats(
            self.name, mean, self.lo, self.hi, self.count, values, mask, self.u_max, u_values
        )


class _LineIntegral:
    """Trapezoidal integrals along the line: ``∫ P dS``, ``∫ E dS`` and ``∫ dS``,
    with ``dS = (dS/dl) |dl|``.

    The interval between samples i-1 and i is credited to sample i, the previous
    chunk's last sample is carried over, and the credits are summed in the fixed
    blocks of the means: the totals do not depend on the chunking.
    """

    def __init__(self) -> None:
        self.last: tuple[np.ndarray, dict[str, np.ndarray]] | None = None
        self.sums: dict[str, list[np.ndarray]] = {"P": [], "E": [], "length": []}

    def add(self, l: np.ndarray, dS_dl: np.ndarray, sup: dict[str, Jump], n: int) -> None:
        l, dS_dl = np.broadcast_to(l, (n,)), np.broadcast_to(dS_dl, (n,))
        f = {
            "P": np.broadcast_to(sup["P"].value, (n, 3)) * dS_dl[:, None],
            "E": np.broadcast_to(sup["E"].value, (n,)) * dS_dl,
            "length": dS_dl,
        }
        l_prev, f_prev = self.last if self.last else (l[:1], {k: v[:1] for k, v in f.items()})
        dl = np.abs(np.diff(np.concatenate([l_prev, l])))
        for key, value in f.items():
            both = np.concatenate([f_prev[key], value])
            mean = 0.5 * (both[1:] + both[:-1])
            self.sums[key].append(_block_sums(mean * (dl[:, None] if mean.ndim > 1 else dl)))
        self.last = (l[-1:], {k: v[-1:] for k, v in f.items()})

    def totals(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, parts in self.sums.items():
            sums = np.concatenate(parts)
            out[key] = (
                np.array([math.fsum(c) for c in sums.T.tolist()])
                if sums.ndim > 1
                else math.fsum(sums.tolist())
            )
        return out


def _declared(document, options: Options) -> dict[str, np.ndarray]:
    """Declared supplies: command line > the file's ``supplies`` > configuration."""
    out: dict[str, np.ndarray] = dict(options.config_expect)
    if document.supplies is not None:
        for name in ("P", "E", "R"):
            value = getattr(document.supplies, name)
            if value is not None:
                out[name] = value
    out.update(options.expect)
    return out


def _wanted(check_id: str, options: Options) -> bool:
    if options.only and check_id not in options.only:
        return False
    return check_id not in options.skip


def _chunks(n: int, size: int) -> Iterable[tuple[int, int]]:
    size = max(_BLOCK, size // _BLOCK * _BLOCK)
    for start in range(0, n, size):
        yield start, min(n, start + size)


def evaluate_case(
    body: type[Body], document, *, source: str, options: Options, name: str | None = None
) -> CaseReport:
    """Check one validated document of ``body``; return its :class:`CaseReport`.

    Inputs that overflow float64 give non-finite residuals, which fail their
    checks with a reason; numpy's warnings about them are not printed.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _evaluate_case(body, document, source=source, options=options, name=name)


def _evaluate_case(
    body: type[Body], document, *, source: str, options: Options, name: str | None = None
) -> CaseReport:
    state = body.state(document)
    n = document.n_samples
    tolerances = Tolerances(
        (options.cli_tolerance, ToleranceLayer.from_model(document.tolerance), options.config_tolerance)
    )
    declared = _declared(document, options)
    keep = options.per_sample
    infos = [c for c in body.checks if _wanted(c.id, options)]
    supply_of = body.supply_checks

    accs = {c.id: _CheckAccumulator(*tolerances.for_check(c.id), keep) for c in infos}
    w_acc = _CheckAccumulator(*tolerances.for_check("energy"), keep) if "E" in declared else None
    na: dict[str, str] = {}
    stats: dict[str, _StatAccumulator] = {}
    boosts = invariance.default_boosts(state, options.boosts, options.chunk_size)
    galilean = invariance.Galilean(body, boosts, tolerances)
    rotation = invariance.Rotation(body, tolerances)
    line: _LineIntegral | None = None
    propagation = Propagation.of(body, document)

    for start, stop in _chunks(n, options.chunk_size):
        chunk = take(state, start, stop)
        m = stop - start
        ev = body.evaluate(chunk)
        sup = ev.supplies()
        unc = propagation.chunk(start, stop, m) if propagation else None
        galilean.add(chunk, sup)
        rotation.add(chunk, sup, start, m)

        for info in infos:
            if info.id in supply_of:
                supply = supply_of[info.id]
                if supply not in declared:
                    continue
                target = rows(declared[supply], start, stop)
                q = sup[supply]
                du = [unc.radius(supply, q.value)] if unc else None
                accs[info.id].add(start, [deviation(q.value, target, q.scale)], m, du)
                if supply == "E" and w_acc is not None:
                    W = sup["W"]
                    dw = [unc.radius("W", W.value)] if unc else None
                    w_acc.add(start, [deviation(W.value, target, W.scale)], m, dw)
                continue
            result = ev.checks[info.id]
            if isinstance(result, str):
                na[info.id] = result
            else:
                deltas = unc.check(info.id, len(result)) if unc else None
                accs[info.id].add(start, result, m, deltas)

        for key, q in sup.items():
            du = unc.supply(key, q.value) if unc else None
            stats.setdefault(key, _StatAccumulator(key, keep)).add(q.value, m, delta=du)
        G, defined = release_rate(sup["E"], ev.speed)
        dG = unc.supply("G", G) if unc else None
        stats.setdefault("G", _StatAccumulator("G", keep, masked=True)).add(G, m, defined, dG)
        element = body.line_element(chunk)
        if element is not None:
            line = line or _LineIntegral()
            line.add(*element, sup, m)
        release(state, stop)

    verdicts: list[CheckVerdict] = []
    declared_report: dict[str, Any] | None = None
    for info in infos:
        acc = accs[info.id]
        if info.id in na:
            verdicts.append(_not_applicable(info, acc, na[info.id]))
        elif info.id in supply_of and supply_of[info.id] not in declared:
            supply = supply_of[info.id]
            verdicts.append(
                _not_applicable(
                    info, acc, f"no {supply} declared; the inferred {supply} is under supplies"
                )
            )
        elif info.id == "energy" and w_acc is not None:
            matches = "E" if acc.passed else "W" if w_acc.passed else "neither"
            declared_report = {"E_matches": matches}
            if matches == "W":
                verdicts.append(
                    w_acc.verdict(info, "the declared E is the frame-dependent form W")
                )
            else:
                verdicts.append(acc.verdict(info))
        else:
            verdicts.append(acc.verdict(info))
    if declared and declared_report is None:
        declared_report = {}
    if declared_report is not None:
        declared_report["supplies"] = sorted(declared)

    mass_failed = any(v.id == "mass" and v.status == "fail" for v in verdicts)
    supplies = {k: a.stats() for k, a in stats.items()}
    supplies["F_ext"] = _negated("F_ext", supplies["P"])
    supplies = {k: supplies[k] for k in sorted(supplies, key=_SUPPLY_ORDER.index)}
    return CaseReport(
        source=source,
        name=name or document.name or _stem(source),
        body=body.name,
        n_samples=n,
        checks=verdicts,
        supplies=supplies,
        invariance={
            "galilean": galilean.verdict(mass_failed),
            "rotation": rotation.verdict(),
        },
        declared=declared_report,
        extraction=plain(getattr(document, "extraction", None)),
        coordinate=_coordinate(document),
        totals=line.totals() if line is not None else None,
    )


def _negated(name: str, s: SupplyStats) -> SupplyStats:
    """The statistics of ``-q`` from those of ``q`` (``F_ext = -P``); ``0.0 - x`` avoids -0."""
    neg = None if s.values is None else 0.0 - s.values
    return SupplyStats(
        name,
        0.0 - s.mean,
        0.0 - s.max,
        0.0 - s.min,
        s.n_defined,
        neg,
        uncertainty=s.uncertainty,
        uncertainty_values=s.uncertainty_values,
    )


def _not_applicable(info, acc: _CheckAccumulator, reason: str) -> CheckVerdict:
    return CheckVerdict(info.id, info.equation, "n/a", acc.rtol, acc.atol, reason=reason)


def _stem(source: str) -> str:
    base = source.replace("\\", "/").rsplit("/", 1)[-1]
    return base.split(".", 1)[0] or source


def _coordinate(document) -> tuple[str, np.ndarray] | None:
    """The samples' coordinate: l along a sheet's line (its samples lie along it), else t."""
    jump = document.jump
    for key in ("l", "t"):
        value = getattr(jump, key, None)
        if value is not None:
            return key, value
    return None
