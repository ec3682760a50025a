"""The engine: chunking exactness, tolerances and their precedence, declared supplies."""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import string as exact
from jumpcheck.tolerances import ATOL, BULK_MOMENTUM_RTOL, RTOL
from tests.helpers import string_tree


def _noisy_lariat(n, seed=7):
    tree = exact.lariat(n=n, seed=seed)
    rng = np.random.default_rng(seed)
    tree["plus"]["X_t"] = tree["plus"]["X_t"] + 1e-7 * rng.standard_normal((n, 3))
    return tree


def test_report_does_not_depend_on_chunk_size():
    tree = _noisy_lariat(5000)
    whole = jumpcheck.check(tree, per_sample=True, chunk_size=1 << 20).to_dict(per_sample=True)
    for size in (1024, 2048, 3072):
        chunked = jumpcheck.check(tree, per_sample=True, chunk_size=size).to_dict(per_sample=True)
        assert chunked == whole


def test_mean_is_exactly_rounded_and_worst_sample_is_found():
    tree = _noisy_lariat(3000)
    tree["plus"]["X"] = tree["plus"]["X"].copy()
    tree["plus"]["X"][2345] += [0.0, 1e-3, 0.0]
    case = jumpcheck.check(tree, per_sample=True, chunk_size=1024).cases[0]
    pos = case.check("position")
    assert pos.status == "fail"
    assert pos.worst_sample == 2345
    assert pos.max_residual == pytest.approx(1e-3)
    E = case.supplies["E"]
    assert E.mean == pytest.approx(float(np.mean(E.values)), rel=1e-12, abs=1e-18)
    assert E.min == E.values.min() and E.max == E.values.max()


def test_default_tolerances():
    case = jumpcheck.check(string_tree()).cases[0]
    assert {(c.rtol, c.atol) for c in case.checks if c.id != "bulk_momentum"} == {(RTOL, ATOL)}
    # a check with a default of its own keeps it where no layer gives a value; a global value of
    # any layer sets it too (docs/reference/spec.md §9: --rtol applies to every check, record checks included)
    assert (case.check("bulk_momentum").rtol, case.check("bulk_momentum").atol) == (BULK_MOMENTUM_RTOL, ATOL)
    tree = string_tree(tolerance={"rtol": 1e-3})
    assert jumpcheck.check(tree).cases[0].check("bulk_momentum").rtol == 1e-3
    assert jumpcheck.check(tree, rtol=1e-6).cases[0].check("bulk_momentum").rtol == 1e-6
    tree = string_tree(tolerance={"checks": {"bulk_momentum": {"rtol": 0.2}}})
    assert jumpcheck.check(tree, rtol=1e-6).cases[0].check("bulk_momentum").rtol == 0.2
    assert (
        jumpcheck.check(tree, check_tolerances={"bulk_momentum": (0.01, None)})
        .cases[0]
        .check("bulk_momentum")
        .rtol
        == 0.01
    )
    # under --strict a document may only tighten it: its global rtol does
    strict = jumpcheck.check(string_tree(tolerance={"rtol": 1e-3}), strict=True).cases[0]
    assert strict.check("bulk_momentum").rtol == 1e-3
    strict = jumpcheck.check(tree, strict=True).cases[0]
    assert strict.check("bulk_momentum").rtol == BULK_MOMENTUM_RTOL


def test_tolerance_precedence():
    tree = string_tree(tolerance={"rtol": 1e-6, "checks": {"momentum": {"atol": 0.5}}})
    case = jumpcheck.check(tree).cases[0]
    assert case.check("position").rtol == 1e-6  # file beats default
    assert case.check("momentum").atol == 0.5  # per-check in the file
    case = jumpcheck.check(tree, rtol=1e-3, atol=1e-4).cases[0]
    assert case.check("position").rtol == 1e-3  # command line beats file
    assert case.check("position").atol == 1e-4
    assert case.check("momentum").atol == 0.5  # per-check beats global
    case = jumpcheck.check(tree, check_tolerances={"momentum": (None, 0.25)}).cases[0]
    assert case.check("momentum").atol == 0.25  # per-check: command line beats file


