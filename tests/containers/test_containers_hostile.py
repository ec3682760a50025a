"""Hostile containers and outputs (issue 24): one reading policy for HDF5, Zarr, netCDF and NPZ,
limits applied before anything is read, outputs that never replace an input, one line per
message. Every hostile file is built here with the real library (h5py, zarr, xarray)."""

from __future__ import annotations

import io
import itertools
import json
import os
import shutil
import subprocess
import sys
import time
import warnings
import zipfile
from pathlib import Path

import h5py
import numpy as np
import pytest
import zarr
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.containers import hdf5 as hdf5_container
from jumpcheck.containers.npz import read_arrays
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import string as exact
from jumpcheck.limits import Limits
from jumpcheck.readers import read_tree
from jumpcheck.writers import write_tree
from tests.helpers import ROOT, SAMPLES, string_tree

SECRET = b"root:x:0:0:secret-of-another-file:/root:/bin/sh\n" * 4


def _validate(*args):
    return CliRunner().invoke(main, ["validate", *map(str, args), "--no-config"])


def _one_line(result, *words):
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output, result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def secret(tmp_path):
    path = tmp_path / "outside" / "passwd"
    path.parent.mkdir()
    path.write_bytes(SECRET)
    return path


def _fold_tree():
    return read_tree(SAMPLES / "fields-string-fold.npz")


def _h5(path, tree=None):
    write_tree(tree or exact.fold(), path)
    return path


