"""jumpcheck plot: the figures of a case, of a field frame and of a batch, rendered and inspected.

Each figure is checked twice: as the matplotlib Figure the library returns (its axes, the data
of its lines and bands, its texts) and as the PNG the command line writes (its size, that it
is not blank). Agg only; pyplot's global state is never touched.
"""

from __future__ import annotations

import io
import json
import struct
import subprocess
import sys
import warnings

import numpy as np
import pytest
from click.testing import CliRunner

from jumpcheck.api import make_options
from jumpcheck.documents import Loader, validated
from jumpcheck.engine import check_document
from jumpcheck.extraction import diagnose
from jumpcheck.render import plot
from jumpcheck.tolerances import COVERAGE
from tests.helpers import ROOT, string_tree
from tests.helpers import SAMPLES as SAMPLE_DIR

BAD = SAMPLE_DIR / "string-bad-compatibility.json"
CAYLEY = SAMPLE_DIR / "string-cayley.json"
NOISY = SAMPLE_DIR / "fields-string-fold-noisy.npz"
ROLLING = SAMPLE_DIR / "elastica-rolling.json"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def invoke(*args):
    return CliRunner().invoke(main(), [str(a) for a in args])


def main():
    from jumpcheck.cli import main

    return main


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_SIGNATURE and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def _pixels(data: bytes) -> np.ndarray:
    import matplotlib.image

    return matplotlib.image.imread(io.BytesIO(data), format="png")[..., :3]


def drawn(path, **options):
    """(case, context) of a document, as the plot command makes them."""
    opts = make_options(per_sample=True, **options)
    doc, source = Loader()(str(path))
    case = check_document(doc, source, opts)
    return case, plot.context(doc, opts, case.agent)


def lines_of(ax) -> dict[str, object]:
    return {line.get_label(): line for line in ax.get_lines()}


def legend_of(ax) -> dict[str, object]:
    legend = ax.get_legend()
    return {t.get_text(): h for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)}


def by_gid(ax, gid: str):
    """The artist of ``ax`` with this gid (bands and declared lines carry one)."""
    (found,) = [a for a in (*ax.get_lines(), *ax.collections) if a.get_gid() == gid]
    return found


