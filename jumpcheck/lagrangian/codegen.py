"""Vectorized numpy kernels generated from a derivation.

For a selection of conditions, one function evaluates every one-sided
expression and the norms of its additive terms from named arrays::

    k = kernels(load_model("string"))
    side = k.side(X=X, X_s=X_s, X_t=X_t, sigma=sigma, mu=mu, s0_dot=s0_dot)
    side["momentum"]   # Term(values (sigma X_s, mu s0_dot X_t), sizes (|sigma| |X_s|, |mu s0_dot| |X_t|))

The result is the one kernel convention of :mod:`jumpcheck.kernels._jump`:
a :class:`~jumpcheck.kernels._jump.Term` whose values are the expression's
additive terms (a vector's: one per basis vector, ``c_k v_k``), summed in
order, each with its size. Vectors are ``(N, 3)``, scalars ``(N,)``; a
leading 1 broadcasts. The scalar parts (coefficients, dot products, sizes)
go through ``sympy.cse`` and sympy's numpy printer, as
``lambdify(..., cse=True)`` would; vectors are assembled as
``c_k[:, None] v_k``, so a dot product is computed once per pair of arrays
and no component is split out.

The size of a term (docs/reference/spec.md §5): a vector term ``c v`` counts ``|c| |v|``; in a
bracket (a balance or a compatibility condition) a scalar term counts its
magnitude, as the hand-written bodies' kernels do; in a one-sided residual
(a constraint and its derivatives, whose terms cancel to zero) a dot product
``u·w`` counts ``|u| |w|``, its largest possible size, so that a right angle
still sets the scale.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping
from functools import cache
from typing import Any

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from ..errors import JumpcheckError
from ..kernels._jump import Jump, Term, jump
from .derivation import Condition, Derivation, derive
from .model import GramInfo, Law, Model, Vec, gram, gram_info, parse_jet


def _col(c: Any) -> Any:
    """A coefficient ready to multiply ``(N, 3)`` rows."""
    return c[..., None] if isinstance(c, np.ndarray) else c


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


@dataclasses.dataclass(frozen=True)
class Compiled:
    """A generated kernel: the function, its source, and its inputs."""

    function: Any
    source: str
    required: tuple[str, ...]
    optional: tuple[str, ...]
    names: tuple[str, ...]


def _norm_symbol(name: str) -> sp.Symbol:
    return sp.Symbol(f"|{name}|", positive=True)


def size(expr: sp.Expr) -> sp.Expr:
    """The size of one term: ``|c| Π|u||w|`` over its dot products (docs/reference/spec.md §5)."""
    out = sp.Integer(1)
    for factor in sp.Mul.make_args(expr):
        base, exponent = factor.as_base_exp()
        info = gram_info(base) if isinstance(base, sp.Symbol) else None
        if info is not None and exponent.is_positive:
            out *= (_norm_symbol(info.u) * _norm_symbol(info.w)) ** exponent
        elif factor.is_number:
            out *= abs(factor)
        else:
            out *= sp.Abs(factor)
    return out


class _Builder:
    """Collects the scalar expressions of a kernel and prints its source."""

    def __init__(self, derivation: Derivation) -> None:
        self.d = derivation
        model = derivation.model
        self.laws = {law.symbol: law for law in model.laws.values()}
        self.quantities = {q.symbol: q for q in model.quantities.values()}
        self.params = {p.symbol for p in model.params.values() if not p.vector}
        self.vector_params = {p.name for p in model.params.values() if p.vector}
        self.safe: dict[sp.Symbol, str] = {}

    def ident(self, symbol: sp.Symbol) -> str:
        """A Python identifier for a symbol of the expressions."""
        if symbol not in self.safe:
            info = gram_info(symbol)
            if info is not None:
                name = f"_g_{info.u}__{info.w}"
            elif symbol.name.startswith("|"):
                name = f"_n_{symbol.name.strip('|')}"
            elif symbol in self.quantities or symbol in self.laws:
                name = f"_q_{symbol.name}"
            else:
                name = symbol.name
            self.safe[symbol] = name
        return self.safe[symbol]


def _needed_quantities(b: _Builder, exprs: Iterable[sp.Expr]) -> list[sp.Symbol]:
    """The quantities and laws the expressions need, in the model's declaration order."""
    need: set[sp.Symbol] = set()
    todo = [s for e in exprs for s in e.free_symbols]
    while todo:
        s = todo.pop()
        if (s in b.quantities or s in b.laws) and s not in need:
            need.add(s)
            todo.extend(
                (b.quantities[s].definition if s in b.quantities else b.laws[s].definition).free_symbols
            )
    order = [*b.quantities, *b.laws]
    return [s for s in order if s in need]


