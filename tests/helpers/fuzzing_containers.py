"""Seeded hostile HDF5, Zarr and netCDF inputs (issue 24), for the fuzz test and
``benchmarks/fuzz_campaign.py``: byte-level corruption of valid documents written in each
container, and structural attacks built with the real libraries (links and external storage
out of the file, virtual datasets, cycles, groups linked twice, huge declared shapes, odd data
types, symbolic links, FIFOs and devices in a store, broken metadata).

Every generator returns an input :func:`materialize` writes below a folder: bytes (a file) or,
for Zarr, a :class:`Store` (files by relative path, and the special entries of a store: links,
FIFOs). What lies *outside* the input is the folder :func:`outside` names: the attacks point
there, and :class:`Watch` (inotify) sees any process open or read anything in it, so a read
outside the input is counted, not guessed.
"""

from __future__ import annotations

import ctypes
import io
import itertools
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

_OUTSIDE: Path | None = None


def outside() -> Path:
    """The folder of files no input may make jumpcheck read (made once per process)."""
    global _OUTSIDE
    if _OUTSIDE is None:
        import h5py

        _OUTSIDE = Path(tempfile.mkdtemp(prefix="jumpcheck-outside-"))
        (_OUTSIDE / "passwd").write_bytes(b"root:x:0:0:root:/root:/bin/sh\n" * 64)
        with h5py.File(_OUTSIDE / "other.h5", "w") as f:
            f["values"] = np.arange(64, dtype=np.float64)
            f.create_group("plus")["X"] = np.zeros(3)
        os.mkfifo(_OUTSIDE / "fifo")
        (_OUTSIDE / "folder").mkdir()
        (_OUTSIDE / "folder" / "zarr.json").write_text('{"zarr_format": 3, "node_type": "group"}')
    return _OUTSIDE


class Watch:
    """Every open or read of a file in :func:`outside` by this process, as inotify reports it."""

    _IN_ACCESS, _IN_OPEN = 0x1, 0x20

    def __init__(self) -> None:
        libc = ctypes.CDLL(None, use_errno=True)
        self.fd = libc.inotify_init1(os.O_NONBLOCK | os.O_CLOEXEC)
        if self.fd < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1")
        folder = outside()
        for path in (folder, folder / "folder"):
            if libc.inotify_add_watch(self.fd, str(path).encode(), self._IN_ACCESS | self._IN_OPEN) < 0:
                raise OSError(ctypes.get_errno(), "inotify_add_watch")

    def events(self) -> int:
        """The number of events since the last call (0: nothing outside was touched)."""
        count = 0
        while True:
            try:
                data = os.read(self.fd, 1 << 16)
            except BlockingIOError:
                return count
            at = 0
            while at + 16 <= len(data):
                length = int.from_bytes(data[at + 12 : at + 16], "little")
                count += 1
                at += 16 + length

    def close(self) -> None:
        os.close(self.fd)


# ---- HDF5 and netCDF ---------------------------------------------------------------------------
_BASE: dict[tuple[str, int], bytes] = {}


def _base(tree: dict, container: str) -> bytes:
    key = (container, id(tree))
    if key not in _BASE:
        from jumpcheck.containers import hdf5, netcdf

        _BASE[key] = (hdf5 if container == "hdf5" else netcdf).dumps(tree)
    return _BASE[key]


def mutate_bytes(data: bytes, rng: np.random.Generator) -> bytes:
    """Byte-level corruption: flips, runs of garbage, truncation, a block repeated or zeroed,
    with a bias to the first kilobytes (the superblock and the root's object header)."""
    data = bytearray(data)
    action = int(rng.integers(6))
    head = min(len(data), 4096)
    if action == 0:
        for i in rng.integers(0, len(data), int(rng.integers(1, 9))):
            data[int(i)] = int(rng.integers(256))
    elif action == 1:
        for i in rng.integers(0, head, int(rng.integers(1, 9))):
            data[int(i)] ^= 1 << int(rng.integers(8))
    elif action == 2:
        data = data[: int(rng.integers(len(data)))]
    elif action == 3:
        at, n = int(rng.integers(len(data))), int(rng.integers(1, 64))
        data[at : at + n] = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
    elif action == 4:
        at, n = int(rng.integers(head)), int(rng.integers(8, 256))
        data[at : at + n] = bytes(n) if rng.integers(2) else b"\xff" * n
    else:
        at, n = int(rng.integers(len(data))), int(rng.integers(8, 512))
        data[at:at] = data[at : at + n]
    return bytes(data)


