"""A sheet tip's line arms (docs/reference/tips.md §3.4, §7): the line supplies a contour crosses
are subtracted at its own radius, and a line whose supply per length is not integrable as
``l -> 0`` leaves the point's balances n/a. Every number is derived here from the fold's law:
the upper leg of the trouser (``ex.trouser``) carries ``sigma^11 = mu c² + δ y^p``, so the upper
fold's line supply is ``δ l^p e_z`` per length; the integrator and the exponent fit are checked
against explicit loops."""

from __future__ import annotations

import copy
import itertools
import json
from dataclasses import replace

import mpmath
import numpy as np
import pytest

import jumpcheck
from jumpcheck.bodies import _tip_lines, for_document
from jumpcheck.bodies._base import boost
from jumpcheck.bodies.tip import _one_contour
from jumpcheck.documents import parse
from jumpcheck.exact import tip as ex
from jumpcheck.kernels import tip as k

EXACT = 1e-12
DELTA, C = 0.4, 0.05
RADII = (0.01, 0.05, 0.2)
#: the checks of the point's own supplies (n/a without a point limit)
AT_THE_POINT = ("tip_momentum", "tip_energy", "griffith", "dissipation", "contour_independence")


def state_of(tree):
    doc = parse(tree)
    body = for_document(doc)
    return body, body.state(doc)


def per_radius(tree):
    """The tip's supplies with each contour alone (its own radius), smallest first."""
    body, state = state_of(tree)
    out = []
    for c in range(len(state.contours.bounds)):
        ev = body.evaluate(replace(state, contours=_one_contour(state.contours, c)), checks=False)
        out.append({name: q.value for name, q in ev.supplies("tip").items()})
    return out


def statuses(tree):
    report = jumpcheck.check(tree)
    assert not report.errors, report.errors
    (case,) = report.cases
    return report, case, {v.id: v.status.value for v in case.checks}


def line_total(p, eps):
    """``∫_0^eps δ l^p dl``."""
    return DELTA * eps ** (p + 1) / (p + 1)


# ---- subtraction ------------------------------------------------------------------------------


@pytest.mark.parametrize("p", [0.0, -0.5])
def test_the_tips_own_supplies_are_those_without_the_folds_supply_at_every_radius(p):
    """The upper leg's arc ``θ ∈ (π/2, π)`` of a contour of radius eps adds ``∫ ds n_1 δ y^p X_1``
    with ``n_1 = cos θ``, ``y = eps sin θ``, ``X_1 = -e_z``: ``δ eps^(p+1) e_z / (p+1)``, the
    fold's ``∫_0^eps δ l^p dl``. Per length the fold has ``P = δ l^p e_z`` and ``W = [[ν σ X·X_t]]
    = δ l^p c`` (the leg's ``X_1·X_t = -c``); eq. ``energyjumpsurf`` gives ``E = W - P·X̄_t = ½ δ
    l^p c`` (the sides' mean velocity ``X̄_t = (c/2, 0, c/2)``), and the share of the tip's ``D =
    W - P·w`` is ``δ l^p c`` (``w = c e_x``). After subtraction the tip's P, W, E are the
    untensioned tip's at every radius."""
    plain = per_radius(ex.trouser(c=C))
    tensioned = per_radius(ex.trouser(c=C, fold_tension=DELTA, fold_exponent=p))
    for eps, own, got in zip(RADII, plain, tensioned, strict=True):
        total = line_total(p, eps)
        np.testing.assert_allclose(got["P_lines"], [[0.0, 0.0, total]] * 3, rtol=0, atol=EXACT)
        np.testing.assert_allclose(got["E_lines"], 0.5 * C * total, rtol=0, atol=EXACT)
        np.testing.assert_allclose(got["D_lines"], C * total, rtol=0, atol=EXACT)
        for name in ("P", "E", "D", "A", "W", "P_limit", "E_limit"):
            np.testing.assert_allclose(got[name], own[name], rtol=0, atol=EXACT, err_msg=name)


