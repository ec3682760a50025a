"""Field extraction: one-sided limits with uncertainties from raw fields (SPEC §6.2).

>>> from jumpcheck.documents import load
>>> from jumpcheck.extract import Settings, extract
>>> result = extract(load("fields.npz"), Settings(window=20, gap=4))   # doctest: +SKIP
>>> result.tree["plus"]["uncertainty"]["X_s"]                           # doctest: +SKIP

``result.tree`` is a jump-state tree (kind "jump") whose sides carry an
``uncertainty`` block, ready for :func:`jumpcheck.documents.parse`;
``result.info`` records the settings, the frames used and skipped, and the track.
"""

from ._diagnose import diagnose
from ._extract import DEFAULTS, Extraction, Settings, extract, parse_frames, promised_order
from ._recipes import RECIPES
from ._record import record_mean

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
