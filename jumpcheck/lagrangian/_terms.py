"""One side of a bracket with the sizes of its terms, and the jump of two sides (SPEC §5).

numpy only: the generated kernels return these, and the engine needs no sympy.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..kernels._jump import Jump


class Term(NamedTuple):
    """A one-sided value and the norms of its additive terms (``scale = sum(sizes)``)."""

    value: np.ndarray
    sizes: list[np.ndarray]

    @property
    def scale(self) -> np.ndarray:
        return sum(self.sizes[1:], start=self.sizes[0]) if self.sizes else np.zeros(1)


def jump(plus: Term, minus: Term) -> Jump:
    """``[[q]] = q+ − q−``, scaled by every term's norm on both sides (SPEC §5)."""
    return Jump(plus.value - minus.value, plus.scale + minus.scale)


def residual(side: Term) -> Jump:
    """A one-sided residual (a constraint, a constitutive law) as a Jump that must vanish."""
    return Jump(side.value, side.scale)
