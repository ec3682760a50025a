"""netCDF documents and xarray Datasets (xarray, ``jumpcheck[xarray]``).

A ``.nc`` file (netCDF-4, or classic netCDF-3) is opened with xarray as a tree
of groups (``xarray.open_datatree``, times and fill values left undecoded): the
the spec's tree is group ``plus`` holding variable ``X``, with strings, booleans
and integers as attributes of their group; files in other layouts are read
through a mapping of roles to names, where the variables' dimension names
say which axis is ``time``, ``node`` and ``component`` (see :mod:`._layout`).

:func:`view` turns an in-memory ``xarray.Dataset`` or ``DataTree`` into the
same view, so that ``jumpcheck.check(dataset)`` reads it exactly as the file
it would be written to; in a Dataset, a variable named ``plus/X`` is ``X``
of group ``plus``.

Variables are read a block of rows at a time (xarray's lazy indexing, no
caching) into a memory-mapped temporary file when large. A netCDF-4 file is an
HDF5 file and is read by the HDF5 reading policy (:func:`.hdf5.check`) before
xarray opens it: what is refused as ``.h5`` is refused as ``.nc``.
"""

from __future__ import annotations

import importlib.util
import io
import json
import os
import tempfile
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ..limits import DEFAULT, Limits
from . import _layout
from ._layout import Array, Group, RoleMap
from ._spill import assemble

#: bytes per block when a variable is streamed
BLOCK_BYTES = 1 << 23
SMALL_BYTES = 1 << 20
_OPEN = {"decode_times": False, "decode_timedelta": False, "mask_and_scale": False, "cache": False}


