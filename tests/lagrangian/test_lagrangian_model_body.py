"""Model bodies in the engine (issue 17): a Body made from a derivation, documents with ``"body":
"model"``, ``--model`` on the command line and ``model`` in the configuration, the trust rule, and
the extensible string's exact solutions checked end to end.

Exact solutions of ``ℒ = ½ mu X_t·X_t − U(lambda)``, ``lambda = |X_s|`` (s the reference arc
length), derived by hand (the derivation's own test, lagrangian/test_lagrangian_extensible.py, has the
conditions ``P = [[sigma τ + mu s0_dot X_t]]``, ``E = [[sigma τ·X_t + s0_dot (½ mu X_t·X_t + U)]] −
½ P·(X_t+ + X_t−)``, ``τ = X_s/lambda``):

- a kink between straight segments of stretch lambda along e− (behind, at rest) and e+ (ahead),
  running at s0_dot = c: ``X− = lambda s e−``, ``X+ = lambda c t e− + lambda (s − c t) e+``, so
  ``X_s± = lambda e±``, ``X_t+ = lambda c (e− − e+)``, ``X_t− = 0``. Then
  ``P = (sigma − mu lambda c²)(e+ − e−)``, zero at the free speed ``c² = sigma/(mu lambda)``, and
  ``E = lambda c (1 − cos θ)(mu lambda c² − sigma) + ½ (sigma − mu lambda c²) lambda c · 2 (1 − cos θ)
  = 0`` at any speed;
- a longitudinal shock along e: ``[[v]] = −c [[lambda]]`` and ``P = 0`` give
  ``mu c² = [[sigma]]/[[lambda]]``; ``E = c ([[U]] − ½ (sigma+ + sigma−)[[lambda]])``, the trapezoid
  rule's error on ``∫ sigma dlambda``: 0 for the linear law, ``−c K [[lambda]]³/6`` for
  ``U = ½ EA (lambda − 1)² + ⅓ K (lambda − 1)³``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.bodies import BODIES
from jumpcheck.bodies.elastica import Elastica
from jumpcheck.bodies.string import String
from jumpcheck.cli import main
from jumpcheck.containers.json import dumps
from jumpcheck.errors import JumpcheckError
from jumpcheck.lagrangian.body import model_body
from jumpcheck.render import RENDERERS
from jumpcheck.report import Status
from tests.helpers import ROOT, SAMPLES
from tests.helpers.lagrangian import TWIST

HARDENING = textwrap.dedent(
    '''
    """A string whose tension hardens with stretch."""
    from jumpcheck.lagrangian import Model, dot, norm

    model = Model("hardening-string", "An elastic string with a cubic term in U.")
    mu = model.param("mu", "mass per reference length", sign="positive")
    EA = model.param("EA", "axial stiffness", sign="positive")
    K = model.param("K", "hardening modulus")
    X = model.position()
    lam = model.quantity("lambda", norm(X.s), "stretch |X_s|")
    U = model.quantity("U", EA / 2 * (lam - 1) ** 2 + K / 3 * (lam - 1) ** 3, "stored energy")
    sigma = model.law("sigma", U, lam, "tension dU/dlambda")
    model.density(mu / 2 * dot(X.t, X.t) - U)
    '''
)


@pytest.fixture(autouse=True)
def _registry():
    """Each test's model bodies leave the registry when it ends (a model's supply named like another
    body's, such as the twisting string's scalar Q, would otherwise be what --expect Q parses)."""
    from jumpcheck import bodies

    before = set(bodies._ADDED)
    yield
    for name in set(bodies._ADDED) - before:
        bodies.unregister(name)


@pytest.fixture
def hardening(tmp_path):
    path = tmp_path / "hardening.py"
    path.write_text(HARDENING)
    return path


def kink(n=40, *, seed=17, speed=1.0, boost=False, sigma=None, mu=0.3, EA=40.0):
    """The exact kink (module docstring) at ``speed`` times the free speed, as a model document."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.2, 2.8, n)
    lam = rng.uniform(1.01, 1.3, n)
    tension = EA * (lam - 1)
    c = speed * np.sqrt(tension / (mu * lam)) * rng.choice([-1.0, 1.0], n)
    e_m = np.tile([1.0, 0.0, 0.0], (n, 1))
    e_p = np.stack([np.cos(theta), np.sin(theta), np.zeros(n)], axis=1)
    C = rng.normal(size=(n, 3)) * 5 if boost else np.zeros((n, 3))
    t = np.linspace(0.0, 1.0, n)
    X = C * t[:, None]
    plus = {"X": X, "X_s": lam[:, None] * e_p, "X_t": C + (c * lam)[:, None] * (e_m - e_p)}
    minus = {"X": X, "X_s": lam[:, None] * e_m, "X_t": C}
    if sigma is not None:
        plus["sigma"] = minus["sigma"] = sigma * tension
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "model": "extensible-string",
        "name": "kink",
        "params": {"mu": mu, "EA": EA},
        "jump": {"s0_dot": c, "t": t},
        "plus": plus,
        "minus": minus,
    }
    expected_P = (tension - mu * lam * c**2)[:, None] * (e_p - e_m)
    return tree, expected_P, tension