def band(collection) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper edges of a fill_between band, per x (sorted)."""
    v = collection.get_paths()[0].vertices
    xs = np.unique(v[:, 0])
    low = np.array([v[v[:, 0] == x, 1].min() for x in xs])
    high = np.array([v[v[:, 0] == x, 1].max() for x in xs])
    return low, high


@pytest.fixture(scope="module")
def bad_case():
    return drawn(BAD)


# --- the case figure -------------------------------------------------------------------------


def test_plot_writes_a_png_of_the_figure_that_is_not_blank(tmp_path, bad_case):
    out = tmp_path / "bad.png"
    result = invoke("plot", BAD, "-o", out)
    assert result.exit_code == 0, result.output  # the figure was written (the case itself fails)
    data = out.read_bytes()
    width, height = plot.figure(*bad_case).get_size_inches() * plot.DPI
    assert _png_size(data) == (round(width), round(height)) and round(width) == 900
    pixels = _pixels(data)
    assert pixels.var() > 0.005  # lines and text, not a blank canvas
    assert (pixels < 0.5).mean() > 0.005  # some dark ink
    assert "matplotlib.pyplot" not in sys.modules  # the library does not touch pyplot's state


def test_one_panel_per_quantity_and_the_residuals(bad_case):
    case, context = bad_case
    fig = plot.figure(case, context)
    force, power, release, residuals = fig.axes  # the notes are a subfigure without axes
    assert [q for q, _ in plot.panels(case)] == ["force", "power", "energy per length"]
    assert force.get_title(loc="left").startswith("force: P")
    assert {"E", "W", "D", "A"} <= set(lines_of(power))
    assert "G" not in lines_of(power) and "G" in lines_of(release)  # G has its own axis
    assert release.get_title(loc="left").startswith("energy per length: G")
    np.testing.assert_array_equal(lines_of(force)["P_y"].get_ydata(), case.supplies["P"].values[:, 1])
    assert residuals.get_yscale() == "symlog" and residuals.get_xlabel() == "t"
    assert residuals.get_ylim()[0] == 0.0  # a residual of 0 is drawn at 0
    lines = lines_of(residuals)
    for c in case.checks:
        if c.values is None:
            assert not any(label.startswith(c.id) for label in lines)
            continue
        line = lines[f"{c.id} ({c.status})"]
        np.testing.assert_array_equal(line.get_xdata(), case.coordinate[1])
        np.testing.assert_array_equal(line.get_ydata(), c.values)
    assert set(lines["rtol = 1e-09"].get_ydata()) == {1e-9}
    failing = [c for c in case.checks if c.status == "fail"]
    assert {c.id for c in failing} == {"velocity_compatibility", "momentum"}
    assert min(c.values[c.worst_sample] for c in failing) > 1e-9  # above the line, as drawn


def test_elastica_torque_has_its_own_axis():
    case, context = drawn(ROLLING)
    fig = plot.figure(case, context)
    assert len(fig.axes) == 5
    force, torque = fig.axes[:2]
    assert {"P_x", "P_y", "P_z"} <= set(lines_of(force)) and not any(
        k.startswith("R") for k in lines_of(force)
    )
    assert {"R_x", "R_y", "R_z"} <= set(lines_of(torque))
    assert torque.get_title(loc="left").startswith("torque: R")


def test_rounding_noise_is_drawn_as_zero_and_the_panel_says_so():
    case, context = drawn(CAYLEY)
    raw = case.supplies["P"].values
    assert 0 < np.abs(raw).max() < 1e-15  # Cayley's chain: P = 0, to rounding
    force, power = plot.figure(case, context).axes[:2]
    for axis in "xyz":
        np.testing.assert_array_equal(lines_of(force)[f"P_{axis}"].get_ydata(), 0.0)
    assert any("zero to rounding" in t.get_text() for t in force.texts)
    # E = ½μv³ is no noise: drawn as reported, and the panel says nothing of rounding
    np.testing.assert_array_equal(lines_of(power)["E"].get_ydata(), case.supplies["E"].values)
    assert not any("rounding" in t.get_text() for t in power.texts)
    # without the context nothing is known of the terms' size: the values are drawn as they are
    bare = plot.figure(case).axes[0]
    np.testing.assert_array_equal(lines_of(bare)["P_x"].get_ydata(), raw[:, 0])


def test_the_declared_value_and_its_tolerance_band(tmp_path):
    case, context = drawn(BAD, expect={"P": [0.0, 0.0, 0.0]}, rtol=1e-3)
    force = plot.figure(case, context).axes[0]
    assert {"declared P", "tolerance of P"} <= set(legend_of(force))
    np.testing.assert_array_equal(by_gid(force, "declared P_z").get_ydata(), 0.0)
    # the band is the check's own bound atol + rtol·scale; the scale follows from the report:
    # the momentum check's scaled residual is |P - 0| / scale at every sample
    momentum = case.check("momentum")
    scale = np.linalg.norm(case.supplies["P"].values, axis=1) / momentum.values
    low, high = band(by_gid(force, "tolerance P_x"))
    order = np.argsort(case.coordinate[1])
    np.testing.assert_allclose(high, (momentum.atol + momentum.rtol * scale)[order], rtol=1e-9)
    np.testing.assert_allclose(low, -high)
    bare = tmp_path / "undeclared.json"
    bare.write_text(json.dumps(string_tree()))
    assert not {"declared P", "tolerance of P"} & set(legend_of(plot.figure(*drawn(bare)).axes[0]))


def test_extracted_supplies_carry_their_band():
    case, context = drawn(NOISY)
    force, power, release = plot.figure(case, context).axes[:3]
    legend = legend_of(force)
    assert "declared P" in legend  # the sample declares P = 0 and E = 0
    assert f"±{COVERAGE:g}δ" in legend
    low, high = band(by_gid(force, "band P_x"))
    P, dP = case.supplies["P"].values, case.supplies["P"].uncertainty_values
    np.testing.assert_allclose(high - low, 2 * COVERAGE * np.abs(dP[:, 0]), rtol=1e-12)
    np.testing.assert_allclose((high + low) / 2, P[:, 0], atol=1e-15)
    # of the four powers only the declared one, E, is banded: four bands would hide each other
    assert f"±{COVERAGE:g}δ of E" in legend_of(power)
    assert not [k for k in legend_of(power) if k.startswith("±") and not k.endswith("of E")]
    assert f"±{COVERAGE:g}δ of G" in legend_of(release)


def test_long_records_draw_lines_and_few_samples_markers(tmp_path):
    rng = np.random.default_rng(7)
    n = 400
    tree = string_tree()
    tree["jump"] = {"s0_dot": [-2.0] * n, "t": np.linspace(0, 1, n).tolist()}
    tree["plus"]["X_s"] = [[1, 0, 0]] * n
    tree["plus"]["X_t"] = (np.array([2.0, 0, 0]) + 1e-3 * rng.standard_normal((n, 3))).tolist()
    path = tmp_path / "long.json"
    path.write_text(json.dumps(tree))
    long = plot.figure(*drawn(path))
    few = plot.figure(*drawn(BAD))
    for fig, marker, style in ((long, "None", "-"), (few, "o", "-")):
        line = lines_of(fig.axes[0])["P_x"]
        assert (line.get_marker(), line.get_linestyle()) == (marker, style)
    residuals = [line for line in long.axes[-1].get_lines() if "(" in line.get_label()]
    assert residuals and all(
        line.get_marker() == "None" and line.get_linestyle() == "-" for line in residuals
    )
    dashed = {line.get_linestyle() for line in few.axes[-1].get_lines() if "(" in line.get_label()}
    assert len(dashed) > 1  # few samples: dashes tell equal residuals apart


def test_notes_stay_inside_the_figure_and_do_not_squeeze_the_panels():
    """The Cayley figure's long "not drawn" note once clipped at both edges and halved the panels."""
    case, context = drawn(CAYLEY)
    fig = plot.figure(case, context)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "constrained_layout not applied" would raise
        data = plot.image(fig, "png")
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    notes = [t for sub in fig.subfigs for t in sub.texts] + [l for sub in fig.subfigs for l in sub.legends]
    assert any("not drawn: position n/a" in t.get_text() for sub in fig.subfigs for t in sub.texts)
    for artist in notes:
        extent = artist.get_window_extent(renderer)
        assert box.x0 <= extent.x0 and extent.x1 <= box.x1 and box.y0 <= extent.y0, artist
    legend = fig.subfigs[1].legends[0]
    assert {t.get_text() for t in legend.get_texts()} >= {"momentum (pass)", "rtol = 1e-09"}
    # the residuals' legend sits below the residual panel, not on it
    assert legend.get_window_extent(renderer).y1 <= fig.axes[-1].get_window_extent(renderer).y0
    for ax in fig.axes:
        assert ax.get_position().width > 0.7  # of the figure's width
    assert _pixels(data).var() > 0.005


