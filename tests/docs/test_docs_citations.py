"""Code, tests and benchmarks cite the repository's own documents, never a file outside it, and
every section they cite exists."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.helpers import ROOT

#: where a citation of a document outside the repository would be a dangling reference
TREES = ("jumpcheck", "tests", "benchmarks", "docs", ".ci")
FILES = ("README.md", "CONTRIBUTING.md", "mkdocs.yml", "pyproject.toml")
SUFFIXES = {".py", ".md", ".toml", ".yaml", ".yml", ".txt", ".cfg", ""}

#: the shared folder beside the checkout, the contract's and the tip formulation's own files, the
#: old citations of the contract by its bare name and the manual that became the site (this file
#: names them, and is not scanned)
OUTSIDE = {
    "the shared folder": re.compile(r"\.\./" + "shared|/work/" + "shared"),
    "a bare SPEC.md": re.compile(r"(?<![\w/.-])" + "SPEC" + r"\.md"),
    "TIPS.md": re.compile("TIPS" + r"\.md"),
    "SPEC §": re.compile("SPEC" + r"\s+§"),
    "docs/manual.md": re.compile(r"docs/" + "manual" + r"\.md"),
}

CITATION = re.compile(r"docs/reference/(spec|tips)\.md\s+§(\d+(?:\.\d+)?)")


def _files():
    for tree in TREES:
        for path in sorted((ROOT / tree).rglob("*")):
            if path.is_file() and path.suffix in SUFFIXES and "__pycache__" not in path.parts:
                if path.resolve() != Path(__file__).resolve():
                    yield path
    for name in FILES:
        yield ROOT / name


def _sections(page: str) -> set[str]:
    text = (ROOT / "docs" / "reference" / page).read_text()
    return set(re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", text, re.M))


@pytest.mark.parametrize("what", sorted(OUTSIDE))
def test_nothing_cites_a_file_outside_the_repository(what):
    pattern = OUTSIDE[what]
    found = [
        f"{path.relative_to(ROOT)}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}"
        for path in _files()
        for text in [path.read_text(errors="replace")]
        for m in pattern.finditer(text)
    ]
    assert not found, f"{what} cited (cite docs/reference/spec.md §N or the paper's labels):\n" + "\n".join(
        found
    )


def test_the_patterns_catch_what_they_should():
    assert OUTSIDE["the shared folder"].search("see ../" + "shared/SPEC.md")
    assert OUTSIDE["a bare SPEC.md"].search("as in " + "SPEC.md says")
    assert not OUTSIDE["a bare SPEC.md"].search("docs/reference/spec.md")
    assert OUTSIDE["SPEC §"].search("(SPEC" + " §5)") and OUTSIDE["SPEC §"].search("SPEC" + "\n§5")
    assert not OUTSIDE["SPEC §"].search("docs/reference/spec.md §5")


def test_every_cited_section_exists():
    sections = {page: _sections(f"{page}.md") for page in ("spec", "tips")}
    assert {"1", "2.1", "2.4", "3", "5", "6.2", "7", "8", "9"} <= sections["spec"]
    cited = {
        (m.group(1), m.group(2), str(path.relative_to(ROOT)))
        for path in _files()
        for m in CITATION.finditer(path.read_text(errors="replace"))
    }
    assert len(cited) > 50  # the code does cite it
    missing = sorted(f"{where}: {page}.md §{n}" for page, n, where in cited if n not in sections[page])
    assert not missing, "cited sections that do not exist:\n" + "\n".join(missing)