def _status(case, check):
    return case.check(check).status


# --- the body ---------------------------------------------------------------------------------


def test_the_body_of_a_model_is_made_from_its_derivation():
    body = model_body("extensible-string")
    assert body.name == "model:extensible-string" and BODIES[body.name] is body
    assert [c.id for c in body.checks] == [
        "position",
        "velocity_compatibility",
        "acceleration_compatibility",
        "mass",
        "momentum",
        "energy",
        "constitutive",
        "bulk_momentum",
        "dissipation",
    ]
    assert [s.name for s in body.supplies] == ["P", "E", "W", "D", "A", "G", "F_ext"]
    # the derived string and elastica list the hand-written bodies' checks, in the same order
    for name, hand in (("string", String), ("elastica", Elastica)):
        derived = model_body(name)
        assert [c.id for c in derived.checks] == [c.id for c in hand.checks]
        assert derived.supplies == hand.supplies
        assert [c.equation for c in derived.checks] == [c.equation for c in hand.checks]
        # at a free or driven end, the same labels (boundarymomentum, boundaryenergy of the string)
        at_end = {c.id: derived.boundary_equations.get(c.id, c.equation) for c in derived.checks}
        assert at_end == {c.id: hand.boundary_equations.get(c.id, c.equation) for c in hand.checks}
    # the state's fields carry how they transform: X a position, X_t a velocity, the rest vectors
    import dataclasses

    meta = {f.name: f.metadata for f in dataclasses.fields(model_body("elastica")._side_class)}
    assert meta["X"] == {"spatial": True, "role": "position"}
    assert meta["X_t"] == {"spatial": True, "role": "velocity"}
    assert meta["X_ts"] == {"spatial": True, "role": None} and meta["X_sss"]["spatial"]
    assert "spatial" not in meta["sigma"] and "spatial" not in meta["mu"]


def test_what_extraction_needs_for_a_model():
    """The limits a model's field documents need: the hand-written bodies' recipes for the string and
    the elastica (the tension is fitted from fields.sigma); the extensible string's tension is optional."""
    from jumpcheck.extraction import RECIPES

    for name in ("string", "elastica"):
        recipe = model_body(name).extraction_recipe()
        assert recipe["limits"] == RECIPES[name].limits and recipe["kink_order"] == RECIPES[name].kink_order
        assert recipe["scalars"] == {"sigma": True}
        assert recipe["second"] == RECIPES[name].second
    extensible = model_body("extensible-string").extraction_recipe()
    assert extensible == {
        "limits": {"X": (0, 0), "X_s": (0, 1), "X_t": (1, 0)},
        "scalars": {"sigma": False},
        "kink_order": 1,
        "unsupported": [],
        "second": {"X_tt": (2, 0), "X_ts": (1, 1), "X_ss": (0, 2)},
    }


