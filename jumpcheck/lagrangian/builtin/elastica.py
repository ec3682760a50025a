"""The Euler elastica (seed section "A point discontinuity in an elastica").

The density is eq. ``elasticalagrangiandensity``.
"""

from jumpcheck.lagrangian.model import Model, dot, norm

model = Model(
    "elastica",
    "An inextensible Euler elastica with rotary inertia.",
    section="A point discontinuity in an elastica",
    tangent="either",
)
mu = model.param("mu", "mass per length", sign="positive")
M = model.param("M", "rotary inertia density (moment of inertia / length)", sign="nonnegative")
B = model.param("B", "bending modulus", sign="nonnegative")
X = model.position()
sigma = model.multiplier(
    "sigma",
    "tension (the inextensibility multiplier)",
    constraint=dot(X.s, X.s) - 1,
    check="inextensibility",
    residual=norm(X.s) - 1,
)
model.density(
    (mu * dot(X.t, X.t) + M * dot(X.ts, X.ts) - B * dot(X.ss, X.ss) - sigma * (dot(X.s, X.s) - 1)) / 2
)


__all__ = [
    "model",
]
