"""Supplies shared by every body, from the momentum and energy brackets (SPEC §3).

Each body supplies ``P`` (its momentum jump) and ``W`` (the bracket on the
left of its energy jump condition); the rest follows the same way for all.
"""

from __future__ import annotations

import numpy as np

from ._jump import Jump, dot, norm


def energy(P: Jump, W: Jump, X_t_plus, X_t_minus, X_t_plus_norm=None, X_t_minus_norm=None) -> Jump:
    """``E = W - ½ P·(X_t+ + X_t-)``, the Galilean-invariant power supply.

    Right side of eqs. ``energyjump``, ``energyjumpsurf``, ``energyjumpelastica``.
    The norms of X_t± may be given when they are known already.
    """
    value = W.value - 0.5 * dot(P.value, X_t_plus + X_t_minus)
    speeds = (norm(X_t_plus) if X_t_plus_norm is None else X_t_plus_norm) + (
        norm(X_t_minus) if X_t_minus_norm is None else X_t_minus_norm
    )
    scale = W.scale + 0.5 * norm(P.value) * speeds
    return Jump(value, scale)


def dissipation(P: Jump, W: Jump, w: np.ndarray) -> Jump:
    """``D = W - P·w``: power absorbed at a discontinuity moving with spatial velocity ``w``."""
    return Jump(W.value - dot(P.value, w), W.scale + norm(P.value) * norm(w))


def release_rate(E: Jump, speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``G = E / speed`` where ``speed > 0``; returns ``(G, defined)`` (G is 0 elsewhere)."""
    defined = speed > 0
    G = np.divide(E.value, speed, out=np.zeros(np.broadcast(E.value, speed).shape), where=defined)
    return G, np.broadcast_to(defined, G.shape)
