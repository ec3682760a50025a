"""NPZ documents: the tree flattened with ``/`` into the members of a zip of ``.npy`` arrays
(SPEC §6.1: ``plus/X``, ``jump/s0_dot``; ``body`` and ``kind`` as 0-d strings).

Always read with ``allow_pickle=False``. Large stored members are
memory-mapped (see MMAP_MIN_BYTES), so a record larger than memory is read as
it is checked, chunk by chunk.
"""

from __future__ import annotations

import io
import struct
import zipfile
from collections.abc import Iterator
from typing import Any

import numpy as np

from ..errors import JumpcheckError

#: uncompressed NPZ members at least this large are memory-mapped, not read
MMAP_MIN_BYTES = 1 << 20


def _unflatten(members: dict[str, Any], source: str) -> dict[str, Any]:
    tree: dict[str, Any] = {}
    for key, value in members.items():
        node = tree
        *parents, leaf = key.split("/")
        for part in parents:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise JumpcheckError("is both an array and a group", source=source, field=part)
            node = child
        node[leaf] = value
    return tree


def _npz_value(arr: np.ndarray) -> Any:
    """0-d strings and booleans become Python values; everything else stays an array."""
    if arr.ndim == 0 and arr.dtype.kind in "USb":
        value = arr.item()
        return value.decode() if isinstance(value, bytes) else value
    if arr.ndim == 0 and arr.dtype.kind in "iu":
        return int(arr)
    return arr


def _header(stream) -> tuple[tuple[int, ...], bool, np.dtype]:
    """``(shape, fortran_order, dtype)`` of the ``.npy`` header at the stream's position."""
    version = np.lib.format.read_magic(stream)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(stream)
    if version == (2, 0):
        return np.lib.format.read_array_header_2_0(stream)
    raise ValueError(f"unsupported .npy format version {version}")


def _memory_map(handle, path: str, info: zipfile.ZipInfo) -> np.ndarray | None:
    """A read-only memory map of a large stored ``.npy`` member (None if it cannot be)."""
    if info.compress_type != zipfile.ZIP_STORED or info.file_size < MMAP_MIN_BYTES:
        return None
    handle.seek(info.header_offset)
    local = handle.read(30)
    if len(local) < 30 or local[:4] != b"PK\x03\x04":
        return None
    name_length, extra_length = struct.unpack("<HH", local[26:30])
    handle.seek(info.header_offset + 30 + name_length + extra_length)
    shape, fortran, dtype = _header(handle)
    if dtype.hasobject:
        raise _Pickled
    order = "F" if fortran else "C"
    return np.memmap(path, dtype=dtype, mode="r", offset=handle.tell(), shape=shape, order=order)


class _Pickled(Exception):
    """A member holds Python objects (pickled data)."""


def _array(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """A ``.npy`` member read into memory, its header checked before any data is read."""
    with archive.open(info) as stream:
        shape, fortran, dtype = _header(stream)
        if dtype.hasobject:
            raise _Pickled
        count = int(np.prod(shape, dtype=np.int64)) if shape else 1
        data = stream.read(count * dtype.itemsize)
    if len(data) != count * dtype.itemsize:
        raise ValueError(f"the data ends after {len(data)} of {count * dtype.itemsize} bytes")
    return np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")


def _members(handle, path: str, source: str) -> Iterator[tuple[str, np.ndarray]]:
    with zipfile.ZipFile(handle) as archive:
        for info in archive.infolist():
            name = info.filename.removesuffix(".npy")
            field = name.replace("/", ".")
            if not info.filename.endswith(".npy"):
                raise JumpcheckError("not a .npy array member", source=source, field=field)
            try:
                value = _memory_map(handle, path, info) if path else None
                yield name, value if value is not None else _array(archive, info)
            except _Pickled:
                raise JumpcheckError(
                    "object (pickled) arrays are not accepted", source=source, field=field
                ) from None
            except (ValueError, SyntaxError) as err:
                raise JumpcheckError(f"unreadable array: {err}", source=source, field=field) from None
            except (zipfile.BadZipFile, OSError, EOFError) as err:
                raise JumpcheckError(f"corrupt member: {err}", source=source, field=field) from None


def _tree(handle, path: str, source: str) -> dict[str, Any]:
    try:
        members = {name: _npz_value(value) for name, value in _members(handle, path, source)}
    except JumpcheckError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as err:
        raise JumpcheckError(f"not a readable NPZ file: {err}", source=source) from None
    return _unflatten(members, source)


def read(path: str, source: str) -> dict[str, Any]:
    """Read the NPZ archive at ``path``; large stored members are memory-mapped, so a record
    larger than memory is read as it is checked, chunk by chunk."""
    with open(path, "rb") as handle:
        return _tree(handle, path, source)


def loads(data: bytes, source: str) -> dict[str, Any]:
    """Read an NPZ archive held in memory (standard input)."""
    return _tree(io.BytesIO(data), "", source)


def _flatten(tree: dict[str, Any], prefix: str = "") -> Iterator[tuple[str, np.ndarray]]:
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flatten(value, name + "/")
        else:
            yield name, np.asarray(value)


def dumps(tree: dict[str, Any], compressed: bool = False) -> bytes:
    """A tree as an NPZ archive with ``/``-separated member names (SPEC §6.1)."""
    buffer = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buffer, **dict(_flatten(tree)))
    return buffer.getvalue()
