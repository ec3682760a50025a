"""Random corruptions of valid documents never crash: a report, or one JumpcheckError."""

from __future__ import annotations

import copy

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jumpcheck
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import SAMPLES

# small documents of every body and kind (field samples are large: use two small ones)
NAMES = [*sorted(n for n in SAMPLES if not n.startswith("fields-")), "fields-string-fold", "fields-elastica-peel"]
TREES = {name: SAMPLES[name].build() for name in NAMES}

JUNK = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 3), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5), st.just([]), st.just({}), st.just([[1.0, 2.0], [3.0]]),
    st.just([1.0, 2.0, 3.0, 4.0]), st.just([[[[1.0]]]]), st.just({"reservoir": True}),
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
    else:
        assert report.exit_code in (0, 1, 3)
