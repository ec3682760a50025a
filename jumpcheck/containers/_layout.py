"""Groups and arrays (HDF5, Zarr, netCDF, an xarray Dataset) -> a document tree.

A hierarchical container is first read into a *view*: :class:`Group` nodes
with attributes and members, and :class:`Array` leaves that know their shape,
data type and dimension names and read their data only when asked (memory-
mapped or streamed block by block when large, see :mod:`._spill`). This module
turns a view into the plain tree of :mod:`jumpcheck.readers`, in one of three
layouts:

- **native**: the spec's tree, as in NPZ (``plus/X`` is array ``X`` in group
  ``plus``); ``body``, ``kind``, ``name`` (any string, boolean or integer) may
  also be attributes of their group. A group is native when it has ``body``,
  ``kind`` or ``jumpcheck``, as an array or an attribute;
- **H5MD** particle trajectories (``/h5md`` beside ``/particles/<group>/
  position/{value,time}``), read as a field document of a string;
- **mapped**: a mapping of roles to names (:func:`parse_mapping`) says which
  arrays are the field document's ``X``, ``X_t``, ``sigma``, ... and which
  dimensions are ``time``, ``node``, ``component`` (and ``link``).

Attributes whose names start with ``_`` (netCDF's and xarray's bookkeeping)
are passed over everywhere, and so is :data:`MAP_ATTRIBUTE`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import JumpcheckError
from ..limits import DEFAULT, Limits

#: the attribute of a file (or of the selected group) that holds its mapping, as ``--map`` text
MAP_ATTRIBUTE = "jumpcheck_map"

#: the attribute in which a writer that cannot keep the order of a group's entries (Zarr keeps no
#: order, netCDF keeps attributes apart from variables) records it, so a tree reads back as written
ORDER_ATTRIBUTE = "_jumpcheck_order"

#: the attribute in which a writer whose attributes cannot tell a list of one string from a string
#: (netCDF's) records, as JSON text, which of a group's attributes are lists
LISTS_ATTRIBUTE = "_jumpcheck_lists"

#: mapped arrays: role -> (block, field) of the field document (docs/reference/spec.md §6.2)
ARRAY_ROLES: dict[str, tuple[str, str]] = {
    "X": ("fields", "X"),
    "X_t": ("fields", "X_t"),
    "sigma": ("fields", "sigma"),
    "s": ("fields", "s"),
    "t": ("fields", "t"),
    "s_sigma": ("fields", "s_sigma"),
    "s0": ("track", "s0"),
}
#: dimension roles, and the dimension names they take unless mapped
DIM_ROLES = ("time", "node", "link", "component")
#: the parameters of the bodies that have field documents (a number, or a name in the file)
PARAM_ROLES = ("mu", "M", "B")
#: literal values
META_ROLES = ("body", "name")
ROLES = (*ARRAY_ROLES, *DIM_ROLES, *PARAM_ROLES, *META_ROLES)

#: the dimensions of each mapped array, in the order of the field document
_ARRAY_DIMS: dict[str, tuple[str, ...]] = {
    "X": ("time", "node", "component"),
    "X_t": ("time", "node", "component"),
    "sigma": ("time", "node"),
    "s": ("node",),
    "t": ("time",),
    "s_sigma": ("link",),
    "s0": ("time",),
}

#: groups nested deeper than this are refused (a hostile file could nest without end)
MAX_DEPTH = 64


@dataclass(frozen=True)
class Array:
    """An array of a container: ``read()`` returns its values (numbers or booleans as a numpy
    array, memory-mapped or spilled when large; strings as ``str`` or a list of them)."""

    shape: tuple[int, ...]
    #: the numpy data type of its values (kind ``U`` for strings)
    dtype: np.dtype
    read: Callable[[], Any]
    #: dimension names, when the container labels them
    dims: tuple[str, ...] | None = None
    attrs: Mapping[str, Any] = field(default_factory=dict)
    #: read where its values lie (memory-mapped, or already in memory) rather than inflated from
    #: compressed or chunked storage into memory or a spill file (bounded by limits.inflated_bytes)
    in_place: bool = False


@dataclass(frozen=True)
class Group:
    members: Mapping[str, Array | Group] = field(default_factory=dict)
    attrs: Mapping[str, Any] = field(default_factory=dict)


def _held(arr: np.ndarray) -> Callable[[], np.ndarray]:
    """A reader of an array held in memory already."""
    return lambda: arr


def from_dict(tree: Mapping[str, Any]) -> Group:
    """A tree held in memory (nested dicts of arrays) as a view: dicts are groups, strings and
    numbers attributes, arrays (and lists) arrays without dimension names."""
    members: dict[str, Array | Group] = {}
    attrs: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, Mapping):
            members[str(key)] = from_dict(value)
        elif isinstance(value, (np.ndarray, list, tuple)):
            arr = np.asarray(value)
            if arr.dtype.kind in "US":
                member = Array(arr.shape, np.dtype("U"), arr.tolist, in_place=True)
            else:
                member = Array(arr.shape, arr.dtype, _held(arr), in_place=True)
            members[str(key)] = member
        else:
            attrs[str(key)] = value
    return Group(members, attrs)


# ---- mappings ---------------------------------------------------------------------------------
def _suggest(name: str, known: Iterable[str]) -> str:
    from ..quantities import suggest

    return suggest(name, known)


def parse_mapping(value: Any, field: str = "map") -> dict[str, str | float]:
    """``"X=position,X_t=velocity,sigma=tension"`` (or a mapping) -> ``{role: name or number}``.

    Roles are :data:`ROLES`; a parameter (``mu``, ``M``, ``B``) may be a number.
    """
    if value is None:
        return {}
    pairs: list[tuple[Any, Any]] = []
    if isinstance(value, str):
        for part in filter(None, (p.strip() for p in value.split(","))):
            role, eq, name = part.partition("=")
            if not eq or not role.strip() or not name.strip():
                raise JumpcheckError(f"expected ROLE=NAME, got {part!r}", field=field)
            pairs.append((role.strip(), name.strip()))
    elif isinstance(value, Mapping):
        pairs = list(value.items())
    elif isinstance(value, (list, tuple)):
        out: dict[str, str | float] = {}
        for item in value:
            out.update(parse_mapping(item, field))
        return out
    else:
        raise JumpcheckError(f"expected ROLE=NAME text or a table, got {type(value).__name__}", field=field)
    out = {}
    for role, name in pairs:
        if not isinstance(role, str) or role not in ROLES:
            raise JumpcheckError(
                f"unknown role {role!r}{_suggest(str(role), ROLES)} (roles: {', '.join(ROLES)})", field=field
            )
        if role in PARAM_ROLES and isinstance(name, (int, float)) and not isinstance(name, bool):
            if not math.isfinite(name):
                raise JumpcheckError("not a finite number", field=f"{field}.{role}")
            out[role] = float(name)
        elif isinstance(name, str) and name:
            out[role] = name
        else:
            raise JumpcheckError(f"expected a name, got {name!r}", field=f"{field}.{role}")
    return out


@dataclass(frozen=True)
class RoleMap:
    """The mappings that apply to a file, by layer: ``given`` (the command line, the library)
    over the file's own :data:`MAP_ATTRIBUTE` over ``fallback`` (the configuration)."""

    given: tuple[tuple[str, str | float], ...] = ()
    fallback: tuple[tuple[str, str | float], ...] = ()

    @classmethod
    def of(cls, given: Any = None, fallback: Any = None) -> RoleMap:
        if isinstance(given, RoleMap):
            return given
        return cls(tuple(parse_mapping(given).items()), tuple(parse_mapping(fallback).items()))

    def __bool__(self) -> bool:
        return bool(self.given or self.fallback)

    def resolve(self, group: Group, source: str) -> dict[str, str | float]:
        own = group.attrs.get(MAP_ATTRIBUTE)
        try:
            in_file = parse_mapping(own, MAP_ATTRIBUTE) if own is not None else {}
        except JumpcheckError as err:
            raise err.with_source(source) from None
        return {**dict(self.fallback), **in_file, **dict(self.given)}


