"""HDF5 documents (h5py, ``jumpcheck[hdf5]``): the tree as groups and datasets (docs/reference/spec.md §6.1).

``plus/X`` is dataset ``X`` in group ``plus``; strings, booleans and integers
may be 0-d datasets or attributes of their group. Files in other layouts are
read through a mapping of roles to names, or as H5MD (see :mod:`._layout`);
netCDF-4 files are HDF5 files, and their dimension names (dimension scales)
are read as such.

Large datasets never have to fit in memory: a contiguous, uncompressed
dataset is memory-mapped where it lies in the file (``dataset.id.get_offset()``),
and a chunked or compressed one is streamed, a block of rows at a time, into
a memory-mapped temporary file (:func:`._spill.assemble`). External links are
not followed, virtual datasets and raw external storage (values in other
files) are refused, each group is visited once (a cycle, or a second link to
a group, is an error) and at most ``limits.objects`` links are followed.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ..limits import DEFAULT, Limits
from . import _layout
from ._layout import Array, Group, RoleMap
from ._spill import assemble

#: contiguous datasets at least this large are memory-mapped, not read
MMAP_MIN_BYTES = 1 << 20
#: bytes per block when a chunked or compressed dataset is streamed
BLOCK_BYTES = 1 << 23
#: the NAME of a netCDF-4 dimension that is not a variable (a placeholder dataset)
_NETCDF_DIMENSION = b"This is a netCDF dimension but not a netCDF variable"


def _attrs(obj: Any, source: str, where: str | None) -> dict[str, Any]:
    out = {}
    for name in obj.attrs:
        try:
            out[name] = obj.attrs[name]
        except (OSError, TypeError, ValueError) as err:
            if name.startswith("_") or name in ("DIMENSION_LIST", "REFERENCE_LIST"):
                continue
            raise JumpcheckError(
                f"unreadable attribute {name!r}: {err}", source=source, field=where
            ) from None
    return out


def _is_placeholder(dset: Any) -> bool:
    """A netCDF-4 dimension without a coordinate variable (an empty dimension scale)."""
    name = dset.attrs.get("NAME") if "NAME" in dset.attrs else None
    return isinstance(name, bytes) and name.startswith(_NETCDF_DIMENSION)


def _dims(dset: Any) -> tuple[str, ...] | None:
    """The dimension names: each axis's label, else its (first) dimension scale's name."""
    names = []
    try:
        for axis in dset.dims:
            label = axis.label
            if not label and len(axis):
                label = (axis[0].name or "").rsplit("/", 1)[-1]  # an anonymous scale has no name
            if not label:
                return None
            names.append(label)
    except (OSError, RuntimeError, ValueError, KeyError, TypeError):
        return None
    return tuple(names) if names else None


def _mappable(dset: Any, path: str) -> int | None:
    """The file offset of a dataset's bytes when it can be memory-mapped there, else None."""
    if not path or dset.chunks is not None or dset.compression is not None or dset.is_virtual:
        return None
    if dset.external or dset.nbytes < MMAP_MIN_BYTES or dset.dtype.kind not in "biuf":
        return None
    offset = dset.id.get_offset()
    if offset is None or offset + dset.nbytes > os.path.getsize(path):
        return None  # never written (only its fill value), or a truncated file
    return int(offset)


