"""Field documents and the uncertainty blocks of jump documents: validation and messages."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from jumpcheck.bodies import get
from jumpcheck.containers.json import dumps as tree_to_json
from jumpcheck.containers.json import loads as parse_json
from jumpcheck.documents import parse, parse_with_pydantic
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.fields import Cayley, Fold, sample
from jumpcheck.formats.fields import is_fields
from jumpcheck.uncertainty import uncertain


@pytest.fixture(scope="module")
def fold_tree():
    return sample(Fold(), 20, frames=5, sigma_at_links=True)


def _error(tree) -> JumpcheckError:
    """The error of the run-time validator, which the pydantic model must share."""
    with pytest.raises(JumpcheckError) as info:
        parse(tree, "f.json")
    with pytest.raises(JumpcheckError) as model:
        parse_with_pydantic(tree, "f.json")
    assert model.value.location == info.value.location
    return info.value


@pytest.mark.parametrize("validate", [parse, parse_with_pydantic])
def test_parse_dispatches_on_kind_fields(fold_tree, validate):
    doc = validate(fold_tree)
    assert is_fields(doc)
    assert doc.n_samples == 5
    assert doc.fields.s.shape == (20,)
    assert doc.fields.X.shape == (5, 20, 3)
    assert doc.fields.sigma.shape == (5, 19)
    assert float(doc.params.mu[0]) == pytest.approx(0.08)


def test_json_round_trip_keeps_every_array(fold_tree):
    doc = parse(parse_json(tree_to_json(fold_tree), "f.json"), "f.json")
    np.testing.assert_array_equal(doc.fields.X, fold_tree["fields"]["X"])
    np.testing.assert_array_equal(doc.track.s0, fold_tree["track"]["s0"])


def test_planar_fields_are_promoted(fold_tree):
    tree = copy.deepcopy(fold_tree)
    tree["fields"]["X"] = tree["fields"]["X"][..., :2]
    tree["fields"]["X_t"] = tree["fields"]["X_t"][..., :2]
    doc = parse(tree)
    assert doc.fields.X.shape == (5, 20, 3)
    assert not doc.fields.X[..., 2].any()


@pytest.mark.parametrize(
    ("edit", "field", "words"),
    [
        (lambda t: t["fields"].update(s=t["fields"]["s"][::-1]), "fields.s[1]", "strictly increasing"),
        (lambda t: t["fields"]["X"].__setitem__((2, 3, 1), np.nan), "fields.X[2][3][1]", "not a finite"),
        (lambda t: t["fields"].update(X=t["fields"]["X"][:, :-1]), "fields.X", "fields.s has 20"),
        (lambda t: t["fields"].update(X=t["fields"]["X"][:-1]), "fields.X", "fields.t has 5"),
        (lambda t: t["fields"].update(X_t=t["fields"]["X_t"][:, :-2]), "fields.X_t", "fields.s has 20"),
        (lambda t: t["fields"].update(sigma=t["fields"]["sigma"][:, :-1]), "fields.sigma", "s_sigma has 19"),
        (lambda t: t["fields"].pop("sigma"), "fields.s_sigma", "without fields.sigma"),
        (lambda t: [t["fields"].pop(k) for k in ("sigma", "s_sigma")], "fields.sigma", "tension"),
        (lambda t: t["fields"].update(s_sigma=t["fields"]["s_sigma"][:-1]), "fields.sigma", "has 18"),
        (lambda t: t["track"].update(s0=t["track"]["s0"][:3]), "track.s0", "fields.t has 5"),
        (lambda t: t["fields"].update(X=np.zeros((5, 20, 4))), "fields.X", "2 or 3 components"),
        (lambda t: t["fields"].update(X=np.zeros((5, 20))), "fields.X", "with 3 axes, got shape 5×20"),
        (lambda t: t.update(body="rod"), "body", "unknown body 'rod'"),
        (lambda t: t["params"].pop("mu"), "params.mu", "required in a field document"),
        (lambda t: t["params"].update(mu=-1.0), "params.mu", "must be > 0"),
        (lambda t: t["fields"].update(extra=1), "fields.extra", "unknown field"),
    ],
)
def test_bad_field_documents_name_the_field(fold_tree, edit, field, words):
    tree = copy.deepcopy(fold_tree)
    edit(tree)
    err = _error(tree)
    assert err.location == field
    assert words in err.message
    assert err.source == "f.json"


def test_non_numbers_are_located(fold_tree):
    tree = copy.deepcopy(fold_tree)
    s = tree["fields"]["s"].tolist()
    s[4] = "x"
    tree["fields"]["s"] = s
    err = _error(tree)
    assert (err.location, err.message) == ("fields.s[4]", "expected a number, got 'x'")


def test_a_reservoir_needs_a_track():
    tree = sample(Cayley(), 20, frames=5)
    del tree["track"]
    err = _error(tree)
    assert err.location == "track.s0"
    assert "reservoir" in err.message


def _jump_tree():
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": 1.0},
        "jump": {"s0_dot": [-1.0, -2.0], "uncertainty": {"s0_dot": [0.1, 0.2]}},
        "plus": {
            "X": [0, 0, 0],
            "X_s": [[1, 0, 0], [1, 0, 0]],
            "X_t": [[-1, 0, 0], [-2, 0, 0]],
            "sigma": [1.0, 4.0],
            "uncertainty": {"X_s": [0.01, 0.02], "sigma": 0.5},
        },
        "minus": {"X": [0, 0], "X_s": [0, 1], "X_t": [0, -1], "sigma": 1.0},
    }


def test_a_planar_correlation_leaves_z_uncorrelated():
    tree = _jump_tree()
    tree["plus"]["uncertainty"]["correlation"] = {"X_s": [[1.0, -0.5], [-0.5, 1.0]]}
    for validate in (parse, parse_with_pydantic):
        R = validate(tree).plus.uncertainty.correlation.X_s
        np.testing.assert_array_equal(R, [[[1.0, -0.5, 0.0], [-0.5, 1.0, 0.0], [0.0, 0.0, 1.0]]])


def test_uncertainty_blocks_are_coerced_like_their_fields():
    doc = parse(_jump_tree())
    delta = doc.plus.uncertainty
    np.testing.assert_array_equal(delta.X_s, [[0.01, 0.02, 0.0]])
    np.testing.assert_array_equal(delta.sigma, [0.5])
    assert delta.X is None
    np.testing.assert_array_equal(doc.jump.uncertainty.s0_dot, [0.1, 0.2])
    body = get("string")
    assert uncertain(body, doc)
    plain = _jump_tree()
    for block in ("jump", "plus"):
        del plain[block]["uncertainty"]
    assert not uncertain(body, parse(plain))


@pytest.mark.parametrize(
    ("block", "value", "field", "words"),
    [
        ("plus", {"X_sss": [1.0, 0, 0]}, "plus.uncertainty.X_sss", "unknown field"),
        ("plus", {"X_s": [-0.1, 0, 0]}, "plus.uncertainty.X_s[0]", ">= 0"),
        ("plus", {"sigma": [0.1, 0.1, 0.1]}, "plus.uncertainty.sigma", "3 samples"),
        ("plus", {"X_s": [[0, 0, 0], [0, np.inf, 0]]}, "plus.uncertainty.X_s[1][1]", "not a finite"),
        ("plus", {"mu": 0.1}, "plus.uncertainty.mu", "not given"),
        ("jump", {"s0_dot": [[0.1, 0.2]]}, "jump.uncertainty.s0_dot", "does not fit"),
        ("minus", 3, "minus.uncertainty", "expected an object"),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"X_t": np.eye(3).tolist()}},
            "plus.uncertainty.correlation.X_t",
            "whose uncertainty is not given",
        ),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"sigma": [[1.0]]}},
            "plus.uncertainty.correlation.sigma",
            "unknown field",
        ),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"X_s": [[1, 0.5], [0.4, 1]]}},
            "plus.uncertainty.correlation.X_s",
            "not a correlation matrix: not symmetric",
        ),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"X_s": [[1, 0.5, 0], [0.5, 0.9, 0], [0, 0, 1]]}},
            "plus.uncertainty.correlation.X_s",
            "the diagonal must be 1",
        ),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"X_s": [[[1, 2], [2, 1]], np.eye(2).tolist()]}},
            "plus.uncertainty.correlation.X_s[0]",
            "an entry beyond [-1, 1]",
        ),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"X_s": [[1, 0.9, 0.9], [0.9, 1, -0.9], [0.9, -0.9, 1]]}},
            "plus.uncertainty.correlation.X_s",
            "not positive semidefinite",
        ),
        (
            "plus",
            {"X_s": [0.1, 0, 0], "correlation": {"X_s": [[1, 0, 0], [0, 1, 0]]}},
            "plus.uncertainty.correlation.X_s",
            "a correlation matrix is square",
        ),
    ],
)
def test_bad_uncertainty_blocks_name_the_field(block, value, field, words):
    tree = _jump_tree()
    tree[block]["uncertainty"] = value
    err = _error(tree)
    assert err.location == field
    assert words in err.message
