"""The sheet jump-state document (SPEC §2.2).

Coordinates λ^α are general curvilinear ones: nothing here assumes that the
frame ``X_a`` is orthonormal. The validators reject what would make the
Darboux frame of a side undefined (a frame of rank < 2, a line without a
tangent) and stresses or metrics that are not symmetric, naming the field and
the sample.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ..errors import JumpcheckError
from ..tolerances import RANK_RTOL, SYMMETRY_RTOL
from ._base import Frame, JumpDocumentBase, Matrix, Pair, PositiveScalar, Scalar, Strict, Vector


class SheetParams(Strict):
    mu: PositiveScalar | None = Field(
        None, description="mass per area (required unless both sides give mu)"
    )
    a: Matrix | None = Field(
        None, description="reference metric a_ab (N×2×2, symmetric, positive definite)"
    )


class SheetJump(Strict):
    lam0_dot: Pair = Field(description="∂t λ0^a: velocity of the line through the coordinates")
    lam0_l: Pair = Field(description="∂l λ0^a: tangent of the line in the coordinates")
    l: Scalar | None = Field(
        None, description="curve coordinate of each sample (strictly monotonic); enables totals"
    )
    t: Scalar | None = Field(None, description="time of each sample")


class SheetSide(Strict):
    """One-sided limits at the line λ0(l, t)."""

    X: Vector = Field(description="position")
    X_a: Frame = Field(description="tangents ∂aX: X_a[n, a] (N×2×3)")
    X_t: Vector = Field(description="material velocity")
    sigma: Matrix = Field(description="surface stress sigma^ab (contravariant, symmetric)")
    X_ll: Vector | None = Field(None, description="∂l²X, second derivative along the line")
    mu: PositiveScalar | None = Field(None, description="this side's mass per area")


def _first(bad: np.ndarray) -> int:
    return int(np.argmax(bad))


def _check_symmetric(s: np.ndarray, field: str, symbol: str) -> None:
    size = np.sqrt(np.einsum("nab,nab->n", s, s))
    bad = ~(np.abs(s[:, 0, 1] - s[:, 1, 0]) <= SYMMETRY_RTOL * size)
    if bad.any():
        i = _first(bad)
        raise JumpcheckError(
            f"not symmetric: {symbol}12 = {s[i, 0, 1]:.6g} but {symbol}21 = {s[i, 1, 0]:.6g}",
            field=f"{field}[{i}]",
        )


class SheetDocument(JumpDocumentBase):
    """A line discontinuity in an inextensible sheet."""

    body: Literal["sheet"]
    params: SheetParams
    jump: SheetJump
    plus: SheetSide = Field(description="the side that ν = θ × N points into")
    minus: SheetSide = Field(description="the other side")

    @model_validator(mode="after")
    def _sheet(self) -> SheetDocument:
        lam0_l = self.jump.lam0_l
        for label in ("plus", "minus"):
            side: SheetSide = getattr(self, label)
            X_1, X_2 = side.X_a[:, 0], side.X_a[:, 1]
            size_1, size_2 = np.linalg.norm(X_1, axis=-1), np.linalg.norm(X_2, axis=-1)
            cross = np.linalg.norm(np.cross(X_1, X_2), axis=-1)
            bad = ~(cross > RANK_RTOL * size_1 * size_2)
            if bad.any():
                i = _first(bad)
                raise JumpcheckError(
                    "X_1 and X_2 must span a plane (rank 2), but "
                    f"|X_1 × X_2| = {cross[i]:.3g} for |X_1| = {size_1[i]:.3g}, "
                    f"|X_2| = {size_2[i]:.3g}",
                    field=f"{label}.X_a[{i}]",
                )
            X_l = np.einsum("...a,...ai->...i", lam0_l, side.X_a)
            reach = np.abs(lam0_l[..., 0]) * size_1 + np.abs(lam0_l[..., 1]) * size_2
            bad = ~(np.linalg.norm(X_l, axis=-1) > RANK_RTOL * reach)
            if bad.any():
                i = _first(bad)
                raise JumpcheckError(
                    "the line has no tangent: "
                    f"X_l = lam0_l^a X_a[a] is zero on the {label} side",
                    field=f"jump.lam0_l[{i}]",
                )
            _check_symmetric(side.sigma, f"{label}.sigma", "sigma^")
        if self.params.a is not None:
            a = self.params.a
            _check_symmetric(a, "params.a", "a_")
            bad = ~((a[:, 0, 0] > 0) & (a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0] > 0))
            if bad.any():
                raise JumpcheckError("must be positive definite", field=f"params.a[{_first(bad)}]")
        if self.params.mu is None and (self.plus.mu is None or self.minus.mu is None):
            raise JumpcheckError("required unless both sides give mu", field="params.mu")
        self._check_l()
        return self

    def _check_l(self) -> None:
        l = self.jump.l
        if l is None or self.n_samples == 1:
            return
        if l.shape[0] != self.n_samples:
            raise JumpcheckError(
                f"needs one value per sample ({self.n_samples}), got {l.shape[0]}", field="jump.l"
            )
        step = np.diff(l)
        if not ((step > 0).all() or (step < 0).all()):
            i = _first(~(step * np.sign(step[0]) > 0)) + 1
            raise JumpcheckError(
                "must be strictly monotonic (samples ordered along the line)",
                field=f"jump.l[{i}]",
            )
