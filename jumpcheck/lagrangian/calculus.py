"""Differentiation on the jet of a model: partial derivatives with respect to jet
variables (through the named quantities, by the chain rule) and total
derivatives ``D_s``, ``D_t`` along the body.

Scalars are sympy expressions in dot-product symbols (``X_s·X_t``), scalar
jets (``sigma``, ``sigma_s``), parameters and named quantities; vectors are
:class:`~jumpcheck.lagrangian.model.Vec`. Both kinds go through the same
functions (:func:`Calculus.total`, :func:`scale`, :func:`add`).
"""

from __future__ import annotations

from typing import Any

import sympy as sp

from ..errors import JumpcheckError
from .model import S0_DOT, Model, Vec, dot, gram, gram_info, jet_name, parse_jet


def add(a: Any, b: Any) -> Any:
    """``a + b`` of two scalars or two vectors."""
    return a + b


def scale(a: Any, factor: Any) -> Any:
    """``factor a`` of a scalar or a vector."""
    return a * factor


def zero(vector: bool) -> Any:
    return Vec() if vector else sp.Integer(0)


def pair(a: Any, b: Any) -> sp.Expr:
    """``a·b`` of two vectors, or ``a b`` of two scalars (a field's value times its variation)."""
    return dot(a, b) if isinstance(a, Vec) else a * b


