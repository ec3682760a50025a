"""A griffe extension for the API reference: jumpcheck's docstrings use reST conventions
(``:func:`name```, ``>>>`` doctests, a paragraph ending in ``::`` before an indented block),
which mkdocstrings renders as Markdown. This turns them into their Markdown equivalents before
the docstrings are parsed: roles into code spans, doctests into ``pycon`` fences, ``::`` blocks
into ``python`` fences. Nothing is imported: griffe reads the source.
"""

from __future__ import annotations

import re
import textwrap
from typing import Any

ROLE = re.compile(r":(?:func|class|data|mod|meth|attr|exc|obj|const):`(~?)([^`]+)`")
SKIP = re.compile(r"\s*#\s*doctest:.*$")


def _role(match: re.Match[str]) -> str:
    """``:func:`a.b``` reads ``a.b``, and ``:func:`~a.b``` reads ``b``, as Sphinx shows them."""
    name = match.group(2)
    return f"``{name.rsplit('.', 1)[-1] if match.group(1) else name}``"


def _doctests(lines: list[str]) -> list[str]:
    """Fence each run of ``>>>`` lines (with their continuations and output) as pycon."""
    out: list[str] = []
    i = 0
    while i < len(lines):
        if not lines[i].lstrip().startswith(">>>"):
            out.append(lines[i])
            i += 1
            continue
        j = i
        while j < len(lines) and lines[j].strip():
            j += 1
        block = textwrap.dedent("\n".join(SKIP.sub("", line) for line in lines[i:j])).splitlines()
        out += ["```pycon", *block, "```"]
        i = j
    return out


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _literal_blocks(lines: list[str]) -> list[str]:
    """A paragraph ending in ``::`` and the indented block after it: a python fence."""
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.rstrip().endswith("::") and i + 1 < len(lines) and not lines[i + 1].strip():
            indent = _indent(line)
            j = i + 2
            while j < len(lines) and (not lines[j].strip() or _indent(lines[j]) > indent):
                j += 1
            block = textwrap.dedent("\n".join(lines[i + 2 : j])).strip("\n").splitlines()
            if block:
                out += [line.rstrip()[:-1], "", "```python", *block, "```", ""]
                i = j
                continue
        out.append(line)
        i += 1
    return out


def convert(text: str) -> str:
    """The Markdown form of a reST-flavoured docstring."""
    lines = ROLE.sub(_role, text).splitlines()
    return "\n".join(_doctests(_literal_blocks(lines)))


def _extension() -> type:
    import griffe  # the docs extra's; the conversion above needs nothing (tests/docs test it)

    class RestDocstrings(griffe.Extension):
        """Convert every docstring as it is loaded."""

        def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
            if obj.docstring is not None:
                obj.docstring.value = convert(obj.docstring.value)

    return RestDocstrings


def __getattr__(name: str) -> Any:
    if name == "RestDocstrings":  # what mkdocs.yml names: made when mkdocstrings asks for it
        return _extension()
    raise AttributeError(name)
