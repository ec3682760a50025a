"""The code examples of the docs, as the test runs them (the convention is in docs/contributing.md).

- A ``console`` block is a session: each line that starts with ``$ jumpcheck`` is a command, and
  the lines up to the next ``$`` are what it prints (standard output and error together, the
  error's lines before or after the output's, as a terminal may show them). A line
  ``...`` matches any number of lines, and a line that ends in ``...`` any line that starts with
  what comes before it.
- A ``pycon`` block is a doctest (``>>>`` and ``...`` prompts, then the expected output).
- A ``python`` block is run as it is; it passes when it raises nothing.
- The blocks of one page run in order, in one namespace, in a fresh folder that holds the
  repository's ``samples/`` (so ``samples/...`` paths work and written files go nowhere else).
- A block preceded by ``<!-- file: NAME -->`` is not run but written to the file NAME of that
  folder, for the blocks after it (a model file, a document).
- A block preceded by ``<!-- not run: REASON -->`` is not run; the reason is required.

Output is compared after normalisation: the run's folder is removed from paths, numbers at
rounding level (``1.2e-15``: an exponent of -10 or below) read ``~0``, since their digits
depend on the BLAS kernel numpy picks for the CPU, and runs of spaces count as one (so that a
table's alignment, which follows those numbers' widths, does not matter).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

FENCE = re.compile(r"^(?P<indent> *)```(?P<lang>[\w-]*)[^\n]*\n(?P<body>.*?)^(?P=indent)```\s*$", re.M | re.S)
NOT_RUN = re.compile(r"<!--\s*not run:(?P<reason>[^>]*)-->\s*$")
FILE = re.compile(r"<!--\s*file:\s*(?P<name>[\w.-]+)\s*-->\s*$")
SPACES = re.compile(r"(?<=\S) {2,}")
ROUNDING = re.compile(r"-?\d(?:\.\d+)?e-(?:1\d|[2-9]\d|\d{3})")


@dataclass(frozen=True)
class Block:
    """One fenced block of a page."""

    page: str
    line: int
    lang: str
    body: str
    skip: str | None  # the reason it is not run, or None
    file: str | None = None  # the file it is written to instead of being run

    @property
    def where(self) -> str:
        return f"{self.page}:{self.line}"


def blocks(path: Path, root: Path) -> list[Block]:
    """The fenced blocks of a Markdown page, with the reason given for those not run."""
    text = path.read_text()
    out = []
    for m in FENCE.finditer(text):
        before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        skip, file = NOT_RUN.search(before), FILE.search(before)
        line = text.count("\n", 0, m.start()) + 1
        reason = skip.group("reason").strip() if skip else None
        name = file.group("name") if file else None
        out.append(Block(str(path.relative_to(root)), line, m.group("lang"), m.group("body"), reason, name))
    return out


def runnable(block: Block) -> bool:
    """Whether the convention runs (or writes) this block, before its ``not run`` marker is
    considered."""
    if block.file is not None:
        return True
    if block.lang == "console":
        return block.body.lstrip().startswith("$ jumpcheck")
    return block.lang in ("python", "pycon")


def session(body: str) -> list[tuple[str, list[str]]]:
    """A console block's commands (without ``$ jumpcheck``) and the lines each prints."""
    steps: list[tuple[str, list[str]]] = []
    for line in body.splitlines():
        if line.startswith("$ "):
            steps.append((line[2:], []))
        elif steps:
            steps[-1][1].append(line)
    return steps


def braces(word: str) -> list[str]:
    """The shell's brace expansion of one word (``n{100,200}.npz``), one level deep."""
    m = re.search(r"\{([^{}]*,[^{}]*)\}", word)
    if not m:
        return [word]
    return [w for part in m.group(1).split(",") for w in braces(word[: m.start()] + part + word[m.end() :])]


def normalise(text: str, folder: str) -> list[str]:
    """Lines of output as the comparison sees them."""
    text = text.replace(folder + "/", "").replace(folder, ".")
    return [SPACES.sub(" ", ROUNDING.sub("~0", line)).rstrip() for line in text.splitlines()]


def matches(expected: list[str], actual: list[str]) -> bool:
    """Whether the actual lines are the expected ones, ``...`` matching any run of lines and a
    trailing ``...`` the rest of a line."""
    if not expected:
        return not actual
    if expected[0] == "...":
        return any(matches(expected[1:], actual[i:]) for i in range(len(actual) + 1))
    head = expected[0]
    same = actual and (actual[0].startswith(head[:-3]) if head.endswith("...") else actual[0] == head)
    return bool(same) and matches(expected[1:], actual[1:])
