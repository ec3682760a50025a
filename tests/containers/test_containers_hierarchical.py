"""HDF5, Zarr and netCDF documents (issue 14): the spec's tree as groups and arrays gives the report
of the same document in NPZ, byte for byte; files of other tools through a mapping of roles, a group
of a file, H5MD trajectories; large arrays memory-mapped or streamed; bad files are one line.

Every file here is written by the real library (h5py, zarr, xarray with h5netcdf) and read back.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
import xarray as xr
import zarr
from click.testing import CliRunner

import jumpcheck
from jumpcheck.batch import expand
from jumpcheck.cli import main
from jumpcheck.containers import CONTAINERS, _layout, _spill, by_magic, by_suffix
from jumpcheck.containers import hdf5 as hdf5_container
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.fields import Fold, sample
from jumpcheck.limits import Limits
from jumpcheck.readers import read_tree
from jumpcheck.writers import write_tree
from tests.helpers import ROOT, SAMPLES

CONTAINED = ("h5", "zarr", "nc")


def _validate(*args, **kw):
    return CliRunner().invoke(main, ["validate", *map(str, args)], **kw)


def _without_sources(report: dict) -> dict:
    for case in report["cases"]:
        case.pop("source")
        if "extraction" in case:
            case["extraction"].pop("source", None)
    for error in report["errors"]:
        error.pop("source")
    return report


def _json_report(*paths, args=()):
    result = _validate(*paths, "--format", "json", "--no-config", *args)
    assert result.exit_code in (0, 1, 3), result.output
    return json.dumps(_without_sources(json.loads(result.stdout)), indent=1)


# ---- the spec's tree in every container --------------------------------------------------------
@pytest.mark.slow
def test_every_sample_gives_the_same_report_in_every_container(tmp_path):
    """All shipped samples (jump and field documents, every body) as .h5, .zarr and .nc: the
    JSON report is byte-identical to the NPZ/JSON originals' apart from the sources."""
    originals = sorted(p for p in SAMPLES.iterdir() if p.is_file())
    reference = _json_report(SAMPLES)
    for suffix in CONTAINED:
        folder = tmp_path / suffix
        folder.mkdir()
        for path in originals:
            write_tree(read_tree(path), folder / f"{path.stem}.{suffix}")
        assert _json_report(folder) == reference, suffix
    # a netCDF-4 file is an HDF5 file: named .h5, h5py reads it (dimension placeholders, xarray's
    # booleans and attributes included) to the same report
    (tmp_path / "nc-as-h5").mkdir()
    for path in (tmp_path / "nc").iterdir():
        shutil.copy(path, tmp_path / "nc-as-h5" / f"{path.stem}.h5")
    assert _json_report(tmp_path / "nc-as-h5") == reference
    assert len(json.loads(reference)["cases"]) == len(originals) > 30


def test_every_json_sample_gives_the_same_report_as_npz(tmp_path):
    """The JSON samples written as NPZ: the same report. A zip has no empty folders, so an empty
    block (the knot's ``"params": {}``, whose sides give their own mu) is a member of its own
    and reads back as the block; before, the NPZ lacked ``params`` and was refused."""
    originals = sorted(SAMPLES.glob("*.json"))
    assert any(read_tree(p).get("params") == {} for p in originals)
    (tmp_path / "json").mkdir()
    (tmp_path / "npz").mkdir()
    for path in originals:
        shutil.copy(path, tmp_path / "json" / path.name)
        write_tree(read_tree(path), tmp_path / "npz" / f"{path.stem}.npz")
    got = _json_report(tmp_path / "npz").replace(".npz", ".json")
    assert got == _json_report(tmp_path / "json")
    knot = read_tree(tmp_path / "npz" / "string-knot.npz")
    assert knot["params"] == {} and not any(key == "" for key in knot)


