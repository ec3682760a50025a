"""Zarr documents (zarr, ``jumpcheck[zarr]``): a ``.zarr`` directory holding the tree as groups
and arrays (docs/reference/spec.md §6.1), in Zarr format 2 or 3.

``plus/X`` is array ``X`` in group ``plus``; strings (which Zarr 3 has no
stable array type for) are attributes of their group, and so may be
booleans and integers. Dimension names are Zarr 3's ``dimension_names`` or
xarray's ``_ARRAY_DIMENSIONS`` attribute (Zarr 2). Other layouts are read
through a mapping of roles to names (see :mod:`._layout`).

A Zarr store is a directory, not a byte stream: this container has ``read``
and ``write`` instead of ``loads`` and ``dumps`` (see
:mod:`jumpcheck.containers`). Arrays are read a block of whole chunks at a
time into a memory-mapped temporary file when large (:func:`._spill.assemble`),
so a record larger than memory is checked as it is for NPZ (chunks that were
never written read as the array's fill value, as Zarr defines). Only the
store's own regular files are read (:func:`check_store`).
"""

from __future__ import annotations

import logging
import os
import shutil
import stat
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ..limits import DEFAULT, Limits
from . import _layout
from ._layout import Array, Group, RoleMap
from ._spill import assemble

#: bytes per block when an array is streamed
BLOCK_BYTES = 1 << 23
#: arrays smaller than this are read whole
SMALL_BYTES = 1 << 20


def _dims(arr: Any) -> tuple[str, ...] | None:
    names = getattr(arr.metadata, "dimension_names", None)
    if names is None:
        names = arr.attrs.get("_ARRAY_DIMENSIONS")
    if not names or any(not isinstance(n, str) for n in names) or len(names) != arr.ndim:
        return None
    return tuple(names)


