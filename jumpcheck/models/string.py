"""The string jump-state document (SPEC §2.1)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from ..errors import JumpcheckError
from ._base import JumpDocumentBase, PositiveScalar, Scalar, Strict, Uncertainty, Vector


class StringParams(Strict):
    mu: PositiveScalar | None = Field(
        None, description="mass per length (required unless both sides give mu)"
    )


class StringJump(Strict):
    s0_dot: Scalar = Field(description="ds0/dt: speed of the discontinuity through s")
    t: Scalar | None = Field(None, description="time of each sample")
    s0: Scalar | None = Field(None, description="material position of the discontinuity")
    uncertainty: Uncertainty | None = Field(None, description="uncertainty of s0_dot (and s0)")


class StringSide(Strict):
    """One-sided limits at s0; a reservoir side (pile, heap, spool) needs none of X, X_s."""

    reservoir: bool = Field(False, description="a pile or heap at rest (Cayley's chain, a table)")
    X: Vector | None = Field(None, description="position")
    X_s: Vector | None = Field(None, description="unit tangent dX/ds")
    X_t: Vector | None = Field(None, description="material velocity (reservoir default 0)")
    sigma: Scalar | None = Field(None, description="tension (reservoir default 0)")
    mu: PositiveScalar | None = Field(None, description="this side's mass per length")
    uncertainty: Uncertainty | None = Field(
        None, description="uncertainty of each extracted field (same shapes)"
    )


class StringDocument(JumpDocumentBase):
    """A point discontinuity in an inextensible string."""

    body: Literal["string"]
    params: StringParams
    jump: StringJump
    plus: StringSide = Field(description="the side s > s0")
    minus: StringSide = Field(description="the side s < s0")

    @model_validator(mode="after")
    def _sides(self) -> StringDocument:
        if self.plus.reservoir and self.minus.reservoir:
            raise JumpcheckError("at most one side may be a reservoir", field="minus.reservoir")
        for label in ("plus", "minus"):
            side: StringSide = getattr(self, label)
            if side.reservoir:
                if side.sigma is not None and side.X_s is None and (side.sigma != 0).any():
                    raise JumpcheckError(
                        "required when a reservoir side has non-zero sigma", field=f"{label}.X_s"
                    )
                continue
            for name in ("X", "X_s", "X_t", "sigma"):
                if getattr(side, name) is None:
                    raise JumpcheckError(
                        "required field is missing (the side is not a reservoir)",
                        field=f"{label}.{name}",
                    )
        if self.params.mu is None and (self.plus.mu is None or self.minus.mu is None):
            raise JumpcheckError("required unless both sides give mu", field="params.mu")
        return self