def _datasets(f) -> list[str]:
    import h5py

    names: list[str] = []
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    return names


def _groups(f) -> list[str]:
    import h5py

    names = ["/"]
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Group) else None)
    return names


def _pick(rng, items):
    return items[int(rng.integers(len(items)))] if items else None


def _attack_hdf5(f, rng: np.random.Generator) -> None:
    """One structural attack on an open HDF5 (or netCDF-4) file."""
    import h5py

    datasets, groups = _datasets(f), _groups(f)
    target = _pick(rng, datasets) or "extra"
    group = f[_pick(rng, groups)]
    action = int(rng.integers(20))
    if target in f and action in (1, 2, 6, 7, 8, 9, 12):
        shape = f[target].shape
        del f[target]
    else:
        shape = (3,)
    at = _H5Target(f, h5py, outside(), datasets, groups, target, group, shape)
    _H5_ATTACKS.get(action, _h5_dimension_scales)(at, rng)


@dataclass(frozen=True)
class _H5Target:
    """What an attack on an HDF5 file works on: the file, h5py, the folder outside, the file's
    datasets and groups, the dataset picked (removed first when the attack replaces it; its
    shape) and the group picked."""

    f: Any
    h5py: Any
    out: Path
    datasets: list
    groups: list
    target: str
    group: Any
    shape: tuple


def _h5_external_link(at: _H5Target, rng: np.random.Generator) -> None:
    """An external link to a file outside."""
    at.group["elsewhere"] = at.h5py.ExternalLink(
        str(at.out / "other.h5"), _pick(rng, ["/plus", "/values", "/"])
    )


def _h5_external_storage(at: _H5Target, rng: np.random.Generator) -> None:
    """A dataset stored in a file outside (a secret, a pipe)."""
    n = max(int(np.prod(at.shape)), 1)
    at.f.create_dataset(
        at.target,
        shape=at.shape or (),
        dtype="<f8",
        external=[(str(at.out / _pick(rng, ["passwd", "fifo"])), 0, 8 * n)],
    )


def _h5_virtual_dataset(at: _H5Target, rng: np.random.Generator) -> None:
    """A virtual dataset mapping a file outside."""
    layout = at.h5py.VirtualLayout(shape=(3,), dtype="f8")
    layout[:] = at.h5py.VirtualSource(str(at.out / "other.h5"), "values", shape=(64,))[:3]
    at.f.create_virtual_dataset(at.target, layout)


def _h5_hard_cycle(at: _H5Target, rng: np.random.Generator) -> None:
    """A cycle."""
    name = _pick(rng, [g for g in at.groups if g != "/"]) or "/"
    at.f[name]["again"] = at.f[name] if rng.integers(2) else at.f["/"]


def _h5_soft_links(at: _H5Target, rng: np.random.Generator) -> None:
    """Soft links: a cycle, to nothing, elsewhere in the file."""
    kind = int(rng.integers(3))
    path = {0: f"{at.group.name.rstrip('/')}/loop", 1: "/nowhere/at/all", 2: "/" + at.target}[kind]
    at.group["loop" if kind == 0 else "soft"] = at.h5py.SoftLink(path)


def _h5_link_dag(at: _H5Target, rng: np.random.Generator) -> None:
    """Groups that each link the next one twice."""
    depth = int(rng.integers(8, 26))
    chain = [at.group.create_group(f"dag{i}") for i in range(depth)]
    for here, following in itertools.pairwise(chain):
        here["a"], here["b"] = following, following


def _h5_huge_shape(at: _H5Target, rng: np.random.Generator) -> None:
    """A huge declared shape, never written (fill values)."""
    rows = int(rng.choice([10**9, 10**12]))  # beyond the budget (below it, they would be read)
    at.f.create_dataset(
        at.target,
        shape=(rows, *at.shape[1:]),
        dtype="f8",
        chunks=(1 << 14, *at.shape[1:]),
        compression="gzip",
    )


def _h5_texts(at: _H5Target, rng: np.random.Generator) -> None:
    """Texts, many of them or a long one."""
    count = int(rng.choice([1, 10**7]))
    width = int(rng.choice([8, 5000, 1 << 16]))
    at.f.create_dataset(
        at.target, shape=(count,), dtype=f"S{width}", chunks=(min(count, 1 << 12),), compression="gzip"
    )


