"""Resolution series (``jumpcheck converge``, :mod:`jumpcheck.resolution`): the observed order,
Richardson extrapolation and GCI against published and closed-form values, the order observed on
the project's exact fields, the equivalence verdict on the extrapolated supplies, and bad input."""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import jumpcheck
from jumpcheck.commands import ConvergeRequest, execute_converge
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import fields as F
from jumpcheck.resolution import (
    ASSUMED,
    DIVERGING,
    MONOTONE,
    NOISE,
    OSCILLATORY,
    analyse,
    asymptotic_ratio,
    equivalence,
    extrapolated,
    gci,
    observed_order,
    verdict,
)
from tests.helpers import ROOT
from tests.helpers import SAMPLES as SAMPLE_DIR

LARIAT = [str(SAMPLE_DIR / f"fields-string-lariat-n{n}.npz") for n in (100, 200, 400)]


def run(*paths, **kw):
    out, err = io.StringIO(), io.StringIO()
    code = execute_converge(ConvergeRequest(paths=tuple(paths), **kw), out, err, env={})
    return code, out.getvalue(), err.getvalue()


# ------------------------------------------------------------------ the kernels


def test_celik_2008_table_1_first_column():
    """Celik et al. (2008), Table 1, φ = the reattachment length: N = 18000, 8000, 4500 cells in
    2D, so r21 = 1.5, r32 = 1.333; published p = 1.53, φ_ext21 = 6.1685, e_a21 = 1.5 %,
    e_ext21 = 1.7 %, GCI_fine21 = 2.2 %."""
    phi = (6.063, 5.972, 5.863)
    r21, r32 = math.sqrt(18000 / 8000), math.sqrt(8000 / 4500)
    p = float(observed_order(*phi, r21, r32))
    assert round(p, 2) == 1.53
    ext = float(extrapolated(phi[0], phi[1], r21, p))
    assert round(ext, 4) == 6.1685
    assert round(abs(phi[0] - phi[1]) / phi[0], 3) == 0.015
    assert round(abs(ext - phi[0]) / ext, 3) == 0.017
    assert round(float(gci(phi[0], phi[1], r21, p)) / phi[0], 3) == 0.022
    # the same through analyse (which sorts by h)
    s = analyse(
        "phi", [phi[2], phi[0], phi[1]], [1 / math.sqrt(4500), 1 / math.sqrt(18000), 1 / math.sqrt(8000)]
    )
    assert s.convergence == [MONOTONE]
    assert s.order[0] == pytest.approx(p, rel=1e-12)
    assert s.gci_relative[0] == pytest.approx(0.02175, abs=5e-5)


@pytest.mark.parametrize(
    ("h", "p"),
    [
        ((0.01, 0.02, 0.04), 2.0),  # uniform r = 2
        ((0.01, 0.013, 0.02), 1.7),  # r21 = 1.3, r32 = 1.54
        ((0.01, 0.015, 0.0175), 3.2),  # r21 = 1.5, r32 = 1.17
        ((0.01, 0.011, 0.033), 2.5),  # r21 = 1.1, r32 = 3: Celik's fixed point repels, bisection
    ],
)
def test_closed_form_order_extrapolation_and_gci(h, p):
    """q(h) = q0 + C h^p: the order, q0 and GCI = 1.25 |q2 - q1| / (r21^p - 1) are recovered."""
    q0, C = 0.75, np.array([3.0, -40.0, 0.0])
    h = np.array(h)
    values = q0 + C[None, :] * h[:, None] ** p
    s = analyse("P", values, h)
    r21 = h[1] / h[0]
    assert s.convergence[:2] == [MONOTONE, MONOTONE]
    assert s.order[:2] == pytest.approx([p, p], rel=1e-9)
    assert s.extrapolated[:2] == pytest.approx([q0, q0], rel=1e-9)
    by_hand = 1.25 * np.abs(C[:2]) * (h[1] ** p - h[0] ** p) / (r21**p - 1)
    assert s.gci[:2] == pytest.approx(by_hand, rel=1e-9)
    # the error of the finest run, C h1^p, is below its GCI and 1.25 GCI is... exactly 1.25 times it
    assert s.gci[:2] == pytest.approx(1.25 * np.abs(C[:2]) * h[0] ** p, rel=1e-9)
    # a component that does not change is resolved to rounding: nothing extrapolated, no uncertainty
    assert s.convergence[2] == NOISE and s.extrapolated[2] == q0 and s.gci[2] == 0.0


