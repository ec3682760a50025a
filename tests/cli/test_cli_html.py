"""``--format html``: a whole page that a strict HTML5 parser accepts, declares its charset, and
renders without a network; the extraction line and the uncertainty column of extracted data;
every text from a file escaped. Notebooks get the same content as a ``<div>``."""

from __future__ import annotations

import json
import re

import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from tests.helpers import SAMPLES as SAMPLE_DIR
from tests.helpers import string_tree

html5lib = pytest.importorskip("html5lib", reason="html5lib is in the test extras")

NOISY = SAMPLE_DIR / "fields-string-fold-noisy.npz"
NS = {"h": "http://www.w3.org/1999/xhtml"}
H = "{http://www.w3.org/1999/xhtml}"


def page(*args) -> str:
    result = CliRunner().invoke(main, ["validate", *map(str, args), "--format", "html"])
    assert result.exit_code in (0, 1, 2, 3), result.output
    return result.stdout


def strict(text: str):
    """The document tree; html5lib in strict mode raises on any parse error (a missing doctype,
    an unclosed or misnested element, a stray character reference)."""
    return html5lib.HTMLParser(strict=True, namespaceHTMLElements=True).parse(text)


def cells(table) -> list[list[str]]:
    return [["".join(td.itertext()) for td in tr] for tr in table.iter(H + "tr")]


def test_a_page_a_strict_parser_accepts_with_its_charset():
    text = page(SAMPLE_DIR / "string-cayley.json", SAMPLE_DIR / "string-bad-compatibility.json")
    assert text.startswith("<!DOCTYPE html>\n")
    root = strict(text)
    head = root.find("h:head", NS)
    (meta,) = head.findall("h:meta", NS)
    assert (
        meta.get("charset") == "utf-8"
        and head.find("h:title", NS).text == "jumpcheck: 2 files: 1 pass, 1 fail"
    )
    tables = list(root.iter(H + "table"))
    assert len(tables) == 4  # checks and supplies per case
    rows = cells(tables[2])
    assert rows[0] == ["check", "equation", "max residual", "max scaled", "worst", "status", "note"]
    momentum = next(r for r in rows if r[0] == "momentum")
    # the worst sample on P's physical scale (docs/reference/spec.md §9)
    assert momentum[5] == "fail" and momentum[4] == "4 (t=0.267)"
    # nothing is fetched: no script, no link, no external resource of any kind
    assert not re.search(r"<script|<link|\bsrc=|\bhref=|@import|url\(", text, re.I)


def test_extracted_data_show_the_extraction_line_and_the_uncertainty_column():
    root = strict(page(NOISY))
    extraction = [p for p in root.iter(H + "p") if p.get("class") == "extraction"]
    assert extraction and "".join(extraction[0].itertext()).startswith("extracted from raw fields: ")
    assert "frames used" in "".join(extraction[0].itertext())
    checks, supplies = list(root.iter(H + "table"))
    header, *rows = cells(checks)
    assert header[5] == "uncertainty δ (max)"
    report = jumpcheck.check(str(NOISY))
    shown = {r[0]: r[5] for r in rows}
    for c in report.cases[0].checks:
        if c.max_uncertainty is not None:
            assert shown[c.id] == f"{c.max_uncertainty:.3g}"
    assert cells(supplies)[0][-1] == "δ per frame (max)"


def test_units_and_escaping(tmp_path):
    tree = string_tree(units="SI", name="<script>alert('x')</script> & co")
    path = tmp_path / "case.json"
    path.write_text(json.dumps(tree))
    text = page(path)
    root = strict(text)
    assert "<script>" not in text and "&lt;script&gt;" in text
    units = [p for p in root.iter(H + "p") if p.get("class") == "units"]
    assert ["".join(u.itertext()) for u in units] == ["units: SI"]
    supplies = list(root.iter(H + "table"))[1]
    header, first, *_ = cells(supplies)
    assert header[:2] == ["supply", "unit"] and first[:2] == ["P", "N"]


def test_an_unreadable_file_is_in_the_page():
    text = page(SAMPLE_DIR / "string-cayley.json", "nope.json")
    root = strict(text)
    assert "error nope.json: " in "".join(root.itertext())


def test_a_notebook_gets_a_fragment():
    report = jumpcheck.check(str(SAMPLE_DIR / "string-cayley.json"))
    for html in (report._repr_html_(), report.cases[0]._repr_html_()):
        assert html.startswith("<div class='jumpcheck-report'>") and "<head>" not in html
        html5lib.HTMLParser(strict=True).parseFragment(html)
