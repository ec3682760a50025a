"""The track's speed ``s0_dot``: polynomial fits of ``s0(t)`` over as many frames as it supports.

A kink that runs at constant speed is best measured by one line through the
whole record: the scatter of per-frame positions averages out as the window
grows, where short local fits leave it in the slope. A track that
accelerates needs shorter windows or higher degrees. In every frame, centred
windows of ``2H + 1`` frames (``H`` on a geometric ladder up to the whole
record; shifted inwards at the record's ends) and degrees ``q`` = 1, 3 and 5
are fitted, and the longest window is kept that passes a residual test: the
residual sum of squares is what the noise of ``s0`` explains,
``SSE / ν² ≤ dof + 3 sqrt(2 dof)``, with ``ν²`` the frame-to-frame variance
of the track from its third differences (``var(Δ³ s0) = 20 ν²`` for
independent errors), times ``RESOLUTION²``: a slow wobble of the track below
that is not resolved as motion. A shorter window's slope would follow such a
wobble, which its own residuals cannot show.

Of the degrees, the one whose passing window is longest is kept, the lowest
of several; where no degree passes more than the shortest window, the
smallest uncertainty decides. The slope's uncertainty is its standard error
from the residual variance (never below ``ν²``), inflated for correlated
residuals by ``sqrt((1 + ρ) / (1 - ρ))``, ``ρ`` the residuals' lag-1
correlation, combined with its truncation: the change to the fit two degrees
higher over the same window, less that change's own noise (never below half
the change). ``s0_ddot`` comes from the same fit, its uncertainty the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._fit import Abscissae, Polynomials, abscissae, polynomials, vander

#: half-widths of the windows, in frames
HALF_WIDTHS = (3, 4, 6, 8, 11, 16, 23, 32, 45, 64, 90, 128, 181, 256, 362, 512, 724, 1024, 1448, 2048)
DEGREES = (1, 3, 5)
#: a slow wobble of the track up to this many times its frame-to-frame noise is not resolved as motion
RESOLUTION = 5.0


@dataclass(frozen=True)
class Speed:
    """``s0_dot`` and its uncertainty in every frame of the record (NaN outside the fitted frames)."""

    s0_dot: np.ndarray
    delta: np.ndarray
    #: the fitted track and its standard error
    s0: np.ndarray
    s0_delta: np.ndarray
    #: per frame: the chosen half-width and degree (0 where none)
    half: np.ndarray
    degree: np.ndarray
    #: the track's frame-to-frame noise ν
    noise: float
    #: ``s0_ddot`` (the second derivative of the same fits) and its uncertainty
    s0_ddot: np.ndarray | None = None
    ddelta: np.ndarray | None = None

    def describe(self, frames: np.ndarray) -> dict[str, Any]:
        """The choices at ``frames``, for the extraction record: the window lengths (in frames) and
        degrees used, as runs of frames; the track's frame-to-frame noise; the median uncertainty
        and the spread of s0_dot."""
        half, degree = self.half[frames], self.degree[frames]
        change = np.flatnonzero((np.diff(half) != 0) | (np.diff(degree) != 0)) + 1
        starts = np.concatenate([[0], change])
        stops = np.concatenate([change, [frames.size]])
        # columns, not a list of records: the record must also fit an NPZ file
        runs = {
            "frames": [[int(frames[a]), int(frames[b - 1])] for a, b in zip(starts, stops, strict=True)],
            "window": [int(min(2 * half[a] + 1, self.half.size)) for a in starts],
            "degree": [int(degree[a]) for a in starts],
        }
        rate = self.s0_dot[frames]
        return {
            "method": "polynomial fits of s0(t), longest window that passes the residual test",
            "track_noise": float(self.noise),
            "runs": runs,
            "s0_dot_median_uncertainty": float(np.median(self.delta[frames])),
            "s0_dot_spread": float(np.std(rate)),
        }


def _noise2(z: np.ndarray) -> float:
    """The frame-to-frame variance of a series: ``var(Δ^k z) / C(2k, k)`` for independent errors,
    the smallest over k = 3..6 (a smooth trend leaves higher differences smaller, noise does not)."""
    out = [float(np.mean(np.diff(z, n=k) ** 2)) / math.comb(2 * k, k) for k in range(3, 7) if z.size > k + 2]
    return min(out) if out else 0.0


def _lag1(resid: np.ndarray) -> np.ndarray:
    """Lag-1 correlation of residual series (F, w) (0 for white noise)."""
    a, b = resid[:, :-1], resid[:, 1:]
    num = np.einsum("fw,fw->f", a, b)
    den = np.einsum("fw,fw->f", resid, resid)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.clip(np.where(den > 0, num / den, 0.0), -0.9, 0.9)


#: the frames of the distinct windows of one width fitted at once (memory bound of the track fit)
WINDOW_BUDGET = 1 << 19


def rate(
    t: np.ndarray, s0: np.ndarray, ds0: np.ndarray, found: np.ndarray, selected: np.ndarray, *, given: bool
) -> Speed:
    """Fit ``s0(t)`` over the selected frames where it is known; ``s0_dot`` in each of them."""
    m = t.shape[0]
    use = np.zeros(m, dtype=bool)
    use[selected] = True
    use &= found & np.isfinite(s0)
    frames = np.flatnonzero(use)
    nan = np.full(m, np.nan)
    out = Speed(nan.copy(), nan.copy(), nan.copy(), nan.copy(), np.zeros(m, int), np.zeros(m, int), 0.0)
    K = frames.size
    if K < 2:
        return out
    tau, z = t[frames], s0[frames]
    nu2 = _noise2(z)
    floor = (1e-13 * max(np.max(np.abs(z)), np.ptp(tau) * 1e-300)) ** 2
    nu2 = max(nu2, floor) * RESOLUTION**2

    rows = _rows(tau, z, nu2, [q for q in DEGREES if K >= q + 2])
    fits = [_longest(tau, q, rows[q]) for q in rows]
    table = {k: np.stack([fit[k] for fit in fits]) for k in fits[0]}
    # the degree whose passing window is longest; of several, the lowest (Occam's razor: a higher
    # degree is kept only when the lower cannot fit as long a stretch), unless none passes more
    # than the shortest window, where the smallest uncertainty decides
    longest = table["half"].max(axis=0)
    ties = table["half"] == longest
    shortest = longest <= min(table["half"].min(), HALF_WIDTHS[0])
    lowest = np.argmax(ties, axis=0)
    smallest = np.argmin(np.where(ties, table["delta"], np.inf), axis=0)
    pick = np.where(shortest, smallest, lowest)
    best = {k: v[pick, np.arange(K)] for k, v in table.items()}
    s0_dot, delta = np.full(m, np.nan), np.full(m, np.nan)
    fit, fit_delta = np.full(m, np.nan), np.full(m, np.nan)
    half, degree = np.zeros(m, int), np.zeros(m, int)
    s0_dot[frames], delta[frames] = best["slope"], best["delta"]
    s0_ddot, ddelta = np.full(m, np.nan), np.full(m, np.nan)
    s0_ddot[frames], ddelta[frames] = best["curvature"], best["curvature_delta"]
    fit[frames], fit_delta[frames] = best["value"], best["value_delta"]
    half[frames], degree[frames] = best["half"], best["degree"]
    noise = float(np.sqrt(nu2) / RESOLUTION)
    return Speed(s0_dot, delta, fit, fit_delta, half, degree, noise, s0_ddot, ddelta)


@dataclass(frozen=True)
class _Row:
    """One half-width ``H`` of :func:`_longest` for degree ``q``: the fits (up to degree ``top``)
    of its distinct windows, each frame's window (``slot``) and the windows' starts in time
    (``origin``), their residual variance and its inflation for correlation, and per frame
    whether its window passes the residual test."""

    H: int
    q: int
    top: int
    poly: Polynomials
    slot: np.ndarray
    origin: np.ndarray
    s2: np.ndarray
    inflate: np.ndarray
    passes: np.ndarray


@dataclass(frozen=True)
class _Windows:
    """The windows of one half-width ``H`` of the track's fits, shared by the degrees: the distinct
    windows (their frames ``idx``, start times ``origin`` and times from there ``r``, with their
    local variable, and the track there ``y``) and each frame's window (``slot``)."""

    H: int
    slot: np.ndarray
    idx: np.ndarray
    origin: np.ndarray
    r: np.ndarray
    local: Abscissae
    y: np.ndarray


