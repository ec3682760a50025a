"""One record as Dask arrays (jumpcheck.check_record) against the single-process run (issue 15).

    python benchmarks/bench_records.py [--samples 10000000] [--workers 2]

Writes a string record of N samples (default 10⁷, 1.5 GB of float64) as a Zarr store
whose arrays are stored in chunks of 99,991 rows (no part boundary falls on a chunk
boundary), then, in the same run:

- ``jumpcheck.check(store)``, the single-process run (the store streamed into a mapped
  temporary file, then checked chunk by chunk);
- ``check_record(store, client=...)`` on a LocalCluster of 1 and of ``--workers`` worker
  processes (one thread each, loopback only), and with Dask's threads in this process;

checks that every report is the single-process run's byte for byte, and prints the
throughput per worker (samples per second per worker process) and each time's ratio to
the single-process run's. Exit status 1 when a report differs.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import jumpcheck  # noqa: E402
from jumpcheck.render import get  # noqa: E402

ROWS = 99_991


def write(path: Path, n: int, seed: int = 0) -> None:
    """A string record of ``n`` samples with per-side mu and times, written a slab at a time."""
    import zarr

    root = zarr.open_group(path, mode="w")
    root.attrs.update({"jumpcheck": 1, "kind": "jump", "body": "string", "name": "record"})
    root.create_group("params").create_array("mu", shape=(), dtype=float)[...] = 0.08
    shapes = {"jump/s0_dot": (n,), "jump/t": (n,)}
    for side in ("plus", "minus"):
        shapes.update(
            {
                f"{side}/X": (n, 3),
                f"{side}/X_s": (n, 3),
                f"{side}/X_t": (n, 3),
                f"{side}/sigma": (n,),
                f"{side}/mu": (n,),
            }
        )
    arrays = {}
    for name, shape in shapes.items():
        group, leaf = name.split("/")
        g = root[group] if group in root else root.create_group(group)
        arrays[name] = g.create_array(leaf, shape=shape, dtype=float, chunks=(ROWS, *shape[1:]))
    rng = np.random.default_rng(seed)
    slab = 50 * ROWS
    for start in range(0, n, slab):
        m = min(slab, n - start)
        for name, a in arrays.items():
            if name == "jump/t":
                part = (start + np.arange(m)) / n
            elif name.endswith("/mu"):
                part = np.full(m, 0.08)
            elif name.endswith("/sigma"):
                part = rng.uniform(0.5, 2.0, m)
            elif name.endswith("X_s"):
                part = rng.standard_normal((m, 3))
                part /= np.linalg.norm(part, axis=1, keepdims=True)
            else:
                part = rng.standard_normal((m, *a.shape[1:]))
            a[start : start + m] = part


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000_000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    from distributed import Client, LocalCluster

    from jumpcheck.records import check_record

    json = get("json")
    tmp = Path(tempfile.mkdtemp(prefix="jumpcheck-records-"))
    try:
        path = tmp / "record.zarr"
        t_write, _ = timed(lambda: write(path, args.samples))
        print(
            f"record: {args.samples:.2e} string samples, Zarr chunks of {ROWS} rows, "
            f"written in {t_write:.0f} s"
        )
        t_serial, serial = timed(lambda: json.render(jumpcheck.check(path)))
        print(
            f"  single process (jumpcheck.check)      {t_serial:7.1f} s   "
            f"{args.samples / t_serial:.2e} samples/s"
        )
        differ = 0
        runs = [("Dask threads in this process", None, 1)]
        for workers in sorted({1, args.workers}):
            runs.append((f"LocalCluster, {workers} worker process{'es' * (workers > 1)}", workers, workers))
        for label, workers, count in runs:
            if workers is None:
                t, report = timed(lambda: json.render(check_record(path)))
            else:
                with (
                    LocalCluster(
                        n_workers=workers,
                        threads_per_worker=1,
                        processes=True,
                        host="127.0.0.1",
                        dashboard_address=":0",
                    ) as cluster,
                    Client(cluster) as client,
                ):
                    t, report = timed(lambda client=client: json.render(check_record(path, client=client)))
            same = report == serial
            differ += not same
            print(
                f"  {label:38s} {t:7.1f} s   {args.samples / t / count:.2e} samples/s per worker, "
                f"{t / t_serial:.2f}x the single process; report identical: {same}"
            )
        return 1 if differ else 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
