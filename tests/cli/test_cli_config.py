"""[tool.jumpcheck] / jumpcheck.toml: discovery, precedence and one-line errors."""

from __future__ import annotations

import json
import shutil

import pytest
from click.testing import CliRunner

from jumpcheck import commands, config
from jumpcheck.cli import main
from tests.helpers import SAMPLES as SAMPLE_DIR

BAD = "string-bad-compatibility.json"  # velocity_compatibility and momentum fail, scaled 0.045


def invoke(*args, **kw):
    return CliRunner().invoke(main, [str(a) for a in args], **kw)


@pytest.fixture
def project(tmp_path, monkeypatch):
    """A repository (it has .git) with the samples in data/; the current directory is its root."""
    (tmp_path / ".git").mkdir()
    shutil.copytree(SAMPLE_DIR, tmp_path / "data")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _checks(*args):
    result = invoke("validate", *args, "--format", "json")
    return {c["id"]: c for c in json.loads(result.stdout)["cases"][0]["checks"]}, result


def test_pyproject_table_found_walking_up_to_the_project_root(project, monkeypatch):
    (project / "pyproject.toml").write_text("[project]\nname = 'x'\n[tool.jumpcheck]\nrtol = 0.1\n")
    deep = project / "sub" / "deeper"
    deep.mkdir(parents=True)
    monkeypatch.chdir(deep)
    path = project / "data" / BAD
    assert config.find() == project / "pyproject.toml"
    assert invoke("validate", path).exit_code == 0
    assert invoke("validate", path, "--no-config").exit_code == 1
    # a pyproject.toml marks a project root: one without a table there ends the search
    (project / "sub" / "pyproject.toml").write_text("[project]\nname = 'inner'\n")
    assert config.find() is None
    assert invoke("validate", path).exit_code == 1


def test_the_search_never_reads_a_world_writable_folder_or_above_home(tmp_path, monkeypatch):
    """A jumpcheck.toml dropped in a shared folder (like /tmp) changes nothing."""
    shared = tmp_path / "shared"
    (shared / "work").mkdir(parents=True)
    (shared / "jumpcheck.toml").write_text("rtol = 0.1\n")
    shared.chmod(0o777)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    (tmp_path / "home").mkdir()
    monkeypatch.chdir(shared / "work")
    assert config.find() is None
    shared.chmod(0o755)
    assert config.find() == shared / "jumpcheck.toml"
    # above the home folder nothing is read either
    home = tmp_path / "home"
    (home / "project").mkdir()
    monkeypatch.setenv("HOME", str(home / "project"))
    (home / "jumpcheck.toml").write_text("rtol = 0.1\n")
    monkeypatch.chdir(home / "project")
    assert config.find() is None


def test_jumpcheck_toml_wins_in_the_same_folder(project):
    (project / "pyproject.toml").write_text("[tool.jumpcheck]\nrtol = 0.1\n")
    (project / "jumpcheck.toml").write_text("rtol = 1e-3\n")
    checks, result = _checks(f"data/{BAD}")
    assert result.exit_code == 1 and checks["momentum"]["rtol"] == 1e-3
    assert config.find() == project / "jumpcheck.toml"


def test_the_walk_stops_at_the_repository_root(project, monkeypatch):
    (project / "jumpcheck.toml").write_text("rtol = 0.1\n")
    inner = project / "vendored"
    (inner / ".git").mkdir(parents=True)
    monkeypatch.chdir(inner)
    assert config.find() is None
    assert invoke("validate", project / "data" / BAD).exit_code == 1


def test_explicit_config_file(project, tmp_path_factory):
    other = tmp_path_factory.mktemp("elsewhere") / "settings.toml"
    other.write_text("rtol = 0.1\nskip = ['mass']\n")
    checks, result = _checks(f"data/{BAD}", "--config", other)
    assert result.exit_code == 0 and "mass" not in checks and checks["momentum"]["rtol"] == 0.1
    pyproject = other.with_name("pyproject.toml")
    pyproject.write_text("[tool.jumpcheck]\natol = 0.5\n")
    checks, _ = _checks(f"data/{BAD}", "--config", pyproject)
    assert checks["position"]["atol"] == 0.5
    assert invoke("validate", f"data/{BAD}", "--config", other, "--no-config").exit_code == 2