def _blocks(variable: Any) -> Iterator[np.ndarray]:
    rows = variable.shape[0]
    row_bytes = max(variable.nbytes // max(rows, 1), 1)
    step = max(BLOCK_BYTES // row_bytes, 1)
    for start in range(0, rows, step):
        yield np.asarray(variable[start : start + step].values)


def _reader(variable: Any) -> Callable[[], Any]:
    def read() -> Any:
        if variable.dtype.kind in "USO":
            value = variable.values
            if np.ndim(value) == 0:
                value = value.item()
                return value.decode() if isinstance(value, bytes) else str(value)
            return [v.decode() if isinstance(v, bytes) else str(v) for v in np.asarray(value).reshape(-1)]
        if variable.ndim == 0 or variable.nbytes < SMALL_BYTES:
            return np.asarray(variable.values)
        return assemble(_blocks(variable), variable.shape, variable.dtype)

    return read


def _array(variable: Any) -> Array:
    dtype = np.dtype("U") if variable.dtype.kind in "USO" else np.dtype(variable.dtype)
    dims = tuple(str(d) for d in variable.dims)
    return Array(tuple(variable.shape), dtype, _reader(variable), dims, dict(variable.attrs))


def _place(members: dict[str, Any], name: str, array: Array) -> None:
    """Put ``array`` at ``name``, a ``/``-separated path, creating the groups it passes."""
    *parents, leaf = [p for p in str(name).split("/") if p] or [str(name)]
    node = members
    for part in parents:
        child = node.setdefault(part, {"members": {}, "attrs": {}})
        node = child["members"]
    node[leaf] = array


def _freeze(members: dict[str, Any]) -> dict[str, Array | Group]:
    return {
        k: Group(_freeze(v["members"]), v["attrs"]) if isinstance(v, dict) else v for k, v in members.items()
    }


def _dataset_group(dataset: Any, children: dict[str, Group] | None = None) -> Group:
    members: dict[str, Any] = {}
    for name, variable in dataset.variables.items():
        _place(members, str(name), _array(variable))
    frozen = _freeze(members)
    frozen.update(children or {})
    return Group(frozen, dict(dataset.attrs))


def _tree_group(node: Any) -> Group:
    children = {str(name): _tree_group(child) for name, child in node.children.items()}
    return _dataset_group(node.to_dataset(inherit=False), children)


def view(obj: Any) -> Group:
    """An xarray Dataset or DataTree as the view of :mod:`._layout`."""
    if hasattr(obj, "children") and hasattr(obj, "to_dataset"):
        return _tree_group(obj)
    return _dataset_group(obj)


def is_xarray(obj: Any) -> bool:
    """Whether ``obj`` is an xarray Dataset or DataTree (without importing xarray)."""
    return type(obj).__module__.startswith("xarray.") and type(obj).__name__ in ("Dataset", "DataTree")


def tree_of(
    obj: Any,
    source: str,
    roles: RoleMap | None = None,
    group: str | None = None,
    *,
    limits: Limits = DEFAULT,
) -> dict[str, Any]:
    """The document tree of an in-memory xarray Dataset or DataTree."""
    return _layout.tree(view(obj), source, roles, group, limits)


def _backend(source: str | None) -> None:
    """xarray reads and writes netCDF-4 through h5netcdf (or netCDF4): one of them must be there."""
    if importlib.util.find_spec("h5netcdf") is None and importlib.util.find_spec("netCDF4") is None:
        raise JumpcheckError(
            'netCDF files need h5netcdf (or netCDF4) beside xarray: pip install "jumpcheck[xarray]"',
            source=source,
        )


def _options(target: str | io.BytesIO) -> dict[str, Any]:
    """How xarray opens ``target``: a netCDF-4 (HDF5) file through h5netcdf, with unlabelled
    dimensions named as they are met (what xarray does anyway, without its warning), and no
    index built at opening (an index variable would be read whole before any limit applies)."""
    import inspect

    import xarray as xr

    options: dict[str, Any] = dict(_OPEN)
    if "create_default_indexes" in inspect.signature(xr.open_datatree).parameters:
        options["create_default_indexes"] = False
    if _is_hdf5(target) and importlib.util.find_spec("h5netcdf") is not None:
        options.update(engine="h5netcdf", phony_dims="access")
    return options


def _is_hdf5(target: str | io.BytesIO) -> bool:
    from ._bytes import HDF5_MAGIC

    if isinstance(target, io.BytesIO):
        return target.getvalue()[: len(HDF5_MAGIC)] == HDF5_MAGIC
    with open(target, "rb") as handle:
        return handle.read(len(HDF5_MAGIC)) == HDF5_MAGIC


def _check_hdf5(target: str | io.BytesIO, source: str, limits: Limits) -> None:
    """A netCDF-4 file is an HDF5 file, read by the same policy as one (:func:`.hdf5.check`):
    no external link, external storage or virtual dataset, each group once, at most
    ``limits.objects`` links."""
    try:
        import h5py  # noqa: F401
    except ImportError:
        raise JumpcheckError(
            'netCDF-4 files are checked through h5py: pip install "jumpcheck[xarray]"', source=source
        ) from None
    from . import hdf5

    hdf5.check(target, source, limits)
    if isinstance(target, io.BytesIO):
        target.seek(0)


def _open(
    target: str | io.BytesIO,
    source: str,
    roles: RoleMap | None,
    group: str | None,
    limits: Limits,
    names: _layout.Names | None = None,
) -> dict[str, Any]:
    import xarray as xr

    _backend(source)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a library's warnings are no message of jumpcheck's
            if _is_hdf5(target):
                _check_hdf5(target, source, limits)
            dt = xr.open_datatree(target, **_options(target))
            with dt:
                view = _tree_group(dt)
                return _layout.tree(view, source, roles, group, limits, names)
    except JumpcheckError:
        raise
    except Exception as err:  # a library's (h5netcdf's AttributeError of broken dimension scales...)
        readable = (OSError, ValueError, KeyError, TypeError, RuntimeError, IndexError)
        if not (_layout.library_error(err) or isinstance(err, readable)):
            raise
        why = _layout.failure(err) if _layout.library_error(err) else str(err)
        raise JumpcheckError(f"not a readable netCDF file: {why}", source=source) from None


def read(
    path: str,
    source: str,
    limits: Limits = DEFAULT,
    *,
    group: str | None = None,
    roles: RoleMap | None = None,
    names: _layout.Names | None = None,
) -> dict[str, Any]:
    """Read the netCDF file at ``path``."""
    return _open(path, source, roles, group, limits, names)


def loads(
    data: bytes,
    source: str,
    limits: Limits = DEFAULT,
    *,
    group: str | None = None,
    roles: RoleMap | None = None,
    names: _layout.Names | None = None,
) -> dict[str, Any]:
    """Read a netCDF file held in memory (standard input)."""
    return _open(io.BytesIO(data), source, roles, group, limits, names)


def _datasets(tree: dict[str, Any], path: str, out: dict[str, Any]) -> None:
    import xarray as xr

    variables, attrs = {}, {}
    for key, value in tree.items():
        name = f"{path}/{key}" if path else key
        if isinstance(value, dict):
            _datasets(value, name, out)
            continue
        if value is None:
            continue
        arr = np.asarray(value)
        if arr.dtype.kind in "US":
            attrs[key] = arr.item() if arr.ndim == 0 else [str(v) for v in arr.reshape(-1)]
        elif arr.dtype.kind in "iu" and arr.ndim == 0:
            attrs[key] = int(arr)
        elif arr.dtype.kind in "biuf":
            # dimension names unique in the file: a child group would see its parents' dimensions
            stem = name.replace("/", "_")
            variables[key] = (tuple(f"{stem}_{i}" for i in range(arr.ndim)), arr)
        else:
            raise JumpcheckError(
                f"cannot be written to netCDF (dtype {arr.dtype})", field=name.replace("/", ".")
            )
    attrs[_layout.ORDER_ATTRIBUTE] = [key for key, value in tree.items() if value is not None]
    lists = [k for k, v in attrs.items() if isinstance(v, list) and k != _layout.ORDER_ATTRIBUTE]
    if lists:  # a netCDF attribute of one string reads back as that string
        attrs[_layout.LISTS_ATTRIBUTE] = json.dumps(lists)
    out["/" + path] = xr.Dataset(variables, attrs=attrs)


def dumps(tree: dict[str, Any]) -> bytes:
    """A tree as a netCDF-4 file: dicts as groups, arrays as variables (booleans as xarray
    encodes them), strings and integers as attributes of their group."""
    import xarray as xr

    _backend(None)
    groups: dict[str, Any] = {}
    _datasets(tree, "", groups)
    fd, path = tempfile.mkstemp(suffix=".nc")
    os.close(fd)
    try:
        xr.DataTree.from_dict(groups).to_netcdf(path)
        with open(path, "rb") as handle:
            return handle.read()
    finally:
        os.unlink(path)


__all__ = [
    "BLOCK_BYTES",
    "SMALL_BYTES",
    "dumps",
    "is_xarray",
    "loads",
    "read",
    "tree_of",
    "view",
]
