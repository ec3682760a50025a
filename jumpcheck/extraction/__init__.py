"""Field extraction: one-sided limits with uncertainties from raw fields (docs/reference/spec.md §6.2).

>>> import jumpcheck
>>> result = jumpcheck.extract("fields.npz", {"window": 20, "gap": 4})   # doctest: +SKIP
>>> result.tree["plus"]["uncertainty"]["X_s"]                            # doctest: +SKIP
>>> jumpcheck.check(result.tree, expect={"P": 0, "E": 0})                # doctest: +SKIP

The function :func:`jumpcheck.extract` (``jumpcheck.extract(document,
settings)``) takes a path, a tree (nested dicts of arrays), an
``xarray.Dataset`` or a validated document, and settings as :class:`Settings`,
a dict of them, or None (the body's defaults); this package works on
validated field documents and does not read files (:mod:`jumpcheck.documents`
reads them, and extracts field documents on the fly with it). The package
was ``jumpcheck.extract``, itself callable; that path still imports, with a
DeprecationWarning, for one release.

``result.tree`` is a jump-state tree (kind "jump") whose sides carry an
``uncertainty`` block, ready for :func:`jumpcheck.check` or
:func:`jumpcheck.documents.parse`; ``result.info`` records the settings, the
frames used and skipped, and the track.
"""

from __future__ import annotations

from ._diagnose import diagnose
from ._extract import DEFAULTS, Extraction, Settings, parse_frames, promised_order
from ._recipes import RECIPES
from ._record import record_mean

__all__ = [
    "DEFAULTS",
    "RECIPES",
    "Extraction",
    "Settings",
    "diagnose",
    "parse_frames",
    "promised_order",
    "record_mean",
]
