"""Derived kernels (issue 17) against the hand-written bodies, side by side in one run.

For the string and the elastica it generates N = 10⁶ random one-sided states
(column-major, as the engine hands them to the bodies), then times

- the hand-written body: ``evaluate(state)`` (every check it computes) and
  ``supplies()`` (P, E, W, D, R);
- the derived kernels: one generated call per side for the same brackets and
  residuals, their jumps, and E and D from ``jumpcheck.kernels.supplies``.

It prints the time of each (best of several interleaved runs), their ratio
(target <= 1.5), and the time to derive and compile each model. It also
checks that the two agree to 1e-12 relative.

Run: ``python benchmarks/bench_lagrangian.py [--n N] [--repeat R]``. Exit
status 1 when the target is missed.
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partial

import numpy as np

from jumpcheck.bodies.elastica import Elastica, ElasticaSide, ElasticaState
from jumpcheck.bodies.string import String, StringSide, StringState
from jumpcheck.kernels.supplies import dissipation, energy
from jumpcheck.lagrangian import jump, kernels, load_model

TARGET = 1.5

#: the derived conditions that the hand-written bodies also compute
SAME_AS_HANDWRITTEN = {
    "string": ("position", "velocity_compatibility", "inextensibility", "momentum", "energy"),
    "elastica": (
        "position",
        "velocity_compatibility",
        "inextensibility",
        "momentum",
        "torque",
        "energy",
        "inextensibility_derivatives.s",
        "inextensibility_derivatives.t",
        "inextensibility_derivatives.tt",
    ),
}


def _f(a: np.ndarray) -> np.ndarray:
    return np.asfortranarray(a)


def _string_state(rng, n):
    sides = []
    for _ in range(2):
        X_s = rng.normal(size=(n, 3))
        X_s /= np.linalg.norm(X_s, axis=1)[:, None]
        sides.append(
            {
                "X": _f(rng.normal(size=(n, 3))),
                "X_s": _f(X_s),
                "X_t": _f(rng.normal(size=(n, 3))),
                "sigma": rng.normal(size=n),
                "mu": np.full(1, 1.3),
            }
        )
    s0_dot = rng.uniform(-2, 2, n)
    state = StringState(StringSide(**sides[0]), StringSide(**sides[1]), s0_dot, None, False)
    return state, sides, {"s0_dot": s0_dot}


def _elastica_state(rng, n):
    sides = []
    for _ in range(2):
        side = {f: _f(rng.normal(size=(n, 3))) for f in ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts")}
        side |= {"sigma": rng.normal(size=n), "mu": np.full(1, 1.3)}
        sides.append(side)
    M, B, s0_dot = np.full(1, 0.2), np.full(1, 0.7), rng.uniform(-2, 2, n)
    state = ElasticaState(ElasticaSide(**sides[0]), ElasticaSide(**sides[1]), s0_dot, M, B, None, False)
    for side in sides:
        side |= {"M": M, "B": B}
    return state, sides, {"s0_dot": s0_dot}


def handwritten(body, state):
    evaluation = body.evaluate(state)
    return evaluation.supplies(), evaluation.checks


def derived(k, names, plus, minus, common):
    p, m = k.side(names, **plus, **common), k.side(names, **minus, **common)
    out = {n: jump(p[n], m[n]) for n in names if k.derivation.conditions[n].scope == "bracket"}
    P, W = out["momentum"], out["energy"]
    w = 0.5 * (p["velocity_compatibility"].value + m["velocity_compatibility"].value)
    supplies = {"P": P, "W": W, "E": energy(P, W, plus["X_t"], minus["X_t"]), "D": dissipation(P, W, w)}
    if "torque" in out:
        supplies["R"] = out["torque"]
    return supplies, out, p, m


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(2026)
    ok = True
    print(f"N = {args.n:,} samples, best of {args.repeat} interleaved runs")
    for name, body, make in (("string", String, _string_state), ("elastica", Elastica, _elastica_state)):
        t0 = time.perf_counter()
        model = load_model(name)
        k = kernels(model)
        names = SAME_AS_HANDWRITTEN[name]
        k.compiled(names)
        k.compiled()
        setup = time.perf_counter() - t0
        state, (plus, minus), common = make(rng, args.n)
        want, _ = handwritten(body, state)
        got, *_ = derived(k, names, plus, minus, common)
        worst = max(
            float(
                np.max(np.abs(got[s].value - want[s].value).reshape(args.n, -1).max(axis=1) / want[s].scale)
            )
            for s in want
        )
        hand_t, derived_t, full_t = [], [], []
        runs = (
            (hand_t, partial(handwritten, body, state)),
            (derived_t, partial(derived, k, names, plus, minus, common)),
            (full_t, partial(derived, k, k.default, plus, minus, common)),
        )
        for _ in range(args.repeat):
            for times, fn in runs:
                times.append(best(fn, 1))
        ratio = min(derived_t) / min(hand_t)
        ok &= ratio <= TARGET and worst <= 1e-12
        print(
            f"{name:9s} hand-written {min(hand_t) * 1e3:7.1f} ms   derived {min(derived_t) * 1e3:7.1f} ms   "
            f"ratio {ratio:4.2f} (target <= {TARGET})   all derived conditions {min(full_t) * 1e3:7.1f} ms   "
            f"max rel. difference {worst:.1e}   load+derive+compile {setup * 1e3:.0f} ms"
        )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
