"""Built-in exact solutions (``jumpcheck sample NAME``), each a jump-state tree.

A sample knows its file format and the outcome ``jumpcheck validate`` must
give it (``expect``: an exit code), so that the shipped ``samples/`` and the
tests agree on what each one shows.
"""

from __future__ import annotations

from . import elastica, fields, sheet, sheet_fields, string, tip
from ._sample import Sample

SAMPLES: dict[str, Sample] = {
    s.name: s
    for s in (
        *string._samples(),
        *sheet._samples(),
        *elastica._samples(),
        *fields._samples(),
        *tip._samples(),
        *sheet_fields._samples(),
    )
}


def get(name: str) -> Sample:
    """The sample called ``name`` (KeyError if there is none)."""
    return SAMPLES[name]


__all__ = ["SAMPLES", "Sample", "get"]
