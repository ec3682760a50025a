"""Deprecated alias of :mod:`jumpcheck.formats` (the document formats), kept for one release.

``jumpcheck.models`` was renamed because "model" also means a Lagrangian model
(:mod:`jumpcheck.lagrangian`). ``import jumpcheck.models`` and
``from jumpcheck.models.string import DOCUMENT`` still work, with a
:class:`DeprecationWarning`; they give the very modules of :mod:`jumpcheck.formats`.
"""

from __future__ import annotations

import importlib
import sys
import warnings

warnings.warn(
    "jumpcheck.models is renamed jumpcheck.formats; the old name goes in the next release",
    DeprecationWarning,
    stacklevel=2,
)

from .. import formats as _formats  # noqa: E402
from ..formats import *  # noqa: E402, F403

__all__ = list(_formats.__all__)

#: the submodules of jumpcheck.formats, reachable under the old name too
_SUBMODULES = ("_base", "_spec", "elastica", "fields", "sheet", "string", "tip")

for _name in _SUBMODULES:
    sys.modules[f"{__name__}.{_name}"] = importlib.import_module(f"jumpcheck.formats.{_name}")
    globals()[_name] = sys.modules[f"{__name__}.{_name}"]
del _name