# ---- values ------------------------------------------------------------------------------------
def _scalar(value: Any) -> Any:
    """A 0-d string, boolean or integer as a Python value (as NPZ members are read)."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        if value.dtype.kind == "b":
            return bool(value)
        if value.dtype.kind in "iu":
            return int(value)
    return value


def attribute(value: Any) -> Any:
    """An attribute as a tree value: bytes decoded, numpy scalars as Python values."""
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    if isinstance(value, np.generic):
        value = value.item()
        return value.decode("utf-8", errors="replace") if isinstance(value, bytes) else value
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "OSU":
            strings = [attribute(v) for v in value.reshape(-1)]
            # netCDF-4 stores a UTF-8 text attribute as an array of one string
            return strings[0] if value.shape == (1,) else strings
        # netCDF-4 stores a number attribute as an array of one (the native layout's are scalars)
        return _scalar(value.reshape(()) if value.shape == (1,) else value)
    return value


def _read(array: Array, source: str, where: str) -> Any:
    if array.dtype.kind not in "biufU":
        raise JumpcheckError(f"unsupported data type {array.dtype}", source=source, field=where)
    try:
        values = array.read()
        if attribute(array.attrs.get("dtype")) == "bool" and getattr(values, "dtype", None) is not None:
            values = np.asarray(values).astype(bool)  # xarray's encoding of booleans (int8, dtype="bool")
        return _scalar(values)
    except JumpcheckError as err:
        raise err.with_source(source) from None
    except (OSError, ValueError, KeyError, RuntimeError, TypeError) as err:
        raise JumpcheckError(f"unreadable array: {err}", source=source, field=where) from None
    except Exception as err:  # a library's (zlib.error, ZeroDivisionError...), of a damaged file
        if not library_error(err):
            raise
        raise JumpcheckError(f"unreadable array: {failure(err)}", source=source, field=where) from None


def failure(err: BaseException) -> str:
    """A library's exception as the end of a one-line message (its type and its text)."""
    text = " ".join(str(err).split())
    text = text if len(text) <= 160 else text[:157] + "..."
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