def test_tolerance_precedence(project):
    """command line > the file's tolerance block > configuration > defaults;
    a per-check value beats a global one from any layer."""
    doc = json.loads((project / "data" / BAD).read_text())
    doc["tolerance"] = {"rtol": 1e-3, "checks": {"energy": {"atol": 1e-6}}}
    (project / "with-block.json").write_text(json.dumps(doc))
    (project / "jumpcheck.toml").write_text(
        "rtol = 0.1\natol = 1e-8\n[checks.momentum]\nrtol = 0.5\n[checks.energy]\natol = 1e-7\n"
    )
    checks, result = _checks(f"data/{BAD}")
    assert (checks["position"]["rtol"], checks["position"]["atol"]) == (0.1, 1e-8)  # configuration
    assert checks["momentum"]["rtol"] == 0.5 and result.exit_code == 0
    checks, result = _checks(f"data/{BAD}", "--no-config")
    assert (checks["position"]["rtol"], checks["position"]["atol"]) == (1e-9, 1e-12)  # defaults
    checks, result = _checks("with-block.json")
    assert checks["position"]["rtol"] == 1e-3 and result.exit_code == 1  # the file beats configuration
    assert checks["position"]["atol"] == 1e-8  # ... but only for what it sets
    assert checks["energy"]["atol"] == 1e-6  # the file's per-check value beats the configuration's
    assert checks["momentum"]["rtol"] == 0.5  # the configuration's per-check beats the file's global
    checks, result = _checks("with-block.json", "--rtol", "0.2")
    assert checks["position"]["rtol"] == 0.2 and result.exit_code == 0  # the command line beats both
    assert checks["momentum"]["rtol"] == 0.5


def test_skip_only_format_boosts_from_configuration_and_the_command_line_overrides(project):
    (project / "jumpcheck.toml").write_text(
        "skip = ['mass']\nformat = 'json'\nboosts = [[10, 0, 0], [0, -5]]\n"
    )
    result = invoke("validate", f"data/{BAD}")
    case = json.loads(result.stdout)["cases"][0]  # the configured format
    assert [c["id"] for c in case["checks"]] == [
        "position",
        "velocity_compatibility",
        "acceleration_compatibility",
        "inextensibility",
        "momentum",
        "energy",
        "bulk_momentum",
        "dissipation",
    ]
    assert case["invariance"]["galilean"]["boosts"][-2:] == [[10.0, 0.0, 0.0], [0.0, -5.0, 0.0]]
    result = invoke("validate", f"data/{BAD}", "--skip", "position", "--boost", "1,2,3")
    case = json.loads(result.stdout)["cases"][0]
    assert "mass" in [c["id"] for c in case["checks"]] and "position" not in [c["id"] for c in case["checks"]]
    assert case["invariance"]["galilean"]["boosts"][-1] == [1.0, 2.0, 3.0]
    assert len(case["invariance"]["galilean"]["boosts"]) == 4
    assert "FAIL" in invoke("validate", f"data/{BAD}", "--format", "text").stdout
    (project / "jumpcheck.toml").write_text("only = ['position', 'momentum']\n")
    checks, _ = _checks(f"data/{BAD}")
    assert list(checks) == ["position", "momentum"]
    checks, _ = _checks(f"data/{BAD}", "--only", "energy")
    assert list(checks) == ["energy"]


