"""Layering: no import cycles among jumpcheck's modules, lazy imports included, and every module
imports at top level in a fresh interpreter, in dependency order.

A cycle that only closes through an import inside a function works until someone moves that
import to the top of its module; the graph here counts every import statement, wherever it
is, except those under ``if TYPE_CHECKING:`` (never executed) and imports of a module's own
parent packages (always initialised before their children).
"""

from __future__ import annotations

import ast
import graphlib
import subprocess
import sys

import pytest

from tests.helpers import ROOT

PACKAGE = ROOT / "jumpcheck"


def _modules() -> dict[str, ast.Module]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = (path, ast.parse(path.read_text()))
    return out


def _type_checking_blocks(tree: ast.Module) -> set[int]:
    """Line numbers of statements under ``if TYPE_CHECKING:``."""
    lines = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def import_graph() -> dict[str, set[str]]:
    """Module -> the jumpcheck modules it imports (anywhere in it)."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, (path, tree) in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        skipped = _type_checking_blocks(tree)
        ancestors = {".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 1)}
        for node in ast.walk(tree):
            if getattr(node, "lineno", None) in skipped:
                continue
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    target = ".".join([*base, *([node.module] if node.module else [])])
                else:
                    target = node.module or ""
                candidates = [target, *(f"{target}.{alias.name}" for alias in node.names)]
            elif isinstance(node, ast.Import):
                candidates = [alias.name for alias in node.names]
            else:
                continue
            graph[name].update(c for c in candidates if c in modules and c != name and c not in ancestors)
    return graph


def test_the_import_graph_has_no_cycles():
    graph = import_graph()
    assert len(graph) > 50  # every module was found
    graphlib.TopologicalSorter(graph).prepare()  # raises CycleError naming the cycle


@pytest.mark.slow
def test_layers_keep_their_rules():
    """Kernels import no I/O and no body; rich only in render; click only in the CLI."""
    graph = import_graph()
    for name, imported in graph.items():
        if name.startswith("jumpcheck.kernels"):
            assert all(m.startswith("jumpcheck.kernels") for m in imported), (name, imported)
    for name, (path, _) in _modules().items():
        text = path.read_text()
        if "import rich" in text or "from rich" in text:
            assert name.startswith("jumpcheck.render"), name
        if "import click" in text or "from click" in text:
            assert name == "jumpcheck.cli", name


@pytest.mark.slow
def test_every_module_imports_at_top_level_in_dependency_order():
    """(``jumpcheck.__main__`` runs the command line when imported: it is left out.)"""
    order = [
        m for m in graphlib.TopologicalSorter(import_graph()).static_order() if m != "jumpcheck.__main__"
    ]
    code = "import importlib, sys\nfor name in sys.stdin.read().split():\n    importlib.import_module(name)\n"
    out = subprocess.run(
        [sys.executable, "-c", code], input="\n".join(order), cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
