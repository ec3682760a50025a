"""Field documents of model bodies (issue 17): validation, extraction, the bulk residual derived
from the model's Lagrangian, the command line and the library.

- The built-in models ``string`` and ``elastica`` extract exactly what the hand-written bodies
  extract (the same recipe, ladder and fits: every limit and δ bit for bit), and their bulk
  residuals, evaluated from the derivation's ``bulk.X`` by generated kernels, reproduce the
  hand-written bulkmomentum and bulkmomentumelastica on the same fits to 1e-12 (measured: below
  1e-15).
- The extensible string on Routh's lariat in a string stretched by lambda (``sigma = EA (lambda -
  1) = mu lambda v²``, jumpcheck.exact.fields.ExtensibleLariat): its bulk equation ``mu X_tt −
  ∂s(sigma X_s / lambda)`` vanishes within its band; the same fields read as the inextensible
  string leave ``mu X_tt − ∂s(sigma X_s) = (1 − lambda) mu v² X_ss``, a residual of exactly
  ``(lambda − 1)/(lambda + 1)`` of its scale, and ``|X_s| − 1 = lambda − 1``.
- The derived sensitivities that propagate the fits' errors are checked against central
  differences of the residual, and the residual against ``∂s(sigma X_s / lambda)`` written out.
"""

from __future__ import annotations

import copy
import json
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck import extract
from jumpcheck.cli import main
from jumpcheck.documents import parse, parse_with_pydantic
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.fields import ExtensibleLariat, sample
from jumpcheck.extraction import Settings, diagnose, promised_order
from jumpcheck.extraction._bulk import _WRITTEN
from jumpcheck.extraction._recipes import recipe_for
from jumpcheck.lagrangian.body import model_body
from jumpcheck.readers import read_tree
from jumpcheck.report import Status
from jumpcheck.writers import write_tree
from tests.helpers import SAMPLES

HARDENING = textwrap.dedent(
    '''
    """A string whose tension hardens with stretch."""
    from jumpcheck.lagrangian import Model, dot, norm

    model = Model("hardening-string", "An elastic string whose tension stiffens with stretch.")
    mu = model.param("mu", "mass per reference length", sign="positive")
    EA = model.param("EA", "axial stiffness at rest", sign="positive")
    K = model.param("K", "stiffening modulus", sign="nonnegative")
    X = model.position()
    lam = model.quantity("lambda", norm(X.s), "stretch |X_s|")
    U = model.quantity("U", EA / 2 * (lam - 1) ** 2 + K / 3 * (lam - 1) ** 3, "stored energy")
    sigma = model.law("sigma", U, lam, "tension dU/dlambda")
    model.density(mu / 2 * dot(X.t, X.t) - U)
    '''
)


@pytest.fixture(autouse=True)
def _registry():
    """Model bodies registered by a test leave the registry when it ends."""
    from jumpcheck import bodies

    before = set(bodies._ADDED)
    yield
    for name in set(bodies._ADDED) - before:
        bodies.unregister(name)


def as_model(tree):
    return {**tree, "body": "model", "model": tree["body"]}


def as_string(tree):
    """The same fields read as the inextensible string (its only parameter is mu)."""
    out = copy.deepcopy(tree)
    out["body"] = "string"
    out.pop("model")
    out["params"] = {"mu": tree["params"]["mu"]}
    return out


@pytest.fixture(scope="module")
def stretched():
    """The lariat in a string stretched by 10 %, on 100 nodes and 31 frames."""
    motion = ExtensibleLariat(v=1.5, stretch=1.1)
    return motion, sample(motion, 100, frames=31)


# --- the built-in string and elastica extract as the hand-written bodies do ----------------------


def _same(got, want):
    """Nested trees of arrays equal, key order included (the uncertainty block nests correlations)."""
    assert list(got) == list(want)
    for key, value in want.items():
        if isinstance(value, dict):
            _same(got[key], value)
        elif not isinstance(value, bool):
            np.testing.assert_array_equal(got[key], value)


def _without(block, names):
    """A tree's block without ``names``, in its uncertainty and correlation blocks too."""
    out = {k: v for k, v in block.items() if k not in names}
    for key in ("uncertainty", "correlation"):
        if isinstance(out.get(key), dict):
            out[key] = _without(out[key], names)
    return out


