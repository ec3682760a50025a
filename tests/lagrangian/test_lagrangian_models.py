"""Models (issue 17): loading, bad model files, the documents a model requires, text and LaTeX,
further fields, and the cost of loading a built-in model."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import sympy as sp

import jumpcheck
from jumpcheck.errors import JumpcheckError
from jumpcheck.formats._spec import pydantic_model, validate
from jumpcheck.lagrangian import (
    document_block,
    equations_latex,
    equations_text,
    jump,
    kernels,
    load_model,
)
from jumpcheck.lagrangian.derivation import derive
from tests.helpers import ROOT
from tests.helpers.lagrangian import components, is_zero, mean_energy, vec

HEADER = "from jumpcheck.lagrangian import Model, dot, norm\nimport sympy as sp\n"


def _write(tmp_path, body: str, name: str = "m.py"):
    path = tmp_path / name
    path.write_text(HEADER + textwrap.dedent(body))
    return path


def test_import_jumpcheck_and_the_package_do_not_import_sympy():
    code = "import sys, jumpcheck, jumpcheck.lagrangian; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_builtin_models_and_unknown_names(tmp_path):
    assert [load_model(n).name for n in ("string", "elastica", "extensible-string")] == [
        "string",
        "elastica",
        "extensible-string",
    ]
    assert load_model("string") is load_model("string")  # cached
    with pytest.raises(JumpcheckError, match="unknown model 'rod'"):
        load_model("rod")
    with pytest.raises(JumpcheckError, match="unknown model"):
        load_model(tmp_path / "missing.py")


BAD_MODELS = [
    ("x = (\n", "line 3: '(' was never closed"),
    ("import nonexistent_module_xyz\n", "line 3: the model file fails to import: ModuleNotFoundError"),
    ("x = 1\n", "a model file defines one Model, named `model` (found none)"),
    (
        """
        model = Model("m")
        mu = model.param("mu")
        X = model.position()
        model.density(mu / 2 * dot(X.t, X.t) - sp.Symbol("k") * dot(X.s, X.s))
        """,
        "the density uses k, which the model does not declare",
    ),
    (
        """
        model = Model("m")
        mu = model.param("mu")
        X = model.position()
        model.density(mu / 2 * dot(X.tt, X.tt))
        """,
        "second time derivatives of X in the density are not supported",
    ),
    (
        """
        model = Model("m")
        mu = model.param("mu")
        X = model.position()
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density(mu / 2 * dot(X.t, X.t) - sigma * dot(X.s, X.s))
        """,
        "does not vanish with its constraint",
    ),
    (
        """
        model = Model("m")
        mu = model.param("mu")
        X = model.position()
        model.density(mu / 2 * dot(X.t, X.t) + X.s)
        """,
        "line 7: the model file fails to import: TypeError",
    ),
    ('model = Model("m")\nmodel.param("a_b")\n', "'a_b' is not a valid name"),
    ('model = Model("m")\nX = model.position()\n', "the model has no density"),
]


@pytest.mark.parametrize(("body", "message"), BAD_MODELS, ids=range(len(BAD_MODELS)))
def test_a_bad_model_file_is_one_line_naming_the_file(tmp_path, body, message):
    path = _write(tmp_path, body)
    with pytest.raises(JumpcheckError) as info:
        load_model(path)
    err = info.value
    assert message in str(err)
    assert err.source == str(path) and err.field is not None
    assert "\n" not in str(err) and str(err).startswith(f"{path}: ")


def test_the_document_of_a_model():
    d = derive(load_model("extensible-string"))
    block = document_block(d)
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "model",
        "model": "extensible-string",
        "params": {"mu": 0.3, "EA": 40.0},
        "jump": {"s0_dot": [1.0, 2.0]},
        "plus": {"X": [0, 0, 0], "X_s": [1.1, 0, 0], "X_t": [0, 0, 0], "sigma": [4.0, 4.0]},
        "minus": {"X": [0, 0, 0], "X_s": [0, 1.1, 0], "X_t": [0, 0, 0]},
        "supplies": {"P": [0, 0, 0]},
    }
    doc = validate(tree, block)
    assert doc.n_samples == 2 and doc.plus.sigma.shape == (2,) and doc.minus.sigma is None
    with pytest.raises(JumpcheckError, match="required field is missing") as info:
        validate({**tree, "minus": {"X": [0, 0, 0], "X_t": [0, 0, 0]}}, block)
    assert info.value.field == "minus.X_s"
    with pytest.raises(JumpcheckError, match="for the model 'string'"):
        validate({**tree, "model": "string"}, block)
    with pytest.raises(JumpcheckError, match="required unless both sides give it"):
        validate({**tree, "params": {"mu": 0.3}}, block)
    with pytest.raises(
        JumpcheckError, match=r"unknown field \(the model extensible-string declares P, E or W\)"
    ):
        validate({**tree, "supplies": {"R": [0, 0, 1]}}, block)
    schema = pydantic_model(block).model_json_schema()
    assert {"X", "X_s", "X_t", "sigma", "mu", "EA"} <= set(
        schema["$defs"]["ModelExtensibleStringSide"]["properties"]
    )
    # the string's document allows a reservoir side, like the hand-written string's
    string = document_block(derive(load_model("string")))
    heap = validate(
        {
            **tree,
            "model": "string",
            "params": {"mu": 1.0},
            "minus": {"reservoir": True},
            "plus": {"X": [0, 0, 0], "X_s": [1, 0, 0], "X_t": [0, 0, 2], "sigma": 4.0},
        },
        string,
    )
    assert heap.minus.reservoir and heap.minus.X_s is None
    elastica = document_block(derive(load_model("elastica")))
    assert "R" in elastica.fields["supplies"].block.fields


def test_text_and_latex_name_every_check():
    d = derive(load_model("elastica"))
    text, latex = equations_text(d), equations_latex(d)
    for check in d.checks():
        assert check in text and check.replace("_", r"\_") in latex
    assert "P = [[sigma X_s + mu s0_dot X_t − B X_sss + M X_tts]]   [momentumjumpelastica]" in text
    assert "R = [[B X_ss + M s0_dot X_ts]]   [momentumjumpelasticatorque]" in text
    assert "bulk (X)    mu X_tt − M X_ttss − ∂s(sigma X_s) + B X_ssss = 0   [bulkmomentumelastica]" in text
    assert (
        r"\left\llbracket B\partial_s^2\mathbf{X} + M \partial_t s_0\partial_t\partial_s\mathbf{X} \right\rrbracket = \mathbf{R}"
        in latex
    )
    assert latex.startswith(r"\begin{align}") and latex.rstrip().endswith(r"\end{align}")


def test_a_further_scalar_field_gets_its_own_supply_and_power(tmp_path):
    """A string carrying a scalar wave phi (say a twist angle): ℒ += ½ rho phi_t² − ½ k phi_s².
    By hand: Q = [[k phi_s + rho s0_dot phi_t]], and Π gains k phi_s phi_t + ½ s0_dot (rho phi_t² + k phi_s²)."""
    path = _write(
        tmp_path,
        """
        model = Model("twisting-string")
        mu, rho, k = model.param("mu"), model.param("rho"), model.param("k")
        X = model.position()
        phi = model.field("phi", "twist angle", supplies=("Q",))
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density(mu / 2 * dot(X.t, X.t) - sigma / 2 * (dot(X.s, X.s) - 1) + rho / 2 * phi.t**2 - k / 2 * phi.s**2)
        """,
    )
    model = load_model(path)
    d = derive(model)
    rho, k, c, sigma, mu = sp.symbols("rho k s0_dot sigma mu", real=True)
    phi_s, phi_t, phi_tt, phi_ss = sp.symbols("phi_s phi_t phi_tt phi_ss", real=True)
    assert sp.expand(d.conditions["Q"].expression - (k * phi_s + rho * c * phi_t)) == 0
    X_s, X_t = vec("X_s"), vec("X_t")
    power = (
        sigma * X_s.dot(X_t)
        + mu * c * X_t.dot(X_t) / 2
        + k * phi_s * phi_t
        + c / 2 * (rho * phi_t**2 + k * phi_s**2)
    )
    assert is_zero(components(model, d.conditions["energy"].expression) - power)
    assert sp.expand(d.bulk["phi"] - (rho * phi_tt - k * phi_ss)) == 0  # the wave equation
    assert {"phi_continuity", "phi_rate_compatibility"} <= set(d.checks())
    assert d.side_fields == ("X", "X_s", "X_t", "phi", "phi_s", "phi_t", "sigma")
    kk = kernels(model)
    n = 4
    side = {
        "X": np.zeros((n, 3)),
        "X_s": np.tile([1.0, 0, 0], (n, 1)),
        "X_t": np.zeros((n, 3)),
        "sigma": np.ones(n),
        "phi": np.zeros(n),
        "phi_s": np.arange(n, dtype=float),
        "phi_t": np.ones(n),
    }
    common = {"mu": np.ones(1), "rho": np.full(1, 2.0), "k": np.full(1, 3.0), "s0_dot": np.full(1, 0.5)}
    out = kk.side(**side, **common)
    np.testing.assert_allclose(out["Q"].value, 3.0 * side["phi_s"] + 2.0 * 0.5 * 1.0)
    np.testing.assert_allclose(out["phi_rate_compatibility"].value, 1.0 + 0.5 * side["phi_s"])


def test_a_vector_parameter_enters_the_bulk_and_the_energy_flux(tmp_path):
    """A string on an elastic foundation pulling along e: ℒ −= ½ kf (X·e)²: a bulk force −kf (X·e) e;
    P is the string's, and Π gains the foundation energy carried across the moving boundary,
    ½ kf s0_dot (X·e)², whose bracket vanishes because X is continuous."""
    path = _write(
        tmp_path,
        """
        model = Model("foundation")
        mu, kf = model.param("mu"), model.param("kf")
        e = model.vector_param("e", "the foundation's normal")
        X = model.position()
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density(mu / 2 * dot(X.t, X.t) - sigma / 2 * (dot(X.s, X.s) - 1) - kf / 2 * dot(X, e) ** 2)
        """,
    )
    d = derive(load_model(path))
    string = derive(load_model("string"))
    kf, X_e, c = sp.Symbol("kf", real=True), sp.Symbol("X·e", real=True), sp.Symbol("s0_dot", real=True)
    assert d.conditions["momentum"].expression == string.conditions["momentum"].expression
    extra = d.conditions["energy"].expression - string.conditions["energy"].expression
    assert sp.expand(extra - kf * c * X_e**2 / 2) == 0
    assert sp.expand(d.bulk["X"].terms["e"] - kf * X_e) == 0


def test_kernels_broadcast_a_leading_one_and_give_brackets():
    k = kernels(load_model("string"))
    n = 5
    plus = {
        "X": np.zeros((1, 3)),
        "X_s": np.array([[0.0, 0, 1]]),
        "X_t": np.array([[0.0, 0, 2]]),
        "sigma": np.full(1, 4.0),
    }
    minus = {
        "X": np.zeros((1, 3)),
        "X_s": np.tile([1.0, 0, 0], (n, 1)),
        "X_t": np.tile([2.0, 0, 0], (n, 1)),
        "sigma": np.full(n, 4.0),
    }
    out = k.brackets(plus, minus, s0_dot=np.full(n, -2.0), mu=np.ones(1))  # Routh's lariat: P = 0
    assert out["momentum"].value.shape == (n, 3)
    np.testing.assert_allclose(out["momentum"].value, 0.0, atol=1e-15)
    np.testing.assert_allclose(out["momentum"].scale, 16.0)
    np.testing.assert_allclose(out["inextensibility+"].value, 0.0)
    assert jump(
        k.side(**plus, s0_dot=np.ones(1), mu=np.ones(1))["mass"],
        k.side(**plus, s0_dot=np.ones(1), mu=np.full(1, 3.0))["mass"],
    ).value == pytest.approx(-2.0)


def test_loading_a_model_is_cheap():
    """Deriving and compiling a built-in model from scratch takes well under a second."""
    for name in ("string", "elastica", "extensible-string"):
        model = load_model(name)
        t0 = time.perf_counter()
        fresh = derive.__wrapped__(model)
        kernels(fresh).compiled()
        assert time.perf_counter() - t0 < 1.0


def test_the_readme_model_file_and_document(tmp_path, monkeypatch):
    """The README's model file (at most 15 lines) loads; the conditions it shows are what
    ``jumpcheck equations --model`` prints; its document is a passive shock that dissipates 16/3, and
    the report it shows is what ``jumpcheck validate --model`` prints (numbers at rounding level
    aside); the Python lines say what they claim."""
    import json
    import re

    from click.testing import CliRunner

    from jumpcheck.cli import main
    from jumpcheck.report import Status

    section = (ROOT / "docs" / "how-to" / "lagrangian.md").read_text()
    source = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    document = re.search(r"```json\n(.*?)```", section, re.S).group(1)
    printed, report = re.findall(r"```console\n(.*?)```", section, re.S)[:2]
    command, printed = printed.split("\n", 1)
    assert command == "$ jumpcheck equations --model hardening.py"
    assert len(source.strip().splitlines()) <= 15
    (tmp_path / "hardening.py").write_text(source)
    (tmp_path / "shock.json").write_text(document)
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    result = runner.invoke(main, ["equations", "--model", "hardening.py"])
    assert result.exit_code == 0 and result.stdout == printed
    assert printed.startswith(equations_text(load_model("hardening.py")))
    command, shown = report.split("\n", 1)
    assert command == "$ jumpcheck validate --model hardening.py shock.json"
    result = runner.invoke(main, ["validate", "--model", "hardening.py", "shock.json"])
    assert result.exit_code == 0

    def words(out):  # the report without its rounding-level numbers
        return re.sub(r"-?\d\.\d+e-1\d", "~0", out)

    assert words(result.stdout) == words(shown)
    report = jumpcheck.check("shock.json", model="hardening.py")
    case = report.cases[0]
    np.testing.assert_allclose(case.supplies["E"].mean, 16 / 3, rtol=1e-12)
    assert case.check("dissipation").status == Status.PASS and case.check("momentum").status == Status.PASS
    assert json.loads(document)["model"] == case.body.removeprefix("model:")


def test_a_model_with_a_continuous_tangent(tmp_path):
    """tangent="continuous": [[X_s]] = 0 and its rate are checks, and the smooth forms always apply."""
    path = _write(
        tmp_path,
        """
        model = Model("smooth-elastica", tangent="continuous")
        mu, M, B = model.param("mu"), model.param("M"), model.param("B")
        X = model.position()
        sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility")
        model.density((mu * dot(X.t, X.t) + M * dot(X.ts, X.ts) - B * dot(X.ss, X.ss)
                       - sigma * (dot(X.s, X.s) - 1)) / 2)
        """,
    )
    d = derive(load_model(path))
    checks = d.checks()
    assert {"tangent_continuity", "tangent_rate_compatibility", "energy_smooth"} <= set(checks)
    assert "tangent" not in d.conditions
    assert d.conditions["energy_smooth"].applies == "always"
    assert d.conditions["energy_smooth"].equation == "energyjumpelasticasmooth"
    elastica = derive(load_model("elastica"))
    assert "tangent" in elastica.conditions and "" not in elastica.checks()


def _circle(n, r, v):
    """A circle of radius r through which material runs at speed v (Routh's lariat), at s = 0."""
    phi = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    e_r = np.stack([np.cos(phi), np.sin(phi), np.zeros(n)], axis=1)
    e_phi = np.stack([-np.sin(phi), np.cos(phi), np.zeros(n)], axis=1)
    # X = r e_r((s + v t)/r): every derivative by hand
    return {
        "X": r * e_r,
        "X_s": e_phi,
        "X_t": v * e_phi,
        "X_ss": -e_r / r,
        "X_tt": -(v**2 / r) * e_r,
        "X_ssss": e_r / r**3,
        "X_ttss": (v**2 / r**3) * e_r,
        "sigma_s": np.zeros(n),
    }


def test_bulk_residuals_vanish_on_a_lariat():
    """mu X_tt − ∂s(sigma X_s) = 0 needs sigma = mu v²; the elastica's bulk equation needs
    sigma = mu v² + M v²/r² − B/r² (by hand: all terms are along e_r)."""
    n, r, v, mu, M, B = 12, 0.7, 1.9, 0.4, 0.05, 0.3
    arrays = _circle(n, r, v)
    string = kernels(load_model("string"))
    assert "bulk.X" not in string.side(**arrays, sigma=np.ones(n), mu=np.ones(1), s0_dot=np.zeros(1))
    ok = string.side(("bulk.X",), **arrays, sigma=np.full(n, mu * v**2), mu=np.full(1, mu))["bulk.X"]
    assert (np.linalg.norm(ok.value, axis=1) <= 1e-14 * ok.scale).all() and ok.scale.min() > 1.0
    off = string.side(("bulk.X",), **arrays, sigma=np.full(n, 2 * mu * v**2), mu=np.full(1, mu))["bulk.X"]
    np.testing.assert_allclose(np.linalg.norm(off.value, axis=1), mu * v**2 / r)
    elastica = kernels(load_model("elastica"))
    sigma = mu * v**2 + M * v**2 / r**2 - B / r**2
    params = {"mu": np.full(1, mu), "M": np.full(1, M), "B": np.full(1, B)}
    got = elastica.side(("bulk.X",), **arrays, sigma=np.full(n, sigma), **params)["bulk.X"]
    assert (np.linalg.norm(got.value, axis=1) <= 1e-14 * got.scale).all()
    assert derive(load_model("elastica")).conditions["bulk.X"].equation == "bulkmomentumelastica"


@pytest.mark.parametrize("name", ["string", "elastica", "extensible-string"])
def test_derived_supplies_are_galilean_invariant_and_objective(name):
    """docs/reference/spec.md §4 on random states: under X_t -> X_t + C, P and E stay and W shifts by P·C; under a
    rotation Q of every vector, P -> Q P and E stays."""
    model = load_model(name)
    d = derive(model)
    k = kernels(model)
    rng = np.random.default_rng(11)
    n = 40
    vectors = [f for f in d.side_fields if f.startswith("X")]
    sides = [{f: rng.normal(size=(n, 3)) for f in vectors} | {"sigma": rng.normal(size=n)} for _ in range(2)]
    common = {p: rng.uniform(0.5, 2.0, 1) for p in model.params} | {"s0_dot": rng.normal(size=n)}

    def supplies(plus, minus):
        p, m = k.side(**plus, **common), k.side(**minus, **common)
        P, W = jump(p["momentum"], m["momentum"]), jump(p["energy"], m["energy"])
        return P, W, mean_energy(P, W, plus["X_t"], minus["X_t"])

    P, W, E = supplies(*sides)
    C = rng.normal(size=3)
    Pb, Wb, Eb = supplies(*({**s, "X_t": s["X_t"] + C} for s in sides))
    np.testing.assert_allclose(Pb.value, P.value, atol=1e-12 * P.scale.max())
    np.testing.assert_allclose(Eb.value, E.value, atol=1e-12 * E.scale.max())
    np.testing.assert_allclose(Wb.value - W.value, P.value @ C, atol=1e-12 * Wb.scale.max())
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Q *= np.sign(np.linalg.det(Q))
    Pr, _, Er = supplies(*({f: (a @ Q.T if f in vectors else a) for f, a in s.items()} for s in sides))
    np.testing.assert_allclose(Pr.value, P.value @ Q.T, atol=1e-12 * P.scale.max())
    np.testing.assert_allclose(Er.value, E.value, atol=1e-12 * E.scale.max())
