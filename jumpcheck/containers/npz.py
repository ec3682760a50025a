"""NPZ documents: the tree flattened with ``/`` into the members of a zip of ``.npy`` arrays
(docs/reference/spec.md §6.1: ``plus/X``, ``jump/s0_dot``; ``body`` and ``kind`` as 0-d strings).

Pickled (object) arrays are never read. Every member is checked before any of
its data is: the zip entries (no encryption, a supported compression method, no
name twice, the sizes they inflate to within ``limits.inflated_bytes`` in all,
see :class:`~jumpcheck.limits.Limits`), the document's names (an unknown
member refused before it is read), then each member's ``.npy``
header, whose declared shape must account for exactly the bytes the member
holds. Large stored members are memory-mapped (see MMAP_MIN_BYTES) once their
CRC-32 is verified; the others are streamed and, when large, spilled to a
memory-mapped temporary file (:mod:`._spill`): a record larger than memory is
read as it is checked, chunk by chunk.
"""

from __future__ import annotations

import io
import os
import struct
import tokenize
import zipfile
import zlib
from collections.abc import Iterator
from typing import IO, TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import JumpcheckError
from ..limits import DEFAULT, Limits
from ._spill import assemble

if TYPE_CHECKING:
    from ._layout import Names

#: the leading bytes of a bare .npy file
NPY_MAGIC = b"\x93NUMPY"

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
        if parents and leaf == "":  # the member of an empty group (EMPTY_GROUP): the group is all
            continue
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


def _header(stream: IO[bytes]) -> tuple[tuple[int, ...], bool, np.dtype[Any]]:
    """``(shape, fortran_order, dtype)`` of the ``.npy`` header at the stream's position."""
    version = np.lib.format.read_magic(stream)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(stream)
    if version == (2, 0):
        return np.lib.format.read_array_header_2_0(stream)
    raise ValueError(f"unsupported .npy format version {version[0]}.{version[1]}")


class _Bad(Exception):
    """A member that cannot be read; the message says why."""


#: zip compression methods the standard library inflates (stored, deflate, bzip2, lzma)
_METHODS = {zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED, zipfile.ZIP_BZIP2, zipfile.ZIP_LZMA}
#: zip flag bits: encrypted, "compressed patched data"
_ENCRYPTED, _PATCHED = 0x1, 0x20
#: what zipfile raises for an archive it cannot read
_ARCHIVE_ERRORS = (
    zipfile.BadZipFile,
    zlib.error,
    OSError,
    EOFError,
    ValueError,
    # encrypted members and compression methods zipfile lacks raise RuntimeError (or a subclass)
    RuntimeError,
)
#: bytes per block when data is streamed (inflated, checksummed)
_BLOCK_BYTES = 1 << 24


def _check_entry(info: zipfile.ZipInfo, limits: Limits) -> None:
    if info.flag_bits & _ENCRYPTED:
        raise _Bad("the member is encrypted")
    if info.flag_bits & _PATCHED:
        raise _Bad("the member is compressed patched data (not supported)")
    if info.compress_type not in _METHODS:
        raise _Bad(f"compression method {info.compress_type} is not supported (use stored or deflated)")
    if info.compress_type != zipfile.ZIP_STORED and info.file_size > limits.inflated_bytes:
        raise _Bad(
            f"inflates to {info.file_size} bytes, more than limits.inflated_bytes = {limits.inflated_bytes}"
        )


def _declared(shape: tuple[int, ...], dtype: np.dtype[Any], info: zipfile.ZipInfo, header_bytes: int) -> int:
    """The data bytes the header declares, which must be what the member holds."""
    if dtype.hasobject:
        raise _Bad("object (pickled) arrays are not accepted")
    if dtype.kind not in "biufcUSV":
        raise _Bad(f"arrays of dtype {dtype} are not accepted")
    count = 1
    for extent in shape:
        count *= int(extent)  # Python integers: a huge declared shape cannot overflow
    nbytes = count * dtype.itemsize
    held = info.file_size - header_bytes
    if nbytes != held:
        shown = "×".join(map(str, shape)) or "()"
        raise _Bad(
            f"its header declares shape {shown} of {dtype} ({nbytes} bytes), but it holds {held} bytes"
        )
    return nbytes


def _data_offset(handle: IO[bytes], info: zipfile.ZipInfo) -> int:
    """Where a stored member's bytes begin in the file (after its local header)."""
    handle.seek(info.header_offset)
    local = handle.read(30)
    if len(local) < 30 or local[:4] != b"PK\x03\x04":
        raise _Bad("its local header is damaged")
    name_length, extra_length = struct.unpack("<HH", local[26:30])
    return info.header_offset + 30 + int(name_length) + int(extra_length)


def _crc(handle: IO[bytes], start: int, size: int) -> int:
    """CRC-32 of ``size`` bytes of the file from ``start``, read a block at a time."""
    handle.seek(start)
    crc, left = 0, size
    while left:
        block = handle.read(min(left, _BLOCK_BYTES))
        if not block:
            raise _Bad("the file ends inside the member")
        crc = zlib.crc32(block, crc)
        left -= len(block)
    return crc


