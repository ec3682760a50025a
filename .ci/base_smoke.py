"""The base install's smoke job (.ci/run): ``pip install .`` alone, then the README's library and
command-line examples.

Run with the base venv's Python from the repository root: ``python .ci/base_smoke.py``. It
copies ``samples/`` into a temporary folder and works there, so that the installed package
(not the checkout) is what runs. Every documented call must work, or fail with exit 2 (or a
JumpcheckError) in one line that names its extra (``pip install "jumpcheck[models]"``);
nothing may be an internal error or a traceback. Exit 1 with the list of what went wrong.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXTRAS = ("sympy", "dask", "distributed", "h5py", "zarr", "mujoco", "matplotlib", "xarray")
failures: list[str] = []
done = 0


def expect(condition: bool, what: str) -> None:
    global done
    done += 1
    if not condition:
        failures.append(what)
        print(f"FAIL {what}", flush=True)


def one_line_naming(text: str, extra: str) -> bool:
    lines = text.strip().splitlines()
    return (
        len(lines) == 1
        and f'pip install "jumpcheck[{extra}]"' in lines[0]
        and "internal error" not in lines[0]
        and "Traceback" not in text
    )


def library() -> None:
    """The README's Library section, on the samples."""
    import jumpcheck
    from jumpcheck.errors import JumpcheckError
    from jumpcheck.testing import assert_jump_conditions

    doc = jumpcheck.load("samples/string-cayley.json")  # validated document
    report = jumpcheck.check(doc, rtol=1e-8)  # or a path, or a dict
    case = report.cases[0]
    expect(case.check("momentum").status.value == "pass" and report.passed, "check(load(...)) passes")
    expect(isinstance(case.supplies["E"].mean, float), "case.supplies['E'].mean is a number")
    expect(report.to_dict()["passed"] is True, "report.to_dict()")
    assert_jump_conditions("samples/string-lariat.json", rtol=1e-6)

    report = jumpcheck.check_many(["samples/", "extra/*.npz"], jobs=2, rtol=1e-6)
    expect(report.exit_code == 2, f"check_many exit code {report.exit_code}")  # extra/*.npz names no file
    expect([e.source for e in report.errors] == ["extra/*.npz"], "check_many's errors")
    expect(
        len(report.cases)
        == len(list(Path("samples").glob("*.json"))) + len(list(Path("samples").glob("*.npz"))),
        "check_many checks every sample",
    )

    tree = json.loads(Path("samples/string-cayley.json").read_text())  # a document held in memory
    expect(jumpcheck.check(tree).passed, "check(dict)")
    result = jumpcheck.extract("samples/fields-string-fold.npz", {"window": 20, "gap": 4, "frames": "10:"})
    expect(
        result.info["frames"]["used"] > 0 and "uncertainty" in result.tree["plus"],
        "extract(fields, settings)",
    )
    expect(
        jumpcheck.check("samples/fields-string-fold.npz", extraction={"window": 20}).cases[0].extraction
        is not None,
        "check(fields, extraction=...)",
    )

    for label, call, extra in [
        (
            "check(model=...)",
            lambda: jumpcheck.check("samples/string-cayley.json", model="extensible-string"),
            "models",
        ),
        (
            "extract(model=...)",
            lambda: jumpcheck.extract("samples/fields-string-fold.npz", model="string"),
            "models",
        ),
        ("check_many(model=...)", lambda: jumpcheck.check_many(["samples/"], model="string"), "models"),
        (
            "lagrangian.load_model",
            lambda: __import__("jumpcheck.lagrangian").lagrangian.load_model("string"),
            "models",
        ),
        ("check_record", lambda: jumpcheck.check_record("run.zarr"), "dask"),
        (
            "check_many(client=...)",
            lambda: jumpcheck.check_many(["samples/"], client="tcp://127.0.0.1:1"),
            "dask",
        ),
        ("check(.h5)", lambda: jumpcheck.check("run.h5"), "hdf5"),
    ]:
        try:
            call()
            expect(False, f"{label} works without its extra?")
        except JumpcheckError as err:
            expect(one_line_naming(str(err), extra), f"{label}: {err}")
    leaked = sorted(m for m in EXTRAS if m in sys.modules)
    expect(not leaked, f"extras imported: {leaked}")


