"""jumpcheck's import graph, read from the source with :mod:`ast` (for the layering tests).

Every import counts, wherever it is: module level, inside a function (a lazy import), and the
calls ``importlib.import_module(...)`` and ``__import__(...)``. Only statements under
``if TYPE_CHECKING:`` are left out (they never run).

A dynamic import whose name is not a literal is resolved from the strings of its module: an
f-string's literal prefix (``f".builtin.{name}"``) joined with each string of the module that
then names a module of the package (``"string"``, ``"jumpcheck.render.text:TextRenderer"``), or,
when none does, every module under that prefix; a plain variable, with each string of the module
that names a module (relative to the call's ``package`` argument, if any). That over-counts rather
than misses: a registry of module names in the module is how the package imports lazily.

An import of a package's attribute (``from . import BUILTIN``) is an edge to the package's
``__init__``; of a submodule (``from . import _layout``), to that submodule only.
"""

from __future__ import annotations

import ast
import importlib.util
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Import", "ImportGraph", "import_graph"]


@dataclass(frozen=True)
class Import:
    """One import of a module of the package: who imports what, where, and how."""

    source: str
    target: str
    line: int
    #: the names taken from ``target`` (``from target import a, b``); empty for ``import target``
    names: tuple[str, ...] = ()
    #: inside a function or class body (runs only when called)
    lazy: bool = False
    #: ``importlib.import_module`` or ``__import__`` (resolved as the module docstring says)
    dynamic: bool = False


@dataclass
class ImportGraph:
    """The modules of a package (name → path) and every import among them."""

    modules: dict[str, Path]
    imports: list[Import] = field(default_factory=list)
    #: dynamic imports that name no module of the package: (module, line)
    unresolved: list[tuple[str, int]] = field(default_factory=list)

    def edges(self) -> dict[str, set[str]]:
        """module → the modules it imports (itself left out)."""
        graph: dict[str, set[str]] = {name: set() for name in self.modules}
        for imp in self.imports:
            if imp.target != imp.source:
                graph[imp.source].add(imp.target)
        return graph


def _module_names(package: Path) -> dict[str, Path]:
    root = package.parent
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _type_checking_lines(tree: ast.Module) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        test = getattr(node, "test", None)
        name = getattr(test, "id", None) or getattr(test, "attr", None)
        if isinstance(node, ast.If) and name == "TYPE_CHECKING":
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def _lazy_lines(tree: ast.Module) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            lines.update(range(node.lineno, (node.end_lineno or node.lineno) + 1))
    return lines


def _resolve(name: str, package: str | None) -> str | None:
    try:
        return importlib.util.resolve_name(name, package)
    except (ImportError, ValueError):
        return None


def _strings(tree: ast.Module) -> set[str]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and len(node.value) < 200:
            out.add(node.value.partition(":")[0])
    return out


class _Reader:
    def __init__(self, graph: ImportGraph, name: str, path: Path) -> None:
        self.graph, self.name = graph, name
        self.package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        self.tree = ast.parse(path.read_text(encoding="utf-8"))
        self.skipped = _type_checking_lines(self.tree)
        self.lazy = _lazy_lines(self.tree)
        self.strings = _strings(self.tree)

    def add(self, node: ast.AST, target: str, names: tuple[str, ...] = (), dynamic: bool = False) -> None:
        line = getattr(node, "lineno", 0)
        self.graph.imports.append(Import(self.name, target, line, names, line in self.lazy, dynamic))
        # importing a.b.c runs a/__init__ and a/b/__init__ first (the importer's own packages are
        # already running: they are not its imports)
        own = _ancestors(self.name)
        for parent in sorted((_ancestors(target) & set(self.graph.modules)) - own):
            self.graph.imports.append(Import(self.name, parent, line, (), line in self.lazy, dynamic))

    def read(self) -> None:
        for node in ast.walk(self.tree):
            if getattr(node, "lineno", None) in self.skipped:
                continue
            if isinstance(node, ast.ImportFrom):
                self.from_import(node)
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name in self.graph.modules:
                        self.add(node, alias.name)
            elif isinstance(node, ast.Call) and _is_import_call(node.func):
                self.dynamic(node)

    def from_import(self, node: ast.ImportFrom) -> None:
        if node.level:
            base = self.package.split(".")[: len(self.package.split(".")) - node.level + 1]
            target = ".".join([*base, *([node.module] if node.module else [])])
        else:
            target = node.module or ""
        if target not in self.graph.modules:
            return
        attributes = []
        for alias in node.names:
            sub = f"{target}.{alias.name}"
            if sub in self.graph.modules:
                self.add(node, sub)
            else:
                attributes.append(alias.name)
        if attributes:
            self.add(node, target, tuple(attributes))

    def dynamic(self, node: ast.Call) -> None:
        if not node.args:
            return
        arg, package = node.args[0], self._package_argument(node)
        if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
            targets = {_resolve(arg.value, package)}
        elif isinstance(arg, ast.JoinedStr):
            prefix = "".join(v.value for v in _leading_constants(arg))
            targets = {_resolve(prefix + s, package) for s in self.strings}
            if not targets & set(self.graph.modules) and prefix:
                base = _resolve(prefix.rstrip("."), package) if prefix.rstrip(".") else package
                targets = {m for m in self.graph.modules if base and m.startswith(base + ".")}
        else:
            targets = {_resolve(s, package) for s in self.strings}
            if package is not None:
                targets |= {_resolve("." + s, package) for s in self.strings if not s.startswith(".")}
        # (a dynamic import of the importer's own package is a no-op: that package is running)
        found = sorted(t for t in targets if t in self.graph.modules and t not in _ancestors(self.name))
        for target in found:
            self.add(node, target, dynamic=True)
        if not found:
            self.graph.unresolved.append((self.name, node.lineno))

    def _package_argument(self, node: ast.Call) -> str | None:
        package = node.args[1] if len(node.args) > 1 else None
        package = next((k.value for k in node.keywords if k.arg == "package"), package)
        if isinstance(package, ast.Name) and package.id == "__name__":
            return self.name
        if isinstance(package, ast.Name) and package.id == "__package__":
            return self.package
        if isinstance(package, ast.Constant) and isinstance(package.value, str):
            return package.value
        return None


def _ancestors(name: str) -> set[str]:
    parts = name.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts))}


def _leading_constants(arg: ast.JoinedStr) -> list[ast.Constant]:
    out = []
    for value in arg.values:
        if not isinstance(value, ast.Constant):
            break
        out.append(value)
    return out


def _is_import_call(func: ast.expr) -> bool:
    if isinstance(func, ast.Attribute):
        return func.attr in ("import_module", "__import__") and getattr(func.value, "id", "") == "importlib"
    return isinstance(func, ast.Name) and func.id in ("import_module", "__import__")


def import_graph(package: Path) -> ImportGraph:
    """Every import among the modules of ``package`` (a directory with ``__init__.py``)."""
    graph = ImportGraph(_module_names(package))
    for name, path in graph.modules.items():
        _Reader(graph, name, path).read()
    return graph