@pytest.mark.slow
def test_extract_and_sample_write_every_container(tmp_path):
    fields = tmp_path / "fields.npz"
    write_tree(sample(Fold(), 60, frames=25), fields)
    runner = CliRunner()
    for suffix in ("npz", *CONTAINED):
        out = tmp_path / f"run.{suffix}"
        result = runner.invoke(main, ["extract", str(fields), "-o", str(out)])
        assert result.exit_code == 0, result.output
        assert result.stderr.startswith(f"{out}: ")
    reference = _json_report(tmp_path / "run.npz")
    for suffix in CONTAINED:
        assert _json_report(tmp_path / f"run.{suffix}") == reference
    assert h5py.is_hdf5(tmp_path / "run.h5") and (tmp_path / "run.zarr" / "zarr.json").is_file()
    # the extraction record keeps its order, also in Zarr and netCDF (which keep none of their own)
    assert list(read_tree(tmp_path / "run.zarr")["extraction"]) == list(
        read_tree(tmp_path / "run.npz")["extraction"]
    )
    for suffix in CONTAINED:
        out = tmp_path / f"cayley.{suffix}"
        assert runner.invoke(main, ["sample", "string-cayley", "-o", str(out)]).exit_code == 0
        assert _json_report(out) == _json_report(SAMPLES / "string-cayley.json")
    # a store written again replaces the old one whole
    assert (
        runner.invoke(main, ["sample", "string-lariat", "-o", str(tmp_path / "cayley.zarr")]).exit_code == 0
    )
    assert read_tree(tmp_path / "cayley.zarr")["name"] == read_tree(SAMPLES / "string-lariat.json")["name"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_strings_and_flags_may_be_attributes_and_groups_may_be_selected(tmp_path):
    """A file written by hand: body, kind, name and jump.agent as attributes, reservoir a 0-d bool
    dataset, the document in a group of a larger file (FILE::/GROUP)."""
    tree = read_tree(SAMPLES / "string-cayley.json")
    path = tmp_path / "runs.h5"
    with h5py.File(path, "w") as f:
        f.create_group("notes").attrs["what"] = "not a document"
        group = f.create_group("runs/cayley")
        for key in ("body", "kind", "name", "jumpcheck"):
            group.attrs[key] = tree[key]
        for block in ("params", "jump", "plus", "supplies"):
            for name, value in tree[block].items():
                group[f"{block}/{name}"] = np.asarray(value)
        group["minus/reservoir"] = np.array(True)
    assert _json_report(f"{path}::/runs/cayley") == _json_report(SAMPLES / "string-cayley.json")
    result = _validate(f"{path}::/runs/nothing")
    assert result.exit_code == 2 and result.stderr.strip().endswith(
        "runs.h5::/runs/nothing: no group /runs/nothing"
    )
    result = _validate(path)
    assert result.exit_code == 2 and "not a jumpcheck document" in result.stderr
    result = _validate(f"{SAMPLES / 'string-fold.npz'}::/plus")
    assert result.exit_code == 2 and "npz files have no groups (::/plus)" in result.stderr


def test_the_registry_knows_the_new_containers():
    assert by_suffix("a/run.H5") is CONTAINERS["hdf5"] and by_suffix("x.hdf5") is CONTAINERS["hdf5"]
    assert by_suffix("store.zarr") is CONTAINERS["zarr"] and CONTAINERS["zarr"].directory
    head = b"\x89HDF\r\n\x1a\n"
    # a netCDF-4 file is an HDF5 file: its suffix decides
    assert by_magic(head) is CONTAINERS["hdf5"]
    assert by_magic(head, prefer=CONTAINERS["netcdf"]) is CONTAINERS["netcdf"]
    assert by_magic(b"CDF\x01\x00\x00\x00\x00") is CONTAINERS["netcdf"]
    assert set(_layout.PARAM_ROLES) == {n for b in ("string", "elastica") for n in _params(b)}


def _params(body):
    from jumpcheck.bodies import BODIES

    return BODIES[body].document.fields["params"].block.fields


def test_a_zarr_store_is_one_document_in_a_batch(tmp_path):
    (tmp_path / "runs").mkdir()
    write_tree(read_tree(SAMPLES / "string-cayley.json"), tmp_path / "runs" / "a.zarr")
    write_tree(read_tree(SAMPLES / "string-lariat.json"), tmp_path / "runs" / "b.json")
    found = [p.removeprefix(str(tmp_path) + "/") for p in expand([tmp_path]).paths]
    assert found == ["runs/a.zarr", "runs/b.json"]
    # a pattern does not take a store's own metadata (zarr.json) for a document
    pattern = [p.removeprefix(str(tmp_path) + "/") for p in expand([f"{tmp_path}/**/*.json"]).paths]
    assert pattern == ["runs/b.json"]
    assert [p.rsplit("/", 1)[-1] for p in expand([f"{tmp_path}/runs/*.zarr"]).paths] == ["a.zarr"]
    assert expand([tmp_path / "runs" / "a.zarr"]).paths == [str(tmp_path / "runs" / "a.zarr")]
    result = _validate(tmp_path / "runs", "-q")
    assert result.exit_code == 0 and "2 files: 2 pass" in result.stdout


# ---- other layouts: roles, H5MD ----------------------------------------------------------------
@pytest.fixture(scope="module")
def fold_fields():
    return sample(Fold(), 60, frames=25)


def _foreign(tree) -> xr.Dataset:
    """A simulator's own layout: other names, dimensions in another order, coordinates for s and t."""
    f = tree["fields"]
    return xr.Dataset(
        {
            "position": (("node", "time", "xyz"), np.transpose(f["X"], (1, 0, 2))),
            "velocity": (("time", "node", "xyz"), f["X_t"]),
            "tension": (("time", "node"), f["sigma"]),
        },
        coords={"time": f["t"], "node": f["s"]},
        attrs={"line_density": tree["params"]["mu"]},
    )


MAP = "X=position,X_t=velocity,sigma=tension,component=xyz,mu=line_density"


def test_a_mapping_reads_a_simulators_dataset_in_memory_and_in_every_container(tmp_path, fold_fields):
    # (a simulator's layout has no tolerance block: the fold's, for its bulk balance, is left out)
    native = {k: v for k, v in fold_fields.items() if k not in ("name", "supplies", "track", "tolerance")}
    reference = _without_sources(jumpcheck.check(native).to_dict())
    dataset = _foreign(fold_fields)
    in_memory = _without_sources(jumpcheck.check(dataset, mapping=MAP).to_dict())
    assert in_memory == reference
    dataset.to_netcdf(tmp_path / "sim.nc")
    dataset.to_zarr(tmp_path / "sim.zarr", zarr_format=2, consolidated=False)
    with h5py.File(tmp_path / "sim.h5", "w") as f:  # no dimension names: the role order is assumed
        for name, role in (
            ("position", "X"),
            ("velocity", "X_t"),
            ("tension", "sigma"),
            ("s", "s"),
            ("t", "t"),
        ):
            f[name] = fold_fields["fields"][role]
        f.attrs["mu"] = fold_fields["params"]["mu"]
    for path in ("sim.nc", "sim.zarr"):
        report = _without_sources(jumpcheck.check(tmp_path / path, mapping=MAP).to_dict())
        report["cases"][0]["name"] = reference["cases"][0]["name"]
        assert report == reference, path
    result = _validate(
        tmp_path / "sim.h5", "--map", "X=position,X_t=velocity", "--map", "sigma=tension,s=s,t=t"
    )
    # the manufactured fold does not solve its bulk equations: over the record bulk_momentum
    # fails in more batches than chance allows
    assert result.exit_code == 1 and "25 samples" in result.stdout, result.output
    assert "bulk_momentum" in result.stdout and "batches" in result.stdout
    # the dimension names must fit the roles
    result = _validate(tmp_path / "sim.nc", "--map", "X=position,X_t=velocity,sigma=tension,mu=line_density")
    assert result.exit_code == 2
    assert "fields.X: has dimensions (node, time, xyz), not (time, node, component)" in result.stderr


def test_where_the_mapping_comes_from(tmp_path, fold_fields, monkeypatch):
    """--map over the file's jumpcheck_map attribute over [tool.jumpcheck] map."""
    dataset = _foreign(fold_fields)
    dataset.attrs["jumpcheck_map"] = "X=position,X_t=velocity,sigma=tension,component=xyz"
    dataset.to_netcdf(tmp_path / "sim.nc")
    (tmp_path / ".git").mkdir()
    (tmp_path / "pyproject.toml").write_text('[tool.jumpcheck]\nmap = {mu = 2.0, sigma = "nothing"}\n')
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    mu_from_config = json.loads(runner.invoke(main, ["extract", "sim.nc"]).stdout)["params"]["mu"]
    assert mu_from_config == [2.0]  # the file's own map wins for sigma, the configuration gives mu
    out = runner.invoke(main, ["extract", "sim.nc", "--map", "mu=line_density"]).stdout
    assert json.loads(out)["params"]["mu"] == [fold_fields["params"]["mu"]]
    result = runner.invoke(main, ["validate", "sim.nc", "--map", "sigma=tension2"])
    assert result.exit_code == 2
    assert "sim.nc: fields.sigma: 'tension2' is not in the file (mapped by sigma=tension2)" in result.stderr
    result = runner.invoke(main, ["validate", "sim.nc", "--no-config"])
    assert result.exit_code == 2 and "params.mu: required in a field document" in result.stderr
    (tmp_path / "pyproject.toml").write_text('[tool.jumpcheck]\nmap = {Xt = "velocity"}\n')
    result = runner.invoke(main, ["validate", "sim.nc"])
    assert result.exit_code == 2
    assert "tool.jumpcheck.map: unknown role 'Xt' (did you mean 'X_t'?)" in result.stderr
    result = runner.invoke(main, ["validate", "sim.nc", "--map", "X"])
    assert result.exit_code == 2 and "--map" in result.stderr and "expected ROLE=NAME" in result.stderr


def _h5md(path, tree, groups=("chain",), fixed_step=False):
    f_ = tree["fields"]
    with h5py.File(path, "w") as f:
        f.create_group("h5md").attrs["version"] = np.array([1, 1])
        for name in groups:
            g = f.create_group(f"particles/{name}")
            for element, values in (
                ("position", f_["X"]),
                ("velocity", f_["X_t"]),
                ("tension", 0.5 * (f_["sigma"][:, 1:] + f_["sigma"][:, :-1])),
            ):
                e = g.create_group(element)
                e["value"] = values
                e["step"] = np.arange(values.shape[0])
                if fixed_step:
                    e["time"] = f_["t"][1] - f_["t"][0]
                    e["time"].attrs["offset"] = f_["t"][0]
                else:
                    e["time"] = f_["t"]
            g["mass"] = np.full(f_["s"].size, tree["params"]["mu"] * (f_["s"][1] - f_["s"][0]))


@pytest.mark.parametrize("fixed_step", [False, True])
def test_h5md_trajectories_are_read_without_a_mapping(tmp_path, fold_fields, fixed_step):
    path = tmp_path / "traj.h5"
    _h5md(path, fold_fields, fixed_step=fixed_step)
    tree = read_tree(path)
    f, want = tree["fields"], fold_fields["fields"]
    assert tree["kind"] == "fields" and tree["body"] == "string"
    np.testing.assert_array_equal(f["X"], want["X"])
    np.testing.assert_array_equal(f["X_t"], want["X_t"])
    np.testing.assert_allclose(f["t"], want["t"], rtol=0, atol=1e-15)
    # s: the distance along the chain of particles in the first frame (a chain's links are rigid);
    # on these samples of a continuum it is the arc length up to the corner the fold's chord cuts
    links = np.linalg.norm(want["X"][0, 1:] - want["X"][0, :-1], axis=1)
    np.testing.assert_allclose(f["s"], np.concatenate([[0], np.cumsum(links)]), rtol=1e-14)
    np.testing.assert_allclose(f["s"], want["s"], rtol=0, atol=0.01)
    np.testing.assert_allclose(f["s_sigma"], 0.5 * (f["s"][1:] + f["s"][:-1]))
    spacing = np.median(np.diff(f["s"]))
    assert tree["params"]["mu"] == pytest.approx(
        fold_fields["params"]["mu"] * (want["s"][1] - want["s"][0]) / spacing
    )
    report = jumpcheck.check(path)
    assert report.cases[0].n_samples == 25  # every frame: s0_dot comes from the whole track


def test_several_h5md_particle_groups_need_a_selection(tmp_path, fold_fields):
    path = tmp_path / "two.h5"
    _h5md(path, fold_fields, groups=("a", "b"))
    result = _validate(path)
    assert result.exit_code == 2
    assert (
        "several H5MD particle groups (/particles/a, /particles/b): select one as FILE::GROUP"
        in result.stderr
    )
    assert jumpcheck.check(f"{path}::/particles/b").cases[0].n_samples == 25


def test_an_h5md_position_that_is_a_dataset_is_one_line(tmp_path):
    """A particle group whose position is a dataset, not H5MD's group of value and time, is no
    particle group: exit 2 and one line (it was an internal error)."""
    path = tmp_path / "flat.h5"
    with h5py.File(path, "w") as f:
        f.create_group("h5md").attrs["version"] = [1, 1]
        f.create_dataset("particles/chain/position", data=np.zeros((2, 3, 3)))
    result = _validate(path)
    assert result.exit_code == 2
    assert "H5MD file without a particle group holding position" in result.stderr
    assert "internal error" not in result.stderr


# ---- bounded memory -----------------------------------------------------------------------------
def test_large_arrays_are_memory_mapped_or_streamed(tmp_path, monkeypatch):
    rng = np.random.default_rng(4)
    big = rng.standard_normal((70_000, 3))  # 1.7 MB: above the mapping threshold
    monkeypatch.setattr(_spill, "SPILL_MIN_BYTES", 1 << 20)
    monkeypatch.setattr(hdf5_container, "BLOCK_BYTES", 1 << 18)
    path = tmp_path / "big.h5"
    with h5py.File(path, "w") as f:
        f["contiguous"] = big
        f.create_dataset("chunked", data=big, chunks=(1000, 3), compression="gzip")
        f.attrs["body"] = "string"
    tree = read_tree(path)
    mapped, streamed = tree["contiguous"], tree["chunked"]
    assert isinstance(mapped, np.memmap) and mapped.filename == str(path)
    assert isinstance(streamed, np.memmap) and not streamed.flags.writeable
    np.testing.assert_array_equal(mapped, big)
    np.testing.assert_array_equal(streamed, big)
    store = zarr.open_group(tmp_path / "big.zarr", mode="w")
    store.create_array("x", data=big, chunks=(7000, 3))
    store.attrs["body"] = "string"
    from jumpcheck.containers import zarr as zarr_container

    monkeypatch.setattr(zarr_container, "BLOCK_BYTES", 1 << 18)
    streamed = read_tree(tmp_path / "big.zarr")["x"]
    assert isinstance(streamed, np.memmap)
    np.testing.assert_array_equal(streamed, big)


# ---- bad input ----------------------------------------------------------------------------------
def _one_line_error(result, path, message):
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}") and message in lines[0], result.stderr
    assert "Traceback" not in result.output


