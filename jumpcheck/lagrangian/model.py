"""The language of a model file: fields along a curve, parameters, a Lagrangian density.

A model declares, with sympy, what the seed paper writes down before it varies
an action: the body's fields along the material curve ``s`` (the position
``X`` in E³, optionally more scalar or vector fields), its parameters, the
Lagrangian density ``ℒ`` in terms of the jet variables (``X_t``, ``X_s``,
``X_ss``, ``X_ts`` …), and its constraints with their multipliers (the
string's inextensibility with ``sigma``)::

    from jumpcheck.lagrangian import Model, dot, norm

    model = Model("string", section="A point discontinuity in a string")
    mu = model.param("mu", "mass per length", sign="positive")
    X = model.position()
    sigma = model.multiplier(
        "sigma", "tension", constraint=dot(X.s, X.s) - 1, check="inextensibility", residual=norm(X.s) - 1
    )
    model.density((mu * dot(X.t, X.t) - sigma * (dot(X.s, X.s) - 1)) / 2)  # eq. stringaction

Vectors are combined with ``+``, ``-`` and scalar factors and enter the
density only through :func:`dot` and :func:`norm`, so every density is
rotation invariant. Internally a dot product of two jet vectors is one real
symbol (``X_s·X_t``): the derivation differentiates with respect to these
and rebuilds vectors from them (``∂(u·w)/∂u = w``), which keeps every derived
expression a short sum of readable terms.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable, Iterable
from typing import Any

import sympy as sp

from ..errors import JumpcheckError

#: the speed of the discontinuity through the material coordinate, ∂t s0
S0_DOT = sp.Symbol("s0_dot", real=True)

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9]*\Z")
_TANGENT = ("free", "continuous", "either")


def jet_name(field: str, i: int, j: int) -> str:
    """``∂t^i ∂s^j`` of ``field`` in the spec's spelling: ``X_ts``, ``X_tts``, ``sigma_s``."""
    return field if i + j == 0 else f"{field}_{'t' * i}{'s' * j}"


def parse_jet(name: str) -> tuple[str, int, int]:
    """``(field, i, j)`` of a jet name (the inverse of :func:`jet_name`)."""
    field, _, suffix = name.partition("_")
    return field, suffix.count("t"), suffix.count("s")


def _order(name: str) -> tuple[int, int, str]:
    field, i, j = parse_jet(name)
    return (i + j, i, field)


@dataclasses.dataclass(frozen=True)
class GramInfo:
    """What a dot-product symbol stands for."""

    u: str
    w: str


_GRAM: dict[sp.Symbol, GramInfo] = {}


def gram(u: str, w: str) -> sp.Symbol:
    """The real symbol ``u·w`` of two basis vectors (canonical order: lower jets first)."""
    u, w = sorted((u, w), key=_order)
    symbol = (
        sp.Symbol(f"{u}·{w}", real=True, nonnegative=True) if u == w else sp.Symbol(f"{u}·{w}", real=True)
    )
    _GRAM.setdefault(symbol, GramInfo(u, w))
    return symbol


def gram_info(symbol: sp.Symbol) -> GramInfo | None:
    """``(u, w)`` when ``symbol`` is a dot product of basis vectors, else None."""
    return _GRAM.get(symbol)


