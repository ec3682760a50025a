"""Fronts with inner structure: is the tension next to the front intermittent at the node scale?

A discrete chain picks up one link at a time: each pick-up launches a tension
pulse that runs away from the front at the links' wave speed, so that the
pulses lie about ``sqrt(EA / (mu v²))`` links apart (10, 32 and 100 links at
EA/(mu v²) = 10², 10³, 10⁴) and decay as dashpots smooth them. Next to the
front the tension is a train of pulses; the continuum's one-sided limit
(``mu v²`` for Cayley's chain) exists only as its time average, and a fit
over a few nodes there reads between pulses.

The diagnosis reads the raw tension at fixed distances from the front: at
``j`` nodes from ``s0`` on a side, over the frames, its record mean and its
*jitter* (the frame-to-frame scatter, ``sqrt(mean(Δ²) / 2)``, which a slow
change of the tension does not inflate). Relative to the tension's scale
(the larger of the median of the means over the distances and
``mu s0_dot²``, the momentum flux), a jitter beyond ``INTERMITTENT`` is a
tension intermittent at the node scale. The **layer's thickness** is the
distance beyond which it is not, at every distance further out that enough
frames reach; a thickness of ``LEAST`` nodes or more is a layer (the link
being picked up disturbs a node or two of any discrete chain, which the gaps
of the adaptive choice leave out), provided the jitter next to the front is
at least ``CONTRAST`` times the jitter furthest out: noise of the measurement,
alike at every distance, is no layer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: relative jitter of the tension beyond which it is intermittent
INTERMITTENT = 0.25
#: a layer is at least this many nodes thick
LEAST = 3
#: a distance counts when at least this fraction of the frames reach it
REACHED = 0.25
#: a layer's jitter next to the front is at least this many times its jitter furthest out (noise
#: of the measurement, alike at every distance, is no layer)
CONTRAST = 2.0
#: the farthest distance examined, in nodes (the adaptive choice's largest gap and window)
FARTHEST = 210


@dataclass(frozen=True)
class Profile:
    """The tension at fixed distances from the front (nodes 0 … J − 1) over the frames."""

    #: per distance: frames that reach it, the record mean, the jitter
    count: np.ndarray
    mean: np.ndarray
    jitter: np.ndarray
    #: the tension's scale
    scale: float
    #: the layer's thickness in nodes (NaN: intermittent as far as the frames reach)
    thickness: float
    #: the farthest distance enough frames reach
    reach: int

    #: the jitter next to the front (the median over the first LEAST distances) over the jitter
    #: furthest out (the median over the last ten distances enough frames reach)
    contrast: float = np.inf

    @property
    def detected(self) -> bool:
        layered = not np.isfinite(self.thickness) or self.thickness >= LEAST
        return layered and self.contrast >= CONTRAST

    def relative(self) -> np.ndarray:
        return self.jitter / self.scale


#: frames read at once by :func:`profile` (its memory does not grow with the record)
CHUNK = 1024


def _running(total: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``total`` plus the sum of ``rows`` over frames, added in the order one sum over all the
    frames adds them (each row in turn, the total first): a sum in chunks, bit for bit the same."""
    return np.nansum(np.concatenate([total[None], rows]), axis=0)


def _sums(
    coords: np.ndarray, sigma: np.ndarray, s0: np.ndarray, sign: float, h: float, frames: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Per distance 0 … FARTHEST − 1 from the front: the frames that reach it, the sum of the
    tension there, the number of frame-to-frame steps and the sum of their squares; read in
    chunks of CHUNK frames (the row before each chunk carried over for the steps)."""
    k = sigma.shape[1]
    J = FARTHEST
    count = np.zeros(J, dtype=np.int64)
    pairs = np.zeros(J, dtype=np.int64)
    total, step2 = np.zeros(J), np.zeros(J)
    last = None
    for a in range(0, frames.size, CHUNK):  # chunks of frames: a loop over blocks, not samples
        at = s0[a : a + CHUNK, None] + sign * (np.arange(J)[None, :] + 0.5) * h
        idx = np.searchsorted(coords, at)
        if sign < 0:
            idx = idx - 1
        ok = (idx >= 0) & (idx < k) & np.isfinite(at)
        values = np.where(ok, sigma[frames[a : a + CHUNK, None], np.clip(idx, 0, k - 1)], np.nan)
        count += ok.sum(axis=0)
        total = _running(total, values)
        with np.errstate(invalid="ignore"):
            step = np.diff(values if last is None else np.concatenate([last, values]), axis=0)
        pairs += np.isfinite(step).sum(axis=0)
        step2 = _running(step2, step**2)
        last = values[-1:]
    return count, total, pairs, step2


def profile(
    coords: np.ndarray,
    sigma: np.ndarray,
    s0: np.ndarray,
    side: str,
    h: float,
    flux: float,
    frames: np.ndarray | None = None,
) -> Profile:
    """The tension's profile on ``side`` of the front: ``sigma`` (F, k) at ``coords`` (k,) in the
    frames whose front is at ``s0`` (F,), node spacing ``h``; ``flux`` the momentum flux
    ``mu s0_dot²`` (a floor of the scale, for a side whose tension vanishes). With ``frames``
    (F,), ``sigma`` is the whole record's (m, k) and its rows ``frames`` are read."""
    frames = np.arange(sigma.shape[0]) if frames is None else frames
    F = frames.size
    sign = 1.0 if side == "plus" else -1.0
    count, total, pairs, step2 = _sums(coords, sigma, s0, sign, h, frames)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / np.maximum(count, 1)
        jitter = np.sqrt(step2 / np.maximum(2 * pairs, 1))
    enough = (count >= max(REACHED * F, 8)) & (pairs >= 4)
    if not enough.any():
        return Profile(count, mean, jitter, 1.0, 0.0, 0)
    reach = int(np.flatnonzero(enough)[-1])
    scale = max(float(np.median(np.abs(mean[enough]))), float(flux), 1e-300)
    quiet = jitter / scale <= INTERMITTENT
    # the first distance from which every distance enough frames reach is quiet
    loud = np.flatnonzero(enough & ~quiet)
    reached = np.flatnonzero(enough)
    near = float(np.median(jitter[reached[:LEAST]]))
    far = float(np.median(jitter[reached[-10:]]))
    contrast = near / far if far > 0 else np.inf
    if not loud.size:
        thickness = 0.0
    elif loud[-1] >= reach:
        thickness = np.nan
    else:
        thickness = float(loud[-1] + 1)
    return Profile(count, mean, jitter, scale, thickness, reach, contrast)
