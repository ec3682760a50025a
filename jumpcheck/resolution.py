"""Resolution series: runs of one problem at several resolutions (docs/reference/spec.md §9, "Resolution
series").

Each run's record means of the supplies (as the report gives them, with their batch-means
standard errors for extracted data) are compared across resolutions: the observed order of
convergence from the three finest runs, the Richardson-extrapolated value, Roache's
grid-convergence index (GCI; ASME V&V 20) and the asymptotic-range indicator, and a verdict on
the extrapolated value against the declared supply, the equivalence rule of docs/reference/spec.md §9 with
``u = √(GCI² + u_stat²)``.

The order follows the iterative procedure of Celik et al. (2008, J. Fluids Eng. 130, 078001),
which handles refinement ratios that differ between the grids: with ``h1 < h2 < h3``,
``r21 = h2/h1``, ``r32 = h3/h2``, ``ε21 = φ2 − φ1``, ``ε32 = φ3 − φ2`` and ``s = sign(ε32/ε21)``,

    p = |ln|ε32/ε21| + q(p)| / ln r21,     q(p) = ln((r21^p − s) / (r32^p − s)),

    φ_ext = (r21^p φ1 − φ2) / (r21^p − 1),   GCI_fine = Fs |ε21| / (r21^p − 1),

with Fs = 1.25 (three or more runs) or 3 (two runs, the order assumed: ``order``). GCIs are in
the supply's units (Celik's relative GCI is GCI / |φ1|, also reported): a supply that vanishes
(P at a free discontinuity) has no relative error. Everything is vectorized over the
components of a supply; the only loops are over the few runs and over the fixed-point steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike

from ._types import Document, FloatArray
from ._version import __version__
from .errors import JumpcheckError, internal_errors
from .report import EXIT_FAIL, EXIT_INCONCLUSIVE, EXIT_OK, REPORT_FORMAT, Status, SupplyStats, plain

if TYPE_CHECKING:
    from .bodies._base import Body
    from .engine import Options

#: Roache's safety factors: three or more runs (observed order), two runs (assumed order)
FS_OBSERVED = 1.25
FS_ASSUMED = 3.0
#: the coverage k of the equivalence rule (docs/reference/spec.md §9)
COVERAGE = 3.0
#: docs/reference/spec.md §9: the default tolerance of a measured supply, a fraction of its scale
MEASURED_RTOL = 0.05
#: the asymptotic range: every computable indicator GCI_coarse / (r^p GCI_fine) within
#: [1 / (1 + a), 1 + a] (with r = 2 this allows the observed order to differ by about 0.32)
ASYMPTOTIC_TOL = 0.25
#: a series whose runs all agree to this fraction of the tolerance passes however it converges
NEGLIGIBLE = 1e-3
#: differences below this many rounding units of the values are not resolved (exact data)
ROUNDING = 64 * np.finfo(float).eps

#: how a component's series converges
MONOTONE, OSCILLATORY, DIVERGING, NOISE, ASSUMED = (
    "monotone",
    "oscillatory",
    "diverging",
    "within noise",
    "assumed order",
)


def _fixed_point(
    ratio: FloatArray, s: FloatArray, r21: float, r32: float, steps: int = 200
) -> tuple[np.ndarray, np.ndarray]:
    """Celik's iteration ``p ← |ln|ratio| + q(p)| / ln r21`` from ``q = 0``; (p, converged)."""
    lr = np.log(np.abs(ratio))
    p = np.abs(lr) / math.log(r21)
    done = np.zeros(p.shape, dtype=bool)
    for _ in range(steps):
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            q = np.log((r21**p - s) / (r32**p - s))
            new = np.abs(lr + q) / math.log(r21)
        step = np.abs(new - p)
        p = np.where(done, p, new)
        done |= step <= 1e-13 * np.maximum(1.0, np.abs(new))
        if done.all():
            break
    return p, done & np.isfinite(p)


def _bisection(ratio: FloatArray, s: FloatArray, r21: float, r32: float, steps: int = 200) -> np.ndarray:
    """The root of ``p ln r21 − ln|ratio| − q(p) = 0`` in (0, 64], where the fixed point does
    not settle (r32 much larger than r21 makes it repel) or settles on a root of the other
    branch of Celik's absolute value; NaN where there is no root."""

    def f(p: FloatArray) -> FloatArray:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return p * math.log(r21) - np.log(np.abs(ratio)) - np.log((r21**p - s) / (r32**p - s))

    lo = np.full(np.shape(ratio), 1e-9)
    hi = np.full(np.shape(ratio), 64.0)
    flo = f(lo)
    ok = np.sign(flo) != np.sign(f(hi))
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        left = np.sign(fm) == np.sign(flo)
        lo, flo = np.where(left, mid, lo), np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    return np.where(ok, 0.5 * (lo + hi), np.nan)


def observed_order(phi1: ArrayLike, phi2: ArrayLike, phi3: ArrayLike, r21: float, r32: float) -> np.ndarray:
    """The observed order p of three solutions, finest first, with refinement ratios
    ``r21 = h2/h1`` and ``r32 = h3/h2`` (Celik et al. 2008, eqs. 3-5): Celik's fixed-point
    iteration, and a bisection of the same equation where the iteration does not converge.
    For uniform refinement (``r21 == r32``) it is ``ln|ε32/ε21| / ln r``. NaN where the two
    differences vanish or p has no positive solution."""
    phi1, phi2, phi3 = (np.asarray(v, dtype=float) for v in (phi1, phi2, phi3))
    e21, e32 = phi2 - phi1, phi3 - phi2
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = e32 / e21
    s = np.sign(ratio)
    valid = np.isfinite(ratio) & (ratio != 0)
    ratio = np.where(valid, ratio, 1.0)
    s = np.where(valid, s, 1.0)
    p, converged = _fixed_point(ratio, s, r21, r32)
    # Celik's |·| admits a root of ln|ratio| + q(p) = -p ln r21 too: keep only true roots
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        residual = p * math.log(r21) - np.log(np.abs(ratio)) - np.log((r21**p - s) / (r32**p - s))
    converged &= np.abs(residual) <= 1e-9 * np.maximum(1.0, p * math.log(r21))
    if not converged.all():
        p = np.where(converged, p, _bisection(ratio, s, r21, r32))
    return np.where(valid, p, np.nan)