def test_expect_from_configuration_is_below_the_files_supplies(project):
    doc = json.loads((project / "data" / "string-lariat.json").read_text())
    del doc["supplies"]
    (project / "free.json").write_text(json.dumps(doc))
    (project / "jumpcheck.toml").write_text("[expect]\nP = 0\nE = 0\n")
    checks, result = _checks("free.json")  # a free kink: P = 0, E = 0 hold
    assert checks["momentum"]["status"] == "pass" and checks["energy"]["status"] == "pass"
    checks, result = _checks("data/string-lariat-tension.npz")  # declares its own non-zero P, E
    assert result.exit_code == 0 and checks["momentum"]["status"] == "pass"
    checks, result = _checks("data/string-lariat-tension.npz", "--expect", "P=0")  # the command line wins
    assert result.exit_code == 1 and checks["momentum"]["status"] == "fail"
    checks, result = _checks("free.json", "--no-config")
    assert checks["momentum"]["status"] == "n/a"
    (project / "jumpcheck.toml").write_text("[expect]\nP = [0, 0, 1]\n")
    checks, result = _checks("free.json")
    assert result.exit_code == 1 and checks["momentum"]["status"] == "fail"


@pytest.mark.parametrize(
    ("text", "line"),
    [
        (
            "[tool.jumpcheck]\nrtoll = 1e-6\n",
            "pyproject.toml: tool.jumpcheck.rtoll: unknown key (did you mean 'rtol'?)",
        ),
        (
            "[tool.jumpcheck]\nrtol = 'tight'\n",
            "pyproject.toml: tool.jumpcheck.rtol: expected a number, got a string",
        ),
        ("[tool.jumpcheck]\nrtol = -1\n", "pyproject.toml: tool.jumpcheck.rtol: must be >= 0, got -1"),
        (
            "[tool.jumpcheck]\natol = true\n",
            "pyproject.toml: tool.jumpcheck.atol: expected a number, got a boolean",
        ),
        (
            "[tool.jumpcheck.checks.momentm]\nrtol = 1\n",
            "pyproject.toml: tool.jumpcheck.checks.momentm: unknown check id (did you mean 'momentum'?)",
        ),
        (
            "[tool.jumpcheck.checks.momentum]\nrtl = 1\n",
            "pyproject.toml: tool.jumpcheck.checks.momentum.rtl: unknown key (did you mean 'rtol'?)",
        ),
        (
            "[tool.jumpcheck.checks]\nmomentum = 1e-6\n",
            "pyproject.toml: tool.jumpcheck.checks.momentum: expected a table, got float",
        ),
        (
            "[tool.jumpcheck]\nskip = 'mass'\n",
            "pyproject.toml: tool.jumpcheck.skip: expected an array of check ids, got a string",
        ),
        (
            "[tool.jumpcheck]\nonly = ['mass', 'mas']\n",
            "pyproject.toml: tool.jumpcheck.only[1]: unknown check id 'mas' (did you mean 'mass'?)",
        ),
        (
            "[tool.jumpcheck]\nformat = 'xml'\n",
            "pyproject.toml: tool.jumpcheck.format: unknown format 'xml' (one of text, json, jsonl, csv, junit, github, html)",
        ),
        (
            "[tool.jumpcheck]\nboosts = [1, 2, 3]\n",
            "pyproject.toml: tool.jumpcheck.boosts[0]: expected [cx, cy, cz] (2 or 3 numbers)",
        ),
        (
            "[tool.jumpcheck]\nboosts = [[1, 'x', 3]]\n",
            "pyproject.toml: tool.jumpcheck.boosts[0][1]: expected a number, got a string",
        ),
        (
            "[tool.jumpcheck.expect]\nQ = 0\n",
            "pyproject.toml: tool.jumpcheck.expect.Q: unknown supply (expected P, E, W or R)",
        ),
        (
            "[tool.jumpcheck.expect]\nE = [0, 1]\n",
            "pyproject.toml: tool.jumpcheck.expect.E: E takes one number",
        ),
        ("[tool]\njumpcheck = 3\n", "pyproject.toml: tool.jumpcheck: expected a table, got int"),
        ("[tool.jumpcheck\n", "pyproject.toml: not valid TOML: "),
    ],
)
def test_bad_configuration_is_one_line_and_exit_2(project, text, line):
    (project / "pyproject.toml").write_text(text)
    result = invoke("validate", f"data/{BAD}")
    assert result.exit_code == 2
    assert result.stdout == ""
    (got,) = result.stderr.splitlines()
    assert got.startswith(line) if line.endswith(": ") else got == line
    assert "Traceback" not in result.output