def test_without_a_coordinate_the_axis_is_the_sample_index(tmp_path):
    path = tmp_path / "no-t.json"
    path.write_text(json.dumps(string_tree()))
    assert plot.figure(*drawn(path)).axes[-1].get_xlabel() == "sample"


def test_svg_and_bad_suffix(tmp_path):
    out = tmp_path / "bad.svg"
    assert invoke("plot", BAD, "-o", out).exit_code == 0
    assert out.read_text().lstrip().startswith("<?xml") and "<svg" in out.read_text()
    result = invoke("plot", BAD, "-o", tmp_path / "bad.gif")
    assert result.exit_code == 2
    assert result.stderr == f"{tmp_path / 'bad.gif'}: unknown figure format '.gif' (use .png, .svg or .pdf)\n"


def test_bad_input_is_one_line(tmp_path):
    result = invoke("plot", tmp_path / "missing.json", "-o", tmp_path / "x.png")
    assert (result.exit_code, result.stderr) == (2, f"{tmp_path / 'missing.json'}: no such file\n")
    assert not (tmp_path / "x.png").exists()


def test_missing_matplotlib_is_one_line_and_exit_2(tmp_path, monkeypatch):
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # "import matplotlib" now fails
    for args in ([BAD], [NOISY, "--frame", "3"], [BAD, CAYLEY]):
        out = tmp_path / "bad.png"
        result = invoke("plot", *args, "-o", out)
        assert result.exit_code == 2
        assert result.stderr == 'jumpcheck plot needs matplotlib: pip install "jumpcheck[plot]"\n'
        assert "Traceback" not in result.output and not out.exists()


