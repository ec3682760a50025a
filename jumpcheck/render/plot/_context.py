"""What a case's figure needs beyond its report: the declared supplies' values and the size of
each supply's terms, from the checked document.

The report says which supplies were declared, not their values; and a supply's value means
nothing without the size of the terms it is the sum of: ``P = 1e-17`` is zero to rounding
when its terms are of order one. Both come from the document here, with the engine's own
functions (no physics is repeated).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..._types import Document
from ...bodies import for_document
from ...bodies._base import take
from ...engine import DEFAULT_CHUNK, Options, declared_supplies


@dataclass(frozen=True)
class Context:
    """The declared supplies (name -> values: one row, or one per sample) and, per supply and
    sample, the size of the terms it is computed from (the scale its check uses)."""

    declared: Mapping[str, np.ndarray] = field(default_factory=dict)
    scales: Mapping[str, np.ndarray] = field(default_factory=dict)
    #: per supply and sample, its physical scale, on which a declared supply's tolerance is
    #: stated (docs/reference/spec.md §9; absent for a body without one: its terms' sizes serve)
    physical: Mapping[str, np.ndarray] = field(default_factory=dict)


def context(document: Document, options: Options, agent: str | None = None) -> Context:
    """The context of a validated jump-state document checked with ``options``; ``agent`` is
    the case's agent (``CaseReport.agent``: A's and G's scales depend on it)."""
    body = for_document(document)
    declared = {k: np.asarray(v, dtype=float) for k, v in declared_supplies(document, options).items()}
    state = body.state(document)
    n = document.n_samples
    # a named agent of this body (a sheet tip's are tip, arm:NAME and contour-mean), else the
    # body's default: an agent given as a velocity is data, and A's scale is bounded below
    named = agent if agent and agent != "velocity" else None
    fallback = named or body.default_agent(state)
    parts: dict[str, list[np.ndarray]] = {}
    physical: dict[str, list[np.ndarray]] = {}
    for start in range(0, n, DEFAULT_CHUNK):
        stop = min(n, start + DEFAULT_CHUNK)
        ev = body.evaluate(take(state, start, stop), checks=False)
        supplies = ev.supplies(fallback)
        for name, q in supplies.items():
            parts.setdefault(name, []).append(np.broadcast_to(q.scale, (stop - start,)))
        for name, scale in (ev.scales(fallback) or {}).items():
            physical.setdefault(name, []).append(np.broadcast_to(scale, (stop - start,)))
        if named is None:  # an agent's velocity given as data: A's terms are at most W's and P·V's
            parts["A"][-1] = np.maximum.reduce([parts[k][-1] for k in ("E", "W", "D")])
        # G = A / speed where the discontinuity moves through the material
        speed = np.broadcast_to(ev.kinematics.speed, (stop - start,))
        G = np.divide(parts["A"][-1], speed, out=np.zeros(stop - start), where=speed > 0)
        parts.setdefault("G", []).append(G)
    scales = {k: np.concatenate(v) for k, v in parts.items()}
    return Context(declared, scales, {k: np.concatenate(v) for k, v in physical.items()})