def _blocks(arr: Any) -> Iterator[np.ndarray]:
    rows = arr.shape[0]
    row_bytes = max(arr.nbytes // max(rows, 1), 1)
    chunk = arr.chunks[0] if arr.chunks else 1
    step = max(max(BLOCK_BYTES // row_bytes, 1) // chunk, 1) * chunk
    for start in range(0, rows, step):
        yield arr[start : start + step]


def _reader(arr: Any) -> Callable[[], Any]:
    def read() -> Any:
        if arr.dtype.kind in "UTO":
            value = arr[()]
            return str(value) if np.ndim(value) == 0 else [str(v) for v in np.asarray(value).reshape(-1)]
        if arr.ndim == 0 or arr.nbytes < SMALL_BYTES:
            return np.asarray(arr[()])
        return assemble(_blocks(arr), arr.shape, arr.dtype)

    return read


def _array(arr: Any) -> Array:
    dtype = np.dtype("U") if arr.dtype.kind in "UTO" else np.dtype(arr.dtype)
    return Array(tuple(arr.shape), dtype, _reader(arr), _dims(arr), dict(arr.attrs))


def _view(group: Any, source: str, prefix: str = "") -> Group:
    import zarr

    if prefix.count(".") > _layout.MAX_DEPTH:
        raise JumpcheckError(f"groups nested deeper than {_layout.MAX_DEPTH}", source=source, field=prefix)
    members: dict[str, Array | Group] = {}
    for name, node in group.members():
        where = f"{prefix}{name}"
        if isinstance(node, zarr.Group):
            members[name] = _view(node, source, where + ".")
        else:
            members[name] = _array(node)
    return Group(members, dict(group.attrs))


def check_store(path: str, source: str, limits: Limits = DEFAULT) -> None:
    """Only the store's own regular files are read: a symbolic link (which could point out of
    the store, or at an endless device), a FIFO (which blocks), a socket or a device anywhere
    inside it is refused before Zarr opens anything, and so is a store of more than
    ``limits.objects`` files and folders or nested deeper than :data:`._layout.MAX_DEPTH`."""
    count = 0
    folders = [(path, 0)]
    while folders:
        folder, depth = folders.pop()
        if depth > _layout.MAX_DEPTH:
            raise JumpcheckError(f"folders nested deeper than {_layout.MAX_DEPTH}", source=source)
        try:
            entries = list(os.scandir(folder))
        except OSError as err:
            raise JumpcheckError(f"cannot read the store: {err.strerror or err}", source=source) from None
        for entry in entries:
            count += 1
            where = os.path.relpath(entry.path, path)
            if count > limits.objects:
                raise JumpcheckError(
                    f"more than limits.objects = {limits.objects} files and folders", source=source
                )
            try:
                mode = entry.stat(follow_symlinks=False).st_mode
            except OSError as err:
                raise JumpcheckError(
                    f"cannot read {where!r} in the store: {err.strerror or err}", source=source
                ) from None
            if stat.S_ISLNK(mode):
                raise JumpcheckError(
                    f"{where!r} in the store is a symbolic link: only the store's own files are read",
                    source=source,
                )
            if stat.S_ISDIR(mode):
                folders.append((entry.path, depth + 1))
            elif not stat.S_ISREG(mode):
                raise JumpcheckError(
                    f"{where!r} in the store is not a regular file (a FIFO, a socket or a device)",
                    source=source,
                )


def open_root(path: str, source: str, limits: Limits = DEFAULT) -> Any:
    """The store's root group, read-only, after :func:`check_store` (the store's own listing,
    never its consolidated metadata, names the members: it cannot name paths outside)."""
    import zarr

    check_store(path, source, limits)
    _quiet_asyncio()
    store = zarr.storage.LocalStore(path, read_only=True)
    return zarr.open_group(store=store, mode="r", use_consolidated=False)


#: what asyncio reports of tasks left behind: their exceptions, or the tasks themselves when
#: they are collected still pending (at the interpreter's exit, after the one-line error)
_LEFT_BEHIND = ("exception was never retrieved", "was destroyed but it is pending")


class _ZarrTaskErrors(logging.Filter):
    """Drops asyncio's reports of Zarr's own tasks left behind: when one chunk fails, Zarr
    raises that error (which jumpcheck reports in one line) and leaves the other chunks' tasks
    unretrieved, or pending until they are collected; asyncio would print each, with its
    traceback."""

    def filter(self, record: logging.LogRecord) -> bool:
        head = str(record.msg).split("\n", 1)[0]
        if not any(what in head for what in _LEFT_BEHIND):  # a task's or a future's
            return True
        text = " ".join(str(a) for a in record.args or ()) + repr(getattr(record, "exc_info", None))
        task = record.__dict__.get("task") or ""
        mentioned = "zarr" in text or "zarr" in repr(task) or "zarr" in record.getMessage()
        return not (mentioned or _raised_in_zarr(record.exc_info))


def _raised_in_zarr(exc_info: Any) -> bool:
    """Whether an exception's traceback runs through Zarr's code (a gathered future's does,
    though its repr names only asyncio)."""
    tb = exc_info[2] if isinstance(exc_info, tuple) and len(exc_info) == 3 else None
    while tb is not None:
        if "zarr" in tb.tb_frame.f_code.co_filename:
            return True
        tb = tb.tb_next
    return False


_FILTER = _ZarrTaskErrors()


def _quiet_asyncio() -> None:
    logger = logging.getLogger("asyncio")
    if _FILTER not in logger.filters:
        logger.addFilter(_FILTER)
    if not getattr(sys.unraisablehook, "_jumpcheck_zarr", False):
        sys.unraisablehook = _unraisable(sys.unraisablehook)
    # a coroutine of Zarr's that a failed gather never started, collected later
    warnings.filterwarnings(
        "ignore", message=r"coroutine '.*concurrent_map.*' was never awaited", category=RuntimeWarning
    )


def _unraisable(previous: Callable[[Any], object]) -> Callable[[Any], None]:
    """``sys.unraisablehook`` without the reports of Zarr's own coroutines closed while still
    pending (collected after a chunk failed, or at the interpreter's exit: "Exception ignored
    in: <coroutine object concurrent_map...>"); every other report goes to ``previous``."""

    def hook(unraisable: Any) -> None:
        code = getattr(getattr(unraisable, "object", None), "cr_code", None)
        if code is not None and "zarr" in (code.co_filename or ""):
            return
        previous(unraisable)

    hook._jumpcheck_zarr = True  # type: ignore[attr-defined]
    return hook


def read(
    path: str,
    source: str,
    limits: Limits = DEFAULT,
    *,
    group: str | None = None,
    roles: RoleMap | None = None,
    names: _layout.Names | None = None,
) -> dict[str, Any]:
    """Read the Zarr store (a directory) at ``path``."""
    # (before the block below: catch_warnings restores the filters it found, and the arrays'
    # chunks are read, and Zarr's tasks of a failed one collected, after it)
    _quiet_asyncio()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            root = open_root(path, source, limits)
            return _layout.tree(_view(root, source), source, roles, group, limits, names)
    except JumpcheckError:
        raise
    except (OSError, ValueError, KeyError, TypeError, RuntimeError) as err:
        message = f"not a readable Zarr store: {type(err).__name__}: {err}"
        raise JumpcheckError(message, source=source) from None
    except Exception as err:  # a library's, of damaged metadata (ZeroDivisionError of chunks of 0...)
        if not _layout.library_error(err):
            raise
        raise JumpcheckError(f"not a readable Zarr store: {_layout.failure(err)}", source=source) from None


def _store(group: Any, tree: dict[str, Any], where: str = "") -> None:
    attrs: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{where}{key}"
        if isinstance(value, dict):
            _store(group.create_group(key), value, name + "/")
            continue
        if value is None:
            continue
        arr = np.asarray(value)
        if arr.dtype.kind in "US":
            attrs[key] = arr.item() if arr.ndim == 0 else [str(v) for v in arr.reshape(-1)]
        elif arr.dtype.kind in "biuf":
            out = group.create_array(key, shape=arr.shape, dtype=arr.dtype, chunks=_chunks(arr))
            out[...] = arr
        else:
            raise JumpcheckError(
                f"cannot be written to Zarr (dtype {arr.dtype})", field=name.replace("/", ".")
            )
    attrs[_layout.ORDER_ATTRIBUTE] = [key for key, value in tree.items() if value is not None]
    group.attrs.update(attrs)


def _chunks(arr: np.ndarray) -> tuple[int, ...]:
    """Chunks of about 4 MB of whole rows."""
    if arr.ndim == 0:
        return ()
    row_bytes = max(arr[:1].nbytes, 1)
    return (max(min(arr.shape[0], (1 << 22) // row_bytes), 1), *arr.shape[1:])


def write(tree: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Write a tree as a Zarr (format 3) store at ``path``, atomically: the store is made in a
    temporary folder beside it and renamed onto ``path`` (an existing store is replaced)."""
    import zarr

    target = Path(path)
    tmp = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"))
    try:
        _store(zarr.open_group(store=zarr.storage.LocalStore(tmp), mode="w", zarr_format=3), tree)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp's folder is private; a store is not
        if target.is_dir():
            old = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".old"))
            os.replace(target, old / target.name)
            os.replace(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


__all__ = [
    "BLOCK_BYTES",
    "SMALL_BYTES",
    "check_store",
    "open_root",
    "read",
    "write",
]
