"""Bounded memory for memory-mapped arrays: drop pages that have been consumed.

Pages of a file mapping that have been read stay resident (and count in the
process's RSS) until the kernel needs the memory. A single pass over a
several-GB record would therefore look like a several-GB process. After each
chunk of samples, :func:`release` tells the kernel that the rows before it are
no longer needed (``MADV_DONTNEED`` on a read-only file mapping only drops the
pages; reading them again would fetch them from the file).

This is the engine's concern, not a body's: the engine's chunk loop releases
the rows of a body's state it has evaluated (a body only computes), as the
scans of :mod:`jumpcheck._arrays` and :mod:`jumpcheck.invariance` release theirs.
"""

from __future__ import annotations

import dataclasses
import mmap
from typing import Any

import numpy as np

__all__ = ["release"]

_PAGE = mmap.PAGESIZE


def _mapping(arr: np.ndarray) -> np.memmap | None:
    base: np.ndarray | None = arr
    while isinstance(base, np.ndarray) and not isinstance(base, np.memmap):
        base = base.base
    if not isinstance(base, np.memmap) or getattr(base, "_mmap", None) is None:
        return None
    return base


def release(arr: Any, stop: int | None = None) -> None:
    """Drop the resident pages of ``arr``'s rows before ``stop`` (all rows if None).

    ``arr`` is an array, or a state (a dataclass of arrays, its sides nested
    dataclasses), whose every array is released. A no-op for arrays that are
    not views of a read-only memory map, and for layouts where rows are not
    contiguous bytes. A C-order array's first rows
    are one range of bytes; in a Fortran-order one (an NPZ member written from
    a transposed array) each column's first rows are a range of their own.
    """
    if dataclasses.is_dataclass(arr):
        for f in dataclasses.fields(arr):
            value = getattr(arr, f.name)
            if isinstance(value, np.ndarray) or dataclasses.is_dataclass(value):
                release(value, stop)
        return
    base = _mapping(arr)
    if base is None or not hasattr(mmap, "MADV_DONTNEED") or arr.shape[0] == 0:
        return
    mm = base._mmap  # type: ignore[attr-defined]  # numpy's stubs leave out memmap._mmap
    start = np.frombuffer(mm, dtype=np.uint8).__array_interface__["data"][0]
    lo = arr.__array_interface__["data"][0] - start
    n = arr.shape[0]
    rows = n if stop is None else min(stop, n)
    if arr.flags.c_contiguous:
        _drop(mm, lo, lo + rows * (arr.nbytes // n))
    elif arr.flags.f_contiguous:
        column = n * arr.itemsize
        for c in range(arr.size // n):
            _drop(mm, lo + c * column, lo + c * column + rows * arr.itemsize)


def _drop(mm: mmap.mmap, lo: int, hi: int) -> None:
    """madvise(DONTNEED) the whole pages inside the byte range [lo, hi) of a mapping."""
    first, last = -(-lo // _PAGE) * _PAGE, (hi // _PAGE) * _PAGE
    if last > first:
        mm.madvise(mmap.MADV_DONTNEED, first, last - first)
