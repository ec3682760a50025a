"""Project configuration: a ``[tool.jumpcheck]`` table in ``pyproject.toml``, or ``jumpcheck.toml``.

Discovery (:func:`find`) walks up from a folder (the current directory). In
each folder, ``jumpcheck.toml`` (top-level keys) wins over a
``pyproject.toml`` with a ``[tool.jumpcheck]`` table; a ``pyproject.toml``
without one is passed over. The walk stops after the first folder that holds
``.git`` (the repository root), so settings never leak in from above a
project.

Trust (:func:`distrust`), as git's ``safe.directory``: a discovered file is
read only when it and every folder above it belong to the user or to root
and nobody else can change them: the file and its folders are not writable
by their group (unless it is the user's own private group) or by others; a
folder above may be writable by others only with the sticky bit (``/tmp``:
nobody can replace what is the user's in it). A file named with
``--config`` is trusted: the user chose it. Under ``--strict`` a
configuration may not loosen a verdict (:func:`refuse_loosening`).

Keys: ``rtol``, ``atol``, ``checks`` (``{id: {rtol, atol}}``), ``skip``,
``only``, ``format``, ``boosts`` (``[[cx, cy, cz], ...]``), ``expect``
(the declarable supplies, e.g. ``{P, E, W, R}``), ``agent`` (a name or
``[vx, vy, vz]``), ``passive`` (true/false), ``invariance``
(``sampled``/``all``), ``model`` (a built-in model's name, or a model file's
path relative to the configuration file: trusted code, loaded when a document
needs a model or the configuration names one of its check ids or supplies)
and ``map`` (roles to names for files in other layouts,
``{X = "position", sigma = "tension"}``, under ``--map`` and a file's own)
and ``scheduler`` (a Dask scheduler's address, under ``--scheduler``). Anything else, a wrong type or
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
from .limits import DEFAULT, Limits
from .quantities import (
    Ambiguous,
    SupplyInfo,
    check_ids,
    describe,
    parse_agent,
    parse_boosts,
    parse_declarations,
    suggest,
)
from .tolerances import ATOL, RTOL, ToleranceLayer

PYPROJECT = "pyproject.toml"
JUMPCHECK_TOML = "jumpcheck.toml"
_KEYS = (
    "rtol",
    "atol",
    "checks",
    "skip",
    "only",
    "format",
    "boosts",
    "expect",
    "agent",
    "passive",
    "invariance",
    "strict",
    "limits",
    "over",
    "inconclusive",
    "model",
    "map",
    "scheduler",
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
    supplies: Callable[[], Mapping[str, SupplyInfo | Ambiguous]]
    #: loads the configuration's ``model`` before its check ids and supplies are validated (the
    #: model's become known); None: a model is only recorded
    model: Callable[[str], Any] | None = None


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
    #: documents may not loosen tolerances or bring uncertainties
    strict: bool | None = None
    #: what input files may make jumpcheck do
    limits: Limits = DEFAULT
    #: what declared supplies are compared over: "sample" or "record"
    over: str | None = None
    #: what an inconclusive verdict makes of the exit code: "pass", "fail" or "warn" (None: 3)
    inconclusive: str | None = None
    #: a model for documents with body "model": a built-in model's name or a model file's path
    model: str | None = None
    #: roles to names for files in other layouts (``map``), parsed
    mapping: dict[str, str | float] = field(default_factory=dict)
    #: a Dask scheduler's address (``tcp://host:8786``): batches run one task per file there
    scheduler: str | None = None
    #: how the file's keys are named in messages (``tool.jumpcheck.`` in a pyproject.toml)
    prefix: str = ""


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
    """The configuration file that applies in ``start`` (default: the current directory).

    The search climbs from ``start`` and stops at the project root, the first
    folder that holds a ``jumpcheck.toml``, a ``pyproject.toml`` or ``.git``.
    It never reaches above the user's home, never reads a folder that
    others may write to or that belongs to another user (a ``jumpcheck.toml``
    dropped into ``/tmp`` must not change a verdict), and a file it finds is
    used only if it is trusted (:func:`distrust`).
    """
    return search(start)[0]


def search(start: str | os.PathLike[str] | None = None) -> tuple[Path | None, str | None]:
    """``(file, None)`` for the configuration that applies in ``start`` (see :func:`find`), or
    ``(None, why)`` when the file found is not trusted (``why``: a sentence), or ``(None, None)``."""
    folder = Path(start or Path.cwd()).resolve()
    home = Path.home().resolve()
    for candidate in (folder, *folder.parents):
        if candidate in home.parents or _unsafe(candidate, sticky=False) is not None:
            return None, None
        found = candidate / JUMPCHECK_TOML
        if not found.is_file():
            pyproject = candidate / PYPROJECT
            if not pyproject.is_file():
                if (candidate / ".git").exists():
                    return None, None
                continue
            if not _has_table(pyproject):
                return None, None
            found = pyproject
        why = distrust(found)
        if why is not None:
            return None, f"{_label(found)} is not used: {why} (give it with --config to use it)"
        return found, None
    return None, None


def _user() -> int | None:
    """The effective user id (None where files have no owners to compare, as on Windows)."""
    return os.geteuid() if hasattr(os, "geteuid") else None


def _private_group(gid: int, uid: int) -> bool:
    """Whether ``gid`` is the user's own group (named as the user, with no other member)."""
    try:
        import grp
        import pwd

        user, group = pwd.getpwuid(uid), grp.getgrgid(gid)
    except (ImportError, KeyError, OSError):
        return False
    own = group.gr_gid == user.pw_gid and group.gr_name == user.pw_name
    return own and set(group.gr_mem) <= {user.pw_name}