def test_the_contours_spread_by_the_folds_supply_before_subtraction_and_not_after():
    """The contour terms alone give ``P_c = δ eps_c e_z`` (the leg's arc, above), a spread of
    ``δ (eps_2 - eps_1)`` over the radii; contour_independence compares the subtracted ones."""
    tree = ex.trouser(c=C, fold_tension=DELTA)
    _, state = state_of(tree)
    for c, eps in enumerate(RADII):
        P = k.contour_fluxes(**state.contours.part(c), lam0_dot=state.lam0_dot).P.value
        np.testing.assert_allclose(P, [[0.0, 0.0, DELTA * eps]], rtol=0, atol=EXACT)
    report, case, status = statuses(tree)
    assert set(status.values()) == {"pass"} and report.exit_code == 0
    assert case.check("contour_independence").max_residual <= EXACT
    assert case.invariance["galilean"].passed


def test_an_integrable_fold_supply_is_integrated_with_its_power_law():
    """``δ l^-0.5``: the report's exponent is -0.5, the fold unbounded but integrable, and every
    check passes because the subtraction uses ``∫_0^eps δ l^-0.5 dl = 2 δ sqrt(eps)`` (the points
    held constant to the tip would give ``δ l_1^-0.5 eps`` at the smallest radius, 0.8/0.0447 ≈ 1.8
    times too little)."""
    tree = ex.trouser(c=C, fold_tension=DELTA, fold_exponent=-0.5)
    report, case, status = statuses(tree)
    assert set(status.values()) == {"pass"} and report.exit_code == 0
    line = json.loads(json.dumps(case.to_dict()))["arms"]["upper_fold"]["line"]
    assert abs(line["exponent"]["P"] + 0.5) <= 1e-12 and abs(line["exponent"]["E"] + 0.5) <= 1e-12
    assert line["uncertainty"]["P"] <= 1e-12 and line["points"] == 4 and line["nearest"] == 4
    assert line["bounded"] is False and line["integrable"] is True
    free = json.loads(json.dumps(case.to_dict()))["arms"]["lower_fold"]["line"]
    assert free["exponent"] == {"P": None, "E": None} and free["bounded"] and free["integrable"]
    assert case.supplies["P_lines"].mean[2] == pytest.approx(2 * DELTA * RADII[0] ** 0.5, rel=1e-12)


# ---- no point limit ---------------------------------------------------------------------------


@pytest.mark.parametrize("p", [-1.5, -1.0])
def test_a_fold_supply_that_is_not_integrable_leaves_the_point_balances_na(p):
    """``δ l^p`` with ``p <= -1``: ``∫_0^eps`` diverges, so the point's P and E do not exist
    (docs/reference/tips.md §7). Those checks are n/a naming the arm and the exponent, the others
    are decided as before, and the report's ``arms.upper_fold.line`` says why."""
    tree = ex.trouser(c=C)
    line = tree["arms"]["upper_fold"]["line"]
    line["minus"]["sigma"][:, 0, 0] += DELTA * line["jump"]["l"] ** p
    report, case, status = statuses(tree)
    reasons = {v.id: v.reason or "" for v in case.checks}
    for check_id in AT_THE_POINT:
        assert status[check_id] == "n/a", check_id
        assert "upper_fold" in reasons[check_id] and f"l^{p:.3g}" in reasons[check_id]
        assert "point limit does not exist" in reasons[check_id]
    others = set(status) - set(AT_THE_POINT)
    assert {status[i] for i in others} == {"pass"} and report.exit_code == 0
    entry = case.to_dict()["arms"]["upper_fold"]["line"]
    assert abs(entry["exponent"]["P"] - p) <= 1e-12 and entry["integrable"] is False
    assert entry["bounded"] is False
    # nothing is subtracted: P and E are the smallest contour's (0 here, the contours untouched)
    assert np.abs(case.supplies["P"].mean).max() <= EXACT and abs(case.supplies["E"].mean) <= EXACT
    assert case.supplies["P_lines"].mean[2] > 0  # what the points give, held constant to the tip


