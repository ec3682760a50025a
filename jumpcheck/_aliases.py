"""Renamed import paths, kept for one release: ``jumpcheck.extract`` → :mod:`jumpcheck.extraction`,
``jumpcheck.lagrangian.derive`` → :mod:`jumpcheck.lagrangian.derivation`.

The field-extraction package was called ``jumpcheck.extract`` and was itself
callable; it is now :mod:`jumpcheck.extraction`, and ``jumpcheck.extract`` is
the plain function :func:`jumpcheck.api.extract`. A finder on
:data:`sys.meta_path` keeps the old module paths importable, each with one
:class:`DeprecationWarning`:

- ``import jumpcheck.extract`` gives a callable alias of the package (its
  attributes are those of :mod:`jumpcheck.extraction`, its ``extract`` is
  :func:`jumpcheck.api.extract`, and calling it extracts, as the old package
  did);
- ``import jumpcheck.extract._extract`` (and every other submodule) gives the
  very module of :mod:`jumpcheck.extraction`.

The module ``jumpcheck.lagrangian.derive`` had the name of the function
:func:`jumpcheck.lagrangian.derive` that the package exports, so importing the
module replaced the function on the package (the import system sets a
submodule as its parent's attribute). The module is now
:mod:`jumpcheck.lagrangian.derivation`; its old path gives a callable alias in
the same way, so ``jumpcheck.lagrangian.derive`` stays callable whatever has
been imported.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import sys
import warnings
from types import ModuleType
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from importlib.abc import Loader

__all__ = ["RENAMED", "install"]

#: old module path → new module path
RENAMED = {
    "jumpcheck.extract": "jumpcheck.extraction",
    "jumpcheck.lagrangian.derive": "jumpcheck.lagrangian.derivation",
}
#: the function that calling an old module calls (and its attribute of the same name)
_FUNCTIONS = {
    "jumpcheck.extract": ("jumpcheck.api", "extract"),
    "jumpcheck.lagrangian.derive": ("jumpcheck.lagrangian.derivation", "derive"),
}


class _CallableAlias(ModuleType):
    """An old module path: the new module's names, and callable as the function it was named
    after (``jumpcheck.extract``, ``jumpcheck.lagrangian.derive``)."""

    _target: str

    def __getattr__(self, name: str) -> Any:
        if name == _FUNCTIONS[self.__name__][1]:
            return _function(self.__name__)
        return getattr(importlib.import_module(self._target), name)

    def __dir__(self) -> list[str]:
        names = set(dir(importlib.import_module(self._target))) | {_FUNCTIONS[self.__name__][1]}
        return sorted(set(super().__dir__()) | names)

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return _function(self.__name__)(*args, **kwargs)


def _function(old: str) -> Any:
    module, name = _FUNCTIONS[old]
    return getattr(importlib.import_module(module), name)


class _AliasFinder:
    """Finds the old paths of :data:`RENAMED` and loads them as their new modules: a meta path
    finder and its loader by their methods (``importlib.abc`` is not imported for them: it
    costs every start of the command line more than the rest of this module)."""

    def __init__(self) -> None:
        self._specs: dict[str, importlib.machinery.ModuleSpec | None] = {}

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        for old in RENAMED:
            if fullname == old or fullname.startswith(old + "."):
                loader = cast("Loader", self)  # a loader by its methods (see the class)
                return importlib.machinery.ModuleSpec(fullname, loader, is_package=fullname == old)
        return None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = _new_name(spec.name)
        warnings.warn(
            f"{spec.name} is renamed {new}; the old name goes in the next release",
            DeprecationWarning,
            stacklevel=2,
        )
        if spec.name in RENAMED:
            alias = _CallableAlias(spec.name, f"Deprecated alias of :mod:`{new}`.")
            alias._target = new
            return alias
        module = importlib.import_module(new)
        # the import system sets __spec__ on the module it is given: keep the module's own
        self._specs[spec.name] = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        if isinstance(module, _CallableAlias):
            module.__path__ = []  # a package, so that its old submodule paths import
        else:
            assert module.__spec__ is not None  # set by the import system from find_spec's
            module.__spec__ = self._specs.pop(module.__spec__.name)


def _new_name(old: str) -> str:
    for prefix, new in RENAMED.items():
        if old == prefix or old.startswith(prefix + "."):
            return new + old[len(prefix) :]
    raise KeyError(old)


def install() -> None:
    """Put the finder on :data:`sys.meta_path` (once)."""
    if not any(isinstance(finder, _AliasFinder) for finder in sys.meta_path):
        sys.meta_path.insert(0, _AliasFinder())
