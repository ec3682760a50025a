"""Project configuration: a ``[tool.jumpcheck]`` table in ``pyproject.toml``, or ``jumpcheck.toml``.

Discovery (:func:`find`) walks up from a folder (the current directory). In
each folder, ``jumpcheck.toml`` (top-level keys) wins over a
``pyproject.toml`` with a ``[tool.jumpcheck]`` table; a ``pyproject.toml``
without one is passed over. The walk stops after the first folder that holds
``.git`` (the repository root), so settings never leak in from above a
project.

Keys: ``rtol``, ``atol``, ``checks`` (``{id: {rtol, atol}}``), ``skip``,
``only``, ``format``, ``boosts`` (``[[cx, cy, cz], ...]``), ``expect``
(the declarable supplies, e.g. ``{P, E, W, R}``), ``agent`` (a name or
``[vx, vy, vz]``), ``passive`` (true/false), ``invariance``
(``sampled``/``all``) and ``map`` (roles to names for files in other layouts,
``{X = "position", sigma = "tension"}``, under ``--map`` and a file's own). Anything else, a wrong type or
an unknown check id is a :class:`~jumpcheck.errors.JumpcheckError` naming the
file and the key: ``pyproject.toml: tool.jumpcheck.rtoll: unknown key (did
you mean 'rtol'?)``. Which check ids, formats and supplies exist is the
caller's to say (:class:`Names`): this module imports neither the bodies nor
the renderers.

Where the settings go (see :func:`jumpcheck.api.make_options`): tolerances,
``expect``, ``agent`` and ``passive`` are the configuration layer, below the
file's own ``tolerance`` block, ``supplies`` and ``jump`` block, which are
below the command line; ``skip``, ``only``, ``format``, ``boosts`` and
``invariance`` are used when the command line does not give them.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .containers._layout import parse_mapping
from .errors import JumpcheckError
from .quantities import (
    SupplyInfo,
    check_ids,
    describe,
    parse_agent,
    parse_boosts,
    parse_declarations,
    suggest,
)
from .tolerances import ToleranceLayer

PYPROJECT = "pyproject.toml"
JUMPCHECK_TOML = "jumpcheck.toml"
_KEYS = (
    "rtol", "atol", "checks", "skip", "only", "format", "boosts", "expect", "agent", "passive", "invariance",
    "map",
)
_CHECK_KEYS = ("rtol", "atol")


@dataclass(frozen=True)
class Names:
    """What a configuration may name, given by the caller: check ids, report formats and the
    supplies that may be declared (``expect``). Each is a function, called only when the
    configuration names one of its kind (a configuration without check ids then never
    imports every body)."""

    checks: Callable[[], Collection[str]]
    formats: Callable[[], Collection[str]]
    supplies: Callable[[], Mapping[str, SupplyInfo]]


@dataclass(frozen=True)
class Config:
    """Validated settings of one configuration file (``None``/empty: not set)."""

    source: str | None = None
    tolerance: ToleranceLayer = field(default_factory=ToleranceLayer)
    skip: tuple[str, ...] | None = None
    only: tuple[str, ...] | None = None
    format: str | None = None
    boosts: tuple[tuple[float, float, float], ...] | None = None
    #: declared supplies (``expect``), parsed
    expect: dict[str, np.ndarray] = field(default_factory=dict)
    #: who applies -P (a name or a velocity), whether discontinuities are passive, what to boost
    agent: str | np.ndarray | None = None
    passive: bool | None = None
    invariance: str | None = None
    #: roles to names for files in other layouts (``map``), parsed
    mapping: dict[str, str | float] = field(default_factory=dict)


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


def load(path: str | os.PathLike[str], names: Names) -> Config:
    """Read and validate a configuration file: ``pyproject.toml`` (its
    ``[tool.jumpcheck]`` table, empty if it has none) or any other TOML file
    (top-level keys); ``names`` says which check ids, formats and supplies exist."""
    path = Path(path)
    tree = _read(path)
    if path.name == PYPROJECT:
        tool = tree.get("tool")
        table = tool.get("jumpcheck", {}) if isinstance(tool, dict) else {}
        prefix = "tool.jumpcheck."
    else:
        table, prefix = tree, ""
    try:
        return dataclasses.replace(_validate(table, prefix, names), source=_label(path))
    except JumpcheckError as err:
        raise err.with_source(_label(path)) from None


def discover(start: str | os.PathLike[str] | None, names: Names) -> Config:
    """The configuration that applies in ``start`` (the current directory when None; an empty
    configuration if there is none)."""
    path = find(start)
    return load(path, names) if path is not None else Config()


def _number(value: Any, key: str, *, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise JumpcheckError(f"expected a number, got {describe(value)}", field=key)
    if not math.isfinite(value):
        raise JumpcheckError("not a finite number", field=key)
    if minimum is not None and value < minimum:
        raise JumpcheckError(f"must be >= {minimum:g}, got {value!r}", field=key)
    return float(value)


def _table(value: Any, key: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise JumpcheckError(f"expected a table, got {describe(value)}", field=key)
    return value


def _unknown(key: str, known: Iterable[str], prefix: str) -> JumpcheckError:
    return JumpcheckError("unknown key" + suggest(key, known), field=prefix + key)


def _check_list(value: Any, key: str, known: Collection[str]) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise JumpcheckError(f"expected an array of check ids, got {describe(value)}", field=key)
    return check_ids(value, known, field=key)


def _validate(table: dict[str, Any], prefix: str, names: Names) -> Config:
    table = _table(table, prefix.rstrip(".") or "(top level)")
    checks = names.checks() if {"checks", "skip", "only"} & set(table) else ()
    for key in table:
        if key not in _KEYS:
            raise _unknown(key, _KEYS, prefix)
    rtol = atol = None
    if "rtol" in table:
        rtol = _number(table["rtol"], prefix + "rtol", minimum=0)
    if "atol" in table:
        atol = _number(table["atol"], prefix + "atol", minimum=0)
    per_check: dict[str, tuple[float | None, float | None]] = {}
    for check_id, entry in _table(table.get("checks", {}), prefix + "checks").items():
        key = f"{prefix}checks.{check_id}"
        if check_id not in checks:
            raise JumpcheckError("unknown check id" + suggest(check_id, checks), field=key)
        entry = _table(entry, key)
        for name in entry:
            if name not in _CHECK_KEYS:
                raise _unknown(name, _CHECK_KEYS, key + ".")
        per_check[check_id] = tuple(  # type: ignore[assignment]
            _number(entry[k], f"{key}.{k}", minimum=0) if k in entry else None for k in _CHECK_KEYS
        )
    fmt = table.get("format")
    formats = names.formats() if fmt is not None else ()
    if fmt is not None and (not isinstance(fmt, str) or fmt not in formats):
        shown = repr(fmt) if isinstance(fmt, str) else describe(fmt)
        raise JumpcheckError(f"unknown format {shown} (one of {', '.join(formats)})", field=prefix + "format")
    return Config(
        source=None,
        tolerance=ToleranceLayer(rtol, atol, per_check),
        skip=_check_list(table["skip"], prefix + "skip", checks) if "skip" in table else None,
        only=_check_list(table["only"], prefix + "only", checks) if "only" in table else None,
        format=fmt,
        boosts=_boosts(table["boosts"], prefix + "boosts") if "boosts" in table else None,
        expect=_expect(table["expect"], prefix + "expect", names) if "expect" in table else {},
        agent=parse_agent(table["agent"], field=prefix + "agent") if "agent" in table else None,
        passive=_boolean(table["passive"], prefix + "passive") if "passive" in table else None,
        invariance=_one_of(table["invariance"], ("sampled", "all"), prefix + "invariance")
        if "invariance" in table
        else None,
        mapping=_mapping(table["map"], prefix + "map") if "map" in table else {},
    )


def _mapping(value: Any, key: str) -> dict[str, str | float]:
    if not isinstance(value, (dict, str)):
        raise JumpcheckError(f"expected a table of roles, got {describe(value)}", field=key)
    return parse_mapping(value, field=key)


def _boolean(value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise JumpcheckError(f"expected true or false, got {describe(value)}", field=key)
    return value


def _one_of(value: Any, choices: tuple[str, ...], key: str) -> str:
    if not isinstance(value, str) or value not in choices:
        shown = repr(value) if isinstance(value, str) else describe(value)
        raise JumpcheckError(f"must be one of {', '.join(choices)}, got {shown}", field=key)
    return value


def _expect(value: Any, key: str, names: Names) -> dict[str, np.ndarray]:
    return parse_declarations(_table(value, key), names.supplies(), field=key)


def _boosts(value: Any, key: str) -> tuple[tuple[float, float, float], ...]:
    if not isinstance(value, list):
        raise JumpcheckError(f"expected an array of [cx, cy, cz], got {describe(value)}", field=key)
    return parse_boosts(value, field=key)


__all__ = ["Config", "Names", "discover", "find", "load"]