def test_uniform_order_is_the_log_of_the_ratio_of_differences():
    rng = np.random.default_rng(7)
    phi = np.sort(rng.uniform(1.0, 2.0, size=(3, 50)), axis=0)[::-1]  # monotone, not all converging
    ratio = (phi[2] - phi[1]) / (phi[1] - phi[0])
    p = observed_order(*phi, 2.0, 2.0)
    shrinking = ratio > 1
    assert 10 < shrinking.sum() < 40
    assert p[shrinking] == pytest.approx(np.log(ratio[shrinking]) / np.log(2.0), rel=1e-10)
    # differences that grow as the grid is refined have no positive order (Celik's |·| would
    # give one: ln|ratio| + q = -p ln r, a spurious root)
    assert np.isnan(p[~shrinking]).all()


def test_two_runs_assume_the_order_with_safety_factor_3():
    h = np.array([0.01, 0.02])
    values = 2.0 - 5.0 * h**2
    with pytest.raises(JumpcheckError, match="--order"):
        analyse("E", values, h)
    s = analyse("E", values, h, order=2.0)
    assert s.convergence == [ASSUMED] and s.safety_factor == 3.0
    assert s.extrapolated[0] == pytest.approx(2.0, rel=1e-12)
    assert s.gci[0] == pytest.approx(3.0 * 5.0 * (0.02**2 - 0.01**2) / 3.0, rel=1e-12)


def test_asymptotic_ratio_is_one_in_the_asymptotic_range():
    h = np.array([0.01, 0.02, 0.04])
    q = 1.0 + 2.0 * h**2
    assert asymptotic_ratio(*q, 2.0, 2.0, 2.0) == pytest.approx(1.0, rel=1e-12)
    assert asymptotic_ratio(*q, 2.0, 2.0, 1.0) == pytest.approx(2.0, rel=1e-12)  # wrong order: r^(p_obs - p)
    # an assumed order the data do not show: outside the asymptotic range
    s = analyse("E", q, h, order=1.0)
    assert s.asymptotic == [False] and s.asymptotic_ratio[0] == pytest.approx(2.0)
    assert analyse("E", q, h, order=2.0).asymptotic == [True]
    assert analyse("E", q, h).asymptotic == [None]  # three runs, observed order: 1 by construction


def test_a_fourth_run_outside_the_asymptotic_range_is_seen_and_reported():
    h = np.array([0.01, 0.02, 0.04, 0.08])
    q = 1.0 + 2.0 * h**2
    q[3] += 0.05  # the coarsest run is not yet asymptotic
    s = analyse("E", q, h)
    assert s.order[0] == pytest.approx(2.0) and s.asymptotic == [False]
    assert s.coarser[0]["runs"] == [1, 2, 3] and s.coarser[0]["order"][0] > 3.0
    v = verdict(s, 1.0, scale=1.0, rtol=0.05, atol=0.0)
    assert v["status"] == "inconclusive" and "asymptotic range" in v["reason"]
    q[3] = 1.0 + 2.0 * 0.08**2
    good = analyse("E", q, h)
    assert good.asymptotic == [True] and good.asymptotic_ratio_coarse[0] == pytest.approx(1.0)
    assert verdict(good, 1.0, scale=1.0, rtol=0.05, atol=0.0)["status"] == "pass"


