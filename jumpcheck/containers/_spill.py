"""Arrays that cannot be memory-mapped where they are stored, spilled to a memory-mapped file.

A deflated NPZ member, a compressed or chunked HDF5 dataset or a Zarr array
has no bytes on disk that numpy could map. Read whole, a record of 10⁷ samples
takes gigabytes of memory. Instead its data is streamed, a block at a time,
into an anonymous temporary file, which is then memory-mapped: the engine
reads it chunk by chunk like a stored NPZ member, and pages it has consumed
are released (:mod:`jumpcheck._memory`). The file is unlinked at once (the
mapping keeps it alive), so nothing is left behind, even after a crash.

Only arrays of at least :data:`SPILL_MIN_BYTES` are spilled; smaller ones are
assembled in memory.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable

import numpy as np

#: arrays at least this large are spilled to a temporary file rather than held in memory
SPILL_MIN_BYTES = 1 << 24


def assemble(blocks: Iterable[np.ndarray], shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """An array of ``shape`` from ``blocks`` of consecutive rows (C order), in memory or spilled.

    ``blocks`` must hold exactly the array's rows, in order; a shortfall or an
    excess raises ValueError.
    """
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if nbytes < SPILL_MIN_BYTES:
        out = np.empty(shape, dtype=dtype)
        flat = out.reshape(-1)
        at = 0
        for block in blocks:
            values = np.asarray(block, dtype=dtype).reshape(-1)
            if at + values.size > flat.size:
                raise ValueError("more data than the declared shape holds")
            flat[at : at + values.size] = values
            at += values.size
        if at != flat.size:
            raise ValueError(f"the data ends after {at} of {flat.size} values")
        return out
    return _spill(blocks, shape, dtype, nbytes)


def _spill(blocks: Iterable[np.ndarray], shape: tuple[int, ...], dtype: np.dtype, nbytes: int) -> np.ndarray:
    fd, path = tempfile.mkstemp(prefix="jumpcheck-", suffix=".spill")
    try:
        os.unlink(path)  # the mapping keeps the data; nothing remains once the process ends
        written = 0
        with os.fdopen(fd, "wb", closefd=False) as handle:
            for block in blocks:
                data = np.ascontiguousarray(block, dtype=dtype).tobytes()
                if written + len(data) > nbytes:
                    raise ValueError("more data than the declared shape holds")
                handle.write(data)
                written += len(data)
        if written != nbytes:
            raise ValueError(f"the data ends after {written} of {nbytes} bytes")
        return np.memmap(os.fdopen(fd, "rb", closefd=False), dtype=dtype, mode="r", shape=shape)
    finally:
        os.close(fd)
