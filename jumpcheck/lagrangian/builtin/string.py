"""The inextensible string (seed section "A point discontinuity in a string", eq. ``stringaction``)."""

from jumpcheck.lagrangian.model import Model, dot, norm

model = Model(
    "string",
    "An inextensible string of uniform mass per length.",
    section="A point discontinuity in a string",
    reservoir=True,
)
mu = model.param("mu", "mass per length", sign="positive")
X = model.position()
sigma = model.multiplier(
    "sigma",
    "tension (the inextensibility multiplier)",
    constraint=dot(X.s, X.s) - 1,
    check="inextensibility",
    residual=norm(X.s) - 1,
)
model.density((mu * dot(X.t, X.t) - sigma * (dot(X.s, X.s) - 1)) / 2)


__all__ = [
    "model",
]