def test_oscillatory_and_diverging_series_are_inconclusive_but_can_fail():
    h = np.array([0.01, 0.02, 0.04])
    osc = analyse("E", [1.0, 1.02, 0.99], h)
    assert osc.convergence == [OSCILLATORY] and np.isnan(osc.order[0])
    assert osc.extrapolated[0] == 1.0 and osc.gci[0] == pytest.approx(3 * 0.03)
    v = verdict(osc, 1.0, scale=10.0, rtol=0.5, atol=0.0)  # the band 0.27 is within τ = 5
    assert v["status"] == "inconclusive" and "oscillates" in v["reason"]
    assert verdict(osc, 3.0, scale=1.0, rtol=0.05, atol=0.0)["status"] == "fail"  # wholly outside
    div = analyse("E", [1.0, 1.04, 1.06], h)  # the differences grow as the grid is refined
    assert div.convergence == [DIVERGING]
    assert verdict(div, 1.0, scale=10.0, rtol=0.5, atol=0.0)["status"] == "inconclusive"
    # runs that agree to 1e-3 τ pass however they converge
    tiny = analyse("E", [1.0, 1.0 + 2e-6, 1.0 - 1e-6], h)
    assert tiny.convergence == [OSCILLATORY]
    assert verdict(tiny, 1.0, scale=1.0, rtol=0.05, atol=0.0)["status"] == "pass"


def test_differences_within_the_noise_are_not_extrapolated():
    h = np.array([0.01, 0.02, 0.04])
    s = analyse("E", [1.0, 1.001, 1.1], h, stderr=[0.001, 0.001, 0.001])
    assert s.convergence == [NOISE] and s.extrapolated[0] == 1.0
    assert s.gci[0] == pytest.approx(3 * math.hypot(0.001, 0.001))  # the noise exceeds the difference
    assert s.uncertainty[0] == pytest.approx(math.hypot(s.gci[0], 0.001))
    # a smaller refinement ratio: the same change says less (order 1 assumed, else --order)
    close = analyse("E", [1.0, 1.001, 1.1], [0.01, 0.0125, 0.02], stderr=[0.001, 0.001, 0.001])
    assert close.gci[0] == pytest.approx(3 * math.hypot(0.001, 0.001) / 0.25)
    second = analyse("E", [1.0, 1.001, 1.1], [0.01, 0.0125, 0.02], stderr=[0.001] * 3, order=2.0)
    assert second.gci[0] == pytest.approx(3 * math.hypot(0.001, 0.001) / (1.25**2 - 1))


def test_equivalence_rule_and_the_taus():
    assert equivalence(0.1, 0.01, 0.2)["status"] == "pass"
    v = equivalence(-0.3, 0.05, 0.2)
    assert v["status"] == "inconclusive"
    assert v["tau_pass"] == pytest.approx(0.45) and v["tau_fail"] == pytest.approx(0.15)
    assert equivalence(0.5, 0.05, 0.2)["status"] == "fail"
    assert equivalence(0.1, 0.05, 0.2)["tau_fail"] is None  # no tolerance would fail it
    # the boundaries (exact in binary): |d| + k u == τ passes, |d| - k u == τ does not fail
    assert equivalence(0.5, 0.125, 0.875)["status"] == "pass"
    assert equivalence(1.25, 0.125, 0.875)["status"] == "inconclusive"


def test_runs_of_one_resolution_are_refused():
    with pytest.raises(JumpcheckError, match="same resolution"):
        analyse("E", [1.0, 1.1, 1.2], [0.01, 0.02, 0.01])


# ------------------------------------------------------------------ the project's exact fields


def _cayley(n, **kw):
    return F.sample(F.Cayley(), n, rtol=0.05, atol=1e-9, **kw)


@pytest.fixture(scope="module")
def cayley_series():
    return [_cayley(n) for n in (100, 200, 400)]


