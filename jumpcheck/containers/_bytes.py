"""What the containers share below their registry: the leading bytes of HDF5 files and bounded
reads. (The registry, :mod:`jumpcheck.containers`, imports each container lazily; a container
imports from here, never from the registry, so that no import runs in a circle.)"""

from __future__ import annotations

from typing import BinaryIO

__all__ = ["HDF5_MAGIC", "read_stream"]

#: the leading bytes of every HDF5 file (netCDF-4 files included)
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


def read_stream(stream: BinaryIO, most: int) -> bytes:
    """At most ``most`` bytes of ``stream``, read a block at a time (never a buffer of ``most``
    bytes allocated up front: a limit may be far larger than memory)."""
    blocks, left = [], most
    while left > 0:
        block = stream.read(min(left, 1 << 20))
        if not block:
            break
        blocks.append(block)
        left -= len(block)
    return b"".join(blocks)
