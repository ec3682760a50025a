"""The base install (``pip install jumpcheck``, no extras), as a subprocess in which importing an
extra fails: every documented call works, or fails in one line naming its extra (issue 24).

``.ci/run`` also runs the README's examples in a fresh venv with ``pip install .`` alone
(``.ci/base_smoke.py``); this test sees the same from inside the suite, where the extras are
installed but refused at import.
"""

from __future__ import annotations

import json
import subprocess
import sys

from tests.helpers import ROOT

#: the optional dependencies (and what they pull in) that the base install does not have
EXTRAS = (
    "sympy",
    "dask",
    "distributed",
    "h5py",
    "zarr",
    "mujoco",
    "matplotlib",
    "xarray",
    "h5netcdf",
    "elastica",
    "numcodecs",
)

#: installed first in the subprocess: a finder that refuses every module of an extra
BLOCK = f"""
import sys

class RefuseExtras:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in {EXTRAS!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}} (refused by the test)", name=name)
        return None

sys.meta_path.insert(0, RefuseExtras())
"""

LIBRARY = (
    BLOCK
    + """
import json
import jumpcheck
from jumpcheck.errors import JumpcheckError

out = {}

def attempt(label, call):
    try:
        result = call()
        out[label] = ["ok", type(result).__name__]
    except JumpcheckError as err:
        out[label] = ["JumpcheckError", str(err), isinstance(err, ImportError)]
    except BaseException as err:
        out[label] = [type(err).__name__, str(err)]

attempt("check", lambda: jumpcheck.check("samples/string-cayley.json").passed)
attempt("check_many", lambda: jumpcheck.check_many(["samples/string-cayley.json", "samples/string-fold.npz"],
                                                    jobs=1).exit_code)
attempt("extract", lambda: jumpcheck.extract("samples/fields-string-fold.npz").tree["body"])
attempt("check fields", lambda: jumpcheck.check("samples/fields-string-fold.npz").passed)
attempt("load", lambda: jumpcheck.load("samples/string-fold.npz").body)
attempt("check model", lambda: jumpcheck.check("samples/string-cayley.json", model="string"))
attempt("check_many model", lambda: jumpcheck.check_many(["samples/string-cayley.json"], model="string"))
attempt("extract model", lambda: jumpcheck.extract("samples/fields-string-fold.npz", model="string"))
attempt("model document", lambda: jumpcheck.check({"jumpcheck": 1, "kind": "jump", "body": "model",
                                                   "model": "extensible-string"}))
import jumpcheck.lagrangian as lagrangian
attempt("load_model", lambda: lagrangian.load_model("string"))
attempt("equations_text", lambda: lagrangian.equations_text)
attempt("check_record", lambda: jumpcheck.check_record("run.zarr"))
attempt("check_many client", lambda: jumpcheck.check_many(["samples/string-cayley.json"],
                                                           client="tcp://127.0.0.1:1"))
attempt("hdf5", lambda: jumpcheck.check(sys.argv[1]))
from jumpcheck.testing import assert_jump_conditions
attempt("assert_jump_conditions", lambda: assert_jump_conditions("samples/string-cayley.json"))
out["imported"] = sorted(m for m in EXTRAS if m in sys.modules)
print(json.dumps(out))
""".replace("EXTRAS", repr(EXTRAS))
)

COMMANDS = [
    ["validate", "samples/string-cayley.json"],
    ["validate", "samples/fields-string-fold.npz", "--format", "json"],
    ["validate", "--model", "string", "samples/string-cayley.json"],
    ["validate", "--model", "MODEL_FILE", "samples/string-cayley.json"],
    ["validate", "MODEL_DOCUMENT"],
    ["extract", "--model", "extensible-string", "samples/fields-string-fold.npz"],
    ["extract", "samples/fields-string-fold.npz", "-o", "-"],
    ["equations", "--model", "string"],
    ["equations", "string"],
    ["schema", "--model", "string"],
    ["schema", "--kind", "fields"],
    ["sample", "string-cayley"],
    ["validate", "samples/string-cayley.json", "--scheduler", "tcp://127.0.0.1:1"],
    ["plot", "samples/string-cayley.json", "-o", "OUT.png"],
    ["record", "mujoco", "m.xml", "s.npz", "--bodies", "link*"],
    ["validate", "run.h5"],
]

CLI = (
    BLOCK
    + """
import json
from click.testing import CliRunner
from jumpcheck.cli import main

results = []
for args in json.loads(sys.argv[1]):
    result = CliRunner().invoke(main, args)
    error = repr(result.exception) if result.exception and not isinstance(result.exception, SystemExit) else ""
    results.append([result.exit_code, len(result.stdout), result.stderr, error])
results.append(sorted(m for m in EXTRAS if m in sys.modules))
print(json.dumps(results))
""".replace("EXTRAS", repr(EXTRAS))
)


def _run(code: str, *args: str) -> object:
    out = subprocess.run(
        [sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True, timeout=120, check=True
    )
    return json.loads(out.stdout)


MODELS = 'models need sympy: pip install "jumpcheck[models]"'


def _h5(tmp_path):
    """A file that is HDF5 by its suffix and its first bytes."""
    path = tmp_path / "run.h5"
    path.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(64))
    return path


