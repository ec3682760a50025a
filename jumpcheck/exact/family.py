"""A family of simulated chains and the verdicts jumpcheck gives on them (docs/reference/spec.md §9).

Each :class:`Case` is one seeded run of :mod:`jumpcheck.exact.chains`: a
scenario (Cayley's pick-up, a kink, a fall onto a table, a lay-down onto a
belt) at a number of links N, a stiffness ``EA / T`` (T the scenario's
tension scale: μv² for the pick-up, the fall and the lay-down, σ0 for the
kink) and a link damping as a fraction of critical. :data:`FAMILY` spans
damping 0.5–5, EA/T 10²–10⁴ and N 100–1000 over the four scenarios;
:data:`QUICK` names the fast subset the tests run.

:func:`judge` extracts a run with the default settings, checks it with the
continuum's supplies declared (the truth) and with E declared off by a
fraction of it, in the default mode and over the record, and returns what
``benchmarks/bench_verdicts.py`` prints and ``tests/verdicts/test_verdicts_family.py``
asserts. **Offsets.** E declared ``f`` off is ``E_true + f |E_true|`` where the
truth is not zero (Cayley's ½μv³), else ``E_true + f · scale_E`` with the
physical scale of E (docs/reference/spec.md §9), ``|<σ X_s>| |[[X_t]]| + ½ μ |s0_dot|
|[[X_t]]|²`` of the continuum's limits (a reservoir side: σ X_s = 0, X_t = 0):
½μv³ for the fall, μv³ for the lay-down, ``T cos(θ/2) |[[X_t]]| + ½ μ c
|[[X_t]]|²`` for the kink. P is declared true throughout.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .chains import Chain, ChainRun, cayley, fall, kink, laydown

if TYPE_CHECKING:
    from ..extraction import Extraction
    from ..report import CaseReport

#: the check coverage k of docs/reference/spec.md §9 (frames beyond k·δ)
COVERAGE = 3.0
#: E declared off by these fractions (see the module docstring)
OFFSETS = (0.0, 0.2, 0.5)
#: the modes: "default" (no ``over`` given: the engine's default for extracted documents) and
#: "record" (``over="record"``)
MODES = ("default", "record")


@dataclass(frozen=True)
class Case:
    """One seeded run of the family."""

    name: str
    scenario: str
    n_links: int
    #: EA in units of the scenario's tension scale
    stiffness: float
    #: each link's dashpot, as a fraction of its critical damping
    damping: float
    frames: int = 200
    seed: int = 0
    #: further keyword arguments of the scenario's function
    options: dict[str, Any] = field(default_factory=dict)

    def chain(self) -> Chain:
        """The chain: links of 1 cm (``h = 0.01``), μ = 0.08 for the kink (the MuJoCo chain's), else 1."""
        mu = 0.08 if self.scenario == "kink" else 1.0
        return Chain(self.n_links, 0.01 * self.n_links, mu, stiffness=self.stiffness, damping=self.damping)

    def run(self) -> ChainRun:
        scenarios: dict[str, Callable[..., ChainRun]] = {
            "cayley": cayley,
            "kink": kink,
            "fall": fall,
            "laydown": laydown,
        }
        scenario = scenarios[self.scenario]
        return scenario(self.chain(), frames=self.frames, seed=self.seed, **self.options)


def _case(scenario: str, n: int, stiffness: float, damping: float, seed: int, **options: Any) -> Case:
    extra = "".join(f" {k}={v:g}" for k, v in options.items() if isinstance(v, float))
    name = f"{scenario} N={n} EA/T={stiffness:.0e} ζ={damping:g}{extra}"
    return Case(name, scenario, n, stiffness, damping, seed=seed, options=options)


#: the family: the four scenarios over the issue's span of damping, stiffness and N
FAMILY: tuple[Case, ...] = (
    _case("cayley", 100, 1e2, 0.5, 1),
    _case("cayley", 300, 1e3, 1.0, 2),
    _case("cayley", 300, 1e2, 5.0, 3),
    _case("cayley", 1000, 1e2, 1.0, 4, picked=0.3, lifted=120),
    _case("cayley", 200, 1e4, 0.5, 5),
    _case("kink", 200, 1e3, 0.5, 6),
    _case("kink", 100, 1e2, 5.0, 7),
    _case("kink", 1000, 1e2, 1.0, 8),
    _case("kink", 200, 1e4, 1.0, 9),
    _case("kink", 300, 1e3, 2.0, 10),
    _case("fall", 100, 1e2, 0.5, 11),
    _case("fall", 300, 1e3, 1.0, 12),
    _case("fall", 1000, 1e2, 5.0, 13, fraction=0.2, landed=40),
    _case("fall", 200, 1e4, 1.0, 14),
    _case("fall", 200, 1e3, 1.0, 15, contact_damping=0.5),
    _case("laydown", 100, 1e2, 0.5, 16, belt=1.5),
    _case("laydown", 300, 1e3, 1.0, 17, belt=1.0),
    _case("laydown", 1000, 1e2, 5.0, 18, belt=2.0, fraction=0.2),
    _case("laydown", 200, 1e4, 1.0, 19, belt=1.5),
    _case("laydown", 200, 1e3, 2.0, 20, belt=0.5),
)

#: the fast subset the tests run (a few seconds each)
QUICK: tuple[str, ...] = tuple(FAMILY[i].name for i in (0, 1, 5, 6, 10, 15))


def by_name(name: str) -> Case:
    for case in FAMILY:
        if case.name == name:
            return case
    raise KeyError(name)


def physical_scales(answer: dict[str, Any], mu: float) -> tuple[float, float]:
    """(scale of P, scale of E) of docs/reference/spec.md §9 from the continuum's limits, as record means:
    ``|[[σ X_s]]| + μ |s0_dot| |[[X_t]]|`` and ``|<σ X_s>| |[[X_t]]| + ½ μ |s0_dot| |[[X_t]]|²``."""

    def side(name: str) -> tuple[np.ndarray, np.ndarray]:
        limits = answer[name]
        if limits is None:  # a reservoir: no tension, at rest
            return np.zeros(3), np.zeros(3)
        return np.asarray(limits["sigma"])[:, None] * np.asarray(limits["X_s"]), np.asarray(limits["X_t"])

    (force_p, velocity_p), (force_m, velocity_m) = side("plus"), side("minus")
    jump = np.linalg.norm(velocity_p - velocity_m, axis=-1)
    speed = np.abs(np.asarray(answer["s0_dot"]))
    P = np.linalg.norm(force_p - force_m, axis=-1) + mu * speed * jump
    E = np.linalg.norm(0.5 * (force_p + force_m), axis=-1) * jump + 0.5 * mu * speed * jump**2
    return float(np.mean(P)), float(np.mean(E))


def declared(run: ChainRun, offset: float) -> tuple[dict[str, Any], float]:
    """(the supplies to declare, the E declared) with E ``offset`` off (see the module docstring)."""
    P = np.mean(run.answer["P"], axis=0)
    E = float(np.mean(run.answer["E"]))
    _, scale_E = physical_scales(run.answer, run.tree["params"]["mu"])
    E_off = E + offset * (abs(E) if E != 0.0 else scale_E)
    return {"P": P.tolist(), "E": E_off}, E_off


def _check_dict(case: CaseReport, check_id: str) -> dict[str, Any]:
    for check in case.to_dict()["checks"]:
        if check["id"] == check_id:
            return check
    return {}


def judge(
    case: Case,
    *,
    offsets: Sequence[float] = OFFSETS,
    modes: Sequence[str] = MODES,
    run: ChainRun | None = None,
) -> dict[str, Any]:
    """Simulate ``case``, extract with the defaults, check with the truth and with E off.

    Returns a row: ``"verdicts"[mode][offset]`` the energy check's status (with the truth:
    ``"truth_fails"[mode]`` the ids of checks that fail, of any check), ``"E"`` the record's
    mean of E with ``u_stat``, ``u_sys`` (None where the engine gives none), ``"beyond"`` the
    frames whose E lies farther than k·δ from the truth (counted here from the per-frame values)
    and the engine's own per-frame count (``frames_beyond``, ``frames_expected``, ``p_value``),
    the physical scales, and the runtimes of simulation, extraction and checks (s)."""
    import jumpcheck

    run, result, times = _simulate(case, run)
    tree = result.tree
    agent = run.answer.get("agent")
    options = {"agent": agent} if agent else {}
    row = _row(case, run, int(result.frames.size), modes, times)
    clock = time.perf_counter()
    for mode in modes:
        over: dict[str, Any] = {} if mode == "default" else {"over": mode}
        for offset in offsets:
            expect, E_declared = declared(run, offset)
            truth = offset == 0.0
            report = jumpcheck.check(
                tree, expect=expect, per_sample=truth and mode == "default", **over, **options
            )
            checked = report.cases[0]
            row["verdicts"][mode][offset] = checked.check("energy").status.value
            if truth:
                _record_truth(row, mode, checked, E_declared, int(result.frames.size))
    row["times"]["check"] = time.perf_counter() - clock
    default = row["verdicts"].get("default", {})
    row["decisive"] = default.get(0.0) == "pass" and default.get(0.2) == "fail"
    return row


def _simulate(case: Case, run: ChainRun | None) -> tuple[ChainRun, Extraction, dict[str, float]]:
    """(the run, its extraction with the defaults, their runtimes in s): ``run`` if given, else
    ``case`` simulated."""
    import jumpcheck
    from jumpcheck.extraction import Extraction

    clock = time.perf_counter()
    run = run if run is not None else case.run()
    simulated = time.perf_counter() - clock
    clock = time.perf_counter()
    result = jumpcheck.extract(run.tree)
    assert isinstance(result, Extraction)  # a chain's string document, never a sheet tip's
    extracted = time.perf_counter() - clock
    return run, result, {"simulate": simulated, "extract": extracted}


def _row(
    case: Case, run: ChainRun, frames_used: int, modes: Sequence[str], times: dict[str, float]
) -> dict[str, Any]:
    """The row of ``case`` before its checks: the case, the physical scales, the truth's E and
    empty tables for the verdicts (see :func:`judge`)."""
    scale_P, scale_E = physical_scales(run.answer, run.tree["params"]["mu"])
    return {
        "case": case.name,
        "scenario": case.scenario,
        "N": case.n_links,
        "stiffness": case.stiffness,
        "damping": case.damping,
        "frames_used": frames_used,
        "scale_P": scale_P,
        "scale_E": scale_E,
        "E_true": float(np.mean(run.answer["E"])),
        "verdicts": {mode: {} for mode in modes},
        "truth_fails": {},
        "momentum": {},
        "engine": {},
        "times": times,
        "steps": int(run.measured["steps"]),
    }


#: the energy check's numbers a row keeps per mode (``"engine"``)
_ENGINE_KEYS = (
    "tau",
    "tau_pass",
    "tau_fail",
    "u_stat",
    "u_sys",
    "scale",
    "frames_beyond",
    "frames_expected",
    "p_value",
)


def _record_truth(
    row: dict[str, Any], mode: str, checked: CaseReport, E_declared: float, frames: int
) -> None:
    """Into ``row``: what the check with the truth declared gave in ``mode`` (the failing checks,
    the momentum verdict, the energy check's numbers) and, in the default mode, the record's E
    and the frames beyond k·δ of the truth (``"beyond"``: (count, frames))."""
    row["truth_fails"][mode] = [c.id for c in checked.checks if c.status.value == "fail"]
    row["momentum"][mode] = checked.check("momentum").status.value
    energy = _check_dict(checked, "energy")
    row["engine"][mode] = {key: energy.get(key) for key in _ENGINE_KEYS}
    if mode != "default":
        return
    E = checked.supplies["E"]
    supply = checked.to_dict()["supplies"]["E"]
    row["E"] = {
        "mean": float(np.asarray(E.mean).reshape(-1)[0]),
        "u_stat": _first(supply.get("u_stat", supply.get("stderr"))),
        "u_sys": _first(supply.get("u_sys")),
    }
    if E.values is None or E.uncertainty_values is None:
        row["beyond"] = (None, frames)
        return
    values, delta = np.asarray(E.values, float), np.asarray(E.uncertainty_values, float)
    row["beyond"] = (int(np.sum(np.abs(values - E_declared) > COVERAGE * delta)), int(values.size))


def _first(value: Any) -> float | None:
    if value is None:
        return None
    return float(np.asarray(value, float).reshape(-1)[0])


__all__ = [
    "COVERAGE",
    "FAMILY",
    "MODES",
    "OFFSETS",
    "QUICK",
    "Case",
    "by_name",
    "declared",
    "judge",
    "physical_scales",
]