def test_matplotlib_is_in_the_plot_and_test_extras():
    import tomllib

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert "matplotlib>=3.7" in extras["plot"] and "matplotlib>=3.7" in extras["test"]


@pytest.mark.slow
def test_png_palette_keeps_every_colour_drawn_and_is_reproducible():
    """A PNG has a palette of 256 colours: each line's colour survives exactly, even one drawn
    on a few pixels only (P_y of the sheet lies under P_z: its legend entry is all that shows)."""
    from matplotlib.colors import to_rgb

    case, context = drawn(SAMPLE_DIR / "sheet-fold-steady.json")
    fig = plot.figure(case, context)
    data = plot.image(fig, "png")
    # the same case gives the same file: the README's figures regenerate without a spurious change
    assert plot.figure_bytes(case, "png", context) == data
    assert data[25] == 3  # colour type 3: indexed
    pixels = np.rint(_pixels(data) * 255).astype(int).reshape(-1, 3)
    present = {tuple(p) for p in np.unique(pixels, axis=0)}
    assert len(present) <= 256
    for ax in fig.axes[:2]:
        for name, line in lines_of(ax).items():
            if not name.startswith("_"):
                assert tuple(round(255 * c) for c in to_rgb(line.get_color())) in present, name
    full = io.BytesIO()
    fig.savefig(full, format="png")
    reference = _pixels(full.getvalue())
    assert np.abs(_pixels(data) - reference).mean() < 0.002  # it looks the same
    assert len(data) < len(full.getvalue()) / 2


def test_the_plot_package_does_not_import_matplotlib():
    code = "import sys, jumpcheck.render.plot, jumpcheck.commands; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --- the frame figure ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def noisy_frame():
    doc, _ = validated(str(NOISY))
    return doc, diagnose(doc, None, 20)


def test_diagnose_gives_each_limit_its_order_and_the_messages(noisy_frame):
    _, d = noisy_frame
    orders = {name: e["order"] for name, e in d["sides"]["plus"].items()}
    # with acceleration_compatibility's limits, which the extraction writes too
    assert orders == {"X": 0, "X_s": 1, "X_t": 0, "sigma": 0, "X_ss": 2, "X_ts": 1, "X_tt": 0}
    assert d["messages"] == []  # every limit of this sample settles


