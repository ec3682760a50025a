"""Renamed import paths keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.helpers import ROOT


@pytest.mark.parametrize(
    ("statement", "same"),
    [
        ("import jumpcheck.models as old; import jumpcheck.formats as new", "old.validate is new.validate"),
        (
            "from jumpcheck.models.string import DOCUMENT as old; from jumpcheck.formats.string import DOCUMENT as new",
            "old is new",
        ),
        ("import jumpcheck.models.tip as old; import jumpcheck.formats.tip as new", "old is new"),
    ],
)
def test_old_formats_path_warns_and_gives_the_same_objects(statement, same):
    code = f"{statement}\nassert {same}, 'not the same object'\n"
    # -W error: the old path must warn (an error here), and nothing else in it may warn
    strict = subprocess.run(
        [sys.executable, "-W", "error::DeprecationWarning", "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert strict.returncode == 1
    assert "jumpcheck.models is renamed jumpcheck.formats" in strict.stderr
    lenient = subprocess.run(
        [sys.executable, "-W", "default", "-c", code], cwd=ROOT, capture_output=True, text=True
    )
    assert lenient.returncode == 0, lenient.stderr
    assert lenient.stderr.count("DeprecationWarning") == 1


def test_the_package_itself_never_imports_an_old_path():
    code = "import warnings; warnings.simplefilter('error', DeprecationWarning)\n" + "\n".join(
        f"import {m}"
        for m in (
            "jumpcheck",
            "jumpcheck.documents",
            "jumpcheck.engine",
            "jumpcheck.schema",
            "jumpcheck.commands",
            "jumpcheck.extract",
            "jumpcheck.lagrangian.document",
        )
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