def test_a_model_file_may_not_take_a_built_in_models_name(tmp_path):
    path = tmp_path / "mystring.py"
    path.write_text(
        "from jumpcheck.lagrangian import Model, dot\n"
        "model = Model('string')\nmu = model.param('mu')\nX = model.position()\n"
        "model.density(mu / 2 * dot(X.t, X.t))\n"
    )
    with pytest.raises(JumpcheckError, match="the name of a built-in model"):
        model_body(str(path))


# --- the extensible string's exact solutions, end to end ---------------------------------------


@pytest.mark.parametrize("boost", [False, True])
@pytest.mark.parametrize("sigma", [None, 1.0])
def test_a_free_kink_in_a_stretched_string(boost, sigma):
    tree, _, _ = kink(boost=boost, sigma=sigma)
    tree["supplies"] = {"P": [0, 0, 0], "E": 0.0}
    report = jumpcheck.check(tree, boosts=[(1e3, 0, 0)])
    case = report.cases[0]
    assert report.passed, case.to_dict()
    assert [c.status for c in case.checks] == [
        Status.PASS,
        Status.PASS,
        Status.NA,  # acceleration_compatibility: no X_tt, X_ts, X_ss, s0_ddot given
        Status.NA,
        Status.PASS,
        Status.PASS,
        Status.PASS if sigma else Status.NA,
        Status.NA,
        Status.NA,
    ]
    if sigma is None:
        assert case.check("constitutive").reason == "sigma is not given: the law sigma = ∂U/∂lambda gives it"
    assert case.invariance["galilean"].passed and case.invariance["rotation"].passed
    assert case.body == "model:extensible-string" and case.agent == "mean"


def test_a_kink_off_the_free_speed_needs_a_force_but_absorbs_no_power():
    tree, expected_P, _ = kink(speed=0.7)
    case = jumpcheck.check(tree, per_sample=True).cases[0]
    np.testing.assert_allclose(case.supplies["P"].values, expected_P, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(case.supplies["F_ext"].values, -expected_P, rtol=1e-12, atol=1e-12)
    assert np.linalg.norm(expected_P, axis=1).min() > 0.1  # a peg pushes on it
    assert np.abs(case.supplies["E"].values).max() < 1e-12
    assert case.passed  # nothing declared: P is reported, not checked


def test_the_constitutive_check_compares_a_given_tension_with_the_law():
    tree, _, tension = kink(sigma=1.1)
    case = jumpcheck.check(tree).cases[0]
    verdict = case.check("constitutive")
    assert verdict.status == Status.FAIL
    np.testing.assert_allclose(verdict.max_residual, 0.1 * tension.max(), rtol=1e-9)
    # the scale is |sigma| + |EA (lambda − 1)|: the scaled residual is 0.1/2.1
    np.testing.assert_allclose(verdict.max_scaled_residual, 0.1 / 2.1, rtol=1e-9)
    # the momentum uses the given tension: at the law's free speed, P = 0.1 sigma (e+ − e−)
    tree["supplies"] = {"P": [0.0, 0.0, 0.0]}
    case = jumpcheck.check(tree, skip=["constitutive"], model="extensible-string", per_sample=True).cases[0]
    assert [c.id for c in case.checks if c.status == Status.FAIL] == ["momentum"]
    e_p, e_m = tree["plus"]["X_s"], tree["minus"]["X_s"]  # lambda e±
    lam = np.linalg.norm(e_m, axis=1)[:, None]
    np.testing.assert_allclose(
        case.supplies["P"].values, 0.1 * tension[:, None] * (e_p - e_m) / lam, rtol=1e-9
    )


def _shock(lam_m, lam_p, v_m, tension, mu, sign):
    c = sign * np.sqrt((tension(lam_p) - tension(lam_m)) / (mu * (lam_p - lam_m)))
    v_p = v_m - c * (lam_p - lam_m)
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "jump": {"s0_dot": [c]},
        "plus": {"X": [0, 0, 0], "X_s": [lam_p, 0, 0], "X_t": [v_p, 0, 0]},
        "minus": {"X": [0, 0, 0], "X_s": [lam_m, 0, 0], "X_t": [v_m, 0, 0]},
        "supplies": {"P": [0, 0, 0]},
    }, c


