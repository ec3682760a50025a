"""Terms, jumps of sums of terms, and the scale used by the tolerances (docs/reference/spec.md §5).

The one kernel convention: a *side kernel* takes a side's named arrays as
keywords and returns a :class:`Term`, the sum of the terms it is made of
together with the magnitude of each term; :func:`jump` subtracts the minus
side's Term from the plus side's. A check residual is
``[[a + b + ...]] = (a+ + b+ + ...) - (a- + b- + ...)`` and its scale is the
sum of the magnitudes of every term on both sides, so that a relative
tolerance compares the residual with the size of what cancelled.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot product over the last axis."""
    return np.einsum("...i,...i->...", a, b)


def square(v: np.ndarray, known: np.ndarray | None = None) -> np.ndarray:
    """Row-wise ``v·v`` (``known``: that square, when it is computed already, e.g. with a norm)."""
    return dot(v, v) if known is None else known


def norm(v: np.ndarray, known: np.ndarray | None = None) -> np.ndarray:
    """Row-wise Euclidean norm over the last axis (``known``: the norm, when it is computed
    already)."""
    return np.sqrt(dot(v, v)) if known is None else known


def magnitude(q: np.ndarray) -> np.ndarray:
    """``|q|`` per sample: absolute value, vector norm or Frobenius norm."""
    if q.ndim <= 1:
        return np.abs(q)
    flat = q.reshape(q.shape[0], -1)
    return np.sqrt(np.einsum("ij,ij->i", flat, flat))


def _total(sizes: tuple[np.ndarray, ...]) -> np.ndarray:
    return sum(sizes[1:], start=sizes[0])


@dataclass(frozen=True, slots=True)
class Term:
    """A sum of terms on one side: each term's value and its magnitude.

    ``term(a) + term(b)`` is the Term of ``a + b``, whose scale is
    ``|a| + |b|``. The terms are kept apart and summed in order when the
    value is asked for, so that a sum of sums adds up exactly as one sum.
    """

    values: tuple[np.ndarray, ...]
    sizes: tuple[np.ndarray, ...]

    @property
    def value(self) -> np.ndarray:
        """The sum of the terms."""
        return _total(self.values)

    @property
    def scale(self) -> np.ndarray:
        """The sum of the terms' magnitudes."""
        return _total(self.sizes)

    def __add__(self, other: Term) -> Term:
        return Term(self.values + other.values, self.sizes + other.sizes)


def term(value: np.ndarray, size: np.ndarray | None = None) -> Term:
    """One term; ``size`` is its magnitude when it is known already (e.g. ``|c| |v|``)."""
    return Term((value,), (magnitude(np.asarray(value)) if size is None else size,))


def scaled(c: np.ndarray, v: np.ndarray, v_norm: np.ndarray | None = None) -> Term:
    """The term ``c v`` (a scalar per sample times a vector per sample), sized ``|c| |v|`` when
    ``|v|`` is given (``v_norm``), else by its own norm."""
    return term(c[:, None] * v, None if v_norm is None else np.abs(c) * v_norm)


class Jump(NamedTuple):
    """``value = [[sum of terms]]`` and ``scale = sum of |term|`` per sample."""

    value: np.ndarray
    scale: np.ndarray

    @property
    def residual(self) -> np.ndarray:
        """``|value|`` per sample."""
        return magnitude(self.value)


def jump(plus: Term, minus: Term) -> Jump:
    """``[[q]] = q+ - q-`` of a side kernel's two Terms, with the scale of docs/reference/spec.md §5."""
    return Jump(plus.value - minus.value, _total(plus.sizes + minus.sizes))


def deviation(value: np.ndarray, target: np.ndarray, value_scale: np.ndarray) -> Jump:
    """``value - target``, with the scale of value's terms plus ``|target|``."""
    return Jump(value - target, value_scale + magnitude(target))


def difference(a: Jump, b: Jump) -> Jump:
    """``a - b`` of two forms of one quantity; every term of both enters the scale."""
    return Jump(a.value - b.value, a.scale + b.scale)