def _h5_odd_dtypes(at: _H5Target, rng: np.random.Generator) -> None:
    """Odd data types."""
    kinds = [
        np.zeros(at.shape or (), dtype=[("a", "f8"), ("b", "i4")]),
        np.zeros(at.shape or (), dtype="c16"),
        np.zeros(at.shape or (), dtype="f2"),
        np.zeros(at.shape or (), dtype="u8") + np.iinfo(np.uint64).max,
        np.zeros(at.shape or (), dtype=bool),
        np.zeros(at.shape or (), dtype="V8"),
    ]
    choice = int(rng.integers(len(kinds) + 3))
    if choice < len(kinds):
        at.f.create_dataset(at.target, data=kinds[choice])
    elif choice == len(kinds):
        at.f.create_dataset(at.target, shape=(3,), dtype=at.h5py.vlen_dtype(np.float64))
    elif choice == len(kinds) + 1:
        at.f.create_dataset(at.target, shape=(2,), dtype=at.h5py.ref_dtype)[0] = at.f["/"].ref
    else:
        at.f.create_dataset(at.target, data=at.h5py.Empty("f8"))


def _h5_value_as_attribute(at: _H5Target, rng: np.random.Generator) -> None:
    """A value moved into an attribute, or an attribute beside a dataset of its name."""
    name = at.target.rsplit("/", 1)
    parent = at.f[name[0]] if len(name) == 2 else at.f["/"]
    parent.attrs[name[-1]] = _pick(rng, [1.0, "text", np.zeros(3), "x" * 10_000, np.zeros((2, 2))])
    if rng.integers(2):
        parent.create_dataset(name[-1], data=np.zeros(3))


def _h5_deep_nesting(at: _H5Target, rng: np.random.Generator) -> None:
    """Deep nesting."""
    node = at.group
    for i in range(int(rng.integers(60, 80))):
        node = node.create_group(f"n{i}")


def _h5_many_objects(at: _H5Target, rng: np.random.Generator) -> None:
    """Many objects."""
    for i in range(int(rng.integers(200, 400))):
        at.group.create_group(f"many{i}")
    for i in range(int(rng.integers(0, 3))):
        at.group.attrs[f"a{i}"] = np.zeros(int(rng.integers(1, 8000)))


def _h5_empty_array(at: _H5Target, rng: np.random.Generator) -> None:
    """Nothing, or an empty or zero-length array where one was."""
    if rng.integers(2):
        at.f.create_dataset(at.target, shape=(0, *at.shape[1:]), dtype="f8")


def _h5_unknown_member(at: _H5Target, rng: np.random.Generator) -> None:
    """An unknown member."""
    at.group.create_dataset(
        _pick(rng, ["junk", "X_x", "reservoir", "body"]), data=np.zeros(int(rng.integers(1, 9)))
    )


def _h5_committed_type(at: _H5Target, rng: np.random.Generator) -> None:
    """A committed data type, and a dataset of it."""
    at.f["kind_t"] = np.dtype("f8")
    at.f.create_dataset("typed", shape=(3,), dtype=at.f["kind_t"])


def _h5_shared_dataset(at: _H5Target, rng: np.random.Generator) -> None:
    """A dataset linked in two places."""
    if at.datasets:
        at.group["shared"] = at.f[_pick(rng, at.datasets)]


def _h5_odd_attributes(at: _H5Target, rng: np.random.Generator) -> None:
    """Attributes of odd types."""
    at.group.attrs[
        _pick(rng, ["body", "kind", "name", "jumpcheck_map", "_jumpcheck_order", "_jumpcheck_lists"])
    ] = _pick(
        rng,
        [
            np.zeros(2, dtype=[("a", "f8")]),
            at.h5py.Empty("f8"),
            b"\xff\xfe",
            "X=nothing,t=t",
            '["a"',
            np.array([1, 2]),
            '[1, 2, {"a": 3}]',
        ],
    )


def _h5_h5md_marker(at: _H5Target, rng: np.random.Generator) -> None:
    """A group selected that is not there, or an H5MD marker."""
    at.f.create_group("h5md")
    at.f.create_group("particles/chain/position")
    if rng.integers(2):
        at.f["particles/chain/position/value"] = np.zeros((2, 3, 3))


