"""The JSON Schema in schemas/ is the one the models generate."""

from __future__ import annotations

import json

from click.testing import CliRunner

from jumpcheck.cli import main
from jumpcheck.schema import jump_schema, schema_json
from tests.helpers import ROOT


def test_schemas_folder_is_in_step_with_the_models():
    from jumpcheck.schema import KINDS

    for kind, (name, _) in KINDS.items():
        shipped = (ROOT / "schemas" / name).read_text()
        assert shipped == schema_json(kind), f"regenerate: jumpcheck schema --kind {kind} -o schemas/{name}"
    assert {p.name for p in (ROOT / "schemas").iterdir()} == {name for name, _ in KINDS.values()}


def test_field_schema_describes_the_grid_and_its_bodies():
    from jumpcheck.schema import document_schema

    schema = document_schema("fields")
    text = json.dumps(schema)
    for name in ("s_sigma", "track", "reservoir", "StringFieldsDocument", "ElasticaFieldsDocument"):
        assert name in text
    assert "SheetFieldsDocument" in text  # a sheet line from fields at material nodes
    assert "SheetTrack" in text


def test_schema_command_prints_it():
    result = CliRunner().invoke(main, ["schema"])
    assert result.exit_code == 0
    assert json.loads(result.output) == jump_schema()


def test_schema_describes_the_string_document():
    text = schema_json()
    for name in ("s0_dot", "X_s", "X_t", "sigma", "reservoir", "supplies", "tolerance"):
        assert f'"{name}"' in text


def test_lean_and_pydantic_validators_agree():
    """The run-time validator and the generated pydantic model accept and reject alike."""
    import pytest

    from jumpcheck.documents import parse, parse_with_pydantic
    from jumpcheck.errors import JumpcheckError
    from jumpcheck.exact import SAMPLES
    from tests.helpers import string_tree

    for sample in SAMPLES.values():
        tree = sample.build()
        lean, model = parse(tree), parse_with_pydantic(tree)
        assert lean.n_samples == model.n_samples
    trees = [
        string_tree(**{"plus.X": [[0, 0, 0], [0, float("nan"), 0]]}),
        string_tree(**{"params.mu": -1.0}),
        string_tree(plus={"reservoir": True}, minus={"reservoir": True}),
        string_tree(**{"plus.X_sss": [0, 0, 0]}),
        string_tree(plus={"void": True}, minus={"void": True}),
        string_tree(**{"plus.void": True}),
        string_tree(jumpcheck=2),
        string_tree(**{"jump.s0_dot": [1.0, 2.0, 3.0]}),
    ]
    for tree in trees:
        with pytest.raises(JumpcheckError) as lean:
            parse(tree, "f.json")
        with pytest.raises(JumpcheckError) as model:
            parse_with_pydantic(tree, "f.json")
        assert lean.value.location == model.value.location
