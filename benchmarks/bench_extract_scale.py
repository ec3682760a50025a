"""Adaptive extraction at scale against one least-squares fit per side per frame (issue 15, item 2).

    python benchmarks/bench_extract_scale.py [--frames 10000] [--nodes 1000] [--quick]

The record is a noisy manufactured lariat (jumpcheck.exact.fields, velocities and
tension at the nodes, the kink crossing a tenth of the nodes). Measured side by side
in one run (best of ``--repeat``):

- the floor: for every frame and each side, one vectorized least-squares fit with
  fixed settings (degree 2, the 20 nodes beyond a gap of 5 from the kink) of X, X_t
  and sigma, evaluated at the kink: the least a one-sided-limit estimator with
  fixed settings does (numpy, all frames at once);
- the extraction with every setting given (``degree=2, window=20, gap=5``);
- the adaptive extraction (the defaults: gap, window and degree chosen per block of
  frames, with calibrated uncertainties);
- linearity: the adaptive extraction's time at a tenth of the frames and at a tenth
  of the nodes, as the slope of log time against log size over that decade;
- memory: the peak of the extraction's allocations (tracemalloc) beyond the document,
  at a tenth of the frames and at all of them (extraction works on chunks of frames).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpcheck import extract
from jumpcheck.documents import parse
from jumpcheck.exact.fields import Lariat, sample
from jumpcheck.extraction import Settings

DEGREE, WINDOW, GAP = 2, 20, 5


def best(fn, repeat: int) -> float:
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


def record(frames: int, nodes: int):
    # the kink crosses a tenth of the nodes over the record, whatever its length
    tree = sample(Lariat(), nodes, frames=frames, nodes_per_frame=0.1 * nodes / frames, noise=1e-4, seed=3)
    return parse(tree)


def floor(doc) -> dict[str, np.ndarray]:
    """One least-squares fit of degree DEGREE per side per frame on the WINDOW nodes beyond GAP
    nodes from the kink: the limits of X, X_s, X_t and sigma at the kink, every frame at once."""
    f = doc.fields
    s, s0 = f.s, doc.track.s0
    k = np.searchsorted(s, s0)  # the first node past the kink
    powers = np.arange(DEGREE + 1)
    out = {}
    for side, first in (("plus", k + GAP), ("minus", k - GAP - WINDOW)):
        index = np.clip(first[:, None] + np.arange(WINDOW), 0, s.size - 1)  # (m, WINDOW)
        h = s[index] - s0[:, None]
        V = h[..., None] ** powers  # (m, WINDOW, DEGREE + 1)
        fit = np.linalg.pinv(V)  # (m, DEGREE + 1, WINDOW)
        frames = np.arange(s0.size)[:, None]
        fields = [f.X[frames, index], f.X_t[frames, index], f.sigma[frames, index][..., None]]
        values = np.concatenate(fields, -1)
        c = fit @ values  # (m, DEGREE + 1, 7)
        out[side] = {"X": c[:, 0, :3], "X_s": c[:, 1, :3], "X_t": c[:, 0, 3:6], "sigma": c[:, 0, 6]}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10_000)
    parser.add_argument("--nodes", type=int, default=1_000)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="2,000 frames × 500 nodes, one run")
    args = parser.parse_args()
    if args.quick:
        args.frames, args.nodes, args.repeat = 2_000, 500, 1
    m, n, r = args.frames, args.nodes, args.repeat
    doc = record(m, n)
    f = doc.fields
    size = f.X.nbytes + f.X_t.nbytes + f.sigma.nbytes
    fixed = Settings(degree=DEGREE, window=WINDOW, gap=GAP)
    t_floor = best(lambda: floor(doc), r)
    t_fixed = best(lambda: extract(doc, fixed), r)
    t_adaptive = best(lambda: extract(doc), r)
    used = extract(doc).info["frames"]["used"]
    print(f"record: {m} frames × {n} nodes ({size / 1e6:.0f} MB of fields), {used} frames extracted")
    print(f"  floor: one least-squares fit per side per frame  {t_floor:8.2f} s")
    print(
        f"  extraction, every setting given                  {t_fixed:8.2f} s  "
        f"({t_fixed / t_floor:5.1f}x the floor)"
    )
    print(
        f"  extraction, adaptive (the defaults)              {t_adaptive:8.2f} s  "
        f"({t_adaptive / t_floor:5.1f}x the floor, target <= 5x)"
    )
    fewer_frames = record(m // 10, n)
    fewer_nodes = record(m, n // 10)
    t_frames = best(lambda: extract(fewer_frames), r)
    t_nodes = best(lambda: extract(fewer_nodes), r)
    print(
        f"  adaptive at {m // 10} frames: {t_frames:.2f} s; slope over the decade of frames "
        f"{math.log10(t_adaptive / t_frames):.2f} (1 is linear)"
    )
    print(
        f"  adaptive at {n // 10} nodes: {t_nodes:.2f} s; slope over the decade of nodes "
        f"{math.log10(t_adaptive / t_nodes):.2f} (1 is linear)"
    )
    p_small, p_full = peak(lambda: extract(fewer_frames)), peak(lambda: extract(doc))
    print(
        f"  peak memory beyond the document: {p_small / 1e6:.0f} MB at {m // 10} frames, "
        f"{p_full / 1e6:.0f} MB at {m} frames (the fields: {size / 1e7:.0f} and {size / 1e6:.0f} MB)"
    )


if __name__ == "__main__":
    main()
