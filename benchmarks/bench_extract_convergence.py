"""Convergence of field extraction on the manufactured motions: the table of errors and orders.

    PYTHONPATH=. python benchmarks/bench_extract_convergence.py [--frames 31]

For each motion and setting, the fields are sampled on n = 50, 100, 200, 400
nodes (the frame interval following the node spacing), the limits are
extracted, and the largest errors of P and E over the frames are printed
with the observed order between successive resolutions, the least-squares
order over all four, and the order the method promises. The column ``rel P``
is the largest error of P relative to the motion's tension at the discontinuity; the last
column is the fraction of frames whose true errors lie within 3δ. The cases
marked "default" use the default (adaptive) settings; the summary at the end
checks them against the targets: at n = 400 a relative error of at most
1e-5, and an observed order of at least 3.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from jumpcheck.exact.fields import Cayley, Fold, Lariat, Peel
from jumpcheck.exact.study import RESOLUTIONS, compare, observed_order
from jumpcheck.extraction import Settings, promised_order

QUINTIC = Settings(degree=5, window=16, gap=2, time_degree=5, time_window=17)

CASES = [
    ("lariat (default)", Lariat, {}, Settings()),
    ("lariat, velocities fitted (default)", Lariat, {"X_t": False}, Settings()),
    ("lariat, tracked (default)", Lariat, {"track": False}, Settings()),
    ("lariat, degree 1", Lariat, {}, Settings(degree=1, window=8, gap=3, time_degree=1, time_window=9)),
    ("lariat, degree 3", Lariat, {}, Settings(degree=3, window=16, gap=3, time_degree=3, time_window=13)),
    (
        "lariat, the old fixed defaults",
        Lariat,
        {},
        Settings(degree=2, window=16, gap=3, time_degree=2, time_window=13),
    ),
    ("fold, tension at links (default)", Fold, {"sigma_at_links": True}, Settings()),
    ("cayley, reservoir (default)", Cayley, {}, Settings()),
    ("elastica peel (default)", Peel, {}, Settings()),
    ("elastica peel, fitted + tracked (default)", Peel, {"X_t": False, "track": False}, Settings()),
    ("elastica peel, degree 5", Peel, {}, QUINTIC),
]


def _scale(motion) -> float:
    """The motion's force scale: its tension at the discontinuity (the larger side's)."""
    limits = motion.limits(np.zeros(1))
    tensions = [np.abs(limits[side]["sigma"]).max() for side in ("plus", "minus") if "sigma" in limits[side]]
    return float(max(tensions))


def _order(a: float, b: float) -> str:
    return f"{math.log2(a / b):5.2f}" if a > 0 and b > 0 else "    —"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=31, help="frames per record (default 31)")
    args = parser.parse_args()
    start = time.perf_counter()
    columns = (
        ("n", 4),
        ("frames", 6),
        ("error P", 10),
        ("order", 5),
        ("rel P", 9),
        ("error E", 10),
        ("order", 5),
    )
    header = f"{'case':<42} " + " ".join(f"{c:>{w}}" for c, w in columns) + f" {'in 3δ':>6}"
    print(header)
    print("-" * len(header))
    summary = []
    for name, motion, options, settings in CASES:
        rows = [compare(motion(), n, settings, frames=args.frames, **options) for n in RESOLUTIONS]
        eP = [float(r.error_P.max()) for r in rows]
        eE = [float(r.error_E.max()) for r in rows]
        scale = _scale(motion())
        for i, r in enumerate(rows):
            oP = _order(eP[i - 1], eP[i]) if i else "     "
            oE = _order(eE[i - 1], eE[i]) if i else "     "
            cover = min(r.coverage(3.0))
            label = name if i == 0 else ""
            numbers = f"{r.n:>4} {r.t.size:>6} {eP[i]:>10.3e} {oP} {eP[i] / scale:>9.2e} {eE[i]:>10.3e} {oE}"
            print(f"{label:<42} {numbers} {cover:>6.2f}")
        h = [r.h for r in rows]
        fitted = observed_order(h, eP)
        fitted_E = observed_order(h, eE) if min(eE) > 1e-13 else float("nan")
        promised = promised_order(motion.body, settings, velocities=options.get("X_t", True))
        e_text = "E exact to rounding" if math.isnan(fitted_E) else f"E {fitted_E:.2f}"
        print(f"{'':<42} observed order P {fitted:.2f}, {e_text}; promised {promised}")
        if "(default)" in name:
            summary.append((name, eP[-1] / scale, fitted))
    print("\ntargets with the default settings: relative P error at n = 400 ≤ 1e-5, observed order ≥ 3")
    for name, rel, order in summary:
        verdict = "met" if rel <= 1e-5 and order >= 3 else "MISSED"
        print(f"  {name:<42} rel P {rel:9.2e}  order {order:5.2f}  {verdict}")
    print(f"\n{time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