def test_frame_figure_shows_the_nodes_fits_windows_and_scans(noisy_frame):
    doc, d = noisy_frame
    fig = plot.frame_figure(d, name=doc.name, source=str(NOISY))
    nodes, choices, *rows = fig.axes
    limits = list(d["sides"]["plus"])  # X, X_s, X_t, sigma and acceleration_compatibility's
    assert sorted(limits) == ["X", "X_s", "X_ss", "X_t", "X_ts", "X_tt", "sigma"]
    assert len(rows) == 2 * len(limits)  # a fit and a scan each
    fits, scans = rows[0::2], rows[1::2]
    assert [ax.get_title(loc="left").split(":")[0] for ax in fits] == limits
    for ax, name in zip(fits, limits, strict=True):
        lines = ax.get_lines()
        s0 = [line for line in lines if line.get_linestyle() == "--" and line.get_color() == "black"]
        assert s0 and s0[0].get_xdata()[0] == d["s0"]  # the discontinuity
        for side in ("minus", "plus"):
            e = d["sides"][side][name]
            curve = np.asarray(e["curve"])
            found = [line for line in lines if np.array_equal(line.get_xdata(), e["curve_s"])]
            assert len(found) == curve.shape[1]  # one fitted curve per component
            np.testing.assert_array_equal(found[0].get_ydata(), curve[:, 0])
            windows = [p for p in ax.patches if np.isclose(p.get_x(), min(e["window_s"]))]
            assert windows and np.isclose(windows[0].get_width(), np.ptp(e["window_s"]))
    for ax, name in zip(scans, limits, strict=True):
        assert ax.get_yscale() == "log" and ax.get_xscale() == "symlog"
        assert [float(t) for t in ax.get_xticks()] == [
            float(g) for g in d["sides"]["plus"][name]["scan"]["gap"]
        ]
        e = d["sides"]["minus"][name]
        chosen = np.linalg.norm(np.asarray(e["scan"]["chosen"]) - np.asarray(e["value"]), axis=1)
        drawn_chosen = ax.get_lines()[0].get_ydata()
        finite = np.isfinite(chosen)
        assert finite.sum() >= 3 and not np.isfinite(drawn_chosen[~finite]).any()  # no fit: a gap
        np.testing.assert_allclose(drawn_chosen[finite], np.maximum(chosen[finite], np.nanmin(drawn_chosen)))
    table = choices.texts[0].get_text()
    assert "X_s    minus" in table and f"s0 = {d['s0']:.6g}" in table
    assert nodes.get_aspect() == 1.0
    assert any("every limit settled" in t.get_text() for t in fig.subfigs[1].texts)
    data = plot.image(fig, "png")
    width, height = _png_size(data)
    assert (width, height) == tuple(round(v) for v in fig.get_size_inches() * plot.DPI)
    assert _pixels(data).var() > 0.005


@pytest.mark.slow
def test_frame_figure_has_units_on_its_axes(noisy_frame):
    """The document's units on the fit panels' axes (a dimensionless X_s gets none); opened as a PNG."""
    from PIL import Image

    from jumpcheck.units import table

    doc, d = noisy_frame
    fig = plot.frame_figure(d, name=doc.name, units=table("cgs", "string"))
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert {"X (cm)", "X_t (cm/s)", "sigma (dyn)", "X_s"} <= set(labels)
    assert "s (cm)" in [ax.get_xlabel() for ax in fig.axes]
    assert "X" in [ax.get_ylabel() for ax in plot.frame_figure(d).axes]  # none given: none shown
    with Image.open(io.BytesIO(plot.image(fig, "png"))) as img:
        assert img.size == tuple(round(v) for v in fig.get_size_inches() * plot.DPI)
        assert np.asarray(img.convert("L")).std() > 10


def test_frame_figure_shows_the_extractions_messages(noisy_frame):
    _, d = noisy_frame
    said = "minus X: no plateau in 30 of 120 frames (90-119): the limit still changes with the gap"
    fig = plot.frame_figure({**d, "messages": [said]})
    text = " ".join(t.get_text() for t in fig.subfigs[1].texts).replace("\n", " ")
    assert f"extraction: {said}" in text


def test_frame_on_the_command_line(tmp_path):
    out = tmp_path / "frame.png"
    result = invoke("plot", NOISY, "--frame", "-1", "-o", out)
    assert result.exit_code == 0, result.output
    assert result.stderr == ""  # no diagnostics: every limit settled
    width, height = _png_size(out.read_bytes())
    assert width == 900 and height > 1000  # the nodes and four rows of limits


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([NOISY, "--frame", "999"], f"{NOISY}: --frame: frame 999 is outside the record (frames 0 to 40)"),
        (
            [BAD, "--frame", "0"],
            f"{BAD}: --frame: a frame is drawn from a field document (kind 'fields'), "
            "this is kind 'jump': plot it without --frame",
        ),
        (
            [NOISY, BAD, "--frame", "0"],
            "--frame: draws one frame of one field document: give one file, without --summary",
        ),
    ],
)
def test_bad_frames_are_one_line(tmp_path, args, message):
    out = tmp_path / "frame.png"
    result = invoke("plot", *args, "-o", out)
    assert (result.exit_code, result.stderr) == (2, message + "\n")
    assert not out.exists()