def test_observed_order_on_the_exact_lariat_and_cayley_fields(cayley_series):
    """The adaptive extraction converges at about fourth order on smooth exact fields."""
    lariat = jumpcheck.converge(LARIAT)
    assert lariat.supplies["P"].convergence[0] == MONOTONE
    assert 3.0 < lariat.supplies["P"].order[0] < 5.0
    cayley = jumpcheck.converge(cayley_series)
    E = cayley.supplies["E"]
    assert E.convergence == [MONOTONE] and 3.0 < E.order[0] < 5.0
    truth = 0.5 * F.MU * 1.4**3
    # the extrapolation is closer to the truth than the finest run, and within its GCI
    assert abs(E.extrapolated[0] - truth) < abs(E.values[0, 0] - truth)
    assert abs(E.extrapolated[0] - truth) <= E.gci[0]
    assert [r.nodes for r in cayley.runs] == [400, 200, 100]
    assert cayley.ratios == pytest.approx([399 / 199, 199 / 99])


def test_observed_order_with_non_uniform_refinement_on_exact_fields():
    """n = 120, 180, 320: r21 = 1.79, r32 = 1.50, Celik's procedure."""
    report = jumpcheck.converge([_cayley(n) for n in (320, 120, 180)])
    assert report.ratios[0] != pytest.approx(report.ratios[1], rel=0.05)
    E = report.supplies["E"]
    assert E.convergence == [MONOTONE] and 3.0 < E.order[0] < 5.5
    assert abs(E.extrapolated[0] - 0.5 * F.MU * 1.4**3) <= E.gci[0]


def test_verdict_passes_the_truth_and_fails_20_percent_off(cayley_series):
    truth = 0.5 * F.MU * 1.4**3
    good = jumpcheck.converge(cayley_series, expect={"P": 0, "E": truth})
    assert good.exit_code == 0
    assert {k: s.verdict["status"] for k, s in good.supplies.items() if s.verdict} == {
        "P": "pass",
        "E": "pass",
    }
    # the tolerance is rtol of the scale the energy check uses today (docs/reference/spec.md §5: the sum of the
    # norms of the terms, 4.2 E here, plus |declared|): at rtol 0.02 the 20 % error is decisive
    off = jumpcheck.converge(cayley_series, expect={"E": 1.2 * truth}, rtol=0.02)
    v = off.supplies["E"].verdict
    assert v["status"] == "fail" and off.exit_code == 1
    assert v["deviation"] == pytest.approx(0.2 * truth, rel=1e-6)
    assert v["tau_pass"] == pytest.approx(v["deviation"] + 3 * v["uncertainty"])
    assert v["tau_fail"] == pytest.approx(v["deviation"] - 3 * v["uncertainty"])
    assert v["tolerance"] == pytest.approx(0.02 * v["scale"] + 1e-9)
    assert good.supplies["E"].verdict["tolerance"] == pytest.approx(
        0.05 * good.supplies["E"].verdict["scale"] + 1e-9
    )


def test_jump_documents_need_their_spacing_and_give_the_same_series(cayley_series):
    trees = [jumpcheck.extract(doc).tree for doc in cayley_series]
    bare = [{k: v for k, v in t.items() if k != "extraction"} for t in trees]
    with pytest.raises(JumpcheckError, match="node spacing"):
        jumpcheck.converge(bare)
    from_fields = jumpcheck.converge(cayley_series)
    # extracted documents carry their fields' node spacing (extraction.resolution)
    recorded = jumpcheck.converge(trees)
    assert recorded.supplies["E"].order == pytest.approx(from_fields.supplies["E"].order, rel=1e-9)
    h = [float(doc["fields"]["s"][1] - doc["fields"]["s"][0]) for doc in cayley_series]
    from_jumps = jumpcheck.converge(trees, h=h)
    assert from_jumps.supplies["E"].extrapolated == pytest.approx(
        from_fields.supplies["E"].extrapolated, rel=1e-12
    )
    by_nodes = jumpcheck.converge(trees, nodes=[100, 200, 400])
    assert by_nodes.supplies["E"].order == pytest.approx(from_fields.supplies["E"].order, rel=1e-12)


# ------------------------------------------------------------------ the command line