def _h5_huge_chunk(at: _H5Target, rng: np.random.Generator) -> None:
    """A huge chunk of a small array."""
    at.f.create_dataset(at.target + "_c", shape=(4,), maxshape=(None,), chunks=(1 << 26,), dtype="f8")


def _h5_dimension_scales(at: _H5Target, rng: np.random.Generator) -> None:
    """Dimension scales broken (netCDF's dimensions)."""
    if at.datasets:
        dset = at.f[_pick(rng, at.datasets)]
        for key in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME", "_Netcdf4Dimid"):
            if key in dset.attrs and rng.integers(2):
                del dset.attrs[key]
        dset.attrs["_Netcdf4Dimid"] = int(rng.integers(-5, 50))


#: action -> the attack on an HDF5 file it draws (any other action: broken dimension scales)
_H5_ATTACKS = {
    0: _h5_external_link,
    1: _h5_external_storage,
    2: _h5_virtual_dataset,
    3: _h5_hard_cycle,
    4: _h5_soft_links,
    5: _h5_link_dag,
    6: _h5_huge_shape,
    7: _h5_texts,
    8: _h5_odd_dtypes,
    9: _h5_value_as_attribute,
    10: _h5_deep_nesting,
    11: _h5_many_objects,
    12: _h5_empty_array,
    13: _h5_unknown_member,
    14: _h5_committed_type,
    15: _h5_shared_dataset,
    16: _h5_odd_attributes,
    17: _h5_h5md_marker,
    18: _h5_huge_chunk,
}


def _structure(data: bytes, rng: np.random.Generator) -> bytes:
    import h5py

    buffer = io.BytesIO(data)
    try:
        with h5py.File(buffer, "r+") as f:
            for _ in range(int(rng.integers(1, 3))):
                _attack_hdf5(f, rng)
    except (ValueError, KeyError, OSError, TypeError, RuntimeError):
        pass  # an attack h5py refuses to write: the file as it is
    return buffer.getvalue()


def hdf5_bytes(tree: dict, rng: np.random.Generator) -> bytes:
    return mutate_bytes(_base(tree, "hdf5"), rng)


def hdf5_structure(tree: dict, rng: np.random.Generator) -> bytes:
    return _structure(_base(tree, "hdf5"), rng)


def netcdf_bytes(tree: dict, rng: np.random.Generator) -> bytes:
    return mutate_bytes(_base(tree, "netcdf"), rng)


def netcdf_structure(tree: dict, rng: np.random.Generator) -> bytes:
    return _structure(_base(tree, "netcdf"), rng)


# ---- Zarr ----------------------------------------------------------------------------------------
@dataclass
class Store:
    """A Zarr store as files by relative path: bytes, or ``("symlink", target)`` / ``("fifo",)``."""

    files: dict[str, bytes | tuple] = field(default_factory=dict)


_STORES: dict[tuple[int, int], dict[str, bytes]] = {}


def _store_files(tree: dict, zarr_format: int) -> dict[str, bytes]:
    key = (id(tree), zarr_format)
    if key not in _STORES:
        import zarr

        from jumpcheck.containers import zarr as zarr_container

        folder = Path(tempfile.mkdtemp(prefix="jumpcheck-fuzz-base-")) / "base.zarr"
        group = zarr.open_group(store=zarr.storage.LocalStore(folder), mode="w", zarr_format=zarr_format)
        zarr_container._store(group, tree)
        _STORES[key] = {
            str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
        }
        shutil.rmtree(folder.parent)
    return _STORES[key]


def _metadata_names(files) -> list[str]:
    return [k for k in files if k.rsplit("/", 1)[-1] in ("zarr.json", ".zarray", ".zgroup", ".zattrs")]


def _chunks(files) -> list[str]:
    return [k for k in files if k not in _metadata_names(files)]


def zarr_bytes(tree: dict, rng: np.random.Generator) -> Store:
    files = dict(_store_files(tree, int(rng.choice([2, 3]))))
    for _ in range(int(rng.integers(1, 3))):
        name = _pick(rng, sorted(files))
        if rng.integers(4) == 0:
            del files[name]
        else:
            files[name] = mutate_bytes(files[name], rng)
    return Store(files)


def _edit_json(files: dict, name: str, edit: Callable[[dict], None]) -> None:
    try:
        meta = json.loads(files[name])
    except (ValueError, UnicodeDecodeError):
        return
    if isinstance(meta, dict):
        edit(meta)
        files[name] = json.dumps(meta).encode()