def test_a_shock_in_a_hardening_string_dissipates_the_trapezoid_error(hardening):
    EA, K, mu, lam_m, lam_p = 50.0, 400.0, 0.2, 1.1, 1.3

    def tension(lam):
        return EA * (lam - 1) + K * (lam - 1) ** 2

    for v_m, sign in ((0.0, -1.0), (0.4, -1.0), (0.0, 1.0)):
        tree, c = _shock(lam_m, lam_p, v_m, tension, mu, sign)
        tree["params"] = {"mu": mu, "EA": EA, "K": K}
        report = jumpcheck.check(tree, model=hardening, passive=True)
        case = report.cases[0]
        expected = -c * K * (lam_p - lam_m) ** 3 / 6  # independent: the trapezoid rule's error
        np.testing.assert_allclose(case.supplies["E"].mean, expected, rtol=1e-11)
        assert (
            _status(case, "momentum") == Status.PASS
            and _status(case, "velocity_compatibility") == Status.PASS
        )
        # a passive shock must absorb power: the one running into the less stretched side does
        assert _status(case, "dissipation") == (Status.PASS if c < 0 else Status.FAIL)
        assert case.body == "model:hardening-string" and case.invariance["galilean"].passed


def test_a_shock_with_the_linear_law_dissipates_nothing():
    EA, mu = 50.0, 0.2
    tree, c = _shock(1.05, 1.2, 0.7, lambda lam: EA * (lam - 1), mu, -1.0)
    tree["params"] = {"mu": mu, "EA": EA}
    tree["supplies"]["E"] = 0.0
    report = jumpcheck.check(tree, model="extensible-string")
    assert report.passed
    np.testing.assert_allclose(c**2, EA / mu)  # the sound speed


def test_a_moving_mass_jump_fails_mass_and_galilean_invariance():
    """A kink between strings of different mu moving through them: ΔP = [[mu]] s0_dot C."""
    tree, _, _ = kink(n=8)
    tree["plus"]["mu"], tree["minus"]["mu"] = 0.4, 0.3
    tree["params"] = {"EA": 40.0}
    case = jumpcheck.check(tree).cases[0]
    assert _status(case, "mass") == Status.FAIL
    galilean = case.invariance["galilean"]
    assert not galilean.passed and "mass is not conserved" in galilean.reason
    C = np.linalg.norm(galilean.boosts[0])
    np.testing.assert_allclose(galilean.max_change["P"], 0.1 * np.abs(tree["jump"]["s0_dot"]).max() * C)


def test_a_reservoir_side_of_the_string_model():
    """Cayley's chain as a model document: the heap needs no X, X_s; position is n/a as for the body."""
    case = jumpcheck.check(SAMPLES / "string-cayley.json").cases[0]
    tree = json.loads((SAMPLES / "string-cayley.json").read_text())
    derived = jumpcheck.check({**tree, "body": "model", "model": "string"}).cases[0]
    assert derived.check("position").reason == case.check("position").reason
    assert derived.agent == case.agent == "minus"
    with pytest.raises(
        JumpcheckError, match=r"minus\.X_s: required when a reservoir side has non-zero sigma"
    ):
        jumpcheck.check(
            {**tree, "body": "model", "model": "string", "minus": {"reservoir": True, "sigma": 1.0}}
        )


