"""A sheet tip's line arms: each line's jump state at points approaching the tip (the tip
formulation's §2 ``line`` block and §7), checked and integrated by the sheet body.

Every line's points lie one after the other along one axis of points (``(N, L, ...)``; ``bounds``
says where each line lies), so the state transforms (boosts, rotations, sample selection) act on
them as on any body's arrays. To evaluate, the points are laid out as samples of one sheet state
(``N·L`` of them): the sheet body's kernels then give each point's residuals and its ``P`` and
``E`` per length (eqs. ``momentumjumpsurf``, ``energyjumpsurf``), and their integrals over the part
of each line inside a contour, ``∫_0^eps P dS`` with ``dS = |X_l| dl``, are what a contour of
radius eps gains from the lines it crosses (docs/reference/tips.md §3.1, §3.4): the tip subtracts
them. The point limit exists only when they converge as ``eps -> 0``: :func:`exponent` fits the
power law of each supply over the points nearest the tip, and :func:`limits` decides
(docs/reference/tips.md §7).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .._types import Document
from ..kernels._jump import Jump, norm
from ._base import components
from .sheet import Sheet, SheetSide, SheetState


@dataclass(frozen=True)
class Lines:
    """The line arms' states at their points (``(N, L, ...)``), one line after the other."""

    plus: SheetSide
    minus: SheetSide
    lam0_dot: np.ndarray
    lam0_l: np.ndarray
    #: the metric distance of each point from the tip along its line
    l: np.ndarray
    #: (start, stop) of each line's points, and its arm's name
    bounds: tuple[tuple[int, int], ...] = ()
    names: tuple[str, ...] = ()


def _concatenate(values: list[np.ndarray]) -> np.ndarray:
    n = max(v.shape[0] for v in values)
    return np.ascontiguousarray(
        np.concatenate([np.broadcast_to(v, (n, *v.shape[1:])) for v in values], axis=1)
    )


def lines_of(document: Document, mu: np.ndarray) -> Lines | None:
    """The line blocks of a tip document's arms, or None when no arm gives one."""
    items = [(name, arm.line) for name, arm in document.arms.items() if arm.line is not None]
    if not items:
        return None
    bounds, start = [], 0
    for _, line in items:
        count = line.jump.l.shape[1]
        bounds.append((start, start + count))
        start += count

    def side(label: str) -> SheetSide:
        parts = [getattr(line, label) for _, line in items]
        mus = [
            s.mu if s.mu is not None else np.broadcast_to(mu[:, None], (mu.shape[0], s.X.shape[1]))
            for s in parts
        ]
        return SheetSide(
            X=_concatenate([s.X for s in parts]),
            X_a=_concatenate([s.X_a for s in parts]),
            X_t=_concatenate([s.X_t for s in parts]),
            sigma=_concatenate([s.sigma for s in parts]),
            mu=_concatenate(mus),
        )

    return Lines(
        plus=side("plus"),
        minus=side("minus"),
        lam0_dot=_concatenate([line.jump.lam0_dot for _, line in items]),
        lam0_l=_concatenate([line.jump.lam0_l for _, line in items]),
        l=_concatenate([line.jump.l for _, line in items]),
        bounds=tuple(bounds),
        names=tuple(name for name, _ in items),
    )


def changed(
    lines: Lines | None,
    up: Callable[[np.ndarray], np.ndarray],
    frame: Callable[[np.ndarray], np.ndarray],
    stress: Callable[[np.ndarray], np.ndarray],
) -> Lines | None:
    """The lines in material coordinates ``λ' = L λ`` (``up``: contravariant components,
    ``frame``: the covariant ``X_a``, ``stress``: ``sigma' = L sigma Lᵀ``)."""
    if lines is None:
        return None

    def side(s: SheetSide) -> SheetSide:
        return replace(s, X_a=frame(s.X_a), sigma=stress(s.sigma))

    return replace(
        lines,
        plus=side(lines.plus),
        minus=side(lines.minus),
        lam0_dot=up(lines.lam0_dot),
        lam0_l=up(lines.lam0_l),
    )


def _sheet_state(lines: Lines, n: int) -> SheetState:
    """The points as ``n·L`` samples of one sheet state."""
    L = lines.l.shape[1]

    def flat(a: np.ndarray) -> np.ndarray:
        return np.broadcast_to(a, (n, *a.shape[1:])).reshape(n * L, *a.shape[2:])

    def side(s: SheetSide) -> SheetSide:
        return replace(s, X=flat(s.X), X_a=flat(s.X_a), X_t=flat(s.X_t), sigma=flat(s.sigma), mu=flat(s.mu))

    return SheetState(
        plus=side(lines.plus),
        minus=side(lines.minus),
        lam0_dot=flat(lines.lam0_dot),
        lam0_l=flat(lines.lam0_l),
        a=None,
        l=None,
        t=None,
    )