def zarr_structure(tree: dict, rng: np.random.Generator) -> Store:
    zarr_format = int(rng.choice([2, 3]))
    files = dict(_store_files(tree, zarr_format))
    out = outside()
    arrays = [
        k
        for k in _metadata_names(files)
        if k.endswith((".zarray",)) or (k.endswith("zarr.json") and b'"array"' in files[k])
    ]
    meta = _pick(rng, arrays) or _pick(rng, _metadata_names(files))
    chunk = _pick(rng, _chunks(files))
    action = int(rng.integers(16))
    attack = _ZARR_ATTACKS.get(action)
    if attack is None or (action in _NEEDS_A_CHUNK and not chunk):
        attack = _zarr_metadata_text
    attack(files, meta, chunk, zarr_format, out, rng)
    return Store(files)


def _zarr_symlink_outside(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """A chunk that is a symbolic link to a file outside the store."""
    files[chunk] = ("symlink", str(out / _pick(rng, ["passwd", "other.h5", "fifo"])))


def _zarr_symlink_device(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """A chunk that is a symbolic link to a device."""
    files[chunk] = ("symlink", _pick(rng, ["/dev/zero", "/dev/urandom", "/dev/null"]))


def _zarr_fifo_chunk(files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator) -> None:
    """A chunk that is a named pipe (reading it would block)."""
    files[chunk] = ("fifo",)


def _zarr_linked_folder(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """A symbolic link to a folder outside the store."""
    files[f"linked{int(rng.integers(3))}"] = ("symlink", str(out / "folder"))


def _zarr_huge_shapes(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Huge declared shapes."""

    def huge(m):
        m["shape"] = [int(rng.choice([10**9, 10**12, 2**62])), *m.get("shape", [])[1:]]

    _edit_json(files, meta, huge)


def _zarr_odd_dtypes(files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator) -> None:
    """Odd data types."""
    dtype = _pick(rng, ["|O", "<U10", "|b1", "<c16", "|V8", "string", "float16", "<M8[s]", "int128", 5, None])
    _edit_json(files, meta, lambda m: m.__setitem__("data_type" if zarr_format == 3 else "dtype", dtype))


def _zarr_odd_chunking(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Odd chunking."""
    chunks = _pick(rng, [[0], [-1], ["a"], [], [2**40], None, [1, 1, 1, 1, 1]])
    key = "chunks" if zarr_format == 2 else "chunk_grid"
    value = chunks if zarr_format == 2 else {"name": "regular", "configuration": {"chunk_shape": chunks}}
    _edit_json(files, meta, lambda m: m.__setitem__(key, value))


def _zarr_fill_values(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Fill values."""
    _edit_json(
        files,
        meta,
        lambda m: m.__setitem__(
            "fill_value", _pick(rng, ["NaN", "Infinity", 1e308, "x", [1, 2], None, True])
        ),
    )


def _zarr_codecs(files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator) -> None:
    """Codecs."""
    codec = _pick(
        rng,
        [
            {"name": "no-such-codec"},
            {"name": "zstd", "configuration": {"level": 99}},
            {"name": "blosc", "configuration": {"cname": "nope"}},
            {"id": "zlib", "level": -9},
        ],
    )
    key = "codecs" if zarr_format == 3 else "compressor"
    _edit_json(files, meta, lambda m: m.__setitem__(key, [codec] if zarr_format == 3 else codec))


def _zarr_node_type(files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator) -> None:
    """Node type, format, metadata removed."""
    choice = int(rng.integers(3))
    if choice == 0:
        _edit_json(files, meta, lambda m: m.__setitem__("node_type", "group"))
    elif choice == 1:
        _edit_json(files, meta, lambda m: m.__setitem__("zarr_format", _pick(rng, [1, 4, "3", None])))
    else:
        files.pop(meta, None)


def _zarr_missing_chunk(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """A chunk removed."""
    del files[chunk]


def _zarr_garbage_chunks(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Every chunk of an array garbage (several failures at once)."""
    folder = chunk.rsplit("/", 2)[0] if chunk else ""
    for name in _chunks(files):
        if name.startswith(folder):
            files[name] = b"garbage" * int(rng.integers(1, 9))


def _zarr_consolidated_outside(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Consolidated metadata naming what lies outside."""
    evil = {"../../" + str(out).lstrip("/") + "/folder": {"zarr_format": 3, "node_type": "group"}}
    if zarr_format == 3:
        _edit_json(
            files,
            "zarr.json",
            lambda m: m.__setitem__(
                "consolidated_metadata", {"kind": "inline", "must_understand": False, "metadata": evil}
            ),
        )
    else:
        files[".zmetadata"] = json.dumps(
            {"zarr_consolidated_format": 1, "metadata": {"../../x/.zgroup": {"zarr_format": 2}}}
        ).encode()


def _zarr_attributes(files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator) -> None:
    """Attributes: long texts, odd mappings, dimension names."""
    name = (meta or "zarr.json") if zarr_format == 3 else ".zattrs"
    files.setdefault(name, b"{}")
    key = _pick(rng, ["name", "body", "kind", "jumpcheck_map", "_ARRAY_DIMENSIONS", "_jumpcheck_order"])
    value = _pick(rng, ["y" * 10_000, "X=nope", ["a", 1], {"a": [1]}, [None], "model", 7])

    def attrs(m):
        (m.setdefault("attributes", {}) if zarr_format == 3 else m)[key] = value
        if zarr_format == 3 and rng.integers(2):
            m["dimension_names"] = _pick(rng, [[1, 2], ["a"], None, "time"])

    _edit_json(files, name, attrs)


def _zarr_deep_folders(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Deep folders, many files."""
    depth = int(rng.integers(60, 80))
    files["/".join(f"d{i}" for i in range(depth)) + "/zarr.json"] = (
        b'{"zarr_format": 3, "node_type": "group"}'
    )
    for i in range(int(rng.integers(0, 200))):
        files[f"many/{i}"] = b""


def _zarr_metadata_text(
    files: dict, meta, chunk, zarr_format: int, out: Path, rng: np.random.Generator
) -> None:
    """Metadata that is not JSON, or JSON nested deeply."""
    text = _pick(
        rng,
        [
            b"{",
            b"[" * 5000 + b"]" * 5000,
            b'{"a": NaN}',
            b'{"zarr_format": 3, "zarr_format": 2}',
            b"\xff\xfe",
            b"",
        ],
    )
    files[meta or "zarr.json"] = text


#: action -> the attack on a Zarr store it draws (an action needing a chunk, in a store
#: without one, and any other action, gives the metadata text attack)
_ZARR_ATTACKS = {
    0: _zarr_symlink_outside,
    1: _zarr_symlink_device,
    2: _zarr_fifo_chunk,
    3: _zarr_linked_folder,
    4: _zarr_huge_shapes,
    5: _zarr_odd_dtypes,
    6: _zarr_odd_chunking,
    7: _zarr_fill_values,
    8: _zarr_codecs,
    9: _zarr_node_type,
    10: _zarr_missing_chunk,
    11: _zarr_garbage_chunks,
    12: _zarr_consolidated_outside,
    13: _zarr_attributes,
    14: _zarr_deep_folders,
}
_NEEDS_A_CHUNK = {0, 1, 2, 10}


# ---- inputs on disk --------------------------------------------------------------------------------
def materialize(data: bytes | Store, folder: Path, suffix: str) -> Path:
    """Write an input below ``folder`` (replacing the previous one) and return its path."""
    path = folder / f"case{suffix}"
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()
    if isinstance(data, Store):
        path.mkdir()
        for name, content in data.files.items():
            target = path / name
            target.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(content, tuple):
                if content[0] == "symlink":
                    target.symlink_to(content[1])
                else:
                    os.mkfifo(target)
            else:
                target.write_bytes(content)
    else:
        path.write_bytes(data)
    return path


def outcome(data: bytes | Store, suffix: str, folder: Path) -> tuple[str, str]:
    """(kind, message) of checking one input (see :func:`tests.helpers.fuzzing.outcome`)."""
    import jumpcheck
    from tests.helpers.fuzzing import classify

    path = materialize(data, folder, suffix)
    return classify(lambda: jumpcheck.check(path))


GENERATORS: dict[str, tuple[Callable, str]] = {
    "hdf5-bytes": (hdf5_bytes, ".h5"),
    "hdf5-structure": (hdf5_structure, ".h5"),
    "zarr-bytes": (zarr_bytes, ".zarr"),
    "zarr-structure": (zarr_structure, ".zarr"),
    "netcdf-bytes": (netcdf_bytes, ".nc"),
    "netcdf-structure": (netcdf_structure, ".nc"),
}