@pytest.mark.parametrize(
    "name",
    [
        "fields-string-lariat-n100.npz",
        "fields-string-lariat-tracked.npz",
        "fields-string-cayley.npz",
        "fields-elastica-peel-tracked.npz",
    ],
)
def test_built_in_models_extract_as_the_hand_written_bodies(name):
    tree = read_tree(str(SAMPLES / name))
    hand = extract(parse(tree))
    derived = extract(parse(as_model(tree)))
    assert derived.tree["body"] == "model" and derived.tree["model"] == tree["body"]
    assert derived.info["body"] == "model" and derived.info["model"] == tree["body"]
    np.testing.assert_array_equal(derived.frames, hand.frames)
    # the hand-written bodies' documents carry acceleration_compatibility's limits, and so does a
    # model's: its body lists them as "second", as the built-in recipes do
    further = {"string": {"X_tt", "X_ts", "X_ss"}, "elastica": {"X_tt"}}[tree["body"]]
    assert model_body(tree["body"]).extraction_recipe()["second"].keys() == further
    assert hand.info["acceleration"] == {"written": True, "fields": [*sorted(further), "s0_ddot"]}
    assert set(recipe_for(model_body(tree["body"])).second) == further
    assert derived.info["acceleration"] == hand.info["acceleration"]
    for block in ("plus", "minus", "jump"):
        want, got = hand.tree[block], derived.tree[block]
        assert list(got) == list(want)
        _same(got, want)
    assert derived.info["adaptive"] == hand.info["adaptive"] and derived.info["track"] == hand.info["track"]
    # the bulk residual: the derivation's bulk.X on the same fits as the hand-written balance
    assert set(derived.info["bulk_momentum"]) == set(hand.info["bulk_momentum"])
    for side, want in hand.info["bulk_momentum"].items():
        got = derived.info["bulk_momentum"][side]
        assert list(got) == ["residual", "scale", "uncertainty", "length", "straddles"] == list(want)
        assert got["straddles"] == want["straddles"]
        scale = np.asarray(want["scale"])
        for key in ("residual", "scale", "uncertainty", "length"):
            a, b = np.asarray(got[key]), np.asarray(want[key])
            assert np.isfinite(b).mean() > 0.8
            np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
            ok = np.isfinite(b)
            assert np.max(np.abs(a[ok] - b[ok]) / np.abs(b[ok])) < 1e-12
            assert np.max(np.abs(a[ok] - b[ok]) / scale[ok]) < 1e-12
    # checked, the model-extracted document reports what the hand-extracted one does
    hand_case = jumpcheck.check(hand.tree).cases[0]
    derived_case = jumpcheck.check(derived.tree).cases[0]
    assert derived_case.body == f"model:{tree['body']}"
    # acceleration_compatibility included: the model's document carries the same limits
    assert [(c.id, c.status) for c in derived_case.checks] == [(c.id, c.status) for c in hand_case.checks]
    heap = any(tree.get(side, {}).get("reservoir") for side in ("plus", "minus"))
    assert derived_case.check("acceleration_compatibility").status == ("n/a" if heap else "pass")


def test_a_models_field_document_with_a_free_end_extracts_as_the_hand_written_body():
    """The whirled whip's free tip (void plus side) read as the model ``string``: the same
    one-sided limits, the void side written as such, and the same checks; P = 0 at the tip."""
    tree = read_tree(str(SAMPLES / "fields-string-whip-tip.npz"))
    assert tree["plus"]["void"] is True
    hand = extract(parse(tree))
    derived = extract(parse(as_model(tree)))
    assert derived.tree["plus"] == hand.tree["plus"] == {"void": True}
    _same(derived.tree["minus"], hand.tree["minus"])
    hand_case = jumpcheck.check(hand.tree).cases[0]
    derived_case = jumpcheck.check(derived.tree).cases[0]
    assert [(c.id, c.status) for c in derived_case.checks] == [(c.id, c.status) for c in hand_case.checks]
    assert derived_case.check("momentum").status == "pass"
    assert derived_case.check("acceleration_compatibility").status == "n/a"


