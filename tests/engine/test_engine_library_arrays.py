"""Arrays in, results out (issue 14, item 3): check, load and extract take paths, trees of numpy
arrays and xarray Datasets alike; extraction settings may be a dict; jumpcheck.extract is a function."""

from __future__ import annotations

import subprocess
import sys
import types

import numpy as np
import pytest
import xarray as xr

import jumpcheck
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.fields import MU, Cayley, Fold, sample
from jumpcheck.testing import assert_jump_conditions
from jumpcheck.writers import write_tree
from tests.helpers import ROOT, SAMPLES, string_tree


@pytest.fixture(scope="module")
def fields():
    return sample(Fold(), 60, frames=25)


def test_extract_is_callable_and_takes_every_form(tmp_path, fields):
    path = tmp_path / "fields.h5"
    write_tree(fields, path)
    from_path = jumpcheck.extract(path, {"window": 14, "frames": "2:23"})
    from_tree = jumpcheck.extract(fields, {"window": 14, "frames": "2:23"})
    settings = jumpcheck.extraction.Settings(window=14, frames=slice(2, 23))
    from_document = jumpcheck.extract(jumpcheck.load(fields), settings)
    assert from_path.info["settings"] == from_tree.info["settings"] == from_document.info["settings"]
    assert from_path.info["settings"]["window"] == 14 and from_path.info["settings"]["frames"] == "2:23"
    assert from_path.tree["extraction"]["source"] == str(path)
    assert from_tree.tree["extraction"]["source"] == "<document>"
    assert "source" not in from_document.tree["extraction"]  # as jumpcheck.extract always did
    for name in ("plus", "minus"):
        for key, value in from_tree.tree[name].items():
            if isinstance(value, np.ndarray):
                np.testing.assert_array_equal(value, from_path.tree[name][key])
    # the extracted tree is a jump document the library checks
    assert jumpcheck.check(from_tree.tree).cases[0].n_samples == from_tree.frames.size
    from jumpcheck.api import extract

    assert jumpcheck.extract is extract and isinstance(extract, types.FunctionType)


def test_settings_as_a_dict_are_checked(fields):
    with pytest.raises(JumpcheckError, match=r"windw: unknown setting \(did you mean 'window'\?\)"):
        jumpcheck.extract(fields, {"windw": 14})
    with pytest.raises(JumpcheckError, match="frames: expected integers START:STOP"):
        jumpcheck.extract(fields, {"frames": "a:b"})
    with pytest.raises(JumpcheckError, match="window: must be at least degree"):
        jumpcheck.check(fields, extraction={"window": 2})
    report = jumpcheck.check(fields, extraction={"window": 14})
    assert report.cases[0].extraction["settings"]["window"] == 14


def test_load_takes_trees_and_datasets(fields):
    doc = jumpcheck.load(string_tree())
    assert doc.n_samples == 2 and doc.body == "string"
    with pytest.raises(JumpcheckError, match="kind: expected a field document"):
        jumpcheck.extract(string_tree())
    dataset = xr.Dataset(
        {
            "position": (("time", "node", "component"), fields["fields"]["X"]),
            "tension": (("time", "node"), fields["fields"]["sigma"]),
        },
        coords={"time": fields["fields"]["t"], "node": fields["fields"]["s"]},
        attrs={"mu": fields["params"]["mu"]},
    )
    loaded = jumpcheck.load(dataset, mapping={"X": "position", "sigma": "tension"})
    np.testing.assert_array_equal(loaded.fields.X, fields["fields"]["X"])
    np.testing.assert_array_equal(loaded.fields.s, fields["fields"]["s"])
    assert loaded.params.mu.tolist() == [fields["params"]["mu"]]
    with pytest.raises(JumpcheckError, match="not a jumpcheck document"):
        jumpcheck.load(dataset)


def test_a_plain_dict_of_a_simulators_arrays_through_a_mapping(fields):
    f = fields["fields"]
    arrays = {"pos": f["X"], "vel": f["X_t"], "ten": f["sigma"], "s": f["s"], "time": f["t"], "rho": 0.3}
    mapping = {"X": "pos", "X_t": "vel", "sigma": "ten", "t": "time", "mu": "rho"}
    native = {k: v for k, v in fields.items() if k not in ("name", "supplies", "track", "tolerance")}
    native = {**native, "params": {"mu": 0.3}}
    a = jumpcheck.check(arrays, mapping=mapping).to_dict()
    b = jumpcheck.check(native).to_dict()
    assert a == b


def test_an_xarray_dataset_of_the_spec_tree(tmp_path):
    """A Dataset whose variables are the tree's paths (plus/X) and whose attributes are body,
    kind and name checks as the document it holds."""
    from jumpcheck.readers import read_tree

    tree = read_tree(SAMPLES / "string-fold.npz")
    variables, attrs = {}, {}
    for block, value in tree.items():
        if isinstance(value, dict):
            for name, arr in value.items():
                arr = np.asarray(arr)
                variables[f"{block}/{name}"] = (tuple(f"{block}_{name}_{i}" for i in range(arr.ndim)), arr)
        else:
            attrs[block] = value
    dataset = xr.Dataset(variables, attrs=attrs)
    a = jumpcheck.check(dataset).to_dict()
    b = jumpcheck.check(tree).to_dict()
    assert a == b
    assert a["cases"][0]["status"] == "pass"


def test_a_simulators_own_test_suite(fields):
    """What a simulator's tests do with a recorder's document (a field tree held in memory)."""
    from jumpcheck.exact import SAMPLES as BUILT_IN

    recorded = BUILT_IN["fields-string-fold"].build()  # 100 nodes, tolerances of a 1 % extraction
    report = assert_jump_conditions(recorded, expect={"P": 0, "E": 0})
    assert report.cases[0].supplies["P"].n_defined == report.cases[0].n_samples
    cayley = sample(Cayley(), 80, frames=25, sigma_at_links=True)
    with pytest.raises(AssertionError) as failed:
        assert_jump_conditions(cayley, expect={"P": 0, "E": 0}, rtol=0.05, atol=1e-9)
    message = str(failed.value)
    assert message.startswith("Cayley's chain drawn from a heap, n = 80: jump conditions not satisfied:")
    assert "energy [energyjump]: fail" in message
    line = next(x for x in message.splitlines() if x.strip().startswith("E at sample"))
    inferred = float(line.split("inferred ")[1].split(",")[0])
    assert inferred == pytest.approx(0.5 * MU * Cayley().v ** 3, rel=0.02)
    assert "declared 0 (difference" in line


def test_checking_json_imports_no_container_library():
    code = (
        "import sys, jumpcheck; jumpcheck.check('samples/string-cayley.json'); "
        "jumpcheck.check({'jumpcheck': 1, 'kind': 'jump', 'body': 'string', 'params': {'mu': 1.0}, "
        "'jump': {'s0_dot': [0.0]}, 'plus': {'X': [0, 0, 0], 'X_s': [1, 0, 0], 'X_t': [0, 0, 0], "
        "'sigma': 1.0}, 'minus': {'X': [0, 0, 0], 'X_s': [1, 0, 0], 'X_t': [0, 0, 0], 'sigma': 1.0}}); "
        "print(sorted(m for m in ('h5py', 'zarr', 'xarray') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
