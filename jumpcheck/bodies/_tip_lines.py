"""A sheet tip's line arms: each line's jump state at points approaching the tip (the tip
formulation's §2 ``line`` block and §7), checked and integrated by the sheet body.

Every line's points lie one after the other along one axis of points (``(N, L, ...)``; ``bounds``
says where each line lies), so the state transforms (boosts, rotations, sample selection) act on
them as on any body's arrays. To evaluate, the points are laid out as samples of one sheet state
(``N·L`` of them): the sheet body's kernels then give each point's residuals and its ``P`` and
``E`` per length (eqs. ``momentumjumpsurf``, ``energyjumpsurf``), and their integrals over the part
of each line inside the smallest contour, ``∫_0^eps P dS`` with ``dS = |X_l| dl``, are what a
contour of radius eps gains from the lines it crosses (the tip formulation's §3.1, §3.4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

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


def _inside(q: np.ndarray, l: np.ndarray, eps: float) -> np.ndarray:
    """``∫_0^eps q dl`` per sample of a piecewise-linear ``q`` given at the points ``l`` (``(n, L,
    ...)``, increasing), held constant from 0 to the first point and beyond the last."""
    trailing = (1,) * (q.ndim - 2)
    lc = np.minimum(l, eps).reshape(*l.shape, *trailing)
    full = l.reshape(*l.shape, *trailing)
    total = lc[:, 0] * q[:, 0] + (eps - lc[:, -1]) * q[:, -1]
    if l.shape[1] > 1:
        length = full[:, 1:] - full[:, :-1]
        slope = np.divide(
            q[:, 1:] - q[:, :-1], length, out=np.zeros(np.broadcast(q[:, 1:], length).shape), where=length > 0
        )
        a, b = lc[:, :-1], lc[:, 1:]
        at_a = q[:, :-1] + slope * (a - full[:, :-1])
        at_b = q[:, :-1] + slope * (b - full[:, :-1])
        total = total + (0.5 * (at_a + at_b) * (b - a)).sum(axis=1)
    return total


@dataclass(frozen=True)
class LineResults:
    """Each point's sheet residuals (one component per check and point), and the lines' P and
    E integrated over the part inside the smallest contour (summed over the lines)."""

    residuals: list[Jump]
    P: Jump
    E: Jump


def evaluate(lines: Lines, n: int, eps: float | None, *, checks: bool = True) -> LineResults:
    """The sheet body on the lines' points (``n`` samples; ``eps`` the smallest contour's radius,
    None: the whole of each line given)."""
    L = lines.l.shape[1]
    ev = Sheet.evaluate(_sheet_state(lines, n), checks=checks)
    sup = ev.supplies("mean")
    plus_l = np.einsum("na,nai->ni", _flat(lines.lam0_l, n), _flat(lines.plus.X_a, n))
    minus_l = np.einsum("na,nai->ni", _flat(lines.lam0_l, n), _flat(lines.minus.X_a, n))
    dS = (0.5 * (norm(plus_l) + norm(minus_l))).reshape(n, L)
    l = np.broadcast_to(lines.l, (n, L))
    P_per = sup["P"].value.reshape(n, L, 3) * dS[..., None]
    E_per = sup["E"].value.reshape(n, L) * dS
    P_scale = sup["P"].scale.reshape(n, L) * dS
    E_scale = sup["E"].scale.reshape(n, L) * dS
    P, E = np.zeros((n, 3)), np.zeros(n)
    P_size, E_size = np.zeros(n), np.zeros(n)
    for start, stop in lines.bounds:
        reach = float(np.max(l[:, start:stop])) if eps is None else eps
        part = slice(start, stop)
        P = P + _inside(P_per[:, part], l[:, part], reach)
        E = E + _inside(E_per[:, part], l[:, part], reach)
        P_size = P_size + _inside(P_scale[:, part], l[:, part], reach)
        E_size = E_size + _inside(E_scale[:, part], l[:, part], reach)
    residuals: list[Jump] = []
    for result in ev.checks.values():
        if isinstance(result, str):
            continue
        for c in components(result):
            value = c.value.reshape(n, L, *c.value.shape[1:])
            scale = np.broadcast_to(c.scale, (n * L,)).reshape(n, L)
            residuals.extend(Jump(value[:, j], scale[:, j]) for j in range(L))
    return LineResults(residuals, Jump(P, P_size), Jump(E, E_size))


def _flat(a: np.ndarray, n: int) -> np.ndarray:
    """An ``(N or 1, L, ...)`` array as ``(n·L, ...)``."""
    return np.broadcast_to(a, (n, *a.shape[1:])).reshape(n * a.shape[1], *a.shape[2:])
