"""Evaluate a document: chunked kernels -> verdicts, supply statistics, invariance.

Samples are processed in chunks so that memory stays bounded for long
records; every statistic (max, argmax, min, mean) is exact across chunks, so
the report does not depend on the chunk size. Means are exactly rounded sums
of fixed blocks of samples (``_BLOCK``), whatever the chunking.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple, TypeVar, cast, overload

import numpy as np

from . import invariance, record_checks
from ._case import case_agent as _agent
from ._case import discontinuity as _discontinuity
from ._case import first_given as _first
from ._memory import release
from ._types import Document
from .bodies import Body, for_document
from .bodies._base import Partial, boosting, components, concatenate, layout, rows, take, velocities
from .bodies._base import sample_coordinate as _coordinate
from .errors import JumpcheckError
from .kernels._jump import Jump, deviation, dot, magnitude, norm
from .kernels.supplies import Kinematics, release_rate
from .quantities import CheckInfo, SupplyInfo, resolve
from .report import CaseReport, CheckVerdict, Status, SupplyStats, plain
from .tolerances import COVERAGE, MEASURED_RTOL, ROUNDING, ToleranceLayer, Tolerances
from .uncertainty import Propagation
from .verdicts import FrameCounts, equivalence

_BLOCK = 1024
_OVERFLOW = "the residual is not finite: the inputs overflow float64"
#: samples per chunk of the engine's loop: numpy's cost per call spread over enough rows, the
#: temporaries of a chunk still a few MB (65,536 ran 11-13 % faster than 16,384 for every body)
DEFAULT_CHUNK = 64 * _BLOCK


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
    #: who applies -P (a name of kernels.supplies.AGENTS, or a velocity), over the file's jump.agent
    agent: str | np.ndarray | None = None
    #: the discontinuity is passive (check A >= 0), over the file's jump.passive
    passive: bool | None = None
    #: the configuration's agent and passive, below the file's
    config_agent: str | np.ndarray | None = None
    config_passive: bool | None = None
    #: "sampled": boost the fixed blocks and each block's worst mass samples (docs/reference/spec.md §4);
    #: "all"
    invariance: str = "sampled"
    #: a document's tolerance block may only tighten (see also documents.Loader's strict)
    strict: bool = False
    #: "sample": a declared supply is compared at every sample (and the worst sample decides
    #: every check); "record": its record mean is, by the equivalence rule, and a per-frame check
    #: on measured data fails only on statistical evidence (docs/reference/spec.md §9); None: "record" for a
    #: document extracted from fields, else "sample"
    over: str | None = None


#: the invariance modes, and what a declared supply is compared over
INVARIANCE = ("sampled", "all")
OVER = ("sample", "record")
#: per fixed block, how many of the samples with the largest mass and metric residuals are boosted
WORST_BOOSTED = 8
#: the checks whose worst samples are boosted (only mass conservation breaks Galilean invariance)
_MASS_CHECKS = ("mass", "metric", "tip_mass")


class _Folded(NamedTuple):
    """Per sample, over a check's residual components (:func:`_fold`): the largest |r|, |r| /
    scale and |r| / bound, where some residual or scale is not finite, and, with uncertainty
    bands, (a band beyond the bound that holds its residual, a residual beyond the bound and its
    band, every residual within the bound less its band)."""

    r: np.ndarray
    scaled: np.ndarray
    ratio: np.ndarray
    nonfinite: np.ndarray
    measured: tuple[np.ndarray, np.ndarray, np.ndarray] | None


def _fold(
    components: list[Jump], n: int, atol: float, rtol: float, bands: list[np.ndarray] | None
) -> _Folded:
    """:class:`_Folded` of ``n`` samples: the bound of a residual is ``atol + rtol · scale``,
    widened to its band ``COVERAGE · δ`` where ``bands`` are given (measured data)."""
    r, scaled, ratio = np.zeros(n), np.zeros(n), np.zeros(n)
    nonfinite = np.zeros(n, dtype=bool)
    inconclusive, beyond, within = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), np.ones(n, dtype=bool)
    for i, c in enumerate(components):
        rc = np.broadcast_to(magnitude(c.value), (n,))
        sc = np.broadcast_to(c.scale, (n,))
        bound = atol + rtol * sc
        if bands is not None:
            band = bands[i]
            inconclusive |= (band > bound) & (rc <= band)
            with np.errstate(invalid="ignore"):
                beyond |= ~(rc - band <= bound)  # a residual that is not finite is beyond
                within &= rc + band <= bound
            bound = np.maximum(bound, band)
        np.maximum(r, rc, out=r)
        np.maximum(scaled, np.divide(rc, sc, out=np.zeros(n), where=sc > 0), out=scaled)
        q = np.divide(rc, bound, out=np.where(rc > 0, np.inf, 0.0), where=bound > 0)
        # an overflowed residual or scale (inputs too large for float64) fails, never passes
        finite = np.isfinite(rc) & np.isfinite(sc)
        if not finite.all():
            nonfinite |= ~finite
            q = np.where(finite, q, np.inf)
            r = np.where(np.isfinite(r), r, np.inf)
        np.maximum(ratio, q, out=ratio)
    return _Folded(r, scaled, ratio, nonfinite, None if bands is None else (inconclusive, beyond, within))


class _CheckAccumulator:
    """Running max residual, max scaled residual and worst sample of one check.

    With uncertainties δ (extracted data) a sample is inconclusive when its
    band ``COVERAGE · δ`` exceeds the tolerance and the residual lies within
    the band; it fails only when the residual exceeds both the tolerance and
    the band; it passes when residual and band are both within the tolerance.
    """

    def __init__(self, rtol: float, atol: float, keep: bool, frames: FrameCounts | None = None):
        self.rtol, self.atol = rtol, atol
        #: measured data in the record mode: the per-frame counts that decide (docs/reference/spec.md §9)
        self.frames = frames
        self.max_r = 0.0
        self.max_scaled = 0.0
        self.worst_ratio = -1.0
        self.worst = 0
        self.max_u: float | None = None
        self.inconclusive = False
        self.nonfinite = False
        self.values: list[np.ndarray] | None = [] if keep else None

    def ratios(
        self,
        components: list[Jump],
        n: int,
        deltas: list[np.ndarray] | None = None,
        offset: int = 0,
        applies: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        bands = None if deltas is None else [COVERAGE * np.broadcast_to(d, (n,)) for d in deltas]
        folded = _fold(components, n, self.atol, self.rtol, bands)
        self.nonfinite |= bool(folded.nonfinite.any())
        if deltas is not None:
            assert folded.measured is not None  # (bands given)
            inconclusive, beyond, within = folded.measured
            self.inconclusive |= bool(inconclusive.any())
            if deltas:
                self.max_u = max(self.max_u or 0.0, max(float(d.max()) for d in deltas))
            if self.frames is not None:
                self.frames.add(offset, beyond, within, applies)
        return folded.r, folded.scaled, folded.ratio

    def _finite(
        self, components: list[Jump], n: int
    ) -> tuple[float, float, np.ndarray | None, np.ndarray] | None:
        """What :meth:`ratios` gives when every residual and scale is finite and every scale and
        bound is positive (the usual case; else None): the same values in fewer passes, and
        the per-sample scaled residuals only when they are kept."""
        max_r = max_scaled = 0.0
        scaled: np.ndarray | None = None
        ratio: np.ndarray | None = None
        for c in components:
            rc, sc = magnitude(c.value), c.scale
            top, low, high = float(rc.max()), float(sc.min()), float(sc.max())
            positive = low > 0 and self.atol + self.rtol * low > 0
            if not (positive and math.isfinite(top) and math.isfinite(high)):
                return None
            q = rc / (self.atol + self.rtol * sc)
            ratio = q if ratio is None else np.maximum(ratio, q)
            max_r = max(max_r, top)
            if self.values is None:
                max_scaled = max(max_scaled, float((rc / sc).max()))
            else:
                scaled = rc / sc if scaled is None else np.maximum(scaled, rc / sc)
        if ratio is None:
            return None
        if scaled is not None:
            scaled = np.array(np.broadcast_to(scaled, (n,)))
            max_scaled = float(scaled.max())
        return max_r, max_scaled, scaled, np.broadcast_to(ratio, (n,))

    def add(
        self,
        offset: int,
        components: list[Jump],
        n: int,
        deltas: list[np.ndarray] | None = None,
        applies: np.ndarray | None = None,
    ) -> np.ndarray:
        """Accumulate one chunk's residual components; returns each sample's |r| / bound."""
        fast = self._finite(components, n) if deltas is None else None
        scaled: np.ndarray | None
        if fast is None:
            r, scaled, ratio = self.ratios(components, n, deltas, offset, applies)
            max_r, max_scaled = float(r.max()), float(scaled.max())
        else:
            max_r, max_scaled, scaled, ratio = fast
        self.max_r = max(self.max_r, max_r)
        self.max_scaled = max(self.max_scaled, max_scaled)
        i = int(np.argmax(ratio))
        if ratio[i] > self.worst_ratio:
            self.worst_ratio, self.worst = float(ratio[i]), offset + i
        if self.values is not None:
            assert scaled is not None  # _finite keeps the scaled residuals when values are kept
            self.values.append(scaled)
        return ratio

    @property
    def passed(self) -> bool:
        """No sample fails (each passes or is inconclusive)."""
        return self.worst_ratio <= 1.0

    @property
    def status(self) -> Status:
        if self.frames is not None and self.frames.total:
            return self.frames.status()[0]
        if not self.passed:
            return Status.FAIL
        return Status.INCONCLUSIVE if self.inconclusive else Status.PASS

    def counts(self) -> dict[str, Any] | None:
        """The per-frame counts of measured data (docs/reference/spec.md §9), when they were kept."""
        return self.frames.summary() if self.frames is not None and self.frames.total else None

    def verdict(self, info: CheckInfo, reason: str | None = None) -> CheckVerdict:
        status = self.status
        counts = self.counts()
        if counts is not None and status == Status.FAIL:
            note = _beyond_note(counts)
            reason = f"{reason}; {note}" if reason else note
        return CheckVerdict(
            id=info.id,
            equation=info.equation,
            status=status,
            rtol=self.rtol,
            atol=self.atol,
            max_residual=self.max_r,
            max_scaled_residual=self.max_scaled,
            worst_sample=self.worst,
            reason=reason or (_OVERFLOW if self.nonfinite else None),
            max_uncertainty=self.max_u,
            values=np.concatenate(self.values) if self.values else None,
            measurement=counts,
        )


def _beyond_note(counts: Mapping[str, Any]) -> str:
    """Why a per-frame check on measured data fails: the count against a calibrated δ."""
    return (
        f"{counts['frames_beyond']} of {counts['frames']} frames lie beyond the tolerance and "
        f"{COVERAGE:g}δ, in {counts['batches_beyond']} of {counts['batches']} batches "
        f"({counts['batches_expected']:.2g} expected if δ is calibrated; "
        f"binomial p = {counts['p_value']:.2g} < {counts['false_alarm']:g})"
    )


def _block_sums(a: np.ndarray) -> np.ndarray:
    n = a.shape[0]
    full = n // _BLOCK * _BLOCK
    parts = [a[:full].reshape(-1, _BLOCK, *a.shape[1:]).sum(axis=1)]
    if full < n:
        parts.append(a[full:].sum(axis=0, keepdims=True))
    return np.concatenate(parts)


def batch_size(n: int) -> int:
    """Samples per batch for the batch-means standard error of a record of ``n`` samples: the
    power of two nearest below √n, at most one fixed block (chunks hold whole blocks, so no
    batch is split between chunks and the statistics do not depend on the chunking)."""
    return int(min(_BLOCK, 2 ** max(0, math.floor(math.log2(max(1.0, math.sqrt(n)))))))


class _BatchMeans:
    """The record mean of a quantity and its standard error from batch means.

    Frames of a simulation are correlated (a wake, a slow drift), so the spread of single
    frames overstates what the mean knows: the record is cut into consecutive batches, and the
    scatter of the batch means gives the standard error. Per batch the sums of values, of
    squares and the count are accumulated exactly; ``n_eff`` is the sample variance over the
    squared standard error (the number of independent samples the record is worth).
    """

    def __init__(self, n: int):
        self.size = batch_size(n)
        self.batches = -(-n // self.size)
        self.parts: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, start: int, value: np.ndarray, defined: np.ndarray | None) -> None:
        m = value.shape[0]
        index = (start + np.arange(m)) // self.size
        first = int(index[0]) if m else 0
        index -= first
        weight = np.ones(m) if defined is None else np.broadcast_to(defined, (m,)).astype(float)
        flat = value.reshape(m, -1)
        length = int(index[-1]) + 1 if m else 0
        columns = range(flat.shape[1])
        sums = np.stack([np.bincount(index, flat[:, c] * weight, length) for c in columns], -1)
        squares = np.stack([np.bincount(index, flat[:, c] ** 2 * weight, length) for c in columns], -1)
        ids = np.arange(first, first + length)
        self.parts.append((ids, np.bincount(index, weight, length), sums, squares))

    def result(self, shape: tuple[int, ...]) -> tuple[Any, Any, Any, int]:
        """(mean, standard error, n_eff, batches), component-wise; None where undefined."""
        if not self.parts:
            return None, None, None, 0
        counts = np.zeros(self.batches)
        sums = np.zeros((self.batches, self.parts[0][2].shape[1]))
        squares = np.zeros_like(sums)
        for ids, c, s, q in self.parts:  # each batch lies in one chunk: no sum is split
            counts[ids] += c
            sums[ids] += s
            squares[ids] += q
        used = counts > 0
        B, total = int(used.sum()), float(math.fsum(counts.tolist()))
        if B < 2 or total < 2:
            return None, None, None, B
        c, s, q = counts[used], sums[used], squares[used]
        mean = np.array([math.fsum(col) for col in s.T.tolist()]) / total
        spread = (s / c[:, None] - mean) ** 2 * (c**2)[:, None]
        stderr = np.sqrt(np.array([math.fsum(col) for col in spread.T.tolist()]) * B / (B - 1)) / total
        variance = (np.array([math.fsum(col) for col in q.T.tolist()]) - total * mean**2) / (total - 1)
        n_eff = np.divide(variance, stderr**2, out=np.full_like(variance, np.inf), where=stderr > 0)
        n_eff = np.minimum(n_eff, total)

        def shaped(x: np.ndarray) -> Any:
            return float(x[0]) if not shape else x.reshape(shape)

        return shaped(mean), shaped(stderr), shaped(n_eff), B


class _StatAccumulator:
    """Exact mean, min and max of one supply over its defined samples (and, for records, the
    standard error of the mean from batch means)."""

    def __init__(
        self,
        name: str,
        keep: bool,
        masked: bool = False,
        record: _BatchMeans | None = None,
        systematic: tuple[_BatchMeans, _BatchMeans] | None = None,
    ):
        self.name, self.masked, self.record = name, masked, record
        #: measured data: the record means of the per-frame δ and of the bulk imbalance
        #: (docs/reference/spec.md §9)
        self.systematic = systematic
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
        start: int = 0,
        bulk: np.ndarray | None = None,
    ) -> None:
        value = np.broadcast_to(value, (n, *value.shape[1:]))
        if self.record is not None:
            self.record.add(start, value, defined)
        if self.systematic is not None:
            zero = np.zeros(value.shape)
            spread = zero if delta is None else np.broadcast_to(delta, value.shape)
            self.systematic[0].add(start, spread, defined)
            extra = (
                zero
                if bulk is None
                else np.broadcast_to(
                    np.broadcast_to(bulk, (n,)).reshape(-1, *([1] * (value.ndim - 1))), value.shape
                )
            )
            self.systematic[1].add(start, extra, defined)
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
        mask = _joined(self.masks) if self.masked else None
        u_values = np.concatenate(self.u_values) if self.u_values else None
        values = np.concatenate(self.values) if self.values is not None else None
        if self.count == 0:
            return SupplyStats(self.name, None, None, None, 0, values, mask, None, u_values)
        sums = _joined(self.sums)
        if sums.ndim == 1:
            mean: Any = math.fsum(sums.tolist()) / self.count
        else:
            mean = np.array([math.fsum(col) for col in sums.T.tolist()]) / self.count
        record = {}
        if self.record is not None:
            _, stderr, n_eff, batches = self.record.result(np.shape(mean))
            record = {"stderr": stderr, "n_eff": n_eff, "batches": batches}
        if self.systematic is not None:
            record["u_sys"] = _systematic(*self.systematic, np.shape(mean))
        return SupplyStats(
            self.name, mean, self.lo, self.hi, self.count, values, mask, self.u_max, u_values, **record
        )


def _joined(parts: list[np.ndarray]) -> np.ndarray:
    """The chunks' parts one after the other (a small case's one part as it is)."""
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


def _systematic(delta: _BatchMeans, bulk: _BatchMeans, shape: tuple[int, ...]) -> Any:
    """``u_sys``: the record means of the per-frame δ and of the bulk imbalance, in quadrature
    (docs/reference/spec.md §9: a systematic part every frame shares is not divided by √n)."""
    d, *_ = delta.result(shape)
    b, *_ = bulk.result(shape)
    if d is None:
        return None
    return float(np.hypot(d, b)) if not shape else np.hypot(d, b)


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


def _article(name: str) -> str:
    return ("an " if name[:1] in "aeiou" else "a ") + name


def _declared(body: type[Body], document: Document, options: Options) -> dict[str, np.ndarray]:
    """Declared supplies of the body: command line > the file's ``supplies`` > configuration."""
    rows = {s.name: s for s in body.supplies if s.declarable}
    # the command line names this document's supplies: one the body has not is a mistake (exit 2);
    # the configuration serves every body of a project, so it declares what each one has
    foreign = [name for name in options.expect if name not in rows]
    if foreign:
        names = list(rows)
        listed = ", ".join(names[:-1]) + f" or {names[-1]}" if len(names) > 1 else "".join(names)
        raise JumpcheckError(
            f"{_article(body.name)} has no supply {foreign[0]} (it declares {listed})",
            field="--expect",
        )
    # a name some other body declares with another kind is read as this body's (quantities.resolve)
    out = {k: resolve(rows[k], v) for k, v in options.config_expect.items() if k in rows}
    if document.supplies is not None:
        for name in rows:
            value = getattr(document.supplies, name)
            if value is not None:
                out[name] = value
    out.update({k: resolve(rows[k], v) for k, v in options.expect.items() if k in rows})
    return out


