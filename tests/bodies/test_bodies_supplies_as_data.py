"""Supplies are rows of a body's table: a body that adds one needs no other edit.

A throwaway body, a string that also reports the momentum flux ``Q = [[mu s0_dot X_t]]``
as a supply of its own (with its check ``flux``), is registered at run time; its supply
then flows through the document model (``supplies.Q``), ``--expect``, the checks, the
report's supplies, the JSON, JSONL and CSV formats, and both invariance checks.
"""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.bodies import register, unregister
from jumpcheck.bodies._base import Evaluation, bracket
from jumpcheck.bodies.string import String, _Limits
from jumpcheck.cli import main
from jumpcheck.containers.json import dumps
from jumpcheck.exact import string as exact
from jumpcheck.formats import string as string_model
from jumpcheck.formats._base import document_block
from jumpcheck.kernels._jump import Term, term
from jumpcheck.quantities import CheckInfo, SupplyInfo, with_supplies

Q = SupplyInfo("Q", "vector", "force", "momentum flux through the discontinuity", check="flux")


def momentum_flux(*, X_t: np.ndarray, mu: np.ndarray, s0_dot: np.ndarray) -> Term:
    """One side of ``[[mu s0_dot X_t]]``."""
    return term((mu * s0_dot)[:, None] * X_t)


class FluxString(String):
    name = "flux-string"
    supplies = with_supplies(Q)
    checks = (
        *String.checks,
        CheckInfo("flux", "", "Q = [[mu s0_dot X_t]]", "the flux against its declaration"),
    )
    document = document_block(
        "flux-string",
        "A string that also reports its momentum flux.",
        {k: string_model.DOCUMENT.fields[k] for k in ("params", "jump", "plus", "minus")},
        string_model._finish,
        supplies=with_supplies(Q),
    )

    @classmethod
    def evaluate(cls, state, *, checks: bool = True) -> Evaluation:
        ev = super().evaluate(state, checks=checks)
        plus, minus = _Limits.of(state.plus), _Limits.of(state.minus)
        flux = bracket(momentum_flux, plus, minus, s0_dot=state.s0_dot)
        return Evaluation(ev.checks, {**ev.brackets, "Q": flux}, ev.kinematics)


@pytest.fixture
def flux_body():
    register(FluxString)
    yield FluxString
    unregister(FluxString.name)


def _tree(declared_Q=None):
    tree = exact.cayley()
    tree["body"] = "flux-string"
    tree["supplies"] = {"P": np.zeros(3)}
    if declared_Q is not None:
        tree["supplies"]["Q"] = declared_Q
    return tree


def _expected_Q(tree):
    """Cayley's chain: the heap is at rest, so Q = mu s0_dot X_t+."""
    mu, s0_dot = tree["params"]["mu"], tree["jump"]["s0_dot"]
    return mu * s0_dot[:, None] * tree["plus"]["X_t"]


def test_the_supply_is_computed_checked_and_reported(flux_body):
    tree = _tree()
    Q_exact = _expected_Q(tree)
    case = jumpcheck.check({**tree, "supplies": {"Q": Q_exact}}, per_sample=True).cases[0]
    assert list(case.supplies) == ["P", "Q", "E", "W", "D", "A", "G", "F_ext"]
    np.testing.assert_allclose(case.supplies["Q"].values, Q_exact, rtol=1e-14)
    np.testing.assert_allclose(case.supplies["Q"].mean, Q_exact.mean(axis=0), rtol=1e-12)
    assert case.check("flux").status == "pass"
    assert case.declared["supplies"] == ["Q"]
    # a wrong declaration fails the body's own check, and only that one
    wrong = jumpcheck.check({**tree, "supplies": {"Q": np.zeros(3)}}).cases[0]
    assert wrong.check("flux").status == "fail"
    assert wrong.check("flux").max_residual == pytest.approx(np.linalg.norm(Q_exact, axis=1).max())
    assert [c.id for c in wrong.checks if c.status == "fail"] == ["flux"]
    # undeclared: n/a, the inferred value is still reported
    free = jumpcheck.check(exact.cayley() | {"body": "flux-string", "supplies": None}).cases[0]
    assert free.check("flux").status == "n/a" and "no Q declared" in free.check("flux").reason


def test_the_supply_takes_part_in_both_invariance_checks(flux_body):
    case = jumpcheck.check(_tree(), boosts=[(3.0, -1.0, 2.0)]).cases[0]
    galilean, rotation = case.invariance["galilean"], case.invariance["rotation"]
    assert "Q" in galilean.max_change and galilean.passed
    assert galilean.max_change["Q"] < 1e-12
    assert list(rotation.max_change)[:2] == ["P", "Q"] and rotation.passed


def test_the_supply_flows_through_the_formats_and_the_command_line(flux_body, tmp_path):
    tree = _tree()
    path = tmp_path / "flux.json"
    path.write_bytes(dumps(tree))
    Q_mean = _expected_Q(tree).mean(axis=0)
    expect = "Q=" + ",".join(repr(float(c)) for c in Q_mean)
    runner = CliRunner()
    result = runner.invoke(main, ["validate", str(path), "--format", "json", "--expect", "P=0"])
    report = json.loads(result.stdout)["cases"][0]
    np.testing.assert_allclose(report["supplies"]["Q"]["mean"], Q_mean, rtol=1e-12)
    assert "Q" in report["invariance"]["galilean"]["max_change"]
    # --expect parses the new supply like any other; per-sample Q differs from its mean
    result = runner.invoke(main, ["validate", str(path), "--format", "json", "--expect", expect])
    assert result.exit_code == 1, result.output
    assert {c["id"]: c["status"] for c in json.loads(result.stdout)["cases"][0]["checks"]}["flux"] == "fail"
    result = runner.invoke(main, ["validate", str(path), "--format", "csv"])
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    header = list(rows[0])
    assert header.index("Q_x") > header.index("P_z") and {"Q_x", "Q_y", "Q_z"} <= set(header)
    np.testing.assert_allclose([float(r["Q_z"]) for r in rows], _expected_Q(tree)[:, 2], rtol=1e-14)
    lines = runner.invoke(main, ["validate", str(path), "--format", "jsonl"]).stdout.splitlines()
    assert "Q" in json.loads(lines[0])["supplies"]


def test_a_body_without_the_supply_rejects_its_declaration(flux_body):
    tree = exact.cayley()
    tree["supplies"] = {"Q": np.zeros(3)}
    with pytest.raises(jumpcheck.JumpcheckError) as err:
        jumpcheck.check(tree)
    assert err.value.location == "supplies.Q"
    assert err.value.message == "unknown field (a string declares P, E or W)"
