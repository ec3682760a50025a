# The sessions of noxfile.py (the same commands .ci/run runs). The workflow is validated against
# the GitHub workflow schema by tests/project/test_project_habits.py.
name: CI

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

concurrency:
  group: ${{ github.workflow }}-${{ github.ref }}
  cancel-in-progress: true

permissions:
  contents: read

env:
  FORCE_COLOR: "3"
  PIP_DISABLE_PIP_VERSION_CHECK: "1"

jobs:
  checks:
    name: ${{ matrix.session }}
    runs-on: ubuntu-latest
    timeout-minutes: 20
    strategy:
      fail-fast: false
      matrix:
        session: [lint, typecheck, docs]
    steps:
      - uses: actions/checkout@v5.0.0
        with:
          persist-credentials: false
      - uses: actions/setup-python@v6.0.0
        with:
          python-version: "3.13"
      - name: nox -s ${{ matrix.session }}
        run: pipx run nox -s "$SESSION"
        env:
          SESSION: ${{ matrix.session }}

  tests:
    name: tests and base install on Python ${{ matrix.python-version }}
    runs-on: ubuntu-latest
    timeout-minutes: 40
    strategy:
      fail-fast: false
      matrix:
        python-version: ["3.11", "3.12", "3.13"]
    steps:
      - uses: actions/checkout@v5.0.0
        with:
          persist-credentials: false
      - uses: actions/setup-python@v6.0.0
        with:
          python-version: ${{ matrix.python-version }}
      - name: nox -s tests
        run: pipx run nox -s "tests-$PYTHON"
        env:
          PYTHON: ${{ matrix.python-version }}
      - name: nox -s base
        run: pipx run nox -s base --force-python "$PYTHON"
        env:
          PYTHON: ${{ matrix.python-version }}

  bench:
    name: quick benchmarks
    runs-on: ubuntu-latest
    timeout-minutes: 20
    steps:
      - uses: actions/checkout@v5.0.0
        with:
          persist-credentials: false
      - uses: actions/setup-python@v6.0.0
        with:
          python-version: "3.13"
      - name: nox -s bench
        run: pipx run nox -s bench