def _unsafe(path: Path, *, sticky: bool) -> str | None:
    """Why ``path`` (a file or a folder) could be changed by someone else than the user or root,
    or None. ``sticky``: a folder writable by others is safe with the sticky bit."""
    uid = _user()
    if uid is None:
        return None
    try:
        st = path.stat()
    except OSError as err:
        return f"cannot inspect {path}: {err.strerror or err}"
    if st.st_uid not in (uid, 0):
        return f"{path} belongs to another user (uid {st.st_uid})"
    if st.st_mode & 0o002 and not (sticky and st.st_mode & 0o1000):
        return f"{path} is writable by everyone"
    if st.st_mode & 0o020 and not (sticky and st.st_mode & 0o1000) and not _private_group(st.st_gid, uid):
        return f"{path} is writable by its group (gid {st.st_gid})"
    return None


def distrust(path: str | os.PathLike[str]) -> str | None:
    """Why a configuration file is not to be trusted, or None: the file (a symbolic link's
    target) and every folder above it must belong to the user or to root; the file and its
    folder may not be writable by their group (unless it is the user's private group) or by
    others, and a folder further up only with the sticky bit."""
    target = Path(path).resolve()
    why = _unsafe(target, sticky=False) or _unsafe(target.parent, sticky=False)
    if why is not None:
        return why
    for folder in target.parent.parents:
        why = _unsafe(folder, sticky=True)
        if why is not None:
            return why
    return None


def _read(path: Path, limit: int = DEFAULT.config_bytes) -> dict[str, Any]:
    label = _label(path)
    try:
        if not path.is_file():
            what = "no such file" if not path.exists() else "is not a regular file"
            raise JumpcheckError(what, source=label)
        if path.stat().st_size > limit:
            raise JumpcheckError(f"larger than {limit} bytes: not a configuration file", source=label)
        data = path.read_bytes()
    except OSError as err:
        raise JumpcheckError(f"cannot read: {err.strerror or err}", source=label) from None
    import tomllib  # only when there is a configuration to read

    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise JumpcheckError(f"not UTF-8 text (byte {err.start})", source=label) from None
    except RecursionError:
        raise JumpcheckError("not valid TOML: nested too deeply", source=label) from None
    except tomllib.TOMLDecodeError as err:
        raise JumpcheckError(f"not valid TOML: {' '.join(str(err).split())}", source=label) from None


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
        config = _validate(table, prefix, names, path.parent)
        return dataclasses.replace(config, source=_label(path), prefix=prefix)
    except JumpcheckError as err:
        raise err.with_source(_label(path)) from None


def discover(start: str | os.PathLike[str] | None, names: Names) -> Config:
    """The configuration that applies in ``start`` (the current directory when None; an empty
    configuration if there is none, or if the one found is not trusted)."""
    path = find(start)
    return load(path, names) if path is not None else Config()


