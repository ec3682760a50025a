"""Speed and memory of jumpcheck against floors measured in the same run (issues 7, 27).

For each body it generates its own data and prints the ratio of jumpcheck's
time to a floor that does the least the same job needs:

- in-process ``jumpcheck.check()`` on N = 10⁶ samples, against the fused numpy
  reference of ``bench_fused.py`` (every number of the report, written as plain
  numpy with no framework; string and elastica): target <= 1.3x. The ratio to
  one bare numpy expression computing P and E is printed beside it. That bare
  floor was the old target (<= 3x), which numpy cannot meet for a report of
  every check and scale: the fused reference itself is 2.7-3.8x the bare floor.
  The decision (issue 27): one numpy implementation, no compiled kernel,
  because a report must not depend on what happens to be installed; the target
  is the fused reference. The sheet has no fused reference: its ratio to the
  bare floor is printed, with no target;
- end-to-end ``jumpcheck validate`` on an NPZ of N = 10⁶ samples, against
  ``python -c`` loading the NPZ and computing that expression (target <= 2x);
- JSON input of N = 10⁵ samples, against parsing the file with orjson plus
  ``np.asarray`` of every array (target <= 1.5x);
- start-up: ``jumpcheck validate`` of a one-sample file, against
  ``python -c "import numpy"`` (target <= 2x);
- peak RSS of ``validate`` at N = 10⁶, against 2x the input arrays' bytes +
  150 MB (target <= 1).

Many small files (a folder of 2,000 small documents) are ``bench_small_files.py``'s.
It also checks that jumpcheck's P and E equal the floor's to 1e-12 relative.
``--huge`` adds the bounded-memory run: N = 5x10⁷ string samples (an
uncompressed NPZ of ~8 GB, memory-mapped), peak RSS < 2 GB.

Run: ``python benchmarks/bench_validate.py [--quick] [--huge]``. Exit status 1
when a target is missed. Timings are the best of several runs, each floor and
jumpcheck run in alternation (on a shared host the speed drifts over seconds).
"""

from __future__ import annotations

import argparse
import compileall
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import jumpcheck  # noqa: E402
from jumpcheck.containers.json import dumps as tree_to_json  # noqa: E402
from jumpcheck.documents import parse  # noqa: E402
from jumpcheck.writers import write_tree  # noqa: E402

PY = sys.executable
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


# ---- data -------------------------------------------------------------------------------------
def _units(rng, n):
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def string_tree(n: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)

    def side():
        return {
            "X": rng.standard_normal((n, 3)),
            "X_s": _units(rng, n),
            "X_t": rng.standard_normal((n, 3)),
            "sigma": rng.uniform(0.5, 2.0, n),
        }

    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": 0.08},
        "jump": {"s0_dot": rng.standard_normal(n)},
        "plus": side(),
        "minus": side(),
    }


def sheet_tree(n: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    X_a = rng.standard_normal((n, 2, 3))

    def side():
        s = rng.standard_normal((n, 2, 2))
        return {
            "X": rng.standard_normal((n, 3)),
            "X_a": X_a + 0.1 * rng.standard_normal((n, 2, 3)),
            "X_t": rng.standard_normal((n, 3)),
            "sigma": s + s.transpose(0, 2, 1),
        }

    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": 0.2},
        "jump": {"lam0_dot": rng.standard_normal((n, 2)), "lam0_l": rng.standard_normal((n, 2))},
        "plus": side(),
        "minus": side(),
    }


def elastica_tree(n: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)

    def side():
        out = {k: rng.standard_normal((n, 3)) for k in ("X", "X_ss", "X_sss", "X_t", "X_ts", "X_tts")}
        return {**out, "X_s": _units(rng, n), "sigma": rng.uniform(0.5, 2.0, n)}

    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "elastica",
        "params": {"mu": 0.08, "M": 1e-4, "B": 0.02},
        "jump": {"s0_dot": rng.standard_normal(n)},
        "plus": side(),
        "minus": side(),
    }


TREES = {"string": string_tree, "sheet": sheet_tree, "elastica": elastica_tree}