def _gram_pair(g: sp.Symbol) -> GramInfo:
    """The basis vectors of a dot-product symbol (one that :func:`gram_info` knows)."""
    info = gram_info(g)
    assert info is not None, f"{g} is a dot product of basis vectors"
    return info


def _with_norms(expr: sp.Expr) -> sp.Expr:
    """``sqrt(u·u) -> |u|`` so that a norm is computed once."""
    reps = {}
    for s in expr.free_symbols:
        info = gram_info(s)
        if info is not None and info.u == info.w:
            reps[sp.sqrt(s)] = _norm_symbol(info.u)
    return expr.subs(reps) if reps else expr


def compile_conditions(derivation: Derivation, names: tuple[str, ...]) -> Compiled:
    """Generate, compile and return the kernel of the named conditions.

    The phases: each condition's terms and their sizes become slots of one list of scalar
    expressions (:func:`_outputs`), which common-subexpression elimination reduces; the
    kernel's inputs are read off what is left (:func:`_kernel_inputs`); and the kernel's
    source is written (:func:`_kernel_source`) and compiled.
    """
    b = _Builder(derivation)
    conditions = [derivation.conditions[n] for n in names]
    outputs, scalars, vectors = _outputs(b, conditions)
    quantities = _needed_quantities(b, scalars)
    definitions = {
        s: _with_norms(b.quantities[s].definition if s in b.quantities else b.laws[s].definition)
        for s in quantities
    }
    # constitutive checks compare a given law symbol with its definition: that needs the symbol given
    checks_of_law = {
        c.name: law
        for c in conditions
        for law in b.laws.values()
        if c.check == law.check and c.expression.has(law.symbol)
    }
    replacements, reduced = sp.cse(scalars, symbols=sp.numbered_symbols("_x"), optimizations="basic")
    every = set().union(
        *(e.free_symbols for e in [*reduced, *(r for _, r in replacements), *definitions.values()])
    )
    every -= {s for s, _ in replacements}
    inputs = _kernel_inputs(b, every, definitions, quantities, vectors)
    source = _kernel_source(
        b, inputs, every, definitions, quantities, replacements, reduced, outputs, checks_of_law
    )
    namespace: dict[str, Any] = {"numpy": np, "_dot": _dot, "_col": _col, "Term": Term}
    exec(compile(source, f"<jumpcheck model {derivation.model.name}>", "exec"), namespace)
    return Compiled(namespace["kernel"], source, tuple(inputs.required), tuple(inputs.optional), names)


#: (name, kind, [(value, size slot)]): a scalar value is a slot, a vector's is (basis vector, slot)
_Output = tuple[str, str, list[tuple[Any, int]]]


def _outputs(b: _Builder, conditions: list[Condition]) -> tuple[list[_Output], list[sp.Expr], set[str]]:
    """Each condition's terms and their sizes, as slots of one list of scalar expressions; and
    the vectors the conditions name."""
    outputs: list[_Output] = []
    scalars: list[sp.Expr] = []

    def slot(expr: sp.Expr) -> int:
        scalars.append(_with_norms(sp.sympify(expr)))
        return len(scalars) - 1

    vectors: set[str] = set()
    law_checks = {law.check: law for law in b.laws.values()}
    for c in conditions:
        law = law_checks.get(c.check)
        if law is not None:
            # sigma − (its law): two terms, so that the scale is |sigma| + |law| (not the law's expansion)
            by_law = law.symbol - c.expression  # the law's value
            parts: list[tuple[Any, int]] = [
                (slot(law.symbol), slot(sp.Abs(law.symbol))),
                (slot(-by_law), slot(sp.Abs(by_law))),
            ]
            outputs.append((c.name, "scalar", parts))
            continue
        one_sided = c.scope == "side"
        if c.vector:
            sizes: dict[str, sp.Expr] = {}
            for t in c.terms:
                vector = t.vector
                assert vector is not None, "a term of a vector condition names its basis vector"
                sizes[vector] = sizes.get(vector, 0) + size(t.coefficient) * _norm_symbol(vector)
            parts = [(name, slot(coef)) for name, coef in c.expression.terms.items()]
            vectors |= set(c.expression.terms)
            outputs.append((c.name, "vector", [(p, slot(sizes[p[0]])) for p in parts]))
        else:
            terms = [t.coefficient for t in c.terms]
            parts = [(slot(t), slot(size(t) if one_sided else sp.Abs(t))) for t in terms]
            outputs.append((c.name, "scalar", parts))
    return outputs, scalars, vectors


