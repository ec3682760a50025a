"""Many small files: ``jumpcheck validate`` of a folder of small documents (issue 27).

A CI job typically checks many small documents. This script writes 2,000
one-case string documents of 16 samples each (JSON, seeded) into a temporary
folder and times, in the same run:

- the floor: ONE Python process that reads every file with ``json.load`` and
  computes P and E with numpy (the expression of ``bench_validate``'s string
  floor), the least the same job needs;
- ``jumpcheck validate --format jsonl DIR``, serially;
- ``jumpcheck validate --format jsonl -j 2 DIR``, against the same floor.

It prints files per second and the ratio of jumpcheck's time to the floor's
(target <= 3x, serially and with ``-j 2``). Each of the three rounds runs the
floor and the two jumpcheck runs in turn (on a shared host the speed drifts
over seconds); the median and the range of the three ratios are printed, and
the median of the wall-clock ratios decides. The ratio of CPU times (user +
system, the workers of ``-j 2`` included) is printed beside it: on a shared
host it is what the other users change least.

Run: ``python benchmarks/bench_small_files.py [--quick] [--files N] [--rounds R]``.
Exit status 1 when a target is missed. ``--quick`` writes 200 files.
"""

from __future__ import annotations

import argparse
import compileall
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_validate as bv  # noqa: E402

PY = sys.executable
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
SAMPLES = 16
TARGET = 3.0


def _plain(node):
    if isinstance(node, dict):
        return {k: _plain(v) for k, v in node.items()}
    if isinstance(node, np.ndarray):
        return node.tolist()
    return node


def write_files(folder: Path, count: int, samples: int = SAMPLES) -> None:
    """``count`` one-case string documents of ``samples`` samples, each seeded by its index."""
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(count):
        tree = _plain(bv.string_tree(samples, seed=i))
        tree["name"] = f"case {i}"
        (folder / f"case{i:05d}.json").write_text(json.dumps(tree))


FLOOR = (
    "import json, os, sys\nimport numpy as np\n"
    + bv.FLOORS["string"]
    + textwrap.dedent("""
    def arrays(node):
        for k, v in node.items():
            if isinstance(v, dict):
                arrays(v)
            elif isinstance(v, list):
                node[k] = np.asarray(v, dtype=float)
    folder = sys.argv[1]
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name)) as f:
            t = json.load(f)
        arrays(t)
        P, E = floor(t)
        sys.stdout.write(f"{name} {P.sum():.17g} {E.sum():.17g}\\n")
""")
)


def _cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)  # the workers of -j 2 included
    return usage.ru_utime + usage.ru_stime


def timed(cmd: list[str]) -> tuple[float, float]:
    """The wall-clock and the CPU time of one run of ``cmd``."""
    t0, c0 = time.perf_counter(), _cpu()
    proc = subprocess.run(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    elapsed, cpu = time.perf_counter() - t0, _cpu() - c0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{cmd} failed ({proc.returncode}): {proc.stderr.decode()[-500:]}")
    return elapsed, cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="200 files (a smoke run)")
    parser.add_argument("--files", type=int, help="how many files (default 2,000; --quick 200)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of the three runs (default 3)")
    args = parser.parse_args()
    count = args.files or (200 if args.quick else 2000)
    # the bytecode an installed package has (pip compiles it; where PYTHONDONTWRITEBYTECODE is
    # set, a working tree's changed modules would otherwise be compiled at every start-up)
    compileall.compile_dir(ROOT / "jumpcheck", quiet=1)
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        folder = tmp / "docs"
        write_files(folder, count)
        script = tmp / "floor.py"
        script.write_text(FLOOR)
        cmds = {
            "floor": [PY, str(script), str(folder)],
            "serial": [PY, "-m", "jumpcheck", "validate", "--format", "jsonl", str(folder)],
            "-j 2": [PY, "-m", "jumpcheck", "validate", "--format", "jsonl", "-j", "2", str(folder)],
        }
        times: dict[str, list[tuple[float, float]]] = {k: [] for k in cmds}
        for _ in range(args.rounds):
            for key, cmd in cmds.items():
                times[key].append(timed(cmd))
    print(
        f"{count} one-case string documents of {SAMPLES} samples; {args.rounds} rounds "
        f"(median, range in brackets; CPU: the processes' user + system time, workers included)"
    )
    floor = [wall for wall, _ in times["floor"]]
    floor_cpu = [cpu for _, cpu in times["floor"]]
    rate = statistics.median([count / t for t in floor])
    print(f"  floor (one process: json.load, P and E)  {rate:7.0f} files/s")
    missed = 0
    for key in ("serial", "-j 2"):
        wall = [w for w, _ in times[key]]
        ratios = [t / f for t, f in zip(wall, floor, strict=True)]
        cpu = [c / f for (_, c), f in zip(times[key], floor_cpu, strict=True)]
        rates = [count / t for t in wall]
        median = statistics.median(ratios)
        ok = median <= TARGET
        missed += not ok
        print(
            f"  jumpcheck validate {key:6s}                {statistics.median(rates):7.0f} files/s "
            f"[{min(rates):.0f}-{max(rates):.0f}]   {median:5.2f}x the floor "
            f"[{min(ratios):.2f}-{max(ratios):.2f}]  (target <= {TARGET:g}x) {'ok' if ok else 'MISSED'}; "
            f"CPU {statistics.median(cpu):.2f}x [{min(cpu):.2f}-{max(cpu):.2f}]"
        )
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
