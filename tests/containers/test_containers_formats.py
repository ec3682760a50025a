"""The container registry: the reader, batch expansion, the writers and the pre-commit hook's
file pattern all follow it, so a new container is one module and one registry line.

This module is itself a container implementation ("jdoc": JSON behind a magic line), added to
the registry for the length of a test.
"""

from __future__ import annotations

import re

import pytest

from jumpcheck import containers
from jumpcheck.batch import expand
from jumpcheck.containers import Container
from jumpcheck.containers import json as json_container
from jumpcheck.documents import load
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import string as exact
from jumpcheck.readers import read_tree
from jumpcheck.writers import write_tree
from tests.helpers import ROOT

MAGIC = b"JDOC\n"


def read(path: str, source: str, limits):
    with open(path, "rb") as handle:
        return loads(handle.read(), source, limits)


def loads(data: bytes, source: str, limits):
    if not data.startswith(MAGIC):
        raise JumpcheckError("not a jdoc file", source=source)
    return json_container.loads(data[len(MAGIC) :], source, limits)


def dumps(tree) -> bytes:
    return MAGIC + json_container.dumps(tree)


@pytest.fixture
def jdoc(monkeypatch):
    entry = Container("jdoc", (".jdoc",), (MAGIC,), __name__)
    monkeypatch.setitem(containers.CONTAINERS, "jdoc", entry)
    return entry


def test_the_pre_commit_hook_matches_the_registry():
    text = (ROOT / ".pre-commit-hooks.yaml").read_text()
    (pattern,) = re.findall(r"^\s*files:\s*(\S+)\s*$", text, re.M)
    assert pattern == containers.files_pattern() == r"\.(h5|hdf5|json|nc|npz)$"


def test_a_new_container_is_read_written_and_found(jdoc, tmp_path):
    tree = exact.lariat()
    write_tree(tree, tmp_path / "case.jdoc")
    assert (tmp_path / "case.jdoc").read_bytes().startswith(MAGIC)
    assert load(tmp_path / "case.jdoc").n_samples == len(tree["jump"]["s0_dot"])
    # found below a directory, like every container's documents
    (tmp_path / "notes.txt").write_text("not a document")
    assert [p.rsplit("/", 1)[-1] for p in expand([tmp_path]).paths] == ["case.jdoc"]
    # recognised by its leading bytes whatever its name
    (tmp_path / "case.data").write_bytes((tmp_path / "case.jdoc").read_bytes())
    assert read_tree(tmp_path / "case.data")["body"] == "string"


def test_a_missing_optional_dependency_names_the_extra(monkeypatch, tmp_path):
    entry = Container(
        "fancy", (".fancy",), (), __name__, requires="no_such_module_for_jumpcheck", extra="fancy"
    )
    monkeypatch.setitem(containers.CONTAINERS, "fancy", entry)
    (tmp_path / "x.fancy").write_bytes(b"{}")
    with pytest.raises(JumpcheckError) as err:
        read_tree(tmp_path / "x.fancy")
    assert str(err.value) == (
        f'{tmp_path / "x.fancy"}: reading fancy needs no_such_module_for_jumpcheck: pip install "jumpcheck[fancy]"'
    )
