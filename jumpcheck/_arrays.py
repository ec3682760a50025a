"""Coercion of input values to float64 arrays with a leading sample axis.

Every array field of a document has a *kind* that fixes its trailing shape;
the leading axis counts samples (length N, or 1 for a value that broadcasts):

========  ==================  =================================
kind      accepted input      stored as
========  ==================  =================================
scalar    ``()`` or ``(n,)``  ``(n,)``
vector    ``(d,)``/``(n,d)``  ``(n, 3)``, d in {2, 3}; z = 0 added
pair      ``(2,)``/``(n,2)``  ``(n, 2)`` (surface components)
frame     ``(2,d)``/(n,2,d)   ``(n, 2, 3)`` (``X_a[n, alpha]``)
matrix    ``(2,2)``/(n,2,2)   ``(n, 2, 2)`` (``sigma^ab``, ``a_ab``)
corr.     ``(d,d)``/(n,d,d)   ``(n, 3, 3)``: the correlation of a vector's components;
                              planar ones get z uncorrelated (1 on the diagonal)
hessian   ``(2,2,d)``/(n,2,2,d) ``(n, 2, 2, 3)`` (``X_ab[n, alpha, beta]`` = ∂α∂βX)
========  ==================  =================================

The ``points_*`` kinds hold one value of the corresponding kind at each of K points of a curve
(a contour around a sheet's tip, docs/reference/spec.md §2.4): ``points`` is ``(K,)``/``(n, K)``, and
``points_vector``, ``points_pair``, ``points_frame``, ``points_matrix`` put a K axis of any length
before the trailing shape above (``(n, K, 3)``, ``(n, K, 2)``, ``(n, K, 2, 3)``, ``(n, K, 2, 2)``).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ._memory import release
from .errors import JumpcheckError

#: rows per pass when scanning a large (memory-mapped) array
SCAN_ROWS = 1 << 16
#: the deepest nesting of lists an array of a document has (samples × 3 × 3 at most) is far below
MAX_DEPTH = 8

#: marks an axis of points (any length >= 1) in :data:`TRAILING`
POINTS = 0

#: trailing shape of one sample, per kind (``None`` marks the spatial axis, 2 or 3; ``POINTS`` an
#: axis of points of any length)
TRAILING: dict[str, tuple[int | None, ...]] = {
    "scalar": (),
    "vector": (None,),
    "pair": (2,),
    "frame": (2, None),
    "matrix": (2, 2),
    "correlation": (None, None),
    "points": (POINTS,),
    "points_vector": (POINTS, None),
    "points_pair": (POINTS, 2),
    "points_frame": (POINTS, 2, None),
    "points_matrix": (POINTS, 2, 2),
    "hessian": (2, 2, None),
}


def _describe(shape: tuple[int, ...]) -> str:
    return "a single number" if shape == () else "shape " + "×".join(map(str, shape))


def _locate_non_number(value: Any) -> JumpcheckError | None:
    """The error for the first entry that is not a number (with its index), or None (depth first,
    with a stack of its own: a hostile list may nest as deep as the parser allows)."""
    stack: list[tuple[Any, tuple[int, ...]]] = [(value, ())]
    while stack:
        item, index = stack.pop()
        if isinstance(item, (list, tuple)):
            stack.extend((item[i], (*index, i)) for i in range(len(item) - 1, -1, -1))
            continue
        if isinstance(item, bool) or not isinstance(item, (int, float, np.number)):
            shown = "null" if item is None else repr(item)
            if len(shown) > 40:
                shown = shown[:37] + "..."
            return JumpcheckError(f"expected a number, got {shown}", index=index)
    return None


def numbers(value: Any) -> np.ndarray:
    """``value`` as a float64 array of any shape: numbers only, not ragged, no pickles.

    Finiteness is checked by the callers (they know which indices to report).
    """
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "fiu":
            if value.dtype.kind == "O":
                raise JumpcheckError("object arrays are not accepted (no pickled data)")
            raise JumpcheckError(f"expected numbers, got an array of dtype {value.dtype}")
        return np.asarray(value, dtype=np.float64)
    if isinstance(value, (bool, str, dict)) or value is None:
        what = "null" if value is None else type(value).__name__
        raise JumpcheckError(f"expected a number or an array of numbers, got {what}")
    if isinstance(value, (list, tuple)) and not all(_numeric(t) for t in _leaf_types(value)):
        # found before numpy sees the list: a long text in it would become a huge string array
        raise _locate_non_number(value) or JumpcheckError("ragged array (rows of different lengths)")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except ValueError:
        raise JumpcheckError("ragged array (rows of different lengths)") from None
    except (OverflowError, TypeError):
        raise _locate_non_number(value) or JumpcheckError("a number too large for a float") from None
    return arr


def _numeric(kind: type) -> bool:
    """Numbers as a parser gives them (int, float), numpy's, and arrays (their dtype is checked
    on conversion); bool is not a number here."""
    return kind is not bool and issubclass(kind, (int, float, np.number, np.ndarray))


def _leaf_types(value: list[Any] | tuple[Any, ...]) -> set[type]:
    """The types of the leaves of nested lists, gathered a level at a time at C speed (no
    Python loop over the entries). Lists mixed with other values count as leaves too."""
    depth = 0
    while True:
        level: Any = value
        for _ in range(depth):
            level = itertools.chain.from_iterable(level)
        types = set(map(type, level))
        if not (types and types <= {list, tuple}):
            return types
        depth += 1
        if depth > MAX_DEPTH:
            raise JumpcheckError(f"lists nested more than {MAX_DEPTH} deep: not an array of a document")


def first_non_finite(arr: np.ndarray) -> tuple[int, ...] | None:
    """Index of the first NaN or infinity, scanning in passes of SCAN_ROWS rows."""
    for start in range(0, arr.shape[0], SCAN_ROWS):
        part = arr[start : start + SCAN_ROWS]
        finite = np.isfinite(part)
        if not finite.all():
            bad = np.argwhere(~finite)[0]
            return (start + int(bad[0]), *map(int, bad[1:]))
        if arr.base is not None:  # a view (of a memory map, maybe): an array of its own is none
            release(arr, start + SCAN_ROWS)
    return None


def coerce(value: Any, kind: str) -> np.ndarray:
    """Validate ``value`` as an array of ``kind``; raise JumpcheckError (no field set).

    An error that concerns one entry carries its index, e.g. ``(3, 1)`` for
    ``not a finite number`` (the caller adds the field).
    """
    return coerce_single(value, kind)[0]


def coerce_single(value: Any, kind: str) -> tuple[np.ndarray, bool]:
    """:func:`coerce`, and whether ``value`` was a single item (no sample axis: it broadcasts).

    The input's shape is known only once it is an array: asking ``np.ndim`` of a nested list
    would convert it a second time.
    """
    arr = numbers(value)
    if arr.size == 0:
        raise JumpcheckError("empty array (no samples)")
    shape_in = arr.shape

    trailing = TRAILING[kind]
    t = len(trailing)
    if arr.ndim not in (t, t + 1):
        raise JumpcheckError(f"{_describe(arr.shape)} does not fit a {kind} field {_expect(kind)}")
    single = arr.ndim == t
    if single:
        arr = arr[np.newaxis]
    for axis, want in enumerate(trailing, start=1):
        have = arr.shape[axis]
        if want is None:
            if have not in (2, 3):
                what = (
                    "a correlation matrix needs 2 or 3 rows and columns"
                    if kind == "correlation"
                    else ("a vector needs 2 or 3 components")
                )
                raise JumpcheckError(f"{what}, got {have} ({_describe(shape_in)})")
        elif want != POINTS and have != want:
            raise JumpcheckError(f"{_describe(shape_in)} does not fit a {kind} field {_expect(kind)}")
    bad = first_non_finite(arr)
    if bad is not None:
        raise JumpcheckError("not a finite number", index=bad[1 if single else 0 :])
    if kind == "correlation":
        return _square(arr, shape_in), single
    if trailing and trailing[-1] is None and arr.shape[-1] == 2:
        arr = np.concatenate([arr, np.zeros((*arr.shape[:-1], 1))], axis=-1)
    return arr, single


def _square(arr: np.ndarray, shape_in: tuple[int, ...]) -> np.ndarray:
    """A correlation matrix per sample, (n, d, d) with d = 2 or 3, as (n, 3, 3): a planar
    vector's z component (zero, with zero uncertainty) is uncorrelated with the others."""
    if arr.shape[1] != arr.shape[2]:
        raise JumpcheckError(f"a correlation matrix is square, got {_describe(shape_in)}")
    if arr.shape[1] == 2:
        out = np.zeros((arr.shape[0], 3, 3))
        out[:, :2, :2] = arr
        out[:, 2, 2] = 1.0
        return out
    return arr


def _expect(kind: str) -> str:
    return {
        "scalar": "(a number, or N numbers)",
        "vector": "(a vector [x, y(, z)], or N of them)",
        "pair": "(a pair [a1, a2], or N of them)",
        "frame": "(two vectors [X_1, X_2], or N such pairs)",
        "matrix": "(a 2×2 matrix, or N of them)",
        "correlation": "(a 3×3 (or 2×2) correlation matrix, or N of them)",
        "points": "(K numbers, one per point, or N rows of them)",
        "points_vector": "(K vectors, one per point, or N rows of them)",
        "points_pair": "(K pairs, one per point, or N rows of them)",
        "points_frame": "(K frames [X_1, X_2], one per point, or N rows of them)",
        "points_matrix": "(K 2×2 matrices, one per point, or N rows of them)",
        "hessian": "(2×2 vectors [[X_11, X_12], [X_21, X_22]], or N of them)",
    }[kind]
