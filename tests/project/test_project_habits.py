"""The project's habits: the nox sessions, the CI workflow and .ci/run that run them, the project's
own pre-commit configuration (run by pre-commit itself), sp-repo-review and the py.typed marker.

Everything here works offline: the GitHub workflow schema is the one check-jsonschema vendors,
and pre-commit runs the local hook and ruff's (the hooks from their mirrors would need a clone of
the mirror's repository, so those are given to pre-commit as local hooks running the same
commands as the mirror's hook definitions).
"""

from __future__ import annotations

import ast
import json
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

from jumpcheck.exact import SAMPLES
from tests.helpers import ROOT

PYTHONS = ["3.11", "3.12", "3.13"]
SESSIONS = {"tests", "lint", "typecheck", "docs", "base", "bench"}
README_TEST_COMMAND = 'python -m pip install ".[test]" && python -m pytest'
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _yaml(path: str) -> dict:
    return yaml.safe_load((ROOT / path).read_text())


def _run(*command: str, cwd: Path = ROOT, env: dict | None = None, timeout: float = 300):
    return subprocess.run(
        list(command), cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )


# ---- nox -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def nox_sessions() -> list[dict]:
    out = _run(sys.executable, "-m", "nox", "--list", "--json", "--noxfile", str(ROOT / "noxfile.py"))
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_nox_has_the_sessions_of_the_issue(nox_sessions):
    assert {s["name"] for s in nox_sessions} == SESSIONS
    assert sorted(s["python"] for s in nox_sessions if s["name"] == "tests") == PYTHONS
    assert all(s["description"] for s in nox_sessions)  # `nox -l` explains each
    # the oldest Python tested is the oldest supported
    assert PYPROJECT["project"]["requires-python"] == f">={PYTHONS[0]}"


def test_nox_sessions_run_the_commands_of_ci_run():
    """.ci/run runs the sessions' commands without nox; both say the same."""
    noxfile = (ROOT / "noxfile.py").read_text()
    ci_run = (ROOT / ".ci" / "run").read_text()
    for command in ("ruff check", "ruff format --check", ".ci/base_smoke.py", "--group lint"):
        assert command in ci_run, command
    for call in ('"ruff", "check"', '"ruff", "format", "--check"', '".ci/base_smoke.py"', '".[test]"'):
        assert call in noxfile, call
    assert '"mkdocs", "build", "--strict"' in noxfile and '".[docs]"' in noxfile
    lines = [line for line in ci_run.splitlines() if line.strip() and not line.startswith("#")]
    assert lines[-1] == README_TEST_COMMAND  # its status is the script's
    assert README_TEST_COMMAND in (ROOT / "README.md").read_text()


def test_the_quick_benchmarks_exist_and_take_quick():
    (benchmarks,) = (
        node.value
        for node in ast.parse((ROOT / "noxfile.py").read_text()).body
        if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "BENCHMARKS"
    )
    for script, *arguments in ast.literal_eval(benchmarks):
        text = (ROOT / script).read_text()
        assert "--quick" in arguments and '"--quick"' in text, script


def test_dependency_groups_feed_the_sessions():
    groups = PYPROJECT["dependency-groups"]
    assert any(r.startswith("ruff") for r in groups["lint"])
    assert any(r.startswith("mypy") for r in groups["typecheck"])
    included = {g["include-group"] for g in groups["dev"] if isinstance(g, dict)}
    assert included == {"nox", "lint", "typecheck"}


# ---- the GitHub workflow ----------------------------------------------------------------------
WORKFLOW = ".github/workflows/ci.yml"


def _check_jsonschema(schema: str, path: Path):
    """check-jsonschema's command line, in-process: its schema is the vendored copy."""
    from check_jsonschema.cli.main_command import main

    return CliRunner().invoke(main, ["--builtin-schema", schema, str(path)])


def test_workflow_is_valid_against_the_github_workflow_schema(tmp_path):
    out = _check_jsonschema("vendor.github-workflows", ROOT / WORKFLOW)
    assert out.exit_code == 0, out.output
    out = _check_jsonschema("vendor.dependabot", ROOT / ".github" / "dependabot.yml")
    assert out.exit_code == 0, out.output
    # the schema refuses a broken workflow: a job without runs-on, a step with a misspelt key
    broken = _yaml(WORKFLOW)
    del broken["jobs"]["bench"]["runs-on"]
    broken["jobs"]["tests"]["steps"][0]["usess"] = broken["jobs"]["tests"]["steps"][0].pop("uses")
    (tmp_path / "ci.yml").write_text(yaml.safe_dump(broken))
    out = _check_jsonschema("vendor.github-workflows", tmp_path / "ci.yml")
    assert out.exit_code == 1 and "runs-on" in out.output, out.output


def _runs(job: dict) -> str:
    return "\n".join(step.get("run", "") for step in job["steps"])


