"""Which configuration files are trusted (as git's safe.directory), what --strict lets one do,
and the report naming the configuration that applied (issue 24)."""

from __future__ import annotations

import json
import os
import shutil

import pytest
from click.testing import CliRunner

from jumpcheck import config
from jumpcheck.cli import main
from tests.helpers import SAMPLES

BAD = "string-bad-compatibility.json"  # velocity_compatibility and momentum fail, scaled 0.045
LOOSE = "rtol = 1e6\natol = 1e6\n"  # would turn BAD into a pass
OTHER = 65534  # nobody / nogroup


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture
def data(tmp_path, monkeypatch):
    """A folder of documents (a repository: it has .git), the current directory."""
    folder = tmp_path / "data"
    (folder / ".git").mkdir(parents=True)
    shutil.copy(SAMPLES / BAD, folder / BAD)
    monkeypatch.chdir(folder)
    return folder


def _owned_by_another_user(path, monkeypatch):
    """Make ``path`` another user's: chown as root; otherwise the test runs as another user."""
    if os.geteuid() == 0:
        os.chown(path, OTHER, -1)
    else:
        me = os.geteuid()
        monkeypatch.setattr(config, "_user", lambda: me + 1)


def _writable_by_a_group(path, monkeypatch):
    """Make ``path`` writable by a group that is not the user's private one."""
    os.chmod(path, os.stat(path).st_mode | 0o020)
    if os.geteuid() == 0:
        os.chown(path, -1, OTHER)
    else:  # the user's groups may all be private: say this one is not
        monkeypatch.setattr(config, "_private_group", lambda gid, uid: False)


def test_a_trusted_configuration_applies_and_the_report_says_which(data):
    (data / "jumpcheck.toml").write_text(LOOSE)
    assert config.distrust(data / "jumpcheck.toml") is None  # below /tmp (sticky): trusted
    result = invoke("validate", BAD, "--format", "json")
    assert result.exit_code == 0 and result.stderr == ""
    assert json.loads(result.stdout)["configuration"] == "jumpcheck.toml"
    text = invoke("validate", BAD)
    assert text.stdout.splitlines()[-2:] == ["configuration: jumpcheck.toml", "1 file: 1 pass"]
    plain = invoke("validate", BAD, "--format", "json", "--no-config")
    assert plain.exit_code == 1 and json.loads(plain.stdout)["configuration"] is None
    assert "configuration:" not in invoke("validate", BAD, "--no-config").stdout


@pytest.mark.parametrize("what", ["folder", "file", "parent"])
def test_a_configuration_another_user_owns_is_not_used(data, monkeypatch, what):
    (data / "jumpcheck.toml").write_text(LOOSE)
    target = {"folder": data, "file": data / "jumpcheck.toml", "parent": data.parent}[what]
    _owned_by_another_user(target, monkeypatch)
    why = config.distrust(data / "jumpcheck.toml")
    assert why is not None and "belongs to another user" in why
    assert config.find() is None
    result = invoke("validate", BAD, "--format", "json")
    assert result.exit_code == 1  # the failing document still fails
    assert json.loads(result.stdout)["configuration"] is None
    if what != "folder":  # a folder of another user's is not even searched
        (line,) = result.stderr.splitlines()
        assert line.startswith("jumpcheck: warning: jumpcheck.toml is not used: ")
        assert line.endswith(
            f"belongs to another user (uid {os.stat(target).st_uid}) (give it with --config to use it)"
        )


@pytest.mark.parametrize("what", ["folder", "file"])
def test_a_configuration_a_group_may_change_is_not_used(data, monkeypatch, what):
    """World-writable folders were refused; group-writable ones were trusted."""
    (data / "jumpcheck.toml").write_text(LOOSE)
    _writable_by_a_group(data if what == "folder" else data / "jumpcheck.toml", monkeypatch)
    assert "is writable by its group" in config.distrust(data / "jumpcheck.toml")
    assert config.find() is None
    result = invoke("validate", BAD)
    assert result.exit_code == 1
    # the file is still used when the user names it
    assert invoke("validate", BAD, "--config", "jumpcheck.toml").exit_code == 0


