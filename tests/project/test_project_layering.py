"""Layering: no import cycle among jumpcheck's modules, lazy and dynamic imports included; no
private name imported from another module; the layers keep their rules; every module imports at
top level in a fresh interpreter, in dependency order.

A cycle that only closes through an import inside a function, or through
``importlib.import_module("...")``, works until someone moves that import to the top of its
module. The graph (:mod:`tests.helpers.imports`) counts every import statement wherever it
is, the calls ``importlib.import_module`` and ``__import__`` (their names resolved from the
module's own registry strings), and the package ``__init__`` that importing a submodule runs;
only imports under ``if TYPE_CHECKING:`` (never executed) are left out.
"""

from __future__ import annotations

import graphlib
import re
import subprocess
import sys
import textwrap

import pytest

from tests.helpers import ROOT
from tests.helpers.imports import import_graph

PACKAGE = ROOT / "jumpcheck"

#: dynamic imports whose name is never one of jumpcheck's modules: (module, why)
THIRD_PARTY_ONLY = {"jumpcheck.errors": "require() imports an optional dependency by its name"}

#: private modules that other packages import: the shared internals (their names are public;
#: a new private module is imported only inside its own package)
SHARED_INTERNALS = {
    "jumpcheck.bodies._base",
    "jumpcheck.containers._layout",
    "jumpcheck.extraction._extract",
    "jumpcheck.extraction._recipes",
    "jumpcheck.formats._base",
    "jumpcheck.formats._spec",
    "jumpcheck.kernels._jump",
}


@pytest.fixture(scope="module")
def graph():
    return import_graph(PACKAGE)


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Every cycle's modules (the strongly connected components of more than one module)."""
    order: list[str] = []
    seen: set[str] = set()
    for start in edges:  # finishing order of a depth-first search, without recursion
        if start in seen:
            continue
        seen.add(start)
        stack = [(start, iter(sorted(edges[start])))]
        while stack:
            node, children = stack[-1]
            child = next((c for c in children if c not in seen), None)
            if child is None:
                order.append(node)
                stack.pop()
            else:
                seen.add(child)
                stack.append((child, iter(sorted(edges[child]))))
    reverse: dict[str, set[str]] = {n: set() for n in edges}
    for n, targets in edges.items():
        for t in targets:
            reverse[t].add(n)
    out, assigned = [], set()
    for root in reversed(order):
        if root in assigned:
            continue
        component, todo = set(), [root]
        while todo:
            n = todo.pop()
            if n not in assigned:
                assigned.add(n)
                component.add(n)
                todo.extend(reverse[n] - assigned)
        if len(component) > 1:
            out.append(sorted(component))
    return out


def test_the_import_graph_has_no_cycles(graph):
    edges = graph.edges()
    assert len(edges) > 100  # every module was found
    assert _cycles(edges) == []
    graphlib.TopologicalSorter(edges).prepare()  # the same, as graphlib sees it


def test_the_graph_sees_lazy_and_dynamic_imports(graph):
    edges = graph.edges()
    # jumpcheck.check: importlib.import_module(f".{_LAZY[name]}", __name__) in __getattr__
    assert "jumpcheck.api" in edges["jumpcheck"]
    # the render registry's "jumpcheck.render.text:TextRenderer", imported by name
    assert "jumpcheck.render.text" in edges["jumpcheck.render"]
    # a variable naming a container's module, and an f-string naming a built-in model's
    assert "jumpcheck.containers.hdf5" in edges["jumpcheck.containers"]
    assert "jumpcheck.lagrangian.builtin.string" in edges["jumpcheck.lagrangian.loader"]
    # a function-local import, and the package __init__ that importing a submodule runs
    assert {"jumpcheck.containers._layout", "jumpcheck.containers"} <= edges["jumpcheck.api"]
    lazy = [i for i in graph.imports if i.source == "jumpcheck.api" and i.target == "jumpcheck.documents"]
    assert any(i.lazy for i in lazy) and any(not i.lazy for i in lazy)


