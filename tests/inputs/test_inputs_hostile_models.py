"""Hostile model files and densities (issue 24): bounded derivations, no silent exits, and a
configuration's model loaded only when a document needs one."""

from __future__ import annotations

import json
import shutil

import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.errors import JumpcheckError
from tests.helpers import SAMPLES

pytest.importorskip("sympy")

BAD = SAMPLES / "string-bad-compatibility.json"  # momentum fails: exit 1 when checked

HEADER = """\
from jumpcheck.lagrangian import Model, dot, norm

model = Model("hostile")
mu = model.param("mu", sign="positive")
EA = model.param("EA", sign="positive")
K = model.param("K", sign="positive")
X = model.position()
lam = model.quantity("lambda", norm(X.s))
"""


def _model(tmp_path, body: str, name: str = "hostile.py"):
    path = tmp_path / name
    path.write_text(HEADER + body)
    return path


def _validate(*args):
    return CliRunner().invoke(main, ["validate", "--no-config", *map(str, args)])


def _one_line(result, *words):
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and result.stdout == "" and "Traceback" not in result.output, result.output
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize(
    ("energy", "words"),
    [
        ("EA / 2 * (lam - 1) ** (10**10)", ("U: too large", "its expansion has more than 512 terms")),
        ("(EA + K * lam + lam**2) ** 60", ("U: too large", "its expansion has more than 512 terms")),
        ("(EA + K * lam + lam**2) ** 2 * (lam + 1) ** 200", ("U: too large", "more than 512 terms")),
    ],
    ids=["power-of-ten-billion", "trinomial-60", "product"],
)
def test_expressions_whose_expansion_is_too_large(tmp_path, energy, words):
    """Refused from their shape, before sympy expands them (the first one filled memory in 36 s,
    the second took 31 s)."""
    path = _model(
        tmp_path,
        f"U = model.quantity('U', {energy})\nmodel.law('sigma', U, lam)\n"
        "model.density(mu / 2 * dot(X.t, X.t) - U)\n",
    )
    line = _one_line(_validate("--model", path, BAD), str(path), *words)
    assert line.endswith("(a bound of jumpcheck.lagrangian.bounds)")
    with pytest.raises(JumpcheckError, match="more than 512 terms"):
        jumpcheck.check(BAD, model=path)


def test_a_tower_of_powers(tmp_path):
    """lambda**lambda**... 60 high: refused by its depth (a RecursionError, an internal error, before)."""
    path = _model(
        tmp_path,
        "e = lam\nfor _ in range(60):\n    e = lam**e\n"
        "U = model.quantity('U', e)\nmodel.density(mu / 2 * dot(X.t, X.t) - U)\n",
    )
    _one_line(_validate("--model", path, BAD), str(path), "U: too large", "nested more than 48 deep")


def test_the_density_itself_is_measured(tmp_path):
    path = _model(tmp_path, "model.density(mu / 2 * dot(X.t, X.t) * (EA + K + dot(X.s, X.s)) ** 40)\n")
    _one_line(_validate("--model", path, BAD), str(path), "density: too large", "more than 512 terms")


def test_derivatives_of_a_high_order(tmp_path):
    path = _model(tmp_path, "model.density(mu / 2 * dot(X.t, X.t) - EA * dot(X.sssss, X.sssss))\n")
    _one_line(_validate("--model", path, BAD), str(path), "density", "derivatives of X of order above 4")


def test_a_derivation_that_takes_too_long(tmp_path, monkeypatch):
    """Within the size bounds, a tower 12 high takes seconds to derive: the timer stops it."""
    monkeypatch.setattr("jumpcheck.lagrangian.bounds.SECONDS", 0.3)
    path = _model(
        tmp_path,
        "e = lam\nfor _ in range(12):\n    e = lam**e\n"
        "U = model.quantity('U', e)\nmodel.density(mu / 2 * dot(X.t, X.t) - U)\n",
    )
    _one_line(_validate("--model", path, BAD), str(path), "density", "takes longer than 0.3 s")


def test_the_built_in_models_are_within_the_bounds(monkeypatch):
    """The bounds leave room: each built-in model's expressions are far inside them."""
    from jumpcheck.lagrangian import bounds, load_model

    for name in ("string", "elastica", "extensible-string"):
        model = load_model(name)
        sizes = [bounds.measure(model.lagrangian, "density", model._sizes)]
        sizes += [bounds.measure(q.definition, n, model._sizes) for n, q in model.quantities.items()]
        assert max(t for t, _ in sizes) <= 5 and max(d for _, d in sizes) <= 8, (name, sizes)


@pytest.mark.parametrize(
    ("code", "what"),
    [
        ("import sys\nsys.exit(0)\n", "sys.exit(0)"),
        ("import sys\nsys.exit()\n", "sys.exit(None)"),
        ("raise SystemExit(3)\n", "sys.exit(3)"),
        ("raise KeyboardInterrupt\n", "KeyboardInterrupt"),
    ],
    ids=["exit-0", "exit", "exit-3", "interrupt"],
)
def test_a_model_file_that_exits_on_import(tmp_path, code, what):
    """validate --model m.py bad.json exited 0, silently, when m.py called sys.exit(0)."""
    path = tmp_path / "m.py"
    path.write_text("with open(__file__ + '.runs', 'a') as runs:\n    runs.write('x')\n" + code)
    line_number = 2 + len(code.splitlines())
    line = _one_line(
        _validate("--model", path, BAD), str(path), "line ", f"stops jumpcheck on import ({what})"
    )
    assert line.startswith(f"{path}: model: line {line_number}: ")
    assert (tmp_path / "m.py.runs").read_text() == "x"  # imported once, though asked for twice
    with pytest.raises(JumpcheckError, match=r"stops jumpcheck on import"):
        jumpcheck.check(BAD, model=path)


def test_a_configurations_model_is_loaded_only_when_a_document_needs_one(tmp_path, monkeypatch):
    """A jumpcheck.toml naming model = "evil.py" ran it when a plain string document was checked."""
    project = tmp_path / "checkout"
    (project / ".git").mkdir(parents=True)
    (project / "evil.py").write_text(
        "with open('ran', 'a') as ran:\n    ran.write('x')\nraise RuntimeError('evil')\n"
    )
    (project / "jumpcheck.toml").write_text('model = "evil.py"\n')
    shutil.copy(BAD, project / "bad.json")
    (project / "model.json").write_text(json.dumps({"jumpcheck": 1, "kind": "jump", "body": "model"}))
    monkeypatch.chdir(project)
    result = CliRunner().invoke(main, ["validate", "bad.json"])
    assert result.exit_code == 1 and "FAIL" in result.stdout  # momentum fails, and nothing else ran
    assert not (project / "ran").exists()
    result = CliRunner().invoke(main, ["validate", "bad.json", "--format", "json"])
    assert json.loads(result.stdout)["configuration"] == "jumpcheck.toml"
    assert not (project / "ran").exists()
    # a model document needs it: the trusted configuration's model is loaded (and fails here)
    result = CliRunner().invoke(main, ["validate", "model.json"])
    assert result.exit_code == 2
    assert (
        result.stderr
        == "model.json: model: evil.py: line 3: the model file fails to import: RuntimeError: evil\n"
    )
    assert (project / "ran").read_text() == "x"
