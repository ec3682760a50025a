#!/usr/bin/env python3
# /// script
# dependencies = ["nox>=2025.2.9"]
# ///
"""The project's tasks: ``nox -s tests``, ``nox -s lint``, ... (``nox -l`` lists them).

Each session builds a virtual environment of its own (``.ci/run`` runs the commands of
``base``, ``lint`` and ``tests`` without needing nox):

- ``tests``: the README's test command (``pip install ".[test]"``, then ``pytest``) on
  Python 3.11-3.13; arguments after ``--`` go to pytest (``nox -s tests-3.12 -- -m "not slow"``);
- ``lint``: ``ruff check`` and ``ruff format --check`` over the whole tree;
- ``typecheck``: ``mypy`` with the settings of ``[tool.mypy]`` in pyproject.toml;
- ``docs``: the documentation site, built with warnings as errors (``mkdocs build --strict``);
- ``base``: the base install's smoke job: ``pip install .`` alone, then ``.ci/base_smoke.py``
  (every documented call works, or exits 2 naming its extra);
- ``bench``: the benchmarks' quick runs (about a minute), each printing its ratios against a
  floor measured in the same run and exiting 1 when a target is missed.

Run with ``nox`` (``pip install --group dev`` or ``pipx run nox``), or as a script whose
dependencies are in the block above: ``pipx run noxfile.py -s lint``.
"""

from __future__ import annotations

import nox

nox.needs_version = ">=2025.2.9"
nox.options.default_venv_backend = "uv|virtualenv"

PYPROJECT = nox.project.load_toml("pyproject.toml")
PYTHONS = ["3.11", "3.12", "3.13"]

#: the quick runs of benchmarks/ (each: a script and its arguments)
BENCHMARKS = (
    ("benchmarks/bench_validate.py", "--quick"),
    ("benchmarks/bench_verdicts.py", "--quick"),
)


@nox.session(python=PYTHONS)
def tests(session: nox.Session) -> None:
    """The test suite, with the README's test command."""
    session.install(".[test]")
    session.run("python", "-m", "pytest", *session.posargs)


@nox.session(reuse_venv=True)
def lint(session: nox.Session) -> None:
    """ruff's checks and formatting (``pre-commit run --all-files`` adds the other hooks)."""
    session.install(*nox.project.dependency_groups(PYPROJECT, "lint"))
    session.run("ruff", "check", *session.posargs)
    session.run("ruff", "format", "--check", *session.posargs)


@nox.session(reuse_venv=True)
def typecheck(session: nox.Session) -> None:
    """mypy on the package (``[tool.mypy]``: files, strictness and overrides)."""
    session.install(".[all]", *nox.project.dependency_groups(PYPROJECT, "typecheck"))
    session.run("mypy", *session.posargs)


@nox.session(reuse_venv=True)
def docs(session: nox.Session) -> None:
    """The documentation site, warnings as errors; ``nox -s docs -- serve`` serves it instead."""
    session.install(".[docs]")
    # Material's notice about MkDocs 2 is printed on every build; it is not a warning of the build
    session.env["NO_MKDOCS_2_WARNING"] = "1"
    if session.posargs == ["serve"]:
        session.run("mkdocs", "serve")
    else:
        session.run("mkdocs", "build", "--strict", *session.posargs)


@nox.session
def base(session: nox.Session) -> None:
    """The base install (no extras): the README's library and command-line examples."""
    session.install(".")
    session.run("python", ".ci/base_smoke.py")


@nox.session
def bench(session: nox.Session) -> None:
    """The benchmarks' quick runs; their ratios are against floors measured in the same run."""
    session.install(".")
    missed = []
    for script, *arguments in BENCHMARKS:  # every one runs, then the session fails if one did
        try:
            session.run("python", script, *arguments, *session.posargs)
        except nox.command.CommandFailed:
            missed.append(script)
    if missed:
        session.error(f"targets missed: {', '.join(missed)}")


if __name__ == "__main__":
    nox.main()