# --- which models are loaded: the trust rule ---------------------------------------------------


def _write(tmp_path, name, tree):
    path = tmp_path / name
    path.write_bytes(dumps(tree))
    return path


def test_a_document_never_loads_a_model_file(tmp_path):
    """A document may name a built-in model; a model file sitting next to it, or named by it, is
    not imported (the file would write a marker when imported)."""
    marker = tmp_path / "imported"
    (tmp_path / "evil.py").write_text(
        f"open({str(marker)!r}, 'w').write('x')\n"
        "from jumpcheck.lagrangian import Model, dot\n"
        "model = Model('evil')\nmu = model.param('mu')\nX = model.position()\n"
        "model.density(mu / 2 * dot(X.t, X.t))\n"
    )
    tree, _, _ = kink(n=2)
    for i, named in enumerate(("evil", "evil.py", str(tmp_path / "evil.py"))):
        _write(tmp_path, f"doc{i}.json", {**tree, "model": named})
    result = CliRunner().invoke(main, ["validate", str(tmp_path), "--quiet"])
    assert result.exit_code == 2
    assert not marker.exists()
    for line in result.stderr.strip().splitlines():
        assert "model: unknown model" in line and "a document may name a built-in model" in line, line


def test_the_command_lines_model_and_the_documents_it_checks(tmp_path, hardening):
    tree, _ = _shock(1.1, 1.3, 0.0, lambda lam: 50.0 * (lam - 1) + 400.0 * (lam - 1) ** 2, 0.2, -1.0)
    tree["params"] = {"mu": 0.2, "EA": 50.0, "K": 400.0}
    unnamed = _write(tmp_path, "unnamed.json", tree)
    named = _write(tmp_path, "named.json", {**tree, "model": "hardening-string"})
    runner = CliRunner()
    for path in (unnamed, named):
        result = runner.invoke(
            main, ["validate", "--model", str(hardening), str(path), "--skip", "constitutive"]
        )
        assert result.exit_code == 0, result.output + result.stderr
        assert "(model:hardening-string, 1 sample): PASS" in result.stdout
    # without --model: the document names no built-in model
    for path, message in (
        (
            unnamed,
            "model: a model document names its model: a built-in model (string, elastica, "
            "extensible-string), or is checked with --model PATH",
        ),
        (named, "model: unknown model 'hardening-string': a document may name a built-in model"),
    ):
        result = runner.invoke(main, ["validate", str(path)])
        assert result.exit_code == 2 and message in result.stderr and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and result.stderr.startswith(str(path))
    # a bad model file: one line naming it, exit 2
    bad = tmp_path / "bad.py"
    bad.write_text("x = (\n")
    result = runner.invoke(main, ["validate", "--model", str(bad), str(unnamed)])
    assert result.exit_code == 2
    assert result.stderr == f"{bad}: model: line 1: '(' was never closed\n"


def test_the_configurations_model(tmp_path, hardening, monkeypatch):
    """``model = "models/hardening.py"`` in [tool.jumpcheck]: relative to the configuration's folder;
    its check ids may be skipped there."""
    (tmp_path / ".git").mkdir()
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "hardening.py").write_text(hardening.read_text())
    (tmp_path / "pyproject.toml").write_text(
        '[tool.jumpcheck]\nmodel = "models/hardening.py"\nskip = ["constitutive"]\n'
    )
    (tmp_path / "runs").mkdir()
    tree, _ = _shock(1.1, 1.3, 0.0, lambda lam: 50.0 * (lam - 1) + 400.0 * (lam - 1) ** 2, 0.2, -1.0)
    tree["params"] = {"mu": 0.2, "EA": 50.0, "K": 400.0}
    _write(tmp_path / "runs", "shock.json", tree)
    monkeypatch.chdir(tmp_path / "runs")
    result = CliRunner().invoke(main, ["validate", "shock.json", "--format", "json"])
    assert result.exit_code == 0, result.stderr
    case = json.loads(result.stdout)["cases"][0]
    assert case["body"] == "model:hardening-string"
    assert "constitutive" not in [c["id"] for c in case["checks"]]
    (tmp_path / "pyproject.toml").write_text("[tool.jumpcheck]\nmodel = 3\n")
    result = CliRunner().invoke(main, ["validate", "shock.json"])
    assert result.exit_code == 2
    assert "tool.jumpcheck.model: expected a model's name or a .py file, got int" in result.stderr


