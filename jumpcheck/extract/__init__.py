"""Field extraction: one-sided limits with uncertainties from raw fields (docs/reference/spec.md §6.2).

>>> import jumpcheck
>>> result = jumpcheck.extract("fields.npz", {"window": 20, "gap": 4})   # doctest: +SKIP
>>> result.tree["plus"]["uncertainty"]["X_s"]                            # doctest: +SKIP
>>> jumpcheck.check(result.tree, expect={"P": 0, "E": 0})                # doctest: +SKIP

The package is itself callable: ``jumpcheck.extract(document, settings)`` is
:func:`extract`, which takes a path, a tree (nested dicts of arrays), an
``xarray.Dataset`` or a validated document, and settings as
:class:`Settings`, a dict of them, or None (the body's defaults).

``result.tree`` is a jump-state tree (kind "jump") whose sides carry an
``uncertainty`` block, ready for :func:`jumpcheck.check` or
:func:`jumpcheck.documents.parse`; ``result.info`` records the settings, the
frames used and skipped, and the track.
"""

from __future__ import annotations

import sys
from types import ModuleType
from typing import TYPE_CHECKING, Any

from ._diagnose import diagnose
from ._extract import DEFAULTS, Extraction, Settings, parse_frames, promised_order
from ._recipes import RECIPES
from ._record import record_mean

if TYPE_CHECKING:
    from .tip import TipExtraction


def extract(
    document: Any, settings: Any = None, *, mapping: Any = None, model: Any = None
) -> Extraction | TipExtraction:
    """The one-sided limits of a field document, with uncertainties.

    ``document``: a path (any container, ``FILE::/GROUP``), a tree, an xarray
    Dataset or a validated field document; ``settings``: :class:`Settings`, a
    dict of them (``{"window": 20, "frames": "44:302"}``) or None;
    ``mapping``: roles to names for files and Datasets in other layouts
    (``{"X": "position", "sigma": "tension"}``); ``model``: for field
    documents with body ``"model"``, a model file's path or a built-in
    model's name (or several), as for :func:`jumpcheck.check` (a document may
    name a built-in model without it). Bad input raises
    :class:`~jumpcheck.errors.JumpcheckError`.
    """
    from ..documents import extraction

    return extraction(document, settings, mapping, model=model)


class _CallablePackage(ModuleType):
    """``jumpcheck.extract`` is this package; calling it calls :func:`extract`."""

    def __call__(
        self, document: Any, settings: Any = None, *, mapping: Any = None, model: Any = None
    ) -> Extraction | TipExtraction:
        return extract(document, settings, mapping=mapping, model=model)


sys.modules[__name__].__class__ = _CallablePackage

__all__ = [
    "DEFAULTS",
    "RECIPES",
    "Extraction",
    "Settings",
    "diagnose",
    "extract",
    "parse_frames",
    "promised_order",
    "record_mean",
]