def _memory_map(handle: IO[bytes], path: str, info: zipfile.ZipInfo) -> np.ndarray:
    """A read-only memory map of a large stored member, its CRC checked first (streamed)."""
    start = _data_offset(handle, info)
    if _crc(handle, start, info.file_size) != info.CRC:
        raise _Bad("the member's data does not match its CRC-32 (the file is damaged)")
    handle.seek(start)
    shape, fortran, dtype = _header(handle)
    header_bytes = handle.tell() - start
    _declared(shape, dtype, info, header_bytes)
    order: Literal["F", "C"] = "F" if fortran else "C"
    return np.memmap(path, dtype=dtype, mode="r", offset=start + header_bytes, shape=shape, order=order)


def _blocks(stream: IO[bytes], nbytes: int, itemsize: int) -> Iterator[bytes]:
    left = nbytes
    step = max(itemsize, _BLOCK_BYTES // itemsize * itemsize)
    while left:
        block = stream.read(min(left, step))
        if not block:
            raise _Bad(f"the data ends after {nbytes - left} of {nbytes} bytes")
        left -= len(block)
        yield block


def _streamed(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """A member read (and inflated) a block at a time: in memory when small, else spilled to a
    memory-mapped temporary file (bounded memory for deflated and Fortran-order members)."""
    with archive.open(info) as stream:
        shape, fortran, dtype = _header(stream)
        nbytes = _declared(shape, dtype, info, stream.tell())
        raw = (np.frombuffer(b, dtype=np.uint8) for b in _blocks(stream, nbytes, dtype.itemsize))
        data = assemble(raw, (nbytes,), np.dtype(np.uint8)).view(dtype)
        if stream.read(1):
            raise _Bad("more data than its header declares")
    if fortran:  # the bytes of an F-order array are its transpose in C order
        return data.reshape(shape[::-1]).T
    return data.reshape(shape)


def _member(
    handle: IO[bytes], archive: zipfile.ZipFile, info: zipfile.ZipInfo, path: str, limits: Limits
) -> np.ndarray:
    _check_entry(info, limits)
    if path and info.compress_type == zipfile.ZIP_STORED and info.file_size >= MMAP_MIN_BYTES:
        return _memory_map(handle, path, info)
    return _streamed(archive, info)


def _inflated(info: zipfile.ZipInfo, path: str) -> int:
    """The bytes reading a member costs in memory or spill files (none when it is mapped)."""
    return 0 if _mapped(info, path) else info.file_size


def _mapped(info: zipfile.ZipInfo, path: str) -> bool:
    return bool(path) and info.compress_type == zipfile.ZIP_STORED and info.file_size >= MMAP_MIN_BYTES


def _entries(archive: zipfile.ZipFile, path: str, source: str, limits: Limits) -> list[zipfile.ZipInfo]:
    """The archive's members, checked from the central directory before any is read: ``.npy``
    members, each name once (the last of two would win silently), every entry readable, and
    the bytes they inflate to within ``limits.inflated_bytes`` in all."""
    infos = archive.infolist()
    seen: set[str] = set()
    total = 0
    for info in infos:
        name = info.filename.removesuffix(".npy")
        field = name.replace("/", ".")
        if not info.filename.endswith(".npy"):
            raise JumpcheckError("not a .npy array member", source=source, field=field)
        if name in seen:
            message = "two members have this name (which would be read?)"
            raise JumpcheckError(message, source=source, field=field)
        seen.add(name)
        try:
            _check_entry(info, limits)
        except _Bad as err:
            raise JumpcheckError(str(err), source=source, field=field) from None
        total += _inflated(info, path)
        if total > limits.inflated_bytes:
            raise JumpcheckError(
                f"the members inflate to {total} bytes or more in all, more than limits.inflated_bytes = "
                f"{limits.inflated_bytes} (one budget per document)",
                source=source,
                field=field,
            )
    return infos


def _read_member(
    handle: IO[bytes], archive: zipfile.ZipFile, info: zipfile.ZipInfo, path: str, source: str, limits: Limits
) -> np.ndarray:
    field = info.filename.removesuffix(".npy").replace("/", ".")
    try:
        return _member(handle, archive, info, path, limits)
    except JumpcheckError:
        raise
    except _Bad as err:
        raise JumpcheckError(str(err), source=source, field=field) from None
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError) as err:
        raise JumpcheckError(f"corrupt member: {_reason(err)}", source=source, field=field) from None
    except RuntimeError as err:  # what zipfile raises for what it cannot read (an unknown method too)
        message = f"unreadable member: {_reason(err)}"
        raise JumpcheckError(message, source=source, field=field) from None
    except (ValueError, SyntaxError, TypeError, tokenize.TokenError) as err:  # a damaged .npy header
        message = f"unreadable .npy header: {_reason(err)}"
        raise JumpcheckError(message, source=source, field=field) from None


#: members read before the others to check the names (``body``, ``kind``), when at most this large
_NAMING_BYTES = 1 << 16


def _members(
    handle: IO[bytes], path: str, source: str, limits: Limits, names: Names | None = None
) -> Iterator[tuple[str, np.ndarray]]:
    with zipfile.ZipFile(handle) as archive:
        infos = _entries(archive, path, source, limits)
        if names is not None:
            _check_names(handle, archive, infos, path, source, limits, names)
        for info in infos:
            name = info.filename.removesuffix(".npy")
            yield name, _read_member(handle, archive, info, path, source, limits)


def _check_names(
    handle: IO[bytes],
    archive: zipfile.ZipFile,
    infos: list[zipfile.ZipInfo],
    path: str,
    source: str,
    limits: Limits,
    names: Names,
) -> None:
    """``names`` on the document's names (arrays as None, the small ``body`` and ``kind`` read)."""
    flat: dict[str, Any] = {}
    for info in infos:
        name = info.filename.removesuffix(".npy")
        value = None
        if name in ("body", "kind") and info.file_size <= _NAMING_BYTES:
            value = _npz_value(_read_member(handle, archive, info, path, source, limits))
            value = value if isinstance(value, str) else None
        flat[name] = value
    try:
        names(_unflatten(flat, source))
    except JumpcheckError as err:
        raise err.with_source(source) from None


def _reason(err: Exception) -> str:
    """An exception's message on one line, short (it may quote file contents)."""
    text = " ".join(str(err).split()) or type(err).__name__
    return text if len(text) <= 120 else text[:117] + "..."


def _tree(
    handle: IO[bytes], path: str, source: str, limits: Limits, names: Names | None = None
) -> dict[str, Any]:
    head = handle.read(len(NPY_MAGIC))
    handle.seek(0)
    if head == NPY_MAGIC:
        raise JumpcheckError("a single .npy array, not an NPZ archive of a document's fields", source=source)
    try:
        members = {name: _npz_value(value) for name, value in _members(handle, path, source, limits, names)}
    except JumpcheckError:
        raise
    except _ARCHIVE_ERRORS as err:
        raise JumpcheckError(f"not a readable NPZ file: {_reason(err)}", source=source) from None
    return _unflatten(members, source)


def read(path: str, source: str, limits: Limits = DEFAULT, *, names: Names | None = None) -> dict[str, Any]:
    """Read the NPZ archive at ``path``; large stored members are memory-mapped (after their
    CRC is checked), others streamed, so a record larger than memory is read as it is checked.
    ``names`` checks the document's names before any other member is read."""
    with open(path, "rb") as handle:
        return _tree(handle, path, source, limits, names)


def loads(
    data: bytes, source: str, limits: Limits = DEFAULT, *, names: Names | None = None
) -> dict[str, Any]:
    """Read an NPZ archive held in memory (standard input)."""
    return _tree(io.BytesIO(data), "", source, limits, names)


def read_arrays(path: str | os.PathLike[str], limits: Limits = DEFAULT) -> dict[str, np.ndarray]:
    """The members of any NPZ file (not a document: a simulator's saved states), by their names,
    read as documents are (no pickles, each name once, within ``limits``)."""
    source = os.fspath(path)
    with open(source, "rb") as handle:
        head = handle.read(len(NPY_MAGIC))
        handle.seek(0)
        if head == NPY_MAGIC:
            raise JumpcheckError("a single .npy array, not an NPZ archive", source=source)
        try:
            return dict(_members(handle, source, source, limits))
        except JumpcheckError:
            raise
        except _ARCHIVE_ERRORS as err:
            raise JumpcheckError(f"not a readable NPZ file: {_reason(err)}", source=source) from None


def _flatten(tree: dict[str, Any], prefix: str = "") -> Iterator[tuple[str, np.ndarray]]:
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and not value:
            # a zip has no empty folders: an empty group (``"params": {}`` of a document whose
            # sides give their own mu) is the member ``params/.npy``, read back as the group alone
            yield name + "/", EMPTY_GROUP
        elif isinstance(value, dict):
            yield from _flatten(value, name + "/")
        else:
            yield name, np.asarray(value)


#: the member that stands for an empty group
EMPTY_GROUP = np.zeros(0)


def dumps(tree: dict[str, Any], compressed: bool = False) -> bytes:
    """A tree as an NPZ archive with ``/``-separated member names (docs/reference/spec.md §6.1)."""
    buffer = io.BytesIO()
    members: dict[str, Any] = dict(_flatten(tree))
    (np.savez_compressed if compressed else np.savez)(buffer, **members)
    return buffer.getvalue()


__all__ = [
    "MMAP_MIN_BYTES",
    "NPY_MAGIC",
    "dumps",
    "loads",
    "read",
    "read_arrays",
]
