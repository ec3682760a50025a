"""Bodies derived from a Lagrangian (issue 17) against the hand-written bodies, side by side in one run.

For the string and the elastica it generates N = 10⁶ random one-sided states
(column-major, as the engine hands them to the bodies) and times, best of
several interleaved runs:

- *body*: ``evaluate(state)`` with every check, and its supplies (P, W, E, D,
  A, and R), for the hand-written body and for the body made from the built-in
  model (``jumpcheck.lagrangian.body.model_body``: the generated kernels);
- *boosts*: ``evaluate(state, checks=False)`` and the supplies, what each
  Galilean boost and the rotation re-evaluate;
- *check()*: ``jumpcheck.check`` of the same states as a document, end to end
  (validation, chunks, declared supplies, the three boosts, the rotation,
  statistics), once as ``"body": "string"`` and once as ``"body": "model"``;
- *bulk*: the bulk momentum residual of field extraction at N nodes of random
  jets (its value, scale, variance and change), the hand-written balance
  against the model's derived ``bulk.X`` with its generated sensitivities;
- *extract()*: ``jumpcheck.extract`` of a shipped field document (the lariat on
  200 nodes, the peel), as the body and as the model.

It prints each time and the ratio derived / hand-written (target <= 1.5 for
each), the time to load, derive and compile each model, and checks that the
two bodies' supplies and check residuals agree to 1e-12 relative.

Run: ``python benchmarks/bench_lagrangian.py [--n N] [--repeat R]``. Exit
status 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partial
from pathlib import Path

import numpy as np

import jumpcheck
from jumpcheck.bodies._base import components
from jumpcheck.bodies.elastica import Elastica, ElasticaSide, ElasticaState
from jumpcheck.bodies.string import String, StringSide, StringState
from jumpcheck.extraction._bulk import bulk_balance
from jumpcheck.lagrangian.body import model_body
from jumpcheck.readers import read_tree

TARGET = 1.5
VECTORS = {"string": ("X", "X_s", "X_t"), "elastica": ("X", "X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts")}
#: the jets of the bulk residual, and the field document extracted, per body
BULK = {"string": ("X_s", "X_ss", "X_tt"), "elastica": ("X_s", "X_ss", "X_tt", "X_ssss", "X_ttss")}
FIELDS = {"string": "fields-string-lariat-n200.npz", "elastica": "fields-elastica-peel.npz"}
SAMPLES = Path(__file__).resolve().parents[1] / "samples"


def _f(a: np.ndarray) -> np.ndarray:
    return np.asfortranarray(a)


def _sides(rng, n, name):
    sides = []
    for _ in range(2):
        side = {f: _f(rng.normal(size=(n, 3))) for f in VECTORS[name]}
        side["X_s"] /= np.linalg.norm(side["X_s"], axis=1)[:, None]
        side["sigma"] = rng.normal(size=n)
        sides.append(side)
    return sides


def _states(rng, n, name):
    """The hand-written body's state, the model body's state and the document of the same samples."""
    plus, minus = _sides(rng, n, name)
    s0_dot, t = rng.uniform(-2, 2, n), np.linspace(0.0, 1.0, n)
    mu, params = np.full(1, 1.3), {"M": np.full(1, 0.2), "B": np.full(1, 0.7)} if name == "elastica" else {}
    if name == "string":
        hand = StringState(StringSide(**plus, mu=mu), StringSide(**minus, mu=mu), s0_dot, t, False)
    else:
        sides = ElasticaSide(**plus, mu=mu), ElasticaSide(**minus, mu=mu)
        hand = ElasticaState(*sides, s0_dot, params["M"], params["B"], t, False)
    body = model_body(name)
    side = {"mu": mu, **params}
    derived = body._state_class(
        plus=body._side_class(**plus, **side), minus=body._side_class(**minus, **side), s0_dot=s0_dot, t=t
    )
    document = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": name,
        "params": {"mu": 1.3, **{k: float(v[0]) for k, v in params.items()}},
        "jump": {"s0_dot": s0_dot, "t": t},
        "plus": plus,
        "minus": minus,
        "supplies": {"P": np.zeros(3)},
    }
    return hand, derived, document


def _agreement(hand_body, hand_state, body, state) -> float:
    """The largest difference of the supplies and residuals, relative to each one's scale."""
    want, got = hand_body.evaluate(hand_state), body.evaluate(state)
    pairs = [(got.supplies()[k], q) for k, q in want.supplies().items()]
    for check, result in want.checks.items():
        if not isinstance(result, str):
            pairs += list(zip(components(got.checks[check]), components(result), strict=True))
    worst = 0.0
    for a, b in pairs:
        err = np.abs(a.value - b.value).reshape(b.value.shape[0], -1).max(axis=1)
        worst = max(worst, float(np.max(err / np.maximum(b.scale, 1e-300))))
    return worst


