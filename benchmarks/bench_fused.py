"""How close numpy itself comes to issue 15's in-process target: the same report, hand-fused.

``bench_validate.py`` measures ``jumpcheck.check()`` against a floor that computes P
and E only. This script writes, for the string and the elastica, what the report of
``bench_validate``'s data needs — every check that applies, every supply with its
statistics, the Galilean and rotation comparisons on the same subsample — as plain
numpy with no framework: one function per body, column-major chunks of 65,536
samples, each quantity formed once, sums in place. It first checks that its numbers
are jumpcheck's (checks' largest residuals and worst samples, the supplies' means,
minima and maxima, the invariance verdicts and their subsample) and then times, in
alternation, the floor, this fused version and ``jumpcheck.check()`` on 10⁶ samples.

The fused version is what numpy allows for this report without jumpcheck's structure
(kernels per side, a Term per check with its scale, one accumulator per check): if it
is itself near 3x the floor, the target is one numpy cannot meet, whatever the structure.

Run: ``python benchmarks/bench_fused.py [--n 1000000] [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_validate as bv  # noqa: E402

import jumpcheck  # noqa: E402
from jumpcheck.documents import parse  # noqa: E402
from jumpcheck.invariance import DEFAULT_ROTATION as Q  # noqa: E402
from jumpcheck.tolerances import ATOL, RTOL  # noqa: E402

CHUNK, BLOCK, STRIDE = 65_536, 1024, 8


def _sq(a):
    return np.einsum("ij,ij->i", a, a)


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _mul(c, v):
    return c[:, None] * v


class _Check:
    """Largest |r|, largest |r|/scale and the worst sample of one residual component."""

    def __init__(self):
        self.r = self.scaled = self.worst_ratio = 0.0
        self.worst = 0

    def add(self, offset, r, scale):
        q = r / (ATOL + RTOL * scale)
        i = int(np.argmax(q))
        self.r = max(self.r, float(r.max()))
        self.scaled = max(self.scaled, float((r / scale).max()))
        if q[i] > self.worst_ratio:
            self.worst_ratio, self.worst = float(q[i]), offset + i


class _Stat:
    """A supply's exact mean (fixed blocks summed exactly), min and max."""

    def __init__(self):
        self.sums, self.count, self.lo, self.hi = [], 0, None, None

    def add(self, x, defined=None):
        if defined is not None:
            x = np.where(defined.reshape(-1, *([1] * (x.ndim - 1))), x, 0.0)
        full = x.shape[0] // BLOCK * BLOCK
        self.sums.append(x[:full].reshape(-1, BLOCK, *x.shape[1:]).sum(axis=1))
        if full < x.shape[0]:
            self.sums.append(x[full:].sum(axis=0, keepdims=True))
        kept = x if defined is None else x[defined]
        self.count += kept.shape[0]
        if not kept.shape[0]:
            return
        lo, hi = kept.min(axis=0), kept.max(axis=0)
        self.lo = lo if self.lo is None else np.minimum(self.lo, lo)
        self.hi = hi if self.hi is None else np.maximum(self.hi, hi)

    def mean(self):
        s = np.concatenate(self.sums).reshape(-1, *np.shape(self.lo))
        if s.ndim == 1:
            return math.fsum(s.tolist()) / self.count
        return np.array([math.fsum(col) for col in s.T.tolist()]) / self.count


# ---- each body's supplies (value, scale) and checks (residual, scale), fused ------------------
def _string_supplies(p, m, s0, mu):
    """P, W, E, D with their scales (eqs. momentumjump, energyjump); the norms and X_t·X_t too."""
    ms0 = mu * s0
    a_ms0 = np.abs(ms0)
    Xt2p, Xt2m = _sq(p["X_t"]), _sq(m["X_t"])
    Xsn = np.sqrt(_sq(p["X_s"])), np.sqrt(_sq(m["X_s"]))
    Xtn = np.sqrt(Xt2p), np.sqrt(Xt2m)
    P = _mul(p["sigma"], p["X_s"])
    P += _mul(ms0, p["X_t"])
    P -= _mul(m["sigma"], m["X_s"])
    P -= _mul(ms0, m["X_t"])
    Ps = np.abs(p["sigma"]) * Xsn[0]
    Ps += a_ms0 * Xtn[0]
    Ps += np.abs(m["sigma"]) * Xsn[1]
    Ps += a_ms0 * Xtn[1]
    terms_p = (p["sigma"] * _dot(p["X_s"], p["X_t"]), 0.5 * ms0 * Xt2p)
    terms_m = (m["sigma"] * _dot(m["X_s"], m["X_t"]), 0.5 * ms0 * Xt2m)
    return _derived(P, Ps, terms_p, terms_m, p, m, s0, Xtn), {"X_s_norm": Xsn, "X_t_norm": Xtn}