def test_workflow_runs_every_session_on_python_311_to_313():
    workflow = _yaml(WORKFLOW)
    jobs = workflow["jobs"]
    assert jobs["tests"]["strategy"]["matrix"]["python-version"] == PYTHONS
    assert 'nox -s "tests-$PYTHON"' in _runs(jobs["tests"])
    assert "nox -s base --force-python" in _runs(jobs["tests"])
    assert set(jobs["checks"]["strategy"]["matrix"]["session"]) == {"lint", "typecheck", "docs"}
    assert "nox -s bench" in _runs(jobs["bench"])
    # pull requests, pushes to main and by hand; a newer push cancels the older run
    assert {"push", "pull_request", "workflow_dispatch"} <= set(workflow[True])
    assert workflow["concurrency"]["cancel-in-progress"] is True


def test_workflow_pins_actions_by_release_tag():
    for job in _yaml(WORKFLOW)["jobs"].values():
        for step in job["steps"]:
            if "uses" in step:
                assert re.fullmatch(r"actions/[\w-]+@v\d+\.\d+\.\d+", step["uses"]), step["uses"]
                if step["uses"].startswith("actions/checkout@"):
                    assert step["with"]["persist-credentials"] is False


# ---- the project's pre-commit configuration --------------------------------------------------
CONFIG = ".pre-commit-config.yaml"


def _hooks() -> dict[str, tuple[str, dict]]:
    return {hook["id"]: (repo["repo"], hook) for repo in _yaml(CONFIG)["repos"] for hook in repo["hooks"]}


def test_pre_commit_config_and_manifest_are_valid():
    out = _run(sys.executable, "-m", "pre_commit", "validate-config", CONFIG)
    assert out.returncode == 0, out.stdout + out.stderr
    out = _run(sys.executable, "-m", "pre_commit", "validate-manifest", ".pre-commit-hooks.yaml")
    assert out.returncode == 0, out.stdout + out.stderr


def test_pre_commit_runs_ruff_mypy_and_jumpcheck():
    hooks = _hooks()
    assert hooks["ruff-check"][0] == hooks["ruff-format"][0] == "https://github.com/astral-sh/ruff-pre-commit"
    assert "markdown" in hooks["ruff-format"][1]["types_or"]  # the docs' code blocks too
    assert hooks["mypy"][0] == "https://github.com/pre-commit/mirrors-mypy"
    assert hooks["jumpcheck"][0] == "local"
    # the workflow and dependabot's file against their schemas, as the test below does
    assert {"check-github-workflows", "check-dependabot"} <= set(hooks)
    for repo in _yaml(CONFIG)["repos"]:  # the mirrors are pinned to a release
        assert repo["repo"] == "local" or re.fullmatch(r"v?\d+\.\d+\.\d+", repo["rev"]), repo


def test_mypy_hook_checks_what_tool_mypy_checks():
    """pre-commit's mypy runs in an environment of its own: it needs the project's dependencies."""
    hook = _hooks()["mypy"][1]
    assert PYPROJECT["tool"]["mypy"]["files"] == ["jumpcheck"] and hook["files"] == "^jumpcheck/"
    assert hook["args"] == []  # the settings are [tool.mypy]'s

    def name(requirement: str) -> str:
        return re.match(r"[A-Za-z0-9_.-]+", requirement).group().lower()

    assert {name(r) for r in PYPROJECT["project"]["dependencies"]} <= {
        name(r) for r in hook["additional_dependencies"]
    }


def test_jumpcheck_hook_is_the_published_one_on_the_passing_samples():
    """The local hook runs .pre-commit-hooks.yaml's command on samples/, leaving out exactly the
    samples that are made to fail or to be inconclusive (``expect`` != 0)."""
    hook = _hooks()["jumpcheck"][1]
    (published,) = _yaml(".pre-commit-hooks.yaml")
    assert shlex.split(hook["entry"]) == ["python", "-m", *shlex.split(published["entry"])]
    assert hook["args"] == published["args"]
    files, exclude = re.compile(hook["files"]), re.compile(hook["exclude"])
    assert hook["files"].endswith(published["files"][1:])  # the same documents, under samples/
    for sample in SAMPLES.values():
        path = f"samples/{sample.filename}"
        selected = bool(files.search(path)) and not exclude.search(path)
        assert selected == (sample.expect == 0), (path, sample.expect)
    assert not files.search("samples/plots/summary.png") and not files.search("results/run.npz")


#: the commands of the mirrors' hook definitions (astral-sh/ruff-pre-commit's .pre-commit-hooks.yaml)
MIRRORED = {"ruff-check": "ruff check --force-exclude", "ruff-format": "ruff format --force-exclude"}


def _offline_config() -> dict:
    """The configuration's local hook as it is, and ruff's hooks as local hooks with the mirror's
    command and the configuration's arguments and file types."""
    repos = []
    for repo in _yaml(CONFIG)["repos"]:
        if repo["repo"] == "local":
            repos.append(repo)
        elif repo["repo"] == "https://github.com/astral-sh/ruff-pre-commit":
            hooks = [
                {"name": h["id"], "language": "system", "entry": MIRRORED[h["id"]], "require_serial": True}
                | {k: v for k, v in h.items() if k != "types_or"}
                | {"types_or": h.get("types_or", ["python", "pyi", "jupyter"])}
                for h in repo["hooks"]
            ]
            repos.append({"repo": "local", "hooks": hooks})
    return {"repos": repos}


