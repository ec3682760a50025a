"""The JSON Schema in schemas/ is the one the models generate."""

from __future__ import annotations

import json

from click.testing import CliRunner

from jumpcheck.cli import main
from jumpcheck.schema import jump_schema, schema_json

from .conftest import ROOT


def test_schemas_folder_is_in_step_with_the_models():
    shipped = (ROOT / "schemas" / "jump.schema.json").read_text()
    assert shipped == schema_json(), "regenerate: jumpcheck schema -o schemas/jump.schema.json"


def test_schema_command_prints_it():
    result = CliRunner().invoke(main, ["schema"])
    assert result.exit_code == 0
    assert json.loads(result.output) == jump_schema()


def test_schema_describes_the_string_document():
    text = schema_json()
    for name in ("s0_dot", "X_s", "X_t", "sigma", "reservoir", "supplies", "tolerance"):
        assert f'"{name}"' in text
