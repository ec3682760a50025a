"""A built-in exact solution: how to build it, how it is shipped, what validate must say."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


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