def test_workers_check_model_documents_like_a_serial_run(tmp_path, hardening):
    for i in range(3):
        tree, _, _ = kink(n=5, seed=i)
        tree = {k: v for k, v in tree.items() if k != "model"}  # read as the command line's model
        _write(tmp_path, f"k{i}.json", tree)
    serial = jumpcheck.check_many([tmp_path], model="extensible-string")
    parallel = jumpcheck.check_many([tmp_path], model="extensible-string", jobs=2)
    assert serial.to_dict() == parallel.to_dict() and len(serial.cases) == 3 and not serial.errors


@pytest.mark.parametrize("fmt", sorted(RENDERERS))
def test_every_format_renders_a_model_case(tmp_path, fmt):
    tree, _, _ = kink(n=4, sigma=1.0)
    path = _write(tmp_path, "kink.json", tree)
    result = CliRunner().invoke(main, ["validate", str(path), "--format", fmt])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.strip()
    if fmt == "csv":
        assert "check:constitutive" in result.stdout.splitlines()[0]


# --- equations and schema ----------------------------------------------------------------------


def test_equations_of_a_model(hardening):
    runner = CliRunner()
    text = runner.invoke(main, ["equations", "--model", str(hardening)])
    assert text.exit_code == 0
    body = model_body(str(hardening))
    for check in body.checks[:-1]:  # dissipation is the engine's
        if not check.record:  # bulk_momentum is checked over an extraction's windows
            assert f"\n{check.id} " in text.stdout
    assert "E > 0 is power taken out of the body" in text.stdout and "F_ext = -P" in text.stdout
    latex = runner.invoke(main, ["equations", "--model", "elastica", "--latex"])
    assert latex.exit_code == 0 and latex.stdout.startswith(r"\begin{align}")
    assert r"\tag{tangent\_rate\_compatibility}" in latex.stdout
    assert runner.invoke(main, ["equations", "--latex"]).exit_code == 2
    assert runner.invoke(main, ["equations", "string", "--model", "string"]).exit_code == 2


def test_schema_of_a_model():
    result = CliRunner().invoke(main, ["schema", "--model", "extensible-string"])
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    assert schema["title"] == "jumpcheck jump-state document of the model extensible-string"
    side = schema["$defs"]["ModelExtensibleStringSide"]["properties"]
    assert {"X", "X_s", "X_t", "sigma", "mu", "EA", "uncertainty"} <= set(side)
    assert set(schema["$defs"]["ModelExtensibleStringParams"]["properties"]) == {"mu", "EA"}