def test_an_exponent_at_minus_one_within_its_uncertainty_is_not_declared_divergent():
    """30 % noise on a fold's ``l^-0.9`` supply (seeded: it fits ``p = -1.15 ± 0.11``): the
    standard error is measured from the residuals, and ``p <= -1`` within ``2 se`` is undecided,
    ``integrable: null``, not n/a."""
    rng = np.random.default_rng(2)
    tree = ex.trouser(c=C)
    line = tree["arms"]["upper_fold"]["line"]
    l = line["jump"]["l"]
    line["minus"]["sigma"][:, 0, 0] += DELTA * l**-0.9 * (1.0 + 0.3 * rng.standard_normal(l.size))
    _, case, status = statuses(tree)
    entry = case.to_dict()["arms"]["upper_fold"]["line"]
    p, se = entry["exponent"]["P"], entry["uncertainty"]["P"]
    assert se > 0.05 and p < -1.0 < p + 2 * se
    assert entry["integrable"] is None and entry["bounded"] is False
    assert status["tip_momentum"] != "n/a"


# ---- invariances ------------------------------------------------------------------------------


@pytest.mark.parametrize("p", [0.0, -0.5, -1.5])
def test_boosts_up_to_1e4_change_nothing(p):
    tree = ex.trouser(c=C, fold_tension=DELTA, fold_exponent=p) if p > -1 else ex.trouser(c=C)
    if p <= -1:
        line = tree["arms"]["upper_fold"]["line"]
        line["minus"]["sigma"][:, 0, 0] += DELTA * line["jump"]["l"] ** p
    body, state = state_of(tree)
    before = body.evaluate(state).supplies("tip")
    limits = body.point_limits(state)
    for C_ in ([1e4, 0, 0], [0, -1e4, 0], [3e3, 2e3, -1e4]):
        moved = boost(state, np.array(C_), body.times(state))
        after = body.evaluate(moved).supplies("tip")
        for name in ("P", "E", "D", "G_c", "P_lines", "E_lines", "D_lines"):
            change = np.abs(after[name].value - before[name].value).max()
            assert change <= 1e-9 * max(1.0, np.abs(before[name].value).max()), name
        shift = after["W"].value - before["W"].value - before["P"].value @ np.array(C_, dtype=float)
        assert np.abs(shift).max() <= 1e-9 * max(1.0, np.abs(C_).max())  # W moves by P·C
        assert body.point_limits(moved)[0].keys() == limits[0].keys()


def reversed_lines(tree):
    """Each line block with its orientation reversed, ``l -> -l``: ``lam0_l -> -lam0_l``, so
    ``ν`` turns over and the sides swap (the distance from the tip does not change)."""
    tree = copy.deepcopy(tree)
    for arm in tree["arms"].values():
        line = arm.get("line")
        if line is not None:
            line["jump"]["lam0_l"] = -np.asarray(line["jump"]["lam0_l"])
            line["plus"], line["minus"] = line["minus"], line["plus"]
    return tree


@pytest.mark.parametrize("p", [0.0, -0.5])
def test_reversing_the_lines_orientation_changes_nothing(p):
    tree = ex.trouser(c=C, fold_tension=DELTA, fold_exponent=p)
    for own, turned in zip(per_radius(tree), per_radius(reversed_lines(tree)), strict=True):
        for name in ("P", "E", "D", "P_lines", "E_lines", "D_lines"):
            np.testing.assert_allclose(turned[name], own[name], rtol=0, atol=EXACT, err_msg=name)
    _, case, status = statuses(reversed_lines(tree))
    assert set(status.values()) == {"pass"}
    assert case.to_dict()["arms"] == statuses(tree)[1].to_dict()["arms"]


# ---- the kernels against explicit loops -------------------------------------------------------


