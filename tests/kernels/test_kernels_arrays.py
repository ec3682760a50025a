"""Coercion of input values to sample arrays (jumpcheck._arrays)."""

import numpy as np
import pytest

from jumpcheck._arrays import coerce, coerce_single
from jumpcheck.errors import JumpcheckError


@pytest.mark.parametrize(
    ("value", "kind", "shape"),
    [
        (2.0, "scalar", (1,)),
        ([1.0, 2.0, 3.0], "scalar", (3,)),
        ([1, 2, 3], "vector", (1, 3)),
        ([1, 2], "vector", (1, 3)),
        ([[1, 2], [3, 4], [5, 6]], "vector", (3, 3)),
        ([0.5, 0.25], "pair", (1, 2)),
        ([[1, 0, 0], [0, 1, 0]], "frame", (1, 2, 3)),
        ([[[1, 0], [0, 1]]] * 4, "frame", (4, 2, 3)),
        ([[1, 0], [0, 1]], "matrix", (1, 2, 2)),
    ],
)
def test_shapes(value, kind, shape):
    arr = coerce(value, kind)
    assert arr.shape == shape
    assert arr.dtype == np.float64


@pytest.mark.parametrize(
    ("value", "kind", "single"),
    [
        (2.0, "scalar", True),
        ([2.0], "scalar", False),
        ([1, 2, 3], "vector", True),
        ([[1, 2, 3]], "vector", False),
        (np.zeros((5, 2)), "vector", False),
        ([[1, 0, 0], [0, 1, 0]], "frame", True),
        ([[[1, 0], [0, 1]]] * 4, "frame", False),
        ([[1, 0], [0, 1]], "correlation", True),
    ],
)
def test_whether_a_value_was_a_single_item(value, kind, single):
    """coerce_single says whether the input had no sample axis (it broadcasts), from the array
    it made: the same array as coerce gives."""
    arr, got = coerce_single(value, kind)
    assert got is single
    np.testing.assert_array_equal(arr, coerce(value, kind))


def test_planar_vectors_get_z_zero():
    arr = coerce([[1.5, -2.0], [3.0, 4.0]], "vector")
    np.testing.assert_array_equal(arr, [[1.5, -2.0, 0.0], [3.0, 4.0, 0.0]])


def test_planar_frames_get_z_zero():
    arr = coerce([[1.0, 2.0], [3.0, 4.0]], "frame")
    np.testing.assert_array_equal(arr, [[[1.0, 2.0, 0.0], [3.0, 4.0, 0.0]]])


@pytest.mark.parametrize(
    ("value", "kind", "message"),
    [
        ([[0, 0, 0], [0, 1, float("nan")]], "vector", "[1][2]: not a finite number"),
        ([0, float("inf"), 0], "vector", "[1]: not a finite number"),
        ([[0, 0, 0], [0, 1, "a"]], "vector", "[1][2]: expected a number, got 'a'"),
        ([1, 2, 3, 4], "vector", "a vector needs 2 or 3 components, got 4"),
        ([], "scalar", "empty array"),
        ([[1, 2], [3]], "vector", "ragged array"),
        ("abc", "scalar", "expected a number or an array of numbers, got str"),
        (None, "scalar", "got null"),
        ([[1, 2, 3]], "scalar", "does not fit a scalar field"),
        (np.array([object()], dtype=object), "scalar", "object arrays are not accepted"),
    ],
)
def test_errors_name_the_entry(value, kind, message):
    with pytest.raises(JumpcheckError) as info:
        coerce(value, kind)
    assert message in info.value.located()