def test_a_loose_tolerance_turns_a_failure_into_a_pass():
    tree = exact.bad_compatibility()
    assert jumpcheck.check(tree).cases[0].check("velocity_compatibility").status == "fail"
    assert jumpcheck.check(tree, rtol=0.1).cases[0].check("velocity_compatibility").status == "pass"


def test_undeclared_supplies_do_not_fail():
    tree = exact.lariat(extra_tension=0.5)
    del tree["supplies"]
    case = jumpcheck.check(tree).cases[0]
    assert case.check("momentum").status == "n/a"
    assert "no P declared" in case.check("momentum").reason
    assert case.passed
    assert case.declared == {"supplies": []} and case.to_dict()["declared"] == {"supplies": []}
    failing = jumpcheck.check(tree, expect={"P": 0, "E": 0}).cases[0]
    assert failing.check("momentum").status == "fail"
    assert failing.check("energy").status == "fail"


def test_a_declared_E_is_compared_with_E_only():
    """docs/reference/spec.md §3: a declared E that equals W fails (with a reason that says to declare W);
    a declared W is compared with W."""
    tree = exact.lariat(extra_tension=0.5)
    case = jumpcheck.check(tree).cases[0]
    assert case.declared["E_matches"] == "E" and case.check("energy").status == "pass"
    W = jumpcheck.check(tree, per_sample=True).cases[0].supplies["W"]
    tree_w = exact.lariat(extra_tension=0.5)
    tree_w["supplies"]["E"] = W.values
    case_w = jumpcheck.check(tree_w).cases[0]
    assert case_w.declared["E_matches"] == "W"
    assert case_w.check("energy").status == "fail"
    assert "declare it as W" in case_w.check("energy").reason
    # declared as W, the same values pass
    tree_w["supplies"] = {"P": tree_w["supplies"]["P"], "W": W.values}
    case_W = jumpcheck.check(tree_w).cases[0]
    assert case_W.check("energy").status == "pass" and "E_matches" not in case_W.declared
    assert case_W.declared["supplies"] == ["P", "W"]
    tree_w["supplies"]["W"] = W.values + 1e-3
    assert jumpcheck.check(tree_w).cases[0].check("energy").status == "fail"
    tree_n = exact.lariat(extra_tension=0.5)
    tree_n["supplies"]["E"] = W.mean + 1.0
    case_n = jumpcheck.check(tree_n).cases[0]
    assert case_n.declared["E_matches"] == "neither"
    assert case_n.check("energy").status == "fail"


def test_cayley_with_half_the_tension_and_a_declared_E_of_zero_fails():
    """The issue's example: tension ½μv² at the pick-up gives W = 0 but E = ¼μv³ ≠ 0."""
    mu, v = 0.3, 2.0
    tree = string_tree(
        **{
            "params.mu": mu,
            "jump.s0_dot": -v,
            "plus": {"X": [0, 0, 1], "X_s": [0, 0, 1], "X_t": [0, 0, v], "sigma": 0.5 * mu * v**2},
            "minus": {"reservoir": True},
            "supplies": {"E": 0.0},
        }
    )
    case = jumpcheck.check(tree).cases[0]
    assert case.supplies["E"].mean == pytest.approx(0.25 * mu * v**3, rel=1e-14)
    assert case.supplies["W"].mean == pytest.approx(0.0, abs=1e-15)
    assert case.check("energy").status == "fail" and case.declared["E_matches"] == "W"
    free = {**tree, "supplies": None}
    assert jumpcheck.check(free, expect={"W": 0.0}).cases[0].check("energy").status == "pass"


def test_expect_overrides_the_file():
    tree = exact.lariat(extra_tension=0.5)  # declares the true P
    assert jumpcheck.check(tree, expect={"P": 0}).cases[0].check("momentum").status == "fail"


