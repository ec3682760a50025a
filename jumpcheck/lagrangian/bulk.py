"""The bulk Euler–Lagrange equation of a model as a residual of field documents, with its
first-order sensitivities, compiled by the model's code generator.

Field extraction (:mod:`jumpcheck.extraction._bulk`) checks that the fields
solve the body's bulk equations where the one-sided limits come from. For a
model the equation is the derivation's ``bulk.X`` (``Derivation.bulk["X"]``,
e.g. ``mu X_tt − ∂s(sigma/lambda X_s)`` of the extensible string, eq.
``bulkmomentum`` for the string), evaluated at the nodes of a window from
polynomial fits of its jets (``X_s``, ``X_ss``, ``X_tt`` …, and of scalar
fields such as ``sigma``, ``sigma_s``). Its uncertainty propagates each
jet's fit error to first order, which needs the equation's derivative with
respect to each jet: derived here symbolically (:func:`sensitivities`,
through the named quantities and laws by the chain rule) and compiled as
scalar coefficients into one kernel beside the equation's own, so no code
of a model's is involved.

A law's symbol (the extensible string's tension) is not an input: the bulk
equation uses the law (``sigma = ∂U/∂lambda`` at the fitted stretch), as the
derivation does for its derivative ``sigma_s``; a recorded tension is
checked against the law by ``constitutive`` at the discontinuity.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from typing import Any

import numpy as np
import sympy as sp

from ..errors import JumpcheckError
from .calculus import Calculus
from .codegen import compile_conditions
from .derivation import Condition, Derivation, inputs
from .model import Vec, gram_info, parse_jet

#: the condition of the position's bulk equation
BULK = "bulk.X"


def sensitivities(calc: Calculus, f: Vec, name: str, vector: bool) -> dict[tuple[str, ...], sp.Expr]:
    """The derivative of the vector expression ``f = Σ_v c_v v`` with respect to one input, as
    scalar coefficients (the model's dot products make it a short sum):

    - a vector input ``u``: ``D_u f[δu] = c_u δu + Σ_{v,w} a_vw (w·δu) v``, returned as
      ``{(): c_u, (v, w): a_vw}`` — a coefficient depends on ``u`` through its dot products,
      ``δ(u·w) = w·δu`` and ``δ(u·u) = 2 u·δu``, and on the named quantities and laws by the
      chain rule (:meth:`Calculus.partial`);
    - a scalar input ``q``: ``D_q f[δq] = δq Σ_v a_v v``, returned as ``{(v,): a_v}``.
    """
    out: dict[tuple[str, ...], sp.Expr] = {}
    if vector and f.terms.get(name, 0) != 0:
        out[()] = f.terms[name]
    for v, c in f.terms.items():
        if not vector:
            a = sp.expand(calc.partial(c, sp.Symbol(name, real=True)))
            if a != 0:
                out[(v,)] = a
            continue
        for g in calc.base_symbols(c):
            info = gram_info(g)
            if info is None or name not in (info.u, info.w):
                continue
            w = info.w if info.u == name else info.u
            a = sp.expand(calc.partial(c, g) * (2 if w == name else 1))
            if a != 0:
                out[(v, w)] = out.get((v, w), 0) + a
    return out


@dataclasses.dataclass(frozen=True)
class DerivedBalance:
    """The bulk residual of a model, for :func:`jumpcheck.extraction._bulk.bulk_momentum`.

    ``shape``: the highest s-derivative of X the equation takes at fixed time (from fits of
    ``fields.X``); ``rates``: time order i -> the s-derivatives of ``∂t^i X`` it takes (from
    fits of the node accelerations); ``scalars``: scalar field -> its s-derivatives (fits of
    ``fields.<name>``).
    """

    derivation: Derivation
    shape: int
    rates: dict[int, tuple[int, ...]]
    scalars: dict[str, tuple[int, ...]]
    vectors: tuple[str, ...]
    scalar_jets: tuple[str, ...]
    #: per input, the (v, w) pairs (vectors) or (v,) (scalars) of its sensitivities
    pairs: dict[str, tuple[tuple[str, ...], ...]]
    vector_params: frozenset[str]
    #: kernels: the residual's terms and sizes; the sensitivities' coefficients
    value: Any = dataclasses.field(repr=False)
    coefficients: Any = dataclasses.field(repr=False)

    def params(self, doc: Any) -> dict[str, Any]:
        """The model's parameters from a field document (one value each)."""
        out: dict[str, Any] = {}
        for p in self.derivation.model.params.values():
            value = np.asarray(getattr(doc.params, p.name))
            out[p.name] = value[0] if p.vector else float(value.reshape(-1)[0])
        return out

    def evaluate(
        self, jets: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]], params: dict[str, Any]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The model's bulk equation (``bulk.X``: eq. bulkmomentum for the string,
        bulkmomentumelastica for the elastica) at every node of the windows, from the fitted jets
        ``{name: (value, stat, change)}`` (vectors (F, J, 3), scalars (F, J, 1)): the residual
        vector, its scale (the sum of the norms of its terms, docs/reference/spec.md §5), the statistical
        variance per component (each jet's scatter through the equation's derivative, added in quadrature)
        and the change when every fit gains a degree (to first order)."""
        base = {name: jets[name][0] for name in self.vectors}
        base.update({name: jets[name][0][..., 0] for name in self.scalar_jets})
        term = self.value.function(**base, **params)[BULK]
        coefficient = {
            key: np.asarray(t.value) for key, t in self.coefficients.function(**base, **params).items()
        }
        vectors = {**{n: v for n, v in params.items() if n in self.vector_params}, **base}
        stat2 = np.zeros_like(term.value)
        change = np.zeros_like(term.value)
        for name in self.vectors:
            _, stat, delta = jets[name]
            c = coefficient.get(f"{BULK}.c.{name}", np.zeros(()))[..., None]
            pairs = self.pairs[name]
            if not pairs:  # D f[δu] = c_u δu: one number per node
                stat2 += (c * stat) ** 2
                change += c * delta
                continue
            matrix = c[..., None] * np.eye(3)
            for v, w in pairs:
                a = coefficient[f"{BULK}.a.{name}.{v}.{w}"][..., None, None]
                matrix = matrix + a * vectors[v][..., :, None] * vectors[w][..., None, :]
            stat2 += ((matrix * stat[..., None, :]) ** 2).sum(axis=-1)
            change += np.einsum("...ck,...k->...c", matrix, delta)
        for name in self.scalar_jets:
            _, stat, delta = jets[name]
            column = sum(
                coefficient[f"{BULK}.a.{name}.{v}"][..., None] * vectors[v] for (v,) in self.pairs[name]
            )
            stat2 += (column * stat) ** 2
            change += column * delta
        return term.value, term.scale, stat2, change


@cache
def balance(d: Derivation) -> DerivedBalance:
    """The compiled bulk residual of the derivation's position (cached per derivation)."""
    model = d.model
    condition = d.conditions[BULK]
    laws = set(model.laws)
    names = sorted(inputs(d, BULK) - laws)
    vector_params = {p.name for p in model.params.values() if p.vector}
    shape = 0
    rates: dict[int, set[int]] = {}
    scalars: dict[str, set[int]] = {}
    vectors, scalar_jets = [], []
    for name in names:
        field, i, j = parse_jet(name)
        if field == "X":
            vectors.append(name)
            if i == 0:
                shape = max(shape, j)
            else:
                rates.setdefault(i, set()).add(j)
        elif field in model.multipliers and i == 0:
            scalar_jets.append(name)
            scalars.setdefault(field, set()).add(j)
        else:
            raise JumpcheckError(
                f"the bulk equation of the model {model.name} needs {name}, which field extraction "
                "does not fit (it fits the position's jets and scalar fields such as a tension)",
                field="body",
            )
    calc = Calculus(model)
    extra: dict[str, Condition] = {}
    pairs: dict[str, tuple[tuple[str, ...], ...]] = {}
    for name in [*vectors, *scalar_jets]:
        found = sensitivities(calc, condition.expression, name, name in vectors)
        pairs[name] = tuple(key for key in found if key)
        for key, expression in found.items():
            label = f"{BULK}.{'a' if key else 'c'}.{'.'.join((name, *key))}"
            what = f"∂({BULK})/∂{name}"
            extra[label] = Condition(label, "bulk", "side", False, expression, description=what)
    extended = dataclasses.replace(d, conditions={**d.conditions, **extra})
    value = compile_conditions(d, (BULK,))
    coefficients = compile_conditions(extended, tuple(extra))
    missing = set(value.required) - set(names) - {p.name for p in model.params.values()} - vector_params
    if missing:  # an input neither fitted nor a parameter (s0_dot has no place in the bulk)
        raise JumpcheckError(
            f"the bulk equation of the model {model.name} needs {sorted(missing)[0]}", field="body"
        )
    return DerivedBalance(
        d,
        shape,
        {i: tuple(sorted(js)) for i, js in sorted(rates.items())},
        {name: tuple(sorted(js)) for name, js in scalars.items()},
        tuple(vectors),
        tuple(scalar_jets),
        pairs,
        frozenset(vector_params),
        value,
        coefficients,
    )


__all__ = ["BULK", "DerivedBalance", "balance", "sensitivities"]