def _elastica_supplies(p, m, s0, mu, M, B):
    """P, R, W, E, D with their scales (eqs. momentumjumpelastica, momentumjumpelasticatorque,
    energyjumpelastica); the norms and squares too."""
    ms0, Ms0 = mu * s0, M * s0
    sq = {f: (_sq(p[f]), _sq(m[f])) for f in ("X_s", "X_ss", "X_sss", "X_t", "X_ts", "X_tts")}
    nrm = {f: (np.sqrt(a), np.sqrt(b)) for f, (a, b) in sq.items()}
    P = np.zeros_like(p["X_t"])
    Ps = np.zeros_like(s0)
    R = np.zeros_like(p["X_t"])
    Rs = np.zeros_like(s0)
    terms = []
    for k, (side, op) in enumerate(((p, np.add), (m, np.subtract))):
        for c, f in ((side["sigma"], "X_s"), (ms0, "X_t"), (M, "X_tts"), (-B, "X_sss")):
            c = np.broadcast_to(c, s0.shape)
            op(P, _mul(c, side[f]), out=P)
            Ps += np.abs(c) * nrm[f][k]
        for c, f in ((B, "X_ss"), (Ms0, "X_ts")):
            c = np.broadcast_to(c, s0.shape)
            op(R, _mul(c, side[f]), out=R)
            Rs += np.abs(c) * nrm[f][k]
        X_t = side["X_t"]
        terms.append(
            (
                side["sigma"] * _dot(side["X_s"], X_t),
                0.5 * ms0 * sq["X_t"][k],
                M * _dot(side["X_tts"], X_t),
                -B * _dot(side["X_sss"], X_t),
                B * _dot(side["X_ss"], side["X_ts"]),
                0.5 * Ms0 * sq["X_ts"][k],
                0.5 * B * s0 * sq["X_ss"][k],
            )
        )
    out = _derived(P, Ps, terms[0], terms[1], p, m, s0, nrm["X_t"])
    out["R"] = (R, Rs)
    return out, {**{f"{f}_norm": v for f, v in nrm.items()}, **{f"{f}_sq": v for f, v in sq.items()}}


def _derived(P, Ps, terms_p, terms_m, p, m, s0, Xtn):
    """W from its terms, E = W - ½ P·(X_t+ + X_t-) and D = W - P·w (docs/reference/spec.md §3), with
    scales."""
    W = terms_p[0].copy()
    Ws = np.abs(terms_p[0])
    for t in terms_p[1:]:
        W += t
        Ws += np.abs(t)
    for t in terms_m:
        W -= t
        Ws += np.abs(t)
    Pn = np.sqrt(_sq(P))
    V = p["X_t"] + m["X_t"]
    E = W - 0.5 * _dot(P, V)
    Es = Ws + Pn * (0.5 * (Xtn[0] + Xtn[1]))
    w = V + _mul(s0, p["X_s"])
    w += _mul(s0, m["X_s"])
    w *= 0.5
    D = W - _dot(P, w)
    Ds = Ws + Pn * np.sqrt(_sq(w))
    return {"P": (P, Ps), "W": (W, Ws), "E": (E, Es), "D": (D, Ds)}


def _string_checks(checks, a, p, m, s0, known):
    Xsn, Xtn = known["X_s_norm"], known["X_t_norm"]
    checks["position"].add(a, np.sqrt(_sq(p["X"] - m["X"])), np.sqrt(_sq(p["X"])) + np.sqrt(_sq(m["X"])))
    v = p["X_t"] - m["X_t"]
    v += _mul(s0, p["X_s"])
    v -= _mul(s0, m["X_s"])
    as0 = np.abs(s0)
    checks["velocity_compatibility"].add(a, np.sqrt(_sq(v)), Xtn[0] + as0 * Xsn[0] + Xtn[1] + as0 * Xsn[1])
    for n in Xsn:
        checks["inextensibility"].add(a, np.abs(n - 1.0), n + 1.0)