@pytest.fixture(scope="module")
def checkout(tmp_path_factory) -> Path:
    """A copy of the repository's files (committed or not, as git sees them) in a git repository."""
    listed = _run("git", "ls-files", "-z", "--cached", "--others", "--exclude-standard").stdout
    root = tmp_path_factory.mktemp("checkout")
    for name in filter(None, listed.split("\0")):
        if (ROOT / name).is_file():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, root / name)
    for command in (["init", "-q"], ["add", "-A"]):
        assert _run("git", *command, cwd=root).returncode == 0
    return root


def _pre_commit(root: Path, home: Path, *args: str):
    (root / "offline.yaml").write_text(yaml.safe_dump(_offline_config()))
    env = {
        **os.environ,
        "PRE_COMMIT_HOME": str(home),
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
    }
    env.pop("PYTHONPATH", None)  # python -m jumpcheck imports the copy's code, from its root
    return _run(sys.executable, "-m", "pre_commit", "run", "-c", "offline.yaml", *args, cwd=root, env=env)


@pytest.mark.slow
def test_pre_commit_passes_on_the_tree(checkout, tmp_path):
    out = _pre_commit(checkout, tmp_path, "--all-files", "--verbose")
    assert out.returncode == 0, out.stdout + out.stderr
    passed = {line.split(".")[0] for line in out.stdout.splitlines() if line.endswith("Passed")}
    assert passed == {"jumpcheck validate samples/", "ruff-check", "ruff-format"}, out.stdout
    # the samples that are made to pass, all of them (pre-commit may split them into batches)
    counts = [tuple(map(int, m)) for m in re.findall(r"(\d+) files: (\d+) pass", out.stdout)]
    passing = sum(sample.expect == 0 for sample in SAMPLES.values())
    assert counts and tuple(map(sum, zip(*counts, strict=True))) == (passing, passing), out.stdout


@pytest.mark.slow
def test_pre_commit_refuses_a_failing_sample_and_unformatted_code(checkout, tmp_path):
    shutil.copy(checkout / "samples" / "string-bad-compatibility.json", checkout / "samples" / "new.json")
    (checkout / "jumpcheck" / "_new.py").write_text("x=[1,\n2]\nprint(undefined_name)\n")
    _run("git", "add", "samples/new.json", "jumpcheck/_new.py", cwd=checkout)  # as if staged
    try:
        out = _pre_commit(checkout, tmp_path, "--files", "samples/new.json", "jumpcheck/_new.py")
    finally:
        _run("git", "rm", "-q", "-f", "samples/new.json", "jumpcheck/_new.py", cwd=checkout)
    assert out.returncode == 1
    failed = {line.split(".")[0] for line in out.stdout.splitlines() if line.endswith("Failed")}
    assert failed == {"jumpcheck validate samples/", "ruff-check", "ruff-format"}, out.stdout
    assert "samples/new.json" in out.stdout and "F821" in out.stdout


# ---- sp-repo-review and the typed package ----------------------------------------------------
def test_sp_repo_review_passes_every_check_that_applies():
    from repo_review.processor import process

    _, results = process(ROOT)
    failed = [f"{r.name}: {r.description}" for r in results if r.result is False]
    assert not failed
    skipped = {r.name for r in results if r.result is None}
    ignored = PYPROJECT["tool"]["repo-review"]["ignore"]
    assert set(ignored) <= skipped and all(ignored.values())  # every ignored check says why
    assert {"PY006", "PY007", "PP006", "PP302", "PP304", "GH100", "MY100", "RF002"} <= {
        r.name for r in results if r.result is True
    }


def test_the_package_is_typed():
    assert (ROOT / "jumpcheck" / "py.typed").is_file()
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["jumpcheck"]


@pytest.mark.parametrize(
    "body",
    [
        'import pytest\n\ndef test_a():\n    pytest.skip("no extra")\n',
        'import pytest\n\npytest.importorskip("no_such_module_jumpcheck")\n\ndef test_a():\n    pass\n',
    ],
    ids=["a test", "a module"],
)
def test_ci_fails_a_test_that_skips(tmp_path, body):
    """.ci/run sets JUMPCHECK_NO_SKIPS=1: every extra is installed there, so a skip is a failure
    (tests/conftest.py); without it the same test only skips."""
    assert "export JUMPCHECK_NO_SKIPS=1" in (ROOT / ".ci" / "run").read_text()
    (tmp_path / "test_skipping.py").write_text(body)
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "tests.conftest"]
    command += [str(tmp_path / "test_skipping.py")]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    strict = subprocess.run(
        command, cwd=ROOT, capture_output=True, text=True, env={**env, "JUMPCHECK_NO_SKIPS": "1"}
    )
    # (a test that skips fails: 1; a module that skips is an error of collection: 2)
    assert strict.returncode in (1, 2) and "JUMPCHECK_NO_SKIPS=1" in strict.stdout, strict.stdout
    env.pop("JUMPCHECK_NO_SKIPS", None)
    lenient = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, env=env)
    assert lenient.returncode in (0, 5) and "skipped" in lenient.stdout, lenient.stdout
