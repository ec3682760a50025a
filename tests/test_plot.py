"""jumpcheck plot: a PNG that shows the supplies and the scaled residuals against rtol."""

from __future__ import annotations

import struct
import sys

import numpy as np
from click.testing import CliRunner

from jumpcheck.api import make_options
from jumpcheck.batch import check_file
from jumpcheck.cli import main
from jumpcheck.render import plot

from .conftest import ROOT
from .conftest import SAMPLES as SAMPLE_DIR

BAD = SAMPLE_DIR / "string-bad-compatibility.json"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_SIGNATURE and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_plot_writes_a_png_that_is_not_blank(tmp_path):
    import matplotlib.image

    out = tmp_path / "bad.png"
    result = invoke("plot", BAD, "-o", out)
    assert result.exit_code == 0, result.output  # the figure was written (the case itself fails)
    data = out.read_bytes()
    assert _png_size(data) == (round(plot.FIGSIZE[0] * plot.DPI), round(plot.FIGSIZE[1] * plot.DPI))
    pixels = matplotlib.image.imread(out)
    assert pixels.shape[:2] == (round(plot.FIGSIZE[1] * plot.DPI), round(plot.FIGSIZE[0] * plot.DPI))
    assert pixels[..., :3].var() > 0.005  # lines and text, not a blank canvas
    assert (pixels[..., :3] < 0.5).mean() > 0.005  # some dark ink
    assert "matplotlib.pyplot" not in sys.modules  # the library does not touch pyplot's state


def test_figure_content():
    case = check_file(str(BAD), make_options(per_sample=True))
    fig = plot.figure(case)
    forces, powers, residuals = fig.axes[:3]
    assert residuals.get_yscale() == "log"
    lines = {line.get_label(): line for line in residuals.get_lines()}
    for c in case.checks:
        if c.values is None:
            assert not any(label.startswith(c.id) for label in lines)
            continue
        drawn = lines[f"{c.id} ({c.status})"]
        np.testing.assert_array_equal(drawn.get_xdata(), case.coordinate[1])
        np.testing.assert_array_equal(drawn.get_ydata(), np.maximum(c.values, plot.FLOOR))
    tolerance = lines["rtol = 1e-09"]
    assert set(tolerance.get_ydata()) == {1e-9}
    failing = [c for c in case.checks if c.status == "fail"]
    assert {c.id for c in failing} == {"velocity_compatibility", "momentum"}
    assert min(c.values[c.worst_sample] for c in failing) > 1e-9  # above the line, as drawn
    p_lines = {line.get_label(): line for line in forces.get_lines()}
    np.testing.assert_array_equal(p_lines["P_y"].get_ydata(), case.supplies["P"].values[:, 1])
    assert {"E", "W", "D", "G"} <= {line.get_label() for line in powers.get_lines()}
    assert "mass n/a" in residuals.get_legend().get_title().get_text()
    assert residuals.get_xlabel() == "t"


def test_without_a_coordinate_the_axis_is_the_sample_index(tmp_path):
    import json

    from .conftest import string_tree

    path = tmp_path / "no-t.json"
    path.write_text(json.dumps(string_tree()))
    case = check_file(str(path), make_options(per_sample=True))
    assert plot.figure(case).axes[2].get_xlabel() == "sample"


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
    out = tmp_path / "bad.png"
    result = invoke("plot", BAD, "-o", out)
    assert result.exit_code == 2
    assert result.stderr == 'jumpcheck plot needs matplotlib: pip install "jumpcheck[plot]"\n'
    assert "Traceback" not in result.output and not out.exists()


def test_matplotlib_is_in_the_plot_and_test_extras():
    import tomllib

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert "matplotlib>=3.7" in extras["plot"] and "matplotlib>=3.7" in extras["test"]


def test_png_is_reproducible():
    """The README's figure can be regenerated without a spurious change."""
    case = check_file(str(BAD), make_options(per_sample=True))
    assert plot.figure_bytes(case, "png") == plot.figure_bytes(case, "png")