def declared_supplies(document: Document, options: Options) -> dict[str, np.ndarray]:
    """The supplies declared for a validated jump-state document (name -> values, one row or one
    per sample), as its checks compare them: command line > the file's > configuration."""
    return _declared(for_document(document), document, options)


def _chosen(check_id: str, only: frozenset[str], skip: frozenset[str]) -> bool:
    if only and check_id not in only:
        return False
    return check_id not in skip


def whole_chunk(size: int) -> int:
    """The samples of a chunk asked to hold ``size``: whole fixed blocks, at least one."""
    return max(_BLOCK, size // _BLOCK * _BLOCK)


def _chunks(n: int, size: int) -> Iterable[tuple[int, int]]:
    size = whole_chunk(size)
    for start in range(0, n, size):
        yield start, min(n, start + size)


def evaluate_case(
    body: type[Body],
    document: Document,
    *,
    source: str,
    options: Options,
    name: str | None = None,
    span: Span | None = None,
) -> CaseReport | Tally:
    """Check one validated document of ``body``; return its :class:`CaseReport`.

    With a ``span`` the document is a part of a longer record (:class:`Span`): the statistics
    of its samples are returned as a :class:`Tally`, to be merged with the others' in order;
    with the span's ``merged`` tally, the record's report is made from it.

    Inputs that overflow float64 give non-finite residuals, which fail their
    checks with a reason; numpy's warnings about them are not printed.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _evaluate_case(body, document, source=source, options=options, name=name, span=span)


def _check_tolerance_ids(body: type[Body], document: Document) -> None:
    """A document's per-check tolerances must name checks that exist (a misspelt id would
    otherwise be ignored silently)."""
    from .quantities import suggest

    if document.tolerance is None:
        return
    known = {c.id for c in body.checks} | {"galilean", "rotation", "coordinates"}
    for check_id in document.tolerance.checks:
        if check_id not in known:
            raise JumpcheckError(
                f"unknown check id {check_id!r}{suggest(check_id, known)} (a {body.name} has "
                f"{', '.join(sorted(known))})",
                field=f"tolerance.checks.{check_id}",
            )


def _supply_checks(body: type[Body]) -> dict[str, list[SupplyInfo]]:
    """Check id -> the body's supplies that it compares with their declarations, in table order."""
    out: dict[str, list[SupplyInfo]] = {}
    for s in body.supplies:
        if s.check is not None:
            out.setdefault(s.check, []).append(s)
    return out