# ---- floors: P and E straight from the arrays, one numpy expression per body -------------------
FLOORS = {
    "string": """
def floor(t):
    p, m, s0, mu = t["plus"], t["minus"], t["jump"]["s0_dot"], t["params"]["mu"]
    d = lambda a, b: np.einsum("ij,ij->i", a, b)
    P = (p["sigma"][:, None] * p["X_s"] + (mu * s0)[:, None] * p["X_t"]
         - m["sigma"][:, None] * m["X_s"] - (mu * s0)[:, None] * m["X_t"])
    E = (p["sigma"] * d(p["X_s"], p["X_t"]) + 0.5 * mu * s0 * d(p["X_t"], p["X_t"])
         - m["sigma"] * d(m["X_s"], m["X_t"]) - 0.5 * mu * s0 * d(m["X_t"], m["X_t"])
         - 0.5 * d(P, p["X_t"] + m["X_t"]))
    return P, E
""",
    "sheet": """
def floor(t):
    j, mu = t["jump"], t["params"]["mu"]
    def side(s):
        X_a = s["X_a"]
        X_l = np.einsum("na,nai->ni", j["lam0_l"], X_a)
        theta = X_l / np.linalg.norm(X_l, axis=1, keepdims=True)
        N = np.cross(X_a[:, 0], X_a[:, 1]); N /= np.linalg.norm(N, axis=1, keepdims=True)
        nu = np.cross(theta, N)
        nu_a = np.einsum("nai,ni->na", X_a, nu)
        V_n = np.einsum("na,na->n", j["lam0_dot"], nu_a)
        T = np.einsum("na,nab,nbi->ni", nu_a, s["sigma"], X_a)
        flux = T + (mu * V_n)[:, None] * s["X_t"]
        kinetic = np.einsum("ni,ni->n", s["X_t"], s["X_t"])
        power = np.einsum("ni,ni->n", T, s["X_t"]) + 0.5 * mu * V_n * kinetic
        return flux, power
    (fp, wp), (fm, wm) = side(t["plus"]), side(t["minus"])
    P = fp - fm
    E = wp - wm - 0.5 * np.einsum("ni,ni->n", P, t["plus"]["X_t"] + t["minus"]["X_t"])
    return P, E
""",
    "elastica": """
def floor(t):
    s0, par = t["jump"]["s0_dot"], t["params"]
    mu, M, B = par["mu"], par["M"], par["B"]
    d = lambda a, b: np.einsum("ij,ij->i", a, b)
    def side(s):
        F = M * s["X_tts"] - B * s["X_sss"] + s["sigma"][:, None] * s["X_s"]
        flux = F + (mu * s0)[:, None] * s["X_t"]
        power = (B * d(s["X_ss"], s["X_ts"]) + d(F, s["X_t"]) + 0.5 * s0 * (
            mu * d(s["X_t"], s["X_t"]) + M * d(s["X_ts"], s["X_ts"]) + B * d(s["X_ss"], s["X_ss"])))
        return flux, power
    (fp, wp), (fm, wm) = side(t["plus"]), side(t["minus"])
    P = fp - fm
    E = wp - wm - 0.5 * d(P, t["plus"]["X_t"] + t["minus"]["X_t"])
    return P, E
""",
}


def _floor(body: str):
    space: dict = {"np": np}
    exec(FLOORS[body], space)
    return space["floor"]


# ---- timing helpers ------------------------------------------------------------------------------
def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def best_of_pairs(floor, ours, repeat: int) -> tuple[float, float]:
    """The best times of ``floor`` and ``ours`` run in alternation: on a shared host the speed
    drifts over seconds, and alternating puts both minima in the same conditions."""
    t_floor, t_ours = [], []
    for _ in range(repeat):
        t_floor.append(best(floor, 1))
        t_ours.append(best(ours, 1))
    return min(t_floor), min(t_ours)