def test_bad_hierarchical_files_are_one_line(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + b"garbage" * 20)
    _one_line_error(_validate(bad), bad, "not a readable HDF5 file")
    loop = tmp_path / "loop.h5"
    with h5py.File(loop, "w") as f:
        f.attrs["body"] = "string"
        f.create_group("plus")
        f["plus/self"] = f["plus"]
    _one_line_error(_validate(loop), loop, "plus.self: a group that contains itself")
    link = tmp_path / "link.h5"
    with h5py.File(link, "w") as f:
        f["secret"] = h5py.ExternalLink("/etc/passwd", "/x")
    _one_line_error(_validate(link), link, "secret: an external link (to another file) is not followed")
    compound = tmp_path / "compound.h5"
    with h5py.File(compound, "w") as f:
        f.attrs["body"] = "string"
        f["params/mu"] = np.zeros(2, dtype=[("a", "f8"), ("b", "i4")])
    _one_line_error(_validate(compound), compound, "params.mu: unsupported data type")
    strings = tmp_path / "strings.h5"
    with h5py.File(strings, "w") as f:
        for key, value in read_tree(SAMPLES / "string-cayley.json").items():
            if not isinstance(value, dict):
                f.attrs[key] = value
        f["params/mu"] = "heavy"
    _one_line_error(
        _validate(strings), strings, "params.mu: expected a number or an array of numbers, got str"
    )
    store = tmp_path / "empty.zarr"
    store.mkdir()
    _one_line_error(_validate(store), store, "not a readable Zarr store")
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "a.json").write_text("{}")
    result = CliRunner().invoke(main, ["extract", str(tmp_path / "folder")])
    _one_line_error(result, tmp_path / "folder", "is a directory, not a file")
    notcdf = tmp_path / "bad.nc"
    notcdf.write_bytes(b"CDF\x01" + b"\x00" * 3)
    _one_line_error(_validate(notcdf), notcdf, "not a readable netCDF file")


