"""Random corruptions of valid documents never crash: a report, or one JumpcheckError."""

from __future__ import annotations

import collections
import copy
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jumpcheck
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import SAMPLES
from tests.helpers import fuzzing, fuzzing_containers

fuzzing_trees = fuzzing.trees()

# small documents of every body and kind (field samples are large: use two small ones)
NAMES = [
    *sorted(n for n in SAMPLES if not n.startswith("fields-")),
    "fields-string-fold",
    "fields-elastica-peel",
]
TREES = {name: SAMPLES[name].build() for name in NAMES}

JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.just([]),
    st.just({}),
    st.just([[1.0, 2.0], [3.0]]),
    st.just([1.0, 2.0, 3.0, 4.0]),
    st.just([[[[1.0]]]]),
    st.just({"reservoir": True}),
)


def _paths(tree, prefix=()):
    for key, value in tree.items():
        yield (*prefix, key)
        if isinstance(value, dict):
            yield from _paths(value, (*prefix, key))


def _mutate(tree, data):
    tree = copy.deepcopy(tree)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = list(_paths(tree))
        if not paths:
            break
        path = data.draw(st.sampled_from(paths))
        node = tree
        for key in path[:-1]:
            node = node[key]
        action = data.draw(st.sampled_from(["replace", "delete", "rename", "truncate", "scale"]))
        leaf = path[-1]
        if action == "replace":
            node[leaf] = copy.deepcopy(data.draw(JUNK))  # st.just values are shared objects
        elif action == "delete":
            del node[leaf]
        elif action == "rename":
            node[leaf + "_x"] = node.pop(leaf)
        elif isinstance(node[leaf], np.ndarray) and node[leaf].ndim:
            arr = node[leaf]
            factor = data.draw(st.sampled_from([0.0, -1.0, np.nan, 1e300]))
            with np.errstate(over="ignore", invalid="ignore"):  # the corruption may overflow to inf
                node[leaf] = arr[: max(0, arr.shape[0] - 1)] if action == "truncate" else arr * factor
    return tree


@settings(max_examples=300, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(NAMES), data=st.data())
def test_corrupted_documents_never_crash(name, data):
    tree = _mutate(TREES[name], data)
    try:
        report = jumpcheck.check(tree)
    except JumpcheckError as err:
        message = str(err)
        assert message and "\n" not in message
        assert not NUMPY_REPR.search(message), message
    else:
        assert report.exit_code in (0, 1, 3)


#: numpy's reprs in a message (``np.float64(0.018)``, ``array([...])``): numbers must be formatted
NUMPY_REPR = re.compile(r"\bnp\.\w+\(|\barray\(|dtype=")


# --- the seeded campaign over every kind of input (tests/helpers/fuzzing.py) ---------------------------
CAMPAIGN = {"tree": 500, "json": 400, "npz-members": 300, "zip": 300}


@pytest.mark.slow
@pytest.mark.parametrize("generator", list(CAMPAIGN))
def test_hostile_inputs_give_a_report_or_one_line(generator, tmp_path):
    """No internal error and no crash: a report, or a one-line input error that never advises
    unpickling."""
    mutate, suffix = fuzzing.GENERATORS[generator]
    rng = np.random.default_rng(2026)
    seen = collections.Counter()
    for _ in range(CAMPAIGN[generator]):
        tree = fuzzing_trees[fuzzing.NAMES[int(rng.integers(len(fuzzing.NAMES)))]]
        kind, message = fuzzing.outcome(mutate(tree, rng), suffix or "", tmp_path)
        seen[kind] += 1
        assert kind not in ("internal", "crash"), message
        assert "\n" not in message and "allow_pickle" not in message
        assert not NUMPY_REPR.search(message), message  # numbers are formatted, not repr'd
    assert seen["input"] > 0 and seen["input"] < sum(seen.values())  # the corpus exercises both outcomes


def test_a_corrupted_archive_that_reads_reads_the_original_arrays(tmp_path):
    """Byte corruption of an NPZ is either refused or harmless (a field nobody reads): never
    a different document that could pass."""
    from jumpcheck.readers import read_tree

    rng = np.random.default_rng(7)
    readable = 0
    for _ in range(150):
        name = fuzzing.NAMES[int(rng.integers(len(fuzzing.NAMES)))]
        (tmp_path / "c.npz").write_bytes(fuzzing.mutate_zip(fuzzing_trees[name], rng))
        try:
            got = read_tree(tmp_path / "c.npz")
        except JumpcheckError:
            continue
        readable += 1
        want, have = dict(fuzzing._flatten(fuzzing_trees[name])), dict(fuzzing._flatten(got))
        assert want.keys() == have.keys()
        for key, value in want.items():
            np.testing.assert_array_equal(np.asarray(have[key]), np.asarray(value), err_msg=key)
    assert readable > 10


def test_the_two_validators_agree_on_the_corpus():
    """The lean run-time validator and the generated pydantic models accept and reject the same
    corrupted trees, at the same field."""
    from jumpcheck.documents import parse, parse_with_pydantic

    rng = np.random.default_rng(11)
    for _ in range(400):
        tree = fuzzing.mutate_tree(fuzzing_trees[fuzzing.NAMES[int(rng.integers(len(fuzzing.NAMES)))]], rng)
        results = []
        for validate in (parse, parse_with_pydantic):
            try:
                validate(tree, "f.json")
                results.append("ok")
            except JumpcheckError as err:
                results.append(err.location)
        assert results[0] == results[1], results


# --- HDF5, Zarr and netCDF (tests/helpers/fuzzing_containers.py) -------------------------------------------
CONTAINER_CAMPAIGN = {name: 60 if name.startswith("hdf5") else 30 for name in fuzzing_containers.GENERATORS}


@pytest.mark.slow
@pytest.mark.parametrize("generator", list(CONTAINER_CAMPAIGN))
def test_hostile_containers_give_a_report_or_one_line_and_read_nothing_outside(generator, tmp_path):
    """Byte-level and structural attacks on every hierarchical container: no internal error, no
    crash, one line, and not one open or read of the files the attacks point at (inotify)."""
    mutate, suffix = fuzzing_containers.GENERATORS[generator]
    rng = np.random.default_rng(2024)
    names = [n for n in fuzzing.NAMES if not n.startswith("fields-")]
    seen = collections.Counter()
    watch = fuzzing_containers.Watch()
    try:
        for _ in range(CONTAINER_CAMPAIGN[generator]):
            data = mutate(fuzzing_trees[names[int(rng.integers(len(names)))]], rng)
            watch.events()
            kind, message = fuzzing_containers.outcome(data, suffix, tmp_path)
            seen[kind] += 1
            assert kind not in ("internal", "crash"), message
            assert "\n" not in message
            assert watch.events() == 0, f"read outside the input: {kind}: {message}"
    finally:
        watch.close()
    assert seen["input"] > 0  # the attacks are refused