def library_error(err: BaseException) -> bool:
    """Whether ``err`` was raised inside a container's library (h5py, zarr, xarray and its
    backends), not in jumpcheck's own code: what a damaged file makes a library raise."""
    import os

    tb, last = err.__traceback__, None
    while tb is not None:
        last, tb = tb.tb_frame.f_code.co_filename, tb.tb_next
    return last is not None and f"{os.sep}jumpcheck{os.sep}" not in last


def _visible(attrs: Mapping[str, Any]) -> Iterable[tuple[str, Any]]:
    return ((k, v) for k, v in attrs.items() if not k.startswith("_") and k != MAP_ATTRIBUTE)


def native(group: Group, source: str, prefix: str = "") -> dict[str, Any]:
    """The spec's tree: groups as dicts, arrays as values, attributes as fields of their group."""
    if prefix.count(".") >= MAX_DEPTH:
        raise JumpcheckError(f"groups nested deeper than {MAX_DEPTH}", source=source, field=prefix)
    tree: dict[str, Any] = {k: attribute(v) for k, v in _visible(group.attrs)}
    for name, member in group.members.items():
        where = f"{prefix}{name}"
        if name in tree:
            raise JumpcheckError("is both an attribute and an array", source=source, field=where)
        if isinstance(member, Group):
            tree[name] = native(member, source, where + ".")
        else:
            tree[name] = _read(member, source, where)
    lists = attribute(group.attrs.get(LISTS_ATTRIBUTE))
    if isinstance(lists, str):
        import json

        try:
            names = json.loads(lists)
        except ValueError:
            raise JumpcheckError("not JSON text", source=source, field=f"{prefix}{LISTS_ATTRIBUTE}") from None
        for key in names if isinstance(names, list) else ():
            if isinstance(key, str) and isinstance(tree.get(key), str):
                tree[key] = [tree[key]]
    order = attribute(group.attrs.get(ORDER_ATTRIBUTE))
    if isinstance(order, list) and set(order) == set(tree):
        return {key: tree[key] for key in order}
    return tree


def is_native(group: Group) -> bool:
    return any(k in group.members or k in group.attrs for k in ("body", "kind", "jumpcheck"))