class Vec:
    """A vector in E³: a linear combination ``Σ c_k v_k`` of named basis vectors.

    The basis vectors are the jets of the model's vector fields (``X``, ``X_s``,
    ``X_ts`` …) and its constant vector parameters; the coefficients are sympy
    scalars.
    """

    __slots__ = ("terms",)

    def __init__(self, terms: dict[str, Any] | None = None) -> None:
        clean: dict[str, sp.Expr] = {}
        for name, c in (terms or {}).items():
            c = sp.sympify(c)
            if c != 0:
                clean[name] = c
        self.terms = clean

    @staticmethod
    def basis(name: str) -> Vec:
        return Vec({name: sp.Integer(1)})

    def _combine(self, other: Vec, sign: int) -> Vec:
        other = other.value if isinstance(other, Field) else other
        if not isinstance(other, Vec):
            raise TypeError("a vector can only be added to a vector")
        out = dict(self.terms)
        for name, c in other.terms.items():
            out[name] = out.get(name, 0) + sign * c
        return Vec(out)

    def __add__(self, other: Vec) -> Vec:
        return self._combine(other, 1)

    def __sub__(self, other: Vec) -> Vec:
        return self._combine(other, -1)

    def __neg__(self) -> Vec:
        return Vec({k: -c for k, c in self.terms.items()})

    def __mul__(self, factor: Any) -> Vec:
        if isinstance(factor, Vec):
            raise TypeError("use dot(u, w) for the product of two vectors")
        return Vec({k: c * factor for k, c in self.terms.items()})

    __rmul__ = __mul__

    def __truediv__(self, factor: Any) -> Vec:
        return self * (1 / sp.sympify(factor))

    def dot(self, other: Vec) -> sp.Expr:
        return dot(self, other)

    def map(self, fn: Callable[[Any], Any]) -> Vec:
        """The vector with ``fn`` applied to every coefficient."""
        return Vec({k: fn(c) for k, c in self.terms.items()})

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Vec) and self.terms == other.terms

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.terms.items(), key=lambda kv: kv[0])))

    def __repr__(self) -> str:
        return " + ".join(f"({c})*{k}" for k, c in self.terms.items()) or "0"


def dot(u: Vec, w: Vec) -> sp.Expr:
    """``u·w``, bilinear in the basis vectors (a vector field stands for its value)."""
    u = u.value if isinstance(u, Field) else u
    w = w.value if isinstance(w, Field) else w
    if not isinstance(u, Vec) or not isinstance(w, Vec):
        raise TypeError("dot() takes two vectors (fields' jets such as X.s, or vector parameters)")
    return sp.Add(*(a * b * gram(p, q) for p, a in u.terms.items() for q, b in w.terms.items()))


def norm(u: Vec) -> sp.Expr:
    """``|u| = sqrt(u·u)``."""
    return sp.sqrt(dot(u, u))


class Field:
    """A field along the curve; ``F.s``, ``F.t``, ``F.ts``, ``F.ss``, ``F.sss`` … are its jets.

    ``F.jet(i, j)`` is ``∂t^i ∂s^j F``. A vector field's jets are :class:`Vec`,
    a scalar field's are sympy symbols.
    """

    def __init__(self, name: str, vector: bool) -> None:
        self.name = name
        self.vector = vector

    def jet(self, i: int = 0, j: int = 0) -> Any:
        name = jet_name(self.name, i, j)
        return Vec.basis(name) if self.vector else sp.Symbol(name, real=True)

    @property
    def value(self) -> Any:
        return self.jet()

    def __getattr__(self, suffix: str) -> Any:
        if suffix and set(suffix) <= {"s", "t"}:
            return self.jet(suffix.count("t"), suffix.count("s"))
        raise AttributeError(suffix)


@dataclasses.dataclass(frozen=True)
class Param:
    name: str
    doc: str
    sign: str | None
    vector: bool
    symbol: Any


@dataclasses.dataclass(frozen=True)
class FieldInfo:
    """A field of the model; ``supplies`` name the brackets conjugate to ``∂s^m δF``."""

    name: str
    doc: str
    vector: bool
    #: the supplies conjugate to δF, ∂sδF, ∂s²δF …
    supplies: tuple[str, ...]
    #: the orders k of ∂s^k F that are continuous at the discontinuity (0: F itself)
    continuous: tuple[int, ...]


@dataclasses.dataclass(frozen=True)
class Multiplier:
    """A Lagrange multiplier: a scalar field whose density term enforces ``constraint = 0``."""

    symbol: sp.Symbol
    doc: str
    constraint: sp.Expr
    check: str
    residual: sp.Expr


