"""Load a model: a built-in by name, or a file that was named explicitly.

A model file is trusted code: it is imported only when its path is given
(``--model PATH`` or the project's configuration), never because a document
or a scanned directory names it. A document may name a built-in model only.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys
from functools import cache
from pathlib import Path
from typing import Any

from ..errors import JumpcheckError
from ._extra import require_sympy
from .builtin import BUILTIN


def _the_model(module: Any, source: str) -> Any:
    from .model import Model

    model = getattr(module, "model", None)
    if not isinstance(model, Model):
        found = [v for v in vars(module).values() if isinstance(v, Model)]
        if len(found) != 1:
            raise JumpcheckError(
                "a model file defines one Model, named `model`"
                + (f" (found {len(found)})" if found else " (found none)"),
                source=source,
                field="model",
            )
        model = found[0]
    return model


@cache
def _builtin(name: str) -> Any:
    module = importlib.import_module(f".builtin.{BUILTIN[name]}", __package__)
    model = module.model
    model.source = f"<built-in model {name}>"
    return model


#: models that failed to load, by (path, mtime): a file that fails is not imported again
_FAILED: dict[tuple[str, float], JumpcheckError] = {}


@cache
def _from_file(path: str, mtime: float) -> Any:
    name = f"jumpcheck_model_{abs(hash((path, mtime)))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise JumpcheckError("not a Python file", source=path, field="model")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except JumpcheckError as err:
        raise err.with_source(path) from None
    except SyntaxError as err:
        raise JumpcheckError(f"line {err.lineno}: {err.msg}", source=path, field="model") from None
    except (SystemExit, KeyboardInterrupt) as err:  # never a silent exit: the file is bad input
        line = _line_of(err, path)
        what = f"sys.exit({err.code!r})" if isinstance(err, SystemExit) else "KeyboardInterrupt"
        raise JumpcheckError(
            f"{line}the model file stops jumpcheck on import ({what})", source=path, field="model"
        ) from None
    except Exception as err:  # a model file is user code: any failure is bad input, reported in one line
        line = _line_of(err, path)
        raise JumpcheckError(
            f"{line}the model file fails to import: {type(err).__name__}: {err}", source=path, field="model"
        ) from None
    finally:
        sys.modules.pop(name, None)
    model = _the_model(module, path)
    model.source = path
    return model


def _line_of(err: BaseException, path: str) -> str:
    tb = err.__traceback__
    line = None
    while tb is not None:
        if os.path.abspath(tb.tb_frame.f_code.co_filename) == os.path.abspath(path):
            line = tb.tb_lineno
        tb = tb.tb_next
    return f"line {line}: " if line else ""


def load_model(name_or_path: str | os.PathLike[str]) -> Any:
    """The model named ``string``, ``elastica`` or ``extensible-string``, or the one in a file.

    A path is imported only when it is given here explicitly; a name that is
    neither a built-in model nor an existing ``.py`` file is an error. The
    derivation is checked at load time, so a density with an unknown symbol is
    reported here (``JumpcheckError``, one line).
    """
    text = os.fspath(name_or_path)
    if text in BUILTIN:
        require_sympy()
        model = _builtin(text)
    else:
        path = Path(text)
        if path.suffix != ".py" or not path.is_file():
            names = ", ".join(BUILTIN)
            raise JumpcheckError(
                f"unknown model {text!r}: a built-in model ({names}) or a .py model file", field="model"
            )
        require_sympy()
        key = (str(path.resolve()), path.stat().st_mtime)
        if key in _FAILED:  # a model file that failed is not imported or derived again
            err = _FAILED[key]
            raise JumpcheckError(err.message, source=err.source, field=err.field)
        try:
            return _derived(_file_model(key, text))
        except JumpcheckError as err:
            _FAILED[key] = JumpcheckError(err.message, source=err.source, field=err.field)
            raise
    return _derived(model)


def _file_model(key: tuple[str, float], text: str) -> Any:
    try:
        model = _from_file(*key)
    except JumpcheckError as err:  # named as the user named it
        if err.source == key[0]:
            err.source = text
        raise
    model.source = text
    return model


def _derived(model: Any) -> Any:
    """The model, once its derivation is done (within the bounds of :mod:`.bounds`)."""
    from .bounds import deadline
    from .derivation import derive

    try:
        with deadline("the derivation", model.source, "density"):
            derive(model)
    except JumpcheckError as err:
        raise err.with_source(model.source) from None
    except Exception as err:  # sympy's own errors on a malformed density: bad input, one line
        raise JumpcheckError(
            f"the derivation fails: {type(err).__name__}: {err}", source=model.source, field="density"
        ) from None
    return model


__all__ = [
    "load_model",
]
