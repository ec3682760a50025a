"""-o FILE is written atomically: a failure half-way leaves no partial file, and an
existing report untouched."""

from __future__ import annotations

import errno
import json
import os
import stat

import pytest
from click.testing import CliRunner

from jumpcheck.cli import main
from jumpcheck.render.csv import CsvRenderer
from jumpcheck.writers import atomic_open, atomic_write
from tests.helpers import SAMPLES as SAMPLE_DIR

OLD = "the previous report\n"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture
def previous(tmp_path):
    path = tmp_path / "report.csv"
    path.write_text(OLD)
    return path


def _disk_fills_after_first_rows(monkeypatch):
    """The CSV renderer writes some rows, then the disk is full."""
    original = CsvRenderer.write

    def write(self, report, stream, options):
        class Full:
            written = 0

            def write(self, text):
                if Full.written > 2000:
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
                Full.written += len(text)
                return stream.write(text)

        original(self, report, Full(), options)

    monkeypatch.setattr(CsvRenderer, "write", write)


def test_failure_mid_render_leaves_the_old_file(tmp_path, previous, monkeypatch):
    _disk_fills_after_first_rows(monkeypatch)
    result = invoke("validate", SAMPLE_DIR, "--format", "csv", "-o", previous)
    assert result.exit_code == 2
    assert result.stderr.strip() == f"{previous}: cannot write: {os.strerror(errno.ENOSPC)}"
    assert "Traceback" not in result.output
    assert previous.read_text() == OLD
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.csv"]  # no temporary left


def test_failure_mid_render_creates_nothing(tmp_path, monkeypatch):
    _disk_fills_after_first_rows(monkeypatch)
    target = tmp_path / "new.csv"
    assert invoke("validate", SAMPLE_DIR, "--format", "csv", "-o", target).exit_code == 2
    assert list(tmp_path.iterdir()) == []


def test_any_exception_inside_atomic_open_removes_the_temporary(tmp_path, previous):
    def render_half_then_fail():
        with atomic_open(previous) as handle:
            handle.write("half a report")
            assert len(list(tmp_path.iterdir())) == 2  # the target and the temporary beside it
            raise RuntimeError("renderer bug")

    with pytest.raises(RuntimeError, match="renderer bug"):
        render_half_then_fail()
    assert previous.read_text() == OLD
    assert [p.name for p in tmp_path.iterdir()] == ["report.csv"]


def test_successful_write_replaces_and_keeps_normal_permissions(tmp_path, previous):
    result = invoke("validate", SAMPLE_DIR / "string-cayley.json", "--format", "json", "-o", previous)
    assert result.exit_code == 0 and result.stdout == ""
    assert json.loads(previous.read_text())["passed"] is True
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(previous.stat().st_mode) == 0o666 & ~umask
    atomic_write(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"


def test_unwritable_output_is_one_line(tmp_path):
    target = tmp_path / "no" / "such" / "dir" / "r.json"
    result = invoke("validate", SAMPLE_DIR / "string-cayley.json", "-o", target)
    assert result.exit_code == 2
    assert result.stderr.strip() == f"{target}: cannot write: No such file or directory"


def test_output_file_has_no_colour_unless_always(tmp_path):
    out = tmp_path / "r.txt"
    invoke("validate", SAMPLE_DIR / "string-cayley.json", "-o", out)
    assert "\x1b[" not in out.read_text() and "PASS" in out.read_text()
    invoke("validate", SAMPLE_DIR / "string-cayley.json", "-o", out, "--color", "always")
    assert "\x1b[" in out.read_text()
