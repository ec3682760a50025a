"""A robust track: frames where the locator jumps to another feature, and the track's segments.

A per-frame locator (the node where chords turn most, then where the fits
meet) can jump, in a few frames, to another feature of the body: a wake's
corner, a glitch, a reflected kink. A polynomial fit of ``s0(t)`` through
such a frame is pulled by it, and its slope ``s0_dot`` with it. Here every
frame's position is compared with a robust local line through its
neighbours: the Theil–Sen line (the median of the pairwise slopes, then the
median intercept) over a centred window of ``2 HALF + 1`` frames (shifted
inwards at the record's ends), which ignores up to about three in ten of
them. A frame is an **outlier** when it lies further from that line than
``max(KAPPA σ, JUMP h)``: σ the robust scale of all the residuals (1.4826
times their median absolute value), h the node spacing (a jump to another
feature is a jump of nodes, not the track's noise).

Outliers are left out of the speed fit and placed on the fitted track of
their neighbours (flagged, not failed). What is left is split into
**segments** where one frame's position jumps from the last one's by more
than that bound beyond what either side's local line predicts: a kink
reflected at an end, or a second front, is another track, fitted on its own (a speed fit
through the jump would average the two, and a step of the located position,
as where one side's windows shorten near an end, would bias the slope of
both). A segment of fewer than
``MIN_SEGMENT`` frames is an outlier burst.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: half-width of the robust local line, in frames
HALF = 5
#: an outlier lies this many robust standard deviations from the local line ...
KAPPA = 6.0
#: ... and at least this many node spacings
JUMP = 2.0
#: a segment needs this many frames, else its frames are outliers
MIN_SEGMENT = 7


@dataclass(frozen=True)
class Robust:
    """Per frame of the record: outlier flags, the segment (-1 where none) and the local line."""

    outliers: np.ndarray
    segment: np.ndarray
    #: the robust local line's value at each frame (NaN where the track is unknown)
    line: np.ndarray
    #: the bound beyond which a frame is an outlier (in s)
    bound: float


def theil_sen(
    tau: np.ndarray, z: np.ndarray, half: int = HALF, shift: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """At each of K points, the Theil–Sen line through ``2 half + 1`` points: a centred window
    (``shift`` 0), one that ends at the point (``-half``) or one that starts there (``half``),
    shifted inwards at the ends; its value and slope at the point, (K,) each."""
    K = tau.size
    w = min(2 * half + 1, K)
    start = np.clip(np.arange(K) - half + shift, 0, K - w)
    idx = start[:, None] + np.arange(w)
    a, b = np.triu_indices(w, 1)
    dt = tau[idx[:, b]] - tau[idx[:, a]]
    with np.errstate(invalid="ignore", divide="ignore"):
        slopes = (z[idx[:, b]] - z[idx[:, a]]) / dt
    slope = np.median(slopes, axis=1) if w > 1 else np.zeros(K)
    intercept = np.median(z[idx] - slope[:, None] * (tau[idx] - tau[:, None]), axis=1)
    return intercept, slope


def robust_track(t: np.ndarray, s0: np.ndarray, found: np.ndarray, selected: np.ndarray, h: float) -> Robust:
    """Outliers and segments of the track ``s0`` (m,) over the selected frames where it was found."""
    m = t.shape[0]
    use = np.zeros(m, dtype=bool)
    use[selected] = True
    use &= found & np.isfinite(s0)
    frames = np.flatnonzero(use)
    outliers = np.zeros(m, dtype=bool)
    segment = np.full(m, -1)
    line = np.full(m, np.nan)
    if frames.size < 2 * HALF + 1:
        segment[frames] = 0
        line[frames] = s0[frames]
        return Robust(outliers, segment, line, np.inf)
    tau, z = t[frames], s0[frames]
    value, _ = theil_sen(tau, z)
    resid = z - value
    sigma = 1.4826 * float(np.median(np.abs(resid)))
    bound = max(KAPPA * sigma, JUMP * h)
    out = np.abs(resid) > bound
    line[frames] = value
    # segments: among the inliers, a step beyond the bound from what the local line predicts
    keep = np.flatnonzero(~out)
    label = np.zeros(frames.size, dtype=int)
    if keep.size > 1:
        step = np.diff(z[keep])
        dtau = np.diff(tau[keep])
        # the step as each side's line carries it (lines through the inliers before and after,
        # not across it): a reflection at an end, whose two lines meet there, is two tracks,
        # however close the positions on either side of a gap of frames
        _, left = theil_sen(tau[keep], z[keep], shift=-HALF)
        _, right = theil_sen(tau[keep], z[keep], shift=HALF)
        before, after = left[:-1] * dtau, right[1:] * dtau
        jumps = np.maximum(np.abs(step - before), np.abs(step - after)) > bound
        label[keep] = np.concatenate([[0], np.cumsum(jumps)])
    # a segment of few frames is a burst of outliers
    sizes = np.bincount(label[keep], minlength=label.max() + 1) if keep.size else np.zeros(1, int)
    short = sizes < MIN_SEGMENT
    if short.all():  # nothing long enough: the longest stands
        short[np.argmax(sizes)] = False
    out |= short[label]
    # renumber what is left 0, 1, ...
    kept = np.flatnonzero(~short)
    renumber = np.full(label.max() + 1, -1)
    renumber[kept] = np.arange(kept.size)
    outliers[frames] = out
    segment[frames] = renumber[label]
    # an outlier belongs to the segment of its nearest inlier in time (for its placement)
    good = np.flatnonzero(~out)
    if good.size and out.any():
        bad = np.flatnonzero(out)
        right = np.clip(np.searchsorted(good, bad), 0, good.size - 1)
        left = np.clip(right - 1, 0, good.size - 1)
        before = np.abs(tau[good[left]] - tau[bad]) <= np.abs(tau[good[right]] - tau[bad])
        nearer = np.where(before, left, right)
        segment[frames[bad]] = segment[frames[good[nearer]]]
    return Robust(outliers, segment, line, bound)


def place_outliers(
    t: np.ndarray, robust: Robust, s0: np.ndarray, ds0: np.ndarray, s0_dot: np.ndarray, ds0_dot: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Outlier frames placed on their segment's fitted track: from the nearest inliers before and
    after in the same segment (their fitted s0 and s0_dot carried to the frame; the mean of the two
    where both exist), δ their own widened by half the two placements' difference. Returns new
    (s0, ds0, s0_dot, ds0_dot), unchanged elsewhere."""
    s0, ds0, s0_dot, ds0_dot = (np.array(a, dtype=float, copy=True) for a in (s0, ds0, s0_dot, ds0_dot))
    bad = np.flatnonzero(robust.outliers)
    if not bad.size:
        return s0, ds0, s0_dot, ds0_dot
    good = np.flatnonzero((robust.segment >= 0) & ~robust.outliers & np.isfinite(s0) & np.isfinite(s0_dot))
    if not good.size:
        return s0, ds0, s0_dot, ds0_dot
    seg = robust.segment
    right = np.clip(np.searchsorted(good, bad), 0, good.size - 1)
    left = np.clip(np.searchsorted(good, bad) - 1, 0, good.size - 1)
    picks = []
    for j in (left, right):
        g = good[j]
        same = seg[g] == seg[bad]
        dt = t[bad] - t[g]
        picks.append(
            (
                same,
                s0[g] + s0_dot[g] * dt,
                np.hypot(ds0[g], ds0_dot[g] * dt),
                s0_dot[g],
                ds0_dot[g],
            )
        )
    (ls, lp, ld, lv, lvd), (rs, rp, rd, rv, rvd) = picks
    both = ls & rs
    either = ls | rs
    pos = np.where(both, 0.5 * (lp + rp), np.where(ls, lp, rp))
    vel = np.where(both, 0.5 * (lv + rv), np.where(ls, lv, rv))
    dpos = np.where(both, np.hypot(np.maximum(ld, rd), 0.5 * (lp - rp)), np.where(ls, ld, rd))
    dvel = np.where(both, np.hypot(np.maximum(lvd, rvd), 0.5 * (lv - rv)), np.where(ls, lvd, rvd))
    s0[bad] = np.where(either, pos, s0[bad])
    ds0[bad] = np.where(either, dpos, ds0[bad])
    s0_dot[bad] = np.where(either, vel, s0_dot[bad])
    ds0_dot[bad] = np.where(either, dvel, ds0_dot[bad])
    return s0, ds0, s0_dot, ds0_dot