def test_a_built_in_body_never_imports_sympy():
    code = (
        "import sys\nfrom jumpcheck.cli import main\n"
        "try:\n    main(['validate', 'samples/string-cayley.json', 'samples/elastica-rolling.json'])\n"
        "except SystemExit:\n    pass\nsys.stderr.write(str('sympy' in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stderr.strip() == "False"


# --- further fields and constant vectors go through the engine with no code of theirs -----------


def _model_file(tmp_path, name, text):
    path = tmp_path / name
    path.write_text("from jumpcheck.lagrangian import Model, dot, norm\n" + textwrap.dedent(text))
    return path


def _sides(rng, n, **extra):
    side = {"X": rng.normal(size=(n, 3)), "X_t": rng.normal(size=(n, 3)), "sigma": rng.normal(size=n)}
    X_s = rng.normal(size=(n, 3))
    side["X_s"] = X_s / np.linalg.norm(X_s, axis=1)[:, None]
    return {**side, **extra}


def test_a_further_field_has_its_supply_checked_declared_and_invariant(tmp_path):
    """A string carrying a twist angle phi (ℒ += ½ rho phi_t² − ½ k phi_s²): its supply
    Q = [[k phi_s + rho s0_dot phi_t]] is a row of the report, may be declared, and is Galilean
    invariant; phi's continuity and its rate are checks."""
    path = tmp_path / "twist.py"
    path.write_text(TWIST)
    rng = np.random.default_rng(4)
    n = 6
    s0_dot = rng.normal(size=n)
    minus = _sides(rng, n, phi=np.zeros(n), phi_s=rng.normal(size=n), phi_t=rng.normal(size=n))
    plus = _sides(rng, n, phi=np.zeros(n), phi_s=rng.normal(size=n))
    plus["phi_t"] = minus["phi_t"] - s0_dot * (plus["phi_s"] - minus["phi_s"])  # phi's rate compatibility
    rho, k = 0.5, 2.0
    Q = k * (plus["phi_s"] - minus["phi_s"]) + rho * s0_dot * (plus["phi_t"] - minus["phi_t"])
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "params": {"mu": 1.0, "rho": rho, "k": k},
        "jump": {"s0_dot": s0_dot},
        "plus": plus,
        "minus": minus,
        "supplies": {"Q": Q},
    }
    case = jumpcheck.check(tree, model=path, per_sample=True).cases[0]
    ids = [c.id for c in case.checks]
    assert ids[:2] == ["position", "velocity_compatibility"]
    assert {"phi_continuity", "phi_rate_compatibility", "Q"} <= set(ids)
    assert _status(case, "phi_rate_compatibility") == Status.PASS and _status(case, "Q") == Status.PASS
    np.testing.assert_allclose(case.supplies["Q"].values, Q, rtol=1e-12)
    assert case.invariance["galilean"].passed and "Q" in case.invariance["galilean"].max_change
    assert "Q" in case.invariance["rotation"].max_change
    off = jumpcheck.check({**tree, "supplies": {"Q": Q + 1.0}}, model=path).cases[0]
    assert _status(off, "Q") == Status.FAIL


def test_a_constant_vector_rotates_with_the_body(tmp_path):
    """A string on a foundation pulling along e (ℒ −= ½ kf (X·e)²): e is rotated with the state, so
    P and E are objective, and E carries ½ kf s0_dot (X·e)² on both sides, which cancels."""
    path = _model_file(
        tmp_path,
        "foundation.py",
        """
        model = Model("foundation")
        mu, kf = model.param("mu"), model.param("kf")
        e = model.vector_param("e", "the foundation's normal")
        X = model.position()
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density(mu / 2 * dot(X.t, X.t) - sigma / 2 * (dot(X.s, X.s) - 1) - kf / 2 * dot(X, e) ** 2)
        """,
    )
    rng = np.random.default_rng(5)
    n = 6
    plus, minus = _sides(rng, n), _sides(rng, n)
    minus["X"] = plus["X"]
    jump_block = {"s0_dot": rng.normal(size=n), "t": np.linspace(0, 1, n)}
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "params": {"mu": 0.8, "kf": 3.0, "e": [0, 0.6, 0.8]},
        "jump": jump_block,
        "plus": plus,
        "minus": minus,
    }
    case = jumpcheck.check(tree, model=path, per_sample=True).cases[0]
    string = jumpcheck.check({**tree, "model": "string", "params": {"mu": 0.8}}, per_sample=True).cases[0]
    for name in ("P", "E", "W", "D"):
        np.testing.assert_allclose(
            case.supplies[name].values, string.supplies[name].values, rtol=1e-12, atol=1e-12
        )
    assert case.invariance["rotation"].passed and case.invariance["galilean"].passed
