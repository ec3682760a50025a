"""What a body declares: its checks and its supplies, as rows of tables.

Everything that lists checks or supplies reads these rows: the document
models (which supplies a file may declare), the engine (what to compare,
what to derive, the report's order), the invariance checks (what must not
change under a boost, what rotates), the renderers (columns, panels), and the
one parser of declared values shared by the command line, the library and the
configuration. A body that adds a supply adds a row; nothing else changes.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from .errors import JumpcheckError


@dataclass(frozen=True)
class CheckInfo:
    """A check's identity: its id, the seed equation label(s), and what it asserts.

    A *record* check is evaluated over the document's extraction record (what the fields the
    limits came from say, :mod:`jumpcheck.record_checks`) instead of by the body's kernels; it is
    ``n/a`` for a document that was not extracted from fields.
    """

    id: str
    equation: str
    formula: str
    description: str
    record: bool = False


#: the check of a passive discontinuity (every body's last): the agent's absorbed power is >= 0
DISSIPATION = CheckInfo(
    "dissipation",
    "",
    "A = W - P·V >= 0 (when passive)",
    "a passive discontinuity cannot create energy (jump.passive, --passive)",
)


def bulk_momentum(equation: str, balance: str) -> CheckInfo:
    """The record check of a body's bulk momentum balance over the extraction's fit windows
    (``equation`` its seed label, ``balance`` the expression that vanishes)."""
    return CheckInfo(
        "bulk_momentum",
        equation,
        f"{balance} = 0 over each side's fit window (extracted data)",
        "the fields solve the bulk equations where the limits come from: the imbalance over the "
        "window, as a force, against the forces of the jump",
        record=True,
    )


class Boost(StrEnum):
    """How a supply changes under a Galilean boost ``X -> X + C t`` (docs/reference/spec.md §4)."""

    #: unchanged (P, E, D, R)
    INVARIANT = "invariant"
    #: changes by exactly ``P·C`` (W, the power in the frame of the data)
    SHIFT = "shift"
    #: follows from supplies that are compared (G from E, F_ext from P): not compared itself
    FOLLOWS = "follows"


@dataclass(frozen=True)
class SupplyInfo:
    """One concentrated supply: a row of a body's supply table (docs/reference/spec.md §3).

    ``derived`` supplies are computed by the engine, the same way for every
    body, from the body's brackets and kinematics (see
    :mod:`jumpcheck.kernels.supplies`); the others are brackets the body's
    ``evaluate`` returns under this name.
    """

    name: str
    #: "vector" or "scalar" (an array kind of :mod:`jumpcheck._arrays`)
    kind: str
    #: what it measures, for axes and columns ("force", "power", ...)
    quantity: str
    doc: str
    #: the check that compares it with a declared value (None: it cannot be declared)
    check: str | None = None
    boost: Boost = Boost.INVARIANT
    derived: bool = False
    #: a declaration of this supply that matches this other supply instead is reported so
    alternative: str | None = None
    #: the check that requires it to be >= 0 where the discontinuity is passive
    nonnegative: str | None = None

    @property
    def declarable(self) -> bool:
        return self.check is not None


P = SupplyInfo(
    "P",
    "vector",
    "force",
    "force supply, the momentum jump: the concentrated external force on the body is F_ext = -P",
    check="momentum",
)
R = SupplyInfo("R", "vector", "torque", "torque supply, the couple jump (elastica)", check="torque")
E = SupplyInfo(
    "E",
    "scalar",
    "power",
    "power supply, Galilean invariant (the agent moves with the mean material velocity); "
    "E > 0 is power taken out of the body at the discontinuity",
    check="energy",
    derived=True,
    alternative="W",
)
W = SupplyInfo(
    "W",
    "scalar",
    "power",
    "the energy bracket, W = E + ½ P·(X_t+ + X_t-): the power absorbed by an agent at rest in the frame "
    "of the data (changes by P·C under a boost)",
    check="energy",
    boost=Boost.SHIFT,
)
D = SupplyInfo(
    "D",
    "scalar",
    "power",
    "power absorbed by an agent moving with the discontinuity, W - P·w",
    derived=True,
)
A = SupplyInfo(
    "A",
    "scalar",
    "power",
    "power absorbed at the discontinuity with the case's agent, A(V) = W - P·V; >= 0 when passive",
    derived=True,
    nonnegative="dissipation",
)
G = SupplyInfo(
    "G",
    "scalar",
    "energy per length",
    "A per unit length (area) of material crossing the discontinuity: the energy release rate",
    boost=Boost.FOLLOWS,
    derived=True,
)
F_ext = SupplyInfo(
    "F_ext",
    "vector",
    "force",
    "the concentrated external force on the body, -P",
    boost=Boost.FOLLOWS,
    derived=True,
)

#: the supplies of every body, in report order; a body inserts its own (e.g. R after P)
STANDARD = (P, E, W, D, A, G, F_ext)


def with_supplies(*extra: SupplyInfo, after: str = "P") -> tuple[SupplyInfo, ...]:
    """The standard table with ``extra`` rows inserted after the row ``after``."""
    at = [s.name for s in STANDARD].index(after) + 1
    return (*STANDARD[:at], *extra, *STANDARD[at:])


def shared_first(table: Iterable[SupplyInfo]) -> list[SupplyInfo]:
    """The rows of ``table`` that every body has (:data:`STANDARD`), then the body's own, each
    group in table order: the order in which the invariance checks list their comparisons."""
    rows = list(table)
    return [s for s in rows if s in STANDARD] + [s for s in rows if s not in STANDARD]


@dataclass(frozen=True)
class Ambiguous:
    """A supply name that bodies declare with different kinds: a model's scalar ``R`` (a further
    field's supply) beside the elastica's vector couple ``R``. A declaration of it is kept as
    given (:class:`Pending`) and read as the kind of each case's body (:func:`resolve`)."""

    name: str
    rows: tuple[SupplyInfo, ...]


