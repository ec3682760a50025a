"""The long fuzz campaign (issue 13): hostile inputs through the library and the command line,
counted by outcome.

Inputs come from ``tests/fuzzing.py`` (seeded): corrupted trees, JSON bytes, NPZ members and
raw zip/npy bytes built from every shipped sample. Each goes through ``jumpcheck.check``; a
share also through ``jumpcheck validate`` (click's runner, in process), whose exit code must
be 0-3 with at most one line on standard error and never a traceback.

Run: ``python benchmarks/fuzz_campaign.py [--inputs 100000] [--cli 0.02] [--seed 1] [--save DIR]``
(``--save``: every input that gives an internal error, written to DIR to reproduce it).
Prints the counts per generator and outcome, and every distinct internal error or crash;
exit status 1 if there is any.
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
from tests import fuzzing  # noqa: E402


def _cli(data, suffix: str, folder: Path) -> str:
    path = folder / f"cli{suffix or '.json'}"
    if isinstance(data, dict):
        data = fuzzing._json(data)
    path.write_bytes(data)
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
    if isinstance(data, dict):
        (folder / f"{i:06d}-{name}.json").write_bytes(fuzzing._json(data))
    else:
        (folder / f"{i:06d}-{name}{suffix}").write_bytes(data)


def main_() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=100_000)
    parser.add_argument("--cli", type=float, default=0.02, help="share also run through the CLI")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--save", type=Path, help="write each input that gives an internal error here")
    args = parser.parse_args()
    trees = fuzzing.trees()
    names = list(trees)
    rng = np.random.default_rng(args.seed)
    folder = Path(tempfile.mkdtemp())
    counts: dict[str, collections.Counter] = {g: collections.Counter() for g in fuzzing.GENERATORS}
    cli: collections.Counter = collections.Counter()
    problems: set[str] = set()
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
    print("  through the CLI: " + ", ".join(f"{k} {v}" for k, v in sorted(cli.items())))
    for problem in sorted(problems):
        print("PROBLEM", problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main_())