def test_bad_jumpcheck_toml_names_the_top_level_key(project):
    (project / "jumpcheck.toml").write_text("[checks.energy]\natol = 'x'\n")
    result = invoke("validate", f"data/{BAD}")
    assert result.exit_code == 2
    assert result.stderr == "jumpcheck.toml: checks.energy.atol: expected a number, got a string\n"
    result = invoke("validate", f"data/{BAD}", "--config", "missing.toml")
    assert (result.exit_code, result.stderr) == (2, "missing.toml: no such file\n")
    assert invoke("validate", f"data/{BAD}", "--no-config").exit_code == 1


def test_the_repositorys_own_pyproject_has_no_table():
    """The other tests run here: no configuration may apply to them."""
    from tests.helpers import ROOT

    own = config.load(ROOT / "pyproject.toml", commands.names())
    assert (own.tolerance, own.skip, own.format, own.expect) == (config.ToleranceLayer(), None, None, {})
    assert config.find(ROOT) is None


def test_the_readmes_example_is_a_valid_configuration(project):
    """The [tool.jumpcheck] block in the README loads, and means what it says."""
    import re

    from tests.helpers import ROOT

    block = re.search(
        r"```toml\n(\[tool\.jumpcheck\].*?)```",
        (ROOT / "docs" / "reference" / "configuration.md").read_text(),
        re.S,
    )
    (project / "pyproject.toml").write_text(block.group(1))
    loaded = config.discover(None, commands.names())
    assert loaded.source == "pyproject.toml"
    assert (loaded.tolerance.rtol, loaded.tolerance.atol) == (1e-6, 1e-10)
    assert loaded.tolerance.checks == {"momentum": (1e-4, None)}
    assert loaded.skip == ("mass",) and loaded.format == "text"
    assert loaded.boosts == ((10.0, 0.0, 0.0), (0.0, 0.0, -3.0))
    assert {k: v.tolist() for k, v in loaded.expect.items()} == {"P": [[0.0, 0.0, 0.0]], "E": [0.0]}
    assert loaded.model == "extensible-string"


def test_agent_passive_and_invariance_from_configuration(project):
    """The configuration's agent and passive are below the file's jump block and the command line."""
    (project / "jumpcheck.toml").write_text('agent = "discontinuity"\npassive = true\ninvariance = "all"\n')
    case = json.loads(invoke("validate", "data/string-table.json", "--format", "json").stdout)["cases"][0]
    assert case["supplies"]["A"]["agent"] == "discontinuity"
    assert {c["id"]: c["status"] for c in case["checks"]}["dissipation"] == "pass"
    assert case["invariance"]["galilean"]["n_samples"] == case["n_samples"]
    case = json.loads(
        invoke("validate", "data/string-table.json", "--format", "json", "--agent", "plus").stdout
    )
    assert case["cases"][0]["supplies"]["A"]["agent"] == "plus"
    doc = json.loads((project / "data" / "string-table.json").read_text())
    doc["jump"]["agent"] = "mean"
    (project / "table-mean.json").write_text(json.dumps(doc))
    case = json.loads(invoke("validate", "table-mean.json", "--format", "json").stdout)["cases"][0]
    assert case["supplies"]["A"]["agent"] == "mean"
    (project / "jumpcheck.toml").write_text('agent = "sideways"\n')
    result = invoke("validate", "data/string-table.json")
    assert result.exit_code == 2 and "jumpcheck.toml: agent: unknown agent 'sideways'" in result.stderr