#: a point's supply per length counts as none below this fraction of its scale (rounding)
_ZERO_RTOL = 1e-9
#: the points nearest the tip that the exponent is fitted on
NEAREST = 4
#: how many standard errors an exponent must lie beyond a bound to be decided against it
Z = 2.0
#: below this an exponent equal to -1 counts as -1 (a 1/r supply is not integrable)
_AT_BOUND = 1e-9


@dataclass(frozen=True)
class Exponent:
    """The exponent ``p`` of ``|q| ~ l^p`` over the :data:`NEAREST` points nearest the tip, per
    sample (``(n,)``): the least-squares slope of ``log|q|`` against ``log l``, its standard
    error ``se`` (0 from two points), whether any of those points carries ``q`` beyond rounding
    (``carries``) and whether at least two do (``resolved``; else ``p = 0``)."""

    p: np.ndarray
    se: np.ndarray
    resolved: np.ndarray
    carries: np.ndarray

    @property
    def bounded(self) -> np.ndarray:
        """``q`` stays bounded as ``l -> 0``: no supply, or ``p >= 0`` within ``Z`` se."""
        return ~self.carries | (self.resolved & (self.p + Z * self.se >= -_AT_BOUND))

    @property
    def unknown(self) -> np.ndarray:
        """One point alone carries ``q``: no power law to fit."""
        return self.carries & ~self.resolved

    @property
    def divergent(self) -> np.ndarray:
        """``∫_0 q dl`` does not exist: ``p <= -1`` beyond ``Z`` se (integrable iff ``p > -1``)."""
        return self.resolved & (self.p + Z * self.se <= -1.0 + _AT_BOUND)

    @property
    def undecided(self) -> np.ndarray:
        """``p = -1`` lies within ``Z`` se: the points cannot tell whether ``∫_0 q dl`` exists."""
        return self.resolved & ~self.divergent & (self.p - Z * self.se <= -1.0 + _AT_BOUND)


def exponent(magnitude: np.ndarray, scale: np.ndarray, l: np.ndarray) -> Exponent:
    """The power law of a supply's size per length ``magnitude`` (``(n, L)``, its ``scale`` for
    rounding) at the distances ``l`` (``(n, L)``, increasing) from the tip (docs/reference/tips.md
    §7: the point limit exists when P and E per length are bounded or integrable as ``l -> 0``)."""
    k = min(NEAREST, l.shape[1])
    m, s, x = magnitude[:, :k], scale[:, :k], np.log(l[:, :k])
    use = (m > _ZERO_RTOL * s) & (m > 0)
    weight = use.astype(float)
    count = weight.sum(axis=1)
    safe = np.maximum(count, 1.0)
    y = np.log(np.where(use, m, 1.0))
    x_mean = (weight * x).sum(axis=1) / safe
    y_mean = (weight * y).sum(axis=1) / safe
    dx, dy = x - x_mean[:, None], y - y_mean[:, None]
    Sxx = (weight * dx * dx).sum(axis=1)
    resolved = (count >= 2) & (Sxx > 0)
    p = np.divide((weight * dx * dy).sum(axis=1), Sxx, out=np.zeros(Sxx.shape), where=resolved)
    residual = weight * (dy - p[:, None] * dx) ** 2
    dof = count - 2
    se = np.sqrt(
        np.divide(residual.sum(axis=1), dof * Sxx, out=np.zeros(Sxx.shape), where=resolved & (dof > 0))
    )
    return Exponent(p, se, resolved, count >= 1)