# ---- files outside the input are never read ----------------------------------------------------
@pytest.mark.parametrize("suffix", [".h5", ".nc"])
def test_raw_external_storage_is_refused_whatever_the_extension(tmp_path, secret, suffix):
    path = _h5(tmp_path / "doc.h5")
    with h5py.File(path, "a") as f:
        del f["supplies"]
        f.create_group("supplies").create_dataset(
            "P", shape=(len(SECRET) // 8,), dtype="<f8", external=[(str(secret), 0, len(SECRET))]
        )
    target = path.with_suffix(suffix)
    path.rename(target)
    result = _validate(target, "--per-sample", "--format", "json")
    _one_line(result, "supplies.P", "raw external storage")
    assert "secret" not in result.stdout and json.loads(result.stdout)["cases"] == []


@pytest.mark.parametrize("suffix", [".h5", ".nc"])
def test_virtual_datasets_are_refused(tmp_path, suffix):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["values"] = np.zeros(3)
    path = _h5(tmp_path / f"doc{suffix}")
    with h5py.File(path, "a") as f:
        layout = h5py.VirtualLayout(shape=(3,), dtype="f8")
        layout[:] = h5py.VirtualSource(str(other), "values", shape=(3,))
        del f["plus/X"]
        f["plus"].create_virtual_dataset("X", layout)
    _one_line(_validate(path), "plus.X", "virtual dataset")


def test_netcdf_refuses_an_external_link_as_hdf5_does(tmp_path):
    nc = tmp_path / "doc.nc"
    write_tree(exact.fold(), nc)
    other = tmp_path / "other.h5"
    _h5(other)
    with h5py.File(nc, "a") as f:
        f["elsewhere"] = h5py.ExternalLink(str(other), "/plus")
    as_h5 = tmp_path / "same.h5"
    shutil.copy(nc, as_h5)
    for path in (nc, as_h5):
        _one_line(_validate(path), "elsewhere: an external link (to another file) is not followed")


def _zarr_doc(path, zarr_format):
    store = zarr.open_group(path, mode="w", zarr_format=zarr_format)
    store.attrs.update({"jumpcheck": 1, "body": "string", "kind": "jump"})
    tree = string_tree()
    store.create_group("params").attrs["mu"] = 1.0
    store.create_group("jump").create_array("s0_dot", data=np.array(tree["jump"]["s0_dot"]), chunks=(1,))
    for side in ("plus", "minus"):
        group = store.create_group(side)
        for key, value in tree[side].items():
            group.create_array(key, data=np.asarray(value, dtype=float), chunks=np.asarray(value).shape or ())
    return path


def _chunk(store, zarr_format):
    """A chunk file of the store's jump/s0_dot."""
    folder = store / "jump" / "s0_dot"
    return folder / ("c" if zarr_format == 3 else "") / "0" if zarr_format == 3 else folder / "0"


@pytest.mark.parametrize("zarr_format", [2, 3])
def test_a_zarr_chunk_that_links_out_of_the_store_is_refused(tmp_path, secret, zarr_format):
    store = _zarr_doc(tmp_path / "doc.zarr", zarr_format)
    assert jumpcheck.check(store).exit_code == 0
    chunk = _chunk(store, zarr_format)
    assert chunk.is_file()
    chunk.unlink()
    chunk.symlink_to(secret)
    _one_line(_validate(store), "is a symbolic link: only the store's own files are read")
    chunk.unlink()
    chunk.symlink_to("/dev/zero")
    _one_line(_validate(store), "symbolic link")
    chunk.unlink()
    os.mkfifo(chunk)
    start = time.perf_counter()
    _one_line(_validate(store), "not a regular file (a FIFO, a socket or a device)")
    assert time.perf_counter() - start < 10
    chunk.unlink()
    (store / "jump").rename(tmp_path / "jump")
    (store / "jump").symlink_to(tmp_path / "jump")  # a linked folder, too
    _one_line(_validate(store), "'jump' in the store is a symbolic link")


def test_a_store_of_too_many_files_is_refused(tmp_path):
    store = _zarr_doc(tmp_path / "doc.zarr", 3)
    for i in range(30):
        (store / f"junk{i}").write_bytes(b"")
    with pytest.raises(JumpcheckError, match=r"more than limits.objects = 20 files and folders"):
        read_tree(store, Limits(objects=20))


# ---- every object once, a cap on their number ---------------------------------------------------
def test_groups_that_link_the_next_twice_are_refused_at_once(tmp_path):
    path = tmp_path / "dag.h5"
    with h5py.File(path, "w") as f:
        f.attrs["body"] = "string"
        groups = [f.create_group(f"g{i}") for i in range(19)]
        for here, following in itertools.pairwise(groups):
            here["a"] = following
            here["b"] = following
        groups[-1]["x"] = np.zeros(3)
    start = time.perf_counter()
    line = _one_line(_validate(path), "a second link to the group", "(each group is read once)")
    assert line.endswith(".a.a.b: a second link to the group g0" + ".a" * 18 + " (each group is read once)")
    assert time.perf_counter() - start < 5


def test_a_netcdf_group_that_contains_itself_is_refused(tmp_path):
    nc = tmp_path / "loop.nc"
    write_tree(exact.fold(), nc)
    with h5py.File(nc, "a") as f:
        f["plus/again"] = f["plus"]
    code = f"from jumpcheck.cli import main; main(['validate', {str(nc)!r}, '--no-config'])"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert out.stderr.strip() == f"{nc}: plus.again: a group that contains itself"


def test_the_number_of_objects_is_capped(tmp_path):
    path = _h5(tmp_path / "many.h5")
    with h5py.File(path, "a") as f:
        for i in range(40):
            f[f"plus/extra{i}"] = 0.0
    with pytest.raises(JumpcheckError, match=r"more than limits.objects = 30 groups, arrays and links"):
        read_tree(path, Limits(objects=30))


# ---- limits before reading, one budget per document --------------------------------------------
def _spy_reads(monkeypatch):
    """The HDF5 datasets whose data is read (h5py's reads of them, counted)."""
    seen = []
    original = hdf5_container._reader

    def reader(dset, path):
        read = original(dset, path)

        def counted():
            seen.append(dset.name)
            return read()

        return counted

    monkeypatch.setattr(hdf5_container, "_reader", reader)
    return seen


def test_an_unknown_member_is_refused_before_it_is_read(tmp_path, monkeypatch):
    """Three GiB of fill values in an unknown member (a 20 KB file): refused from its name,
    with nothing read."""
    path = _h5(tmp_path / "doc.h5")
    with h5py.File(path, "a") as f:
        f["plus"].create_dataset("junk", shape=(3 << 27,), dtype="f8", chunks=(1 << 20,), compression="gzip")
    assert path.stat().st_size < 100_000
    seen = _spy_reads(monkeypatch)
    with pytest.raises(JumpcheckError, match=r"plus\.junk: unknown field"):
        jumpcheck.check(path)
    assert seen == [] or set(seen) <= {"/body", "/kind"}


def test_an_unknown_npz_member_is_refused_before_it_inflates(tmp_path):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for key, value in _flat(exact.fold()):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(value))
            archive.writestr(key + ".npy", member.getvalue())
        member = io.BytesIO()
        np.lib.format.write_array(member, np.zeros(1 << 25))  # 256 MiB of zeros, deflated to 250 KB
        archive.writestr("plus/junk.npy", member.getvalue())
    path = tmp_path / "bomb.npz"
    path.write_bytes(buffer.getvalue())
    start = time.perf_counter()
    with pytest.raises(JumpcheckError, match=r"plus\.junk: unknown field"):
        jumpcheck.check(path)
    assert time.perf_counter() - start < 0.5  # inflating it alone takes longer


