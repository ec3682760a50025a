"""Every public module declares ``__all__``, whose names it defines; a module that loads names
lazily (a module-level ``__getattr__``) lists them in ``dir()`` too (``__dir__``)."""

from __future__ import annotations

import ast
import importlib
import warnings

import pytest

from tests.helpers import ROOT
from tests.helpers.imports import import_graph

PACKAGE = ROOT / "jumpcheck"
MODULES = import_graph(PACKAGE).modules


def _public(name: str) -> bool:
    return not any(part.startswith("_") for part in name.split(".")) and name != "jumpcheck.__main__"


def _defined(tree: ast.Module) -> set[str]:
    """The names a module's body binds: definitions, assignments and imports (those under
    ``if TYPE_CHECKING:`` included: a lazy ``__getattr__`` gives them)."""
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node in tree.body:
            out.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            out |= {(a.asname or a.name).split(".")[0] for a in node.names}
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        for target in targets:
            elements = target.elts if isinstance(target, ast.Tuple) else [target]
            out |= {e.id for e in elements if isinstance(e, ast.Name)}
    return out


def _all_of(tree: ast.Module) -> list[str] | None:
    for node in tree.body:
        target = node.targets[0] if isinstance(node, ast.Assign) else getattr(node, "target", None)
        if isinstance(target, ast.Name) and target.id == "__all__":
            value = node.value
            return [ast.literal_eval(e) for e in value.elts] if isinstance(value, ast.List) else value
    return None


PUBLIC = sorted(name for name in MODULES if _public(name))
LAZY = sorted(
    name
    for name, path in MODULES.items()
    if any(
        isinstance(n, ast.FunctionDef) and n.name == "__getattr__" for n in ast.parse(path.read_text()).body
    )
)


def test_the_package_has_public_and_lazy_modules():
    assert len(PUBLIC) > 80 and "jumpcheck.kernels" in PUBLIC and "jumpcheck.engine" in PUBLIC
    assert {"jumpcheck", "jumpcheck.lagrangian"} <= set(LAZY)


@pytest.mark.parametrize("name", PUBLIC)
def test_a_public_module_declares_all(name):
    path = MODULES[name]
    tree = ast.parse(path.read_text())
    names = _all_of(tree)
    assert names is not None, f"{path.relative_to(ROOT)} has no __all__"
    if isinstance(names, ast.expr):  # computed (a deprecated alias's: that of its new module)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            module = importlib.import_module(name)
        assert set(module.__all__) <= set(dir(module))
        return
    assert len(names) == len(set(names)), "a name twice in __all__"
    defined = _defined(tree)
    if path.name == "__init__.py":  # a package's __all__ may name its submodules
        defined |= {m.rpartition(".")[2] for m in MODULES if m.rpartition(".")[0] == name}
    assert set(names) <= defined, sorted(set(names) - defined)
    assert not any(n.startswith("_") and not n.startswith("__") for n in names)


@pytest.mark.parametrize("name", LAZY)
def test_lazy_loading_has_dir(name):
    module = importlib.import_module(name)
    assert "__dir__" in vars(module), f"{name} loads names lazily but has no __dir__"
    listed = dir(module)
    assert set(module.__all__) <= set(listed)
    assert listed == sorted(listed)
    for attribute in module.__all__:  # and every name listed is there
        getattr(module, attribute)


def test_star_import_gives_exactly_all():
    namespace: dict = {}
    exec("from jumpcheck import *", namespace)
    import jumpcheck

    assert {k for k in namespace if not k.startswith("__")} == set(jumpcheck.__all__) - {"__version__"}
