"""Tolerances: a per-check value that is None falls through to the next layer (docs/reference/spec.md §5)."""

from jumpcheck.tolerances import ATOL, RTOL, ToleranceLayer, Tolerances


def test_a_per_check_none_falls_through_to_the_global_values():
    """A per-check block that sets only atol leaves rtol to a global value, not to None."""
    upper = ToleranceLayer(rtol=1e-3, checks={"momentum": (None, 1e-6)})
    assert Tolerances((upper,)).for_check("momentum") == (1e-3, 1e-6)
    assert Tolerances((ToleranceLayer(checks={"momentum": (None, None)}),)).for_check("momentum") == (
        RTOL,
        ATOL,
    )


def test_a_per_check_value_of_a_lower_layer_beats_a_global_one():
    upper, lower = ToleranceLayer(rtol=1e-3), ToleranceLayer(checks={"momentum": (1e-5, None)})
    assert Tolerances((upper, lower)).for_check("momentum") == (1e-5, ATOL)
    assert Tolerances((upper, lower)).for_check("energy") == (1e-3, ATOL)


def test_tightening_only_lowers_and_skips_none():
    tight = ToleranceLayer(checks={"momentum": (None, 1e-14)}, rtol=1.0)
    out = Tolerances((ToleranceLayer(rtol=1e-6),), tightening=tight).for_check("momentum")
    assert out == (1e-6, 1e-14)