def _inside(q: np.ndarray, l: np.ndarray, eps: float, p: np.ndarray) -> np.ndarray:
    """``∫_0^eps q dl`` per sample of ``q`` given at the points ``l`` (``(n, L, ...)``,
    increasing), with each sample's power law ``q ~ l^p`` (``p``: ``(n,)``, > -1): ``q_1 (l /
    l_1)^p`` from the tip to the first point, ``l^p (a + b l)`` through each pair of neighbouring
    points, held constant beyond the last. ``p = 0`` is piecewise linear and constant to the first
    point; any ``p`` is exact for ``q = c l^p`` (an integrable singular line supply, §3.4)."""
    trailing = (1,) * (q.ndim - 2)
    full = l.reshape(*l.shape, *trailing)
    p1 = (p + 1.0).reshape(-1, 1, *trailing)
    first = full[:, :1]
    reach = np.minimum(first, eps)
    total = (q[:, :1] * first * (reach / first) ** p1 / p1)[:, 0]
    total = total + np.maximum(eps - full[:, -1], 0.0) * q[:, -1]
    if l.shape[1] > 1:
        lo, hi = full[:, :-1], full[:, 1:]
        a, b = np.minimum(lo, eps), np.minimum(hi, eps)
        u_lo, u_hi = q[:, :-1] * lo ** (1.0 - p1), q[:, 1:] * hi ** (1.0 - p1)  # q / l^p
        slope = (u_hi - u_lo) / (hi - lo)
        u_a = u_lo + slope * (a - lo)
        # ∫_a^b l^p (u_a + slope (l - a)) dl, in expm1 form: no cancellation on short segments
        L_ab = np.log(b / a)
        I0 = a**p1 * np.expm1(p1 * L_ab) / p1
        I1 = a ** (p1 + 1.0) * (np.expm1((p1 + 1.0) * L_ab) / (p1 + 1.0) - np.expm1(p1 * L_ab) / p1)
        total = total + (u_a * I0 + slope * I1).sum(axis=1)
    return total


@dataclass(frozen=True)
class LineResults:
    """Each point's sheet residuals (one component per check and point); the lines' ``P``, ``E``
    and ``D = W - P·w`` per unit ``l`` at their points (``(n, L, ...)``, ``w`` the tip's
    velocity), and each line's exponents of ``|P|``, ``|E|``, ``|D|`` as ``l -> 0``."""

    residuals: list[Jump]
    per_length: dict[str, Jump]
    l: np.ndarray
    bounds: tuple[tuple[int, int], ...]
    exponents: dict[str, list[Exponent]]

    def total(self, name: str, eps: float | None, *, converging: bool = False) -> Jump:
        """``∫_0^eps q dS`` of ``P``, ``E`` or ``D``, summed over the lines (``eps`` None: the
        whole of each line given), each with its fitted power law where it is integrable (else
        ``p = 0``: what the points give, held constant to the tip); ``converging``: without the
        samples of a line whose P or E per length diverges (no point limit to subtract it from)."""
        q = self.per_length[name]
        value, size = np.zeros(q.value.shape[:1] + q.value.shape[2:]), np.zeros(q.value.shape[0])
        for i, ((start, stop), fit) in enumerate(zip(self.bounds, self.exponents[name], strict=True)):
            part = slice(start, stop)
            reach = float(np.max(self.l[:, part])) if eps is None else eps
            p = np.where(fit.p > -1.0 + 1e-6, fit.p, 0.0)
            keep = np.ones(p.shape)
            if converging:
                keep = 1.0 - (self.exponents["P"][i].divergent | self.exponents["E"][i].divergent)
            line = _inside(q.value[:, part], self.l[:, part], reach, p)
            value = value + keep.reshape(-1, *(1,) * (line.ndim - 1)) * line
            size = size + keep * _inside(q.scale[:, part], self.l[:, part], reach, p)
        return Jump(value, size)

    def subtracted(self, eps: float, w: np.ndarray) -> tuple[Jump, Jump]:
        """What a contour of radius ``eps`` holds of the lines it crosses: ``∫_0^eps P dS`` and
        ``∫_0^eps W dS = ∫_0^eps D dS + (∫_0^eps P dS)·w`` (``w`` is one velocity along the lines,
        so the share of ``W`` follows from the invariant ``D``: a boost moves it by ``P·C``). A line
        without a point limit is not subtracted: the point's balances are n/a then."""
        P, D = self.total("P", eps, converging=True), self.total("D", eps, converging=True)
        W = Jump(D.value + np.einsum("ni,ni->n", P.value, w), D.scale + P.scale * norm(w))
        return P, W


