"""Every runnable example of the docs and the README runs, and prints what the page shows.

The convention (which blocks run, how their output is compared) is in
``tests/helpers/docs_examples.py`` and docs/contributing.md.
"""

from __future__ import annotations

import doctest
import os
import re
import shlex
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from jumpcheck.cli import main
from tests.helpers import ROOT, SAMPLES
from tests.helpers.docs_examples import Block, blocks, braces, matches, normalise, runnable, session

PAGES = [*sorted((ROOT / "docs").rglob("*.md")), ROOT / "README.md"]
EXAMPLES = {str(p.relative_to(ROOT)): [b for b in blocks(p, ROOT) if runnable(b)] for p in PAGES}


def _trimmed(lines: list[str]) -> list[str]:
    while lines and not lines[-1]:
        lines = lines[:-1]
    return lines


def _console(block: Block, folder: str) -> None:
    for command, shown in session(block.body):
        words = shlex.split(command)
        assert words[0] == "jumpcheck", f"{block.where}: a console example runs jumpcheck: {command}"
        args = [w for word in words[1:] for w in braces(word)]
        result = CliRunner().invoke(main, args)
        assert not isinstance(result.exception, Exception) or isinstance(result.exception, SystemExit), (
            f"{block.where}: {command} raised {result.exception!r}"
        )
        expected = normalise("\n".join(shown).rstrip("\n"), folder)
        out, err = (normalise(text, folder) for text in (result.stdout, result.stderr))
        # a terminal shows standard error's lines where they were written: first or last here
        ways = [_trimmed(err + out), _trimmed(out + err)]
        assert any(matches(expected, lines) for lines in ways), f"{block.where}: $ {command}\n" + "\n".join(
            ways[0]
        )