def run(cmd: list[str], repeat: int) -> float:
    """Best wall time of a command over ``repeat`` runs (exit 0 or 1: a report either way)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
        times.append(time.perf_counter() - t0)
        if proc.returncode not in (0, 1):
            raise SystemExit(f"{cmd} failed ({proc.returncode}): {proc.stderr.decode()[-500:]}")
    return min(times)


def alternate(cmds: list[list[str]], repeat: int) -> list[float]:
    """The best wall time of each command, the commands run in turn ``repeat`` times (a floor and
    jumpcheck side by side: on a shared host the speed drifts over seconds)."""
    times = [[] for _ in cmds]
    for _ in range(repeat):
        for cmd, t in zip(cmds, times, strict=True):
            t.append(run(cmd, 1))
    return [min(t) for t in times]


def peak_rss(cmd: list[str]) -> int:
    """Peak RSS in bytes of one run of ``cmd`` (GNU time would do; this needs nothing)."""
    code = textwrap.dedent(f"""
        import resource, subprocess, sys
        subprocess.run({cmd!r}, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    """)
    out = subprocess.run([PY, "-c", code], env=ENV, capture_output=True, text=True, check=True)
    return int(out.stdout) * 1024


def _arrays_bytes(tree: dict) -> int:
    total = 0
    for v in tree.values():
        if isinstance(v, dict):
            total += _arrays_bytes(v)
        elif isinstance(v, np.ndarray):
            total += v.nbytes
    return total


ROWS: list[tuple[str, str, float, float, str]] = []


def record(body: str, what: str, ratio: float, target: float, detail: str) -> None:
    ROWS.append((body, what, ratio, target, detail))
    status = "ok" if ratio <= target else "MISSED"
    print(f"{body:9s} {what:34s} {ratio:6.2f}x  (target <= {target:g}x) {status:6s} {detail}", flush=True)


# ---- the measurements ------------------------------------------------------------------------------
def correctness(body: str, n: int) -> None:
    tree = TREES[body](n, seed=1)
    P, E = _floor(body)(tree)
    case = jumpcheck.check(tree, per_sample=True).cases[0]
    ours_P, ours_E = case.supplies["P"].values, case.supplies["E"].values
    err_P = np.max(np.abs(ours_P - P)) / np.max(np.abs(P))
    err_E = np.max(np.abs(ours_E - E)) / np.max(np.abs(E))
    if max(err_P, err_E) > 1e-12:
        raise SystemExit(f"{body}: P/E differ from the floor: {err_P:.2e}, {err_E:.2e}")
    print(f"{body:9s} P, E equal the floor's to {max(err_P, err_E):.1e} relative (n = {n})", flush=True)


#: check() against the fused reference of bench_fused.py (issue 27)
FUSED_TARGET = 1.3


def in_process(body: str, n: int, repeat: int) -> None:
    import bench_fused  # beside this script; it imports this module for its data and floors

    tree = TREES[body](n)
    doc = parse(tree)
    floor = _floor(body)
    jumpcheck.check(doc)  # the first call imports the engine's modules
    runs = {"floor": lambda: floor(tree), "check": lambda: jumpcheck.check(doc)}
    if body in bench_fused.BODIES:
        runs["fused"] = lambda: bench_fused.fused(tree, body)
    times: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(repeat):  # in alternation: on a shared host the speed drifts over seconds
        for key, fn in runs.items():
            times[key].append(best(fn, 1))
    t = {k: min(v) for k, v in times.items()}
    bare = f"bare P-and-E floor {t['floor'] * 1e3:.0f} ms ({t['check'] / t['floor']:.2f}x)"
    if "fused" not in t:
        print(
            f"{body:9s} {f'check() N={n:.0e} vs the bare floor':34s} {t['check'] / t['floor']:6.2f}x  "
            f"(no fused reference for this body: no target) {t['check'] * 1e3:.0f} ms vs {bare}",
            flush=True,
        )
        return
    record(
        body,
        f"check() N={n:.0e} vs fused",
        t["check"] / t["fused"],
        FUSED_TARGET,
        f"{t['check'] * 1e3:.0f} ms vs fused {t['fused'] * 1e3:.0f} ms; {bare}",
    )


def end_to_end(body: str, n: int, repeat: int, tmp: Path) -> None:
    tree = TREES[body](n)
    path = tmp / f"{body}.npz"
    write_tree(tree, path)
    floor_script = FLOORS[body] + textwrap.dedent(f"""
        z = np.load({str(path)!r}, allow_pickle=False)
        t = {{}}
        for k in z.files:
            node = t
            *ps, leaf = k.split("/")
            for p in ps:
                node = node.setdefault(p, {{}})
            a = z[k]  # each member read once (z[k] reads it again at every access)
            node[leaf] = a if a.ndim else a.item()
        floor(t)
    """)
    t_floor, t_ours = alternate(
        [
            [PY, "-c", "import numpy as np\n" + floor_script],
            [PY, "-m", "jumpcheck", "validate", str(path), "--format", "json"],
        ],
        repeat,
    )
    record(
        body,
        f"validate NPZ N={n:.0e}",
        t_ours / t_floor,
        2,
        f"{t_ours * 1e3:.0f} ms vs {t_floor * 1e3:.0f} ms",
    )
    rss = peak_rss([PY, "-m", "jumpcheck", "validate", str(path), "--format", "json"])
    budget = 2 * _arrays_bytes(tree) + 150 * 2**20
    record(
        body,
        f"peak RSS N={n:.0e}",
        rss / budget,
        1,
        f"{rss / 2**20:.0f} MB vs budget {budget / 2**20:.0f} MB (2x arrays + 150 MB)",
    )


def json_input(body: str, n: int, repeat: int, tmp: Path) -> None:
    path = tmp / f"{body}.json"
    path.write_bytes(tree_to_json(TREES[body](n)))
    floor_script = textwrap.dedent(f"""
        import numpy as np, orjson
        def arrays(node):
            for v in node.values():
                if isinstance(v, dict):
                    arrays(v)
                elif isinstance(v, list):
                    np.asarray(v, dtype=float)
        arrays(orjson.loads(open({str(path)!r}, "rb").read()))
    """)
    t_floor, t_ours = alternate(
        [[PY, "-c", floor_script], [PY, "-m", "jumpcheck", "validate", str(path), "--format", "json"]], repeat
    )
    record(
        body,
        f"validate JSON N={n:.0e}",
        t_ours / t_floor,
        1.5,
        f"{t_ours * 1e3:.0f} ms vs {t_floor * 1e3:.0f} ms",
    )


def start_up(body: str, repeat: int, tmp: Path) -> None:
    path = tmp / f"{body}-one.json"
    path.write_bytes(tree_to_json(TREES[body](1)))
    formats = ("text", "json")
    t_floor, *t_formats = alternate(
        [[PY, "-c", "import numpy"]]
        + [[PY, "-m", "jumpcheck", "validate", str(path), "--format", fmt] for fmt in formats],
        repeat,
    )
    for fmt, t_ours in zip(formats, t_formats, strict=True):
        record(
            body,
            f"start-up, one sample ({fmt})",
            t_ours / t_floor,
            2,
            f"{t_ours * 1e3:.0f} ms vs import numpy {t_floor * 1e3:.0f} ms",
        )


def huge(tmp: Path, n: int = 50_000_000) -> None:
    path = tmp / "huge.npz"
    tree = string_tree(1)
    chunk = 5_000_000
    rng = np.random.default_rng(3)
    # write the members chunk by chunk into .npy files, then store them in an uncompressed zip
    import zipfile

    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as z:
        for name, value in (
            ("jumpcheck", np.array(1)),
            ("kind", np.array("jump")),
            ("body", np.array("string")),
            ("params/mu", np.array(0.08)),
        ):
            with z.open(name + ".npy", "w", force_zip64=True) as f:
                np.lib.format.write_array(f, value)
        for member, shape in [("jump/s0_dot", (n,))] + [
            (f"{side}/{k}", (n, 3) if k != "sigma" else (n,))
            for side in ("plus", "minus")
            for k in ("X", "X_s", "X_t", "sigma")
        ]:
            with z.open(member + ".npy", "w", force_zip64=True) as f:
                header = {"descr": "<f8", "fortran_order": False, "shape": shape}
                np.lib.format.write_array_header_2_0(f, header)
                for start in range(0, n, chunk):
                    m = min(chunk, n - start)
                    part = rng.standard_normal((m, *shape[1:]))
                    if member.endswith("X_s"):
                        part /= np.linalg.norm(part, axis=1, keepdims=True)
                    f.write(part.tobytes())
    del tree
    t0 = time.perf_counter()
    rss = peak_rss([PY, "-m", "jumpcheck", "validate", str(path), "--format", "json"])
    elapsed = time.perf_counter() - t0
    record(
        "string",
        f"peak RSS N={n:.0e} ({path.stat().st_size / 2**30:.1f} GB)",
        rss / 2**31,
        1,
        f"{rss / 2**20:.0f} MB vs 2048 MB; {elapsed:.0f} s",
    )
    path.unlink()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, N = 10⁵ (a smoke run)")
    parser.add_argument("--huge", action="store_true", help="add the N = 5x10⁷ bounded-memory run")
    args = parser.parse_args()
    n = 100_000 if args.quick else 1_000_000
    repeat = 2 if args.quick else 3
    # the bytecode an installed package has (pip compiles it; where PYTHONDONTWRITEBYTECODE is
    # set, a working tree's changed modules would otherwise be compiled at every start-up)
    compileall.compile_dir(ROOT / "jumpcheck", quiet=1)
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for body in TREES:
            correctness(body, 20_000)
        for body in TREES:
            in_process(body, n, repeat if args.quick else 5)
            end_to_end(body, n, repeat, tmp)
            json_input(body, n // 10, repeat, tmp)
            start_up(body, 5 if args.quick else 8, tmp)
        if args.huge:
            huge(tmp)
    missed = [r for r in ROWS if r[2] > r[3]]
    print(f"\n{len(ROWS) - len(missed)} of {len(ROWS)} targets met")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
