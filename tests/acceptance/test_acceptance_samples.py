"""The shipped samples/ are exactly what `jumpcheck sample` writes, and check as expected."""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.containers.json import dumps as tree_to_json
from jumpcheck.containers.json import loads as parse_json
from jumpcheck.exact import SAMPLES
from jumpcheck.readers import read_tree
from jumpcheck.writers import write_tree
from tests.helpers import SAMPLES as SAMPLE_DIR

#: the exact states use matrix products, which the BLAS kernel numpy picks for the CPU rounds
#: differently in the last bit (OpenBLAS's SkylakeX kernels wrote the shipped samples; its Zen
#: and Haswell kernels move the coordinates by up to 9e-16): the shipped numbers are compared
#: within a few units of rounding on O(1) values, everything else exactly
ROUNDING = {"rtol": 1e-13, "atol": 1e-14}


def _same(a, b, path=""):
    assert type(a) is type(b) or isinstance(a, np.ndarray | float), path
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and a and all(isinstance(x, dict | str) for x in a):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, np.ndarray | float | list):
        x, y = np.asarray(a), np.asarray(b)
        assert x.shape == y.shape and x.dtype.kind == y.dtype.kind, path
        if x.dtype.kind == "f":
            np.testing.assert_allclose(x, y, err_msg=path, **ROUNDING)
        else:
            np.testing.assert_array_equal(x, y, err_msg=path)
    else:
        assert a == b, path


@pytest.mark.parametrize("sample", list(SAMPLES.values()), ids=lambda s: s.name)
def test_shipped_sample_is_up_to_date(sample, tmp_path):
    shipped = SAMPLE_DIR / sample.filename
    assert shipped.exists(), f"run: jumpcheck sample --all -o samples/ ({shipped} is missing)"
    fresh = tmp_path / sample.filename
    write_tree(sample.build(), fresh)
    _same(read_tree(fresh), read_tree(shipped))


def test_no_stray_files_in_samples():
    expected = {s.filename for s in SAMPLES.values()}
    assert {p.name for p in SAMPLE_DIR.iterdir()} == expected


def test_both_formats_are_represented():
    assert {s.format for s in SAMPLES.values()} == {"json", "npz"}
    assert any(s.expect == 1 for s in SAMPLES.values())


@pytest.mark.parametrize("sample", list(SAMPLES.values()), ids=lambda s: s.name)
def test_sample_outcome(sample):
    assert jumpcheck.check(SAMPLE_DIR / sample.filename).exit_code == sample.expect


def test_json_round_trip_is_lossless():
    tree = SAMPLES["string-cayley"].build()
    text = tree_to_json(tree)
    again = jumpcheck.documents.parse(parse_json(text, "x"))
    np.testing.assert_array_equal(again.plus.X_s, tree["plus"]["X_s"])
    np.testing.assert_array_equal(again.jump.s0_dot, tree["jump"]["s0_dot"])