# --- the summary figure ----------------------------------------------------------------------


def test_summary_of_a_batch(tmp_path):
    broken = tmp_path / "broken.json"
    broken.write_text('{"jumpcheck": 1')
    out = tmp_path / "summary.png"
    result = invoke("plot", CAYLEY, BAD, broken, "-o", out)
    assert result.exit_code == 2  # an unreadable file: listed in the figure, and said on stderr
    assert result.stderr.startswith(f"{broken}: ")
    from jumpcheck.batch import check_batch

    report = check_batch([CAYLEY, BAD, broken], make_options())
    fig = plot.summary_figure(report)
    (ax,) = fig.axes
    assert ax.get_xscale() == "log"
    # named within the folder they share, which the title gives
    assert [t.get_text().split()[0] for t in ax.get_yticklabels()] == [CAYLEY.name, BAD.name]
    assert fig.texts == [] and fig.subfigs[0]._suptitle.get_text().endswith(f" in {SAMPLE_DIR}/")
    assert [t.get_text().split()[1] for t in ax.get_yticklabels()] == ["pass", "fail"]
    assert [line for line in ax.get_lines() if list(line.get_xdata()) == [1.0, 1.0]]  # the tolerance
    red = [line for line in ax.get_lines() if line.get_color() == "red"]
    assert len(red) == 1 and set(red[0].get_ydata()) == {1}  # the failing checks of the second file
    bad = report.cases[1]
    expected = sorted(c.max_scaled_residual / c.rtol for c in bad.checks if c.status == "fail")
    np.testing.assert_allclose(sorted(red[0].get_xdata()), expected)
    worst = max((c for c in bad.checks if c.status == "fail"), key=lambda c: c.max_scaled_residual / c.rtol)
    assert [t.get_text() for t in ax.texts] == [worst.id]  # the worst failing check is named
    notes = " ".join(t.get_text() for t in fig.subfigs[1].texts).replace("\n", " ")
    assert f"unreadable: {broken}: " in notes
    data = out.read_bytes()
    assert _png_size(data) == tuple(round(v) for v in fig.get_size_inches() * plot.DPI)
    assert _pixels(data).var() > 0.002


def test_a_directory_or_summary_flag_draws_the_summary(tmp_path):
    folder = tmp_path / "runs"
    folder.mkdir()
    for name in ("a.json", "b.json"):
        (folder / name).write_text(CAYLEY.read_text())
    out = tmp_path / "dir.png"
    assert invoke("plot", folder, "-o", out).exit_code == 0
    one = tmp_path / "one.png"
    assert invoke("plot", CAYLEY, "--summary", "-o", one).exit_code == 0
    (w1, h1), (w2, h2) = _png_size(one.read_bytes()), _png_size(out.read_bytes())
    assert w1 == w2 == 900 and h2 - h1 == 24  # one row (0.24 inch) more
    assert h1 < 400  # a summary's row, not a case's panels


@pytest.mark.parametrize("name", ["sheet-tip-peel.json", "sheet-tip-trouser.json", "sheet-tip-knife.npz"])
def test_a_sheet_tip_is_drawn_with_its_own_agent(tmp_path, name):
    """A tip's agents are tip, arm:NAME and contour-mean: the figure takes the case's, never a
    two-sided body's "mean" (which a tip rejects)."""
    out = tmp_path / "tip.png"
    result = invoke("plot", SAMPLE_DIR / name, "-o", out)
    assert result.exit_code == 0, result.output
    assert _pixels(out.read_bytes()).var() > 0.005
    case, context = drawn(SAMPLE_DIR / name)
    assert case.agent in ("tip", "contour-mean") or case.agent.startswith("arm:")
    assert context.scales["G"].shape == (case.n_samples,)
