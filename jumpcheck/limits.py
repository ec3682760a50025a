"""Limits on what an input file may make jumpcheck do: each is a clear error when exceeded.

Files checked in CI come from anywhere. A cap is checked before the work it
bounds (a declared array shape before anything is allocated, a file's size
before it is read), and each can be raised where a user could need more:
``[tool.jumpcheck.limits]`` in the configuration, or ``limits=`` in
:func:`jumpcheck.check`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from .errors import JumpcheckError


@dataclass(frozen=True)
class Limits:
    #: a JSON document is parsed in memory (about six times its size): larger ones are refused
    json_bytes: int = 256 << 20
    #: the longest text a file may hold anywhere (a name, a body, a key)
    string_chars: int = 4096
    #: how deep objects may nest in a JSON document (a jumpcheck document needs about five)
    json_depth: int = 64
    #: the most digits of an integer in a JSON document
    integer_digits: int = 40
    #: the bytes a document's arrays may inflate to, in all (memory and spill files): compressed
    #: or chunked members of NPZ, HDF5, Zarr and netCDF files (a text counts string_chars bytes)
    inflated_bytes: int = 4 << 30
    #: the most groups, arrays and links an HDF5 or netCDF file holds, or files a Zarr store
    objects: int = 10_000
    #: a configuration file (TOML)
    config_bytes: int = 1 << 20

    def with_values(self, values: dict[str, Any], *, field: str = "limits") -> Limits:
        """These limits with some replaced (positive integers), e.g. from the configuration."""
        known = {f.name for f in fields(self)}
        changes = {}
        for key, value in values.items():
            if key not in known:
                from .quantities import suggest

                raise JumpcheckError("unknown key" + suggest(key, known), field=f"{field}.{key}")
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise JumpcheckError(f"expected a positive integer, got {value!r}", field=f"{field}.{key}")
            changes[key] = value
        return replace(self, **changes)


DEFAULT = Limits()


def shown(text: str, limit: int = 60) -> str:
    """``repr(text)``, shortened to about ``limit`` characters (file contents in messages)."""
    text = repr(text)
    return text if len(text) <= limit else text[: limit - 5] + "…" + text[-3:]


__all__ = [
    "DEFAULT",
    "Limits",
    "shown",
]
