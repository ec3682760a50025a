"""The pre-commit hook runs `jumpcheck validate` on the staged .json and .npz files."""

from __future__ import annotations

import re
import shlex
import tomllib

import yaml
from click.testing import CliRunner

from jumpcheck.cli import main

from .conftest import ROOT, SAMPLES


def _hook():
    (hook,) = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
    return hook


def test_hook_definition():
    hook = _hook()
    assert hook["id"] == "jumpcheck" and hook["language"] == "python"
    assert hook["entry"] == "jumpcheck validate"
    assert hook["files"] == r"\.(h5|hdf5|json|nc|npz)$" and hook["types"] == ["file"]
    assert hook["pass_filenames"] is True
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert hook["entry"].split()[0] in scripts


def test_files_pattern_selects_documents():
    pattern = re.compile(_hook()["files"])
    assert pattern.search("out/run.npz") and pattern.search("samples/string-cayley.json")
    assert not pattern.search("notes.txt") and not pattern.search("run.json.bak")


def test_the_hook_as_pre_commit_runs_it():
    """pre-commit appends the staged file names to entry and args."""
    hook = _hook()
    command = shlex.split(hook["entry"])[1:] + hook["args"]
    staged = [str(SAMPLES / "string-cayley.json"), str(SAMPLES / "string-bad-compatibility.json")]
    result = CliRunner().invoke(main, command + staged)
    assert result.exit_code == 1  # the commit is refused
    assert "string-bad-compatibility.json" in result.stdout and "string-cayley.json" not in result.stdout
    assert CliRunner().invoke(main, command + staged[:1]).exit_code == 0


def test_readme_documents_the_hook():
    text = (ROOT / "README.md").read_text()
    assert "repos:" in text and "id: jumpcheck" in text and ".pre-commit-hooks.yaml" in text
