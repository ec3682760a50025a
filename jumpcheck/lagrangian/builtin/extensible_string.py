"""An elastic string (issue 17): ``L = ½ mu X_t·X_t − U(lambda)``, ``lambda = |X_s|``.

s is the reference arc length and mu the mass per reference length.
"""

from jumpcheck.lagrangian.model import Model, dot, norm

model = Model("extensible-string", "An elastic string with the linear law U = ½ EA (lambda − 1)².")
mu = model.param("mu", "mass per reference length", sign="positive")
EA = model.param("EA", "axial stiffness (tension per unit strain)", sign="positive")
X = model.position()
lam = model.quantity("lambda", norm(X.s), "stretch |X_s|")
U = model.quantity("U", EA / 2 * (lam - 1) ** 2, "stored energy per reference length")
sigma = model.law("sigma", U, lam, "tension dU/dlambda (optional: derived from the law when absent)")
model.density(mu / 2 * dot(X.t, X.t) - U)


__all__ = [
    "model",
]
