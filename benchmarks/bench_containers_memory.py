"""Bounded memory for HDF5 and Zarr records larger than memory allows to load twice (issue 14).

Writes one string jump document of N samples three ways and runs ``jumpcheck
validate`` on each in a fresh process, measuring that process's peak RSS
(``os.wait4``) against the size of the data, in the same run:

- HDF5, contiguous uncompressed datasets: memory-mapped where they lie in the
  file (``dataset.id.get_offset()``);
- HDF5, chunked and compressed (lzf): streamed block by block into a
  memory-mapped temporary file (``containers/_spill.py``);
- Zarr (format 3, its default compression): streamed the same way.

The default size is 55 % of this machine's memory, so loading the record
twice (what reading it whole and converting it once would take) does not fit;
the temporary files of the streamed runs need as much free disk again. The
target is a peak RSS below 2 GB whatever the size (at the default size, about
a seventh of the data; a small ``--gb`` shows mostly the imports' fixed
~200 MB). Not a timed test: times are shown for information.

Run: ``python benchmarks/bench_containers_memory.py [--gb 0.5] [--keep DIR]``.
Exit status 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
#: samples generated at once (the record repeats this block)
BLOCK = 1 << 20
#: float64 values per sample: s0_dot, and per side X, X_s, X_t (3 each) and sigma
PER_SAMPLE = 1 + 2 * 10
TARGET_RSS = 2 << 30


def _memory_total() -> int:
    with open("/proc/meminfo") as handle:
        for line in handle:
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no MemTotal in /proc/meminfo")


def _block(seed: int = 0) -> dict[str, dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)

    def side():
        X_s = rng.standard_normal((BLOCK, 3))
        X_s /= np.linalg.norm(X_s, axis=1, keepdims=True)
        return {
            "X": rng.standard_normal((BLOCK, 3)),
            "X_s": X_s,
            "X_t": rng.standard_normal((BLOCK, 3)),
            "sigma": rng.uniform(0.5, 2.0, BLOCK),
        }

    return {"jump": {"s0_dot": rng.standard_normal(BLOCK)}, "plus": side(), "minus": side()}


def _arrays(block):
    for group, fields in block.items():
        for name, values in fields.items():
            yield f"{group}/{name}", values


def write_hdf5(path: Path, n: int, block, *, chunked: bool) -> None:
    import h5py

    with h5py.File(path, "w") as f:
        f.attrs.update({"jumpcheck": 1, "kind": "jump", "body": "string", "name": "huge"})
        f["params/mu"] = 0.08
        for name, values in _arrays(block):
            shape = (n, *values.shape[1:])
            options = {"chunks": (1 << 16, *values.shape[1:]), "compression": "lzf"} if chunked else {}
            dset = f.create_dataset(name, shape=shape, dtype="f8", **options)
            for start in range(0, n, BLOCK):
                stop = min(n, start + BLOCK)
                dset[start:stop] = values[: stop - start]


def write_zarr(path: Path, n: int, block) -> None:
    import zarr

    root = zarr.open_group(path, mode="w", zarr_format=3)
    root.attrs.update({"jumpcheck": 1, "kind": "jump", "body": "string", "name": "huge"})
    root.create_array("params/mu", data=np.array(0.08))
    for name, values in _arrays(block):
        shape = (n, *values.shape[1:])
        arr = root.create_array(name, shape=shape, dtype="f8", chunks=(1 << 16, *values.shape[1:]))
        for start in range(0, n, BLOCK):
            stop = min(n, start + BLOCK)
            arr[start:stop] = values[: stop - start]


def _size(path: Path) -> int:
    if path.is_file():
        return path.stat().st_size
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def validate(path: Path) -> tuple[int, float, int]:
    """(peak RSS in bytes, seconds, exit code) of ``jumpcheck validate PATH`` in a new process."""
    start = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "jumpcheck", "validate", str(path), "--quiet", "--no-config"],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    _, status, usage = os.wait4(proc.pid, 0)
    elapsed = time.perf_counter() - start
    out = proc.stdout.read().decode() + proc.stderr.read().decode()
    proc.stdout.close()
    proc.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code not in (0, 1, 3):
        raise RuntimeError(f"jumpcheck validate {path} failed ({code}): {out}")
    return usage.ru_maxrss * 1024, elapsed, code


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gb", type=float, help="size of the data in GB (default: 55%% of memory)")
    parser.add_argument("--keep", type=Path, help="write the files here and keep them")
    parser.add_argument("--only", choices=("contiguous", "chunked", "zarr"), action="append")
    args = parser.parse_args()
    memory = _memory_total()
    data_bytes = int(args.gb * 1e9) if args.gb else int(0.55 * memory)
    n = max(BLOCK, data_bytes // (8 * PER_SAMPLE))
    data_bytes = n * 8 * PER_SAMPLE
    folder = args.keep or Path(tempfile.mkdtemp(prefix="jumpcheck-bench-", dir=os.environ.get("TMPDIR")))
    folder.mkdir(parents=True, exist_ok=True)
    print(
        f"memory {memory / 1e9:.1f} GB; record: N = {n:.3g} string samples, {data_bytes / 1e9:.2f} GB "
        f"of float64 (twice: {2 * data_bytes / 1e9:.1f} GB)"
    )
    block = _block()
    cases = {
        "contiguous": (
            "HDF5 contiguous (memory-mapped)",
            folder / "huge.h5",
            lambda p: write_hdf5(p, n, block, chunked=False),
        ),
        "chunked": (
            "HDF5 chunked + lzf (streamed)",
            folder / "huge-chunked.h5",
            lambda p: write_hdf5(p, n, block, chunked=True),
        ),
        "zarr": ("Zarr 3, zstd (streamed)", folder / "huge.zarr", lambda p: write_zarr(p, n, block)),
    }
    missed = False
    rows = []
    try:
        for key in args.only or list(cases):
            label, path, write = cases[key]
            t0 = time.perf_counter()
            write(path)
            written = time.perf_counter() - t0
            rss, seconds, code = validate(path)
            ok = rss < TARGET_RSS
            missed |= not ok
            rows.append((label, _size(path), rss, seconds, written, code, ok))
            print(
                f"  {label:<34} file {_size(path) / 1e9:6.2f} GB  peak RSS {rss / 1e6:7.0f} MB "
                f"({rss / data_bytes:.3f} of the data)  validate {seconds:5.0f} s (exit {code})  "
                f"written in {written:4.0f} s  {'met' if ok else 'MISSED'}",
                flush=True,
            )
            if not args.keep:
                shutil.rmtree(path) if path.is_dir() else path.unlink()
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)
    print(
        f"target: peak RSS < {TARGET_RSS / 2**30:.0f} GiB with {data_bytes / 1e9:.2f} GB of data: "
        f"{'missed' if missed else 'met'}"
    )
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