def select(root: Group, path: str, source: str) -> Group:
    """The group at ``path`` (``/particles/chain``) below ``root``."""
    node: Group | Array = root
    walked = ""
    for part in filter(None, path.split("/")):
        walked += "/" + part
        child = node.members.get(part) if isinstance(node, Group) else None
        if child is None:
            raise JumpcheckError(f"no group {walked}", source=source)
        node = child
    if not isinstance(node, Group):
        raise JumpcheckError(f"{walked} is an array, not a group", source=source)
    return node


def _lookup(group: Group, name: str) -> Array | Group | None:
    node: Array | Group | None = group
    for part in filter(None, name.split("/")):
        node = node.members.get(part) if isinstance(node, Group) else None
    return node


# ---- mapped layouts ----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Mapped:
    group: Group
    roles: dict[str, str | float]
    source: str

    def dim(self, role: str) -> str:
        name = self.roles.get(role, role)
        return str(name)

    def array(self, role: str) -> Array | None:
        """The array of a role: the one it is mapped to, else one named as the role itself."""
        name = self.roles.get(role)
        if name is None:
            own = self.group.members.get(role)
            return own if isinstance(own, Array) else None
        found = _lookup(self.group, str(name))
        if not isinstance(found, Array):
            what = "a group" if isinstance(found, Group) else "not in the file"
            raise JumpcheckError(
                f"{name!r} is {what} (mapped by {role}={name})",
                source=self.source,
                field=".".join(ARRAY_ROLES[role]),
            )
        return found

    def coordinate(self, dim_role: str) -> Array | None:
        """The coordinate array of a dimension: an array named as the dimension, along it."""
        name = self.dim(dim_role)
        found = _lookup(self.group, name)
        if isinstance(found, Array) and len(found.shape) == 1 and found.dims in (None, (name,)):
            return found
        return None

    def values(self, role: str, array: Array, want: tuple[str, ...] | None = None) -> np.ndarray:
        """The array's values with its dimensions in the field document's order."""
        where = ".".join(ARRAY_ROLES[role])
        values = _read(array, self.source, where)
        if not isinstance(values, np.ndarray):
            raise JumpcheckError(
                f"expected numbers, got {type(values).__name__}", source=self.source, field=where
            )
        want = want or _ARRAY_DIMS[role]
        if array.dims is None or len(array.dims) != len(want) or len(want) == 1:
            return values
        names = [self.dim(r) for r in want]
        if set(names) != set(array.dims):
            roles = [*want, "link"] if role == "sigma" and "link" not in want else list(want)
            raise JumpcheckError(
                f"has dimensions ({', '.join(array.dims)}), not ({', '.join(names)}): map the "
                f"dimension roles ({', '.join(f'{r}=NAME' for r in roles)})",
                source=self.source,
                field=where,
            )
        order = [array.dims.index(n) for n in names]
        return values if order == sorted(order) else np.transpose(values, order)

    def param(self, role: str) -> Any:
        value = self.roles.get(role)
        if value is None:
            own = self.group.attrs.get(role)
            return attribute(own) if own is not None else None
        if isinstance(value, float):
            return value
        found = _lookup(self.group, value)
        if isinstance(found, Array):
            return _read(found, self.source, f"params.{role}")
        if value in self.group.attrs:
            return attribute(self.group.attrs[value])
        try:
            return float(value)
        except ValueError:
            raise JumpcheckError(
                f"no array or attribute {value!r} (mapped by {role}={value})",
                source=self.source,
                field=f"params.{role}",
            ) from None


def _sigma(m: _Mapped, fields: dict[str, Any]) -> None:
    """``sigma`` along the nodes or along the links; ``s_sigma`` where it is given."""
    array = m.array("sigma")
    if array is None:
        return
    along_links = array.dims is not None and m.dim("link") in array.dims
    want = ("time", "link") if along_links else ("time", "node")
    fields["sigma"] = sigma = m.values("sigma", array, want)
    s_sigma = m.array("s_sigma") or (m.coordinate("link") if along_links else None)
    if s_sigma is not None:
        fields["s_sigma"] = m.values("s_sigma", s_sigma)
        return
    s = fields.get("s")
    k = sigma.shape[1] if sigma.ndim == 2 else None
    if isinstance(s, np.ndarray) and s.ndim == 1 and k == s.size - 1 and k != s.size:
        fields["s_sigma"] = 0.5 * (s[1:] + s[:-1])  # on the links between consecutive nodes


