"""The sheet jump-state document (docs/reference/spec.md §2.2).

Coordinates λ^α are general curvilinear ones: nothing here assumes that the
frame ``X_a`` is orthonormal. The validators reject what would make the
Darboux frame of a side undefined (a frame of rank < 2, a line without a
tangent) and stresses or metrics that are not symmetric, naming the field and
the sample.
"""

from __future__ import annotations

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from ..quantities import STANDARD
from ..tolerances import RANK_RTOL, SYMMETRY_RTOL
from ._base import VOID_FIELDS, check_void, document_block, jump_fields, require_mu, with_uncertainty
from ._spec import Block, Field, array

#: the supplies of a sheet: the standard ones
SUPPLIES = STANDARD

PARAMS = Block(
    "SheetParams",
    "Material parameters.",
    {
        "mu": array("scalar", "mass per area (required unless both sides give mu)", sign="positive"),
        "a": array("matrix", "reference metric a_ab (N×2×2, symmetric, positive definite)"),
    },
)

JUMP = with_uncertainty(
    Block(
        "SheetJump",
        "The line discontinuity λ0(l, t).",
        {
            "lam0_dot": array("pair", "∂t λ0^a: velocity of the line through the coordinates", required=True),
            "lam0_l": array("pair", "∂l λ0^a: tangent of the line in the coordinates", required=True),
            "l": array("scalar", "curve coordinate of each sample (strictly monotonic); enables totals"),
            "t": array("scalar", "time of each sample"),
            "lam0_ddot": array(
                "pair",
                "∂t² λ0^a at fixed l: the line's acceleration through the coordinates "
                "(acceleration_compatibility)",
            ),
            **jump_fields(),
        },
    )
)

#: the limits every side with material gives
REQUIRED = ("X", "X_a", "X_t", "sigma")
#: the further limits of acceleration_compatibility (docs/reference/spec.md §2.1)
ACCELERATION = ("X_tt", "X_ta", "X_ab")

SIDE = with_uncertainty(
    Block(
        "SheetSide",
        "One-sided limits at the line λ0(l, t) (none on a void side: a free edge).",
        {
            **VOID_FIELDS,
            "X": array("vector", "position"),
            "X_a": array("frame", "tangents ∂aX: X_a[n, a] (N×2×3)"),
            "X_t": array("vector", "material velocity"),
            "sigma": array("matrix", "surface stress sigma^ab (contravariant, symmetric)"),
            "X_ll": array("vector", "∂l²X, second derivative along the line"),
            "X_tt": array("vector", "material acceleration ∂t²X (acceleration_compatibility)"),
            "X_ta": array("frame", "∂t∂aX: X_ta[n, a] (N×2×3; acceleration_compatibility)"),
            "X_ab": array(
                "hessian", "∂a∂bX: X_ab[n, a, b] (N×2×2×3, symmetric in a, b; acceleration_compatibility)"
            ),
            "mu": array("scalar", "this side's mass per area", sign="positive"),
        },
    )
)


def _first(bad: np.ndarray) -> int:
    return int(np.argmax(bad))


def _check_symmetric(s: np.ndarray, field: str, symbol: str) -> None:
    size = np.sqrt(np.einsum("nab,nab->n", s, s))
    bad = ~(np.abs(s[:, 0, 1] - s[:, 1, 0]) <= SYMMETRY_RTOL * size)
    if bad.any():
        i = _first(bad)
        raise JumpcheckError(
            f"not symmetric: {symbol}12 = {s[i, 0, 1]:.6g} but {symbol}21 = {s[i, 1, 0]:.6g}",
            field=field,
            index=(i,),
        )


def _check_hessian(X_ab: np.ndarray, field: str) -> None:
    """``∂1∂2X = ∂2∂1X``: the second derivatives of a smooth side commute."""
    size = np.sqrt(np.einsum("nabi,nabi->n", X_ab, X_ab))
    bad = ~(np.linalg.norm(X_ab[:, 0, 1] - X_ab[:, 1, 0], axis=-1) <= SYMMETRY_RTOL * size)
    if bad.any():
        raise JumpcheckError("not symmetric: X_12 differs from X_21", field=field, index=(_first(bad),))


def _finish(doc: Document) -> None:
    lam0_l = doc.jump.lam0_l
    void = check_void(doc, (*REQUIRED, "X_ll", "mu", *ACCELERATION))
    for label in ("plus", "minus"):
        if label == void:
            continue
        side = getattr(doc, label)
        for name in REQUIRED:
            if getattr(side, name) is None:
                raise JumpcheckError("required field is missing", field=f"{label}.{name}")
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
                field=f"{label}.X_a",
                index=(i,),
            )
        X_l = np.einsum("...a,...ai->...i", lam0_l, side.X_a)
        reach = np.abs(lam0_l[..., 0]) * size_1 + np.abs(lam0_l[..., 1]) * size_2
        bad = ~(np.linalg.norm(X_l, axis=-1) > RANK_RTOL * reach)
        if bad.any():
            i = _first(bad)
            raise JumpcheckError(
                f"the line has no tangent: X_l = lam0_l^a X_a[a] is zero on the {label} side",
                field="jump.lam0_l",
                index=(i,),
            )
        _check_symmetric(side.sigma, f"{label}.sigma", "sigma^")
        if side.X_ab is not None:
            _check_hessian(side.X_ab, f"{label}.X_ab")
    if doc.params.a is not None:
        a = doc.params.a
        _check_symmetric(a, "params.a", "a_")
        bad = ~((a[:, 0, 0] > 0) & (a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0] > 0))
        if bad.any():
            raise JumpcheckError("must be positive definite", field="params.a", index=(_first(bad),))
    require_mu(doc, void)
    _check_l(doc)


def _check_l(doc: Document) -> None:
    l = doc.jump.l
    if l is None or doc.n_samples == 1:
        return
    if l.shape[0] != doc.n_samples:
        raise JumpcheckError(
            f"needs one value per sample ({doc.n_samples}), got {l.shape[0]}", field="jump.l"
        )
    step = np.diff(l)
    if not ((step > 0).all() or (step < 0).all()):
        i = _first(~(step * np.sign(step[0]) > 0)) + 1
        raise JumpcheckError(
            "must be strictly monotonic (samples ordered along the line)",
            field="jump.l",
            index=(i,),
        )


DOCUMENT = document_block(
    "sheet",
    "A line discontinuity in an inextensible sheet.",
    {
        "params": Field("block", "material parameters", required=True, block=PARAMS),
        "jump": Field("block", "the line discontinuity", required=True, block=JUMP),
        "plus": Field("block", "the side that ν = θ × N points into", required=True, block=SIDE),
        "minus": Field("block", "the other side", required=True, block=SIDE),
    },
    _finish,
    supplies=SUPPLIES,
)


__all__ = [
    "DOCUMENT",
    "JUMP",
    "PARAMS",
    "REQUIRED",
    "SIDE",
    "SUPPLIES",
]
