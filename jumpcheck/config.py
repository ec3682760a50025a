"""Project configuration: a ``[tool.jumpcheck]`` table in ``pyproject.toml``, or ``jumpcheck.toml``.

Discovery (:func:`find`) walks up from a folder (the current directory). In
each folder, ``jumpcheck.toml`` (top-level keys) wins over a
``pyproject.toml`` with a ``[tool.jumpcheck]`` table; a ``pyproject.toml``
without one is passed over. The walk stops after the first folder that holds
``.git`` (the repository root), so settings never leak in from above a
project.

Keys: ``rtol``, ``atol``, ``checks`` (``{id: {rtol, atol}}``), ``skip``,
``only``, ``format``, ``boosts`` (``[[cx, cy, cz], ...]``) and ``expect``
(``{P, E, R}``). Anything else, a wrong type or an unknown check id is a
:class:`~jumpcheck.errors.JumpcheckError` naming the file and the key:
``pyproject.toml: tool.jumpcheck.rtoll: unknown key``.

Where the settings go (see :func:`jumpcheck.api.make_options`): tolerances
and ``expect`` are the configuration layer, below the file's own
``tolerance`` block and ``supplies``, which are below the command line;
``skip``, ``only``, ``format`` and ``boosts`` are used when the command line
does not give them.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import JumpcheckError
from .tolerances import ToleranceLayer

PYPROJECT = "pyproject.toml"
JUMPCHECK_TOML = "jumpcheck.toml"
_KEYS = ("rtol", "atol", "checks", "skip", "only", "format", "boosts", "expect")
_CHECK_KEYS = ("rtol", "atol")
_SUPPLIES = ("P", "E", "R")


@dataclass(frozen=True)
class Config:
    """Validated settings of one configuration file (``None``/empty: not set)."""

    source: str | None = None
    tolerance: ToleranceLayer = field(default_factory=ToleranceLayer)
    skip: tuple[str, ...] | None = None
    only: tuple[str, ...] | None = None
    format: str | None = None
    boosts: tuple[tuple[float, float, float], ...] | None = None
    expect: dict[str, list[float]] = field(default_factory=dict)


def _label(path: Path) -> str:
    """The file as the user would name it: relative to the current directory if below it."""
    try:
        return os.path.relpath(path)
    except ValueError:  # another drive
        return str(path)


def _has_table(path: Path) -> bool:
    tool = _read(path).get("tool")
    return isinstance(tool, dict) and "jumpcheck" in tool


def find(start: str | os.PathLike[str] | None = None) -> Path | None:
    """The configuration file that applies in ``start`` (default: the current directory)."""
    folder = Path(start or Path.cwd()).resolve()
    for candidate in (folder, *folder.parents):
        if (candidate / JUMPCHECK_TOML).is_file():
            return candidate / JUMPCHECK_TOML
        pyproject = candidate / PYPROJECT
        if pyproject.is_file() and _has_table(pyproject):
            return pyproject
        if (candidate / ".git").exists():
            return None
    return None


def _read(path: Path) -> dict[str, Any]:
    label = _label(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise JumpcheckError("no such file", source=label) from None
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=label) from None
    import tomllib  # only when there is a configuration to read

    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise JumpcheckError(f"not UTF-8 text (byte {err.start})", source=label) from None
    except tomllib.TOMLDecodeError as err:
        raise JumpcheckError(f"not valid TOML: {err}", source=label) from None


def load(path: str | os.PathLike[str]) -> Config:
    """Read and validate a configuration file: ``pyproject.toml`` (its
    ``[tool.jumpcheck]`` table, empty if it has none) or any other TOML file
    (top-level keys)."""
    path = Path(path)
    tree = _read(path)
    if path.name == PYPROJECT:
        tool = tree.get("tool")
        table = tool.get("jumpcheck", {}) if isinstance(tool, dict) else {}
        prefix = "tool.jumpcheck."
    else:
        table, prefix = tree, ""
    try:
        return _validate(table, prefix, _label(path))
    except JumpcheckError as err:
        raise err.with_source(_label(path)) from None


def discover(start: str | os.PathLike[str] | None = None) -> Config:
    """The configuration that applies in ``start`` (an empty one if there is none)."""
    path = find(start)
    return load(path) if path is not None else Config()


def _number(value: Any, key: str, *, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise JumpcheckError(f"expected a number, got {_kind(value)}", field=key)
    if not math.isfinite(value):
        raise JumpcheckError("not a finite number", field=key)
    if minimum is not None and value < minimum:
        raise JumpcheckError(f"must be >= {minimum:g}, got {value!r}", field=key)
    return float(value)


def _kind(value: Any) -> str:
    names = {str: "a string", bool: "a boolean", dict: "a table", list: "an array"}
    return names.get(type(value), type(value).__name__)


def _table(value: Any, key: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise JumpcheckError(f"expected a table, got {_kind(value)}", field=key)
    return value


def _check_ids(value: Any, key: str, known: set[str]) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise JumpcheckError(f"expected an array of check ids, got {_kind(value)}", field=key)
    for i, item in enumerate(value):
        if not isinstance(item, str):
            raise JumpcheckError(f"expected a check id, got {_kind(item)}", field=f"{key}[{i}]")
        if item not in known:
            raise JumpcheckError(f"unknown check id {item!r}", field=f"{key}[{i}]")
    return tuple(value)


def _validate(table: dict[str, Any], prefix: str, label: str) -> Config:
    from .api import known_check_ids
    from .render import RENDERERS

    table = _table(table, prefix.rstrip(".") or "(top level)")
    # every body is imported only when check ids need validating
    known = known_check_ids() if {"checks", "skip", "only"} & set(table) else set()
    for key in table:
        if key not in _KEYS:
            raise JumpcheckError("unknown key", field=prefix + key)
    rtol = atol = None
    if "rtol" in table:
        rtol = _number(table["rtol"], prefix + "rtol", minimum=0)
    if "atol" in table:
        atol = _number(table["atol"], prefix + "atol", minimum=0)
    per_check: dict[str, tuple[float | None, float | None]] = {}
    for check_id, entry in _table(table.get("checks", {}), prefix + "checks").items():
        key = f"{prefix}checks.{check_id}"
        if check_id not in known:
            raise JumpcheckError("unknown check id", field=key)
        entry = _table(entry, key)
        for name in entry:
            if name not in _CHECK_KEYS:
                raise JumpcheckError("unknown key", field=f"{key}.{name}")
        per_check[check_id] = tuple(  # type: ignore[assignment]
            _number(entry[k], f"{key}.{k}", minimum=0) if k in entry else None for k in _CHECK_KEYS
        )
    fmt = table.get("format")
    if fmt is not None and (not isinstance(fmt, str) or fmt not in RENDERERS):
        shown = repr(fmt) if isinstance(fmt, str) else _kind(fmt)
        raise JumpcheckError(
            f"unknown format {shown} (one of {', '.join(RENDERERS)})", field=prefix + "format"
        )
    return Config(
        source=label,
        tolerance=ToleranceLayer(rtol, atol, per_check),
        skip=_check_ids(table["skip"], prefix + "skip", known) if "skip" in table else None,
        only=_check_ids(table["only"], prefix + "only", known) if "only" in table else None,
        format=fmt,
        boosts=_boosts(table["boosts"], prefix + "boosts") if "boosts" in table else None,
        expect=_expect(table.get("expect", {}), prefix + "expect"),
    )


def _boosts(value: Any, key: str) -> tuple[tuple[float, float, float], ...]:
    if not isinstance(value, list):
        raise JumpcheckError(f"expected an array of [cx, cy, cz], got {_kind(value)}", field=key)
    out = []
    for i, boost in enumerate(value):
        where = f"{key}[{i}]"
        if not isinstance(boost, list) or len(boost) not in (2, 3):
            raise JumpcheckError("expected [cx, cy, cz] (2 or 3 numbers)", field=where)
        parts = [_number(c, f"{where}[{j}]") for j, c in enumerate(boost)]
        out.append((*parts, 0.0)[:3])
    return tuple(out)  # type: ignore[return-value]


def _expect(value: Any, key: str) -> dict[str, list[float]]:
    out = {}
    for name, item in _table(value, key).items():
        where = f"{key}.{name}"
        if name not in _SUPPLIES:
            raise JumpcheckError("unknown key (expected P, E or R)", field=where)
        items = item if isinstance(item, list) else [item]
        numbers = [_number(x, where) for x in items]
        if name == "E" and len(numbers) != 1:
            raise JumpcheckError("E takes one number", field=where)
        if len(numbers) not in (1, 2, 3):
            raise JumpcheckError("takes 1 (every component), 2 or 3 numbers", field=where)
        out[name] = numbers
    return out


__all__ = ["Config", "discover", "find", "load"]
