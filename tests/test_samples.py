"""The shipped samples/ are exactly what `jumpcheck sample` writes, and check as expected."""

from __future__ import annotations

import re

import numpy as np
import pytest

import jumpcheck
from jumpcheck.containers.json import dumps as tree_to_json
from jumpcheck.containers.json import loads as parse_json
from jumpcheck.exact import SAMPLES
from jumpcheck.readers import read_tree
from jumpcheck.writers import write_tree

from .conftest import SAMPLES as SAMPLE_DIR


def _same(a, b, path=""):
    assert type(a) is type(b) or isinstance(a, np.ndarray), path
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=path)
    else:
        assert a == b, path


@pytest.mark.parametrize("sample", list(SAMPLES.values()), ids=lambda s: s.name)
def test_shipped_sample_is_up_to_date(sample, tmp_path):
    shipped = SAMPLE_DIR / sample.filename
    assert shipped.exists(), f"run: jumpcheck sample --all -o samples/ ({shipped} is missing)"
    fresh = tmp_path / sample.filename
    write_tree(sample.build(), fresh)
    if sample.format == "json":
        assert shipped.read_bytes() == fresh.read_bytes()
    else:
        _same(read_tree(fresh), read_tree(shipped))


#: figures for the README (``jumpcheck plot``), not samples
PLOTS = SAMPLE_DIR / "plots"


def test_no_stray_files_in_samples():
    expected = {s.filename for s in SAMPLES.values()}
    assert {p.name for p in SAMPLE_DIR.iterdir() if p != PLOTS} == expected


def test_the_readmes_figure_exists():
    """samples/plots/ holds the README's figure: jumpcheck plot SAMPLE -o samples/plots/SAMPLE.png."""
    from .conftest import ROOT

    linked = re.findall(r"\]\((samples/plots/[^)]+)\)", (ROOT / "README.md").read_text())
    assert linked == ["samples/plots/string-bad-compatibility.png"]
    assert sorted(p.name for p in PLOTS.iterdir()) == ["string-bad-compatibility.png"]
    data = (ROOT / linked[0]).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) < 150_000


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
