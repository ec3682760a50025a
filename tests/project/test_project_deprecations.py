"""Renamed import paths keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.helpers import ROOT


def _warned(statement: str, same: str, message: str) -> str:
    """Run ``statement`` and assert ``same`` in a fresh interpreter: with ``-W error`` the old
    path must warn (an error there) with ``message``; with the default filter it passes. The
    latter's standard error."""
    code = f"{statement}\nassert {same}, 'not the same object'\n"
    strict = subprocess.run(
        [sys.executable, "-W", "error::DeprecationWarning", "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert strict.returncode == 1
    assert message in strict.stderr
    lenient = subprocess.run(
        [sys.executable, "-W", "default", "-c", code], cwd=ROOT, capture_output=True, text=True
    )
    assert lenient.returncode == 0, lenient.stderr
    return lenient.stderr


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
    stderr = _warned(statement, same, "jumpcheck.models is renamed jumpcheck.formats")
    assert stderr.count("DeprecationWarning") == 1  # nothing else on the old path warns


def test_the_package_itself_never_imports_an_old_path():
    code = "import warnings; warnings.simplefilter('error', DeprecationWarning)\n" + "\n".join(
        f"import {m}"
        for m in (
            "jumpcheck",
            "jumpcheck.documents",
            "jumpcheck.engine",
            "jumpcheck.schema",
            "jumpcheck.commands",
            "jumpcheck.extraction",
            "jumpcheck.lagrangian.document",
        )
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize(
    ("statement", "same", "old_modules"),
    [
        (
            "import jumpcheck.extract as old; import jumpcheck.extraction as new",
            "old.Settings is new.Settings and old.diagnose is new.diagnose",
            1,
        ),
        (
            "from jumpcheck.extract import Settings as old; from jumpcheck.extraction import Settings as new",
            "old is new",
            1,
        ),
        (
            "import jumpcheck.extract._extract as old; import jumpcheck.extraction._extract as new",
            "old is new",
            2,  # jumpcheck.extract, then jumpcheck.extract._extract
        ),
        (
            "from jumpcheck.extract.tip import tip_from_fields as old\n"
            "from jumpcheck.extraction.tip import tip_from_fields as new",
            "old is new",
            2,
        ),
    ],
)
def test_old_extract_path_warns_and_gives_the_same_objects(statement, same, old_modules):
    stderr = _warned(statement, same, "jumpcheck.extract is renamed jumpcheck.extraction")
    # one warning per old module imported, each naming the importing line (not importlib's)
    assert stderr.count("<string>:1: DeprecationWarning") == old_modules, stderr
    assert stderr.count("DeprecationWarning") == old_modules, stderr


def test_the_old_extract_package_still_extracts_and_keeps_its_modules_whole():
    code = """
import warnings
warnings.simplefilter("ignore", DeprecationWarning)
import jumpcheck, jumpcheck.extract as old, jumpcheck.extraction._extract as real
from jumpcheck.exact.fields import Fold, sample
fields = sample(Fold(), 60, frames=25)
assert old(fields, {"window": 14}).frames.size == jumpcheck.extract(fields, {"window": 14}).frames.size
from jumpcheck.extract import extract
import jumpcheck.api
assert extract is jumpcheck.api.extract
# (importing the old path binds jumpcheck.extract to the old package, which calls the function)
assert jumpcheck.extract is old
assert real.__spec__.name == "jumpcheck.extraction._extract", real.__spec__
import jumpcheck.extract._extract
assert real.__spec__.name == "jumpcheck.extraction._extract", real.__spec__
"""
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_jumpcheck_extract_is_a_plain_function_until_the_old_path_is_imported():
    code = """
import types, jumpcheck
assert isinstance(jumpcheck.extract, types.FunctionType), jumpcheck.extract
import jumpcheck.api
assert jumpcheck.extract is jumpcheck.api.extract
assert "extract" in dir(jumpcheck) and "extraction" not in jumpcheck.__all__
"""
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", code], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr


def test_the_lagrangian_derive_function_survives_its_modules_import():
    """``jumpcheck.lagrangian.derive`` is the function, whatever has been imported: the module
    that defines it is ``jumpcheck.lagrangian.derivation`` (importing a submodule named
    ``derive`` used to bind the module over the function on the package)."""
    code = """
import types
import jumpcheck.lagrangian as lagrangian
import jumpcheck.lagrangian.body, jumpcheck.lagrangian.derivation
from jumpcheck.lagrangian import derive
assert not isinstance(derive, types.ModuleType), derive
assert lagrangian.derive is jumpcheck.lagrangian.derivation.derive
"""
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", code], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr


def test_the_old_derive_module_path_warns_and_stays_callable():
    code = """
import warnings
from jumpcheck.lagrangian.derivation import derive, Derivation
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    from jumpcheck.lagrangian.derive import derive as old, Derivation as old_class
assert [w.category for w in caught] == [DeprecationWarning], caught
assert "jumpcheck.lagrangian.derive is renamed jumpcheck.lagrangian.derivation" in str(caught[0].message)
assert old is derive and old_class is Derivation
import jumpcheck.lagrangian as lagrangian
# the old module binds itself on the package, and it calls the function
model = lagrangian.load_model("string")
assert isinstance(lagrangian.derive(model), Derivation)
"""
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