def test_hierarchical_files_meet_the_limits(tmp_path):
    """A store that declares 80 GB in chunks never written (they read as fill values), or a
    compressed dataset as large, is refused from its declared shape; texts are bounded as in JSON."""
    huge = (1_000_000, 10_000)
    store = zarr.open_group(tmp_path / "huge.zarr", mode="w")
    store.attrs["body"] = "string"
    store.create_group("plus").create_array("X", shape=huge, chunks=(1000, 1000), dtype="f8")
    _one_line_error(
        _validate(tmp_path / "huge.zarr"),
        tmp_path / "huge.zarr",
        "plus.X: declares shape 1000000×10000 of float64: 80000000000 bytes inflated, "
        "more than limits.inflated_bytes = 4294967296",
    )
    with h5py.File(tmp_path / "huge.h5", "w") as f:
        f.attrs["body"] = "string"
        f.create_dataset("plus/X", shape=huge, chunks=(1000, 1000), dtype="f8", compression="gzip")
    _one_line_error(_validate(tmp_path / "huge.h5"), tmp_path / "huge.h5", "limits.inflated_bytes")
    with pytest.raises(JumpcheckError, match=r"limits\.inflated_bytes = 1000$"):
        read_tree(tmp_path / "huge.h5", Limits(inflated_bytes=1000))
    long_name = tmp_path / "long.h5"
    write_tree({**read_tree(SAMPLES / "string-cayley.json"), "name": "n" * 5000}, long_name)
    _one_line_error(
        _validate(long_name), long_name, "name: a text of 5000 characters, more than limits.string_chars"
    )


