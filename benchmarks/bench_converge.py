"""Speed of a resolution series: ``converge`` on three records of 10³ frames × about 10³ nodes.

    PYTHONPATH=. python benchmarks/bench_converge.py [--frames 1000] [--nodes 1000,800,640]

The records are Cayley's chain (jumpcheck.exact.fields) at three resolutions (r = 1.25),
the pick-up crossing 200 nodes of the finest. The floor, measured in the same run, is the
sum of the three extractions of the default (adaptive) settings; ``converge`` does those
extractions and, per run, the check of the extracted record and the supplies' scales, then the
series' analysis. The floor and ``converge`` run alternately, three times each, from validated
documents; each is its best wall-clock and its best CPU time (the machine is shared: CPU time is
what the other users do not change). Target (issue 27): within 3 × the floor.
"""

from __future__ import annotations

import argparse
import time

from jumpcheck import extract
from jumpcheck.documents import parse
from jumpcheck.exact.fields import MU, Cayley, sample
from jumpcheck.resolution import converge_documents


def timed(fn) -> tuple[float, float]:
    """(wall-clock, CPU) seconds of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w0, time.process_time() - c0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1000)
    parser.add_argument("--nodes", default="1000,800,640")
    args = parser.parse_args()
    nodes = [int(n) for n in args.nodes.split(",")]
    finest = max(nodes)
    docs = []
    for n in nodes:  # the same physical time span at every resolution: the frame rate follows h
        per_frame = 200 / args.frames * (n - 1) / (finest - 1)
        docs.append((parse(sample(Cayley(), n, frames=args.frames, nodes_per_frame=per_frame)), f"n{n}"))
    truth = 0.5 * MU * 1.4**3
    floors, series = [], []
    for _ in range(3):
        each = [timed(lambda d=d: extract(d)) for d, _ in docs]
        floors.append((sum(w for w, _ in each), sum(c for _, c in each)))
        series.append(timed(lambda: converge_documents(docs, expect={"P": 0, "E": truth})))
    (floor_w, floor_c), (conv_w, conv_c) = (tuple(map(min, zip(*x, strict=True))) for x in (floors, series))
    report = converge_documents(docs, expect={"P": 0, "E": truth})
    E = report.supplies["E"]
    print(f"records: {args.frames} frames × {', '.join(map(str, nodes))} nodes")
    print("                                       wall-clock        CPU")
    print(f"  sum of the three extractions       {floor_w:8.3f} s   {floor_c:8.3f} s")
    print(f"  converge (extractions included)    {conv_w:8.3f} s   {conv_c:8.3f} s")
    print(f"  ratio (target ≤ 3)                 {conv_w / floor_w:8.2f}     {conv_c / floor_c:8.2f}")
    print(
        f"  E: order {E.order[0]:.3g}, extrapolated {E.extrapolated[0]:.10g} (truth {truth:.10g}), "
        f"GCI {E.gci[0]:.3g}; verdicts: "
        + ", ".join(f"{k} {s.verdict['status']}" for k, s in report.supplies.items() if s.verdict)
    )


if __name__ == "__main__":
    main()
