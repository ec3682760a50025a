"""Verdicts on simulation output: a family of simulated chains, checked with the truth and off.

    PYTHONPATH=. python benchmarks/bench_verdicts.py [--quick] [--case SUBSTRING ...]

The family (jumpcheck.exact.family.FAMILY, seeded): Cayley's pick-up, a kink
running into a resting chain, a fall onto a table, a lay-down onto a moving
belt, over link damping 0.5-5 times critical, stiffness EA/T 10²-10⁴ (T the
scenario's tension scale) and N 100-1000 links. Each run is extracted with
the default settings (``jumpcheck.extract(run.tree)``) and checked with the
continuum's P and E declared (the truth), then with E declared 20 % and 50 %
off, in the default mode (no ``over``: the engine's default for extracted
documents) and with ``over="record"``.

**Offsets**: E declared ``f`` off is ``E_true + f·|E_true|`` where the truth
is not zero (Cayley: ½μ'v³), else ``E_true + f·scale_E``, the physical scale
of docs/reference/spec.md §9, ``|<σ X_s>| |[[X_t]]| + ½ μ |s0_dot| |[[X_t]]|²`` of the
continuum's limits (the fall ½μv³, the lay-down μv³, the kink about 0.64 for
T = 1.21, c = 3.9, u = 0.5). P is declared true.

Columns: the energy check's verdict with the truth / 20 % / 50 % off in each
mode (``P`` pass, ``F`` fail, ``?`` inconclusive; ``!`` marks a truth where
some other check fails: they are listed below the table), the record mean of
E, then that mean minus the truth with the engine's u_stat and u_sys (``-``
where the engine gives none) in units of scale_E, the frames whose E lies
beyond 3δ of the truth (counted here from the per-frame values) and the engine's
``frames_beyond``/``frames_expected`` where it reports them, the simulation's
time steps, and the seconds spent simulating and in all. The summary counts:
truth never fails (any check, either mode), 50 % off never passes, and the
fraction of cases that are decisive in the default mode (truth passes, 20 %
off fails), target at least 75 %.
"""

from __future__ import annotations

import argparse
import time

from jumpcheck.exact.family import FAMILY, MODES, QUICK, by_name, judge

SHORT = {"pass": "P", "fail": "F", "inconclusive": "?", "n/a": "-"}


def _fmt(value, scale) -> str:
    return "-" if value is None else f"{value / scale:+.1e}" if value < 0 else f"{value / scale:.1e}"


def _row(row) -> str:
    cells = []
    for mode in MODES:
        verdicts = row["verdicts"][mode]
        truth = SHORT[verdicts[0.0]] + ("!" if row["truth_fails"][mode] else "")
        cells.append(f"{truth}/{SHORT[verdicts[0.2]]}/{SHORT[verdicts[0.5]]}")
    scale = row["scale_E"]
    E = row["E"]
    bias = f"{(E['mean'] - row['E_true']) / scale:+.1e}"
    errors = f"{E['mean']:+.4f} {bias} ± {_fmt(E['u_stat'], scale)} ± {_fmt(E['u_sys'], scale)}"
    beyond, frames = row["beyond"]
    beyond = "-" if beyond is None else beyond
    engine = row["engine"]["default"]
    counted = (
        f"{engine['frames_beyond']}/{engine['frames_expected']:.1f}"
        if engine.get("frames_beyond") is not None and engine.get("frames_expected") is not None
        else "-"
    )
    seconds = f"{row['times']['simulate']:.1f}/{sum(row['times'].values()):.1f}"
    return (
        f"{row['case']:<50} {cells[0]:<8} {cells[1]:<8} {errors:<42} {beyond:>3}/{frames:<4} {counted:<10}"
        f" {row['steps']:>8} {seconds:>10}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the tests' subset only")
    parser.add_argument("--case", nargs="*", default=None, help="cases whose name contains one of these")
    args = parser.parse_args()
    cases = [by_name(name) for name in QUICK] if args.quick else list(FAMILY)
    if args.case:
        cases = [c for c in cases if any(part in c.name for part in args.case)]
    print(
        "E off by f: E_true + f |E_true| (truth not zero), else E_true + f scale_E, "
        "scale_E = |<sigma X_s>| |[[X_t]]| + 1/2 mu |s0_dot| |[[X_t]]|^2 (docs/reference/spec.md §9)"
    )
    header = (
        f"{'case':<50} {'default':<8} {'record':<8} {'E; E - truth ± u_stat ± u_sys (/scale_E)':<42}"
        f" {'>3δ':<8} {'engine':<10} {'steps':>8} {'sim/all s':>10}"
    )
    print(header)
    print("-" * len(header))
    rows, began = [], time.perf_counter()
    for case in cases:
        row = judge(case)
        rows.append(row)
        print(_row(row), flush=True)
    print()
    for row in rows:
        for mode in MODES:
            if row["truth_fails"][mode]:
                print(f"  {row['case']} ({mode}), truth: fail in {', '.join(row['truth_fails'][mode])}")
    n = len(rows)
    for mode in MODES:
        truth_fails = sum(bool(r["truth_fails"][mode]) or r["verdicts"][mode][0.0] == "fail" for r in rows)
        off_passes = sum(r["verdicts"][mode][0.5] == "pass" for r in rows)
        decisive = sum(
            r["verdicts"][mode][0.0] == "pass" and r["verdicts"][mode][0.2] == "fail" for r in rows
        )
        truth_passes = sum(r["verdicts"][mode][0.0] == "pass" for r in rows)
        print(
            f"{mode:>8}: truth fails in {truth_fails}/{n} (target 0), energy passes with the truth in "
            f"{truth_passes}/{n}, 50 % off passes in {off_passes}/{n} (target 0), "
            f"decisive {decisive}/{n} = {decisive / n:.0%} (target >= 75 %)"
        )
    steps = {r["case"]: r["times"] for r in rows}
    simulate = sum(t["simulate"] for t in steps.values())
    extract = sum(t["extract"] for t in steps.values())
    check = sum(t["check"] for t in steps.values())
    print(
        f"seconds: simulate {simulate:.1f}, extract {extract:.1f}, check {check:.1f} "
        f"(total {time.perf_counter() - began:.1f})"
    )


if __name__ == "__main__":
    main()