def _free_end(body: type[Body], state: Any, declared: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """At a free end (a void side that is not driven, docs/reference/spec.md §2.1), the supplies that vanish
    (its boundary conditions: P and W, and R for an elastica), as declarations, where nothing is
    declared for their check (a declaration makes it a driven end with a known supply)."""
    checks = {s.name: s.check for s in body.supplies}
    told = {checks.get(name) for name in declared}
    return {k: v for k, v in body.free_end(state).items() if checks.get(k) not in told}


def _boosted(start: int, m: int, ratios: list[np.ndarray]) -> np.ndarray:
    """The samples of a chunk whose boosts are evaluated (docs/reference/spec.md §4): the fixed blocks of the
    rotation check, and in each fixed block the WORST_BOOSTED samples with the largest mass
    and metric residuals (relative to their tolerance), so that a sample that breaks mass
    conservation is always among them. Chunks hold whole blocks: the choice does not depend on
    the chunking."""
    fixed = invariance.fixed_blocks(start, m)
    if not ratios:
        return fixed
    picked = np.zeros(m, dtype=bool)
    picked[fixed] = True
    worst = np.maximum.reduce(ratios)
    blocks = -(-m // _BLOCK)
    padded = np.zeros(blocks * _BLOCK)
    padded[:m] = worst
    top = np.argsort(-padded.reshape(blocks, _BLOCK), axis=1, kind="stable")[:, :WORST_BOOSTED]
    top = (top + _BLOCK * np.arange(blocks)[:, None]).ravel()
    top = top[(top < m) & (padded[top] > 0)]
    picked[top] = True
    return np.flatnonzero(picked)


@dataclass(frozen=True)
class _Plan:
    """What checking a case needs that depends only on its body, the checks chosen and which
    side is void: built once and shared by every case (every file of a batch) that has them."""

    #: the checks wanted, in table order (at a free or driven end, with its boundary equations)
    infos: tuple[CheckInfo, ...]
    #: check id -> the body's supplies that it compares with their declarations, in table order
    supply_checks: Mapping[str, list[SupplyInfo]]
    #: sign check id -> the supply it bounds (checked when the discontinuity is passive)
    sign_checks: Mapping[str, str]
    by_name: Mapping[str, SupplyInfo]
    galilean: bool
    rotation: bool
    coordinates: bool


@functools.lru_cache(maxsize=256)
def _plan(body: type[Body], void: str | None, only: frozenset[str], skip: frozenset[str]) -> _Plan:
    """The plan of a body's cases (cached: a batch of files of one body builds it once)."""
    infos = [c for c in body.checks if _chosen(c.id, only, skip)]
    if void:  # at a free or driven end the supply checks are the boundary conditions
        labels = body.boundary_equations
        infos = [dataclasses.replace(c, equation=labels.get(c.id, c.equation)) for c in infos]
    return _Plan(
        infos=tuple(infos),
        supply_checks=_supply_checks(body),
        sign_checks={s.nonnegative: s.name for s in body.supplies if s.nonnegative},
        by_name={s.name: s for s in body.supplies},
        galilean=_chosen("galilean", only, skip),
        rotation=_chosen("rotation", only, skip),
        coordinates=body.has_coordinates and _chosen("coordinates", only, skip),
    )


#: (id of the options, measured) -> (the options, their tolerances) for documents without a
#: tolerance block of their own: the files of a batch share one Tolerances and what it resolved
_SHARED_TOLERANCES: dict[tuple[int, bool], tuple[Options, Tolerances]] = {}


def _tolerances(document: Document, options: Options) -> tuple[Tolerances, bool]:
    """The case's tolerance layers, and whether the document is a measurement: a document
    extracted from fields has its own default tolerance (docs/reference/spec.md §9)."""
    measured = getattr(document, "extraction", None) is not None
    if document.tolerance is not None:
        return _layered_tolerances(document, options, measured), measured
    known = _SHARED_TOLERANCES.get((id(options), measured))
    if known is None or known[0] is not options:  # an id is reused only once its object is gone
        if len(_SHARED_TOLERANCES) >= 64:
            _SHARED_TOLERANCES.clear()
        known = _SHARED_TOLERANCES[id(options), measured] = (
            options,
            _layered_tolerances(document, options, measured),
        )
    return known[1], measured


def _layered_tolerances(document: Document, options: Options, measured: bool) -> Tolerances:
    own = ToleranceLayer.from_model(document.tolerance)
    if options.strict:
        tolerances = Tolerances((options.cli_tolerance, options.config_tolerance), tightening=own)
    else:
        tolerances = Tolerances((options.cli_tolerance, own, options.config_tolerance))
    if measured:
        tolerances = tolerances.then(ToleranceLayer(rtol=MEASURED_RTOL))
    return tolerances


class _Step(NamedTuple):
    """One chunk of the loop: global samples ``start:stop``, rows ``lo:hi`` of the document."""

    start: int
    stop: int
    lo: int
    hi: int
    m: int
    ev: Any
    sup: dict[str, Jump]
    physical: Mapping[str, np.ndarray] | None
    unc: Any
    imbalance: dict[str, np.ndarray]


class _Case:
    """One case being checked: its inputs resolved (set-up), the accumulators the chunk loop
    fills (:meth:`run`), and the report assembled from them (:meth:`report`)."""

    def __init__(
        self,
        body: type[Body],
        document: Document,
        options: Options,
        span: Span | None,
        together: bool = False,
    ):
        """``together``: the invariance checks are set up later, by :meth:`_invariance` or, for
        cases checked together, by :func:`_invariance_setup`."""
        _check_tolerance_ids(body, document)
        self.body, self.document, self.options, self.span = body, document, options, span
        self.state = body.state(document)
        self.n = document.n_samples if span is None else span.n
        self._resolve()
        self.plan = _plan(body, self.void, options.only, options.skip)
        self._accumulators()
        self.galilean: invariance.Galilean | None = None
        self.rotation: invariance.Rotation | None = None
        self.coordinates: invariance.Coordinates | None = None
        if not together:
            self._invariance()
        # record checks read the extraction record (or do not apply); their reasons are notes
        self.from_record = {
            c.id: record_checks.evaluate(c.id, document, self.n) for c in self.plan.infos if c.record
        }
        self.na.update({k: v for k, v in self.from_record.items() if isinstance(v, str)})
        self.notes = {k: v.reason for k, v in self.from_record.items() if not isinstance(v, str) and v.reason}
        self.notes.update(body.notes(self.state))
        undefined, self.arms = body.point_limits(self.state)
        self.na.update(undefined)

    # ---- set-up -------------------------------------------------------------------------------
    def _resolve(self) -> None:
        """Tolerances, declarations, the agent, passivity, the uncertainties of the case."""
        body, document, options = self.body, self.document, self.options
        self.tolerances, self.measured = _tolerances(document, options)
        # measured data: by default its declared supplies are compared over the record
        self.over_record = (options.over or ("record" if self.measured else "sample")) == "record"
        #: the declared supplies (command line > the file's > configuration), as the report's units
        #: hints read them
        self.given = declared = _declared(body, document, options)
        self.implied = _free_end(body, self.state, declared)
        self.declared = {**self.implied, **declared}
        self.agent, self.state = _agent(body, self.state, document, options)
        own_passive = getattr(_discontinuity(body, document), "passive", None)
        self.passive = bool(_first(options.passive, own_passive, options.config_passive))
        self.void = body.void(self.state)
        self.propagation = Propagation.of(body, document, self.state)
        # measured data in the record mode: per-frame checks are decided by their count of frames
        self.counted = self.over_record and self.propagation is not None

    def _check_accumulator(self, check_id: str) -> _CheckAccumulator:
        frames = FrameCounts(self.n, batch_size(self.n)) if self.counted else None
        return _CheckAccumulator(*self.tolerances.for_check(check_id), self.options.per_sample, frames)

    def _accumulators(self) -> None:
        plan, n, keep = self.plan, self.n, self.options.per_sample
        self.accs = {c.id: self._check_accumulator(c.id) for c in plan.infos}
        # declared supplies: one comparison each, and one with the alternative it may match instead
        self.compared = [
            s for c in plan.infos for s in plan.supply_checks.get(c.id, ()) if s.name in self.declared
        ]
        # the supplies compared are supply_checks', each of which names its check
        self.against = {s.name: self._check_accumulator(cast(str, s.check)) for s in self.compared}
        self.alternatives = {
            s.name: self._check_accumulator(cast(str, s.check))
            for s in self.compared
            if s.alternative and s.alternative in plan.by_name
        }
        self.na: dict[str, str] = {}
        #: checks that apply at some samples only (Partial), and whether any sample of the case had one
        self.applied: dict[str, bool] = {}
        # a record (extracted frames, or --over record) also gets each mean's standard error, and
        # measured data the systematic part of its uncertainty; F_ext follows from P's statistics,
        # G is defined where the discontinuity moves
        record = self.measured or self.over_record
        systematic = record and self.propagation is not None
        self.stats = {
            s.name: _StatAccumulator(
                s.name,
                keep,
                s.name == "G",
                _BatchMeans(n) if record else None,
                (_BatchMeans(n), _BatchMeans(n)) if systematic else None,
            )
            for s in self.body.supplies
            if s.name != "F_ext"
        }
        #: the record mode: each declared supply (and its alternative) against its record mean
        self.deviations = (
            {
                s.name: (_Measured(n), _Measured(n) if s.name in self.alternatives else None)
                for s in self.compared
            }
            if self.over_record
            else {}
        )
        #: measured data: the bulk imbalance over the fit windows, a force per frame
        #: (docs/reference/spec.md §9)
        self.bulk = record_checks.bulk_force(self.document, n) if self.measured else None
        self.resolution = _resolution(self.document) if self.measured else None
        self.line: _LineIntegral | None = None

    def _invariance(self) -> None:
        plan, options, tolerances, agent, body = (
            self.plan,
            self.options,
            self.tolerances,
            self.agent,
            self.body,
        )
        if self.span is None:
            boosts = invariance.default_boosts(self.state, options.boosts, options.chunk_size)
        else:  # the speed of a part's boosts is the whole record's
            boosts = self.span.boosts
        self.galilean = invariance.Galilean(body, boosts, tolerances, agent) if plan.galilean else None
        self.rotation = invariance.Rotation(body, tolerances, agent=agent) if plan.rotation else None
        self.coordinates = invariance.Coordinates(body, tolerances, agent=agent) if plan.coordinates else None

    # ---- the chunk loop -----------------------------------------------------------------------
    def run(self) -> None:
        """Accumulate every chunk (a span of a record: its own; with the span's merged tally,
        none: the accumulators are the tally's)."""
        span = self.span
        if span is not None and span.merged is not None:
            self._restore(span.merged)
            return
        # a span of a record (jumpcheck.records) holds samples offset:offset + its length
        offset = 0 if span is None else span.offset
        spans = (
            _chunks(self.n, self.options.chunk_size) if span is None else span.chunks(self.document.n_samples)
        )
        for start, stop in spans:
            self._chunk(start, stop, offset)

    def _chunk(self, start: int, stop: int, offset: int) -> None:
        lo, hi, m = start - offset, stop - offset, stop - start
        chunk = take(self.state, lo, hi)
        ev = self.body.evaluate(chunk)
        sup = ev.supplies(self.agent)
        physical = ev.scales(self.agent)
        unc = self.propagation.chunk(lo, hi, m, self.agent) if self.propagation else None
        imbalance: dict[str, np.ndarray] = {}
        if self.bulk is not None:
            residuals, scales, deltas = ([rows(a, lo, hi) for a in side] for side in self.bulk)
            excess = _excess(residuals, scales, deltas, sup, self.tolerances.for_check("bulk_momentum"), m)
            imbalance = _imbalance(excess, ev.kinematics, m)
        step = _Step(start, stop, lo, hi, m, ev, sup, physical, unc, imbalance)
        self._compare_declared(step)
        mass_ratios: list[np.ndarray] = []
        for info in self.plan.infos:
            ratio = self._check(info, step)
            if ratio is not None and info.id in _MASS_CHECKS:
                mass_ratios.append(ratio)
        picked = None if self.options.invariance == "all" else _boosted(start, m, mass_ratios)
        invariance.add(self.galilean, self.rotation, chunk, sup, start, m, picked)
        if self.coordinates is not None:
            self.coordinates.add(chunk, sup, start, m)
        self._supply_stats(step)
        element = self.body.line_element(chunk)
        if element is not None:
            self.line = self.line or _LineIntegral()
            self.line.add(*element, sup, m)
        release(self.state, hi)

    def _compare_declared(self, step: _Step) -> None:
        """Each declared supply (and its alternative) against the chunk's inferred one."""
        unc = step.unc
        for s in self.compared:
            target = rows(self.declared[s.name], step.lo, step.hi)
            pairs = ((self.against[s.name], s.name), (self.alternatives.get(s.name), s.alternative))
            for k, (acc, q_name) in enumerate(pairs):
                if acc is None:
                    continue
                assert q_name is not None  # an alternative's accumulator exists only where it is named
                q = step.sup[q_name]
                d = _compare(q, target, step.physical, q_name, acc.rtol)
                du = [unc.radius(q_name, q.value)] if unc else None
                acc.add(step.start, [d], step.m, du)
                if s.name in self.deviations:
                    delta = unc.supply(q_name, q.value) if unc else None
                    measured = self.deviations[s.name][k]
                    assert measured is not None  # as the alternative's accumulator
                    measured.add(step.start, d, step.m, delta, step.imbalance.get(q_name))

    def _check(self, info: CheckInfo, step: _Step) -> np.ndarray | None:
        """Accumulate one check on a chunk; its per-sample |r| / bound when it is a kernel's."""
        plan, acc, unc = self.plan, self.accs[info.id], step.unc
        deltas: list[np.ndarray] | None
        if info.id in plan.supply_checks:
            return None
        if info.record:
            record_check = self.from_record[info.id]
            if not isinstance(record_check, str):
                parts, deltas = record_check.chunk(step.start, step.stop, step.sup)
                acc.add(step.start, parts, step.m, deltas)
            return None
        if info.id in plan.sign_checks:
            if self.passive:
                supply = plan.sign_checks[info.id]
                q = step.sup[supply]
                scale = _physical_scale(q, step.physical, supply, acc.rtol)
                du = [unc.radius(supply, q.value)] if unc else None
                acc.add(step.start, [Jump(np.minimum(q.value, 0.0), scale)], step.m, du)
            return None
        result = step.ev.checks[info.id]
        if isinstance(result, str):
            self.na[info.id] = result
            return None
        applies = None
        if isinstance(result, Partial):
            self.applied[info.id] = self.applied.get(info.id, False) or bool(result.applies.any())
            self.na.setdefault(f"{info.id}:reason", result.reason)
            applies = result.applies
        parts = components(result)
        if self.measured and info.id == "position" and self.resolution is not None:
            parts = [_resolved(p, self.resolution, step.m) for p in parts]
        deltas = unc.check(info.id, len(parts)) if unc else None
        return acc.add(step.start, parts, step.m, deltas, applies)

    def _supply_stats(self, step: _Step) -> None:
        unc = step.unc
        for key, acc in self.stats.items():
            if key == "G":
                G, defined = release_rate(step.sup["A"], step.ev.kinematics.speed)
                acc.add(
                    G,
                    step.m,
                    defined,
                    unc.supply("G", G) if unc else None,
                    step.start,
                    step.imbalance.get("G"),
                )
            else:
                q = step.sup[key]
                delta = unc.supply(key, q.value) if unc else None
                acc.add(q.value, step.m, delta=delta, start=step.start, bulk=step.imbalance.get(key))

    # ---- a record in parts ----------------------------------------------------------------------
    def tally(self) -> Tally:
        """The accumulators of a span of a record, to be merged with the other spans' in order."""
        if self.line is not None:
            raise JumpcheckError(
                "a record with samples along a line (jump.l) is checked in one process: its line "
                "integral runs across the chunks",
                field="jump.l",
            )
        return Tally(
            self.accs,
            self.against,
            self.alternatives,
            self.na,
            self.applied,
            self.stats,
            self.deviations,
            self.galilean,
            self.rotation,
            self.line,
            self.coordinates,
        )

    def _restore(self, tally: Tally) -> None:
        self.accs, self.against, self.alternatives, self.na, self.applied, self.stats = tally[:6]
        self.deviations, self.galilean, self.rotation, self.line = tally[6:10]
        self.coordinates = tally.coordinates

    # ---- the report -----------------------------------------------------------------------------
    def _verdicts(self) -> tuple[list[CheckVerdict], dict[str, Any]]:
        for check_id, any_sample in self.applied.items():
            if not any_sample:
                self.na[check_id] = self.na[f"{check_id}:reason"]
        declared_report: dict[str, Any] = {}
        verdicts = [self._verdict(info, declared_report) for info in self.plan.infos]
        declared_report["supplies"] = sorted(k for k in self.declared if k not in self.implied)
        if self.void:
            declared_report["end"] = {
                "side": self.void,
                "kind": "free" if self.implied else "driven",
                "vanish": sorted(self.implied),
            }
        if self.measured:
            verdicts = _layered(verdicts, self.document.extraction)
        return verdicts, declared_report

    def _verdict(self, info: CheckInfo, declared_report: dict[str, Any]) -> CheckVerdict:
        plan, acc = self.plan, self.accs[info.id]
        if info.id in self.na:
            return _not_applicable(info, acc, self.na[info.id])
        if info.id in plan.sign_checks and not self.passive:
            reason = (
                f"the discontinuity is not declared passive ({self.body.discontinuity}.passive, --passive)"
            )
            return _not_applicable(info, acc, reason)
        if info.id not in plan.supply_checks:
            return acc.verdict(info, self.notes.get(info.id))
        supplies = plan.supply_checks[info.id]
        if self.over_record and any(s.name in self.deviations for s in supplies):
            return _record_verdict(info, supplies, self.deviations, self.against, acc, declared_report)
        return _supply_verdict(
            info, supplies, self.declared, self.against, self.alternatives, acc, declared_report
        )

    def report(self, source: str, name: str | None) -> CaseReport:
        verdicts, declared_report = self._verdicts()
        mass_failed = next(
            (v.id for v in verdicts if v.id in ("mass", "tip_mass") and v.status == Status.FAIL), None
        )
        supplies = {k: a.stats() for k, a in self.stats.items()}
        if "F_ext" in self.plan.by_name:
            supplies["F_ext"] = _negated("F_ext", supplies["P"])
        supplies = {s.name: supplies[s.name] for s in self.body.supplies}
        galilean, rotation, coordinates = self.galilean, self.rotation, self.coordinates
        document, span = self.document, self.span
        return CaseReport(
            source=source,
            name=name or document.name or _stem(source),
            body=self.body.name,
            n_samples=self.n,
            checks=verdicts,
            supplies=supplies,
            invariance={
                **({"galilean": galilean.verdict(mass_failed)} if galilean is not None else {}),
                **({"rotation": rotation.verdict()} if rotation is not None else {}),
                **({"coordinates": coordinates.verdict()} if coordinates is not None else {}),
            },
            declared=declared_report,
            extraction=plain(getattr(document, "extraction", None)),
            coordinate=_coordinate(document, self.body) if span is None else span.coordinate,
            totals=self.line.totals() if self.line is not None else None,
            arms=self.arms,
            agent=self.agent,
        )


def _evaluate_case(
    body: type[Body],
    document: Document,
    *,
    source: str,
    options: Options,
    name: str | None = None,
    span: Span | None = None,
) -> CaseReport | Tally:
    case = _Case(body, document, options, span)
    case.run()
    if span is not None and span.merged is None:
        return case.tally()
    return case.report(source, name)


class _Measured:
    """The record mode's comparison of one declared supply: the record means of its deviation,
    of its physical scale, of its per-frame δ and of the bulk imbalance (docs/reference/spec.md §9).

    On measured data the means are weighted by ``1/δ²`` (δ the frame's uncertainty of the
    supply, a radius for a vector): a frame the extraction could not resolve (start-up
    ringing, a front near an end) counts for less, in the deviation as in its uncertainty
    (the batch means of weighted sums: a ratio estimator). Without δ every frame weighs 1.
    """

    def __init__(self, n: int):
        self.dev, self.scale, self.delta, self.bulk = (_BatchMeans(n) for _ in range(4))

    def add(self, start: int, d: Jump, m: int, delta: np.ndarray | None, bulk: np.ndarray | None) -> None:
        value = np.broadcast_to(d.value, (m, *np.shape(d.value)[1:]))
        scale = np.broadcast_to(d.scale, (m,))
        weight = None
        if delta is not None:
            delta = np.broadcast_to(delta, value.shape)
            radius = magnitude(delta)
            weight = 1.0 / (radius * radius + (_WEIGHT_FLOOR * scale) ** 2 + _WEIGHT_TINY)
        self.dev.add(start, value, weight)
        self.scale.add(start, scale, weight)
        self.delta.add(start, np.zeros(value.shape) if delta is None else delta, weight)
        self.bulk.add(start, np.zeros(m) if bulk is None else np.broadcast_to(bulk, (m,)), weight)

    def result(self, kind: str) -> dict[str, Any] | None:
        """The deviation of the record mean, its error parts and the mean scale (None when the
        record has too few samples for batch means)."""
        shape = (3,) if kind == "vector" else ()
        mean, stderr, _, batches = self.dev.result(shape)
        if mean is None:
            return None
        delta = float(np.linalg.norm(self.delta.result(shape)[0]))
        bulk = float(self.bulk.result(())[0])
        u_stat = float(np.linalg.norm(stderr))
        u_sys = float(np.hypot(delta, bulk))
        return {
            "deviation": float(np.linalg.norm(mean)),
            "u_stat": u_stat,
            "u_sys": u_sys,
            "u_sys_parts": {"delta": delta, "bulk": bulk},
            "u": float(np.hypot(u_stat, u_sys)),
            "scale": float(self.scale.result(())[0]),
            "batches": batches,
        }


#: frames whose δ is below this fraction of their scale weigh as if it were this: no frame takes
#: every weight because its δ happens to vanish, and δ far below any tolerance one would state
#: (the default is 5 % of the scale) does not make the weights follow its rounding
_WEIGHT_FLOOR = 1e-3
#: what keeps a frame's weight finite where its δ and its scale both vanish (a free end of exact
#: data: every term of its boundary condition is 0): small enough to lie below any δ² of real
#: data, large enough that sums of weights over a record, and their squares, do not overflow
_WEIGHT_TINY = 1e-120


@overload
def _merge_measured(a: _Measured, b: _Measured | None) -> _Measured: ...
@overload
def _merge_measured(a: None, b: _Measured | None) -> None: ...
def _merge_measured(a: _Measured | None, b: _Measured | None) -> _Measured | None:
    if a is None:
        return None
    assert b is not None  # the parts of one record compare the same supplies
    out = copy.copy(a)
    out.dev, out.scale = _merge_batches(a.dev, b.dev), _merge_batches(a.scale, b.scale)
    out.delta, out.bulk = _merge_batches(a.delta, b.delta), _merge_batches(a.bulk, b.bulk)
    return out


def _compare(q: Jump, target: Any, physical: Mapping[str, np.ndarray] | None, name: str, rtol: float) -> Jump:
    """``q - target`` on the supply's physical, Galilean-invariant scale (docs/reference/spec.md §9), never
    below the rounding of the terms ``q`` is summed from; where the body has no physical scale (a
    model's), on the scale of its terms plus ``|target|`` (docs/reference/spec.md §5)."""
    if physical is None or name not in physical:
        return deviation(q.value, target, q.scale)
    return Jump(q.value - target, _physical_scale(q, physical, name, rtol))


def _physical_scale(q: Jump, physical: Mapping[str, np.ndarray] | None, name: str, rtol: float) -> np.ndarray:
    """The physical scale of supply ``name`` (its terms' where the body has none), never below
    the rounding of the terms ``q`` is summed from: ``atol + rtol · scale`` then holds at least
    :data:`~jumpcheck.tolerances.ROUNDING` times the sum of their norms."""
    if physical is None or name not in physical:
        return q.scale
    scale = physical[name]
    return scale + (ROUNDING / rtol) * q.scale if rtol > 0 else scale


def _excess(
    residuals: list[np.ndarray],
    scales: list[np.ndarray],
    deltas: list[np.ndarray],
    sup: Mapping[str, Jump],
    tolerance: tuple[float, float],
    m: int,
) -> np.ndarray:
    """The bulk imbalance that the windows resolve beyond what ``bulk_momentum`` accepts: beyond
    its bound ``atol + rtol · (scale + scale_P)`` per side (as :mod:`jumpcheck.record_checks`
    states it) and beyond its own band 3δ; sides in quadrature. An imbalance within the check's
    tolerance, or within its uncertainty (a wake's ripples below what the windows resolve), is
    no measured bias of the limits; what the data show beyond both is (docs/reference/spec.md §9)."""
    rtol, atol = tolerance
    scale_P = sup["P"].scale
    total = np.zeros(m)
    for r, sc, d in zip(residuals, scales, deltas, strict=True):
        bound = atol + rtol * (sc + np.broadcast_to(scale_P, (m,))) + COVERAGE * np.broadcast_to(d, (m,))
        over = np.maximum(np.broadcast_to(r, (m,)) - bound, 0.0)
        total += over * over
    return np.sqrt(total)


def _imbalance(force: np.ndarray, kinematics: Kinematics, m: int) -> dict[str, np.ndarray]:
    """The bulk imbalance's share of the systematic error of P and E per sample: a force ``F``
    unexplained in the windows moves P by up to ``F`` and ``E = <f>·[[X_t]]`` by up to
    ``½ F |[[X_t]]|`` (docs/reference/spec.md §9; ``F`` from :func:`_excess`)."""
    force = np.broadcast_to(force, (m,))
    dX_t = magnitude(np.broadcast_to(kinematics.X_t_plus - kinematics.X_t_minus, (m, 3)))
    return {"P": force, "E": 0.5 * force * dX_t}


def _resolved(part: Jump, h: float, m: int) -> Jump:
    """``position`` on measured data: its scale is the extraction's node spacing (twice, a node
    on each side) instead of ``|X+| + |X-|``, which depends on where the origin is (a front at
    X = 0 would have no tolerance at all)."""
    return Jump(part.value, np.full(m, 2.0 * h))


def _resolution(document: Document) -> float | None:
    """The node spacing in s of the fields a document was extracted from, if recorded."""
    extraction = getattr(document, "extraction", None)
    h = extraction.get("resolution", {}).get("h") if isinstance(extraction, Mapping) else None
    return float(h) if isinstance(h, (int, float)) and math.isfinite(h) and h > 0 else None


_ORDER = {Status.PASS: 0, Status.INCONCLUSIVE: 1, Status.FAIL: 2}
#: the checks a front's unresolved inner layer leaves inconclusive (its supplies and the bulk)
_LAYERED = ("momentum", "energy", "torque", "dissipation", "bulk_momentum")


def _layered(verdicts: list[CheckVerdict], extraction: Any) -> list[CheckVerdict]:
    """Measured data whose limits were taken inside a front's inner layer that the windows could
    not leave (``extraction.diagnostics.layer``, resolved false): the inconclusive supply and
    bulk checks say so, with the layer's thickness in nodes (docs/reference/spec.md §9: unresolved fronts),
    and a failing bulk balance is inconclusive (the layer is where the continuum's bulk equation
    does not hold at the node scale; a supply's verdict keeps its own rule, on the widened δ)."""
    diagnostics = extraction.get("diagnostics") if isinstance(extraction, Mapping) else None
    layer = diagnostics.get("layer") if isinstance(diagnostics, Mapping) else None
    if not isinstance(layer, Mapping) or not layer.get("detected") or layer.get("resolved", True):
        return verdicts
    thickness = layer.get("thickness_nodes")
    known = isinstance(thickness, (int, float))
    size = f"about {thickness:g} nodes thick" if known else "of unknown thickness"
    note = f"the limits are taken inside the front's inner layer, {size}, which the windows could not leave"
    out = []
    for v in verdicts:
        status = v.status
        # a bulk balance that fails inside the layer is the layer (a train of pulses at the node
        # scale is no continuum): that the windows cannot leave it is what the data show
        if v.id == "bulk_momentum" and status == Status.FAIL:
            status = Status.INCONCLUSIVE
        if v.id in _LAYERED and status == Status.INCONCLUSIVE:
            v = dataclasses.replace(v, status=status, reason=f"{v.reason}; {note}" if v.reason else note)
        out.append(v)
    return out


def _record_verdict(
    info: CheckInfo,
    rows_: list[SupplyInfo],
    deviations: Mapping[str, tuple[_Measured, _Measured | None]],
    against: Mapping[str, _CheckAccumulator],
    acc: _CheckAccumulator,
    declared_report: dict[str, Any],
) -> CheckVerdict:
    """The record mode: each declared supply against the record mean of its inferred value, by
    the equivalence rule (:func:`jumpcheck.verdicts.equivalence`): pass when the deviation and
    k u lie within τ = atol + rtol · scale (the record mean of the physical scale), fail when
    the deviation exceeds τ by more than k u, else inconclusive. A declared E that fails while
    its record mean equals W's reports ``E_matches: "W"`` and says how to declare W."""
    status, worst, reasons, per_frame = Status.PASS, None, [], []

    def shown(x: float) -> str:  # below atol a number is rounding: the same words either way
        return f"{x:.3g}" if x >= acc.atol else f"< {acc.atol:g}"

    for s in rows_:
        if s.name not in deviations:
            continue
        values = against[s.name].values
        if values is not None:
            per_frame.append(np.concatenate(values))
        own, alternative = deviations[s.name]
        res = own.result(s.kind)
        if res is None:
            return _not_applicable(info, acc, f"the record has too few samples for a mean of {s.name}")
        tol = against[s.name]
        tau = tol.atol + tol.rtol * res["scale"]
        st, tau_pass, tau_fail = equivalence(res["deviation"], res["u"], tau)
        measurement = {"tau": tau, "tau_pass": tau_pass, "tau_fail": tau_fail, **res}
        counts = tol.counts()
        if counts is not None:
            measurement.update(counts)
        fails = f", fails for τ < {tau_fail:.3g}" if tau_fail else ", fails for no τ"
        parts = res["u_sys_parts"]
        text = (
            f"over the record: mean {s.name} off its declaration by {shown(res['deviation'])} "
            f"± {shown(res['u'])} (u_stat {shown(res['u_stat'])}, u_sys {shown(res['u_sys'])}: δ "
            f"{shown(parts['delta'])}, bulk imbalance {shown(parts['bulk'])}; "
            f"{res['batches']} batches); passes for τ ≥ {shown(tau_pass)}{fails}; "
            f"τ = {tau:.3g} ({tol.rtol:g} of the scale {res['scale']:.3g})"
        )
        if alternative is not None:
            text += _record_match(s, st, alternative, tau, declared_report)
        reasons.append(text)
        if worst is None or _ORDER[st] > _ORDER[status]:
            worst = measurement
        status = max(status, st, key=_ORDER.__getitem__)
    assert worst is not None
    # the maxima and the worst sample are the per-frame view's (docs/reference/spec.md §7); the record's
    # deviation and its bounds are under measurement
    frames = _worst([against[s.name] for s in rows_ if s.name in deviations])
    return CheckVerdict(
        info.id,
        info.equation,
        status,
        acc.rtol,
        acc.atol,
        max_residual=frames.max_r,
        max_scaled_residual=frames.max_scaled,
        worst_sample=frames.worst,
        reason="; ".join(reasons),
        max_uncertainty=worst["u"],
        measurement=worst,
        values=np.maximum.reduce(per_frame) if per_frame else None,
    )


def _record_match(
    s: SupplyInfo, st: Status, alternative: _Measured, tau: float, declared_report: dict[str, Any]
) -> str:
    """Whether a declared supply matched its own record mean, its alternative's (a declared E
    that equals W's) or neither, in ``declared_report``; what the reason adds when it is the
    alternative."""
    alt = alternative.result("scalar")
    alt_status = Status.INCONCLUSIVE
    if alt is not None:
        alt_status = equivalence(alt["deviation"], alt["u"], tau)[0]
    matches: str | None = s.name if st != Status.FAIL else "neither"
    if st == Status.FAIL and alt_status == Status.PASS:
        matches = s.alternative
    declared_report[f"{s.name}_matches"] = matches
    if matches != s.alternative:
        return ""
    return (
        f"; the declared {s.name} equals the record mean of {s.alternative}, the power in "
        f"the frame of the data; declare it as {s.alternative} (supplies.{s.alternative}, "
        f"--expect {s.alternative}=...) if that was meant"
    )


def _supply_verdict(
    info: CheckInfo,
    rows_: list[SupplyInfo],
    declared: Mapping[str, np.ndarray],
    against: Mapping[str, _CheckAccumulator],
    alternatives: Mapping[str, _CheckAccumulator],
    acc: _CheckAccumulator,
    declared_report: dict[str, Any],
) -> CheckVerdict:
    """The verdict of a supply check: each declared supply against its inferred value.

    A declaration that fails against its supply but matches the alternative (a declared E that
    equals W) fails, and the report says which it matched and how to declare what was meant.
    """
    mine = [s for s in rows_ if s.name in declared]
    if not mine:
        first = rows_[0].name
        return _not_applicable(info, acc, f"no {first} declared; the inferred {first} is under supplies")
    parts, reason = [], None
    for s in mine:
        own, alternative = against[s.name], alternatives.get(s.name)
        parts.append(own)
        if alternative is None:
            continue
        # an alternative that is only inconclusive is not a match (nor is one that fails)
        matches = s.name if own.passed else s.alternative if alternative.status == Status.PASS else "neither"
        declared_report[f"{s.name}_matches"] = matches
        if matches == s.alternative:
            reason = (
                f"the declared {s.name} equals {s.alternative}, the power in the frame of the data "
                f"({s.alternative} = E + ½ P·(X_t+ + X_t-)); declare it as {s.alternative} "
                f"(supplies.{s.alternative}, --expect {s.alternative}=...) if that was meant"
            )
    return _worst(parts).verdict(info, reason)


def _worst(accs: list[_CheckAccumulator]) -> _CheckAccumulator:
    """One check's accumulator from several comparisons: the worst one, with every maximum."""
    if len(accs) == 1:
        return accs[0]
    out = copy.copy(max(accs, key=lambda a: a.worst_ratio))
    out.max_r = max(a.max_r for a in accs)
    out.max_scaled = max(a.max_scaled for a in accs)
    out.inconclusive = any(a.inconclusive for a in accs)
    out.nonfinite = any(a.nonfinite for a in accs)
    uncertainties = [a.max_u for a in accs if a.max_u is not None]
    out.max_u = max(uncertainties) if uncertainties else None
    frames = [a.frames for a in accs if a.frames is not None]
    if frames:
        out.frames = functools.reduce(FrameCounts.merged, frames)
    if out.values is not None:
        out.values = [np.maximum.reduce([np.concatenate(a.values) for a in accs if a.values is not None])]
    return out


def check_document(document: Document, source: str, options: Options) -> CaseReport:
    """The CaseReport of one validated jump-state document (its body named by ``document.body``,
    a model's document by ``document.model``)."""
    from .units import annotate

    body = for_document(document)
    case = evaluate_case(body, document, source=source, options=options)
    report: CaseReport = annotate(case, document, _declared(body, document, options))
    return report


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
        stderr=s.stderr,
        n_eff=s.n_eff,
        batches=s.batches,
    )


def _not_applicable(info: CheckInfo, acc: _CheckAccumulator, reason: str) -> CheckVerdict:
    return _na_verdict(info.id, info.equation, acc.rtol, acc.atol, reason)


@functools.lru_cache(maxsize=1024)
def _na_verdict(check_id: str, equation: str, rtol: float, atol: float, reason: str) -> CheckVerdict:
    """The verdict of a check that does not apply: made once for each reason and tolerance, and
    shared by the reports of a batch (a verdict is immutable), which also pickle it once per task."""
    return CheckVerdict(check_id, equation, Status.NA, rtol, atol, reason=reason)


def _stem(source: str) -> str:
    base = source.replace("\\", "/").rsplit("/", 1)[-1]
    return base.split(".", 1)[0] or source


# ---- a record checked in parts (jumpcheck.records): the same accumulators, merged in order ----


@dataclass(frozen=True)
class Span:
    """A part of a record that is checked on its own, or the whole record's merged statistics.

    The document of a part holds the record's samples ``offset:offset + len``, ``offset`` a
    multiple of the chunk size, so that its chunks are the single-process run's; ``n`` is the
    record's length (batch means), ``boosts`` its boosts (their speed is the whole record's).
    With ``merged`` (the tally of every part, merged in order), the report is made from it, with
    ``coordinate`` the record's (t or l, for the worst samples' coordinates).
    """

    n: int
    offset: int
    boosts: list[np.ndarray]
    chunk_size: int = DEFAULT_CHUNK
    merged: Tally | None = None
    coordinate: tuple[str, Any] | None = None

    def chunks(self, rows_: int) -> Iterable[tuple[int, int]]:
        """The chunks (global samples) of a part of ``rows_`` samples."""
        for start, stop in _chunks(rows_, self.chunk_size):
            yield self.offset + start, self.offset + stop


class Tally(NamedTuple):
    """The accumulators of a part of a record, as the chunk loop leaves them."""

    accs: dict[str, _CheckAccumulator]
    against: dict[str, _CheckAccumulator]
    alternatives: dict[str, _CheckAccumulator]
    na: dict[str, str]
    applied: dict[str, bool]
    stats: dict[str, _StatAccumulator]
    deviations: dict[str, tuple[_Measured, _Measured | None]]
    galilean: invariance.Galilean | None
    rotation: invariance.Rotation | None
    line: _LineIntegral | None
    #: the change of material coordinates (bodies that have one), else None
    coordinates: invariance.Coordinates | None = None


def merge(a: Tally, b: Tally) -> Tally:
    """The tally of two consecutive parts of a record (``a`` before ``b``): exactly what one loop
    over both would have accumulated (maxima, the first worst sample on ties, counts, the block
    sums and batch sums in order)."""
    accs, against, alternatives, na, applied, stats, deviations, galilean, rotation, line, coordinates = a
    accs_b, against_b, alternatives_b, na_b, applied_b, stats_b, deviations_b, galilean_b, rotation_b = b[:9]
    coords_b = b.coordinates
    return Tally(
        {k: _merge_check(v, accs_b[k]) for k, v in accs.items()},
        {k: _merge_check(v, against_b[k]) for k, v in against.items()},
        {k: _merge_check(v, alternatives_b[k]) for k, v in alternatives.items()},
        {**na, **{k: v for k, v in na_b.items() if k not in na}},
        {k: applied.get(k, False) or applied_b.get(k, False) for k in {**applied, **applied_b}},
        {k: _merge_stats(v, stats_b[k]) for k, v in stats.items()},
        {
            k: (_merge_measured(x, deviations_b[k][0]), _merge_measured(y, deviations_b[k][1]))
            for k, (x, y) in deviations.items()
        },
        _merge_comparison(galilean, galilean_b),
        _merge_comparison(rotation, rotation_b),
        line,
        _merge_comparison(coordinates, coords_b),
    )


def _merge_check(a: _CheckAccumulator, b: _CheckAccumulator) -> _CheckAccumulator:
    out = copy.copy(a)
    out.max_r, out.max_scaled = max(a.max_r, b.max_r), max(a.max_scaled, b.max_scaled)
    if b.worst_ratio > a.worst_ratio:  # as in add: a later chunk wins only when it is worse
        out.worst_ratio, out.worst = b.worst_ratio, b.worst
    uncertainties = [u for u in (a.max_u, b.max_u) if u is not None]
    out.max_u = max(uncertainties) if uncertainties else None
    out.inconclusive, out.nonfinite = a.inconclusive or b.inconclusive, a.nonfinite or b.nonfinite
    if a.frames is not None:
        assert b.frames is not None  # the parts of one record count frames alike
        out.frames = a.frames.merged(b.frames)
    if a.values is not None:
        assert b.values is not None  # and keep their values alike
        out.values = a.values + b.values
    return out


@overload
def _merge_batches(a: _BatchMeans, b: _BatchMeans | None) -> _BatchMeans: ...
@overload
def _merge_batches(a: None, b: _BatchMeans | None) -> None: ...
def _merge_batches(a: _BatchMeans | None, b: _BatchMeans | None) -> _BatchMeans | None:
    if a is None:
        return None
    assert b is not None  # the parts of one record accumulate alike
    out = copy.copy(a)
    out.parts = a.parts + b.parts
    return out


def _merge_stats(a: _StatAccumulator, b: _StatAccumulator) -> _StatAccumulator:
    out = copy.copy(a)
    out.sums, out.count, out.masks = a.sums + b.sums, a.count + b.count, a.masks + b.masks
    out.lo = b.lo if a.lo is None else a.lo if b.lo is None else np.minimum(a.lo, b.lo)
    out.hi = b.hi if a.hi is None else a.hi if b.hi is None else np.maximum(a.hi, b.hi)
    out.u_max = b.u_max if a.u_max is None else a.u_max if b.u_max is None else np.maximum(a.u_max, b.u_max)
    # the parts of one record keep their values alike
    if a.values is not None:
        assert b.values is not None
        out.values = a.values + b.values
    if a.u_values is not None:
        assert b.u_values is not None
        out.u_values = a.u_values + b.u_values
    out.record = _merge_batches(a.record, b.record)
    if a.systematic is not None:
        assert b.systematic is not None  # measured data have it in every part
        (delta, bulk), (delta_b, bulk_b) = a.systematic, b.systematic
        out.systematic = (_merge_batches(delta, delta_b), _merge_batches(bulk, bulk_b))
    return out


_C = TypeVar("_C", invariance.Galilean, invariance.Rotation, invariance.Coordinates)


def _merge_comparison(a: _C | None, b: _C | None) -> _C | None:
    if a is None:
        return None
    assert b is not None  # the parts of one record compare alike
    out = copy.copy(a)
    out.max_change = {k: max(v, b.max_change[k]) for k, v in a.max_change.items()}
    out.worst = {k: max(v, b.worst[k]) for k, v in a.worst.items()}
    out.n_samples = a.n_samples + b.n_samples
    return out


# ---- small documents checked together: their samples stacked in one evaluation, then split ----

#: documents of fewer samples than this (one fixed block) are checked together: each is one
#: chunk and one block of the means, and every one of its samples is boosted and rotated
#: (docs/reference/spec.md §4), so stacking changes no choice of samples
_TOGETHER_BELOW = _BLOCK


def may_stack(document: Document) -> bool:
    """Whether :func:`check_together` may evaluate a validated document with others (a
    :attr:`~jumpcheck.bodies._base.Body.stackable` body, fewer than ``_TOGETHER_BELOW`` samples);
    a batch checks any other at once, rather than holding it until its task is read."""
    try:
        body, n = for_document(document), document.n_samples
    except Exception:  # checked (and its error reported) with the others
        return True
    return bool(body.stackable and n < _TOGETHER_BELOW)


def _stack_key(case: _Case) -> tuple[Any, ...] | None:
    """What cases must share to be evaluated together (None: the case is checked alone): the
    body and the plan of checks, the number of samples, the state's layout (its fields, shapes
    and broadcast values), the tolerances, the agent, passivity, the declared supplies' names
    and shapes, and the boosts' count. Measured data, records, lines along a sheet, material
    coordinates and per-sample output are checked alone."""
    body, n, options = case.body, case.n, case.options
    if not (body.stackable and 2 <= n < _TOGETHER_BELOW) or options.per_sample or case.span is not None:
        return None
    if case.measured or case.propagation is not None or case.over_record or case.bulk is not None:
        return None
    if case.plan.coordinates or body.line_element(case.state) is not None:
        return None
    if any(not isinstance(v, str) for v in case.from_record.values()):
        return None
    state = layout(case.state, n)
    if state is None:
        return None
    ids = [c.id for c in case.plan.infos] + ["galilean", "rotation"]
    declared = tuple((k, np.shape(v)[1:], np.shape(v)[0] == 1) for k, v in sorted(case.declared.items()))
    key = (
        body,
        id(case.plan),  # plans are cached: one object per body, void side and choice of checks
        n,
        state,
        tuple(case.tolerances.for_check(i) for i in ids),
        case.agent,
        case.passive,
        declared,
        tuple(sorted(case.implied)),
    )
    try:
        hash(key)
    except TypeError:  # a state field that is no array, state or plain value
        return None
    return key


def check_together(items: list[tuple[Document, str]], options: Options) -> list[CaseReport | None]:
    """The CaseReport of each validated document, small documents of one layout evaluated
    together (:func:`_stack_key`): their samples are concatenated, evaluated once with their
    boosts and rotation, and every per-sample result is split back into each document's own
    accumulators, which give exactly the report :func:`check_document` gives. None for a
    document to be checked alone (by :func:`check_document`, which then reports its error if
    it has one): one that cannot be set up, or whose group's evaluation fails."""
    out: list[CaseReport | None] = [None] * len(items)
    groups: dict[tuple[Any, ...], list[tuple[int, _Case]]] = {}
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for i, (document, source) in enumerate(items):
            try:
                case = _Case(for_document(document), document, options, None, together=True)
                key = _stack_key(case)
                if key is None:  # checked alone, here
                    case._invariance()
                    case.run()
                    out[i] = _annotated(case, document, source)
            except Exception:  # checked again alone, where its error is reported
                continue
            if key is not None:
                groups.setdefault(key, []).append((i, case))
        for members in groups.values():
            for part in _parts(members, options.chunk_size):
                try:
                    _run_together([case for _, case in part])
                    for i, case in part:
                        out[i] = _annotated(case, *items[i])
                except Exception:  # each is checked alone and reports its own error
                    for i, _ in part:
                        out[i] = None
    return out


def _annotated(case: _Case, document: Document, source: str) -> CaseReport:
    """:func:`check_document`'s report of a case that has run."""
    from .units import annotate

    report: CaseReport = annotate(case.report(source, None), document, case.given)
    return report


def _parts(members: list[tuple[int, _Case]], samples: int) -> Iterable[list[tuple[int, _Case]]]:
    """A group's cases in parts of about ``samples`` samples (a chunk of the engine's loop)."""
    size = max(1, whole_chunk(samples) // members[0][1].n)
    for start in range(0, len(members), size):
        yield members[start : start + size]


def _run_together(cases: list[_Case]) -> None:
    """:meth:`_Case.run` of cases of one :func:`_stack_key`, in one evaluation of their stacked
    samples, each case's accumulators filled with its own rows."""
    lead = cases[0]
    body, agent, n = lead.body, lead.agent, lead.n
    total = len(cases) * n
    stacked = concatenate([c.state for c in cases], n)
    _invariance_setup(cases, stacked)
    chunk = take(stacked, 0, total)
    ev = body.evaluate(chunk)
    sup = ev.supplies(agent)
    physical = ev.scales(agent)
    split = _Split(len(cases), n)
    for s in lead.compared:
        target = split.joined([rows(c.declared[s.name], 0, n) for c in cases])
        for q_name, accs in (
            (s.name, [c.against[s.name] for c in cases]),
            (s.alternative, [c.alternatives[s.name] for c in cases] if s.name in lead.alternatives else None),
        ):
            if accs is not None and q_name is not None:
                split.add(accs, [_compare(sup[q_name], target, physical, q_name, accs[0].rtol)])
    for info in lead.plan.infos:
        _check_together(cases, info, ev, sup, physical, split)
    _invariance_together(cases, chunk, sup, split)
    for key in lead.stats:
        accs_ = [c.stats[key] for c in cases]
        if key == "G":
            G, defined = release_rate(sup["A"], ev.kinematics.speed)
            split.stats(accs_, G, defined)
        else:
            split.stats(accs_, sup[key].value, None)


def _invariance_setup(cases: list[_Case], stacked: Any) -> None:
    """:meth:`_Case._invariance` of cases checked together: each case's boosts of its own
    velocity scale, its largest |X_t|² read from its rows of the stacked state (the same
    squares, and each case's maximum of them, as :func:`jumpcheck.invariance.velocity_scale`)."""
    lead = cases[0]
    body, plan, options, n = lead.body, lead.plan, lead.options, lead.n
    if plan.galilean:
        largest = np.zeros((len(cases), 0))
        for a in velocities(stacked):
            top = (
                invariance.squares(a).max(keepdims=True)
                if a.shape[0] == 1
                else invariance.squares(a).reshape(-1, n).max(axis=1)
            )
            largest = np.column_stack([largest, np.broadcast_to(top, (len(cases),))])
        for case, row in zip(cases, largest.tolist(), strict=True):
            v2 = 0.0
            for top in row:  # in the order of the arrays, as largest_speed_squared takes them
                v2 = max(v2, top)
            boosts = invariance.default_boosts(None, options.boosts, v=invariance.speed_of(v2))
            case.galilean = invariance.Galilean(body, boosts, case.tolerances, case.agent)
    if plan.rotation:
        for case in cases:
            case.rotation = invariance.Rotation(body, case.tolerances, agent=case.agent)


def _check_together(
    cases: list[_Case],
    info: CheckInfo,
    ev: Any,
    sup: dict[str, Jump],
    physical: Mapping[str, np.ndarray] | None,
    split: _Split,
) -> None:
    """:meth:`_Case._check` of one check for cases evaluated together."""
    lead = cases[0]
    plan, accs = lead.plan, [c.accs[info.id] for c in cases]
    if info.id in plan.supply_checks or info.record:
        return  # supply checks are compared above; a record check is n/a (_stack_key)
    if info.id in plan.sign_checks:
        if lead.passive:
            supply = plan.sign_checks[info.id]
            q = sup[supply]
            scale = _physical_scale(q, physical, supply, accs[0].rtol)
            split.add(accs, [Jump(np.minimum(q.value, 0.0), scale)])
        return
    result = ev.checks[info.id]
    if isinstance(result, str):
        for case in cases:
            case.na[info.id] = result
        return
    if isinstance(result, Partial):
        applies = split.any(np.broadcast_to(result.applies, (split.total,)))
        for case, any_sample in zip(cases, applies, strict=True):
            case.applied[info.id] = case.applied.get(info.id, False) or any_sample
            case.na.setdefault(f"{info.id}:reason", result.reason)
    split.add(accs, components(result))


def _invariance_together(cases: list[_Case], chunk: Any, sup: dict[str, Jump], split: _Split) -> None:
    """The boosts and the rotation of cases evaluated together: each case's own boosts at its
    own rows, every copy in one stacked evaluation (:func:`jumpcheck.invariance.add`)."""
    lead = cases[0]
    transforms: list[Any] = []
    boosts: list[np.ndarray] = []
    if lead.galilean is not None:
        times = lead.body.times(chunk)
        for b in range(len(lead.galilean.boosts)):
            per_case = np.array([c.galilean.boosts[b] for c in cases if c.galilean is not None])
            boosts.append(np.asfortranarray(np.repeat(per_case, split.n, axis=0)))
            transforms.append(boosting(boosts[-1], times))
    if lead.rotation is not None:
        transforms += lead.rotation.transforms()
    if not transforms:
        return
    copies = invariance.evaluate_transformed(lead.body, chunk, transforms, split.total, lead.agent)
    if lead.galilean is not None:
        galileans = [c.galilean for c in cases if c.galilean is not None]
        split.galilean(galileans, sup, copies[: len(boosts)], boosts)
    if lead.rotation is not None:
        rotations = [c.rotation for c in cases if c.rotation is not None]
        split.rotation(rotations, sup, copies[-1])


class _Split:
    """Per-sample results of ``k`` cases of ``n`` samples each, stacked, split back into each
    case's accumulators: what each case's own chunk would have added, by the same formulas on
    the same rows (maxima, minima and first worst samples per case; each case's block sums
    summed over its own rows, in its own order)."""

    def __init__(self, k: int, n: int):
        self.k, self.n, self.total = k, n, k * n

    def each(self, a: np.ndarray) -> np.ndarray:
        """A stacked per-sample array as (case, sample, ...)."""
        return np.broadcast_to(a, (self.total, *np.shape(a)[1:])).reshape(self.k, self.n, *np.shape(a)[1:])

    def any(self, a: np.ndarray) -> list[bool]:
        """Whether each case has a true sample of a stacked boolean array."""
        found: list[bool] = np.asarray(self.each(a).any(axis=1)).tolist()
        return found

    def joined(self, arrays: list[np.ndarray]) -> np.ndarray:
        """Each case's rows of an array (one row or ``n``) one after the other."""
        first = arrays[0]
        if first.shape[0] == 1 and all(a.shape[0] == 1 and np.array_equal(a, first) for a in arrays):
            return first
        return np.concatenate([np.broadcast_to(a, (self.n, *a.shape[1:])) for a in arrays])

    def add(self, accs: list[_CheckAccumulator], parts: list[Jump]) -> None:
        """:meth:`_CheckAccumulator.add` of each case's rows (its :meth:`~_CheckAccumulator.ratios`,
        which :meth:`~_CheckAccumulator._finite` equals where it applies; no uncertainties)."""
        r, scaled, ratio, nonfinite, _ = _fold(parts, self.total, accs[0].atol, accs[0].rtol, None)
        ratios = self.each(ratio)
        worst = ratios.argmax(axis=1)
        columns = zip(
            self.each(r).max(axis=1).tolist(),
            self.each(scaled).max(axis=1).tolist(),
            ratios[np.arange(self.k), worst].tolist(),
            worst.tolist(),
            self.any(nonfinite),
            strict=True,
        )
        for acc, (max_r, max_scaled, top, i, bad) in zip(accs, columns, strict=True):
            acc.max_r = max(acc.max_r, max_r)
            acc.max_scaled = max(acc.max_scaled, max_scaled)
            if top > acc.worst_ratio:
                acc.worst_ratio, acc.worst = top, i
            acc.nonfinite = acc.nonfinite or bad

    def stats(self, accs: list[_StatAccumulator], value: np.ndarray, defined: np.ndarray | None) -> None:
        """:meth:`_StatAccumulator.add` of each case's rows (no record, no uncertainties)."""
        value = np.broadcast_to(value, (self.total, *value.shape[1:]))
        shape = (-1, *([1] * (value.ndim - 1)))
        if defined is None:
            counts = [self.n] * self.k
            each = self.each(value)
            sums, lo, hi = each.sum(axis=1, keepdims=True), each.min(axis=1), each.max(axis=1)
        else:
            defined = np.broadcast_to(defined, (self.total,))
            masks = self.each(defined)
            counts = masks.sum(axis=1).tolist()
            sums = self.each(np.where(defined.reshape(shape), value, 0.0)).sum(axis=1, keepdims=True)
            lo = self.each(np.where(defined.reshape(shape), value, np.inf)).min(axis=1)
            hi = self.each(np.where(defined.reshape(shape), value, -np.inf)).max(axis=1)
        for k, acc in enumerate(accs):
            if defined is not None:
                acc.masks.append(np.array(masks[k]))
            acc.sums.append(sums[k])
            acc.count += counts[k]
            if counts[k]:
                acc.lo = lo[k] if acc.lo is None else np.minimum(acc.lo, lo[k])
                acc.hi = hi[k] if acc.hi is None else np.maximum(acc.hi, hi[k])

    def compare(self, comps: list[Any], name: str, change: np.ndarray, scale: np.ndarray) -> None:
        """``invariance._Comparison.compare`` of each case's rows."""
        total = self.total
        change = np.broadcast_to(change, (total,))
        bound = comps[0].atol + comps[0].rtol * np.broadcast_to(scale, (total,))
        ratio = np.divide(change, bound, out=np.where(change > 0, np.inf, 0.0), where=bound > 0)
        ratio = np.where(np.isfinite(change) & np.isfinite(bound), ratio, np.inf)
        change = np.where(np.isfinite(change), change, np.inf)
        columns = zip(
            self.each(change).max(axis=1).tolist(), self.each(ratio).max(axis=1).tolist(), strict=True
        )
        for comp, (top, worst) in zip(comps, columns, strict=True):
            comp.max_change[name] = max(comp.max_change[name], top)
            comp.worst[name] = max(comp.worst[name], worst)

    def galilean(
        self,
        comps: list[invariance.Galilean],
        sup: dict[str, Jump],
        boosted: list[dict[str, Jump]],
        boosts: list[np.ndarray],
    ) -> None:
        """``invariance.Galilean.compare_copies`` of each case's rows, under its own boosts."""
        lead, n = comps[0], self.n
        P = sup["P"].value
        P_size = norm(P)
        for b, (C, b_sup) in enumerate(zip(boosts, boosted, strict=True)):
            for name in lead.invariant:
                a, q = sup[name], b_sup[name]
                self.compare(comps, name, magnitude(q.value - a.value), a.scale + q.scale)
            C_size = np.repeat(np.array([norm(c.boosts[b]) for c in comps]), n)
            # the shift P·C, row by row as each case's own dot product of P with its boost
            if P.flags.f_contiguous:
                shift_PC = dot(P, C)
            else:
                shift_PC = np.concatenate(
                    [dot(P[k * n : (k + 1) * n], c.boosts[b]) for k, c in enumerate(comps)]
                )
            for name in lead.shifted:
                a, q = sup[name], b_sup[name]
                shift = q.value - a.value - shift_PC
                self.compare(comps, name, np.abs(shift), a.scale + q.scale + P_size * C_size)
        for comp in comps:
            comp.n_samples += n

    def rotation(
        self, comps: list[invariance.Rotation], sup: dict[str, Jump], rotated: dict[str, Jump]
    ) -> None:
        """``invariance.Rotation.compare_copies`` of each case's rows."""
        lead = comps[0]
        for name in lead.vectors:
            a, b = sup[name], rotated[name]
            self.compare(comps, name, norm(b.value - a.value @ lead.Q.T), a.scale + b.scale)
        for name in lead.scalars:
            a, b = sup[name], rotated[name]
            self.compare(comps, name, np.abs(b.value - a.value), a.scale + b.scale)
        for comp in comps:
            comp.n_samples += self.n


__all__ = [
    "DEFAULT_CHUNK",
    "INVARIANCE",
    "OVER",
    "WORST_BOOSTED",
    "Options",
    "Span",
    "Tally",
    "batch_size",
    "check_document",
    "check_together",
    "declared_supplies",
    "evaluate_case",
    "may_stack",
    "merge",
    "whole_chunk",
]