@dataclasses.dataclass(frozen=True)
class _Inputs:
    """What the kernel takes and forms first: its keyword arguments, and its dot products."""

    required: list[str]
    optional: list[str]
    #: the Gram symbols (dot products) the expressions use
    grams: list[sp.Symbol]
    #: the vectors whose norms the expressions use (beyond the diagonal Gram symbols)
    norms: set[str]


def _kernel_inputs(
    b: _Builder,
    every: set[sp.Symbol],
    definitions: dict[sp.Symbol, sp.Expr],
    quantities: list[sp.Symbol],
    vectors: set[str],
) -> _Inputs:
    """The kernel's arguments: every vector and scalar the reduced expressions use."""
    grams = sorted((s for s in every if gram_info(s) is not None), key=str)
    norms = {s.name.strip("|") for s in every if s.name.startswith("|")}
    for g in grams:
        info = _gram_pair(g)
        if info.u == info.w:
            norms.discard(info.u)  # computed from the dot product below
    vectors = vectors | {n for g in grams for n in (_gram_pair(g).u, _gram_pair(g).w)} | norms
    scalar_inputs = {
        s
        for s in every
        if s not in definitions
        and gram_info(s) is None
        and not s.name.startswith("|")
        and not s.name.startswith("_x")
    }
    law_inputs = sorted((s for s in quantities if s in b.laws), key=str)
    required = sorted({*vectors, *(s.name for s in scalar_inputs)} - b.vector_params, key=str)
    required += sorted(v for v in vectors if v in b.vector_params)
    return _Inputs(required, [s.name for s in law_inputs], grams, norms)


def _kernel_source(
    b: _Builder,
    inputs: _Inputs,
    every: set[sp.Symbol],
    definitions: dict[sp.Symbol, sp.Expr],
    quantities: list[sp.Symbol],
    replacements: list[tuple[sp.Symbol, sp.Expr]],
    reduced: list[sp.Expr],
    outputs: list[_Output],
    checks_of_law: dict[str, Law],
) -> str:
    """The kernel's Python source: dot products and norms, quantities, the common
    subexpressions, then each output Term."""
    printer = NumPyPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})

    def code(expr: sp.Expr) -> str:
        mapping = {s: sp.Symbol(b.ident(s)) for s in expr.free_symbols}
        return printer.doprint(expr.xreplace(mapping))

    arguments = ", ".join([*inputs.required, *(f"{o}=None" for o in inputs.optional)])
    lines = [f"def kernel(*, {arguments}, **_other):"]
    lines += _norm_lines(b, inputs, every, definitions)
    for s in quantities:
        target = b.ident(s)
        if s in b.laws:
            lines.append(f"    _given_{s.name} = {s.name} is not None")
            lines.append(f"    {target} = {s.name} if _given_{s.name} else {code(definitions[s])}")
        else:
            lines.append(f"    {target} = {code(definitions[s])}")
    for s, r in replacements:
        lines.append(f"    {s.name} = {code(r)}")
    lines.append("    out = {}")
    for name, kind, parts in outputs:
        statement = _output_statement(name, kind, parts, reduced, code)
        law = checks_of_law.get(name)
        if law is not None:
            lines.append(f"    if _given_{law.symbol.name}:")
            lines.append(f"        {statement}")
        else:
            lines.append(f"    {statement}")
    lines.append("    return out")
    return "\n".join(lines) + "\n"


def _norm_lines(
    b: _Builder, inputs: _Inputs, every: set[sp.Symbol], definitions: dict[sp.Symbol, sp.Expr]
) -> list[str]:
    """The kernel's dot products, and the norms taken of them or of the vectors."""
    lines, diag_norms = [], set()
    used = every | set().union(*(e.free_symbols for e in definitions.values()))
    for g in inputs.grams:
        info = _gram_pair(g)
        lines.append(f"    {b.ident(g)} = _dot({info.u}, {info.w})")
        if info.u == info.w and _norm_symbol(info.u) in used:
            lines.append(f"    {b.ident(_norm_symbol(info.u))} = numpy.sqrt({b.ident(g)})")
            diag_norms.add(info.u)
    for n in sorted(inputs.norms - diag_norms):
        lines.append(f"    {b.ident(_norm_symbol(n))} = numpy.sqrt(_dot({n}, {n}))")
    return lines