def _blocks(dset: Any) -> Iterator[np.ndarray]:
    """Consecutive blocks of rows, each about BLOCK_BYTES (whole chunks along the first axis)."""
    rows = dset.shape[0]
    row_bytes = max(dset.nbytes // max(rows, 1), 1)
    step = max(BLOCK_BYTES // row_bytes, 1)
    if dset.chunks:
        step = max(step // dset.chunks[0], 1) * dset.chunks[0]
    for start in range(0, rows, step):
        yield dset[start : start + step]


def _reader(dset: Any, path: str) -> Callable[[], Any]:
    def read() -> Any:
        import h5py

        if h5py.check_string_dtype(dset.dtype) is not None:
            value = dset.asstr()[()]
            return value if isinstance(value, str) else [str(v) for v in np.asarray(value).reshape(-1)]
        offset = _mappable(dset, path)
        if offset is not None:
            return np.memmap(path, dtype=dset.dtype, mode="r", offset=offset, shape=dset.shape)
        if dset.ndim == 0 or dset.nbytes < MMAP_MIN_BYTES:
            return np.asarray(dset[()])
        return assemble(_blocks(dset), dset.shape, dset.dtype)

    return read


def _array(dset: Any, path: str, source: str, where: str) -> Array:
    import h5py

    dtype = np.dtype("U") if h5py.check_string_dtype(dset.dtype) is not None else dset.dtype
    scales = ("DIMENSION_LIST", "REFERENCE_LIST")
    attrs = {k: v for k, v in _attrs(dset, source, where).items() if k not in scales}
    in_place = _mappable(dset, path) is not None
    return Array(tuple(dset.shape), dtype, _reader(dset, path), _dims(dset), attrs, in_place)


class _Walk:
    """One visit of a file's objects: each group at most once (a second link to one is refused,
    so that groups linking the next one twice cannot cost 2^depth), a cycle refused, at most
    ``limits.objects`` links followed, and only data inside the file (see :func:`_refuse`)."""

    def __init__(self, path: str, source: str, limits: Limits) -> None:
        self.path, self.source, self.limits = path, source, limits
        self.groups: dict[int, str] = {}
        self.count = 0

    def group(self, group: Any, ancestors: frozenset[int], prefix: str) -> Group:
        import h5py

        if len(ancestors) > _layout.MAX_DEPTH:
            raise JumpcheckError(
                f"groups nested deeper than {_layout.MAX_DEPTH}", source=self.source, field=prefix
            )
        key = hash(group.id)
        self.groups[key] = prefix.rstrip(".") or "/"
        ancestors = ancestors | {key}
        members: dict[str, Array | Group] = {}
        for name in group:
            where = f"{prefix}{name}"
            self.count += 1
            if self.count > self.limits.objects:
                raise JumpcheckError(
                    f"more than limits.objects = {self.limits.objects} groups, arrays and links",
                    source=self.source,
                    field=where,
                )
            link = group.get(name, getlink=True)
            if isinstance(link, h5py.ExternalLink):
                raise JumpcheckError(
                    "an external link (to another file) is not followed", source=self.source, field=where
                )
            obj = group.get(name)
            if obj is None:
                raise JumpcheckError("a link to nothing", source=self.source, field=where)
            if isinstance(obj, h5py.Group):
                other = hash(obj.id)
                if other in ancestors:
                    raise JumpcheckError("a group that contains itself", source=self.source, field=where)
                if other in self.groups:
                    raise JumpcheckError(
                        f"a second link to the group {self.groups[other]} (each group is read once)",
                        source=self.source,
                        field=where,
                    )
                members[name] = self.group(obj, ancestors, where + ".")
            elif isinstance(obj, h5py.Dataset):
                _refuse(obj, self.source, where)
                if not _is_placeholder(obj):
                    members[name] = _array(obj, self.path, self.source, where)
        return Group(members, _attrs(group, self.source, prefix.rstrip(".") or None))


def _refuse(dset: Any, source: str, where: str) -> None:
    """Only a dataset's own bytes in this file are read: raw external storage and virtual
    datasets (whose values come from other files) are refused, whatever is read of them."""
    if dset.is_virtual:
        raise JumpcheckError(
            "a virtual dataset (its values come from other files) is not read", source=source, field=where
        )
    if dset.external:
        raise JumpcheckError(
            "a dataset stored in another file (raw external storage) is not read", source=source, field=where
        )


#: the signature of an HDF5 global heap collection (where variable-length strings lie)
_HEAP = b"GCOL"
#: bytes read at a time when the file is scanned for its global heaps
_SCAN_BYTES = 1 << 24


def _looping_heap(collection: bytes) -> bool:
    """Whether HDF5 would loop forever decoding this global heap collection: it steps from
    object to object by each one's declared size, so a free-space object of size 0 (or a size
    that wraps the pointer round) never reaches the end (HDF5 1.14's H5HG deserializer)."""
    at, end = 16, len(collection)
    while at < end and at + 16 <= end:
        index = int.from_bytes(collection[at : at + 2], "little")
        size = int.from_bytes(collection[at + 8 : at + 16], "little")
        need = (16 + ((size + 7) & ~7)) % (1 << 64) if index else size
        if need == 0 or need >= 1 << 63:
            return True
        at += need
    return False


def check_heaps(target: str | io.BytesIO, source: str) -> None:
    """Refuse a file with a global heap collection HDF5 could not decode without looping
    forever (a damaged file), before h5py reads any variable-length string (see
    :func:`_looping_heap`). The file is scanned a block at a time for the collections'
    signature; a collection's header must be plausible (version 1, its size within the file)
    for it to be decoded, as HDF5 would."""
    handle = io.BytesIO(target.getvalue()) if isinstance(target, io.BytesIO) else open(target, "rb")
    with handle:
        total = handle.seek(0, io.SEEK_END)
        handle.seek(0)
        start, tail = 0, b""
        while block := handle.read(_SCAN_BYTES):
            data = tail + block
            found = data.find(_HEAP)
            while found >= 0:
                at = start - len(tail) + found
                here = handle.tell()
                handle.seek(at)
                header = handle.read(16)
                size = int.from_bytes(header[8:16], "little") if len(header) == 16 else 0
                if header[4:5] == b"\x01" and 16 < size <= total - at and size <= 1 << 30:
                    handle.seek(at)
                    if _looping_heap(handle.read(size)):
                        raise JumpcheckError(
                            f"a damaged global heap at byte {at} (HDF5 would loop "
                            "forever reading its strings)",
                            source=source,
                        )
                handle.seek(here)
                found = data.find(_HEAP, found + 1)
            start += len(block)
            tail = data[-(len(_HEAP) - 1) :]


def _view(handle: Any, path: str, source: str, limits: Limits = DEFAULT) -> Group:
    """The view of an open file (its root group): see :class:`_Walk`."""
    return _Walk(path, source, limits).group(handle["/"], frozenset(), "")


def check(target: str | io.BytesIO, source: str, limits: Limits = DEFAULT) -> None:
    """Apply this module's reading policy to an HDF5 file (a path or a file object) without
    reading any data: netCDF-4 files are checked so before xarray opens them."""
    import h5py

    try:
        check_heaps(target, source)
        with h5py.File(target, "r") as handle:
            _view(handle, "", source, limits)
    except JumpcheckError:
        raise
    except (OSError, ValueError, KeyError, RuntimeError, TypeError) as err:
        raise JumpcheckError(f"not a readable HDF5 file: {err}", source=source) from None
    except Exception as err:  # a library's, of a damaged file
        if not _layout.library_error(err):
            raise
        raise JumpcheckError(f"not a readable HDF5 file: {_layout.failure(err)}", source=source) from None


def _read(
    target: str | io.BytesIO,
    path: str,
    source: str,
    roles: RoleMap | None,
    group: str | None,
    limits: Limits,
    names: _layout.Names | None,
) -> dict[str, Any]:
    import h5py

    try:
        check_heaps(target, source)
        with h5py.File(target, "r") as handle:
            return _layout.tree(_view(handle, path, source, limits), source, roles, group, limits, names)
    except JumpcheckError:
        raise
    except (OSError, ValueError, KeyError, RuntimeError, TypeError) as err:
        raise JumpcheckError(f"not a readable HDF5 file: {err}", source=source) from None
    except Exception as err:  # a library's, of a damaged file
        if not _layout.library_error(err):
            raise
        raise JumpcheckError(f"not a readable HDF5 file: {_layout.failure(err)}", source=source) from None


def read(
    path: str,
    source: str,
    limits: Limits = DEFAULT,
    *,
    group: str | None = None,
    roles: RoleMap | None = None,
    names: _layout.Names | None = None,
) -> dict[str, Any]:
    """Read the HDF5 file at ``path`` (its group ``group``, with the mappings ``roles``; ``names``
    checks a native document's names before anything is read)."""
    return _read(path, path, source, roles, group, limits, names)


def loads(
    data: bytes,
    source: str,
    limits: Limits = DEFAULT,
    *,
    group: str | None = None,
    roles: RoleMap | None = None,
    names: _layout.Names | None = None,
) -> dict[str, Any]:
    """Read an HDF5 file held in memory (standard input)."""
    return _read(io.BytesIO(data), "", source, roles, group, limits, names)


def _store(group: Any, tree: dict[str, Any], where: str = "") -> None:
    import h5py

    for key, value in tree.items():
        name = f"{where}{key}"
        if isinstance(value, dict):
            _store(group.create_group(key, track_order=True), value, name + "/")
            continue
        if value is None:
            continue
        arr = np.asarray(value)
        if arr.dtype.kind in "US":
            data = arr.item() if arr.ndim == 0 else arr.astype(object)
            group.create_dataset(key, data=data, dtype=h5py.string_dtype())
        elif arr.dtype.kind in "biuf":
            group.create_dataset(key, data=arr)
        else:
            raise JumpcheckError(
                f"cannot be written to HDF5 (dtype {arr.dtype})", field=name.replace("/", ".")
            )


def dumps(tree: dict[str, Any]) -> bytes:
    """A tree as an HDF5 file: dicts as groups (that keep the order of their entries), every
    other value a dataset (strings as variable-length UTF-8 strings, booleans as HDF5's enum of
    FALSE and TRUE)."""
    import h5py

    buffer = io.BytesIO()
    with h5py.File(buffer, "w", track_order=True) as handle:
        _store(handle, tree)
    return buffer.getvalue()


__all__ = [
    "BLOCK_BYTES",
    "MMAP_MIN_BYTES",
    "check",
    "check_heaps",
    "dumps",
    "loads",
    "read",
]