def test_a_librarys_message_of_several_lines_is_one_line():
    err = JumpcheckError("not readable: found these\n  https://a\n  https://b", source="odd\nname.nc")
    assert str(err) == "odd\\nname.nc: not readable: found these https://a https://b"


@pytest.mark.parametrize(
    ("module", "suffix", "extra"),
    [("h5py", "h5", "hdf5"), ("zarr", "zarr", "zarr"), ("xarray", "nc", "xarray")],
)
def test_a_missing_library_names_its_extra(tmp_path, module, suffix, extra):
    """Run where the library cannot be imported (``sys.modules[name] = None`` blocks the import)."""
    path = tmp_path / f"case.{suffix}"
    write_tree(read_tree(SAMPLES / "string-cayley.json"), path)
    code = (
        f"import sys; sys.modules[{module!r}] = None\n"
        "from jumpcheck.cli import main\n"
        f"main(['validate', {str(path)!r}])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    assert (
        out.stderr.strip() == f"{path}: reading {CONTAINERS[extra if extra != 'xarray' else 'netcdf'].name} "
        f'needs {module}: pip install "jumpcheck[{extra}]"'
    )


def test_netcdf_without_its_backend_names_the_extra(tmp_path):
    path = tmp_path / "case.nc"
    write_tree(read_tree(SAMPLES / "string-cayley.json"), path)
    code = (
        "import sys; sys.modules['h5netcdf'] = sys.modules['netCDF4'] = None\n"
        "import importlib.util; find = importlib.util.find_spec\n"
        "importlib.util.find_spec = lambda name, *a: None if name in ('h5netcdf', 'netCDF4') else find(name, *a)\n"
        "from jumpcheck.cli import main\n"
        f"main(['validate', {str(path)!r}])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f'{path}: netCDF files need h5netcdf (or netCDF4) beside xarray: pip install "jumpcheck[xarray]"'
    )


