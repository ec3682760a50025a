"""Renamed import paths, kept for one release: ``jumpcheck.extract`` → :mod:`jumpcheck.extraction`.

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
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType
from typing import Any

__all__ = ["RENAMED", "install"]

#: old package path → new package path
RENAMED = {"jumpcheck.extract": "jumpcheck.extraction"}
#: the function that calling the old package calls (and its attribute ``extract``)
_FUNCTION = ("jumpcheck.api", "extract")


class _CallableAlias(ModuleType):
    """The old ``jumpcheck.extract`` package: :mod:`jumpcheck.extraction`'s names, and callable."""

    _target: str

    def __getattr__(self, name: str) -> Any:
        if name == _FUNCTION[1]:
            return _function()
        return getattr(importlib.import_module(self._target), name)

    def __dir__(self) -> list[str]:
        names = set(dir(importlib.import_module(self._target))) | {_FUNCTION[1]}
        return sorted(set(super().__dir__()) | names)

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return _function()(*args, **kwargs)


def _function() -> Any:
    return getattr(importlib.import_module(_FUNCTION[0]), _FUNCTION[1])


class _AliasFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the old paths of :data:`RENAMED` and loads them as their new modules."""

    def __init__(self) -> None:
        self._specs: dict[str, importlib.machinery.ModuleSpec | None] = {}

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        for old in RENAMED:
            if fullname == old or fullname.startswith(old + "."):
                return importlib.machinery.ModuleSpec(fullname, self, is_package=fullname == old)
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
