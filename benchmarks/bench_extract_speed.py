"""Speed and memory of adaptive extraction on a large record: 2,000 frames × 500 nodes.

    PYTHONPATH=. python benchmarks/bench_extract_speed.py [--frames 2000] [--nodes 500]

The record is a noisy manufactured lariat (jumpcheck.exact.fields, velocities
given, tension at the nodes, the kink crossing 200 nodes). Times are the best
of three runs; the floors, measured in the same run, are

- one pass over the data: the tension-weighted tangent field ``sigma X_s``
  from finite differences at every node and frame (the least any estimator
  that looks at all the data must do), and
- the extraction with every setting given (``--degree 1 --window 20 --gap 5``:
  one candidate instead of the adaptive ladder's hundreds).

Memory: the peak of the extraction's allocations (tracemalloc) beyond the
document, for half and for all of the frames; the scan works on chunks of
frames, so the peak grows with the chunk, not with the record.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

from jumpcheck import extract
from jumpcheck.documents import parse
from jumpcheck.exact.fields import Lariat, sample
from jumpcheck.extraction import Settings


def best(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def peak(fn) -> int:
    tracemalloc.start()
    fn()
    _, top = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return top


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--nodes", type=int, default=500)
    args = parser.parse_args()
    # the kink crosses 200 nodes over the record
    per_frame = 200 / args.frames
    tree = sample(Lariat(), args.nodes, frames=args.frames, nodes_per_frame=per_frame, noise=1e-4, seed=3)
    doc = parse(tree)
    f = doc.fields
    size = f.X.nbytes + f.X_t.nbytes + f.sigma.nbytes

    def one_pass():
        X_s = np.diff(f.X, axis=1)
        return np.einsum("mn,mnc->mc", f.sigma[:, :-1], X_s)

    fixed = Settings(degree=1, window=20, gap=5)
    floor = best(one_pass)
    t_fixed = best(lambda: extract(doc, fixed))
    t_adaptive = best(lambda: extract(doc))
    result = extract(doc)
    print(
        f"record: {args.frames} frames × {args.nodes} nodes ({size / 1e6:.0f} MB of fields); "
        f"{result.info['frames']['used']} frames extracted"
    )
    print(f"  one pass over the data          {floor:8.3f} s")
    print(f"  extraction, all settings given  {t_fixed:8.3f} s   ({t_fixed / floor:6.0f} × the pass)")
    print(
        f"  extraction, adaptive (default)  {t_adaptive:8.3f} s   ({t_adaptive / floor:6.0f} × the pass, "
        f"{t_adaptive / t_fixed:5.1f} × the given settings)"
    )

    half = parse(
        sample(
            Lariat(), args.nodes, frames=args.frames // 2, nodes_per_frame=2 * per_frame, noise=1e-4, seed=3
        )
    )
    p_half = peak(lambda: extract(half))
    p_full = peak(lambda: extract(doc))
    print(
        f"  peak memory beyond the document: {p_half / 1e6:.0f} MB at {args.frames // 2} frames, "
        f"{p_full / 1e6:.0f} MB at {args.frames} frames "
        f"(the fields: {size / 2e6:.0f} and {size / 1e6:.0f} MB)"
    )


if __name__ == "__main__":
    main()