def test_the_integral_inside_a_radius_against_a_quadrature_of_the_same_model():
    """``_inside``: per sample, ``q_1 (l/l_1)^p`` to the first point, ``l^p (a + b l)`` through
    neighbouring points, constant beyond the last, integrated by mpmath's quadrature segment by
    segment (an explicit loop); and exact for ``c l^p``."""
    rng = np.random.default_rng(3)
    n, L = 4, 5
    l = np.sort(rng.uniform(0.01, 1.0, (n, L)), axis=1)
    q = rng.normal(size=(n, L))
    p = np.array([0.0, -0.5, 0.7, -0.9])
    for eps in (0.005, 0.3, 2.0):
        got = _tip_lines._inside(q, l, eps, p)
        for i in range(n):
            li = [mpmath.mpf(float(x)) for x in l[i]]
            qi = [mpmath.mpf(float(x)) for x in q[i]]
            pi = mpmath.mpf(float(p[i]))

            def model(x, li=li, qi=qi, pi=pi):
                if x <= li[0]:
                    return qi[0] * (x / li[0]) ** pi
                if x >= li[-1]:
                    return qi[-1]
                j = max(j for j in range(len(li)) if li[j] <= x)
                u0, u1 = qi[j] / li[j] ** pi, qi[j + 1] / li[j + 1] ** pi
                return x**pi * (u0 + (u1 - u0) * (x - li[j]) / (li[j + 1] - li[j]))

            edges = [0.0, *[x for x in li if x < eps], mpmath.mpf(eps)]
            with mpmath.workdps(30):  # from 0 in x = a u^10, which smooths the x^p singularity
                expected = mpmath.quad(lambda u, a=edges[1]: model(a * u**10) * 10 * a * u**9, [0, 1])
                expected += sum(mpmath.quad(model, [a, b]) for a, b in itertools.pairwise(edges[1:]))
            assert abs(got[i] - float(expected)) <= 1e-12 * (1 + abs(float(expected))), (i, eps)
        if eps > l[:, -1].min():
            continue  # beyond the last point the model holds q constant
        exact = 1.7 * l**-0.5
        np.testing.assert_allclose(
            _tip_lines._inside(exact, l, eps, np.full(n, -0.5)), 3.4 * eps**0.5, rtol=1e-12
        )


def test_the_exponent_against_a_fit_per_sample():
    """``exponent``: np.polyfit of log|q| on log l over the nearest points, row by row, with the
    standard error of the slope from its residuals; a row with no supply is unresolved."""
    rng = np.random.default_rng(11)
    n, L = 5, 7
    l = np.sort(rng.uniform(0.001, 1.0, (n, L)), axis=1)
    q = np.exp(rng.normal(size=(n, L))) * l ** rng.uniform(-2, 1, (n, 1))
    q[4] = 0.0
    fit = _tip_lines.exponent(q, np.ones((n, L)), l)
    k_ = _tip_lines.NEAREST
    for i in range(4):
        x, y = np.log(l[i, :k_]), np.log(q[i, :k_])
        (slope, _), (res,), *_ = np.polyfit(x, y, 1, full=True)
        se = np.sqrt(res / (k_ - 2) / ((x - x.mean()) ** 2).sum())
        assert abs(fit.p[i] - slope) <= 1e-12 and abs(fit.se[i] - se) <= 1e-12
        assert fit.resolved[i]
    assert not fit.resolved[4] and fit.p[4] == 0 and fit.bounded[4] and not fit.divergent[4]


def test_a_line_of_one_point_cannot_tell_and_is_held_constant_to_the_tip():
    """One point gives no power law: ``bounded`` and ``integrable`` are null and the checks run,
    with the supply held constant from the tip (exact for the constant fold tension)."""
    tree = ex.trouser(c=C, fold_tension=DELTA)
    line = tree["arms"]["upper_fold"]["line"]
    for block in ("jump", "plus", "minus"):
        for key, value in line[block].items():
            a = np.asarray(value)
            line[block][key] = a[:1] if a.shape[0] == 4 else a[:, :1]  # (L, ...) or (N, L, ...)
    _, case, status = statuses(tree)
    entry = case.to_dict()["arms"]["upper_fold"]["line"]
    assert entry["points"] == 1 and entry["exponent"] == {"P": None, "E": None}
    assert entry["bounded"] is None and entry["integrable"] is None
    assert set(status.values()) == {"pass"}
    np.testing.assert_allclose(
        case.supplies["P_lines"].mean, [0.0, 0.0, DELTA * RADII[0]], rtol=0, atol=EXACT
    )
