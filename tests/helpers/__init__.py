"""Helpers shared by the tests: the repository's paths and small documents to edit."""

from __future__ import annotations

import copy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"


def string_tree(**overrides):
    """A minimal valid string document (a lariat kink), as a plain tree."""
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "name": "minimal",
        "params": {"mu": 1.0},
        "jump": {"s0_dot": [-2.0, -2.0]},
        "plus": {"X": [0, 0, 0], "X_s": [[1, 0, 0], [0, 1, 0]], "X_t": [[2, 0, 0], [0, 2, 0]], "sigma": 4.0},
        "minus": {"X": [0, 0, 0], "X_s": [0, 0, 1], "X_t": [0, 0, 2], "sigma": 4.0},
    }
    return edited(tree, **overrides)


#: an override value that removes the key
DELETE = object()


def edited(tree, **overrides):
    """A deep copy of ``tree`` with ``{"plus.X_s": value}`` overrides (DELETE removes a key)."""
    tree = copy.deepcopy(tree)
    for path, value in overrides.items():
        node = tree
        *parents, leaf = path.split(".")
        for p in parents:
            node = node[p]
        if value is DELETE:
            del node[leaf]
        else:
            node[leaf] = value
    return tree


def leaves(tree, prefix=""):
    """Every value of a nested tree of dicts (arrays, lists and scalars), with its path."""
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield from leaves(value, f"{prefix}/{key}")
    else:
        yield prefix, tree


def assert_same_tree(left, right):
    """Two trees hold the same paths and, at each, the same values bit for bit (NaN equal to
    NaN): what a speed change must leave of an extraction."""
    import numpy as np

    a, b = dict(leaves(left)), dict(leaves(right))
    assert a.keys() == b.keys(), sorted(set(a) ^ set(b))
    for path, value in a.items():
        np.testing.assert_array_equal(value, b[path], err_msg=path)


__all__ = ["DELETE", "ROOT", "SAMPLES", "assert_same_tree", "edited", "leaves", "string_tree"]