def _pycon(block: Block, namespace: dict, folder: str) -> None:
    test = doctest.DocTestParser().get_doctest(block.body, namespace, block.where, block.page, block.line)
    checker = doctest.OutputChecker()

    class Normalising(doctest.OutputChecker):
        def check_output(self, want, got, optionflags):
            want, got = ("\n".join(normalise(t, folder)) + "\n" for t in (want, got))
            return checker.check_output(want, got, optionflags)

    runner = doctest.DocTestRunner(checker=Normalising(), optionflags=doctest.ELLIPSIS)
    runner.run(test, clear_globs=False)
    namespace.update(test.globs)  # the DocTest ran in a copy: the page's later blocks see its names
    assert runner.failures == 0, f"{block.where}: {runner.failures} doctest example(s) failed (above)"


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A fresh folder holding the repository's samples, the examples' working directory."""
    (tmp_path / "samples").symlink_to(SAMPLES, target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    return str(tmp_path)


#: pages whose examples take more than about 5 s (a simulated chain extracted, resolution series)
SLOW = {"docs/explanation/verdicts.md"}


@pytest.mark.parametrize(
    "page",
    [
        pytest.param(p, marks=[pytest.mark.slow] if p in SLOW else [])
        for p, found in EXAMPLES.items()
        if found
    ],
)
def test_examples_run(page, folder):
    namespace: dict = {"__name__": "__docs__"}
    for block in EXAMPLES[page]:
        if block.skip is not None:
            continue
        if block.file is not None:
            (Path(folder) / block.file).write_text(block.body)
        elif block.lang == "console":
            _console(block, folder)
        elif block.lang == "pycon":
            _pycon(block, namespace, folder)
        else:
            code = compile(block.body, block.where, "exec")
            exec(code, namespace)


def test_every_example_not_run_says_why():
    for found in EXAMPLES.values():
        for block in found:
            assert block.skip is None or block.skip, f"{block.where}: 'not run' needs a reason"


def test_the_docs_have_runnable_examples():
    """The convention is in use: console sessions, doctests and Python blocks are run."""
    run = [b for found in EXAMPLES.values() for b in found if b.skip is None]
    assert {"console", "pycon", "python"} <= {b.lang for b in run}
    assert sum(b.lang == "console" for b in run) >= 5


def test_the_helpers_compare_as_documented():
    assert braces("n{100,200}.npz") == ["n100.npz", "n200.npz"]
    assert normalise("/tmp/x/a.json 2.22e-16  1e-09   -3.1e-12 ", "/tmp/x") == ["a.json ~0 1e-09 ~0"]
    assert normalise("  indented  a", "/tmp/x") == ["  indented a"]
    assert matches(["a", "...", "d"], ["a", "b", "c", "d"]) and matches(["a", "..."], ["a"])
    assert not matches(["a", "...", "d"], ["a", "b"]) and not matches(["a"], ["a", "b"])
    assert matches(["ab..."], ["abc"]) and not matches(["ab..."], ["ac"]) and not matches(["x"], [])
    assert os.sep == "/"  # paths in the examples are POSIX paths


def _documented_commands():
    """Every ``jumpcheck ...`` line of the shell and console blocks (run or not), cut at a
    comment, a pipe or a ``&&``, as (where, words)."""
    for path in PAGES:
        for block in blocks(path, ROOT):
            if block.lang not in ("sh", "bash", "console", "text"):
                continue
            for i, line in enumerate(block.body.splitlines()):
                line = line.removeprefix("$ ").strip()
                if line.startswith("jumpcheck "):
                    line = re.split(r"\s(?:#|\||&&|\|\||&)\s|\s&$", line)[0]
                    yield f"{block.page}:{block.line + 1 + i}", shlex.split(line)[1:]


def _parse(words: list[str]) -> None:
    command, name, args = main.commands[words[0]], words[0], words[1:]
    while isinstance(command, click.Group) and args and args[0] in command.commands:
        command, name, args = command.commands[args[0]], args[0], args[1:]  # record mujoco
    try:
        command.make_context(name, [w for word in args for w in braces(word)])
    except click.exceptions.Exit:  # --help, --list: parsed
        pass


def test_every_documented_command_line_parses():
    """Commands that are shown but not run (files of the reader's) still name real commands,
    options and values: click parses each of them."""
    found = list(_documented_commands())
    assert len(found) > 30
    for where, words in found:
        assert words and words[0] in main.commands, f"{where}: no command {words[:1]}"
        try:
            _parse(words)
        except click.UsageError as err:
            raise AssertionError(f"{where}: jumpcheck {shlex.join(words)}: {err.format_message()}") from None
    with pytest.raises(click.UsageError, match="--nope"):
        _parse(["validate", "run.npz", "--nope"])
    with pytest.raises(click.UsageError, match="--nope"):
        _parse(["record", "mujoco", "chain.xml", "states.npz", "--nope"])


#: the sheet tip's formulation proposes its own layout (contours as a list); the format that the
#: tool reads is in docs/reference/formats.md
FORMULATION = "docs/reference/tips.md"


def test_every_complete_document_shown_checks_as_it_says(folder):
    """A ``json`` block that is a whole jump document (not elided with ``...``) loads, and its
    declared supplies hold; a model's document is checked with its model file (written above)."""
    import json

    import jumpcheck

    shown = [
        b
        for path in PAGES
        for b in blocks(path, ROOT)
        if b.lang == "json" and b.body.lstrip().startswith('{"jumpcheck"') and b.page != FORMULATION
    ]
    checked = 0
    for block in shown:
        try:
            tree = json.loads(block.body)
        except json.JSONDecodeError:
            assert "..." in block.body, f"{block.where}: not JSON, and not elided with ..."
            continue
        if tree.get("body") == "model":
            continue  # run with its model file by test_examples_run (docs/how-to/lagrangian.md)
        report = jumpcheck.check(tree)
        assert report.exit_code == 0, f"{block.where}: {tree.get('name')} exits {report.exit_code}"
        checked += 1
    assert checked >= 4