def _elastica_checks(checks, a, p, m, s0, known):
    _string_checks(checks, a, p, m, s0, known)
    n, sq = (lambda f: known[f"{f}_norm"]), (lambda f: known[f"{f}_sq"])
    for k, side in enumerate((p, m)):
        length = n("X_s")[k]
        X_s = side["X_s"]
        acc = checks["inextensibility_derivatives"]
        acc.add(a, np.abs(_dot(X_s, side["X_ss"])), length * n("X_ss")[k])
        acc.add(a, np.abs(_dot(X_s, side["X_ts"])), length * n("X_ts")[k])
        acc.add(a, np.abs(_dot(X_s, side["X_tts"]) + sq("X_ts")[k]), length * n("X_tts")[k] + sq("X_ts")[k])
        acc.add(a, np.abs(_dot(X_s, side["X_sss"]) + sq("X_ss")[k]), length * n("X_sss")[k] + sq("X_ss")[k])
    # where [[X_s]] = 0 the tangent rate is checked; where it jumps at every sample it is n/a
    kink = np.sqrt(_sq(p["X_s"] - m["X_s"]))
    smooth = kink <= ATOL + RTOL * (n("X_s")[0] + n("X_s")[1])
    if smooth.any():
        rate = p["X_ts"] - m["X_ts"] + _mul(s0, p["X_ss"] - m["X_ss"])
        scale = n("X_ts")[0] + n("X_ts")[1] + np.abs(s0) * (n("X_ss")[0] + n("X_ss")[1])
        checks["tangent_rate_compatibility"].add(a, np.where(smooth, np.sqrt(_sq(rate)), 0.0), scale)


BODIES = {
    "string": (["position", "velocity_compatibility", "inextensibility"], _string_checks),
    "elastica": (
        [
            "position",
            "velocity_compatibility",
            "inextensibility",
            "inextensibility_derivatives",
            "tangent_rate_compatibility",
        ],
        _elastica_checks,
    ),
}


def _supplies(body, p, m, s0, params):
    if body == "string":
        return _string_supplies(p, m, s0, params["mu"])
    return _elastica_supplies(p, m, s0, params["mu"], params["M"], params["B"])


def _copies(side: dict, idx: np.ndarray, boosts: list[np.ndarray]) -> dict:
    """The samples ``idx`` of a side under each boost and then rotated by Q, one after the other."""
    out, k4 = {}, idx.size
    for key, x in side.items():
        x = np.take(x.T, idx, axis=-1).T if x.ndim == 2 else x[idx]
        if key == "X_t":
            parts = [x + C for C in boosts] + [(Q @ x.T).T]
        elif x.ndim == 2:
            parts = [x, x, x, (Q @ x.T).T]
        else:
            parts = [x] * 4
        stacked = np.empty((4 * k4, *x.shape[1:]), order="F")
        for i, part in enumerate(parts):
            stacked[i * k4 : (i + 1) * k4] = part
        out[key] = stacked
    return out