def _jets(rng, n, name):
    """Random jets of the bulk residual at n nodes (500 windows of n / 500 nodes): value, stat, change."""
    shape = (500, max(n // 500, 1))
    jets = {k: tuple(rng.normal(size=(*shape, 3)) for _ in range(3)) for k in BULK[name]}
    jets.update({k: tuple(rng.normal(size=(*shape, 1)) for _ in range(3)) for k in ("sigma", "sigma_s")})
    return jets


def _bulk(balance, jets, params):
    return balance.evaluate(jets, params)


def _extract(tree):
    return jumpcheck.extract(tree)


def _supplies(body, state, checks):
    return body.evaluate(state, checks=checks).supplies()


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
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(2026)
    ok = True
    print(f"N = {args.n:,} samples, best of {args.repeat} interleaved runs; ratio = derived / hand-written")
    for name, hand_body in (("string", String), ("elastica", Elastica)):
        t0 = time.perf_counter()
        body = model_body(name)  # load, derive, generate and compile the kernels, register
        setup = time.perf_counter() - t0
        hand, derived, document = _states(rng, args.n, name)
        model_document = {**document, "body": "model", "model": name}
        worst = _agreement(hand_body, hand, body, derived)
        jets = _jets(rng, args.n, name)
        params = {"mu": 1.3, "M": 0.2, "B": 0.7} if name == "elastica" else {"mu": 1.3}
        balances = bulk_balance(hand_body), bulk_balance(body)
        for a, b in zip(*(balance.evaluate(jets, params) for balance in balances), strict=True):
            worst = max(worst, float(np.max(np.abs(a - b)) / np.max(np.abs(a))))
        fields = read_tree(str(SAMPLES / FIELDS[name]))
        model_fields = {**fields, "body": "model", "model": name}
        runs = {
            "body": (partial(_supplies, hand_body, hand, True), partial(_supplies, body, derived, True)),
            "boosts": (partial(_supplies, hand_body, hand, False), partial(_supplies, body, derived, False)),
            "check()": (partial(jumpcheck.check, document), partial(jumpcheck.check, model_document)),
            "bulk": tuple(partial(_bulk, balance, jets, params) for balance in balances),
            "extract()": (partial(_extract, fields), partial(_extract, model_fields)),
        }
        times = {key: ([], []) for key in runs}
        for _ in range(args.repeat):
            for key, (h, d) in runs.items():
                times[key][0].append(best(h, 1))
                times[key][1].append(best(d, 1))
        parts = []
        for key, (h, d) in times.items():
            ratio = min(d) / min(h)
            ok &= ratio <= TARGET
            parts.append(f"{key} {min(h) * 1e3:6.0f} / {min(d) * 1e3:6.0f} ms = {ratio:4.2f}")
        ok &= worst <= 1e-12
        print(f"{name:9s} " + "   ".join(parts[:3]))
        print(f"{'':9s} " + "   ".join(parts[3:]) + f"   (target <= {TARGET})")
        print(f"{'':9s} max rel. difference {worst:.1e}   load+derive+compile+register {setup * 1e3:.0f} ms")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