def refuse_loosening(config: Config) -> None:
    """Under ``--strict``: a JumpcheckError naming the first setting of ``config`` that loosens a
    verdict: a tolerance above its default, ``skip`` or ``only`` (checks turned off),
    ``inconclusive = "pass"`` or ``"warn"``, ``over = "record"`` (declared supplies within
    standard errors)."""
    from .tolerances import CHECK_DEFAULTS

    def refuse(key: str, what: str) -> JumpcheckError:
        return JumpcheckError(
            f"--strict: a configuration may not {what}", source=config.source, field=config.prefix + key
        )

    layer = config.tolerance
    for key, value, default in (("rtol", layer.rtol, RTOL), ("atol", layer.atol, ATOL)):
        if value is not None and value > default:
            raise refuse(key, f"loosen a tolerance ({value:g} > the default {default:g})")
    for check_id, values in layer.checks.items():
        defaults = CHECK_DEFAULTS.get(check_id, (RTOL, ATOL))
        for key, value, default in zip(_CHECK_KEYS, values, defaults, strict=True):
            if value is not None and value > default:
                raise refuse(
                    f"checks.{check_id}.{key}", f"loosen a tolerance ({value:g} > the default {default:g})"
                )
    for key in ("skip", "only"):
        if getattr(config, key):
            raise refuse(key, "turn checks off")
    if config.inconclusive in ("pass", "warn"):
        raise refuse("inconclusive", f"let inconclusive verdicts pass ({config.inconclusive!r})")
    if config.over == "record":
        raise refuse("over", "compare declared supplies within standard errors ('record')")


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


def _validate(table: dict[str, Any], prefix: str, names: Names, base: Path = Path()) -> Config:
    table = _table(table, prefix.rstrip(".") or "(top level)")
    for key in table:
        if key not in _KEYS:
            raise _unknown(key, _KEYS, prefix)
    # a model is loaded when a document needs it, or here when the configuration names one of
    # its check ids or supplies (which are then known)
    model = _model(table["model"], prefix + "model", base) if "model" in table else None
    checks = names.checks() if {"checks", "skip", "only"} & set(table) else ()
    if model is not None and names.model is not None and _names_more(table, checks, names):
        names.model(model)
        checks = names.checks() if checks else ()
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
        strict=_boolean(table["strict"], prefix + "strict") if "strict" in table else None,
        over=_one_of(table["over"], ("sample", "record"), prefix + "over") if "over" in table else None,
        inconclusive=_one_of(table["inconclusive"], ("pass", "fail", "warn"), prefix + "inconclusive")
        if "inconclusive" in table
        else None,
        limits=DEFAULT.with_values(_table(table["limits"], prefix + "limits"), field=prefix + "limits")
        if "limits" in table
        else DEFAULT,
        model=model,
        mapping=_mapping(table["map"], prefix + "map") if "map" in table else {},
        scheduler=_address(table["scheduler"], prefix + "scheduler") if "scheduler" in table else None,
    )


def _names_more(table: dict[str, Any], checks: Collection[str], names: Names) -> bool:
    """Whether the table names a check id or a supply that no body declares (a model's)."""
    named = list(table.get("checks", {}) if isinstance(table.get("checks"), dict) else ())
    for key in ("skip", "only"):
        if isinstance(table.get(key), list):
            named += [c for c in table[key] if isinstance(c, str)]
    if any(c not in checks for c in named):
        return True
    expect = table.get("expect")
    return isinstance(expect, dict) and any(k not in names.supplies() for k in expect)


def _address(value: Any, key: str) -> str:
    if not isinstance(value, str) or not value:
        what = f"expected a scheduler's address (tcp://host:8786), got {describe(value)}"
        raise JumpcheckError(what, field=key)
    return value


def _model(value: Any, key: str, base: Path) -> str:
    """A model: a built-in model's name, or a ``.py`` file's path (relative to the configuration)."""
    if not isinstance(value, str) or not value:
        raise JumpcheckError(f"expected a model's name or a .py file, got {describe(value)}", field=key)
    if value.endswith(".py") and not Path(value).is_absolute():
        return _label(base / value)
    return value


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


__all__ = ["Config", "Names", "discover", "distrust", "find", "load", "refuse_loosening", "search"]