def _flat(tree, prefix=""):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flat(value, f"{prefix}{key}/")
        else:
            yield prefix + key, value


def test_inflated_bytes_are_one_budget_per_document(tmp_path, monkeypatch):
    """Two arrays of 3 GiB each (fill values: a 14 KB file) are within the limit one by one,
    not together: refused before either is read."""
    tree = _fold_tree()
    nodes = tree["fields"]["X"].shape[1]
    path = tmp_path / "fold.h5"
    write_tree(tree, path)
    rows = (3 << 30) // (nodes * 3 * 8)
    with h5py.File(path, "a") as f:
        for key in ("X", "X_t"):
            del f[f"fields/{key}"]
            f["fields"].create_dataset(
                key, shape=(rows, nodes, 3), dtype="f8", chunks=(64, nodes, 3), compression="gzip"
            )
    seen = _spy_reads(monkeypatch)
    with pytest.raises(
        JumpcheckError,
        match=r"fields\.X_t: the document's arrays inflate to \d+ bytes or more "
        r"in all, more than limits\.inflated_bytes = 4294967296",
    ):
        read_tree(path, names=lambda names: None)
    assert not any(name.startswith("/fields/X") for name in seen)
    npz = tmp_path / "fold.npz"
    write_tree(tree, npz, jumpcheck.containers.CONTAINERS["npz"])
    budget = tree["fields"]["X"].nbytes + tree["fields"]["X_t"].nbytes // 2
    with pytest.raises(JumpcheckError, match=r"inflate to \d+ bytes or more in all"):
        read_tree(npz, Limits(inflated_bytes=budget))


def test_texts_count_toward_the_budget(tmp_path):
    """Ten million fixed-length texts of fill value (a 13 KB file): refused from their shape."""
    path = _h5(tmp_path / "doc.h5")
    with h5py.File(path, "a") as f:
        del f["name"]
        f.create_dataset("name", shape=(10_000_000,), dtype="S50", chunks=(100_000,), compression="gzip")
    assert path.stat().st_size < 100_000
    _one_line(_validate(path), "name: declares shape 10000000 of texts", "limits.inflated_bytes")


def test_npz_members_with_the_same_name_are_refused(tmp_path):
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zipfile warns of the duplicate it writes
        with zipfile.ZipFile(buffer, "w") as archive:
            for key, value in _flat(string_tree(**{"plus.sigma": -4.0})):
                member = io.BytesIO()
                np.lib.format.write_array(member, np.asanyarray(value))
                archive.writestr(key + ".npy", member.getvalue())
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(4.0))
            archive.writestr("plus/sigma.npy", member.getvalue())  # the good value last
    path = tmp_path / "twice.npz"
    path.write_bytes(buffer.getvalue())
    _one_line(_validate(path), "plus.sigma: two members have this name")


