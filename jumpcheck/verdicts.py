"""Verdicts on measured data: the error model, the equivalence rule and the count of frames
(docs/reference/spec.md §9).

A jump document extracted from fields is a measurement. Its record means carry a statistical
part ``u_stat`` (the standard error from batch means, which shrinks with the number of frames)
and a systematic part ``u_sys`` (what every frame shares and no average removes: the
extraction's own per-frame δ, not divided by √n, and the bulk imbalance over the fit windows).
``u = √(u_stat² + u_sys²)``.

**The equivalence rule.** With a tolerance τ and the coverage k (:data:`COVERAGE`), a quantity
``q`` that should vanish (a declared supply's deviation) passes when ``|q| + k u ≤ τ``, fails
when ``|q| − k u > τ``, and is inconclusive otherwise: a measurement that cannot tell is never a
fail. ``tau_pass = |q| + k u`` is the smallest τ that would pass, ``tau_fail = |q| − k u`` the
largest that would fail (none when it is ≤ 0).

**The count of frames.** A per-frame check on measured data does not let the worst of hundreds
of frames decide, nor the least resolved: with calibrated one-standard-deviation δ, a frame's
residual lies beyond ``τ + k δ`` with probability ``p0 = erfc(k/√2)`` (0.27 % at k = 3), so
about one frame in 370 does so by chance. Frames are correlated (a wake, a slow drift), so
they are counted in the batches of the batch means: a batch of ``b`` frames holds a frame
beyond with probability at most ``1 − (1 − p0)^b`` (reached when its frames are independent),
and the check fails only when the number of such batches is improbable under that rate (a
binomial tail below :data:`FALSE_ALARM`). It passes when most frames (:data:`RESOLVED`) show
it holds, their band included, and none contradicts it beyond chance; the frames whose band
exceeds the tolerance cannot tell, and where they are the majority the check is inconclusive.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .report import Status
from .tolerances import COVERAGE

#: the per-frame rule's false-alarm rate: a check fails when the binomial tail of its count of
#: batches with a frame beyond τ + kδ is below this
FALSE_ALARM = 1e-3
#: a per-frame check passes when at least this fraction of its frames lies wholly within the
#: tolerance (and none beyond it but by chance): the others are frames that cannot tell
RESOLVED = 0.5
#: the chance that a calibrated error exceeds k standard deviations (two-sided normal tail)
P_BEYOND = math.erfc(COVERAGE / math.sqrt(2.0))


def binomial_tail(k: int, n: int, p: float) -> float:
    """``P(X ≥ k)`` for ``X ~ Binomial(n, p)``, summed in logarithms (exact to rounding)."""
    if k <= 0:
        return 1.0
    if k > n:
        return 0.0
    if p <= 0.0:
        return 0.0
    if p >= 1.0:
        return 1.0
    j = np.arange(k, n + 1)
    lg = np.vectorize(math.lgamma)
    logs = lg(n + 1.0) - lg(j + 1.0) - lg(n - j + 1.0) + j * math.log(p) + (n - j) * math.log1p(-p)
    top = float(logs.max())
    return min(1.0, math.exp(top) * float(np.exp(logs - top).sum()))


def equivalence(deviation: float, u: float, tau: float) -> tuple[Status, float, float | None]:
    """The equivalence verdict of a deviation ``|q|`` with uncertainty ``u`` against ``tau``:
    ``(status, tau_pass, tau_fail)`` (module docstring)."""
    tau_pass = deviation + COVERAGE * u
    low = deviation - COVERAGE * u
    tau_fail = low if low > 0 else None
    if not (math.isfinite(deviation) and math.isfinite(u)):
        return Status.FAIL if not math.isfinite(deviation) else Status.INCONCLUSIVE, tau_pass, tau_fail
    if tau_pass <= tau:
        return Status.PASS, tau_pass, tau_fail
    if tau_fail is not None and tau_fail > tau:
        return Status.FAIL, tau_pass, tau_fail
    return Status.INCONCLUSIVE, tau_pass, tau_fail


class FrameCounts:
    """Per-frame categories of one check on measured data, accumulated chunk by chunk: frames
    whose interval ``r ± kδ`` lies wholly within the bound (``within``), wholly beyond it
    (``beyond``), or neither; and the batches (of the batch means) that hold a frame beyond."""

    def __init__(self, n: int, batch: int) -> None:
        self.n, self.batch = n, batch
        self.total = self.within = self.beyond = 0
        self.batches_used = np.zeros(-(-n // batch) if n else 0, dtype=bool)
        self.batches_beyond = np.zeros_like(self.batches_used)

    def add(
        self, start: int, beyond: np.ndarray, within: np.ndarray, defined: np.ndarray | None = None
    ) -> None:
        """One chunk's frames from ``start``: which lie wholly beyond and wholly within the bound
        (``defined``: the frames at which the check applies; None: every frame)."""
        m = beyond.shape[0]
        index = (start + np.arange(m)) // self.batch
        use = np.ones(m, dtype=bool) if defined is None else np.broadcast_to(defined, (m,))
        beyond, within = beyond & use, within & use
        self.total += int(use.sum())
        self.within += int(within.sum())
        self.beyond += int(beyond.sum())
        self.batches_used[index[use]] = True
        self.batches_beyond[index[beyond]] = True

    def merged(self, other: FrameCounts) -> FrameCounts:
        out = FrameCounts(self.n, self.batch)
        out.total, out.within, out.beyond = (
            self.total + other.total,
            self.within + other.within,
            self.beyond + other.beyond,
        )
        out.batches_used = self.batches_used | other.batches_used
        out.batches_beyond = self.batches_beyond | other.batches_beyond
        return out

    def summary(self) -> dict[str, Any]:
        """The counts, what a calibrated δ would give, and the binomial tail of the batches."""
        B = int(self.batches_used.sum())
        hit = int(self.batches_beyond.sum())
        size = min(self.batch, max(1, self.total))
        p_batch = 1.0 - (1.0 - P_BEYOND) ** size
        return {
            "frames": self.total,
            "frames_within": self.within,
            "frames_beyond": self.beyond,
            "frames_expected": P_BEYOND * self.total,
            "batches": B,
            "batches_beyond": hit,
            "batches_expected": p_batch * B,
            "p_value": binomial_tail(hit, B, p_batch),
            "false_alarm": FALSE_ALARM,
        }

    def status(self) -> tuple[Status, dict[str, Any]]:
        """fail on statistical evidence only; pass when no frame contradicts the check beyond
        chance and most frames (:data:`RESOLVED`) show it within the tolerance, their band
        included; else inconclusive (too few frames can tell)."""
        s = self.summary()
        if s["p_value"] < FALSE_ALARM:
            return Status.FAIL, s
        if self.within >= RESOLVED * self.total:
            return Status.PASS, s
        return Status.INCONCLUSIVE, s


__all__ = [
    "FALSE_ALARM",
    "P_BEYOND",
    "RESOLVED",
    "FrameCounts",
    "binomial_tail",
    "equivalence",
]
