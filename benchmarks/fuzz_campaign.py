"""The long fuzz campaign (issue 13): hostile inputs through the library and the command line,
counted by outcome.

Inputs come from ``tests/helpers/fuzzing.py`` (seeded): corrupted trees, JSON bytes, NPZ members and
raw zip/npy bytes built from every shipped sample. Each goes through ``jumpcheck.check``; a
share also through ``jumpcheck validate`` (click's runner, in process), whose exit code must
be 0-3 with at most one line on standard error and never a traceback.

With ``--containers N`` (issue 24), N more inputs per container from
``tests/helpers/fuzzing_containers.py``: HDF5, Zarr (formats 2 and 3) and netCDF, half corrupted at the
byte level, half attacked in their structure (links, external storage and virtual datasets
pointing out of the input, cycles, groups linked twice, huge declared shapes, odd data types,
symbolic links, FIFOs and devices in a store, broken metadata). Every open or read of the
files the attacks point at is seen by inotify and counted as a read outside the input; an
input that takes more than ``--hang`` seconds is counted as a hang. Each input is checked in a
forked child, killed after three times that: a hang or a crash of a library (a signal) is
counted and saved, and the campaign goes on.

Run: ``python benchmarks/fuzz_campaign.py [--inputs 100000] [--containers 10000] [--cli 0.02]
[--seed 1] [--save DIR]`` (``--save``: every input that gives an internal error, written to DIR
to reproduce it). Prints the counts per generator and outcome, and every distinct internal
error, crash, hang or read outside; exit status 1 if there is any.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from click.testing import CliRunner  # noqa: E402

from jumpcheck.cli import main  # noqa: E402
from tests import fuzzing, fuzzing_containers  # noqa: E402


def _cli(data, suffix: str, folder: Path) -> str:
    if isinstance(data, fuzzing_containers.Store) or suffix in (".h5", ".nc"):
        path = fuzzing_containers.materialize(data, folder, "-cli" + suffix)
    else:
        path = folder / f"cli{suffix or '.json'}"
        path.write_bytes(fuzzing._json(data) if isinstance(data, dict) else data)
    result = CliRunner().invoke(main, ["validate", str(path), "--no-config"])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        return f"crash: {type(result.exception).__name__}: {result.exception}"
    lines = result.stderr.strip().splitlines()
    if result.exit_code not in (0, 1, 2, 3) or len(lines) > 1 or "Traceback" in result.output:
        return f"bad: exit {result.exit_code}, stderr {lines[:3]}"
    return f"exit {result.exit_code}"


def _save(folder: Path, i: int, name: str, suffix: str | None, data) -> None:
    """An input that gave an internal error, to reproduce it: a file, or a tree as pickle-free NPZ."""
    folder.mkdir(parents=True, exist_ok=True)
    if isinstance(data, fuzzing_containers.Store):
        target = folder / f"{i:06d}-{name}"
        target.mkdir(exist_ok=True)
        fuzzing_containers.materialize(data, target, suffix)
    elif isinstance(data, dict):
        (folder / f"{i:06d}-{name}.json").write_bytes(fuzzing._json(data))
    else:
        (folder / f"{i:06d}-{name}{suffix}").write_bytes(data)


def main_() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=100_000)
    parser.add_argument("--cli", type=float, default=0.02, help="share also run through the CLI")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--save", type=Path, help="write each input that gives an internal error here")
    parser.add_argument("--containers", type=int, default=0, help="inputs per container (HDF5, Zarr, netCDF)")
    parser.add_argument(
        "--only",
        default=",".join(CONTAINER_GENERATORS),
        help="the containers of --containers, separated by commas",
    )
    parser.add_argument("--hang", type=float, default=20.0, help="seconds after which an input is a hang")
    args = parser.parse_args()
    problems: set[str] = set()
    if args.inputs:
        _trees(args, problems)
    if args.containers:
        _containers(args, problems)
    for problem in sorted(problems):
        print("PROBLEM", problem)
    return 1 if problems else 0


def _trees(args, problems: set[str]) -> None:
    trees = fuzzing.trees()
    names = list(trees)
    rng = np.random.default_rng(args.seed)
    folder = Path(tempfile.mkdtemp())
    counts: dict[str, collections.Counter] = {g: collections.Counter() for g in fuzzing.GENERATORS}
    cli: collections.Counter = collections.Counter()
    start = time.perf_counter()
    generators = list(fuzzing.GENERATORS.items())
    for i in range(args.inputs):
        name, (mutate, suffix) = generators[i % len(generators)]
        data = mutate(trees[names[int(rng.integers(len(names)))]], rng)
        kind, message = fuzzing.outcome(data, suffix or "", folder)
        counts[name][kind] += 1
        if kind in ("internal", "crash") or "\n" in message:
            problems.add(f"{name}: {kind}: {message[:300]}")
            if args.save is not None:
                _save(args.save, i, name, suffix, data)
        if rng.random() < args.cli:
            verdict = _cli(data, suffix, folder)
            cli[verdict.split(":")[0]] += 1
            if verdict.startswith(("crash", "bad")):
                problems.add(f"{name} (cli): {verdict[:300]}")
    elapsed = time.perf_counter() - start
    print(f"{args.inputs} inputs in {elapsed:.0f} s (seed {args.seed})")
    for name, counter in counts.items():
        print(f"  {name:<12} " + ", ".join(f"{k} {v}" for k, v in sorted(counter.items())))
    print("  through the CLI: " + ", ".join(f"{k} {v}" for k, v in sorted(cli.items())), flush=True)


#: the generators of each container (half the inputs each)
CONTAINER_GENERATORS = {
    "hdf5": ("hdf5-bytes", "hdf5-structure"),
    "zarr": ("zarr-bytes", "zarr-structure"),
    "netcdf": ("netcdf-bytes", "netcdf-structure"),
}


def _isolated(data, suffix: str, folder: Path, through_cli: bool, timeout: float):
    """(kind, message, CLI verdict or None) of one input checked in a forked child: a child that
    does not answer within ``timeout`` seconds is killed (kind ``hang``), one that dies of a
    signal is a ``crash``."""
    import json
    import os
    import select
    import signal

    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: check, answer, leave without running the parent's exit handlers
        os.close(read)
        try:
            kind, message = fuzzing_containers.outcome(data, suffix, folder)
            verdict = _cli(data, suffix, folder) if through_cli else None
            answer = [kind, message[:2000], verdict]
        except BaseException as err:
            answer = ["crash", f"{type(err).__name__}: {err}"[:2000], None]
        os.write(write, json.dumps(answer).encode())
        os._exit(0)
    os.close(write)
    ready, _, _ = select.select([read], [], [], timeout)
    if not ready:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(read)
        return "hang", f"no answer within {timeout:g} s", None
    chunks = []
    while chunk := os.read(read, 1 << 16):
        chunks.append(chunk)
    os.close(read)
    _, status = os.waitpid(pid, 0)
    if not chunks:
        return "crash", f"the child died (status {status})", None
    kind, message, verdict = json.loads(b"".join(chunks))
    return kind, message, verdict


#: set by SIGTERM: the campaign stops after the current input and prints what it counted
_STOP: list[bool] = []


def _containers(args, problems: set[str]) -> None:
    """``args.containers`` inputs per container, each checked in a forked child (a hang or a
    crash of a library takes only the child), watched for reads outside and timed. SIGTERM
    ends the run after the current input, with the counts so far."""
    import signal

    signal.signal(signal.SIGTERM, lambda signum, frame: _STOP.append(True))
    trees = fuzzing.trees()
    # the jump documents of every body (a field document's extraction is the same whatever its
    # container: its time would go to the extraction, not to the containers)
    names = [n for n in trees if not n.startswith("fields-")]
    folder = Path(tempfile.mkdtemp())
    for mutate, suffix in fuzzing_containers.GENERATORS.values():  # imports done once, before the forks
        data = mutate(trees[names[0]], np.random.default_rng(0))
        fuzzing_containers.outcome(data, suffix, folder)
        _cli(data, suffix, folder)
    watch = fuzzing_containers.Watch()
    for container, generators in CONTAINER_GENERATORS.items():
        if container not in args.only.split(","):
            continue
        rng = np.random.default_rng([args.seed, len(container)])
        counts = {g: collections.Counter() for g in generators}
        cli: collections.Counter = collections.Counter()
        outside = hangs = 0
        slowest = 0.0
        start = time.perf_counter()
        done = 0
        for i in range(args.containers):
            if _STOP:
                break
            done = i + 1
            name = generators[i % len(generators)]
            mutate, suffix = fuzzing_containers.GENERATORS[name]
            data = mutate(trees[names[int(rng.integers(len(names)))]], rng)
            watch.events()  # building the input may touch the files outside (h5py's virtual sources)
            through_cli = rng.random() < args.cli
            began = time.perf_counter()
            kind, message, verdict = _isolated(data, suffix, folder, through_cli, 3 * args.hang)
            took = time.perf_counter() - began
            if verdict is not None:
                cli[verdict.split(":")[0]] += 1
                if verdict.startswith(("crash", "bad")):
                    problems.add(f"{name} (cli): {verdict[:300]}")
            slowest = max(slowest, took)
            counts[name][kind] += 1
            touched = watch.events()
            if touched:
                outside += 1
                problems.add(f"{name}: read outside the input: {kind}: {message[:200]}")
            if took > args.hang or kind == "hang":
                hangs += 1
                problems.add(f"{name}: input {i} took {took:.0f} s: {kind}: {message[:200]}")
            if kind in ("internal", "crash", "hang") or "\n" in message or took > args.hang:
                problems.add(f"{name}: {kind}: {message[:300]}")
                print(f"  input {i}: {name}: {kind} ({took:.1f} s): {message[:300]}", flush=True)
                if args.save is not None:
                    _save(args.save, i, name, suffix, data)
            if (i + 1) % 1000 == 0:
                per = {g: sum(c.values()) for g, c in counts.items()}
                bad = sum(c["internal"] + c["crash"] for c in counts.values())
                print(
                    f"  {container}: {i + 1} inputs, {time.perf_counter() - start:.0f} s, {per}, "
                    f"{bad} internal, {hangs} hangs, {outside} reads outside",
                    flush=True,
                )
        elapsed = time.perf_counter() - start
        internal = sum(c["internal"] + c["crash"] for c in counts.values())
        print(
            f"{container}: {done} inputs in {elapsed:.0f} s (seed {args.seed}): {internal} "
            f"internal errors, {hangs} hangs (> {args.hang:g} s; slowest {slowest:.1f} s), {outside} reads "
            "outside the input"
        )
        for name, counter in counts.items():
            print(f"  {name:<17} " + ", ".join(f"{k} {v}" for k, v in sorted(counter.items())))
        print("  through the CLI: " + ", ".join(f"{k} {v}" for k, v in sorted(cli.items())), flush=True)
    watch.close()


if __name__ == "__main__":
    sys.exit(main_())
