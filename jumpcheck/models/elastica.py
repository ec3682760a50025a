"""The elastica jump-state document (SPEC §2.3)."""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import Field, model_validator

from ..errors import JumpcheckError
from ._base import JumpDocumentBase, NonNegativeScalar, PositiveScalar, Scalar, Strict, Vector
from .string import StringJump


class ElasticaParams(Strict):
    mu: PositiveScalar | None = Field(
        None, description="mass per length (required unless both sides give mu)"
    )
    M: NonNegativeScalar = Field(description="rotary inertia density (moment of inertia / length)")
    B: NonNegativeScalar = Field(description="bending modulus")


class ElasticaJump(StringJump):
    """The discontinuity's motion through s, as for the string."""


class ElasticaSide(Strict):
    """One-sided limits at s0 of the midline and its derivatives."""

    X: Vector = Field(description="position")
    X_s: Vector = Field(description="unit tangent dX/ds")
    X_ss: Vector = Field(description="d²X/ds² (curvature vector)")
    X_sss: Vector = Field(description="d³X/ds³")
    X_t: Vector = Field(description="material velocity dX/dt")
    X_ts: Vector = Field(description="d/dt dX/ds: rate of change of the tangent")
    X_tts: Vector = Field(description="d²/dt² dX/ds")
    sigma: Scalar = Field(description="tension (the inextensibility multiplier)")
    mu: PositiveScalar | None = Field(None, description="this side's mass per length")


class ElasticaDocument(JumpDocumentBase):
    """A point discontinuity in an inextensible Euler elastica."""

    SUPPLIES: ClassVar[tuple[str, ...]] = ("P", "E", "R")

    body: Literal["elastica"]
    params: ElasticaParams
    jump: ElasticaJump
    plus: ElasticaSide = Field(description="the side s > s0")
    minus: ElasticaSide = Field(description="the side s < s0")

    @model_validator(mode="after")
    def _mass(self) -> ElasticaDocument:
        if self.params.mu is None and (self.plus.mu is None or self.minus.mu is None):
            raise JumpcheckError("required unless both sides give mu", field="params.mu")
        return self
