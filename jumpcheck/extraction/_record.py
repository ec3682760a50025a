"""The mean of a per-frame quantity over a record, with a standard error that knows the frames
are not independent.

Per-frame verdicts on noisy simulator output are hopeless; physicists
average. Neighbouring frames of one run share their errors (a wake that
drifts past the nodes, a pick-up's ringing), so the scatter of the frames
understates the error of their mean. :func:`record_mean` weighs each frame
by its precision and takes the standard error from *batch means*: the
record is cut into about ``2 N^(1/3)`` contiguous batches, long against the
correlation, whose weighted means are close to independent; their scatter
gives the standard error.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import JumpcheckError

#: fewest batches the standard error is taken from
MIN_BATCHES = 5


def record_mean(values: Any, deltas: Any = None) -> tuple[np.ndarray, np.ndarray, float]:
    """``(mean, standard error, effective number of independent frames)`` of ``values`` (N,) or
    (N, c), one row per frame.

    With per-frame uncertainties ``deltas`` (same shape, ≥ 0) the frames are
    weighted by ``1 / δ²`` (equally, where any δ is 0); a frame whose value or
    δ is not finite is left out. The standard error is that of the weighted
    mean from batch means (``2 N^(1/3)`` contiguous batches, at least 5,
    widened for their number as Student's t), never below the one independent
    frames would give;
    ``n_eff`` is the number of independent frames with the same scatter that
    would give it. It is statistical only: a bias that every frame shares
    (a δ's truncation and plateau parts) does not average out, so compare it
    with the mean's δ, not instead of it. Fewer than 2 usable frames give a
    standard error of ``inf``.
    """
    x = np.asarray(values, dtype=float)
    vector = x.ndim == 2
    x = x if vector else x[:, None]
    if x.ndim != 2 or x.shape[0] == 0:
        raise JumpcheckError(
            f"expected one value (or vector) per frame, got shape {np.shape(values)}", field="values"
        )
    if deltas is None:
        d = np.ones_like(x)
    else:
        d = np.broadcast_to(np.asarray(deltas, dtype=float).reshape(x.shape[0], -1), x.shape)
        if (d < 0).any():
            raise JumpcheckError("uncertainties must be >= 0", field="deltas")
    use = np.isfinite(x).all(axis=1) & np.isfinite(d).all(axis=1)
    x, d = x[use], d[use]
    N = x.shape[0]
    if N == 0:
        nan = np.full(x.shape[1], np.nan)
        return _shape(nan, vector), _shape(np.full(x.shape[1], np.inf), vector), 0.0
    w = 1.0 / d**2 if (d > 0).all() else np.ones_like(d)
    mean = (w * x).sum(axis=0) / w.sum(axis=0)
    if N < 2:
        return _shape(mean, vector), _shape(np.full(x.shape[1], np.inf), vector), float(N)
    # independent frames: the weighted mean's variance from the weighted scatter
    resid = x - mean
    iid = np.sqrt((w**2 * resid**2).sum(axis=0) / w.sum(axis=0) ** 2 * N / (N - 1))
    batches = max(MIN_BATCHES, int(2 * N ** (1 / 3)))
    if N < 2 * batches:
        stderr = iid
    else:
        starts = (np.arange(batches) * N) // batches
        wb = np.add.reduceat(w, starts, axis=0)
        mb = np.add.reduceat(w * x, starts, axis=0) / wb
        # the weighted mean of the batch means is the mean; their weighted scatter its error
        scatter = (wb**2 * (mb - mean) ** 2).sum(axis=0) / wb.sum(axis=0) ** 2
        # a scatter from few batches is itself uncertain: widen it as Student's t would (at 95 %),
        # so that mean ± 2 standard errors covers as a normal band does
        stderr = np.maximum(np.sqrt(scatter * batches / (batches - 1)) * _student(batches - 1), iid)
    spread = np.sqrt((w * resid**2).sum(axis=0) / w.sum(axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        n_eff = np.where(stderr > 0, (spread / stderr) ** 2, N)
    return _shape(mean, vector), _shape(stderr, vector), float(np.clip(np.min(n_eff), 1.0, N))


def _student(dof: int) -> float:
    """Student's t quantile at 97.5 % over the normal one (Cornish-Fisher expansion in 1 / dof)."""
    z = 1.959964
    t = z + (z**3 + z) / (4 * dof) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * dof**2)
    return t / z


def _shape(a: np.ndarray, vector: bool) -> np.ndarray:
    return a if vector else a[0]
