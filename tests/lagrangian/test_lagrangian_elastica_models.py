"""The elastica document: what it accepts and how bad input is reported."""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.documents import parse
from jumpcheck.errors import JumpcheckError
from tests.helpers import DELETE
from tests.helpers.elastica_states import rolling_tree


def _error(tree) -> JumpcheckError:
    with pytest.raises(JumpcheckError) as info:
        parse(tree, "case.json")
    return info.value


@pytest.mark.parametrize(
    ("overrides", "field", "message"),
    [
        ({"params.B": -1.0}, "params.B", "must be >= 0"),
        ({"params.M": [0.1, -0.2]}, "params.M[1]", "must be >= 0"),
        ({"params.mu": 0.0}, "params.mu", "must be > 0"),
        ({"plus.X_sss": DELETE}, "plus.X_sss", "required field is missing"),
        ({"minus.X_ts": [0, 0, 0, 1]}, "minus.X_ts", "a vector needs 2 or 3 components"),
        ({"plus.X_tts": [[0, 0], [0, 0], [0, 0]]}, "plus.X_tts", "has 3 samples"),
        ({"minus.reservoir": True}, "minus.reservoir", "unknown field"),
        ({"params.mu": DELETE}, "params.mu", "required unless both sides give mu"),
    ],
)
def test_bad_input_names_the_field(overrides, field, message):
    err = _error(rolling_tree(**overrides))
    assert err.location == field
    assert message in err.message
    assert str(err).startswith(f"case.json: {field}: ")


def test_zero_bending_and_inertia_are_allowed():
    doc = parse(rolling_tree(**{"params.M": 0.0, "params.B": 0.0}))
    assert doc.params.B.tolist() == [0.0] and doc.params.M.tolist() == [0.0]


def test_per_side_mu_replaces_params_mu():
    doc = parse(rolling_tree(**{"params.mu": DELETE, "plus.mu": 0.1, "minus.mu": 0.1}))
    assert doc.plus.mu.tolist() == [0.1]


def test_planar_vectors_are_promoted():
    doc = parse(rolling_tree())
    np.testing.assert_array_equal(doc.plus.X_ss, [[0.0, 0.5, 0.0]])
    np.testing.assert_array_equal(doc.supplies.R, [[0.0, 0.99955, 0.0]])
    assert doc.n_samples == 2


def test_torque_supply_is_an_elastica_supply():
    assert parse(rolling_tree()).supplies.R is not None
    string = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": 1.0},
        "jump": {"s0_dot": 1.0},
        "plus": {"X": [0, 0], "X_s": [1, 0], "X_t": [0, 0], "sigma": 1.0},
        "minus": {"X": [0, 0], "X_s": [1, 0], "X_t": [0, 0], "sigma": 1.0},
        "supplies": {"R": [0, 0]},
    }
    err = _error(string)
    assert (err.location, err.message) == ("supplies.R", "unknown field (a string declares P, E or W)")


def test_check_raises_for_bad_input():
    with pytest.raises(JumpcheckError, match=r"plus\.X_sss"):
        jumpcheck.check(rolling_tree(**{"plus.X_sss": DELETE}))
