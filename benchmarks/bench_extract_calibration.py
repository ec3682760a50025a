"""Calibration of the extracted uncertainties on simulated discrete chains with a known answer.

    PYTHONPATH=. python benchmarks/bench_extract_calibration.py [--quick]

Independent seeded simulations (jumpcheck.exact.chains): Cayley's chain drawn
from a heap (dashpot links, jerky and stiff variants, noise) and a kink
running along a taut chain (stiff links, untracked, noise, dispersive with
bending joints, damped joints, a strong wake, a coarse chain), all extracted
with the default (adaptive) settings. For P, E and the one-sided limits
(X_t, sigma) the script prints

- ``out``: the fraction of frames whose actual error exceeds 3δ (the
  project's COVERAGE), target at most 5-10 %;
- ``sharp``: median δ over median actual error (1.5 for errors normal with
  standard deviation δ), target at most about 3;

(E's δ uses the correlation of each vector limit's error that the extraction
records, see jumpcheck.uncertainty: a kink's E sees the velocities' error
along the tangents only, and the wake's ripple lies across them.)

then the targets of the extraction issue measured in the same run: the
Cayley record mean of E against ½μv³ and of P against μv² (the record mean
weights frames by 1/δ², with a batch-means standard error; see
jumpcheck.extraction.record_mean), the frames outside 3δ there (a per-frame
verdict fails on any of them), the kink's mean P, median δP and speed against
σ and c, and, when shared/data is beside the repository (development only),
the MuJoCo kink's median |P|/σ.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from jumpcheck.exact.chains import Chain, cayley, kink
from jumpcheck.exact.study import Calibration, compare_run
from jumpcheck.extraction import Settings, record_mean

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "mujoco_kink_fields.npz"


def cases(quick: bool):
    """(name, simulation, settings): independent seeds, each with its own rotation and noise."""
    kink_chain = Chain(n_links=200, length=2.0, mu=0.08)
    bend = Chain(n_links=200, length=2.0, mu=0.08, bending=0.5)
    out = [
        ("cayley, dashpot links", lambda: cayley(seed=1), None),
        (
            "cayley, weak dashpots",
            lambda: cayley(Chain(300, 3.0, 1.0, stiffness=300.0, damping=0.5), seed=2),
            None,
        ),
        ("cayley, noise 1e-3", lambda: cayley(noise=1e-3, seed=3), None),
        ("kink, stiff links", lambda: kink(kink_chain, seed=4), None),
        ("kink, tracked", lambda: kink(kink_chain, track=None, seed=5), None),
        ("kink, noise 1e-3", lambda: kink(kink_chain, noise=1e-3, seed=6), None),
        (
            "kink, dispersive (bending)",
            lambda: kink(bend, track="exact", seed=7),
            Settings(frames=slice(0, 300)),
        ),
        (
            "kink, damped joints",
            lambda: kink(
                Chain(200, 2.0, 0.08, damping=1.0, bending=0.5, bending_damping=1.0), track="exact", seed=8
            ),
            Settings(frames=slice(0, 300)),
        ),
        ("kink, strong wake (u = 1)", lambda: kink(kink_chain, u=1.0, seed=9), None),
    ]
    if not quick:
        out += [
            (
                "cayley, stiff links",
                lambda: cayley(Chain(400, 4.0, 1.0, stiffness=1000.0, damping=1.0), seed=10),
                None,
            ),
            ("kink, coarse (80 links)", lambda: kink(Chain(80, 0.8, 0.08), frames=200, seed=11), None),
            ("kink, noise 3e-3, tracked", lambda: kink(kink_chain, noise=3e-3, track=None, seed=12), None),
        ]
    return out


#: simulations whose one-sided limits the continuum answer does not give (a kink that dissipates
#: in damped joints runs in another state; only its P = 0 and E = the dissipated power are known)
NO_LIMITS = {"kink, damped joints"}


def _limits(run, result):
    """(error, δ) norms of the velocity and tension limits of each fitted side, per frame."""
    out = []
    frames = result.frames
    for side in ("plus", "minus"):
        answer = run.answer[side]
        if answer is None:
            continue
        for name in ("X_t", "sigma"):
            value = np.asarray(result.tree[side][name])
            delta = np.asarray(result.tree[side]["uncertainty"][name])
            error = np.abs(value - answer[name][frames])
            if error.ndim > 1:
                error, delta = np.linalg.norm(error, axis=1), np.linalg.norm(delta, axis=1)
            out.append((error, delta))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer simulations")
    args = parser.parse_args()
    start = time.perf_counter()
    header = (
        f"{'simulation':<28} {'frames':>6} {'P out':>6} {'sharp':>6} {'E out':>6} {'sharp':>6} "
        f"{'X_t,σ out':>9} {'sharp':>6} {'sim s':>6} {'ext s':>6}"
    )
    print(header)
    print("-" * len(header))
    pooled = {"P": ([], []), "E": ([], []), "limits": ([], [])}
    jump_E: tuple[list, list] = ([], [])
    targets = {}
    for name, simulate, settings in cases(args.quick):
        t0 = time.perf_counter()
        run = simulate()
        t1 = time.perf_counter()
        comparison, result = compare_run(run, settings)
        t2 = time.perf_counter()
        scale = run.answer["scale"]
        eP = np.linalg.norm(comparison.P - comparison.P_exact, axis=1)
        rP = comparison.radius_P
        eE = np.abs(comparison.E - comparison.E_exact)
        cP, cE = Calibration.of(eP, rP), Calibration.of(eE, comparison.dE)
        rows = [("P", (eP, rP)), ("E", (eE, comparison.dE))]
        if name in NO_LIMITS:
            limits_text = f"{'—':>9} {'—':>6}"
        else:
            lim = _limits(run, result)
            eL, dL = np.concatenate([e for e, _ in lim]), np.concatenate([d for _, d in lim])
            cL = Calibration.of(eL, dL)
            rows.append(("limits", (eL, dL)))
            limits_text = f"{cL.outside:>9.3f} {cL.sharpness:>6.2f}"
        for key, (e, d) in rows:
            pooled[key][0].append(e)
            pooled[key][1].append(d)
        if name not in NO_LIMITS:
            jump_E[0].append(eE)
            jump_E[1].append(comparison.dE)
        print(
            f"{name:<28} {cP.frames:>6} {cP.outside:>6.3f} {cP.sharpness:>6.2f} {cE.outside:>6.3f} "
            f"{cE.sharpness:>6.2f} {limits_text} {t1 - t0:>6.2f} {t2 - t1:>6.2f}"
        )
        targets[name] = (run, comparison, result, scale)
    print("-" * len(header))
    for key, (e, d) in pooled.items():
        c = Calibration.of(np.concatenate(e), np.concatenate(d))
        print(
            f"pooled {key:<8} frames {c.frames:>6}: outside 3δ {c.outside:.3f} (target ≤ 0.05-0.10), "
            f"median δ / median error {c.sharpness:.2f} (target ≤ 3)"
        )

    c = Calibration.of(np.concatenate(jump_E[0]), np.concatenate(jump_E[1]))
    print(
        f"pooled E without {', '.join(sorted(NO_LIMITS))} (its answer is the run's dissipation, which the "
        f"string's E does not reach): outside 3δ {c.outside:.3f}, median δ / median error {c.sharpness:.2f}"
    )

    print("\ntargets (default settings)")
    run, comparison, result, scale = targets["cayley, dashpot links"]
    mean_E, se_E, n_eff = record_mean(comparison.E, comparison.dE)
    mean_P, _, _ = record_mean(comparison.P, np.abs(comparison.dP))
    # ½μv³ with the chain's own μ = 1 (the document's density is the strained one, μ / (1 + ε))
    half = scale["E"]
    outside = np.mean(np.linalg.norm(comparison.P, axis=1) > 3 * comparison.radius_P)
    print(
        f"  cayley (300 nodes, dashpot links, v = 1, mu = 1): record-mean E / (½μv³) = {mean_E / half:.4f} "
        f"± {se_E / half:.4f} (n_eff {n_eff:.0f}; target within 0.03 of 1), |mean P| / μv² = "
        f"{np.linalg.norm(mean_P) / scale['P']:.4f} (target ≤ 0.03); plain mean E / (½μv³) "
        f"{np.mean(comparison.E) / half:.4f}; frames with |P| > 3δP: {outside:.3f}, "
        f"with |E - ½μv³/(1+ε)| > 3δE: "
        f"{np.mean(np.abs(comparison.E - comparison.E_exact) > 3 * comparison.dE):.3f}"
    )
    run, comparison, result, scale = targets["kink, stiff links"]
    sigma, c = scale["P"], run.answer["s0_dot"][0]
    speed = np.mean(result.tree["jump"]["s0_dot"])
    mean_P, _, _ = record_mean(comparison.P, np.abs(comparison.dP))
    print(
        f"  kink (200 links): |mean P| / σ = {np.linalg.norm(mean_P) / sigma:.5f} (target ≤ 0.02), "
        f"median δP / σ = {np.median(comparison.radius_P) / sigma:.5f} (target ≤ 0.10), "
        f"kink speed / c - 1 = {speed / c - 1:+.5f} (target within ±0.015)"
    )
    run, comparison, result, scale = targets["kink, tracked"]
    speed = np.mean(result.tree["jump"]["s0_dot"])
    mean_P, _, _ = record_mean(comparison.P, np.abs(comparison.dP))
    print(
        f"  kink, tracked: |mean P| / σ = {np.linalg.norm(mean_P) / sigma:.5f}, "
        f"median δP / σ = {np.median(comparison.radius_P) / sigma:.5f}, speed / c - 1 = {speed / c - 1:+.5f}"
    )
    if SHARED.exists():
        from jumpcheck import extract
        from jumpcheck.documents import load
        from jumpcheck.exact.study import _supplies

        mujoco = extract(load(SHARED), Settings(frames=slice(39, 306)))
        P, _, dP, _ = _supplies(mujoco.tree)
        tension = 1.21
        print(
            f"  MuJoCo kink (shared/data, frames 39-305, development only): median |P| / σ = "
            f"{np.median(np.linalg.norm(P, axis=1)) / tension:.5f} (target ≤ 0.02), median δP / σ = "
            f"{np.median(np.linalg.norm(dP, axis=1)) / tension:.5f}, frames with |P| > 3δP: "
            f"{np.mean(np.linalg.norm(P, axis=1) > 3 * np.linalg.norm(dP, axis=1)):.3f}, kink speed "
            f"{np.mean(mujoco.tree['jump']['s0_dot']):.5f} m/s (theory 3.88915, simulator 3.88801)"
        )
    print(f"\n{time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
