"""Sympy helpers shared by the Lagrangian tests: vectors in components, derived terms expanded."""

from __future__ import annotations

import numpy as np
import sympy as sp

from jumpcheck.lagrangian.model import Vec, gram_info

#: a string with a twist angle phi that carries its own supply Q (a model file's text)
TWIST = """
from jumpcheck.lagrangian import Model, dot, norm

model = Model("twisting-string")
mu, rho, k = model.param("mu"), model.param("rho"), model.param("k")
X = model.position()
phi = model.field("phi", "twist angle", supplies=("Q",))
sigma = model.multiplier("sigma", constraint=dot(X.s, X.s) - 1, check="inextensibility", residual=norm(X.s) - 1)
model.density(mu / 2 * dot(X.t, X.t) - sigma / 2 * (dot(X.s, X.s) - 1) + rho / 2 * phi.t**2 - k / 2 * phi.s**2)
"""


def vec(name: str) -> sp.Matrix:
    return sp.Matrix(sp.symbols(f"{name}_0:3", real=True))


def components(model, x):
    """A derived scalar or vector in components (dot products and named quantities expanded)."""
    definitions = {q.symbol: q.definition for q in model.quantities.values()}

    def scalar(e):
        e = sp.sympify(e)
        for _ in range(5):
            e = e.xreplace({q: d for q, d in definitions.items() if e.has(q)})
        reps = {}
        for s in e.free_symbols:
            info = gram_info(s)
            if info is not None:
                reps[s] = vec(info.u).dot(vec(info.w))
        return e.xreplace(reps)

    if isinstance(x, Vec):
        return sum((scalar(coef) * vec(name) for name, coef in x.terms.items()), sp.zeros(3, 1))
    return scalar(x)


def mean_energy(P, W, X_t_plus, X_t_minus):
    """``E = W − ½ P·(X_t+ + X_t−)`` (the agent at the mean material velocity), through the engine's
    own function of the supplies."""
    from jumpcheck.kernels.supplies import Kinematics, energy

    kinematics = Kinematics.of(X_t_plus=X_t_plus, X_t_minus=X_t_minus, w=X_t_plus, speed=np.ones(1))
    return energy(P, W, kinematics)


def is_zero(x) -> bool:
    if isinstance(x, sp.MatrixBase):
        return all(sp.simplify(e) == 0 for e in x)
    return sp.simplify(x) == 0


__all__ = ["components", "is_zero", "mean_energy", "vec"]