def test_skip_and_only():
    case = jumpcheck.check(string_tree(), skip=["mass", "position"]).cases[0]
    assert [c.id for c in case.checks] == [
        "velocity_compatibility",
        "acceleration_compatibility",
        "inextensibility",
        "momentum",
        "energy",
        "bulk_momentum",
        "dissipation",
    ]
    case = jumpcheck.check(string_tree(), only=["momentum"]).cases[0]
    assert [c.id for c in case.checks] == ["momentum"]
    with pytest.raises(JumpcheckError, match="unknown check id 'momentm'"):
        jumpcheck.check(string_tree(), skip=["momentm"])


def test_extra_boosts_are_reported():
    case = jumpcheck.check(exact.cayley(), boosts=[(100.0, -3.0, 2.0)]).cases[0]
    gal = case.invariance["galilean"]
    assert len(gal.boosts) == 4 and gal.boosts[-1] == [100.0, -3.0, 2.0]
    assert gal.passed
    v = max(np.linalg.norm(b) for b in gal.boosts[:3])
    assert v == pytest.approx(np.abs(exact.cayley()["jump"]["s0_dot"]).max())


def test_overflowing_inputs_fail_instead_of_passing():
    """Finite inputs whose products overflow float64 fail their checks, with a reason."""
    tree = string_tree(**{"plus.sigma": 1e300, "plus.X_t": [[1e300, 0, 0], [0, 1e300, 0]]})
    case = jumpcheck.check(tree, expect={"P": 0, "E": 0}).cases[0]
    energy = case.check("energy")
    assert energy.status == "fail"
    assert "overflow" in energy.reason
    assert not case.passed
    assert jumpcheck.check(tree, expect={"P": 0, "E": 0}).exit_code == 1


@pytest.mark.parametrize("body_name", ["string", "sheet", "elastica"])
def test_copies_evaluated_stacked_are_the_copies_evaluated_one_by_one(body_name):
    """The boosted and rotated copies of a chunk are evaluated in one stacked evaluation
    (invariance.evaluate_copies): each copy's supplies are those of its own evaluation."""
    from jumpcheck.bodies import for_document
    from jumpcheck.bodies._base import boost, rotate, take
    from jumpcheck.documents import parse
    from jumpcheck.exact import SAMPLES
    from jumpcheck.invariance import DEFAULT_ROTATION, evaluate_copies

    name = {"string": "string-lariat", "sheet": "sheet-fold-steady", "elastica": "elastica-kink"}[body_name]
    doc = parse(SAMPLES[name].build())
    body = for_document(doc)
    m = doc.n_samples
    state = take(body.state(doc), 0, m)
    t = body.times(state)
    copies = [boost(state, C, t) for C in (np.array([3.0, 0, 0]), np.array([0, -2.0, 0.5]))]
    copies.append(rotate(state, DEFAULT_ROTATION))
    stacked = evaluate_copies(body, copies, m, "mean")
    assert len(stacked) == 3
    for copy, together in zip(copies, stacked, strict=True):
        alone = body.evaluate(copy, checks=False).supplies("mean")
        assert together.keys() == alone.keys()
        for key, q in alone.items():
            value, scale = np.broadcast_to(q.value, together[key].value.shape), q.scale
            np.testing.assert_allclose(together[key].value, value, rtol=0, atol=1e-14 * float(np.max(scale)))
            np.testing.assert_allclose(
                together[key].scale, np.broadcast_to(scale, together[key].scale.shape), rtol=1e-14
            )