@dataclass(frozen=True)
class Pending:
    """A declared value of an :class:`Ambiguous` supply, as given, and where it was given."""

    value: Any
    field: str


def declarable(tables: Iterable[Iterable[SupplyInfo]]) -> dict[str, SupplyInfo | Ambiguous]:
    """The supplies that may be declared in any of ``tables``, by name: the first row, or an
    :class:`Ambiguous` entry when rows of that name differ in kind."""
    rows: dict[str, list[SupplyInfo]] = {}
    for table in tables:
        for s in table:
            if s.declarable and all(s.kind != r.kind for r in rows.get(s.name, ())):
                rows.setdefault(s.name, []).append(s)
    return {name: k[0] if len(k) == 1 else Ambiguous(name, tuple(k)) for name, k in rows.items()}


def resolve(info: SupplyInfo, value: Any) -> np.ndarray:
    """A parsed declaration for a body whose row of that supply is ``info``: a :class:`Pending`
    value is read now, as that kind (a JumpcheckError where it was given if it cannot be)."""
    if not isinstance(value, Pending):
        parsed: np.ndarray = value
        return parsed
    field, _, _ = value.field.rpartition(".")
    read: np.ndarray = parse_declarations({info.name: value.value}, {info.name: info}, field=field)[info.name]
    return read


def declared_value(info: SupplyInfo, value: Any) -> np.ndarray:
    """A declared value as an array of the supply's kind: one number for a vector is every
    component (``P = 0``), two are (x, y) in the plane; per-sample arrays are kept."""
    from ._arrays import coerce

    arr = np.asarray(value, dtype=float) if not isinstance(value, np.ndarray) else value
    if info.kind == "vector" and arr.size == 1:
        arr = np.full(3, float(arr.reshape(())))
    elif info.kind == "scalar" and arr.size == 1:
        arr = arr.reshape(())
    return coerce(arr, info.kind)


def describe(value: Any) -> str:
    """What kind of value a user wrote, for messages: ``a string``, ``a table``, ``float`` ..."""
    names = {str: "a string", bool: "a boolean", dict: "a table", list: "an array", type(None): "null"}
    return names.get(type(value), type(value).__name__)


#: what users call the fields of the format, by the paper's symbol they mean (for suggestions)
SYNONYMS = {
    "tension": "sigma",
    "stress": "sigma",
    "T": "sigma",
    "sig": "sigma",
    "density": "mu",
    "rho": "mu",
    "mass_per_length": "mu",
    "lineal_density": "mu",
    "m": "mu",
    "position": "X",
    "pos": "X",
    "x": "X",
    "r": "X",
    "velocity": "X_t",
    "vel": "X_t",
    "v": "X_t",
    "u": "X_t",
    "tangent": "X_s",
    "t_hat": "X_s",
    "curvature": "X_ss",
    "kappa": "X_ss",
    "speed": "s0_dot",
    "s_dot": "s0_dot",
    "sdot": "s0_dot",
    "c": "s0_dot",
    "front_speed": "s0_dot",
    "bending_stiffness": "B",
    "bending_modulus": "B",
    "EI": "B",
    "stiffness": "B",
    "rotary_inertia": "M",
    "inertia": "M",
    "J": "M",
    "time": "t",
    "times": "t",
    "force": "P",
    "torque": "R",
    "couple": "R",
    "power": "E",
    "unit": "units",
    "mks": "SI",
    "metric": "SI",
}


