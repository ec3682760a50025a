"""Units a document names (``units``): validated, shown in the report and the table, and a units
hint in the reason of a check that fails the way mixed units make it fail.

The dimensions of every quantity are checked against the jump conditions themselves: each term
of each bracket (docs/reference/spec.md §2) has the dimension of the supply it sums to.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck import units
from jumpcheck.cli import main
from tests.helpers import SAMPLES as SAMPLE_DIR
from tests.helpers import string_tree
from tests.helpers.elastica_states import ROLLING


def invoke(*args, **kw):
    return CliRunner().invoke(main, [str(a) for a in args], **kw)


def write(tmp_path, tree, name="case.json"):
    path = tmp_path / name
    path.write_text(json.dumps(tree, default=lambda a: a.tolist()))
    return path


def dims(body: str, *names: str) -> tuple[int, ...]:
    """The dimension (length, mass, time exponents) of a product of quantities."""
    table = units.DIMENSIONS[body]
    return tuple(int(sum(table[n][0][i] for n in names)) for i in range(3))


@pytest.mark.parametrize(
    ("body", "supply", "terms"),
    [
        # momentumjump: P = [[sigma X_s + mu s0_dot X_t]]
        ("string", "P", [("sigma", "X_s"), ("mu", "s0_dot", "X_t")]),
        # energyjump: E = [[sigma X_s·X_t + ½ mu s0_dot X_t·X_t]] − ½ P·X_t
        ("string", "E", [("sigma", "X_s", "X_t"), ("mu", "s0_dot", "X_t", "X_t"), ("P", "X_t")]),
        ("string", "W", [("E",), ("P", "X_t")]),
        ("string", "G", [("A",), ("X_s",)]),  # G = A / |s0_dot| has A's dimension over a speed:
        # momentumjumpelastica: P = [[M X_tts − B X_sss + sigma X_s + mu s0_dot X_t]]
        ("elastica", "P", [("M", "X_tts"), ("B", "X_sss"), ("sigma", "X_s"), ("mu", "s0_dot", "X_t")]),
        # momentumjumpelasticatorque: R = [[B X_ss + M s0_dot X_ts]]
        ("elastica", "R", [("B", "X_ss"), ("M", "s0_dot", "X_ts")]),
        # energyjumpelastica: E = [[B X_ss·X_ts + F·X_t + ½ s0_dot (mu X_t² + M X_ts² + B X_ss²)]] − ...
        (
            "elastica",
            "E",
            [
                ("B", "X_ss", "X_ts"),
                ("P", "X_t"),
                ("s0_dot", "mu", "X_t", "X_t"),
                ("s0_dot", "M", "X_ts", "X_ts"),
                ("s0_dot", "B", "X_ss", "X_ss"),
            ],
        ),
        # momentumjumpsurf: P = [[nu_α σ^αβ X_a[β] + mu V_n X_t]] (per length of the line)
        ("sheet", "P", [("sigma", "X_a"), ("mu", "lam0_dot", "X_t")]),
        ("sheet", "E", [("sigma", "X_a", "X_t"), ("mu", "lam0_dot", "X_t", "X_t")]),
    ],
)
def test_every_term_of_a_bracket_has_the_supply_s_dimension(body, supply, terms):
    if supply == "G":  # G = A / |s0_dot|
        assert dims(body, "G", "s0_dot") == dims(body, "A")
        return
    for term in terms:
        assert dims(body, *term) == dims(body, supply), term


def test_a_system_names_every_quantity_of_the_body():
    si = units.table("SI", "string")
    assert si["system"] == "SI"
    assert (si["P"], si["E"], si["W"], si["D"], si["G"], si["sigma"], si["mu"]) == (
        "N",
        "W",
        "W",
        "W",
        "J/m",
        "N",
        "kg/m",
    )
    assert (si["X"], si["X_t"], si["s0_dot"], si["t"], si["X_s"]) == ("m", "m/s", "m/s", "s", "1")
    elastica = units.table("SI", "elastica")
    assert (elastica["R"], elastica["B"], elastica["M"], elastica["X_ss"]) == ("N·m", "N·m²", "kg·m", "1/m")
    cgs = units.table("cgs", "string")
    assert (cgs["P"], cgs["E"], cgs["mu"], cgs["G"]) == ("dyn", "erg/s", "g/cm", "erg/cm")
    sheet = units.table("SI", "sheet")
    assert (sheet["sigma"], sheet["P"], sheet["E"], sheet["G"], sheet["mu"]) == (
        "N/m",
        "N/m",
        "W/m",
        "J/m²",
        "kg/m²",
    )
    mm = units.table("mm-g-s", "string")  # no named units: composed from the base units
    assert (mm["P"], mm["E"], mm["mu"]) == ("g·mm/s²", "g·mm²/s³", "g/mm")
    own = units.table({"length": "mm", "mass": "g", "time": "ms", "sigma": "mN"}, "string")
    assert (own["sigma"], own["X_t"], own["P"]) == ("mN", "mm/ms", "g·mm/ms²")
    partial = units.table({"time": "s"}, "string")  # only the time: only what is made of it
    assert partial["t"] == "s" and "X" not in partial and "P" not in partial
    assert units.table(None, "string") is None


def test_the_report_table_and_json_show_them(tmp_path):
    path = write(tmp_path, string_tree(units="SI"))
    report = json.loads(invoke("validate", path, "--format", "json").stdout)
    case = report["cases"][0]
    assert case["units"]["P"] == "N" and case["units"]["system"] == "SI"
    text = invoke("validate", path).stdout
    lines = text.splitlines()
    assert lines[1] == "  units: SI"
    header = next(line for line in lines if line.startswith("supply"))
    assert header.split()[:2] == ["supply", "unit"]
    row = next(line for line in lines if line.startswith("P "))
    assert row.split()[1] == "N"
    # a document without units: no key, no column
    plain = json.loads(
        invoke("validate", write(tmp_path, string_tree(), "plain.json"), "--format", "json").stdout
    )
    assert "units" not in plain["cases"][0]
    assert (
        "unit"
        not in next(
            li
            for li in invoke("validate", tmp_path / "plain.json").stdout.splitlines()
            if li.startswith("supply")
        ).split()
    )


def test_units_in_npz_and_through_an_extraction(tmp_path):
    """A 0-d string in an NPZ; a field document's units reach the extracted jump document."""
    from jumpcheck.exact import SAMPLES
    from jumpcheck.writers import write_tree

    tree = SAMPLES["fields-string-fold"].build()
    tree["units"] = {"system": "cgs", "sigma": "mN"}
    path = tmp_path / "fields.npz"
    write_tree(tree, path)
    report = jumpcheck.check(str(path))
    (case,) = report.cases
    assert case.units["system"] == "cgs" and case.units["sigma"] == "mN" and case.units["P"] == "dyn"
    extracted = json.loads(invoke("extract", path).stdout)
    assert extracted["units"] == {"system": "cgs", "sigma": "mN"}


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (
            "imperial",
            "units: unknown system 'imperial' (one of SI, cgs, mm-g-s, mm-kg-s, or an object of units)",
        ),
        (
            "si",
            "units: unknown system 'si' (did you mean 'SI'?) (one of SI, cgs, mm-g-s, mm-kg-s, or an object of units)",
        ),
        ({"lenght": "mm"}, "units.lenght: unknown quantity (did you mean 'length'?)"),
        ({"tension": "N"}, "units.tension: unknown quantity (did you mean 'sigma'?)"),
        ({"length": 1}, "units.length: expected the unit's name (a non-empty string)"),
        (
            {"system": "mks"},
            "units.system: unknown system 'mks' (did you mean 'SI'?) (one of SI, cgs, mm-g-s, mm-kg-s)",
        ),
        ({"X": "m" * 41}, "units.X: a unit name is at most 40 printable characters"),
        ([1, 2], "units: expected a system's name (SI, cgs, mm-g-s) or an object of units"),
    ],
)
def test_bad_units_are_one_line_exit_2(tmp_path, value, message):
    path = write(tmp_path, string_tree(units=value))
    result = invoke("validate", path)
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [f"{path}: {message}"]


