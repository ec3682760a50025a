"""The bulk Euler–Lagrange equation of a model as a residual of field documents, with its
first-order sensitivities, compiled by the model's code generator.

Field extraction (:mod:`jumpcheck.extract._bulk`) checks that the fields
solve the body's bulk equations where the one-sided limits come from. For a
model the equation is the derivation's ``bulk.X`` (``Derivation.bulk["X"]``,
e.g. ``mu X_tt − ∂s(sigma/lambda X_s)`` of the extensible string, eq.
``bulkmomentum`` for the string), evaluated at the nodes of a window from
polynomial fits of its jets (``X_s``, ``X_ss``, ``X_tt`` …, and of scalar
fields such as ``sigma``, ``sigma_s``). Its uncertainty propagates each
jet's fit error to first order, which needs the equation's derivative with
respect to each jet: derived here symbolically (the directional derivative
``D_u f[du]``, through the named quantities and laws by the chain rule) and
compiled with the equation into one kernel, so no code of a model's is
involved.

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
from .derive import Condition, Derivation, inputs
from .model import Vec, gram, gram_info, parse_jet

#: the condition of the position's bulk equation
BULK = "bulk.X"


def _delta(name: str) -> str:
    """The name of the perturbation of the input ``name`` (a basis vector or a scalar)."""
    return f"d{name}"


def directional(calc: Calculus, f: Vec, name: str, vector: bool) -> Vec:
    """``D f[d name]``: the derivative of the vector expression ``f`` in the direction of a
    perturbation ``d name`` of the input ``name`` (a jet vector, or a scalar jet), linear in it.

    A coefficient depends on a vector ``u`` through its dot products: ``δ(u·w) = du·w`` and
    ``δ(u·u) = 2 u·du``; on named quantities and laws by the chain rule (:meth:`Calculus.partial`).
    """
    out = Vec()
    for v, c in f.terms.items():
        dc = sp.Integer(0)
        if vector:
            for g in calc.base_symbols(c):
                info = gram_info(g)
                if info is None or name not in (info.u, info.w):
                    continue
                other = info.w if info.u == name else info.u
                dg = 2 * gram(name, _delta(name)) if other == name else gram(_delta(name), other)
                dc += calc.partial(c, g) * dg
        else:
            dc = calc.partial(c, sp.Symbol(name, real=True)) * sp.Symbol(_delta(name), real=True)
        out = out + Vec.basis(v) * sp.expand(dc)
        if vector and v == name:
            out = out + Vec.basis(_delta(name)) * c
    return out


@dataclasses.dataclass(frozen=True)
class DerivedBalance:
    """The bulk residual of a model, for :func:`jumpcheck.extract._bulk.bulk_momentum`.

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
    value: Any = dataclasses.field(repr=False)
    jacobian: Any = dataclasses.field(repr=False)

    def params(self, doc: Any) -> dict[str, Any]:
        """The model's parameters from a field document (one value each)."""
        out: dict[str, Any] = {}
        for p in self.derivation.model.params.values():
            value = np.asarray(getattr(doc.params, p.name))
            out[p.name] = value[0] if p.vector else float(value.reshape(-1)[0])
        return out

    def evaluate(self, jets: dict[str, tuple], params: dict[str, Any]) -> tuple:
        """At every node of the windows, from the fitted jets ``{name: (value, stat, change)}``
        (vectors (F, J, 3), scalars (F, J, 1)): the residual vector, its scale (the sum of the
        norms of its terms, SPEC §5), the statistical variance per component (each jet's scatter
        through the equation's derivative, added in quadrature) and the change when every fit
        gains a degree (to first order)."""
        base = {name: jets[name][0] for name in self.vectors}
        base.update({name: jets[name][0][..., 0] for name in self.scalar_jets})
        term = self.value.function(**base, **params)[BULK]
        stat2 = 0.0
        change = 0.0
        for k in range(3):
            unit = np.zeros(3)
            unit[k] = 1.0
            deltas = {_delta(n): unit for n in self.vectors}
            deltas.update({_delta(n): float(k == 0) for n in self.scalar_jets})
            columns = self.jacobian.function(**base, **params, **deltas)
            for name in self.vectors:
                column = columns[f"{BULK}.d.{name}"].value
                _, stat, delta = jets[name]
                stat2 = stat2 + (column * stat[..., k : k + 1]) ** 2
                change = change + column * delta[..., k : k + 1]
            if k == 0:
                for name in self.scalar_jets:
                    column = columns[f"{BULK}.d.{name}"].value
                    _, stat, delta = jets[name]
                    stat2 = stat2 + (column * stat) ** 2
                    change = change + column * delta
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
    extra = {}
    for name in [*vectors, *scalar_jets]:
        expression = directional(calc, condition.expression, name, name in vectors)
        extra[f"{BULK}.d.{name}"] = Condition(
            f"{BULK}.d.{name}", "bulk", "side", True, expression, description=f"∂({BULK})/∂{name}"
        )
    extended = dataclasses.replace(d, conditions={**d.conditions, **extra})
    value = compile_conditions(d, (BULK,))
    jacobian = compile_conditions(extended, tuple(extra))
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
        value,
        jacobian,
    )


__all__ = ["BULK", "DerivedBalance", "balance", "directional"]
