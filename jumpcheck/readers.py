"""The only module that reads files: JSON, NPZ and standard input -> a plain tree.

A tree is nested dicts whose leaves are JSON values or numpy arrays (NPZ
members). Every failure is a :class:`~jumpcheck.errors.JumpcheckError`
naming the file. NPZ files are always read with ``allow_pickle=False``.
"""

from __future__ import annotations

import json
import os
import struct
import sys
import zipfile
from typing import Any

import numpy as np

from .errors import JumpcheckError

STDIN = "-"
#: uncompressed NPZ members at least this large are memory-mapped, not read
MMAP_MIN_BYTES = 1 << 20
JSON_SUFFIXES = (".json",)
NPZ_SUFFIXES = (".npz",)


def read_tree(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read ``path`` (``-`` for JSON on standard input) into a tree."""
    source = os.fspath(path)
    if source == STDIN:
        return parse_json(sys.stdin.buffer.read(), source)
    if os.path.isdir(source):
        raise JumpcheckError("is a directory, not a file", source=source)
    try:
        with open(source, "rb") as handle:
            if source.lower().endswith(NPZ_SUFFIXES) or handle.read(4) == b"PK\x03\x04":
                data = None
            else:
                handle.seek(0)
                data = handle.read()
    except FileNotFoundError:
        raise JumpcheckError("no such file", source=source) from None
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=source) from None
    return read_npz(source, source) if data is None else parse_json(data, source)


def parse_json(data: bytes, source: str) -> dict[str, Any]:
    """Parse a JSON document; the top level must be an object."""
    import orjson

    try:
        tree = orjson.loads(data)
    except orjson.JSONDecodeError as err:
        if "depth" in str(err) or "recursion" in str(err):
            raise JumpcheckError("not valid JSON: nested too deeply", source=source) from None
        tree = _parse_json_slowly(data, source)
    if not isinstance(tree, dict):
        kind = {list: "an array", str: "a string"}.get(type(tree), type(tree).__name__)
        raise JumpcheckError(f"the top level must be a JSON object, not {kind}", source=source)
    return tree


def _parse_json_slowly(data: bytes, source: str) -> Any:
    """The standard parser: it accepts NaN and Infinity (rejected later with their field)."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise JumpcheckError(f"not UTF-8 text (byte {err.start})", source=source) from None
    if not text.strip():
        raise JumpcheckError("empty file", source=source)
    try:
        return json.loads(text)
    except RecursionError:
        raise JumpcheckError("not valid JSON: nested too deeply", source=source) from None
    except json.JSONDecodeError as err:
        raise JumpcheckError(
            f"not valid JSON: {err.msg} at line {err.lineno} column {err.colno}", source=source
        ) from None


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


def _memory_map(handle, path: str, info: zipfile.ZipInfo) -> np.ndarray | None:
    """A read-only memory map of an uncompressed ``.npy`` member (None if it cannot be)."""
    if info.compress_type != zipfile.ZIP_STORED or info.file_size < MMAP_MIN_BYTES:
        return None
    handle.seek(info.header_offset)
    local = handle.read(30)
    if len(local) < 30 or local[:4] != b"PK\x03\x04":
        return None
    name_length, extra_length = struct.unpack("<HH", local[26:30])
    handle.seek(info.header_offset + 30 + name_length + extra_length)
    version = np.lib.format.read_magic(handle)
    if version == (1, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
    elif version == (2, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
    else:
        return None
    if dtype.hasobject:
        raise ValueError("Object arrays cannot be loaded when allow_pickle=False")
    order = "F" if fortran else "C"
    return np.memmap(path, dtype=dtype, mode="r", offset=handle.tell(), shape=shape, order=order)


def read_npz(path: str, source: str) -> dict[str, Any]:
    """Read an NPZ archive whose member names are ``/``-separated field paths.

    Large uncompressed members are memory-mapped (see MMAP_MIN_BYTES), so a
    record larger than memory is read as it is checked, chunk by chunk.
    """
    members: dict[str, Any] = {}
    try:
        with open(path, "rb") as handle, np.load(handle, allow_pickle=False) as archive:
            infos = {i.filename: i for i in archive.zip.infolist()}
            for name in archive.files:
                field = name.replace("/", ".")
                try:
                    info = infos.get(name + ".npy")
                    value = _memory_map(handle, path, info) if info is not None else None
                    if value is None:
                        value = archive[name]
                    if not isinstance(value, np.ndarray):
                        raise JumpcheckError("not a .npy array member", source=source, field=field)
                    members[name] = _npz_value(value)
                except ValueError as err:
                    if "allow_pickle" in str(err) or "Object arrays" in str(err):
                        raise JumpcheckError(
                            "object (pickled) arrays are not accepted", source=source, field=field
                        ) from None
                    raise JumpcheckError(f"unreadable array: {err}", source=source, field=field) from None
                except (zipfile.BadZipFile, OSError, EOFError) as err:
                    raise JumpcheckError(f"corrupt member: {err}", source=source, field=field) from None
    except JumpcheckError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as err:
        raise JumpcheckError(f"not a readable NPZ file: {err}", source=source) from None
    return _unflatten(members, source)