def _output_statement(
    name: str,
    kind: str,
    parts: list[tuple[Any, int]],
    reduced: list[sp.Expr],
    code: Callable[[sp.Expr], str],
) -> str:
    """``out[name] = Term((values,), (sizes,))`` of one output."""
    values, sizes = [], []
    for value, size_slot in parts:
        if kind == "vector":
            vec, i = value
            coefficient = reduced[i]
            values.append(vec if coefficient == 1 else f"_col({code(coefficient)}) * {vec}")
        else:
            values.append(code(reduced[value]))
        sizes.append(code(reduced[size_slot]))
    if not values:  # an expression that vanishes identically
        values = sizes = ["numpy.zeros((1, 3))" if kind == "vector" else "numpy.zeros(1)"]
    return f"out[{name!r}] = Term(({', '.join(values)},), ({', '.join(sizes)},))"


class Kernels:
    """The numpy kernels of one model (compiled on first use per selection, then cached)."""

    def __init__(self, derivation: Derivation) -> None:
        self.derivation = derivation
        self._compiled: dict[tuple[str, ...], Compiled] = {}

    @property
    def default(self) -> tuple[str, ...]:
        """The conditions at the discontinuity, except the smooth forms (which take the continuous
        fields' mean); the bulk residuals (``bulk.X``) are selected by name."""
        return tuple(
            n
            for n in self.derivation.conditions
            if n not in ("momentum_smooth", "energy_smooth") and not n.startswith("bulk.")
        )

    def compiled(self, names: Iterable[str] | None = None) -> Compiled:
        key = tuple(names) if names is not None else self.default
        unknown = [n for n in key if n not in self.derivation.conditions]
        if unknown:
            raise JumpcheckError(f"the model {self.derivation.model.name} has no condition {unknown[0]!r}")
        if key not in self._compiled:
            self._compiled[key] = compile_conditions(self.derivation, key)
        return self._compiled[key]

    def side(self, names: Iterable[str] | None = None, **arrays: Any) -> dict[str, Term]:
        """Every selected one-sided expression of one side: ``{name: Term(value, sizes)}``.

        A law's symbol (the extensible string's ``sigma``) is optional: without
        it the law gives it, and its ``constitutive`` check is left out.
        """
        c = self.compiled(names)
        missing = [n for n in c.required if arrays.get(n) is None]
        if missing:
            raise JumpcheckError(
                f"the model {self.derivation.model.name} needs {missing[0]}", field=missing[0]
            )
        return c.function(**arrays)

    def brackets(
        self,
        plus: Mapping[str, Any],
        minus: Mapping[str, Any],
        names: Iterable[str] | None = None,
        **common: Any,
    ) -> dict[str, Jump]:
        """``[[q]]`` of every bracket condition and ``q±`` of every one-sided one (suffixed ``+``/``-``)."""
        p = self.side(names, **{**common, **plus})
        m = self.side(names, **{**common, **minus})
        out: dict[str, Jump] = {}
        for name, term in p.items():
            if self.derivation.conditions[name].scope == "bracket":
                out[name] = jump(term, m[name])
            else:
                out[name + "+"] = Jump(term.value, term.scale)
        for name, term in m.items():
            if self.derivation.conditions[name].scope == "side":
                out[name + "-"] = Jump(term.value, term.scale)
        return out

    def source(self, names: Iterable[str] | None = None) -> str:
        """The generated Python source of a selection (for inspection)."""
        return self.compiled(names).source


@cache
def _kernels(derivation: Derivation) -> Kernels:
    return Kernels(derivation)


def kernels(model: Model | Derivation) -> Kernels:
    """The kernels of a model (cached per model)."""
    return _kernels(model if isinstance(model, Derivation) else derive(model))


def inputs_of(
    derivation: Derivation, names: Iterable[str] | None = None
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(required, optional) keyword inputs of a selection's kernel."""
    c = kernels(derivation).compiled(names)
    return c.required, c.optional


__all__ = ["Compiled", "Kernels", "Vec", "gram", "inputs_of", "kernels", "parse_jet", "size"]