def extrapolated(phi1: ArrayLike, phi2: ArrayLike, r21: float, p: ArrayLike) -> np.ndarray:
    """Richardson's extrapolation ``(r21^p φ1 − φ2) / (r21^p − 1)`` (Celik et al. 2008, eq. 6)."""
    rp = np.power(r21, p)
    return (rp * np.asarray(phi1, float) - np.asarray(phi2, float)) / (rp - 1.0)


def gci(
    phi1: ArrayLike, phi2: ArrayLike, r21: float, p: ArrayLike, safety: float = FS_OBSERVED
) -> np.ndarray:
    """Roache's grid-convergence index of the fine solution, in the solution's units:
    ``Fs |φ2 − φ1| / (r21^p − 1)`` (Celik et al. 2008, eq. 7, times |φ1|)."""
    return safety * np.abs(np.asarray(phi2, float) - np.asarray(phi1, float)) / (np.power(r21, p) - 1.0)


def asymptotic_ratio(
    phi1: ArrayLike, phi2: ArrayLike, phi3: ArrayLike, r21: float, r32: float, p: ArrayLike
) -> np.ndarray:
    """Roache's asymptotic-range indicator ``GCI_32 / (r21^p GCI_21)`` with order p (GCIs in the
    solution's units): 1 in the asymptotic range. With p the observed order of these three
    solutions it is 1 by construction; it tells something with an assumed order, or on a
    coarser triple with the finer triple's order."""
    g21 = gci(phi1, phi2, r21, p, 1.0)
    g32 = gci(phi2, phi3, r32, p, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return g32 / (np.power(r21, p) * g21)


@dataclass(frozen=True)
class Series:
    """One supply over the runs (finest first), component by component, and its verdict."""

    name: str
    #: "scalar" or "vector"
    kind: str
    #: record means, runs × components
    values: np.ndarray
    #: their statistical standard errors (None: exact data)
    stderr: np.ndarray | None
    #: per component: how the series converges (MONOTONE, OSCILLATORY, DIVERGING, NOISE, ASSUMED)
    convergence: list[str]
    #: per component: the observed (or assumed) order, NaN where none
    order: np.ndarray
    #: per component: the extrapolated value (the finest value where nothing is extrapolated)
    extrapolated: np.ndarray
    #: per component: the numerical uncertainty (GCI_fine, or the conservative bounds below)
    gci: np.ndarray
    safety_factor: float
    #: per component: GCI / |φ1| and |φ_ext − φ1| / |φ_ext| (None where the value vanishes)
    gci_relative: list[float | None]
    extrapolated_relative_error: list[float | None]
    #: per component: the asymptotic-range indicators that could be computed, and the judgement
    asymptotic_ratio: np.ndarray
    asymptotic_ratio_coarse: np.ndarray
    asymptotic: list[bool | None]
    #: per component: u = √(GCI² + u_stat²) of the extrapolated value
    uncertainty: np.ndarray
    #: the coarser triples (runs i, i+1, i+2 for i ≥ 1): their observed order and extrapolation
    coarser: list[dict[str, Any]] = field(default_factory=list)
    verdict: dict[str, Any] | None = None

    def _out(self, a: Any) -> Any:
        a = plain(np.asarray(a) if not isinstance(a, list) else a)
        return a if self.kind == "vector" else a[0]

    def to_dict(self) -> dict[str, Any]:
        clean: Callable[[Any], float | None] = lambda x: None if x is None or not np.isfinite(x) else float(x)  # noqa: E731
        out: dict[str, Any] = {
            "kind": self.kind,
            "values": [self._out(v) for v in self.values],
            "stderr": None if self.stderr is None else [self._out(v) for v in self.stderr],
            "convergence": self._out(self.convergence),
            "observed_order": self._out([clean(v) for v in self.order]),
            "extrapolated": self._out(self.extrapolated),
            "gci": self._out(self.gci),
            "safety_factor": self.safety_factor,
            "gci_relative": self._out(self.gci_relative),
            "extrapolated_relative_error": self._out(self.extrapolated_relative_error),
            "asymptotic_ratio": self._out([clean(v) for v in self.asymptotic_ratio]),
            "asymptotic_ratio_coarse": self._out([clean(v) for v in self.asymptotic_ratio_coarse]),
            "asymptotic": self._out(self.asymptotic),
            "uncertainty": self._out(self.uncertainty),
            "coarser": [
                {
                    "runs": c["runs"],
                    "observed_order": self._out([clean(v) for v in c["order"]]),
                    "convergence": self._out(c["convergence"]),
                    "extrapolated": self._out(c["extrapolated"]),
                }
                for c in self.coarser
            ],
        }
        if self.verdict is not None:
            out["verdict"] = plain(self.verdict)
        return out


def _unresolved(
    e21: FloatArray, se1: ArrayLike, se2: ArrayLike, r21: float, order: float | None
) -> FloatArray:
    """The numerical uncertainty of a finest pair whose difference is not resolved: the two-run
    GCI (Fs = 3) of the difference or of its noise, whichever is larger, with the order assumed
    (``order``, else 1: a small change across a small refinement ratio is no small error)."""
    p = 1.0 if order is None else float(order)
    return FS_ASSUMED * np.maximum(np.abs(e21), np.hypot(se1, se2)) / (r21**p - 1.0)


def _triple(
    values: FloatArray,
    stderr: FloatArray | None,
    r21: float,
    r32: float,
    coverage: float,
    floor: FloatArray,
    order: float | None = None,
) -> tuple[list[str], FloatArray, FloatArray, FloatArray]:
    """(convergence, order, extrapolated, gci) of the three finest rows of ``values``
    (runs × components), with the observed order."""
    phi1, phi2, phi3 = values[0], values[1], values[2]
    e21, e32 = phi2 - phi1, phi3 - phi2
    se = stderr if stderr is not None else np.zeros_like(values)
    noise21 = coverage * np.hypot(se[0], se[1]) + floor
    noise32 = coverage * np.hypot(se[1], se[2]) + floor
    p = observed_order(phi1, phi2, phi3, r21, r32)
    resolved = np.abs(e21) > noise21
    oscillatory = resolved & (np.abs(e32) > noise32) & (e21 * e32 < 0)
    # a converging series has |ε32/ε21| above its limit at p -> 0, ln r32 / ln r21
    with np.errstate(invalid="ignore", divide="ignore"):
        slow = np.abs(e32 / e21) <= math.log(r32) / math.log(r21)
        diverging = resolved & ~oscillatory & (slow | ~np.isfinite(p))
    monotone = resolved & ~oscillatory & ~diverging
    convergence = np.select([monotone, oscillatory, diverging], [MONOTONE, OSCILLATORY, DIVERGING], NOISE)
    spread = np.ptp(values[:3], axis=0)
    unresolved = _unresolved(e21, se[0], se[1], r21, order)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        ext = np.where(monotone, extrapolated(phi1, phi2, r21, p), phi1)
        u = np.where(monotone, gci(phi1, phi2, r21, p), np.where(resolved, FS_ASSUMED * spread, unresolved))
    return [str(c) for c in convergence], np.where(monotone, p, np.nan), ext, u


def analyse(
    name: str,
    values: ArrayLike,
    h: ArrayLike,
    *,
    stderr: ArrayLike | None = None,
    order: float | None = None,
    coverage: float = COVERAGE,
    asymptotic_tol: float = ASYMPTOTIC_TOL,
    kind: str | None = None,
) -> Series:
    """The convergence of one supply's values (runs × components, or one value per run) at node
    spacings ``h`` (any order: sorted here, finest first), with their standard errors.

    Three or more runs: the observed order from the three finest (Celik's procedure), Fs = 1.25;
    two runs: ``order`` is assumed, Fs = 3. Per component:

    - ``within noise``: the finest two differ by no more than ``coverage`` standard errors
      (or rounding): nothing is extrapolated, and the uncertainty is the two-run GCI (Fs = 3,
      the order ``order`` or else 1 assumed) of that difference or of its noise, if larger;
    - ``oscillatory`` (ε21 and ε32 of opposite signs) and ``diverging`` (the differences do not
      shrink fast enough for any positive order): nothing is extrapolated, the uncertainty is
      three times the range of the three finest values, and a verdict can fail but not pass;
    - ``monotone``: the order, the extrapolation and GCI_fine. The asymptotic range is judged
      where an indicator tells something: with ``order`` (the formal order) from the three
      finest runs, and with four or more runs from the next triple with the fine order (which
      must not oscillate or diverge itself).
    """
    values, h, se, kind = _series_input(name, values, h, stderr, kind)
    r = h[1:] / h[:-1]
    floor = ROUNDING * np.max(np.abs(values), axis=0)
    runs, comps = values.shape
    nan = np.full(comps, np.nan)
    coarser: list[dict[str, Any]] = []
    if runs == 2:
        convergence, order_out, ext, u_num = _two_runs(values, se, r[0], order, coverage, floor)
        ratio, ratio_coarse, safety = nan, nan, FS_ASSUMED
    else:
        convergence, order_out, ext, u_num = _triple(values, se, r[0], r[1], coverage, floor, order)
        safety = FS_OBSERVED
        monotone = np.array([c == MONOTONE for c in convergence])
        ratio = nan
        if order is not None:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                ratio = np.where(monotone, asymptotic_ratio(*values[:3], r[0], r[1], float(order)), np.nan)  # type: ignore[call-arg]
        ratio_coarse = nan
        if runs >= 4:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                ratio_coarse = np.where(
                    monotone, asymptotic_ratio(values[1], values[2], values[3], r[1], r[2], order_out), np.nan
                )
        coarser = _coarser_triples(values, se, r, coverage, floor)
    asymptotic = _asymptotic(convergence, ratio, ratio_coarse, coarser, asymptotic_tol)
    u_stat = se[0] if se is not None else np.zeros(comps)
    phi1 = values[0]

    def relative(num: FloatArray, den: FloatArray) -> list[float | None]:
        pairs = zip(num, den, strict=True)
        return [float(a / abs(b)) if b != 0 and np.isfinite(a) else None for a, b in pairs]

    return Series(
        name=name,
        kind=kind,
        values=values,
        stderr=se,
        convergence=list(convergence),
        order=order_out,
        extrapolated=ext,
        gci=u_num,
        safety_factor=safety,
        gci_relative=relative(u_num, phi1),
        extrapolated_relative_error=relative(np.abs(ext - phi1), ext),
        asymptotic_ratio=ratio,
        asymptotic_ratio_coarse=ratio_coarse,
        asymptotic=asymptotic,
        uncertainty=np.hypot(u_num, u_stat),
        coarser=coarser,
    )


def _two_runs(
    values: FloatArray,
    se: FloatArray | None,
    r21: float,
    order: float | None,
    coverage: float,
    floor: FloatArray,
) -> tuple[list[str], FloatArray, FloatArray, FloatArray]:
    """Two runs: the convergence (assumed order, or within noise), the order, the extrapolation
    and the two-run GCI (Fs = 3) per component; ``order`` is required."""
    if order is None:
        raise JumpcheckError(
            "two runs give no observed order: give the formal order (--order), or a third run",
            field="order",
        )
    p = np.full(values.shape[1], float(order))
    e21 = values[1] - values[0]
    noise = coverage * (np.hypot(se[0], se[1]) if se is not None else 0.0) + floor
    resolved = np.abs(e21) > noise
    convergence = [ASSUMED if ok else NOISE for ok in resolved]
    ext = np.where(resolved, extrapolated(values[0], values[1], r21, p), values[0])
    # mypy maps a star argument of unknown length (a union of tuples, an array) onto every
    # parameter, so the positional arguments after it are too many (mypy's limitation)
    unresolved = _unresolved(e21, *((se[0], se[1]) if se is not None else (0.0, 0.0)), r21, order)  # type: ignore[call-arg]
    u_num = np.where(resolved, gci(values[0], values[1], r21, p, FS_ASSUMED), unresolved)
    return convergence, np.where(resolved, p, np.nan), ext, u_num


def _coarser_triples(
    values: FloatArray, se: FloatArray | None, r: FloatArray, coverage: float, floor: FloatArray
) -> list[dict[str, Any]]:
    """With four runs or more: the order, convergence and extrapolation of each coarser triple."""
    coarser: list[dict[str, Any]] = []
    for i in range(1, values.shape[0] - 2):
        conv_i, p_i, ext_i, _ = _triple(
            values[i:], None if se is None else se[i:], r[i], r[i + 1], coverage, floor
        )
        coarser.append(
            {"runs": [i, i + 1, i + 2], "order": p_i, "convergence": conv_i, "extrapolated": ext_i}
        )
    return coarser


def _series_input(
    name: str, values: ArrayLike, h: ArrayLike, stderr: ArrayLike | None, kind: str | None
) -> tuple[FloatArray, FloatArray, FloatArray | None, str]:
    """:func:`analyse`'s input checked and sorted finest first: (values (runs, comps), h, standard
    errors or None, kind)."""
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
        kind = kind or "scalar"
    kind = kind or "vector"
    h = np.asarray(h, dtype=float)
    if h.shape != (values.shape[0],):
        raise JumpcheckError(f"{values.shape[0]} runs but {h.size} resolutions", field="h")
    if values.shape[0] < 2:
        raise JumpcheckError("a resolution series needs two runs or more", field="runs")
    if not np.all(np.isfinite(values)):
        raise JumpcheckError("every value of a series must be a finite number", field=name)
    if not np.all(np.isfinite(h)) or np.any(h <= 0):
        raise JumpcheckError("every node spacing must be a positive number", field="h")
    sort = np.argsort(h, kind="stable")
    h, values = h[sort], values[sort]
    if np.any(np.diff(h) <= 1e-12 * h[1:]):
        raise JumpcheckError(
            "two runs have the same resolution: a series needs different node spacings", field="h"
        )
    se = None if stderr is None else np.asarray(stderr, dtype=float).reshape(values.shape)[sort]
    return values, h, se, kind


def _asymptotic(
    convergence: Sequence[str],
    ratio: FloatArray,
    ratio_coarse: FloatArray,
    coarser: list[dict[str, Any]],
    asymptotic_tol: float,
) -> list[bool | None]:
    """Per component, whether the runs are in the asymptotic range (None: nothing tells)."""
    asymptotic: list[bool | None] = []
    for j, conv in enumerate(convergence):
        ratios = [x[j] for x in (ratio, ratio_coarse) if np.isfinite(x[j])]
        # a coarser triple that oscillates or diverges is not in the asymptotic range either
        coarse_bad = bool(coarser) and coarser[0]["convergence"][j] in (OSCILLATORY, DIVERGING)
        if conv in (OSCILLATORY, DIVERGING) or (conv == MONOTONE and coarse_bad):
            asymptotic.append(False)
        elif not ratios:
            asymptotic.append(None)
        else:
            asymptotic.append(all(1.0 / (1.0 + asymptotic_tol) <= x <= 1.0 + asymptotic_tol for x in ratios))
    return asymptotic


def equivalence(deviation: float, u: float, tau: float, coverage: float = COVERAGE) -> dict[str, Any]:
    """docs/reference/spec.md §9's equivalence rule: ``pass`` when ``|d| + k·u ≤ τ``, ``fail`` when
    ``|d| − k·u > τ``, else ``inconclusive``; with the smallest τ that would pass (``|d| + k·u``)
    and the largest that would fail (any τ below ``|d| − k·u``; None when no τ ≥ 0 would)."""
    d = abs(float(deviation))
    band = coverage * float(u)
    status = Status.PASS if d + band <= tau else Status.FAIL if d - band > tau else Status.INCONCLUSIVE
    return {
        "status": status.value,
        "deviation": d,
        "uncertainty": float(u),
        "tolerance": float(tau),
        "tau_pass": d + band,
        "tau_fail": d - band if d - band > 0 else None,
    }


def verdict(
    series: Series, declared: ArrayLike, scale: float, rtol: float, atol: float, coverage: float = COVERAGE
) -> dict[str, Any]:
    """The equivalence verdict of the extrapolated value against ``declared``; τ = atol + rtol ·
    scale. A series that is oscillatory, diverging or outside the asymptotic range cannot pass
    (such a pass becomes ``inconclusive``, with the reason) unless all its runs agree to
    ``NEGLIGIBLE`` τ, when how it converges cannot matter; it can fail."""
    declared = np.broadcast_to(np.asarray(declared, dtype=float), series.extrapolated.shape)
    d = float(np.linalg.norm(series.extrapolated - declared))
    u = float(np.linalg.norm(series.uncertainty))
    tau = atol + rtol * scale
    out = equivalence(d, u, tau, coverage)
    out.update(
        declared=declared if series.kind == "vector" else float(declared[0]),
        scale=scale,
        rtol=rtol,
        atol=atol,
        coverage=coverage,
    )
    # how a series converges cannot decide a verdict when all its runs agree to NEGLIGIBLE τ
    decides = np.ptp(series.values, axis=0) > NEGLIGIBLE * tau
    reasons: list[str] = []
    minor: list[str] = []
    for label, bad in (("oscillates", OSCILLATORY), ("diverges", DIVERGING)):
        for keep, where in ((reasons, decides), (minor, ~decides)):
            comps = [j for j, c in enumerate(series.convergence) if c == bad and where[j]]
            if comps:
                keep.append(f"{_which(series, comps)} {label} with refinement: nothing is extrapolated")
    for keep, where in ((reasons, decides), (minor, ~decides)):
        outside = [
            j
            for j, a in enumerate(series.asymptotic)
            if a is False and series.convergence[j] == MONOTONE and where[j]
        ]
        if outside:
            keep.append(
                f"{_which(series, outside)} outside the asymptotic range "
                "(GCI_coarse / (r^p GCI_fine) differs from 1)"
            )
    if reasons and out["status"] == Status.PASS.value:
        out["status"] = Status.INCONCLUSIVE.value
    if minor:
        reasons.append(", ".join(minor) + f", but all runs agree to {NEGLIGIBLE:g} τ, which does not decide")
    if reasons:
        out["reason"] = "; ".join(reasons)
    return out


def _which(series: Series, comps: list[int]) -> str:
    if series.kind != "vector":
        return series.name
    return f"{series.name}[{','.join('xyz'[j] if j < 3 else str(j) for j in comps)}]"


# --------------------------------------------------------------------------- documents


@dataclass(frozen=True)
class Run:
    """One run of the series: its source, its resolution and its record's supplies."""

    source: str
    name: str | None
    h: float
    #: nodes of the field document (None for a jump document)
    nodes: int | None
    #: frames used and the time span of the record
    samples: int
    t: tuple[float, float] | None
    case: Any
    document: Document

    def to_dict(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "name": self.name,
            "h": self.h,
            "nodes": self.nodes,
            "samples": self.samples,
            "t": None if self.t is None else list(self.t),
        }


@dataclass(frozen=True)
class ConvergenceReport:
    """The outcome of ``jumpcheck converge``: the runs (finest first), each supply's series."""

    runs: list[Run]
    supplies: dict[str, Series]
    coverage: float = COVERAGE
    order: float | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def ratios(self) -> list[float]:
        return [b.h / a.h for a, b in zip(self.runs, self.runs[1:], strict=False)]

    @property
    def status(self) -> Status:
        statuses = [s.verdict["status"] for s in self.supplies.values() if s.verdict is not None]
        if Status.FAIL.value in statuses:
            return Status.FAIL
        if Status.INCONCLUSIVE.value in statuses:
            return Status.INCONCLUSIVE
        return Status.PASS

    @property
    def passed(self) -> bool:
        return self.status == Status.PASS

    @property
    def exit_code(self) -> int:
        codes = {Status.PASS: EXIT_OK, Status.FAIL: EXIT_FAIL, Status.INCONCLUSIVE: EXIT_INCONCLUSIVE}
        return codes[self.status]

    def to_dict(self) -> dict[str, Any]:
        return {
            "tool": "jumpcheck",
            "version": __version__,
            "report_format": REPORT_FORMAT,
            "command": "converge",
            "passed": self.passed,
            "status": self.status.value,
            "coverage": self.coverage,
            "order": self.order,
            "runs": [r.to_dict() for r in self.runs],
            "ratios": self.ratios,
            "supplies": {k: s.to_dict() for k, s in self.supplies.items()},
            "notes": list(self.notes),
        }

    def __str__(self) -> str:
        from .render.converge import render

        return render(self)


def _params(document: Document) -> dict[str, Any]:
    params = getattr(document, "params", None)
    if params is None:
        return {}
    if hasattr(params, "model_dump"):
        return params.model_dump(exclude_none=True)
    names = getattr(params, "__slots__", ())
    return {k: getattr(params, k) for k in names if getattr(params, k) is not None}


def _reservoirs(document: Document) -> tuple[bool, ...]:
    sides = (getattr(document, side, None) for side in ("plus", "minus"))
    return tuple(bool(getattr(side, "reservoir", False)) for side in sides)


def _same_problem(docs: Sequence[tuple[Any, str]]) -> None:
    """Runs of one problem: the same body (and model), the same parameters, the same reservoir
    sides, and (field documents) the same body length; else JumpcheckError naming the run."""
    first, src0 = docs[0]
    p0 = _params(first)
    for doc, src in docs[1:]:
        if doc.body != first.body or getattr(doc, "model", None) != getattr(first, "model", None):
            raise JumpcheckError(
                f"body {doc.body!r} is not that of {src0} ({first.body!r}): the runs of a "
                "series are of one problem",
                source=src,
                field="body",
            )
        p = _params(doc)
        if set(p) != set(p0):
            raise JumpcheckError(
                f"params {sorted(p)} are not those of {src0} ({sorted(p0)})", source=src, field="params"
            )
        for key, value in p.items():
            a, b = np.asarray(value, dtype=float), np.asarray(p0[key], dtype=float)
            if a.shape != b.shape or not np.allclose(a, b, rtol=1e-9, atol=0.0):
                raise JumpcheckError(
                    f"{np.ravel(a)[:3].tolist()} differs from {src0}'s "
                    f"{np.ravel(b)[:3].tolist()}: the runs of a series are of one problem",
                    source=src,
                    field=f"params.{key}",
                )
        if _reservoirs(doc) != _reservoirs(first):
            raise JumpcheckError(
                f"its reservoir sides are not those of {src0}", source=src, field="reservoir"
            )
        f, f0 = (getattr(getattr(d, "fields", None), "s", None) for d in (doc, first))
        if f is not None and f0 is not None:
            length, length0 = float(f[-1] - f[0]), float(f0[-1] - f0[0])
            if not math.isclose(length, length0, rel_tol=1e-6):
                raise JumpcheckError(
                    f"the body spans {length:.6g} in s, {src0}'s {length0:.6g}: the runs "
                    "of a series are of one problem",
                    source=src,
                    field="fields.s",
                )


def supply_scale(document: Document, options: Options, name: str, declared: ArrayLike) -> float:
    """The physical scale of the supply ``name`` on which its tolerance is stated: the record mean
    of its Galilean-invariant scale (docs/reference/spec.md §9,
    :func:`jumpcheck.kernels.supplies.physical_scales`;
    ``G``'s is ``A``'s over the speed), as the record verdicts of ``validate`` take it. A body
    without physical scales (none of the built-in ones) falls back on the sum of the norms of the
    supply's terms plus ``|declared|`` (docs/reference/spec.md §5)."""
    from ._case import case_agent
    from .bodies import for_document
    from .bodies._base import take
    from .engine import whole_chunk

    body = for_document(document)
    state = body.state(document)
    agent, state = case_agent(body, state, document, options)
    total, count, fallback = 0.0, 0, False
    n = document.n_samples
    size = whole_chunk(options.chunk_size)  # the engine's chunks
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for start in range(0, n, size):
            stop = min(n, start + size)
            ev = body.evaluate(take(state, start, stop))
            m = stop - start
            physical = ev.scales(agent)
            key = "A" if name == "G" else name
            if physical is not None and key in physical:
                scale = np.broadcast_to(physical[key], (m,))
                if name == "G":
                    speed = np.broadcast_to(ev.kinematics.speed, (m,))
                    moving = speed > 0
                    total += float(np.sum(scale[moving] / speed[moving]))
                    count += int(moving.sum())
                    continue
            else:
                fallback = True
                scale = np.broadcast_to(ev.supplies(agent)[name].scale, (m,))
            total += float(np.sum(scale))
            count += m
    mean = total / max(count, 1)
    if fallback:
        mean += float(np.linalg.norm(np.mean(np.atleast_1d(declared), axis=0)))
    return mean


def _resolution(doc: Document) -> tuple[float | None, int | None]:
    """(mean node spacing, node count) of a field document's ``fields.s`` (a sheet's: of its
    ``fields.lam``, the median nearest-node distance); of an extracted jump
    document, what its extraction recorded (``extraction.resolution``); (None, None) else."""
    s = getattr(getattr(doc, "fields", None), "s", None)
    lam = getattr(getattr(doc, "fields", None), "lam", None)
    if lam is not None:  # a sheet's nodes: the median distance to the nearest node, as extracted
        from .extraction.sheet import node_spacing

        return node_spacing(lam), int(lam.shape[0])
    if s is None:
        extraction = getattr(doc, "extraction", None)
        grid = extraction.get("resolution") if isinstance(extraction, Mapping) else None
        # (a sheet's extraction records its spacing in λ, as its field document gives it)
        h = grid.get("h_lam", grid.get("h")) if isinstance(grid, Mapping) else None
        nodes = grid.get("nodes") if isinstance(grid, Mapping) else None
        if isinstance(h, (int, float)) and math.isfinite(h) and h > 0:
            return float(h), int(nodes) if isinstance(nodes, int) else None
        return None, None
    s = np.asarray(s, dtype=float)
    return float((s[-1] - s[0]) / (s.size - 1)), int(s.size)


def converge(
    runs: Iterable[Any],
    *,
    h: Sequence[float] | None = None,
    nodes: Sequence[int] | None = None,
    order: float | None = None,
    expect: Mapping[str, Any] | Iterable[str] | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    coverage: float = COVERAGE,
    asymptotic_tol: float = ASYMPTOTIC_TOL,
    agent: Any = None,
    extraction: Any = None,
    mapping: Any = None,
    model: Any = None,
    limits: Any = None,
) -> ConvergenceReport:
    """The resolution series of ``runs`` (paths, trees or documents; field documents are
    extracted with ``extraction``, jump documents taken as they are) of one problem.

    The resolution is each field document's node spacing (``fields.s``), or ``h`` (one per run),
    or ``nodes`` (node counts of grids of one length: ``h ∝ 1/(nodes − 1)``); a jump document
    records none and needs one of them. Each supply's record mean is analysed by
    :func:`analyse`; each declared supply (``expect``, as for :func:`jumpcheck.check`, over the
    finest document's ``supplies``) gets the verdict of :func:`verdict` on the tolerance
    ``atol + rtol · supply_scale`` (``rtol``: given, else the finest document's tolerance for
    the supply's check, else 0.05; ``atol``: given, else the document's, else 1e-12).

    Bad input raises :class:`~jumpcheck.errors.JumpcheckError` naming the run and the field.
    """
    from .documents import trusted_models, validated
    from .limits import DEFAULT

    with internal_errors():
        models = trusted_models(model)
    limits = limits if limits is not None else DEFAULT
    documents = []
    with internal_errors():
        for item in runs:
            documents.append(validated(item, limits, models, mapping))
    return converge_documents(
        documents,
        h=h,
        nodes=nodes,
        order=order,
        expect=expect,
        rtol=rtol,
        atol=atol,
        coverage=coverage,
        asymptotic_tol=asymptotic_tol,
        agent=agent,
        extraction=extraction,
        models=models,
    )


def converge_documents(
    documents: Sequence[tuple[Any, str]],
    *,
    h: Sequence[float] | None = None,
    nodes: Sequence[int] | None = None,
    order: float | None = None,
    expect: Mapping[str, Any] | Iterable[str] | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    coverage: float = COVERAGE,
    asymptotic_tol: float = ASYMPTOTIC_TOL,
    agent: Any = None,
    extraction: Any = None,
    models: tuple[str, ...] = (),
) -> ConvergenceReport:
    """:func:`converge` of validated documents, each with its source label."""
    from .engine import declared_supplies
    from .tolerances import ToleranceLayer, Tolerances

    h = _spacings(len(documents), h, nodes, order)
    _same_problem(documents)
    jumps = _jumps(documents, h, extraction, models)
    masks, notes = _common_span([doc for doc, *_ in jumps])
    built, options = _check_runs(jumps, masks, expect=expect, rtol=rtol, atol=atol, agent=agent)
    finest = built[0]
    declared = declared_supplies(finest.document, options)
    own = ToleranceLayer.from_model(finest.document.tolerance)
    layers = Tolerances((options.cli_tolerance, own, ToleranceLayer(MEASURED_RTOL, None)))
    rows = {s.name: s for s in _body(finest.document).supplies}
    unknown = [k for k in options.expect if k not in rows]
    if unknown:
        raise JumpcheckError(
            f"{unknown[0]} is not a supply of a {finest.case.body}", field=f"--expect.{unknown[0]}"
        )
    supplies: dict[str, Series] = {}
    for name in finest.case.supplies:
        check = rows[name].check if name in declared and name in rows else None
        series = _supply_series(name, built, masks, notes, check is not None, order, coverage, asymptotic_tol)
        if series is None:
            continue
        if check is not None:
            mean_target = _mean_target(declared[name], masks[0], series.kind)
            scale = supply_scale(finest.document, options, name, mean_target)
            rt, at = layers.for_check(check)
            series = _with_verdict(series, verdict(series, mean_target, scale, rt, at, coverage))
        supplies[name] = series
    return ConvergenceReport(built, supplies, coverage, order, notes)


def _check_runs(
    jumps: list[tuple[Any, str, float, int | None]],
    masks: list[np.ndarray | None],
    *,
    expect: Mapping[str, Any] | Iterable[str] | None,
    rtol: float | None,
    atol: float | None,
    agent: Any,
) -> tuple[list[Run], Options]:
    """Each run's jump document checked over its record (finest first), and the options of the
    last one (the options differ between runs only in ``per_sample``)."""
    from .api import make_options
    from .engine import check_document

    built: list[Run] = []
    with internal_errors():
        for (doc, source, spacing, count), mask in zip(jumps, masks, strict=True):
            # per-sample values only where the means are taken over part of the record
            options = make_options(
                expect=expect, rtol=rtol, atol=atol, agent=agent, over="record", per_sample=mask is not None
            )
            case = check_document(doc, source, options)
            frames = getattr(doc.jump, "t", None)
            t = None
            if frames is not None and np.size(frames):
                t = (float(np.min(frames)), float(np.max(frames)))
            built.append(Run(source, case.name, spacing, count, doc.n_samples, t, case, doc))
    return built, options


def _supply_series(
    name: str,
    built: list[Run],
    masks: list[np.ndarray | None],
    notes: list[str],
    wanted: bool,
    order: float | None,
    coverage: float,
    asymptotic_tol: float,
) -> Series | None:
    """The convergence (:func:`analyse`) of one supply's record means over the runs; None (with
    a note) when a run has no finite mean of it, an error if the supply is ``wanted`` (declared)."""
    stats = [r.case.supplies[name] for r in built]
    means = [_record(s, mask) for s, mask in zip(stats, masks, strict=True)]
    lacking = (r for r, m in zip(built, means, strict=True) if m is None or not np.all(np.isfinite(m[0])))
    missing = next(lacking, None)
    if missing is not None:
        if wanted:
            raise JumpcheckError(
                f"the declared {name} has no finite record mean in this run (no frame "
                "defines it): the series cannot judge it",
                source=missing.source,
                field=f"supplies.{name}",
            )
        notes.append(f"{name}: undefined in {missing.source} (zero speed, or no frame); not analysed")
        return None
    # no mean is None: a run without one was skipped above
    values, se = _means(cast("list[tuple[Any, Any]]", means), built)
    kind = "vector" if np.ndim(stats[0].mean) else "scalar"
    return analyse(
        name,
        values,
        [r.h for r in built],
        stderr=se,
        order=order,
        coverage=coverage,
        asymptotic_tol=asymptotic_tol,
        kind=kind,
    )


def _mean_target(declared: Any, mask: np.ndarray | None, kind: str) -> np.ndarray:
    """The declared value's mean over the finest run's common span (its frames in ``mask``)."""
    target = np.asarray(declared, dtype=float)
    if mask is not None and target.shape[:1] == mask.shape:
        target = target[mask]
    mean: np.ndarray = np.mean(target, axis=0) if target.ndim > (1 if kind == "vector" else 0) else target
    return mean


def _spacings(
    runs: int, h: Sequence[float] | None, nodes: Sequence[int] | None, order: float | None
) -> Sequence[float] | None:
    """The node spacings the user gives for a series of ``runs`` (from ``h`` or ``nodes``; None:
    each run's own), the order checked too; bad values raise JumpcheckError naming the option."""
    if runs < 2:
        raise JumpcheckError(
            "a resolution series needs two runs or more (three for an observed order)", field="runs"
        )
    for given, label in ((h, "--h"), (nodes, "--nodes")):
        if given is not None and len(given) != runs:
            raise JumpcheckError(f"{len(given)} values for {runs} runs", field=label)
    if h is not None and nodes is not None:
        raise JumpcheckError("give the spacings or the node counts, not both", field="--h")
    if nodes is not None:
        if any(int(n) < 2 for n in nodes):
            raise JumpcheckError("a grid has two nodes or more", field="--nodes")
        h = [1.0 / (int(n) - 1) for n in nodes]
    if h is not None and any(not (math.isfinite(x) and x > 0) for x in h):
        raise JumpcheckError("every node spacing must be a positive number", field="--h")
    if order is not None and not (math.isfinite(order) and order > 0):
        raise JumpcheckError("the order must be a positive number", field="--order")
    return h


def _jumps(
    documents: Sequence[tuple[Document, str]],
    h: Sequence[float] | None,
    extraction: Any,
    models: tuple[str, ...],
) -> list[tuple[Any, str, float, int | None]]:
    """Each run as (jump document, source, node spacing, node count), finest first; a field
    document is extracted first."""
    from .documents import extracted_tree, parse
    from .formats.fields import is_fields

    jumps: list[tuple[Any, str, float, int | None]] = []
    with internal_errors():
        for i, (doc, source) in enumerate(documents):
            spacing, count = _resolution(doc)
            if h is not None:
                spacing = float(h[i])
            if spacing is None:
                raise JumpcheckError(
                    "a jump document that was not extracted records no node spacing: give "
                    "--h (one per run) or --nodes, or the field documents",
                    source=source,
                    field="h",
                )
            if is_fields(doc):
                doc = parse(extracted_tree(doc, source, extraction), source, models)
            jumps.append((doc, source, spacing, count))
    jumps.sort(key=lambda j: j[2])
    return jumps


def _means(means: Sequence[tuple[Any, Any]], built: Sequence[Run]) -> tuple[np.ndarray, np.ndarray | None]:
    """The runs' record means of one supply (runs, comps), and their standard errors (None when
    no run has one)."""
    values = np.array([np.atleast_1d(np.asarray(m, dtype=float)) for m, _ in means])
    if not any(e is not None for _, e in means):
        return values, None
    # an extracted run without a standard error (too few samples for batch means) is not
    # exact: its statistical part is unknown, never zero
    unknown_se = [np.inf if getattr(r.document, "extraction", None) else 0.0 for r in built]
    se = np.array(
        [
            np.atleast_1d(np.asarray(e, dtype=float)) if e is not None else np.full(values.shape[1], u)
            for (_, e), u in zip(means, unknown_se, strict=True)
        ]
    )
    return values, np.where(np.isnan(se), np.inf, se)


def _with_verdict(series: Series, v: dict[str, Any]) -> Series:
    import dataclasses

    return dataclasses.replace(series, verdict=v)


def _body(document: Document) -> type[Body]:
    from .bodies import for_document

    return for_document(document)


#: fewest samples of each run in the common time span for the means to be taken over it
MIN_COMMON = 4


def _common_span(docs: list[Any]) -> tuple[list[np.ndarray | None], list[str]]:
    """Where the runs' records cover different times, the samples of each within the span they
    all cover (the record means of a time-dependent supply are then means over one interval);
    None for a run whose every sample is used. And what the reader should know about it."""
    none: list[np.ndarray | None] = [None] * len(docs)
    times: list[Any] = [getattr(d.jump, "t", None) for d in docs]
    pairs = zip(times, docs, strict=True)
    if any(t is None or np.ndim(t) != 1 or np.size(t) != d.n_samples for t, d in pairs):
        return none, []
    lo, hi = max(float(np.min(t)) for t in times), min(float(np.max(t)) for t in times)
    width = max(float(np.ptp(t)) for t in times)
    slack = 1e-9 * max(width, abs(lo), abs(hi))
    masks = [(np.asarray(t) >= lo - slack) & (np.asarray(t) <= hi + slack) for t in times]
    if all(m.all() for m in masks):
        return none, []
    counts = [int(m.sum()) for m in masks]
    if min(counts) < MIN_COMMON:
        return none, [
            f"the records span different times (common part {max(hi - lo, 0.0):.4g} of "
            f"{width:.4g}, too short for a mean): record means of a time-dependent supply are "
            "compared over different intervals"
        ]
    return [None if m.all() else m for m in masks], [
        f"the records span different times: the means are taken over the span they share, "
        f"t = {lo:.6g} … {hi:.6g} ({', '.join(map(str, counts))} samples of the runs, finest first; "
        "standard errors from batch means of those samples)"
    ]


def _record(stats: SupplyStats, mask: np.ndarray | None) -> tuple[Any, Any] | None:
    """(mean, standard error) of a supply over a run's samples in ``mask`` (None: the report's,
    over all of them); None where the supply is defined at no such sample."""
    if mask is None:
        return None if stats.n_defined == 0 or stats.mean is None else (stats.mean, stats.stderr)
    from .extraction import record_mean

    use = mask if stats.defined is None else mask & stats.defined
    if not use.any():
        return None
    mean, stderr, _ = record_mean(np.asarray(stats.values)[use])
    return mean, stderr


__all__ = [
    "ASSUMED",
    "ASYMPTOTIC_TOL",
    "COVERAGE",
    "DIVERGING",
    "FS_ASSUMED",
    "FS_OBSERVED",
    "MEASURED_RTOL",
    "MIN_COMMON",
    "MONOTONE",
    "NEGLIGIBLE",
    "NOISE",
    "OSCILLATORY",
    "ROUNDING",
    "ConvergenceReport",
    "Run",
    "Series",
    "analyse",
    "asymptotic_ratio",
    "converge",
    "converge_documents",
    "equivalence",
    "extrapolated",
    "gci",
    "observed_order",
    "supply_scale",
    "verdict",
]