def mapped(
    group: Group, roles: Mapping[str, str | float], source: str, defaults: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """A field document (docs/reference/spec.md §6.2) from the arrays the roles name (and ``defaults``: values
    for roles the mapping leaves out, as H5MD gives them)."""
    m = _Mapped(group, dict(roles), source)
    defaults = dict(defaults or {})
    fields = _mapped_fields(m, defaults, source)
    _sigma(m, fields)
    if "sigma" not in fields and "sigma" in defaults:
        fields.update(defaults["sigma"])
    tree: dict[str, Any] = {"jumpcheck": 1, "kind": "fields", "body": str(m.roles.get("body", "string"))}
    name = m.roles.get("name", group.attrs.get("name"))
    if name is not None:
        tree["name"] = str(attribute(name))
    params = {role: m.param(role) for role in PARAM_ROLES}
    params = {role: defaults.get(role) if v is None else v for role, v in params.items()}
    tree["params"] = {role: v for role, v in params.items() if v is not None}
    tree["fields"] = fields
    s0 = m.array("s0")
    if s0 is not None:
        tree["track"] = {"s0": m.values("s0", s0)}
    return tree


def _mapped_fields(m: _Mapped, defaults: dict[str, Any], source: str) -> dict[str, Any]:
    """The coordinates t and s (a mapped array, else the dimension's coordinate) and X, X_t, each
    from ``defaults`` when the roles leave it out; t, s and X are required."""
    fields: dict[str, Any] = {}
    for role in ("t", "s"):
        dim = "time" if role == "t" else "node"
        array = m.array(role) or (None if role in defaults else m.coordinate(dim))
        if array is not None:
            fields[role] = m.values(role, array)
        elif role in defaults:
            fields[role] = defaults[role]
    for role in ("X", "X_t"):
        array = m.array(role)
        if array is not None:
            fields[role] = m.values(role, array)
        elif role in defaults:
            fields[role] = defaults[role]
    if "X" not in fields:
        raise JumpcheckError(
            "required: name the positions (--map X=NAME, or the file's jumpcheck_map attribute)",
            source=source,
            field="fields.X",
        )
    for role, where in (("t", "time"), ("s", "node")):
        if role not in fields:
            raise JumpcheckError(
                f"required: map it ({role}=NAME) or give the {where} dimension {m.dim(where)!r} a coordinate",
                source=source,
                field=f"fields.{role}",
            )
    return fields


# ---- H5MD --------------------------------------------------------------------------------------
def _h5md_particles(root: Group, group: Group, source: str) -> Group | None:
    """The particle group of an H5MD file (None when ``group`` is not one, or does not hold one)."""
    if not isinstance(root.members.get("h5md"), Group):
        return None
    position = group.members.get("position")
    if isinstance(position, Group) and "value" in position.members:
        return group
    particles = group.members.get("particles")
    if not isinstance(particles, Group):
        return None
    # a particle group's position is a group (its value and time), not a dataset
    groups = {
        k: g
        for k, g in particles.members.items()
        if isinstance(g, Group) and isinstance(g.members.get("position"), Group)
    }
    if len(groups) == 1:
        return next(iter(groups.values()))
    if not groups:
        raise JumpcheckError("H5MD file without a particle group holding position", source=source)
    names = ", ".join(f"/particles/{k}" for k in sorted(groups))
    raise JumpcheckError(f"several H5MD particle groups ({names}): select one as FILE::GROUP", source=source)


def _h5md_time(element: Group, frames: int, source: str, where: str) -> np.ndarray:
    """The times of an H5MD time-dependent element: its ``time`` dataset, or a fixed interval."""
    time = element.members.get("time")
    if not isinstance(time, Array):
        raise JumpcheckError("an H5MD element needs its time", source=source, field=where)
    values = np.asarray(_read(time, source, where), dtype=np.float64)
    if values.ndim == 1:
        return values
    # a fixed interval: time is the interval, its attribute offset the first time
    offset = np.asarray(attribute(time.attrs.get("offset", 0.0)), dtype=np.float64)
    return float(offset) + float(values) * np.arange(frames, dtype=np.float64)


def h5md(root: Group, group: Group, roles: Mapping[str, str | float], source: str) -> dict[str, Any] | None:
    """An H5MD particle group as a field document of a string, or None if this is no H5MD file.

    ``X`` is ``position/value``, ``t`` its ``time``, ``X_t`` ``velocity/value`` and ``sigma``
    ``tension/value`` when present; ``s`` (unless mapped) is the distance along the chain of
    particles in the first frame; ``mu`` (unless mapped or an attribute) is the particles'
    common ``mass`` divided by the median distance between neighbours.
    """
    particles = _h5md_particles(root, group, source)
    if particles is None:
        return None
    position = particles.members["position"]
    assert isinstance(position, Group), "an H5MD particle group's position is a group"
    value = position.members.get("value")
    if not isinstance(value, Array):
        raise JumpcheckError("an H5MD position needs its value", source=source, field="fields.X")
    defaults: dict[str, Any] = {}
    base = dict(roles)
    x = None
    if "X" not in roles and "s" not in roles:  # read once: for X, and for s from the first frame
        defaults["X"] = x = _read(value, source, "fields.X")
    elif "X" not in roles:
        base["X"] = "position/value"
    frames = value.shape[0] if value.shape else 0
    if "t" not in roles:
        defaults["t"] = _h5md_time(position, frames, source, "fields.t")
    for role, element in (("X_t", "velocity"), ("sigma", "tension")):
        node = particles.members.get(element)
        if role not in roles and isinstance(node, Group) and isinstance(node.members.get("value"), Array):
            base[role] = f"{element}/value"
    if "s" not in roles and isinstance(x, np.ndarray) and x.ndim == 3 and x.shape[0] > 0:
        steps = np.linalg.norm(np.diff(np.asarray(x[0], dtype=np.float64), axis=0), axis=1)
        defaults["s"] = np.concatenate([[0.0], np.cumsum(steps)])
        mass = particles.members.get("mass")
        if "mu" not in roles and "mu" not in particles.attrs and isinstance(mass, Array) and steps.size:
            masses = np.asarray(_read(mass, source, "params.mu"), dtype=np.float64)
            if masses.size and np.ptp(masses) <= 1e-12 * np.abs(masses).max():
                defaults["mu"] = float(masses.reshape(-1)[0]) / float(np.median(steps))
    return mapped(particles, base, source, defaults)


def declared_bytes(array: Array, limits: Limits) -> int:
    """What reading ``array`` may inflate to, from its declared shape: its bytes, or for texts
    ``limits.string_chars`` per element (the longest text a file may hold)."""
    count = math.prod(array.shape)
    return count * (limits.string_chars if array.dtype.kind == "U" else array.dtype.itemsize)


class Budget:
    """One document's budget of inflated bytes (``limits.inflated_bytes``, memory and spill
    files together): every array that is not read in place is charged its declared bytes
    before it is read, once."""

    def __init__(self, source: str, limits: Limits) -> None:
        self.source, self.limits = source, limits
        self.spent = 0
        self._charged: set[int] = set()

    def charge(self, array: Array, where: str) -> None:
        if array.in_place or id(array) in self._charged:
            return
        nbytes = declared_bytes(array, self.limits)
        cap = self.limits.inflated_bytes
        if nbytes > cap:
            shape = "×".join(map(str, array.shape)) or "()"
            what = "texts" if array.dtype.kind == "U" else str(array.dtype)
            raise JumpcheckError(
                f"declares shape {shape} of {what}: {nbytes} bytes inflated, more than "
                f"limits.inflated_bytes = {cap}",
                source=self.source,
                field=where,
            )
        if self.spent + nbytes > cap:
            raise JumpcheckError(
                f"the document's arrays inflate to {self.spent + nbytes} bytes or more in all, more "
                f"than limits.inflated_bytes = {cap} (one budget per document)",
                source=self.source,
                field=where,
            )
        self.spent += nbytes
        self._charged.add(id(array))


def _arrays(group: Group, prefix: str = "") -> Iterable[tuple[str, Array]]:
    for name, member in group.members.items():
        if isinstance(member, Group):
            yield from _arrays(member, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", member


def _bounded(group: Group, budget: Budget, prefix: str = "") -> Group:
    """``group`` whose arrays are charged to ``budget`` (from their declared shape, before
    anything is allocated or spilled) when read: a small compressed file, or unwritten chunks
    that read as fill values, could otherwise fill memory or the disk."""
    if prefix.count(".") >= MAX_DEPTH:
        raise JumpcheckError(f"groups nested deeper than {MAX_DEPTH}", source=budget.source, field=prefix)
    members: dict[str, Array | Group] = {}
    for name, member in group.members.items():
        where = f"{prefix}{name}"
        if isinstance(member, Group):
            members[name] = _bounded(member, budget, where + ".")
        elif member.in_place:
            members[name] = member
        else:
            members[name] = replace(member, read=_charged(member, where, budget))
    return Group(members, group.attrs)


def _charged(array: Array, where: str, budget: Budget) -> Callable[[], Any]:
    def read() -> Any:
        budget.charge(array, where)
        return array.read()

    return read


#: a check of a native document's names before any array is read (see :func:`skeleton`)
Names = Callable[[dict[str, Any]], None]


def skeleton(group: Group, source: str, prefix: str = "") -> dict[str, Any]:
    """A native group's names without its data: groups as dicts, attributes as values, arrays
    as None, except the 0-d texts ``body`` and ``kind`` of the top group (read: they say which
    fields the document may have)."""
    if prefix.count(".") >= MAX_DEPTH:
        raise JumpcheckError(f"groups nested deeper than {MAX_DEPTH}", source=source, field=prefix)
    out: dict[str, Any] = {k: attribute(v) for k, v in _visible(group.attrs)}
    for name, member in group.members.items():
        if isinstance(member, Group):
            out[name] = skeleton(member, source, f"{prefix}{name}.")
        elif not prefix and name in ("body", "kind") and member.dtype.kind == "U" and member.shape == ():
            out[name] = _read(member, source, name)
        else:
            out[name] = None
    return out


def tree(
    root: Group,
    source: str,
    roles: RoleMap | None = None,
    group: str | None = None,
    limits: Limits = DEFAULT,
    names: Names | None = None,
) -> dict[str, Any]:
    """The document tree of ``root`` (or of its group at path ``group``), read within ``limits``:
    arrays inflated up to ``limits.inflated_bytes`` in all, texts up to ``limits.string_chars``.

    A native document's names are checked by ``names`` (its unknown fields refused) and its
    arrays' declared sizes charged to the budget before any of its data is read."""
    from .json import check_texts

    budget = Budget(source, limits)
    unbounded = select(root, group, source) if group else root
    if is_native(unbounded):
        if names is not None:
            try:
                names(skeleton(unbounded, source))
            except JumpcheckError as err:
                raise err.with_source(source) from None
        for where, array in _arrays(unbounded):
            budget.charge(array, where)  # the arrays of the original view: each charged once
    root = _bounded(root, budget)
    node = select(root, group, source) if group else root
    roles = roles or RoleMap()
    if is_native(node):
        result = native(node, source)
    else:
        resolved = roles.resolve(node, source)
        found = h5md(root, node, resolved, source)
        if found is not None:
            result = found
        elif resolved:
            result = mapped(node, resolved, source)
        else:
            raise _not_a_document(source)
    check_texts(result, source, limits)
    return result


def _not_a_document(source: str) -> JumpcheckError:
    return JumpcheckError(
        "not a jumpcheck document (no 'body' array or attribute): name the arrays' roles "
        "with --map X=NAME,X_t=NAME,sigma=NAME,... (or a jumpcheck_map attribute), or select a "
        "group as FILE::/GROUP",
        source=source,
    )


__all__ = ["MAP_ATTRIBUTE", "ROLES", "Array", "Group", "RoleMap", "native", "parse_mapping", "tree"]