def fused(tree: dict, body: str, chunk: int = CHUNK) -> dict:
    """Every number of the report that applies to ``bench_validate``'s data, fused."""
    names, add_checks = BODIES[body]
    params, s0_all = tree["params"], tree["jump"]["s0_dot"]
    n = s0_all.shape[0]
    checks = {k: _Check() for k in names}
    stats = {k: _Stat() for k in ("P", "R", "W", "E", "D", "G") if body == "elastica" or k != "R"}
    invariant = [k for k in ("P", "R", "E", "D") if k in stats]
    change = {k: 0.0 for k in (*invariant, "W")}
    v = math.sqrt(max(float(_sq(tree[s]["X_t"]).max()) for s in ("plus", "minus")))
    boosts = [v * e for e in np.eye(3)]
    boosted = 0
    for a in range(0, n, chunk):
        b = min(n, a + chunk)
        p = {k: np.asfortranarray(x[a:b]) for k, x in tree["plus"].items()}
        m = {k: np.asfortranarray(x[a:b]) for k, x in tree["minus"].items()}
        s0 = s0_all[a:b]
        sup, known = _supplies(body, p, m, s0, params)
        add_checks(checks, a, p, m, s0, known)
        speed = np.abs(s0)
        moving = speed > 0
        G = np.divide(sup["E"][0], speed, out=np.zeros(b - a), where=moving)
        for k, st in stats.items():
            st.add(G, moving) if k == "G" else st.add(sup[k][0])
        # the boosts and the rotation on every STRIDE-th block of BLOCK samples, stacked
        idx = np.flatnonzero((np.arange(a, b) // BLOCK) % STRIDE == 0)
        k4 = idx.size
        boosted += k4

        sides = (_copies(p, idx, boosts), _copies(m, idx, boosts))
        sup4, _ = _supplies(body, *sides, np.tile(s0[idx], 4), params)
        base = {k: (x[idx], s[idx]) for k, (x, s) in sup.items()}
        P_norm = np.sqrt(_sq(base["P"][0]))
        for i, C in enumerate(boosts):
            sl = slice(i * k4, (i + 1) * k4)
            for k in invariant:
                (x, xs), y, ys = base[k], sup4[k][0][sl], sup4[k][1][sl]
                d = np.sqrt(_sq(y - x)) if y.ndim == 2 else np.abs(y - x)
                change[k] = max(change[k], float((d / (ATOL + RTOL * (xs + ys))).max()))
            (x, xs), y, ys = base["W"], sup4["W"][0][sl], sup4["W"][1][sl]
            d = np.abs(y - x - base["P"][0] @ C)
            bound = ATOL + RTOL * (xs + ys + P_norm * np.linalg.norm(C))
            change["W"] = max(change["W"], float((d / bound).max()))
        sl = slice(3 * k4, 4 * k4)
        for k in change:
            (x, xs), y, ys = base[k], sup4[k][0][sl], sup4[k][1][sl]
            d = np.sqrt(_sq(y - x @ Q.T)) if y.ndim == 2 else np.abs(y - x)
            change[k] = max(change[k], float((d / (ATOL + RTOL * (xs + ys))).max()))
    return {"checks": checks, "stats": stats, "invariant": max(change.values()) <= 1.0, "boosted": boosted}


def agree(ours: dict, report) -> float:
    """The largest relative difference between the fused numbers and jumpcheck's report (raises
    when a worst sample, a count or a verdict differs)."""
    case = report.cases[0]
    verdicts = {c.id: c for c in case.checks}
    worst = 0.0

    def rel(x, y):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return float(np.max(np.abs(x - y) / np.maximum(np.abs(y), 1e-300)))

    for k, c in ours["checks"].items():
        v = verdicts[k]
        if c.r == 0.0 and v.status.value == "n/a":
            continue
        assert v.worst_sample == c.worst, (k, v.worst_sample, c.worst)
        worst = max(worst, rel(c.r, v.max_residual), rel(c.scaled, v.max_scaled_residual))
    for k, st in ours["stats"].items():
        s = case.supplies[k]
        assert s.n_defined == st.count, (k, s.n_defined, st.count)
        worst = max(worst, rel(st.mean(), s.mean), rel(st.lo, s.min), rel(st.hi, s.max))
    for kind, verdict in case.invariance.items():
        assert verdict.passed == ours["invariant"], kind
        assert verdict.n_samples == ours["boosted"], kind
    return worst


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=1_000_000, help="samples (default 10⁶)")
    parser.add_argument("--repeat", type=int, default=5, help="alternating runs (default 5)")
    args = parser.parse_args()
    for body in BODIES:
        small = bv.TREES[body](20_000, seed=1)
        difference = agree(fused(small, body), jumpcheck.check(small))
        print(f"{body:9s} the fused numbers are jumpcheck's to {difference:.1e} relative (n = 20,000)")
        tree = bv.TREES[body](args.n)
        doc = parse(tree)
        floor = bv._floor(body)
        jumpcheck.check(doc)
        runs = {"floor": (floor, (tree,)), "fused": (fused, (tree, body)), "check": (jumpcheck.check, (doc,))}
        times = {name: [] for name in runs}
        for _ in range(args.repeat):
            for name, (fn, fn_args) in runs.items():
                t0 = time.perf_counter()
                fn(*fn_args)
                times[name].append(time.perf_counter() - t0)
        t = {k: min(v) for k, v in times.items()}
        print(
            f"{body:9s} N={args.n:.0e}: floor {t['floor'] * 1e3:.0f} ms, fused numpy "
            f"{t['fused'] * 1e3:.0f} ms ({t['fused'] / t['floor']:.2f}x the floor), jumpcheck.check() "
            f"{t['check'] * 1e3:.0f} ms ({t['check'] / t['floor']:.2f}x; "
            f"{t['check'] / t['fused']:.2f}x fused)",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