def test_every_npz_read_goes_through_the_hardened_reader(tmp_path):
    """The states of ``record mujoco`` too: a pickle, a duplicate, a bomb are refused."""
    states = tmp_path / "states.npz"
    np.savez(states, state=np.array([{"a": 1}], dtype=object))
    with pytest.raises(JumpcheckError, match=r"state: object \(pickled\) arrays are not accepted"):
        read_arrays(states)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        member = io.BytesIO()
        np.lib.format.write_array(member, np.zeros((1 << 14, 1 << 10)))  # 128 MiB, deflated
        archive.writestr("state.npy", member.getvalue())
    states.write_bytes(buffer.getvalue())
    with pytest.raises(
        JumpcheckError, match=r"state: inflates to \d+ bytes, more than limits.inflated_bytes"
    ):
        read_arrays(states, Limits(inflated_bytes=1 << 20))
    from jumpcheck.adapters import mujoco as adapter

    assert "np.load" not in Path(adapter.__file__).read_text()
    np.savez(states, state=np.array([None], dtype=object))
    with pytest.raises(JumpcheckError, match=r"states\.npz: state: object"):
        adapter._states(states)


# ---- outputs -------------------------------------------------------------------------------------
def test_an_output_that_is_an_input_is_refused(tmp_path):
    doc = tmp_path / "doc.json"
    doc.write_bytes(json.dumps(string_tree(**{"plus.sigma": 1.0})).encode())
    before = doc.read_bytes()
    _one_line(_validate(doc, "-o", doc), "is an input of this run")
    link = tmp_path / "link.json"
    link.symlink_to(doc)
    _one_line(_validate(doc, "-o", link), "is an input of this run")
    hard = tmp_path / "hard.json"
    os.link(doc, hard)
    _one_line(_validate(tmp_path / "*.json", "-o", hard), "is an input of this run")
    assert doc.read_bytes() == before
    fields = tmp_path / "fields.npz"
    shutil.copy(SAMPLES / "fields-string-fold.npz", fields)
    _one_line(
        CliRunner().invoke(main, ["extract", str(fields), "-o", str(fields)]), "is an input of this run"
    )
    store = tmp_path / "fields.zarr"
    write_tree(_fold_tree(), store)
    _one_line(
        CliRunner().invoke(main, ["extract", str(store), "-o", str(store / "zarr.json")]),
        "is inside an input of this run",
    )
    assert jumpcheck.check(store).exit_code in (0, 1)
    model = tmp_path / "m.xml"
    model.write_text("<mujoco/>")
    np.savez(tmp_path / "s.npz", state=np.zeros((2, 3)))
    result = CliRunner().invoke(
        main, ["record", "mujoco", str(model), str(tmp_path / "s.npz"), "--bodies", "b*", "-o", str(model)]
    )
    _one_line(result, "m.xml: is an input of this run")
    assert model.read_text() == "<mujoco/>"


def test_a_batch_skips_the_reports_it_wrote_by_their_format(tmp_path):
    folder = tmp_path / "data"
    folder.mkdir()
    (folder / "a.json").write_bytes(json.dumps(string_tree()).encode())
    result = _validate(folder, "--format", "json", "-o", folder / "checked.json")
    assert result.exit_code == 0, result.output
    (folder / "checked.json").rename(folder / "b.json")  # the name says nothing
    (folder / "report.json").write_bytes(json.dumps(string_tree(name="named like a report")).encode())
    again = _validate(folder, "--format", "json")
    assert again.exit_code == 0, again.output
    sources = sorted(os.path.basename(c["source"]) for c in json.loads(again.stdout)["cases"])
    assert sources == ["a.json", "report.json"]
    named = _validate(folder / "b.json")  # named as a file, a report is read (and is no document)
    assert named.exit_code == 2 and named.stderr.startswith(f"{folder / 'b.json'}: ")