@pytest.mark.parametrize("body_name", ["string", "sheet", "elastica"])
def test_selected_and_rotated_states_are_column_major_copies_of_the_rows(body_name):
    """select() gathers the samples straight into column-major order and rotate() turns every
    spatial vector as Q v: each array against fancy indexing and a @ Q.T, element by element."""
    from jumpcheck.bodies import for_document
    from jumpcheck.bodies._base import _arrays, rotate, select, take
    from jumpcheck.documents import parse
    from jumpcheck.exact import SAMPLES
    from jumpcheck.invariance import DEFAULT_ROTATION

    name = {"string": "string-lariat", "sheet": "sheet-fold-steady", "elastica": "elastica-kink"}[body_name]
    doc = parse(SAMPLES[name].build())
    body = for_document(doc)
    state = take(body.state(doc), 0, doc.n_samples)
    index = np.array([0, 2, 3, doc.n_samples - 1])
    for (f, a), (_, b) in zip(_arrays(state), _arrays(select(state, index)), strict=True):
        if a.shape[0] == 1:
            assert b is a, f.name  # a broadcast array stays as it is
            continue
        np.testing.assert_array_equal(b, a[index], err_msg=f.name)
        assert b.flags.f_contiguous, f.name
    Q = DEFAULT_ROTATION
    turned = 0
    for (f, a), (_, b) in zip(_arrays(state), _arrays(rotate(state, Q)), strict=True):
        if not f.metadata.get("spatial"):
            assert b is a, f.name
            continue
        turned += 1
        np.testing.assert_allclose(b, a @ Q.T, rtol=0, atol=1e-15 * max(1.0, float(np.abs(a).max())))
        assert b.flags.f_contiguous or a.shape[0] == 1, f.name
    assert turned > 0


def test_row_major_squares_are_the_column_major_dot_products():
    """invariance.squares sums a row-major array's squares a column at a time: the same sums, bit
    for bit, as the kernels' dot product on the column-major copy (a row-wise einsum on the
    row-major array rounds a quarter of these rows differently)."""
    from jumpcheck.invariance import squares
    from jumpcheck.kernels._jump import dot

    rng = np.random.default_rng(5)
    v = rng.standard_normal((4099, 3)) * rng.uniform(0.0, 1e3, (4099, 1))
    column_major = np.asfortranarray(v)
    np.testing.assert_array_equal(squares(v), dot(column_major, column_major))


@pytest.mark.parametrize("body_name", ["string", "sheet", "elastica"])
def test_the_velocity_scale_is_the_largest_speed_the_kernels_see(body_name):
    """The boosts' speed comes from a pass over the row-major velocities before any chunk is
    taken: its largest square is the kernels' own largest X_t·X_t on the column-major chunk."""
    from jumpcheck.bodies import for_document
    from jumpcheck.bodies._base import take, velocities
    from jumpcheck.documents import parse
    from jumpcheck.exact import SAMPLES
    from jumpcheck.invariance import largest_speed_squared
    from jumpcheck.kernels._jump import dot

    name = {"string": "string-lariat", "sheet": "sheet-fold-steady", "elastica": "elastica-kink"}[body_name]
    doc = parse(SAMPLES[name].build())
    state = for_document(doc).state(doc)
    chunk = take(state, 0, doc.n_samples)
    largest = max(float(dot(a, a).max()) for a in velocities(chunk))
    assert largest_speed_squared(state, chunk=7) == largest > 0


@pytest.mark.parametrize("make", [exact.lariat, exact.bad_mass_flux])
def test_each_invariance_check_alone_gives_what_it_gives_beside_the_other(make):
    """invariance.add evaluates the boosts and the rotation together when they fall on the same
    samples (the lariat), apart when mass residuals add samples to the boosts (a mass flux that
    jumps); skipping one leaves the other's verdict, change for change, as it was."""
    tree = make(n=3 * 1024 + 17)
    both = jumpcheck.check(tree).cases[0].invariance
    assert both["rotation"].n_samples == 1024  # the fixed blocks: every 8th of 1024
    boosted_more = both["galilean"].n_samples > both["rotation"].n_samples
    assert boosted_more == (make is exact.bad_mass_flux)
    for kind, other in (("galilean", "rotation"), ("rotation", "galilean")):
        alone = jumpcheck.check(tree, skip=[other]).cases[0].invariance
        assert set(alone) == {kind}
        assert alone[kind] == both[kind], kind