def _windows(tau: np.ndarray, z: np.ndarray, H: int) -> _Windows:
    """The windows of half-width ``H`` (:class:`_Windows`), shifted inwards at the record's ends."""
    K = tau.size
    w = min(2 * H + 1, K)
    # the distinct windows (shifted inwards at the record's ends) are fitted once each ...
    start = np.clip(np.arange(K) - H, 0, K - w)
    # long windows that start a few frames apart fit alike: at most 256 distinct ones, fewer
    # for windows of more than 2048 frames (memory: distinct windows × frames stays bounded)
    distinct = min(256, max(16, WINDOW_BUDGET // w))
    thin = max(1, (K - w + 1) // distinct)
    start = np.minimum((start // thin) * thin, K - w)
    # (the starts increase with the frame: their distinct values are where they change)
    new = np.concatenate([[True], start[1:] != start[:-1]])
    starts = start[new]
    idx = starts[:, None] + np.arange(w)
    origin = tau[idx[:, 0]]
    r = tau[idx] - origin[:, None]
    return _Windows(H, np.cumsum(new) - 1, idx, origin, r, abscissae(r), z[idx][..., None])


def _rows(tau: np.ndarray, z: np.ndarray, nu2: float, degrees: list[int]) -> dict[int, list[_Row]]:
    """Per degree q, the rows of :func:`_longest` (one per half-width of the ladder whose windows
    hold q + 2 frames), each half-width's windows made once for every degree."""
    K = tau.size
    rows: dict[int, list[_Row]] = {q: [] for q in degrees}
    for H in sorted({min(H, int(np.ceil((K - 1) / 2))) for H in HALF_WIDTHS}):
        windows = _windows(tau, z, H)
        for q in degrees:
            if windows.idx.shape[1] >= q + 2:
                rows[q].append(_window_row(windows, z, q, nu2))
    return rows


def _window_row(win: _Windows, z: np.ndarray, q: int, nu2: float) -> _Row:
    """One half-width of :func:`_longest`: per frame, the degree-q fit of its window (the distinct
    windows ``win`` fitted once each) and the residual test."""
    w = win.idx.shape[1]
    top = min(q + 2, w - 1)
    poly = polynomials(win.local, win.y, top)
    sse = poly.sse[:, q, 0]
    dof = w - q - 1
    s2 = np.maximum(sse / max(dof, 1), nu2)
    # the residuals' correlation changes slowly with the window's start: a few windows tell it
    count = win.idx.shape[0]
    stride = max(1, count // 32)
    some = np.arange(0, count, stride)
    resid = z[win.idx[some]] - _values(_at(poly, some), win.r[some], q)
    rho = np.maximum(_lag1(resid), 0.0) if dof > 2 else np.zeros(some.size)
    rho = rho[np.minimum(np.arange(count) // stride, some.size - 1)]
    inflate = np.sqrt((1 + rho) / (1 - rho))
    passes = sse <= nu2 * (dof + 3 * np.sqrt(2 * max(dof, 1))) if dof > 0 else np.ones(count, bool)
    # ... and evaluated at the frames of the record that keep them (:func:`_evaluate_row`)
    return _Row(win.H, q, top, poly, win.slot, win.origin, s2, inflate, passes[win.slot])


def _evaluate_row(row: _Row, tau: np.ndarray, frames: np.ndarray) -> dict[str, np.ndarray]:
    """The fits of ``row`` evaluated at the ``frames`` (indices into ``tau``) that keep its window:
    the slope, value, curvature and their uncertainties and truncations."""
    q, top, slot = row.q, row.top, row.slot[frames]
    at = tau[frames] - row.origin[slot]
    one = _at(row.poly, slot)
    # per order, the fits' derivatives at each frame and their variance factors, from the
    # basis evaluated there once
    (value, var0), (slope, var1), (curv, var2) = (one.derivatives_and_variance(k, at) for k in range(3))
    value, slope, curv = value[:, :, 0], slope[:, :, 0], curv[:, :, 0]
    s2, inflate = row.s2[slot], row.inflate[slot]
    sd = np.sqrt(s2 * var1[:, q]) * inflate
    # the change to degree q + 2, less its own noise: what degree q leaves out
    change2 = (slope[:, top] - slope[:, q]) ** 2 - s2 * (var1[:, top] - var1[:, q]) * inflate**2
    # s0_ddot from the same fit (zero for a line), its truncation estimated the same way
    curv_change2 = (curv[:, top] - curv[:, q]) ** 2 - s2 * (var2[:, top] - var2[:, q]) * inflate**2
    none = np.zeros(frames.size)
    return {
        "slope": slope[:, q],
        "value": value[:, q],
        "sd": sd,
        "sd_value": np.sqrt(s2 * var0[:, q]) * inflate,
        # (never below half the change: what a smooth track's misfit hides is no noise)
        "truncation": np.sqrt(np.maximum(change2, 0.25 * (slope[:, top] - slope[:, q]) ** 2))
        if top > q
        else none,
        "curvature": curv[:, q],
        "curvature_sd": np.sqrt(s2 * var2[:, q]) * inflate,
        "curvature_truncation": np.sqrt(np.maximum(curv_change2, 0.25 * (curv[:, top] - curv[:, q]) ** 2))
        if top > q
        else none,
    }


def _longest(tau: np.ndarray, q: int, rows: list[_Row]) -> dict[str, np.ndarray]:
    """For degree q: per frame, the longest window that passes the residual test (the shortest
    when none does), with its slope, value and their uncertainties (``rows``: the half-widths'
    fits of degree q, :func:`_rows`)."""
    K = tau.size
    halves = [row.H for row in rows]
    passes = np.stack([row.passes for row in rows])
    passes[0] = True
    # the longest window that passes: a shorter one's slope follows a wobble of the track that
    # its own residuals cannot show
    pick = len(rows) - 1 - np.argmax(passes[::-1], axis=0)
    # each window's fits are evaluated at the frames that keep it only
    chosen: dict[str, np.ndarray] = {}
    for i, row in enumerate(rows):
        frames = np.flatnonzero(pick == i)
        if not frames.size:
            continue
        for k, v in _evaluate_row(row, tau, frames).items():
            chosen.setdefault(k, np.empty(K))[frames] = v
    return {
        "slope": chosen["slope"],
        "delta": np.hypot(chosen["sd"], chosen["truncation"]),
        "value": chosen["value"],
        "value_delta": chosen["sd_value"],
        "curvature": chosen["curvature"],
        "curvature_delta": np.hypot(chosen["curvature_sd"], chosen["curvature_truncation"]),
        "half": np.array(halves)[pick],
        "degree": np.full(K, q),
    }


def _at(poly: Polynomials, rows: np.ndarray) -> Polynomials:
    """The fits of ``poly`` picked by window for each frame (rows into its windows)."""
    basis = poly.basis if poly.basis.ndim == 2 else poly.basis[rows]
    return type(poly)(poly.coef[rows], poly.sse[rows], basis, poly.centre[rows], poly.half[rows], poly.w)


def _values(poly: Polynomials, r: np.ndarray, q: int) -> np.ndarray:
    """The degree-q fit at each window point, (F, w)."""
    x = (r - poly.centre[:, None]) / poly.half[:, None]
    powers = vander(x, poly.degree)
    if poly.basis.ndim == 2:
        q_at = powers @ poly.basis
    else:
        q_at = np.einsum("fwm,fmi->fwi", powers, poly.basis)
    return np.einsum("fwi,fi->fw", q_at[..., : q + 1], poly.coef[:, : q + 1, 0])
