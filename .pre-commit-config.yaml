# The project's own hooks: `pre-commit install` once, then they run on every commit;
# `pre-commit run --all-files` runs them on the whole tree (tests/project/test_project_habits.py
# validates this file and runs the local hook and ruff's with pre-commit itself).
# jumpcheck's hook for users' repositories is .pre-commit-hooks.yaml, not this file.
ci:
  autoupdate_commit_msg: "chore(deps): update pre-commit hooks"
  autofix_commit_msg: "style: pre-commit fixes"
  autoupdate_schedule: monthly
  # the samples' hook runs the checkout's jumpcheck with the developer's Python (language: system)
  skip: [jumpcheck]

repos:
  - repo: https://github.com/pre-commit/pre-commit-hooks
    rev: v6.0.0
    hooks:
      - id: check-added-large-files
      - id: check-case-conflict
      - id: check-merge-conflict
      - id: check-symlinks
      - id: check-yaml
      - id: check-toml
      - id: debug-statements
      - id: end-of-file-fixer
      - id: mixed-line-ending
      - id: trailing-whitespace

  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff-check
        args: [--fix, --show-fixes]
      # the code blocks of the Markdown pages too
      - id: ruff-format
        types_or: [python, pyi, jupyter, markdown]

  - repo: https://github.com/pre-commit/mirrors-mypy
    rev: v2.5.0
    hooks:
      # the settings, files included, are [tool.mypy]'s in pyproject.toml
      - id: mypy
        files: ^jumpcheck/
        args: []
        additional_dependencies:
          # the project's dependencies, and pytest for jumpcheck.pytest_plugin
          - numpy>=1.24
          - click>=8.1
          - pydantic>=2.5
          - rich>=13
          - orjson>=3.10
          - pytest>=7.4

  - repo: https://github.com/codespell-project/codespell
    rev: v2.4.3
    hooks:
      - id: codespell

  - repo: https://github.com/python-jsonschema/check-jsonschema
    rev: 0.40.0
    hooks:
      - id: check-github-workflows
      - id: check-dependabot

  - repo: https://github.com/zizmorcore/zizmor-pre-commit
    rev: v1.33.1
    hooks:
      - id: zizmor

  - repo: local
    hooks:
      # jumpcheck's own hook (.pre-commit-hooks.yaml: validate --quiet) on the shipped samples,
      # with the checkout's code (python -m from the repository root). Left out: the samples
      # made to fail or to be inconclusive (their `expect` in jumpcheck.exact is 1 or 3).
      - id: jumpcheck
        name: jumpcheck validate samples/
        entry: python -m jumpcheck validate
        language: system
        files: ^samples/.*\.(h5|hdf5|json|nc|npz)$
        exclude: ^samples/(.*-bad-.*|fields-string-fold-(noisy|wrong-tension)\.npz|sheet-metric-jump\.json)$
        args: [--quiet]