def test_the_bulk_kernels_of_the_built_in_models_are_the_hand_written_balances(rng):
    """On random jets (8 nodes of 500 windows): residual, scale, variance and change."""
    for name, vectors in (
        ("string", ("X_s", "X_ss", "X_tt")),
        ("elastica", ("X_s", "X_ss", "X_tt", "X_ssss", "X_ttss")),
    ):
        jets = {n: tuple(rng.normal(size=(500, 8, 3)) for _ in range(3)) for n in vectors}
        jets.update({n: tuple(rng.normal(size=(500, 8, 1)) for _ in range(3)) for n in ("sigma", "sigma_s")})
        params = {"mu": 1.3, "M": 0.2, "B": 0.7} if name == "elastica" else {"mu": 1.3}
        balance = model_body(name).bulk_balance()
        assert (balance.shape, balance.rates, balance.scalars) == (
            _WRITTEN[name].shape,
            _WRITTEN[name].rates,
            _WRITTEN[name].scalars,
        )
        for want, got in zip(
            _WRITTEN[name].evaluate(jets, params), balance.evaluate(jets, params), strict=True
        ):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


# --- the extensible string's own bulk equation --------------------------------------------------


def test_the_extensible_strings_bulk_residual_and_its_sensitivities(rng):
    """``mu X_tt − ∂s(sigma X_s/lambda)`` written out, ``sigma = EA (lambda − 1)``; and the propagated
    change and variance against central differences of the residual in each jet."""
    balance = model_body("extensible-string").bulk_balance()
    assert (balance.shape, balance.rates, balance.scalars) == (2, {2: (0,)}, {})
    assert set(balance.vectors) == {"X_s", "X_ss", "X_tt"}  # the tension comes from the law
    n, mu, EA = 200, 0.3, 40.0
    value = {
        "X_s": rng.normal(size=(n, 1, 3)) * 0.3 + [1.05, 0, 0],
        "X_ss": rng.normal(size=(n, 1, 3)),
        "X_tt": rng.normal(size=(n, 1, 3)),
    }
    stat = {k: rng.uniform(0.01, 0.1, size=(n, 1, 3)) for k in value}
    delta = {k: rng.normal(size=(n, 1, 3)) * 1e-3 for k in value}
    jets = {k: (value[k], stat[k], delta[k]) for k in value}
    total, scale, stat2, change = balance.evaluate(jets, {"mu": mu, "EA": EA})

    def residual(v):
        lam = np.linalg.norm(v["X_s"], axis=-1, keepdims=True)
        lam_s = np.sum(v["X_s"] * v["X_ss"], axis=-1, keepdims=True) / lam
        sigma = EA * (lam - 1)
        return (
            mu * v["X_tt"] - (EA * lam_s / lam - sigma * lam_s / lam**2) * v["X_s"] - sigma / lam * v["X_ss"]
        )

    np.testing.assert_allclose(total, residual(value), rtol=1e-12, atol=1e-12)
    assert (scale >= np.linalg.norm(total, axis=-1) - 1e-12).all()
    h = 1e-6
    want_change = 0.0
    want_stat2 = 0.0
    for name in value:
        for k in range(3):
            step = np.zeros(3)
            step[k] = h
            up = residual({**value, name: value[name] + step})
            down = residual({**value, name: value[name] - step})
            column = (up - down) / (2 * h)
            want_change = want_change + column * delta[name][..., k : k + 1]
            want_stat2 = want_stat2 + (column * stat[name][..., k : k + 1]) ** 2
    np.testing.assert_allclose(change, want_change, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(stat2, want_stat2, rtol=1e-6, atol=1e-9)


def test_the_stretched_lariat_solves_the_extensible_string_and_not_the_string(stretched):
    motion, tree = stretched
    lam = motion.stretch
    result = extract(tree)
    for side, bulk in result.info["bulk_momentum"].items():
        r, scale, delta = (np.asarray(bulk[k]) for k in ("residual", "scale", "uncertainty"))
        assert np.isfinite(r).all() and not any(bulk["straddles"]), side
        assert (r <= 3 * delta).all() and (r / scale).max() < 1e-4
    # checked, at a tolerance the extraction honours: everything passes, the law included
    case = jumpcheck.check(result.tree, rtol=1e-3).cases[0]
    assert case.body == "model:extensible-string"
    assert "inextensibility" not in [c.id for c in case.checks]
    assert all(c.status in (Status.PASS, Status.NA) for c in case.checks)
    assert case.check("constitutive").status is Status.PASS
    # the same fields read as the inextensible string: the stretch shows, in the bulk and the limits
    string = extract(as_string(tree))
    for side, bulk in string.info["bulk_momentum"].items():
        r, scale, delta = (np.asarray(bulk[k]) for k in ("residual", "scale", "uncertainty"))
        np.testing.assert_allclose(r / scale, (lam - 1) / (lam + 1), rtol=1e-4)
        assert (r > 3 * delta).all(), side
    case = jumpcheck.check(string.tree, rtol=1e-3).cases[0]
    assert case.check("inextensibility").max_residual == pytest.approx(lam - 1, rel=1e-4)
    assert case.check("inextensibility").status is Status.FAIL
    assert case.check("momentum").status is Status.FAIL  # sigma X_s is lambda times the link force


def test_without_a_recorded_tension_the_law_gives_it(stretched):
    _, tree = stretched
    bare = copy.deepcopy(tree)
    del bare["fields"]["sigma"]
    result = extract(bare)
    assert "sigma" not in result.tree["plus"] and "sigma" not in result.info["adaptive"]["plus"]
    case = jumpcheck.check(result.tree, rtol=1e-3).cases[0]
    assert case.check("constitutive").status is Status.NA
    assert case.check("momentum").status is Status.PASS
    assert case.check("energy").status is Status.PASS
    # the bulk residual is the law's, with or without the recorded tension
    with_tension = extract(tree).info["bulk_momentum"]
    for side, bulk in result.info["bulk_momentum"].items():
        np.testing.assert_array_equal(bulk["residual"], with_tension[side]["residual"])
    frame = diagnose(parse(bare), None, 15)
    assert "sigma" not in frame["nodes"] and "sigma" not in frame["sides"]["plus"]
    assert diagnose(parse(tree), None, 15)["nodes"]["sigma"] == tree["fields"]["sigma"][15].tolist()


def test_settings_follow_the_built_in_body_of_the_models_kink_order():
    extensible = model_body("extensible-string")
    assert Settings().resolve(extensible) == Settings().resolve("string")
    assert Settings().ladder("model:extensible-string") == Settings().resolve("string").ladder("string")
    assert promised_order(extensible) == promised_order("string") == 4
    assert promised_order(model_body("elastica")) == promised_order("elastica") == 3
    with pytest.raises(JumpcheckError, match="the model elastica needs s-derivatives of order 3"):
        Settings(degree=2).resolve(model_body("elastica"))


# --- field documents of models: validation, trust, messages --------------------------------------


def test_a_models_field_document_validates_like_a_bodys(stretched):
    _, tree = stretched
    for validate in (parse, parse_with_pydantic):
        doc = validate(tree)
        assert doc.body == "model" and doc.model == "extensible-string" and doc.n_samples == 31
    # sigma is required by the models whose tension is a multiplier (the string), optional by a law
    lariat = read_tree(str(SAMPLES / "fields-string-lariat-n100.npz"))
    bare = as_model(lariat)
    bare["fields"] = {k: v for k, v in lariat["fields"].items() if k != "sigma"}
    for validate in (parse, parse_with_pydantic):
        with pytest.raises(JumpcheckError) as info:
            validate(bare, "f.npz")
        assert str(info.value) == (
            "f.npz: fields.sigma: required: the jump conditions need sigma, the tension (the "
            "inextensibility multiplier)"
        )
    for edit, field, words in (
        (lambda t: t["fields"].update(s_sigma=t["fields"]["s"][:5]), "fields.sigma", "fields.s_sigma has 5"),
        (lambda t: t["fields"].pop("sigma"), "fields.s_sigma", "given without fields.sigma"),
        (lambda t: t.update(plus={"reservoir": True}), "plus.reservoir", "has no reservoir sides"),
        (lambda t: t["params"].pop("EA"), "params.EA", "required in a field document"),
        (lambda t: t.update(model="stretchy"), "model", "unknown model 'stretchy'"),
    ):
        bad = copy.deepcopy(tree)
        bad["fields"]["s_sigma"] = bad["fields"]["s"]
        edit(bad)
        with pytest.raises(JumpcheckError) as info:
            parse(bad, "f.npz")
        assert info.value.field == field and words in info.value.message, info.value


def test_a_model_whose_document_needs_other_fields_is_refused_in_one_line(tmp_path):
    path = tmp_path / "twist.py"
    path.write_text(
        textwrap.dedent(
            """
        from jumpcheck.lagrangian import Model, dot
        model = Model("twisting-string")
        mu, rho, k = model.param("mu"), model.param("rho"), model.param("k")
        X = model.position()
        phi = model.field("phi", "twist angle", supplies=("Q",))
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density(mu / 2 * dot(X.t, X.t) - sigma / 2 * (dot(X.s, X.s) - 1) + rho / 2 * phi.t**2 - k / 2 * phi.s**2)
        """
        )
    )
    lariat = read_tree(str(SAMPLES / "fields-string-lariat-n100.npz"))
    tree = {
        **lariat,
        "body": "model",
        "model": "twisting-string",
        "params": {"mu": 0.08, "rho": 1.0, "k": 1.0},
    }
    with pytest.raises(JumpcheckError) as info:
        jumpcheck.check(tree, model=path)
    assert info.value.field == "body"
    assert info.value.message.startswith(
        "field documents of the model twisting-string are not supported: its jump document needs phi, "
        "phi_s, phi_t, which extraction does not estimate"
    )


def test_a_field_document_never_loads_a_model_file(tmp_path, stretched):
    _, tree = stretched
    marker = tmp_path / "imported"
    (tmp_path / "evil.py").write_text(
        f"open({str(marker)!r}, 'w').write('x')\n"
        "from jumpcheck.lagrangian import Model, dot\n"
        "model = Model('evil')\nmu = model.param('mu')\nX = model.position()\n"
        "model.density(mu / 2 * dot(X.t, X.t))\n"
    )
    for i, named in enumerate(("evil", "evil.py", str(tmp_path / "evil.py"))):
        write_tree({**tree, "model": named}, tmp_path / f"run{i}.npz")
    runner = CliRunner()
    for command in (["validate", str(tmp_path), "--quiet"], ["extract", str(tmp_path / "run2.npz")]):
        result = runner.invoke(main, command)
        assert result.exit_code == 2 and "Traceback" not in result.stderr
        for line in result.stderr.strip().splitlines():
            assert "model: unknown model" in line and "a document may name a built-in model" in line, line
    assert not marker.exists()


# --- the command line and the library ------------------------------------------------------------


def test_extract_and_validate_a_models_fields_on_the_command_line(tmp_path, stretched):
    """A model file's field document: ``--model`` on extract and validate (and in Python); without
    it, one line and exit 2. The stretched lariat solves the hardening string too, with the same
    tension at that stretch (sigma = EA' (lambda − 1) + K (lambda − 1)²)."""
    motion, tree = stretched
    model = tmp_path / "hardening.py"
    model.write_text(HARDENING)
    K = 5.0
    EA = motion.EA - K * (motion.stretch - 1)
    fields = {**tree, "params": {"mu": tree["params"]["mu"], "EA": EA, "K": K}}
    fields.pop("model")
    write_tree(fields, tmp_path / "run.npz")
    runner = CliRunner()
    result = runner.invoke(main, ["extract", str(tmp_path / "run.npz")])
    assert result.exit_code == 2
    assert result.stderr == (
        f"{tmp_path / 'run.npz'}: model: a model document names its model: a built-in model (string, "
        "elastica, extensible-string), or is checked with --model PATH\n"
    )
    out = tmp_path / "jumps.json"
    result = runner.invoke(
        main, ["extract", "--model", str(model), str(tmp_path / "run.npz"), "-o", str(out)]
    )
    assert result.exit_code == 0, result.stderr
    written = json.loads(out.read_text())
    assert (written["body"], written["model"]) == ("model", "hardening-string")
    assert written["extraction"]["body"] == "model" and set(written["extraction"]["bulk_momentum"]) == {
        "plus",
        "minus",
    }
    for target in (out, tmp_path / "run.npz"):
        result = runner.invoke(
            main, ["validate", "--model", str(model), str(target), "--rtol", "1e-3", "--format", "json"]
        )
        assert result.exit_code == 0, result.stdout + result.stderr
        case = json.loads(result.stdout)["cases"][0]
        assert case["body"] == "model:hardening-string"
        assert {c["id"]: c["status"] for c in case["checks"]}["constitutive"] == "pass"
        bulk = case["extraction"]["bulk_momentum"]["minus"]
        assert max(r / s for r, s in zip(bulk["residual"], bulk["scale"], strict=True)) < 1e-4
    report = jumpcheck.check(tmp_path / "run.npz", model=model, rtol=1e-3)
    assert report.exit_code == 0 and report.cases[0].extraction["on_the_fly"] is True
    assert jumpcheck.extract(tmp_path / "run.npz", model=model).tree["model"] == "hardening-string"
    with pytest.raises(JumpcheckError, match="a model document names its model"):
        jumpcheck.extract(tmp_path / "run.npz")


def test_the_schemas_of_a_models_documents(tmp_path):
    """``schema --model NAME [--kind fields]``: block names of their own (Model…), so that a model
    called string defines no StringParams or StringSide beside the built-in string's (whose fields
    differ); the blocks the two share (the jump, the tolerances) are the same definitions."""
    runner = CliRunner()
    for kind in ("jump", "fields"):
        built_in = json.loads(runner.invoke(main, ["schema", "--kind", kind]).stdout)["$defs"]
        for name in ("string", "elastica", "extensible-string"):
            result = runner.invoke(main, ["schema", "--model", name, "--kind", kind])
            assert result.exit_code == 0, result.stderr
            schema = json.loads(result.stdout)
            own = {d for d in schema["$defs"] if d.startswith("Model")}
            assert own and all(d.startswith("Model" + name.title().replace("-", "")) for d in own), own
            for shared in set(schema["$defs"]) & set(built_in):
                assert schema["$defs"][shared] == built_in[shared], (name, kind, shared)
            if kind == "fields":
                properties = schema["properties"]
                assert properties["body"]["const"] == "model" and "model" in properties
                fields = schema["$defs"][f"Model{name.title().replace('-', '')}Fields"]
                assert {"s", "t", "X", "X_t", "sigma", "s_sigma"} == set(fields["properties"])


# --- declared supplies of a name that bodies declare with different kinds -------------------------


def test_a_supply_name_two_bodies_declare_with_different_kinds_is_read_per_body(tmp_path):
    """A model whose further field's supply is called R (a scalar) beside the elastica's couple R
    (a vector): ``--expect R=3`` is 3 for the model's cases and (3, 3, 3) for the elastica's;
    declared values that neither kind takes are refused."""
    path = tmp_path / "twist.py"
    path.write_text(
        textwrap.dedent(
            """
        from jumpcheck.lagrangian import Model, dot
        model = Model("twisting")
        mu, rho, k = model.param("mu"), model.param("rho"), model.param("k")
        X = model.position()
        phi = model.field("phi", "twist angle", supplies=("R",))
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density(mu / 2 * dot(X.t, X.t) - sigma / 2 * (dot(X.s, X.s) - 1) + rho / 2 * phi.t**2 - k / 2 * phi.s**2)
        """
        )
    )
    side = {"X": [0, 0, 0], "X_s": [1, 0, 0], "X_t": [0, 0, 0], "sigma": 1.0, "phi": 0.0}
    doc = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "model": "twisting",
        "params": {"mu": 1.0, "rho": 2.0, "k": 3.0},
        "jump": {"s0_dot": [0.5]},
        "plus": {**side, "phi_s": 1.0, "phi_t": 1.0},
        "minus": {**side, "phi_s": 0.0, "phi_t": 1.5},
    }
    # R = [[k phi_s + rho s0_dot phi_t]] = 3 + 2 · 0.5 · (1 − 1.5) = 2.5
    case = jumpcheck.check(doc, model=path, expect={"R": 3.0}).cases[0]
    assert case.supplies["R"].mean == pytest.approx(2.5)
    assert case.check("R").max_residual == pytest.approx(0.5)  # not |(0.5, 0.5, 0.5)|
    rolling = SAMPLES / "elastica-rolling.json"
    R = np.asarray(jumpcheck.check(rolling, per_sample=True).cases[0].supplies["R"].values)
    elastica = jumpcheck.check(rolling, model=path, expect={"R": 3.0}, per_sample=True).cases[0]
    np.testing.assert_allclose(elastica.check("torque").max_residual, np.linalg.norm(R - 3.0, axis=1).max())
    # on the command line, over both documents; a vector of three is no scalar R
    (tmp_path / "twist.json").write_text(json.dumps(doc))
    runner = CliRunner()
    args = ["validate", "--model", str(path), str(tmp_path / "twist.json"), str(rolling), "--format", "json"]
    result = runner.invoke(main, [*args, "--expect", "R=3"])
    cases = json.loads(result.stdout)["cases"]
    assert [c["body"] for c in cases] == ["model:twisting", "elastica"]
    assert {c["id"]: c["max_residual"] for c in cases[0]["checks"]}["R"] == pytest.approx(0.5)
    result = runner.invoke(main, [*args, "--expect", "R=1,2,3"])
    report = json.loads(result.stdout)
    assert result.exit_code == 2 and [c["body"] for c in report["cases"]] == ["elastica"]
    assert report["errors"][0]["message"] == "expect.R: R takes one number"
    result = runner.invoke(main, [*args, "--expect", "R=1,2,3,4"])
    assert result.exit_code == 2 and "R takes 1 (every component), 2 or 3 numbers" in result.stderr