def test_cli_text_and_json(tmp_path):
    code, out, err = run(*LARIAT, expect={"P": [0.0], "E": [0.0]})
    assert code == 0, err
    assert "resolution series of 3 runs" in out and "Celik" in out
    assert "converge: pass" in out and "monotone" in out
    target = tmp_path / "series.json"
    code, out, err = run(*LARIAT, format="json", output=str(target))
    assert code == 0 and out == "" and err == ""
    report = json.loads(target.read_text())
    assert set(report) == {
        "tool",
        "version",
        "report_format",
        "command",
        "passed",
        "status",
        "coverage",
        "order",
        "runs",
        "ratios",
        "supplies",
        "notes",
    }
    assert set(report["runs"][0]) == {"source", "name", "h", "nodes", "samples", "t"}
    E = report["supplies"]["E"]
    assert set(E) >= {
        "kind",
        "values",
        "stderr",
        "convergence",
        "observed_order",
        "extrapolated",
        "gci",
        "safety_factor",
        "gci_relative",
        "extrapolated_relative_error",
        "asymptotic_ratio",
        "asymptotic_ratio_coarse",
        "asymptotic",
        "uncertainty",
        "coarser",
        "verdict",
    }
    assert set(E["verdict"]) >= {
        "status",
        "deviation",
        "uncertainty",
        "tolerance",
        "tau_pass",
        "tau_fail",
        "declared",
        "scale",
        "rtol",
        "atol",
        "coverage",
    }
    assert len(report["supplies"]["P"]["observed_order"]) == 3  # a vector: per component
    assert report["runs"][0]["nodes"] == 400