@pytest.mark.parametrize(
    ("a", "b"),
    [
        # a cycle closed by each kind of import the graph must see
        ("import importlib\ndef f():\n    importlib.import_module('pkg.b')\n", "from pkg import a\n"),
        ("def f():\n    __import__('pkg.b')\n", "import pkg.a\n"),
        (
            "NAMES = {'x': 'b'}\ndef f(n):\n    import importlib\n    importlib.import_module(f'.{NAMES[n]}', 'pkg')\n",
            "from . import a\n",
        ),
        ("def f():\n    from . import b\n", "from .a import f\n"),
        (
            "import importlib\nM = 'pkg.b:Thing'\ndef f():\n    return importlib.import_module(M.partition(':')[0])\n",
            "from .a import M\n",
        ),
    ],
)
def test_a_hidden_cycle_is_found(tmp_path, a, b):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text(a)
    (package / "b.py").write_text(b)
    assert _cycles(import_graph(package).edges()) == [["pkg.a", "pkg.b"]]


def test_a_type_checking_import_is_no_edge(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from . import b\n"
    )
    (package / "b.py").write_text("from . import a\n")
    assert _cycles(import_graph(package).edges()) == []


def test_every_dynamic_import_is_resolved(graph):
    unresolved = {module for module, _ in graph.unresolved}
    assert unresolved <= set(THIRD_PARTY_ONLY), graph.unresolved


def test_no_private_name_is_imported_from_another_module(graph):
    """``from .engine import _coordinate``: a private name is its module's own. What several
    modules share has a public name (in a shared internal module where it is not API)."""
    found = [
        (i.source, i.target, name, i.line)
        for i in graph.imports
        if i.source != i.target
        for name in i.names
        if name.startswith("_") and not name.startswith("__")
    ]
    assert found == []


def test_private_modules_stay_in_their_package(graph):
    found = set()
    for i in graph.imports:
        package, _, last = i.target.rpartition(".")
        if last.startswith("_") and not last.startswith("__"):
            if i.source != package and not i.source.startswith(package + "."):
                found.add(i.target)
    assert found <= SHARED_INTERNALS, sorted(found - SHARED_INTERNALS)


def _reaches(edges: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for t in edges[todo.pop()]:
            if t not in seen:
                seen.add(t)
                todo.append(t)
    return seen


def test_render_builds_on_report_never_the_reverse(graph):
    edges = graph.edges()
    assert "jumpcheck.report" in _reaches(edges, "jumpcheck.render.text")
    assert not any(m.startswith("jumpcheck.render") for m in _reaches(edges, "jumpcheck.report"))


def test_bodies_only_compute(graph):
    """Memory-mapped pages are the engine's concern: no body releases them (the engine's chunk
    loop does, with :func:`jumpcheck._memory.release`)."""
    edges = graph.edges()
    for name, path in graph.modules.items():
        if name.startswith("jumpcheck.bodies"):
            assert "jumpcheck._memory" not in edges[name], name
            assert not re.search(r"(?<![\w.])release\(", path.read_text()), name
    assert "jumpcheck._memory" in edges["jumpcheck.engine"]


def test_every_directory_of_modules_is_a_package():
    for directory in [PACKAGE, *(p for p in PACKAGE.rglob("*") if p.is_dir())]:
        if directory.name != "__pycache__" and any(directory.glob("*.py")):
            assert (directory / "__init__.py").is_file(), directory


@pytest.mark.slow
def test_layers_keep_their_rules(graph):
    """Kernels import no I/O and no body; rich only in render; click only in the CLI."""
    edges = graph.edges()
    for name, imported in edges.items():
        if name.startswith("jumpcheck.kernels"):
            assert all(m.startswith("jumpcheck.kernels") for m in imported), (name, imported)
    for name, path in graph.modules.items():
        text = path.read_text()
        if "import rich" in text or "from rich" in text:
            assert name.startswith("jumpcheck.render"), name
        if "import click" in text or "from click" in text:
            assert name == "jumpcheck.cli", name


@pytest.mark.slow
def test_every_module_imports_at_top_level_in_dependency_order(graph):
    """(``jumpcheck.__main__`` runs the command line when imported: it is left out.)"""
    order = [m for m in graphlib.TopologicalSorter(graph.edges()).static_order() if m != "jumpcheck.__main__"]
    code = textwrap.dedent(
        """
        import importlib, sys, warnings
        warnings.simplefilter("error", DeprecationWarning)
        for name in sys.stdin.read().split():
            if name != "jumpcheck.models":  # the deprecated alias warns by design
                importlib.import_module(name)
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], input="\n".join(order), cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
