"""The pre-commit hook runs `jumpcheck validate` on the staged documents; the README's configurations
(a pinned commit, a local hook) are run by pre-commit itself."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from jumpcheck.cli import main
from tests.helpers import ROOT, SAMPLES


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
    text = (ROOT / "docs" / "how-to" / "ci.md").read_text()
    assert "repos:" in text and "id: jumpcheck" in text and ".pre-commit-hooks.yaml" in text


# ---- the README's configurations, run by pre-commit itself -----------------------------------------
def _documented(kind: str) -> dict:
    """The YAML block of the README that follows the marker ``<!-- pre-commit: KIND ...``."""
    text = (ROOT / "docs" / "how-to" / "ci.md").read_text()
    after = text[text.index(f"<!-- pre-commit: {kind}") :]
    block = after[after.index("```yaml\n") + 8 : after.index("```\n", after.index("```yaml\n") + 8)]
    return yaml.safe_load(block)


def _git(*args, cwd):
    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True)


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """A repository with jump-state documents in results/ (one failing, one inconclusive) and a
    package.json the narrowed pattern leaves alone."""
    root = tmp_path_factory.mktemp("project")
    (root / "results").mkdir()
    for name in ("string-cayley.json", "string-bad-compatibility.json", "fields-string-fold-noisy.npz"):
        shutil.copy(SAMPLES / name, root / "results" / name)
    (root / "package.json").write_text('{"name": "not a jump document"}')
    _git("init", "-q", cwd=root)
    _git("add", ".", cwd=root)
    return root


def _pre_commit(config: dict, project, home, *files, verbose=False):
    path = project / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    env = {
        **os.environ,
        "PRE_COMMIT_HOME": str(home),
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}" + os.environ.get("PATH", ""),
    }
    command = [sys.executable, "-m", "pre_commit", "run", "-c", str(path), *(["--verbose"] * verbose)]
    return subprocess.run(
        [*command, "--files", *files], cwd=project, env=env, capture_output=True, text=True, timeout=600
    )


def test_the_documented_remote_hook_runs_from_a_clone(project, tmp_path):
    """The README's configuration with ``repo`` a clone of this repository and ``rev`` its commit:
    pre-commit installs jumpcheck from it and runs the hook on the staged files."""
    clone = tmp_path / "jumpcheck"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True, capture_output=True)
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=clone, check=True, capture_output=True, text=True
    ).stdout.strip()
    config = _documented("remote")
    assert re.fullmatch(r"[0-9a-f]{40}", config["repos"][0]["rev"])  # the README pins a commit
    config["repos"][0].update(repo=str(clone), rev=head)
    home = tmp_path / "home"
    good = _pre_commit(config, project, home, "results/string-cayley.json", "package.json")
    assert good.returncode == 0, good.stdout + good.stderr
    assert "jumpcheck" in good.stdout and "Passed" in good.stdout
    # inconclusive: --inconclusive warn lets it through, with a warning (shown with --verbose)
    warned = _pre_commit(config, project, home, "results/fields-string-fold-noisy.npz", verbose=True)
    assert warned.returncode == 0 and "inconclusive" in warned.stdout, warned.stdout
    bad = _pre_commit(config, project, home, "results/string-bad-compatibility.json")
    assert bad.returncode == 1 and "Failed" in bad.stdout and "string-bad-compatibility.json" in bad.stdout


def test_the_documented_local_hook(project, tmp_path):
    """The local hook runs the jumpcheck on PATH; exit 3 (inconclusive) refuses the commit there."""
    config = _documented("local")
    home = tmp_path / "home"
    assert _pre_commit(config, project, home, "results/string-cayley.json").returncode == 0
    refused = _pre_commit(config, project, home, "results/fields-string-fold-noisy.npz")
    assert refused.returncode == 1 and "exit code: 3" in refused.stdout, refused.stdout
    bad = _pre_commit(config, project, home, "results/string-bad-compatibility.json")
    assert bad.returncode == 1 and "exit code: 1" in bad.stdout
