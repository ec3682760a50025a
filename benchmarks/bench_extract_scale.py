"""Adaptive extraction at scale against one least-squares fit per side per frame (issue 27).

    PYTHONPATH=. python benchmarks/bench_extract_scale.py [--frames 10000] [--nodes 1000] [--quick]

The record is a noisy manufactured lariat (jumpcheck.exact.fields, velocities and
tension at the nodes, the kink crossing a tenth of the nodes). Measured side by side,
three runs of each in turn (``--runs``), median and range printed, wall-clock and CPU
time (the machine may be shared: CPU time is what the other users change least):

- the floor: for every frame and each side, one vectorized least-squares fit with
  fixed settings (degree 2, the 20 nodes beyond a gap of 5 from the kink) of X, X_t
  and sigma, evaluated at the kink: the least a one-sided-limit estimator with
  fixed settings does (numpy, all frames at once);
- the ladder's least: what the adaptive choice cannot do without, as plain numpy. For
  every frame, each side and every candidate of the default ladder (each gap and window
  within reach, degrees 1 to 4 and the next one), the least-squares coefficients of X,
  X_t and sigma (one product per window width over all its gaps, the orthonormal basis
  of the window's points), each degree's value at the kink, and one statistic per
  candidate and block of 32 frames (the mean square of the value's frame-to-frame
  differences, the first of the several the choice needs: no residuals, no truncation,
  no plateau, no derivatives, no δ). It is a bound from below, not a reference: the
  adaptive extraction cannot cost less than it;
- the extraction with every setting given (``degree=2, window=20, gap=5``);
- the adaptive extraction (the defaults: gap, window and degree chosen per block of
  frames, with calibrated uncertainties);
- linearity: the adaptive extraction's time at a tenth of the frames, as the slope of
  log time against log frames over that decade (and over a decade of nodes);
- memory: the peak of the extraction's allocations (tracemalloc) beyond the document,
  at a tenth of the frames and at all of them (extraction works on chunks of frames).

Targets (issue 27), each a ratio of medians of the same run: the extraction with every
setting given ≤ 5× the floor, the adaptive one ≤ 2× that and ≤ 10× the floor, the slope
over the decade of frames ≤ 1.15, and peak memory at all the frames ≤ 2.5× that at a
tenth (bounded by the chunks, not the record). Each is judged in CPU time (on a shared
machine the wall-clock time depends on what the other users run; both are printed). Exit 1
when one is missed.

The ladder's least is printed as a ratio to the floor, and the adaptive extraction as a
ratio to it, with no target of their own. Where the ladder's least is itself above 10× the
floor, the adaptive extraction's target is below what the default ladder needs, whatever
the implementation of the choice.
"""

from __future__ import annotations

import argparse
import math
import statistics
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
from jumpcheck.extraction._adapt import BLOCK, GAPS, REACH, WINDOWS
from jumpcheck.extraction._fit import vander

DEGREE, WINDOW, GAP = 2, 20, 5