# ---- messages -------------------------------------------------------------------------------------
def _run(*args):
    code = f"from jumpcheck.cli import main; main({list(map(str, args))!r})"
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_the_filter_of_zarrs_left_behind_coroutines_outlives_the_read(tmp_path):
    """When a chunk fails, Zarr leaves coroutines that a failed gather never started, and they
    are collected later, at the latest at the interpreter's exit, where each would print "never
    awaited" after the one-line error. The filter that keeps them quiet must outlive the read:
    read() sets it before its own catch_warnings block, which restores the filters it found
    (inside, the filter was dropped, and the warning came through when the collection was late)."""
    from jumpcheck.containers import zarr as zarr_container

    store = tmp_path / "doc.zarr"
    write_tree(string_tree(), store)

    def quiet() -> bool:
        return any(
            action == "ignore"
            and category is RuntimeWarning
            and "concurrent_map" in getattr(message, "pattern", "")
            for action, message, category, *_ in warnings.filters
        )

    with warnings.catch_warnings():  # (the session's own filters stay as they are)
        warnings.resetwarnings()
        assert not quiet()
        zarr_container.read(str(store), str(store))
        assert quiet()


def test_zarr_failures_are_one_line_without_asyncio_tracebacks(tmp_path):
    store = tmp_path / "doc.zarr"
    tree = _fold_tree()
    group = zarr.open_group(store, mode="w", zarr_format=3)
    group.attrs.update({"jumpcheck": 1, "kind": "fields", "body": "string"})
    group.create_group("params").attrs["mu"] = float(tree["params"]["mu"])
    fields = group.create_group("fields")
    for key, value in tree["fields"].items():
        fields.create_array(key, data=value, chunks=(1, *value.shape[1:]))
    for chunk in (store / "fields" / "X" / "c").iterdir():
        if chunk.is_dir():
            for part in chunk.rglob("*"):
                if part.is_file():
                    part.write_bytes(b"not zstd at all" * 3)
    out = _run("validate", store, "--no-config")
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Task exception" not in out.stderr, out.stderr
    assert lines[0].startswith(f"{store}: ")


def test_netcdf_without_dimension_scales_gives_no_warning(tmp_path):
    nc = tmp_path / "plain.nc"
    with h5py.File(nc, "w") as f:
        f["position"] = np.zeros((4, 3, 3))
    out = _run("validate", nc, "--no-config", "--map", "X=position")
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2 and len(lines) == 1, out.stderr
    assert (
        "Warning" not in out.stderr and "has dimensions (phony_dim_0, phony_dim_1, phony_dim_2)" in lines[0]
    )


def test_a_json_limit_of_a_terabyte_allocates_nothing_up_front(tmp_path):
    config = tmp_path / "jumpcheck.toml"
    config.write_text("[limits]\njson_bytes = 1099511627776\n")
    doc = tmp_path / "doc.json"
    doc.write_bytes(json.dumps(string_tree()).encode())
    result = CliRunner().invoke(main, ["validate", str(doc), "--config", str(config)])
    assert result.exit_code == 0, result.output
    assert jumpcheck.check(doc, limits=Limits(json_bytes=1 << 40)).exit_code == 0
    piped = CliRunner().invoke(main, ["validate", "-", "--config", str(config)], input=doc.read_bytes())
    assert piped.exit_code == 0, piped.output


def _damaged_heap(path):
    """The file with the free space of its global heap (where its strings lie) of size 0: HDF5's
    decoder steps by each object's size, so it would never leave that object."""
    data = bytearray(path.read_bytes())
    at = data.find(b"GCOL")
    size = int.from_bytes(data[at + 8 : at + 16], "little")
    here = at + 16
    while here + 16 <= at + size:
        index, length = (
            int.from_bytes(data[here : here + 2], "little"),
            int.from_bytes(data[here + 8 : here + 16], "little"),
        )
        if index == 0:
            data[here + 8 : here + 16] = bytes(8)
            break
        here += 16 + (length + 7) // 8 * 8
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("suffix", [".h5", ".nc"])
def test_a_global_heap_that_hdf5_would_decode_forever_is_refused(tmp_path, suffix):
    path = tmp_path / f"doc{suffix}"
    write_tree(exact.fold(), path)
    _damaged_heap(path)
    out = _run("validate", path, "--no-config")
    assert out.returncode == 2, out.stderr
    assert (
        out.stderr.strip()
        == f"{path}: a damaged global heap at byte {path.read_bytes().find(b'GCOL')} (HDF5 "
        "would loop forever reading its strings)"
    )