def _fold(name: str) -> str:
    return name.lower().replace("_", "").replace("-", "").replace(" ", "")


def suggest(name: str, known: Iterable[str]) -> str:
    """`` (did you mean 'mass'?)`` when a known name is close to ``name``, else ``""``: the same
    name but for case and underscores (``x_s``: ``X_s``), a synonym of a known field
    (``tension``: ``sigma``), or a near spelling. Long names (untrusted input) get none."""
    import difflib

    known = list(known)
    name = str(name)
    if len(name) > 100:
        return ""
    folded = {_fold(k): k for k in known}
    close = folded.get(_fold(name))
    if close is None:
        alias = SYNONYMS.get(name, SYNONYMS.get(name.lower()))
        close = alias if alias in known else None
    if close is None:
        matches = difflib.get_close_matches(name, known, n=1)
        close = matches[0] if matches else None
    return f" (did you mean {close!r}?)" if close else ""


def _names(known: Iterable[str]) -> str:
    names = list(known)
    return ", ".join(names[:-1]) + f" or {names[-1]}" if len(names) > 1 else "".join(names)


def _number(value: Any, field: str, index: tuple[int, ...] = ()) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise JumpcheckError(f"expected a number, got {describe(value)}", field=field, index=index)
    try:
        number = float(value)
    except OverflowError:
        number = float("inf")
    if not np.isfinite(number):
        raise JumpcheckError("not a finite number", field=field, index=index)
    return number


def parse_declarations(
    values: Mapping[str, Any] | Iterable[str],
    known: Mapping[str, SupplyInfo | Ambiguous],
    *,
    field: str = "expect",
) -> dict[str, Any]:
    """Declared supplies from a mapping (``{"P": 0, "E": [0.5]}``) or from the command line's
    ``NAME=V[,V...]`` texts (``("P=0,E=0",)``, ``("P=1,2,3",)``), checked against ``known``.

    The one parser behind ``--expect``, ``check(expect=...)`` and the
    configuration's ``expect`` table; a problem is a JumpcheckError located
    under ``field``. A vector takes one number (every component: ``P = 0``),
    two (x, y) or three; a scalar one; an array of per-sample values is
    accepted as a file's ``supplies`` block would take it.
    """
    mapping = values if isinstance(values, Mapping) else parse_assignments(values, field=field)
    out: dict[str, Any] = {}
    for name, value in mapping.items():
        where = f"{field}.{name}"
        if name not in known:
            raise JumpcheckError(f"unknown supply (expected {_names(known)})", field=where)
        info = known[name]
        if isinstance(value, Pending):
            value = value.value
        if isinstance(info, Ambiguous):
            # valid as one of its kinds at least; each body reads it as its own (resolve)
            errors = []
            for row in info.rows:
                try:
                    parse_declarations({name: value}, {name: row}, field=field)
                except JumpcheckError as err:
                    errors.append(err)
            if len(errors) == len(info.rows):
                raise errors[0]
            out[name] = Pending(value, where)
            continue
        if isinstance(value, (list, tuple)) and all(not isinstance(v, (list, tuple)) for v in value):
            numbers = [_number(v, where, (i,)) for i, v in enumerate(value)]
            if info.kind == "scalar" and len(numbers) != 1:
                raise JumpcheckError(f"{name} takes one number", field=where)
            if info.kind == "vector" and len(numbers) not in (1, 2, 3):
                raise JumpcheckError(f"{name} takes 1 (every component), 2 or 3 numbers", field=where)
            value = numbers
        elif not isinstance(value, (list, tuple, np.ndarray)):
            value = _number(value, where)
        try:
            out[name] = declared_value(info, value)
        except JumpcheckError as err:
            raise err.within(where) from None
    return out


def parse_assignments(texts: Iterable[str], *, field: str = "expect") -> dict[str, list[float]]:
    """``NAME=V[,V...]`` texts (repeatable) as a mapping: ``("P=1,2,3", "E=0")`` is
    ``{"P": [1, 2, 3], "E": [0]}`` and ``("P=0,E=0",)`` is ``{"P": [0], "E": [0]}``."""
    out: dict[str, list[float]] = {}
    current = None
    for text in texts:
        for token in text.split(","):
            token = token.strip()
            if "=" in token:
                current, _, token = token.partition("=")
                current = current.strip()
                out[current] = []
            if current is None:
                raise JumpcheckError(f"{text!r}: expected NAME=VALUE, e.g. P=0,E=0", field=field)
            try:
                out[current].append(float(token))
            except ValueError:
                raise JumpcheckError(f"{text!r}: {token!r} is not a number", field=field) from None
    return out