def timed(fn) -> tuple[float, float]:
    """(wall-clock, CPU) seconds of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w0, time.process_time() - c0


def median_range(values: list[float]) -> str:
    """``median (min–max)`` of a few numbers."""
    v = sorted(values)
    return f"{statistics.median(v):8.3g} ({v[0]:.3g}–{v[-1]:.3g})"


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


#: the default ladder's degrees (a string's, docs/reference/spec.md §9) and the next one
DEGREES, TOP = (1, 2, 3, 4), 5


#: frames per chunk of the ladder's least: whole blocks, so that each chunk's windows stay in cache
LADDER_CHUNK = 4 * BLOCK


def ladder_windows() -> tuple[int, list[tuple[int, int]]]:
    """The default ladder's reach in nodes (its largest gap + window) and the (gap, window) pairs
    it fits: each gap within reach of its window, the pair within the reach."""
    reach = max(g + w for g in GAPS for w in WINDOWS if g <= REACH * w)
    return reach, [(g, w) for w in WINDOWS for g in GAPS if g <= REACH * w and g + w <= reach]


def ladder_floor(doc) -> float:
    """The ladder's least (module docstring): every candidate's coefficients, values at the kink
    and one statistic per block of frames, in chunks of whole blocks of frames. Returns a sum of
    the statistics (so that nothing is optimised away)."""
    f = doc.fields
    s, s0 = f.s, doc.track.s0
    m, h = s0.size, s[1] - s[0]
    k = np.searchsorted(s, s0)
    reach, fitted = ladder_windows()
    bases = {}
    for w in WINDOWS:
        half = 0.5 * (w - 1)
        Q, R = np.linalg.qr(vander((np.arange(w) - half) / half, TOP))
        gaps = np.array([g for g, width in fitted if width == w])
        bases[w] = (Q, np.linalg.inv(R), gaps, [d for d in DEGREES if w >= d + 3])
    total = 0.0
    for a in range(0, m - m % BLOCK, LADDER_CHUNK):  # chunks of whole blocks, not frames
        frames = np.arange(a, min(a + LADDER_CHUNK, m - m % BLOCK))
        values = np.concatenate([f.X[frames], f.X_t[frames], f.sigma[frames][..., None]], -1)
        for sign, first in ((1, k[frames]), (-1, k[frames] - 1)):
            strip = np.clip(first[:, None] + sign * np.arange(reach), 0, s.size - 1)
            # (F, 7, reach): each frame's nodes beyond the kink, nearest first
            Y = np.ascontiguousarray(np.swapaxes(values[np.arange(frames.size)[:, None], strip], 1, 2))
            offset = sign * (s[strip[:, 0]] - s0[frames]) / h  # the kink's distance from the first node
            for w, (Q, basis, gaps, degrees) in bases.items():
                half = 0.5 * (w - 1)
                windows = np.take(Y, gaps[:, None] + np.arange(w), axis=2)  # (F, 7, gaps, w)
                # one product of a tall matrix (a stacked product would be F·7 small ones)
                coef = (windows.reshape(-1, w) @ Q).reshape(*windows.shape[:-1], TOP + 1)
                # the kink in each window's variable, the basis there, and each degree's value
                x0 = -(gaps[None, :] + offset[:, None] + half) / half  # (F, gaps)
                terms = vander(x0, TOP) @ basis  # (F, gaps, TOP + 1)
                value = np.cumsum(terms[:, None] * coef, axis=-1)[..., degrees]
                e = value.reshape(-1, BLOCK, *value.shape[1:])
                d = np.diff(e, axis=1)
                total += float(np.einsum("bf...,bf...->b...", d, d).sum())
    return total


#: the targets of issue 27: (what, the ratio's key, the largest it may be)
TARGETS = (
    ("every setting given / the floor", "fixed/floor", 5.0),
    ("adaptive / every setting given", "adaptive/fixed", 2.0),
    ("adaptive / the floor", "adaptive/floor", 10.0),
)
#: linear in frames: the slope of log time over the decade of frames at most this
LINEAR = 1.15
#: bounded memory: the peak at all the frames at most this many times that at a tenth
MEMORY = 2.5


def measure(doc, runs: int) -> dict[str, list[tuple[float, float]]]:
    """(wall, CPU) of the floor, the fixed and the adaptive extraction, ``runs`` times in turn."""
    fixed = Settings(degree=DEGREE, window=WINDOW, gap=GAP)
    out: dict[str, list[tuple[float, float]]] = {"floor": [], "ladder": [], "fixed": [], "adaptive": []}
    for _ in range(runs):
        out["floor"].append(timed(lambda: floor(doc)))
        out["ladder"].append(timed(lambda: ladder_floor(doc)))
        out["fixed"].append(timed(lambda: extract(doc, fixed)))
        out["adaptive"].append(timed(lambda: extract(doc)))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10_000)
    parser.add_argument("--nodes", type=int, default=1_000)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="2,000 frames × 500 nodes")
    args = parser.parse_args()
    if args.quick:
        args.frames, args.nodes = 2_000, 500
    m, n, runs = args.frames, args.nodes, args.runs
    doc = record(m, n)
    f = doc.fields
    size = f.X.nbytes + f.X_t.nbytes + f.sigma.nbytes
    used = extract(doc).info["frames"]["used"]
    times = measure(doc, runs)
    print(f"record: {m} frames × {n} nodes ({size / 1e6:.0f} MB of fields), {used} frames extracted")
    print(f"{runs} runs, median (range)               wall-clock s              CPU s")
    labels = {
        "floor": "floor: one fit per side per frame",
        "ladder": "the ladder's least (no target)",
        "fixed": "extraction, every setting given",
        "adaptive": "extraction, adaptive (the defaults)",
    }
    for key, label in labels.items():
        wall, cpu = zip(*times[key], strict=True)
        print(f"  {label:36s} {median_range(list(wall))}  {median_range(list(cpu))}")
    ratios = {}
    for _, key, _ in TARGETS:
        num, den = key.split("/")
        for clock in (0, 1):
            ratios[key, clock] = [a[clock] / b[clock] for a, b in zip(times[num], times[den], strict=True)]
    missed = []
    for what, key, limit in TARGETS:
        wall, cpu = ratios[key, 0], ratios[key, 1]
        ok = statistics.median(cpu) <= limit
        missed += [] if ok else [what]
        print(
            f"  ratio {what:32s} {median_range(wall)}  {median_range(cpu)}  "
            f"target <= {limit:g}: {'met' if ok else 'missed'}"
        )
    for what, num, den in (
        ("the ladder's least / the floor", "ladder", "floor"),
        ("adaptive / the ladder's least", "adaptive", "ladder"),
    ):
        wall, cpu = ([a[c] / b[c] for a, b in zip(times[num], times[den], strict=True)] for c in (0, 1))
        print(f"  ratio {what:32s} {median_range(wall)}  {median_range(cpu)}  (no target)")
    _, fitted = ladder_windows()
    print(
        f"  the default ladder: {len(fitted)} windows fitted per frame and side, reading "
        f"{sum(w for _, w in fitted)} node values per component (one fit: {WINDOW})"
    )
    fewer_frames = record(m // 10, n)
    fewer_nodes = record(m, n // 10)
    t_full = [statistics.median(t[clock] for t in times["adaptive"]) for clock in (0, 1)]
    by_frames = [timed(lambda: extract(fewer_frames)) for _ in range(runs)]
    by_nodes = [timed(lambda: extract(fewer_nodes)) for _ in range(runs)]
    t_frames = [statistics.median(t[clock] for t in by_frames) for clock in (0, 1)]
    t_nodes = [statistics.median(t[clock] for t in by_nodes) for clock in (0, 1)]
    slope = [math.log10(t_full[clock] / t_frames[clock]) for clock in (0, 1)]
    ok = slope[1] <= LINEAR
    missed += [] if ok else ["linear in frames"]
    print(
        f"  adaptive at {m // 10} frames: {t_frames[0]:.2f} s ({t_frames[1]:.2f} s CPU); slope over "
        f"the decade of frames {slope[0]:.2f} ({slope[1]:.2f} CPU; 1 is linear; target <= {LINEAR:g}: "
        f"{'met' if ok else 'missed'})"
    )
    print(
        f"  adaptive at {n // 10} nodes: {t_nodes[0]:.2f} s ({t_nodes[1]:.2f} s CPU); slope over the "
        f"decade of nodes {math.log10(t_full[0] / t_nodes[0]):.2f} "
        f"({math.log10(t_full[1] / t_nodes[1]):.2f} CPU; 1 is linear)"
    )
    p_small, p_full = peak(lambda: extract(fewer_frames)), peak(lambda: extract(doc))
    ok = p_full <= MEMORY * p_small
    missed += [] if ok else ["bounded memory"]
    print(
        f"  peak memory beyond the document: {p_small / 1e6:.0f} MB at {m // 10} frames, "
        f"{p_full / 1e6:.0f} MB at {m} frames (the fields: {size / 1e7:.0f} and {size / 1e6:.0f} MB; "
        f"target <= {MEMORY:g}x: {'met' if ok else 'missed'})"
    )
    if missed:
        print(f"targets missed: {', '.join(missed)}")
        return 1
    print("every target met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
