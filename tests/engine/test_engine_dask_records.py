"""One record as Dask arrays (jumpcheck.records): the report is the single-process run's, byte for
byte, whatever the store's chunks and the parts; bad input names the record's sample."""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.errors import JumpcheckError
from jumpcheck.records import check_record
from jumpcheck.render import get

pytest.importorskip("dask")
zarr = pytest.importorskip("zarr")
h5py = pytest.importorskip("h5py")


def _units(rng, n):
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def string_tree(n: int, seed: int = 0) -> dict:
    """A string record with per-side mu (mass is checked, and the worst mass samples are boosted),
    one sample of a different mu, sample times, a declared P and a passive discontinuity."""
    rng = np.random.default_rng(seed)

    def side():
        return {
            "X": rng.standard_normal((n, 3)),
            "X_s": _units(rng, n),
            "X_t": rng.standard_normal((n, 3)),
            "sigma": rng.uniform(0.5, 2.0, n),
            "mu": np.full(n, 0.08),
        }

    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "name": "record",
        "params": {"mu": 0.08},
        "jump": {"s0_dot": rng.standard_normal(n), "t": np.linspace(0.0, 1.0, n), "passive": True},
        "plus": side(),
        "minus": side(),
        "supplies": {"P": np.zeros(3)},
    }
    tree["plus"]["mu"][n // 3] = 0.09
    return tree


def elastica_tree(n: int, seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)

    def side():
        out = {k: rng.standard_normal((n, 3)) for k in ("X", "X_ss", "X_sss", "X_t", "X_ts", "X_tts")}
        return {**out, "X_s": _units(rng, n), "sigma": rng.uniform(0.5, 2.0, n)}

    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "elastica",
        "params": {"mu": 0.08, "M": 1e-4, "B": 0.02},
        "jump": {"s0_dot": rng.standard_normal(n)},
        "plus": side(),
        "minus": side(),
    }


def write_zarr(tree: dict, path, rows: int) -> None:
    """The tree as a Zarr store whose arrays are stored in chunks of ``rows`` rows."""

    def store(group, node):
        attrs = {}
        for key, value in node.items():
            if isinstance(value, dict):
                store(group.create_group(key), value)
                continue
            a = np.asarray(value)
            if a.dtype.kind in "USb" or a.ndim == 0:
                attrs[key] = a.item()
            else:
                group.create_array(key, shape=a.shape, dtype=a.dtype, chunks=(rows, *a.shape[1:]))[...] = a
        group.attrs.update(attrs)

    store(zarr.open_group(path, mode="w"), tree)


def same(path, *, chunks_per_part: int, **kw) -> str:
    """The JSON report of the single-process run, after asserting that the record's is the same."""
    json = get("json")
    serial = json.render(jumpcheck.check(path, **kw), per_sample=kw.get("per_sample", False))
    parts = json.render(
        check_record(path, chunks_per_part=chunks_per_part, **kw), per_sample=kw.get("per_sample", False)
    )
    assert parts == serial
    return serial


@pytest.fixture(scope="module")
def string_record(tmp_path_factory):
    path = tmp_path_factory.mktemp("records") / "string.zarr"
    write_zarr(string_tree(100_001), path, rows=7_777)  # chunks no part boundary falls on
    return path


@pytest.mark.parametrize(("chunks_per_part", "chunk_size"), [(2, 16_384), (5, 5_000)])
def test_a_record_in_parts_is_the_single_process_report(string_record, chunks_per_part, chunk_size):
    serial = same(string_record, chunks_per_part=chunks_per_part, chunk_size=chunk_size, agent="plus")
    assert '"n_samples": 100001' in serial
    assert '"passed": false' in serial  # mass fails at one sample, and so does galilean


def test_per_sample_values_text_and_worst_sample_times(tmp_path):
    path = tmp_path / "short.zarr"
    write_zarr(string_tree(30_001), path, rows=999)
    json = same(path, chunks_per_part=1, per_sample=True, chunk_size=4096)
    assert '"worst_sample": 10000' in json and '"t": 0.333' in json
    text = get("text")
    assert text.render(
        check_record(path, chunks_per_part=1, chunk_size=4096), per_sample=True
    ) == text.render(jumpcheck.check(path, chunk_size=4096), per_sample=True)


def test_an_hdf5_record_on_a_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    from jumpcheck.writers import write_tree

    path = tmp_path / "elastica.h5"
    write_tree(elastica_tree(70_000), path)
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=False,
            dashboard_address=":0",
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        json = get("json").render(check_record(path, client=client, chunks_per_part=1))
    assert json == get("json").render(jumpcheck.check(path))
    assert '"body": "elastica"' in json


def test_bad_input_names_the_record_sample(tmp_path):
    path = tmp_path / "bad.zarr"
    tree = string_tree(50_000)
    tree["minus"]["X_t"][40_001, 1] = np.inf
    write_zarr(tree, path, rows=3_001)
    with pytest.raises(JumpcheckError) as serial:
        jumpcheck.check(path)
    with pytest.raises(JumpcheckError) as parts:
        check_record(path, chunks_per_part=1)
    assert str(parts.value) == str(serial.value) == f"{path}: minus.X_t[40001][1]: not a finite number"
    (tmp_path / "r.json").write_text("{}")
    with pytest.raises(JumpcheckError, match="a Zarr store"):
        check_record(tmp_path / "r.json")


def test_a_sheet_along_its_line_is_refused(tmp_path):
    rng = np.random.default_rng(2)
    n = 3000
    X_a = rng.standard_normal((n, 2, 3))

    def side():
        s = rng.standard_normal((n, 2, 2))
        return {
            "X": rng.standard_normal((n, 3)),
            "X_a": X_a,
            "X_t": rng.standard_normal((n, 3)),
            "sigma": s + s.transpose(0, 2, 1),
        }

    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": 0.2},
        "jump": {
            "lam0_dot": rng.standard_normal((n, 2)),
            "lam0_l": rng.standard_normal((n, 2)),
            "l": np.arange(n, dtype=float),
        },
        "plus": side(),
        "minus": side(),
    }
    path = tmp_path / "sheet.zarr"
    write_zarr(tree, path, rows=1000)
    with pytest.raises(JumpcheckError, match=r"jump\.l: a record with samples along a line"):
        check_record(path)
    del tree["jump"]["l"]
    write_zarr(tree, path, rows=999)
    same(path, chunks_per_part=1, chunk_size=1024)