def test_a_length_in_mm_makes_inextensibility_suggest_units(tmp_path):
    """X in mm along s in m: |X_s| = 1000, inextensibility fails with a units hint; a tangent that is
    merely wrong (|X_s| = 1.3) gets none."""
    mm = string_tree(**{"plus.X_s": [[1000, 0, 0], [0, 1000, 0]], "minus.X_s": [0, 0, 1000]})
    report = json.loads(invoke("validate", write(tmp_path, mm), "--format", "json").stdout)
    check = {c["id"]: c for c in report["cases"][0]["checks"]}["inextensibility"]
    assert check["status"] == "fail" and "|X_s| ≈ 1e3" in check["reason"] and "units" in check["reason"]
    wrong = string_tree(**{"plus.X_s": [[1.3, 0, 0], [0, 1.3, 0]]})
    report = json.loads(invoke("validate", write(tmp_path, wrong, "wrong.json"), "--format", "json").stdout)
    check = {c["id"]: c for c in report["cases"][0]["checks"]}["inextensibility"]
    assert check["status"] == "fail" and "units" not in (check.get("reason") or "")


def test_mu_in_grams_makes_momentum_suggest_units(tmp_path):
    """Cayley's chain (P = 0 declared) with mu in g/m and sigma in N: the momentum flux is 1000 times
    too large, momentum fails, and its reason points at the units. The correct file passes."""
    tree = json.loads((SAMPLE_DIR / "string-cayley.json").read_text())
    assert invoke("validate", write(tmp_path, tree, "right.json")).exit_code == 0
    tree["params"]["mu"] = 1000 * tree["params"]["mu"]
    result = invoke("validate", write(tmp_path, tree), "--format", "json")
    assert result.exit_code == 1
    check = {c["id"]: c for c in json.loads(result.stdout)["cases"][0]["checks"]}["momentum"]
    assert check["status"] == "fail" and "≈ 1e-3 times its momentum flux" in check["reason"]
    # a wrong kink speed fails momentum too, but not by a power of ten: no units hint
    bad = json.loads(
        invoke("validate", SAMPLE_DIR / "string-bad-compatibility.json", "--format", "json").stdout
    )
    check = {c["id"]: c for c in bad["cases"][0]["checks"]}["momentum"]
    assert check["status"] == "fail" and "units" not in (check.get("reason") or "")


def test_a_declared_supply_off_by_a_power_of_ten_suggests_units(tmp_path):
    """The rolling elastica's P declared in mN (×1000) against data in N."""
    tree = json.loads(json.dumps(ROLLING))
    tree["supplies"]["P"] = [499.775, 0]
    result = invoke("validate", write(tmp_path, tree), "--format", "json")
    check = {c["id"]: c for c in json.loads(result.stdout)["cases"][0]["checks"]}["momentum"]
    assert check["status"] == "fail" and "≈ 1e-3 times the declared one" in check["reason"]


def test_decade_detection():
    assert units._decade(1000.0) == 3 and units._decade(1e-3 * 1.02) == -3
    assert units._decade(1.0) is None and units._decade(2.0) is None and units._decade(0.0) is None
    assert units._decade(np.nan) is None and units._decade(10**2.1) is None