def test_the_library_without_extras(tmp_path):
    h5 = _h5(tmp_path)
    out = _run(LIBRARY, str(h5))
    assert out.pop("imported") == []
    assert out.pop("check") == ["ok", "bool"]
    assert out.pop("check_many") == ["ok", "int"]
    assert out.pop("extract") == ["ok", "str"]
    assert out.pop("check fields") == ["ok", "bool"]
    assert out.pop("load") == ["ok", "str"]
    assert out.pop("assert_jump_conditions") == ["ok", "Report"]
    assert out.pop("check_record") == [
        "JumpcheckError",
        'check_record needs dask: pip install "jumpcheck[dask]"',
        True,
    ]
    assert out.pop("check_many client") == [
        "JumpcheckError",
        'scheduler: a scheduler needs dask.distributed: pip install "jumpcheck[dask]"',
        True,
    ]
    assert out.pop("hdf5") == [
        "JumpcheckError",
        f'{h5}: reading hdf5 needs h5py: pip install "jumpcheck[hdf5]"',
        False,
    ]
    # everything of a model: one line naming the extra, an ImportError as well
    for label in ("check model", "check_many model", "extract model", "load_model", "equations_text"):
        assert out.pop(label) == ["JumpcheckError", MODELS, True], label
    assert out.pop("model document") == ["JumpcheckError", f"<document>: {MODELS}", True]
    assert out == {}


def test_the_command_line_without_extras(tmp_path):
    model_file = tmp_path / "rod.py"
    model_file.write_text("from jumpcheck.lagrangian import Model\nmodel = Model('rod')\n")
    document = tmp_path / "model.json"
    document.write_text(json.dumps({"jumpcheck": 1, "kind": "jump", "body": "model", "model": "string"}))
    h5 = _h5(tmp_path)
    names = {
        "run.h5": str(h5),
        "MODEL_FILE": str(model_file),
        "MODEL_DOCUMENT": str(document),
        "OUT.png": str(tmp_path / "o.png"),
    }
    commands = [[names.get(a, a) for a in args] for args in COMMANDS]
    *results, imported = _run(CLI, json.dumps(commands))
    assert imported == []
    by_command = {" ".join(args): r for args, r in zip(COMMANDS, results, strict=True)}
    for args, (code, _, stderr, error) in by_command.items():
        assert error == "", (args, error)  # nothing escapes as an exception
        assert code in (0, 1, 2) and (code != 2 or stderr.count("\n") == 1), (args, code, stderr)
    assert by_command["validate samples/string-cayley.json"][:3:2] == [0, ""]
    assert by_command["validate samples/fields-string-fold.npz --format json"][0] == 0
    assert by_command["extract samples/fields-string-fold.npz -o -"][0] == 0
    for ok in ("equations string", "schema --kind fields", "sample string-cayley"):
        assert by_command[ok][0] == 0 and by_command[ok][1] > 100, ok
    for needs_models in (
        "validate --model string samples/string-cayley.json",
        "validate --model MODEL_FILE samples/string-cayley.json",
        "extract --model extensible-string samples/fields-string-fold.npz",
        "equations --model string",
        "schema --model string",
    ):
        assert by_command[needs_models][::2] == [2, MODELS + "\n"], needs_models
    assert by_command["validate MODEL_DOCUMENT"][::2] == [2, f"{document}: {MODELS}\n"]
    assert by_command["validate samples/string-cayley.json --scheduler tcp://127.0.0.1:1"][::2] == [
        2,
        'scheduler: a scheduler needs dask.distributed: pip install "jumpcheck[dask]"\n',
    ]
    assert by_command["plot samples/string-cayley.json -o OUT.png"][::2] == [
        2,
        'jumpcheck plot needs matplotlib: pip install "jumpcheck[plot]"\n',
    ]
    assert by_command["record mujoco m.xml s.npz --bodies link*"][::2] == [
        2,
        'jumpcheck: the MuJoCo recorder needs mujoco: pip install "jumpcheck[mujoco]"\n',
    ]
    assert by_command["validate run.h5"][::2] == [
        2,
        f'{h5}: reading hdf5 needs h5py: pip install "jumpcheck[hdf5]"\n',
    ]


def test_ci_runs_the_base_install_smoke_job():
    """.ci/run installs the project alone in a venv of its own and runs .ci/base_smoke.py there,
    before the README's test command (its last line: the script's status is that command's)."""
    run = (ROOT / ".ci" / "run").read_text().splitlines()
    assert '    "$base/bin/python" -m pip install --quiet .' in run
    assert '    "$base/bin/python" .ci/base_smoke.py' in run
    assert run.index("base_smoke") < len(run) - 1
    assert run[-1] == 'python -m pip install ".[test]" && python -m pytest'
    assert "set -euo pipefail" in run[:5]
    assert (ROOT / ".ci" / "base_smoke.py").is_file()
