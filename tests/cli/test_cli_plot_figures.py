"""Figures a user would put in a paper, rendered and opened as images: units on the axes, every
supply visible where curves coincide, zeros drawn at zero, tolerance lines told apart, the batch
summary naming a file's failing check.

Each figure is drawn on matplotlib's Agg canvas and read back as pixels (the RGBA buffer, and the
PNG the library writes opened with PIL); colours are counted inside an axes' own box, so that a
legend's swatch does not count as a curve.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from jumpcheck.api import make_options
from jumpcheck.documents import Loader, parse
from jumpcheck.engine import check_document
from jumpcheck.render import plot
from jumpcheck.report import CaseReport, CheckVerdict, InvarianceVerdict, Report
from tests.helpers import SAMPLES as SAMPLE_DIR

pytest.importorskip("matplotlib")
Image = pytest.importorskip("PIL.Image")

NOISY = SAMPLE_DIR / "fields-string-fold-noisy.npz"


def pixels(fig) -> np.ndarray:
    """The figure as drawn by Agg: height × width × 3 (uint8)."""
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def inside(fig, ax, image: np.ndarray) -> np.ndarray:
    """The pixels within ``ax``'s box (a little inside its frame)."""
    box = ax.get_window_extent()
    height = image.shape[0]
    rows = slice(int(height - box.y1) + 3, int(height - box.y0) - 3)
    cols = slice(int(box.x0) + 3, int(box.x1) - 3)
    return image[rows, cols]


def count(image: np.ndarray, color, within: float = 40.0) -> int:
    """How many pixels lie within ``within`` (RGB distance) of ``color``."""
    from matplotlib.colors import to_rgb

    target = np.array(to_rgb(color)) * 255
    return int((np.linalg.norm(image.astype(float) - target, axis=2) < within).sum())


def png(fig) -> np.ndarray:
    """The PNG the library writes for ``fig``, opened with PIL."""
    with Image.open(io.BytesIO(plot.image(fig, "png"))) as img:
        assert img.format == "PNG"
        return np.asarray(img.convert("RGB"))


def cayley(n: int, **extra) -> dict:
    """Cayley's chain drawn up at a speed that varies over n samples: P = 0, so that W, D and A
    (agent: the heap) all equal E = ½μv³ (docs/reference/spec.md §3)."""
    t = np.linspace(0.0, 1.0, n)
    v = 1.5 + 0.5 * np.sin(2 * np.pi * t)
    zero = np.zeros(n)
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "name": "Cayley, varying speed",
        "params": {"mu": 0.5},
        "jump": {"s0_dot": -v, "t": t},
        "plus": {
            "X": np.zeros((n, 3)),
            "X_s": np.column_stack([zero, zero, zero + 1]),
            "X_t": np.column_stack([zero, zero, v]),
            "sigma": 0.5 * v**2,
        },
        "minus": {"reservoir": True},
        "supplies": {"P": [0, 0, 0]},
        **extra,
    }


def case_of(tree, **options):
    opts = make_options(per_sample=True, **options)
    doc = parse(tree, "case.json")
    case = check_document(doc, "case.json", opts)
    return case, plot.context(doc, opts, case.agent)


def test_units_are_on_the_axes_of_the_case_figure():
    case, context = case_of(cayley(40, units="SI"))
    fig = plot.figure(case, context)
    force, power, release, residuals = fig.axes
    assert force.get_ylabel() == "force (N)" and power.get_ylabel() == "power (W)"
    assert release.get_ylabel() == "energy per length (J/m)"
    assert residuals.get_xlabel() == "t (s)"
    mixed, _ = case_of(cayley(40, units={"length": "mm", "mass": "g", "time": "ms"}))
    fig_mm = plot.figure(mixed, None)
    assert fig_mm.axes[0].get_ylabel() == "force (g·mm/ms²)" and fig_mm.axes[-1].get_xlabel() == "t (ms)"
    no_units, _ = case_of(cayley(40))
    assert plot.figure(no_units, None).axes[0].get_ylabel() == ""  # none given: none invented
    image = png(fig)
    assert image.shape[1] == round(plot.WIDTH * plot.DPI) and image.std() > 10


