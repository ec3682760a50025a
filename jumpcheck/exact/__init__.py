"""Built-in exact solutions (``jumpcheck sample NAME``), each a jump-state tree.

A sample knows its file format and the outcome ``jumpcheck validate`` must
give it (``expect``: an exit code), so that the shipped ``samples/`` and the
tests agree on what each one shows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from . import elastica, fields, sheet, string


@dataclass(frozen=True)
class Sample:
    name: str
    description: str
    build: Callable[[], dict[str, Any]]
    #: file format of the shipped copy in samples/
    format: str = "json"
    #: exit code ``jumpcheck validate`` gives it
    expect: int = 0

    @property
    def filename(self) -> str:
        return f"{self.name}.{self.format}"


SAMPLES: dict[str, Sample] = {
    s.name: s
    for s in (*string._samples(), *sheet._samples(), *elastica._samples(), *fields._samples())
}


def get(name: str) -> Sample:
    """The sample called ``name`` (KeyError if there is none)."""
    return SAMPLES[name]


__all__ = ["SAMPLES", "Sample", "get"]