def cli(jumpcheck: str) -> None:
    """The README's and --help's command-line examples."""

    def run(*args: str, code: int) -> subprocess.CompletedProcess:
        out = subprocess.run([jumpcheck, *args], capture_output=True, text=True, timeout=300)
        expect(
            out.returncode == code,
            f"jumpcheck {' '.join(args)}: exit {out.returncode}, not {code}: {out.stderr.strip()[:300]}",
        )
        expect(
            "Traceback" not in out.stderr and "internal error" not in out.stderr,
            f"jumpcheck {' '.join(args)}: {out.stderr.strip()[:300]}",
        )
        return out

    out = run("validate", "samples/string-cayley.json", code=0)
    expect("string-cayley.json — Cayley's chain from a heap" in out.stdout, "the Quick start's report")
    run("validate", "samples/", "--format", "json", "-o", "report.json", code=1)  # the bad-* samples fail
    expect(json.loads(Path("report.json").read_text())["tool"] == "jumpcheck", "validate -o report.json")
    run(
        "validate",
        "samples/string-lariat-tension.npz",
        "--skip",
        "mass",
        "--per-sample",
        "--boost",
        "10,0,0",
        code=0,
    )
    run("validate", "samples/", "-j", "2", "--quiet", "--format", "junit", "-o", "jumpcheck.xml", code=1)
    run("extract", "samples/fields-string-fold.npz", "-o", "jumps.npz", code=0)
    run("validate", "jumps.npz", code=0)
    run("equations", "elastica", code=0)
    run("sample", "--list", code=0)
    run("sample", "string-cayley", "-o", "cayley.json", code=0)
    run("schema", "-o", "jump.schema.json", code=0)
    run("schema", "--kind", "fields", code=0)
    for args, extra in [
        (("equations", "--model", "extensible-string"), "models"),
        (("schema", "--model", "extensible-string"), "models"),
        (("validate", "--model", "string", "samples/string-cayley.json"), "models"),
        (("extract", "--model", "string", "samples/fields-string-fold.npz", "-o", "x.npz"), "models"),
        (("plot", "samples/string-bad-compatibility.json", "-o", "bad.png"), "plot"),
        (("validate", "samples/", "--scheduler", "tcp://127.0.0.1:8786"), "dask"),
        (("validate", "run.h5"), "hdf5"),
        (("record", "mujoco", "model.xml", "states.npz", "--bodies", "link*"), "mujoco"),
    ]:
        out = run(*args, code=2)
        expect(one_line_naming(out.stderr, extra), f"jumpcheck {' '.join(args)}: {out.stderr.strip()[:300]}")


def installed() -> None:
    """What the wheel ships besides the modules: the PEP 561 marker, from the installed package."""
    from importlib.resources import files

    package = files("jumpcheck")
    expect(package.joinpath("py.typed").is_file(), "the installed package ships py.typed")
    checkout = Path(str(package)).resolve() == (ROOT / "jumpcheck").resolve()
    expect(not checkout, f"jumpcheck is imported from the checkout, not the install: {package}")


def main() -> int:
    present = [m for m in EXTRAS if importlib.util.find_spec(m) is not None]
    if present:
        print(f"base_smoke: not a base install, these extras are installed: {', '.join(present)}")
        return 1
    jumpcheck = shutil.which("jumpcheck", path=os.path.dirname(sys.executable))
    if jumpcheck is None:
        print("base_smoke: no jumpcheck command beside this Python")
        return 1
    with tempfile.TemporaryDirectory() as work:
        shutil.copytree(ROOT / "samples", Path(work) / "samples")
        os.chdir(work)
        Path("run.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(64))  # HDF5 by its name and its bytes
        library()
        cli(jumpcheck)
        installed()
    if failures:
        print(f"base_smoke: {len(failures)} of {done} expectations failed")
        return 1
    print(f"base_smoke: the base install runs the README's examples ({done} expectations)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