@dataclasses.dataclass(frozen=True)
class Quantity:
    """A named scalar defined by an expression (``lambda = |X_s|``, ``U = ½ EA (lambda − 1)²``)."""

    symbol: sp.Symbol
    definition: sp.Expr
    doc: str


@dataclasses.dataclass(frozen=True)
class Law:
    """``symbol = ∂ energy/∂ variable`` (the tension ``sigma = dU/dlambda``).

    The symbol replaces that derivative wherever the derivation meets it; the
    document may give it per side (``optional``), and then the check ``check``
    compares it with the law.
    """

    symbol: sp.Symbol
    energy: sp.Symbol
    variable: sp.Symbol
    definition: sp.Expr
    doc: str
    check: str


class Model:
    """A body described by its Lagrangian density (see the module docstring).

    ``tangent``: ``"free"`` (the tangent may jump: a kink), ``"continuous"``
    (``[[X_s]] = 0`` is required: the checks ``tangent_continuity`` and
    ``tangent_rate_compatibility``, and the conditions take their smooth form),
    or ``"either"`` (both are derived; the smooth form and the tangent-rate
    compatibility apply where the data's tangent is continuous, as for the
    seed's elastica).
    """

    def __init__(
        self, name: str, doc: str = "", *, section: str = "", tangent: str = "free", reservoir: bool = False
    ) -> None:
        if tangent not in _TANGENT:
            raise JumpcheckError(
                f"tangent must be one of {', '.join(_TANGENT)}, got {tangent!r}", field="tangent"
            )
        self.name = name
        self.doc = doc
        self.section = section
        self.tangent = tangent
        #: whether a side may be a reservoir (a heap at rest: only X_t and the scalars are given)
        self.reservoir = reservoir
        self.params: dict[str, Param] = {}
        self.fields: dict[str, FieldInfo] = {}
        self.multipliers: dict[str, Multiplier] = {}
        self.quantities: dict[str, Quantity] = {}
        self.laws: dict[str, Law] = {}
        self.lagrangian: sp.Expr | None = None
        #: where the model was loaded from (set by the loader)
        self.source: str | None = None
        #: (terms, depth) of each named quantity's definition (jumpcheck.lagrangian.bounds)
        self._sizes: dict[sp.Symbol, tuple[int, int]] = {}

    def _bounded(self, expr: Any, where: str) -> sp.Expr:
        """``expr`` as a sympy expression, measured against the derivation's bounds before
        anything differentiates or expands it (see :mod:`jumpcheck.lagrangian.bounds`)."""
        from .bounds import measure

        expr = sp.sympify(expr)
        measure(expr, where, self._sizes, source=self.source)
        return expr

    # --- declarations -------------------------------------------------------------------------

    def _claim(self, name: object) -> None:
        if not isinstance(name, str) or not _NAME.match(name):
            raise JumpcheckError(
                f"{name!r} is not a valid name (letters and digits, starting with a letter, no '_')",
                source=self.source,
                field="name",
            )
        taken = {*self.params, *self.fields, *self.multipliers, *self.quantities, *self.laws}
        if name in taken or name in ("s0", "t", "s"):
            raise JumpcheckError(f"the name {name!r} is declared twice", source=self.source, field=name)

    def param(self, name: str, doc: str = "", *, sign: str | None = None) -> sp.Symbol:
        """A scalar material parameter (uniform; a side may give its own value)."""
        self._claim(name)
        if sign not in (None, "positive", "nonnegative"):
            raise JumpcheckError(
                "sign must be 'positive', 'nonnegative' or None", source=self.source, field=name
            )
        symbol = sp.Symbol(name, real=True)
        self.params[name] = Param(name, doc, sign, False, symbol)
        return symbol

    def vector_param(self, name: str, doc: str = "") -> Vec:
        """A constant vector in E³ (a direction of gravity, a foundation's axis …)."""
        self._claim(name)
        vec = Vec.basis(name)
        self.params[name] = Param(name, doc, None, True, vec)
        return vec

    def position(
        self,
        doc: str = "position of the material point s",
        *,
        continuous: Iterable[int] | None = None,
        supplies: tuple[str, ...] = ("P", "R"),
    ) -> Field:
        """The position ``X(s, t)`` in E³; its supplies are the force ``P`` and the couple ``R``.

        ``X`` is continuous at the discontinuity; so is ``X_s`` when the model's
        tangent is ``"continuous"``.
        """
        if continuous is None:
            continuous = (0, 1) if self.tangent == "continuous" else (0,)
        return self.field("X", doc, vector=True, continuous=continuous, supplies=supplies)

    def field(
        self,
        name: str,
        doc: str = "",
        *,
        vector: bool = False,
        continuous: Iterable[int] = (0,),
        supplies: tuple[str, ...] | None = None,
    ) -> Field:
        """A further field along the curve (scalar unless ``vector``), continuous to the given orders."""
        self._claim(name)
        if supplies is None:
            supplies = (f"P{name}", f"R{name}")
        self.fields[name] = FieldInfo(name, doc, vector, tuple(supplies), tuple(sorted(continuous)))
        return Field(name, vector)

    def multiplier(
        self, name: str, doc: str = "", *, constraint: sp.Expr, check: str, residual: sp.Expr | None = None
    ) -> sp.Symbol:
        """A multiplier field enforcing ``constraint = 0``; write its term in the density yourself.

        ``residual`` is the form of the constraint that the check ``check``
        evaluates on each side (default: ``constraint``); the derivatives of
        ``constraint`` that the document's fields determine are checked too
        (``<check>_derivatives``).
        """
        self._claim(name)
        symbol = sp.Symbol(name, real=True)
        constraint = self._bounded(constraint, name)
        residual = self._bounded(residual, name) if residual is not None else constraint
        self.multipliers[name] = Multiplier(symbol, doc, constraint, check, residual)
        return symbol

    def quantity(self, name: str, definition: sp.Expr, doc: str = "") -> sp.Symbol:
        """A named scalar (kept by name in the derived conditions, computed by the kernels)."""
        self._claim(name)
        symbol = sp.Symbol(name, real=True)
        definition = self._bounded(definition, name)
        from .bounds import measure

        self._sizes[symbol] = measure(definition, name, self._sizes, source=self.source)
        self.quantities[name] = Quantity(symbol, definition, doc)
        return symbol

    def law(
        self, name: str, energy: sp.Symbol, variable: sp.Symbol, doc: str = "", *, check: str = "constitutive"
    ) -> sp.Symbol:
        """``name = ∂ energy / ∂ variable`` (both named quantities), e.g. the tension ``dU/dlambda``."""
        self._claim(name)
        quantities = {q.symbol: q for q in self.quantities.values()}
        if energy not in quantities or variable not in quantities:
            raise JumpcheckError(
                "a law relates two quantities declared with model.quantity", source=self.source, field=name
            )
        symbol = sp.Symbol(name, real=True)
        definition = self._bounded(sp.diff(quantities[energy].definition, variable), name)
        self.laws[name] = Law(symbol, energy, variable, definition, doc, check)
        return symbol

    def density(self, lagrangian: sp.Expr) -> None:
        """The Lagrangian density ``ℒ`` per unit (reference) length."""
        self.lagrangian = self._bounded(lagrangian, "density")

    # --- what was declared ----------------------------------------------------------------------

    def field_info(self, name: str) -> FieldInfo:
        return self.fields[name]

    def scalar_fields(self) -> list[str]:
        """Names of the scalar fields with jets: multipliers and scalar fields."""
        return [*self.multipliers, *(f.name for f in self.fields.values() if not f.vector)]

    def __repr__(self) -> str:
        return f"Model({self.name!r})"


__all__ = [
    "S0_DOT",
    "Field",
    "FieldInfo",
    "GramInfo",
    "Law",
    "Model",
    "Multiplier",
    "Param",
    "Quantity",
    "Vec",
    "dot",
    "gram",
    "gram_info",
    "jet_name",
    "norm",
    "parse_jet",
]
