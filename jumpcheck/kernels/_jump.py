"""Jumps of sums of terms, with the scale used by the tolerances (SPEC §5).

A check residual is ``[[a + b + ...]] = (a+ + b+ + ...) - (a- + b- + ...)``;
its scale is the sum of the norms of every term on both sides, so that a
relative tolerance compares the residual with the size of what cancelled.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot product over the last axis."""
    return np.einsum("...i,...i->...", a, b)


def norm(v: np.ndarray) -> np.ndarray:
    """Row-wise Euclidean norm over the last axis."""
    return np.sqrt(dot(v, v))


def magnitude(q: np.ndarray) -> np.ndarray:
    """``|q|`` per sample: absolute value, vector norm or Frobenius norm."""
    if q.ndim <= 1:
        return np.abs(q)
    flat = q.reshape(q.shape[0], -1)
    return np.sqrt(np.einsum("ij,ij->i", flat, flat))


class Term(NamedTuple):
    """A term whose magnitude is known already, e.g. ``|c v| = |c| |v|`` with ``|v|`` shared."""

    value: np.ndarray
    size: np.ndarray


def _value(t) -> np.ndarray:
    return t.value if isinstance(t, Term) else t


def _size(t) -> np.ndarray:
    return t.size if isinstance(t, Term) else magnitude(np.asarray(t))


class Jump(NamedTuple):
    """``value = [[sum of terms]]`` and ``scale = sum of |term|`` per sample."""

    value: np.ndarray
    scale: np.ndarray

    @property
    def residual(self) -> np.ndarray:
        """``|value|`` per sample."""
        return magnitude(self.value)


def jump(plus: Sequence[np.ndarray | Term], minus: Sequence[np.ndarray | Term]) -> Jump:
    """``[[sum(terms)]] = sum(plus) - sum(minus)`` with the scale of SPEC §5.

    A term is an array, or a :class:`Term` that brings its own magnitude.
    """
    p, m = [_value(t) for t in plus], [_value(t) for t in minus]
    value = sum(p[1:], start=p[0]) - sum(m[1:], start=m[0])
    sizes = [_size(t) for t in (*plus, *minus)]
    return Jump(value, sum(sizes[1:], start=sizes[0]))


def deviation(value: np.ndarray, target: np.ndarray, value_scale: np.ndarray) -> Jump:
    """``value - target``, with the scale of value's terms plus ``|target|``."""
    return Jump(value - target, value_scale + magnitude(target))


def difference(a: Jump, b: Jump) -> Jump:
    """``a - b`` of two forms of one quantity; every term of both enters the scale."""
    return Jump(a.value - b.value, a.scale + b.scale)