class Calculus:
    """The chain rule and total derivatives for one model."""

    def __init__(self, model: Model) -> None:
        self.model = model
        self.definitions: dict[sp.Symbol, sp.Expr] = {
            q.symbol: q.definition for q in model.quantities.values()
        }
        self.definitions.update({law.symbol: law.definition for law in model.laws.values()})
        #: (energy, variable) -> the law's symbol that names that derivative
        self.named = {(law.energy, law.variable): law.symbol for law in model.laws.values()}
        self.params = {p.symbol for p in model.params.values() if not p.vector}
        self.vector_params = {p.name for p in model.params.values() if p.vector}
        self.vector_fields = {f.name for f in model.fields.values() if f.vector}
        self.scalar_fields = set(model.scalar_fields())
        # restore named quantities in derived expressions: innermost definitions first
        self._restore = [(q.definition, q.symbol) for q in model.quantities.values()]

    # --- what a symbol is ----------------------------------------------------------------------

    def kind(self, symbol: sp.Symbol) -> str:
        if symbol in self.params:
            return "param"
        if symbol == S0_DOT:
            return "s0_dot"
        if symbol in self.definitions:
            return "quantity"
        if (info := gram_info(symbol)) is not None:
            if all(self.is_basis(n) for n in (info.u, info.w)):
                return "gram"
            return "unknown"
        field, _, _ = parse_jet(symbol.name)
        if field in self.scalar_fields and symbol.is_real:
            return "scalar_jet"
        return "unknown"

    def is_basis(self, name: str) -> bool:
        return name in self.vector_params or parse_jet(name)[0] in self.vector_fields

    def check_symbols(self, expr: sp.Expr, where: str) -> None:
        """Every symbol of ``expr`` must be declared by the model."""
        for symbol in sorted(expr.free_symbols, key=str):
            if self.kind(symbol) == "unknown":
                raise JumpcheckError(
                    f"the density uses {symbol}, which the model does not declare "
                    "(declare it with model.param, model.field, model.multiplier or model.quantity)",
                    source=self.model.source,
                    field=where,
                )

    def base_symbols(self, expr: sp.Expr) -> set[sp.Symbol]:
        """The symbols of ``expr`` with every named quantity replaced by its definition's symbols."""
        out: set[sp.Symbol] = set()
        todo = list(expr.free_symbols)
        while todo:
            s = todo.pop()
            if s in self.definitions:
                todo.extend(self.definitions[s].free_symbols)
            elif s not in out:
                out.add(s)
        return out

    # --- partial derivatives -------------------------------------------------------------------

    def _named_partial(self, q: sp.Symbol, r: sp.Symbol) -> sp.Expr:
        return self.named.get((q, r)) or sp.diff(self.definitions[q], r)

    def partial(self, expr: sp.Expr, symbol: sp.Symbol) -> sp.Expr:
        """``∂expr/∂symbol`` with the named quantities differentiated by the chain rule."""
        out = sp.diff(expr, symbol)
        for q in expr.free_symbols & self.definitions.keys():
            out += sp.diff(expr, q) * self._quantity_partial(q, symbol)
        return out

    def _quantity_partial(self, q: sp.Symbol, symbol: sp.Symbol) -> sp.Expr:
        definition = self.definitions[q]
        out = sp.diff(definition, symbol)
        for r in definition.free_symbols & self.definitions.keys():
            out += self._named_partial(q, r) * self._quantity_partial(r, symbol)
        return out

    def gradient(self, expr: sp.Expr, name: str, basis: set[str]) -> Vec:
        """``∂expr/∂v`` for the basis vector ``v = name``: ``Σ_w ∂expr/∂(v·w) w`` (twice for w = v)."""
        out: dict[str, sp.Expr] = {}
        for w in basis:
            g = gram(name, w)
            d = self.partial(expr, g)
            if d != 0:
                out[w] = out.get(w, 0) + (2 * d if w == name else d)
        return Vec(out)

    # --- total derivatives along the body --------------------------------------------------------

    def shift(self, name: str, direction: str) -> Vec:
        """``D name`` of a basis vector: the next jet, or 0 for a constant vector."""
        if name in self.vector_params:
            return Vec()
        field, i, j = parse_jet(name)
        return Vec.basis(jet_name(field, i + (direction == "t"), j + (direction == "s")))

    def _total_symbol(self, symbol: sp.Symbol, direction: str) -> sp.Expr:
        kind = self.kind(symbol)
        if kind == "param":
            return sp.Integer(0)
        info = gram_info(symbol)
        if kind == "gram" and info is not None:
            u, w = Vec.basis(info.u), Vec.basis(info.w)
            return dot(self.shift(info.u, direction), w) + dot(u, self.shift(info.w, direction))
        if kind == "scalar_jet":
            field, i, j = parse_jet(symbol.name)
            return sp.Symbol(jet_name(field, i + (direction == "t"), j + (direction == "s")), real=True)
        if kind == "quantity":
            definition = self.definitions[symbol]
            return sp.Add(
                *(
                    self._named_partial(symbol, r) * self._total_symbol(r, direction)
                    for r in definition.free_symbols
                )
            )
        raise JumpcheckError(f"cannot differentiate {symbol} along the body", source=self.model.source)

    def total(self, x: Any, direction: str) -> Any:
        """The total derivative ``D_s x`` or ``D_t x`` of a scalar or a vector."""
        if isinstance(x, Vec):
            out = Vec()
            for name, c in x.terms.items():
                out = out + Vec.basis(name) * self.total(c, direction) + self.shift(name, direction) * c
            return out
        x = sp.sympify(x)
        return sp.Add(*(sp.diff(x, s) * self._total_symbol(s, direction) for s in x.free_symbols))

    def totals(self, x: Any, i: int, j: int) -> Any:
        """``D_t^i D_s^j x``."""
        for _ in range(i):
            x = self.total(x, "t")
        for _ in range(j):
            x = self.total(x, "s")
        return x

    # --- tidying ---------------------------------------------------------------------------------

    def restore(self, x: Any) -> Any:
        """``x`` expanded, named quantities put back for their definitions (``sqrt(X_s·X_s) → lambda``)."""
        if isinstance(x, Vec):
            return x.map(self.restore)
        x = sp.expand(sp.sympify(x))
        for definition, symbol in self._restore:
            x = x.subs(definition, symbol)
        return sp.expand(x)


__all__ = [
    "Calculus",
    "add",
    "pair",
    "scale",
    "zero",
]