def test_the_view_refuses_a_nesting_without_end():
    group = _layout.Group()
    for _ in range(_layout.MAX_DEPTH + 2):
        group = _layout.Group({"g": group})
    with pytest.raises(JumpcheckError, match="nested deeper than 64"):
        _layout.native(group, "deep.h5")


def test_tension_on_the_links(fold_fields):
    """sigma along a link dimension: at the midpoints of s unless the links have a coordinate."""
    tree = sample(Fold(), 60, frames=25, sigma_at_links=True)
    f = tree["fields"]
    native = {k: v for k, v in tree.items() if k not in ("name", "supplies", "track", "tolerance")}
    dataset = xr.Dataset(
        {
            "X": (("time", "node", "component"), f["X"]),
            "X_t": (("time", "node", "component"), f["X_t"]),
            "tension": (("time", "edge"), f["sigma"]),
        },
        coords={"time": f["t"], "node": f["s"]},
        attrs={"mu": tree["params"]["mu"]},
    )
    reference = jumpcheck.check(native).to_dict()
    assert jumpcheck.check(dataset, mapping="sigma=tension,link=edge").to_dict() == reference
    with_coordinate = dataset.assign_coords(edge=f["s_sigma"])
    assert jumpcheck.check(with_coordinate, mapping="sigma=tension,link=edge").to_dict() == reference
    with pytest.raises(
        JumpcheckError,
        match=r"fields.sigma: has dimensions \(time, edge\), not \(time, node\): "
        r"map the dimension roles \(time=NAME, node=NAME, link=NAME\)",
    ):
        jumpcheck.check(dataset, mapping="sigma=tension")