def evaluate(lines: Lines, n: int, w: np.ndarray, *, checks: bool = True) -> LineResults:
    """The sheet body on the lines' points (``n`` samples, ``w`` the tip's velocity ``(n or 1,
    3)``): each point's residuals, its ``P``, ``E`` and ``D = W - P·w`` per unit ``l`` (eqs.
    ``momentumjumpsurf``, ``energyjumpsurf``; ``dS = |X_l| dl``), and their exponents."""
    L = lines.l.shape[1]
    ev = Sheet.evaluate(_sheet_state(lines, n), checks=checks)
    sup = ev.supplies("mean")
    plus_l = np.einsum("na,nai->ni", _flat(lines.lam0_l, n), _flat(lines.plus.X_a, n))
    minus_l = np.einsum("na,nai->ni", _flat(lines.lam0_l, n), _flat(lines.minus.X_a, n))
    dS = (0.5 * (norm(plus_l) + norm(minus_l))).reshape(n, L)
    l = np.ascontiguousarray(np.broadcast_to(lines.l, (n, L)))
    w_n = np.broadcast_to(w, (n, 3))
    P = sup["P"].value.reshape(n, L, 3) * dS[..., None]
    P_scale = sup["P"].scale.reshape(n, L) * dS
    W = sup["W"].value.reshape(n, L) * dS
    per_length = {
        "P": Jump(P, P_scale),
        "E": Jump(sup["E"].value.reshape(n, L) * dS, sup["E"].scale.reshape(n, L) * dS),
        "D": Jump(
            W - np.einsum("nli,ni->nl", P, w_n),
            sup["W"].scale.reshape(n, L) * dS + P_scale * norm(w_n)[:, None],
        ),
    }
    sizes = {"P": norm(P), "E": np.abs(per_length["E"].value), "D": np.abs(per_length["D"].value)}
    exponents = {
        name: [
            exponent(sizes[name][:, a:b], per_length[name].scale[:, a:b], l[:, a:b]) for a, b in lines.bounds
        ]
        for name in per_length
    }
    residuals: list[Jump] = []
    for result in ev.checks.values():
        if isinstance(result, str):
            continue
        for c in components(result):
            value = c.value.reshape(n, L, *c.value.shape[1:])
            scale = np.broadcast_to(c.scale, (n * L,)).reshape(n, L)
            residuals.extend(Jump(value[:, j], scale[:, j]) for j in range(L))
    return LineResults(residuals, per_length, l, lines.bounds, exponents)


def _flat(a: np.ndarray, n: int) -> np.ndarray:
    """An ``(N or 1, L, ...)`` array as ``(n·L, ...)``."""
    return np.broadcast_to(a, (n, *a.shape[1:])).reshape(n * a.shape[1], *a.shape[2:])


@dataclass(frozen=True)
class Limit:
    """Whether one line arm's supplies per length have a point limit, over all samples: the
    exponent of ``|P|`` and of ``|E|`` with its standard error at the sample where it is most
    singular (None: no power law at any sample), and the verdicts (None: the points cannot tell,
    ``p = -1`` within the uncertainty or a single point carrying the supply, at some sample, and
    the contrary at none)."""

    name: str
    points: int
    exponents: dict[str, tuple[float, float] | None]
    bounded: bool | None
    integrable: bool | None

    def entry(self) -> dict[str, Any]:
        """The report's ``arms.NAME.line``."""
        return {
            "points": self.points,
            "nearest": min(NEAREST, self.points),
            "exponent": {q: None if e is None else e[0] for q, e in self.exponents.items()},
            "uncertainty": {q: None if e is None else e[1] for q, e in self.exponents.items()},
            "bounded": self.bounded,
            "integrable": self.integrable,
        }


def _worst(fit: Exponent) -> tuple[float, float] | None:
    if not fit.resolved.any():
        return None
    upper = np.where(fit.resolved, fit.p + Z * fit.se, np.inf)
    i = int(np.argmin(upper))
    return float(fit.p[i]), float(fit.se[i])


def limits(lines: Lines, n: int, w: np.ndarray) -> list[Limit]:
    """Each line arm's :class:`Limit` over the ``n`` samples (docs/reference/tips.md §7: P and E
    per length bounded or integrable as ``l -> 0``, else the point limit does not exist)."""
    results = evaluate(lines, n, w, checks=False)
    out = []
    for i, ((start, stop), name) in enumerate(zip(lines.bounds, lines.names, strict=True)):
        fits = [results.exponents[q][i] for q in ("P", "E")]
        unknown = any(bool(fit.unknown.any()) for fit in fits)
        unbounded = any(bool((fit.resolved & ~fit.bounded).any()) for fit in fits)
        divergent = any(bool(fit.divergent.any()) for fit in fits)
        undecided = unknown or any(bool(fit.undecided.any()) for fit in fits)
        out.append(
            Limit(
                name=name,
                points=stop - start,
                exponents={q: _worst(fit) for q, fit in zip(("P", "E"), fits, strict=True)},
                bounded=False if unbounded else None if unknown else True,
                integrable=False if divergent else None if undecided else True,
            )
        )
    return out