def _write_npz(path, tree_path, **changes):
    with np.load(tree_path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    data.update(changes)
    np.savez(path, **data)
    return str(path)


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("params", "params.mu"),
        ("one run", "two runs or more"),
        ("two runs", "--order"),
        ("h count", "--h: 2 values for 3 runs"),
        ("same h", "same resolution"),
        ("missing", "no such file"),
        ("body", "body"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, case, expected):
    kw = {}
    paths = list(LARIAT)
    if case == "params":
        paths[1] = _write_npz(tmp_path / "other-mu.npz", LARIAT[1], **{"params/mu": np.array(0.09)})
    elif case == "one run":
        paths = paths[:1]
    elif case == "two runs":
        paths = paths[:2]
    elif case == "h count":
        kw["h"] = (0.1, 0.2)
    elif case == "same h":
        kw["h"] = (0.1, 0.2, 0.1)
    elif case == "missing":
        paths[2] = str(tmp_path / "nothere.npz")
    elif case == "body":
        paths[2] = str(SAMPLE_DIR / "fields-elastica-peel.npz")
    code, out, err = run(*paths, **kw)
    assert code == 2
    assert err.count("\n") == 1 and expected in err, err
    assert "Traceback" not in err and out == ""
    if case == "params":
        assert err.startswith(paths[1])


def test_every_unreadable_run_is_named(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    code, _, err = run(LARIAT[0], str(bad), str(tmp_path / "nothere.npz"))
    assert code == 2 and err.count("\n") == 2 and "bad.json" in err and "nothere.npz" in err


def test_the_command_line_runs_and_has_examples():
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "NO_COLOR": "1"}
    help_ = subprocess.run(
        [sys.executable, "-m", "jumpcheck", "converge", "--help"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
    )
    assert help_.returncode == 0 and "Examples:" in help_.stdout and "--order" in help_.stdout
    done = subprocess.run(
        [sys.executable, "-m", "jumpcheck", "converge", *LARIAT, "--expect", "E=0.01", "--rtol", "0.01"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
    )
    assert done.returncode == 1, done.stderr  # E declared off by 0.01: 1.2 % of its scale 0.81
    assert "converge: fail" in done.stdout


def test_means_are_taken_over_the_time_span_every_run_covers():
    """The peel's E changes in time, and these runs' frame interval follows h: each run's mean is
    over the span the finest covers (its own declared, per-frame E passes there)."""
    from jumpcheck.extraction import record_mean

    report = jumpcheck.converge([F.sample(F.Peel(), n, rtol=0.05, atol=1e-9) for n in (100, 200, 400)])
    assert any("the span they share" in note for note in report.notes)
    finest, coarsest = report.runs[0], report.runs[2]
    t_fine, t = np.asarray(finest.document.jump.t), np.asarray(coarsest.document.jump.t)
    inside = (t >= t_fine.min() - 1e-12) & (t <= t_fine.max() + 1e-12)
    assert 4 <= inside.sum() < t.size
    E = coarsest.case.supplies["E"]
    assert report.supplies["E"].values[2, 0] == pytest.approx(record_mean(E.values[inside])[0], rel=1e-12)
    assert report.supplies["E"].values[2, 0] != pytest.approx(E.mean, rel=1e-5)  # not the whole record's
    assert report.supplies["E"].values[0, 0] == finest.case.supplies["E"].mean  # the finest: all of it
    # its own E, declared per frame, is met to rounding; on E's physical scale (3 E here) the
    # standard error of a mean that changes in time keeps it from a pass at rtol 0.05
    verdict = report.supplies["E"].verdict
    assert verdict["deviation"] < 1e-9 * verdict["scale"] and verdict["status"] != "fail"
    # the shipped lariat series: too few frames of the coarse runs in the finest's span
    lariat = jumpcheck.converge(LARIAT)
    assert any("too short for a mean" in note for note in lariat.notes)
    assert lariat.supplies["E"].values[2, 0] == lariat.runs[2].case.supplies["E"].mean


def test_text_report_of_four_runs_in_colour_and_plain():
    """Four runs: the coarser triple's order has a column; rich draws the same table."""
    from jumpcheck.render.converge import render

    h = np.array([0.01, 0.02, 0.04, 0.08])
    values = 1.0 + 2.0 * h**2
    runs = [
        {
            "jumpcheck": 1,
            "kind": "jump",
            "body": "string",
            "params": {"mu": 1.0},
            "jump": {"s0_dot": [-1.0]},
            "plus": {"X": [0, 0, 0], "X_s": [0, 0, 1], "X_t": [0, 0, 1], "sigma": [1.0 + e]},
            "minus": {"reservoir": True},
            "supplies": {"P": [0, 0, 0]},
        }
        for e in values - 1.0
    ]
    report = jumpcheck.converge(runs, h=h)
    P = report.supplies["P"]
    # P = [[σ X_s + μ s0_dot X_t]] (momentumjump), here P_z = σ+ − μ: 2 h², order 2
    assert P.convergence[2] == MONOTONE and P.order[2] == pytest.approx(2.0, rel=1e-9)
    assert P.coarser[0]["order"][2] == pytest.approx(2.0, rel=1e-9) and P.asymptotic[2] is True
    assert P.extrapolated[2] == pytest.approx(0.0, abs=1e-12)
    plain = render(report)
    assert "p, coarser triples" in plain and "P[z]" in plain
    coloured = render(report, color=True)
    assert "\x1b[" in coloured and "resolution series" in coloured


def test_cli_two_runs_node_counts_and_the_inconclusive_exit(tmp_path):
    """Two jump documents at node counts 100 and 200 with an assumed order; an oscillating
    declaration-passing series is exit 3, or 0 / 1 as --inconclusive says."""
    h = np.array([0.01, 0.02, 0.04])
    paths = []
    for i, sigma in enumerate((1.0, 1.02, 0.99)):  # P_z = σ - μ oscillates with refinement
        tree = {
            "jumpcheck": 1,
            "kind": "jump",
            "body": "string",
            "params": {"mu": 1.0},
            "jump": {"s0_dot": [-1.0]},
            "plus": {"X": [0, 0, 0], "X_s": [0, 0, 1], "X_t": [0, 0, 1], "sigma": [sigma]},
            "minus": {"reservoir": True},
        }
        paths.append(tmp_path / f"run{i}.json")
        paths[-1].write_text(json.dumps(tree))
    paths = [str(p) for p in paths]
    code, out, err = run(*paths, h=tuple(h), expect={"P": [0.0]}, rtol=0.5)
    assert code == 3 and "oscillatory" in out and "oscillates" in out, err
    assert run(*paths, h=tuple(h), expect={"P": [0.0]}, rtol=0.5, inconclusive="pass")[0] == 0
    code, _, err = run(*paths, h=tuple(h), expect={"P": [0.0]}, rtol=0.5, inconclusive="warn")
    assert code == 0 and "inconclusive" in err
    assert run(*paths, h=tuple(h), expect={"P": [0.0]}, rtol=0.5, inconclusive="fail")[0] == 1
    code, out, err = run(*paths[:2], nodes=(101, 51), order=2.0, expect={"P": [0.0]}, rtol=0.1, format="json")
    report = json.loads(out)
    assert code == 0, err
    assert report["ratios"] == [2.0] and report["supplies"]["P"]["safety_factor"] == 3.0
    assert report["supplies"]["P"]["convergence"][2] == "assumed order"
    # φ1 = 0, φ2 = 0.02, order 2, r = 2: φ_ext = -0.02 / 3, GCI = 3 · 0.02 / 3
    assert report["supplies"]["P"]["extrapolated"][2] == pytest.approx(-0.02 / 3)
    assert report["supplies"]["P"]["gci"][2] == pytest.approx(0.02)


@pytest.mark.slow
def test_a_simulated_kink_series_passes_the_truth_and_fails_an_energy_off():
    """Discrete chains of 60, 120 and 240 damped stiff links (jumpcheck.exact.chains, seeded):
    the kink's P = 0 and E = 0 pass on the series; E declared at 20 % of its scale fails."""
    from jumpcheck.exact import chains

    runs = [
        chains.kink(
            chains.Chain(n_links=n, length=1.0, mu=1.0, stiffness=1000.0, damping=1.0), frames=120
        ).tree
        for n in (60, 120, 240)
    ]
    truth = jumpcheck.converge(runs, expect={"P": 0, "E": 0})
    assert [r.nodes for r in truth.runs] == [241, 121, 61]
    assert {k: s.verdict["status"] for k, s in truth.supplies.items() if s.verdict} == {
        "P": "pass",
        "E": "pass",
    }
    E = truth.supplies["E"]
    scale, rtol = E.verdict["scale"], E.verdict["rtol"]  # |declared| = 0 in this scale
    off = verdict(E, 0.2 * scale, scale + 0.2 * scale, rtol, 0.0)
    assert off["status"] == "fail" and off["tau_fail"] > off["tolerance"]


def test_a_coarser_triple_that_oscillates_is_outside_the_asymptotic_range():
    h = np.array([0.01, 0.02, 0.04, 0.08])
    q = 1.0 + 2.0 * h**2
    q[3] = q[2] - 0.01  # the coarsest run lies on the other side
    s = analyse("E", q, h)
    assert s.convergence == [MONOTONE] and s.coarser[0]["convergence"] == [OSCILLATORY]
    assert s.asymptotic == [False]
    assert verdict(s, 1.0, scale=1.0, rtol=0.5, atol=0.0)["status"] == "inconclusive"


def test_extracted_jump_documents_carry_their_node_spacing():
    """A jump document written by the extraction records its fields' node spacing
    (``extraction.resolution``): its series needs no --h, and gives the fields' own analysis."""
    from jumpcheck import extract

    fields = jumpcheck.converge(LARIAT)
    extracted = [extract(path).tree for path in LARIAT]
    assert [t["extraction"]["resolution"]["nodes"] for t in extracted] == [100, 200, 400]
    jumps = jumpcheck.converge(extracted)
    for name in ("P", "E"):
        np.testing.assert_allclose(jumps.supplies[name].order, fields.supplies[name].order, rtol=1e-9)
    bare = [dict(t) for t in extracted]
    for t in bare:
        t.pop("extraction")
    with pytest.raises(jumpcheck.JumpcheckError, match="records no node spacing"):
        jumpcheck.converge(bare)