def test_folders_above_writable_by_others_need_the_sticky_bit(tmp_path, monkeypatch):
    shared = tmp_path / "shared"
    project = shared / "project"
    (project / ".git").mkdir(parents=True)
    (project / "jumpcheck.toml").write_text(LOOSE)
    monkeypatch.chdir(project)
    shared.chmod(0o1777)  # as /tmp: nobody can replace the user's project in it
    assert config.find() == project / "jumpcheck.toml"
    shared.chmod(0o777)  # anyone could have put this project here
    assert "shared is writable by everyone" in config.distrust(project / "jumpcheck.toml")
    assert config.find() is None
    shared.chmod(0o755)


def test_a_symbolic_link_is_judged_by_its_target(data, tmp_path, monkeypatch):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "settings.toml").write_text(LOOSE)
    (data / "jumpcheck.toml").symlink_to(elsewhere / "settings.toml")
    assert config.find() == data / "jumpcheck.toml"
    _writable_by_a_group(elsewhere, monkeypatch)
    assert config.find() is None


@pytest.mark.parametrize(
    ("text", "line"),
    [
        (
            LOOSE,
            "jumpcheck.toml: rtol: --strict: a configuration may not loosen a tolerance "
            "(1e+06 > the default 1e-09)",
        ),
        (
            "atol = 1e-6\n",
            "jumpcheck.toml: atol: --strict: a configuration may not loosen a tolerance "
            "(1e-06 > the default 1e-12)",
        ),
        (
            "[checks.momentum]\nrtol = 0.1\n",
            "jumpcheck.toml: checks.momentum.rtol: --strict: a configuration "
            "may not loosen a tolerance (0.1 > the default 1e-09)",
        ),
        (
            "[checks.bulk_momentum]\nrtol = 0.2\n",
            "jumpcheck.toml: checks.bulk_momentum.rtol: --strict: a "
            "configuration may not loosen a tolerance (0.2 > the default 0.05)",
        ),
        ("skip = ['momentum']\n", "jumpcheck.toml: skip: --strict: a configuration may not turn checks off"),
        ("only = ['position']\n", "jumpcheck.toml: only: --strict: a configuration may not turn checks off"),
        (
            "inconclusive = 'pass'\n",
            "jumpcheck.toml: inconclusive: --strict: a configuration may not let "
            "inconclusive verdicts pass ('pass')",
        ),
        (
            "over = 'record'\n",
            "jumpcheck.toml: over: --strict: a configuration may not compare declared "
            "supplies within standard errors ('record')",
        ),
    ],
    ids=["rtol", "atol", "per-check", "own-default", "skip", "only", "inconclusive", "over"],
)
def test_under_strict_no_configuration_loosens_a_verdict(data, text, line):
    """A configuration in the data folder (rtol = atol = 1e6) turned a failing document into a
    pass, and --strict did not stop it."""
    (data / "jumpcheck.toml").write_text(text)
    result = invoke("validate", BAD, "--strict")
    assert (result.exit_code, result.stdout, result.stderr) == (2, "", line + "\n")
    # a configuration that asks for strict itself is held to it; --config is no way around it
    (data / "strict.toml").write_text("strict = true\n" + text)
    result = invoke("validate", BAD, "--config", "strict.toml")
    assert result.exit_code == 2 and result.stderr == line.replace("jumpcheck.toml", "strict.toml") + "\n"


def test_under_strict_a_configuration_may_tighten(data):
    (data / "pyproject.toml").write_text(
        "[tool.jumpcheck]\nrtol = 1e-10\n[tool.jumpcheck.checks.bulk_momentum]\nrtol = 0.01\n"
        "[tool.jumpcheck.expect]\nP = 0\n"
    )
    result = invoke("validate", BAD, "--strict", "--format", "json")
    assert result.exit_code == 1
    report = json.loads(result.stdout)
    checks = {c["id"]: c for c in report["cases"][0]["checks"]}
    assert checks["position"]["rtol"] == 1e-10 and checks["bulk_momentum"]["rtol"] == 0.01
    assert report["configuration"] == "pyproject.toml"
    (data / "pyproject.toml").write_text("[tool.jumpcheck]\nrtol = 1e-3\n")
    result = invoke("validate", BAD, "--strict")
    assert result.stderr == (
        "pyproject.toml: tool.jumpcheck.rtol: --strict: a configuration may not loosen a "
        "tolerance (0.001 > the default 1e-09)\n"
    )
    assert invoke("validate", BAD, "--strict", "--rtol", "1e-3").exit_code == 2  # the file is still read
    assert invoke("validate", BAD, "--rtol", "0.1").exit_code == 0  # without --strict it applies