def test_coinciding_supplies_all_stay_visible():
    """300 samples (solid lines): W, D and A lie exactly on E. Each curve's colour still shows
    inside the power panel (its own markers, on staggered samples), and the legend says which
    curves coincide."""
    case, context = case_of(cayley(300))
    fig = plot.figure(case, context)
    power = fig.axes[1]
    values = {name: np.asarray(case.supplies[name].values, dtype=float) for name in "EWDA"}
    for name in "WDA":
        np.testing.assert_allclose(values[name], values["E"], rtol=1e-12)
    area = inside(fig, power, pixels(fig))
    colours = {line.get_label(): line.get_color() for line in power.get_lines() if line.get_label() in "EWDA"}
    assert set(colours) == set("EWDA")
    seen = {name: count(area, colour) for name, colour in colours.items()}
    assert min(seen.values()) > 40, seen  # every one of the four curves is drawn where it can be seen
    markers = {line.get_marker() for line in power.get_lines() if line.get_label() in "EWDA"}
    assert len(markers) == 4
    legend = [t.get_text() for t in power.get_legend().get_texts()]
    assert legend[:4] == ["E", "W (= E)", "D (= E, W)", "A (= E, W, D)"]


def test_a_zero_residual_is_drawn_at_zero_and_the_axis_is_not_stretched():
    """Residuals of exactly 0 (Cayley at rest to rounding) are drawn at 0 on an axis that is
    linear below a decade under the smallest non-zero residual: it does not reach 1e-18."""
    case, context = case_of(cayley(40))
    fig = plot.figure(case, context)
    residuals = fig.axes[-1]
    lines = {line.get_label(): line for line in residuals.get_lines()}
    momentum = np.asarray(lines["momentum (pass)"].get_ydata(), dtype=float)
    assert (momentum == 0).any() and residuals.get_ylim()[0] == 0.0
    drawn = np.concatenate([np.asarray(line.get_ydata(), dtype=float) for line in residuals.get_lines()])
    smallest = drawn[drawn > 0].min()
    linear = residuals.yaxis.get_transform().linthresh
    assert smallest / 100 <= linear < smallest  # one decade below, not 1e-18
    # the zeros are drawn on the axis' zero: the momentum's colour on the bottom rows of the panel
    image = pixels(fig)
    x = np.asarray(lines["momentum (pass)"].get_xdata(), dtype=float)[momentum == 0][0]
    px, py = residuals.transData.transform((x, 0.0))
    row, col = round(float(image.shape[0] - py)), round(float(px))
    patch = image[row - 4 : row + 5, col - 4 : col + 5]
    assert count(patch, lines["momentum (pass)"].get_color(), within=60) > 3
    assert png(fig).std() > 10


def test_the_tolerance_lines_are_told_apart():
    """Checks at two rtols (here bulk_momentum given one of its own): two tolerance lines, in two
    colours and two dash patterns, each visible in the panel."""
    doc, source = Loader()(str(NOISY))
    opts = make_options(per_sample=True, check_tolerances={"bulk_momentum": (0.5, None)})
    case = check_document(doc, source, opts)
    fig = plot.figure(case, plot.context(doc, opts, case.agent))
    residuals = fig.axes[-1]
    tolerances = [line for line in residuals.get_lines() if (line.get_gid() or "").startswith("rtol ")]
    assert len(tolerances) == 2
    (a, b) = tolerances
    assert a.get_color() != b.get_color() and a.get_linestyle() != b.get_linestyle()
    area = inside(fig, residuals, pixels(fig))
    for line in tolerances:  # a dashed line across the panel, drawn above the residuals' curves
        assert count(area, line.get_color(), within=30) > 30
    assert png(fig).std() > 10


def test_the_summary_names_a_failing_file_by_its_failing_check():
    """A file with a failing check and an inconclusive one further from its tolerance is labelled
    with the failing one (the one that makes its verdict)."""

    def case(source, checks):
        verdicts = [
            CheckVerdict(i, "", status, 1e-3, 1e-12, r * 1e-3, r * 1e-3, 0) for i, status, r in checks
        ]
        return CaseReport(
            source,
            source,
            "string",
            1,
            verdicts,
            {},
            {"galilean": InvarianceVerdict("galilean", True, {"P": 0.0})},
        )

    report = Report(
        [
            case("runs/a.json", [("momentum", "fail", 3.0), ("energy", "inconclusive", 300.0)]),
            case("runs/b.json", [("energy", "inconclusive", 30.0), ("momentum", "pass", 0.1)]),
            case("runs/c.json", [("momentum", "pass", 0.5)]),
        ],
        [],
    )
    fig = plot.summary_figure(report)
    (ax,) = fig.axes
    names = {round(t.xy[1]): t.get_text() for t in ax.texts}
    assert names == {0: "momentum", 1: "energy"}
    image = png(fig)
    area = inside(fig, ax, image)
    assert count(area, plot._figure.STATUS_COLORS["fail"], within=60) > 5
    assert count(area, plot._figure.STATUS_COLORS["inconclusive"], within=60) > 5