def parse_boosts(values: Iterable[Any], *, field: str = "boosts") -> tuple[tuple[float, float, float], ...]:
    """Boost velocities, each ``"CX,CY[,CZ]"`` (the command line) or a list of 2 or 3 numbers
    (the configuration); z = 0 when two are given."""
    out: list[tuple[float, float, float]] = []
    for i, value in enumerate(values):
        if isinstance(value, str):
            parts = value.split(",")
            if len(parts) not in (2, 3):
                raise JumpcheckError(f"{value!r}: expected CX,CY[,CZ] (2 or 3 numbers)", field=field)
            try:
                numbers = [float(p) for p in parts]
            except ValueError:
                raise JumpcheckError(f"{value!r}: expected CX,CY[,CZ] numbers", field=field) from None
            if not all(np.isfinite(numbers)):
                raise JumpcheckError(f"{value!r}: not finite numbers", field=field)
        else:
            if isinstance(value, np.ndarray):
                value = value.tolist()
            if not isinstance(value, (list, tuple)) or len(value) not in (2, 3):
                raise JumpcheckError("expected [cx, cy, cz] (2 or 3 numbers)", field=field, index=(i,))
            numbers = [_number(c, field, (i, j)) for j, c in enumerate(value)]
        out.append((numbers[0], numbers[1], numbers[2] if len(numbers) == 3 else 0.0))
    return tuple(out)


#: the agents a name can give (a velocity is given as numbers instead); see kernels.supplies.AGENTS
AGENT_NAMES = ("plus", "minus", "mean", "discontinuity")
#: the further names a sheet tip's agent may have (docs/reference/tips.md §2): the tip itself,
#: the ds-weighted mean velocity of its smallest contour, and ``arm:NAME``, that arm's material
TIP_AGENT_NAMES = ("tip", "contour-mean", "arm:NAME")


def parse_agent(value: Any, *, field: str = "agent") -> str | np.ndarray:
    """An agent: one of :data:`AGENT_NAMES` or :data:`TIP_AGENT_NAMES` (a sheet tip's; which a
    body accepts is its evaluation's to say), or its velocity (``"VX,VY[,VZ]"``, 2-3 numbers, or
    an array of them per sample)."""
    if isinstance(value, str) and (
        value in AGENT_NAMES or value in TIP_AGENT_NAMES[:2] or (value.startswith("arm:") and value[4:])
    ):
        return value
    if isinstance(value, np.ndarray):
        from ._arrays import coerce

        try:
            return coerce(value, "vector")
        except JumpcheckError as err:
            raise err.within(field) from None
    if isinstance(value, str) and not any(c.isdigit() for c in value):
        names = ", ".join(AGENT_NAMES)
        tips = ", ".join(TIP_AGENT_NAMES)
        raise JumpcheckError(
            f"unknown agent {value!r}{suggest(value, (*AGENT_NAMES, *TIP_AGENT_NAMES[:2]))} (one of "
            f"{names}; for a sheet tip {tips}; or a velocity VX,VY[,VZ])",
            field=field,
        )
    (velocity,) = parse_boosts([value], field=field)
    return np.array([velocity])


def check_ids(values: Iterable[Any], known: Iterable[str], *, field: str) -> tuple[str, ...]:
    """``values`` as check ids, each one of ``known``; a JumpcheckError located under ``field``."""
    known = set(known)
    out = []
    for i, value in enumerate(values):
        if not isinstance(value, str):
            raise JumpcheckError(f"expected a check id, got {describe(value)}", field=field, index=(i,))
        if value not in known:
            raise JumpcheckError(
                f"unknown check id {value!r}{suggest(value, known)}", field=field, index=(i,)
            )
        out.append(value)
    return tuple(out)


__all__ = [
    "AGENT_NAMES",
    "DISSIPATION",
    "STANDARD",
    "SYNONYMS",
    "A",
    "Ambiguous",
    "Boost",
    "CheckInfo",
    "D",
    "E",
    "F_ext",
    "G",
    "P",
    "Pending",
    "R",
    "SupplyInfo",
    "W",
    "bulk_momentum",
    "check_ids",
    "declarable",
    "declared_value",
    "describe",
    "parse_agent",
    "parse_assignments",
    "parse_boosts",
    "parse_declarations",
    "resolve",
    "shared_first",
    "suggest",
    "with_supplies",
]
