"""The seed paper's one-sided expressions, to label derived conditions that are the paper's.

Each entry is the quantity inside the paper's bracket (or the left side of a
bulk equation), written in the model language with the paper's symbols
(``sigma``, ``mu``, ``M``, ``B``, ``s0_dot``). A derived condition gets the
label when it is symbolically identical.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING, Any

import sympy as sp

from .model import S0_DOT, Model, Vec, dot

if TYPE_CHECKING:
    from .derivation import Condition


def _v(name: str) -> Vec:
    return Vec.basis(name)


@cache
def entries() -> dict[str, list[tuple[str, Any]]]:
    """condition name -> [(label, one-sided expression)]."""
    mu, M, B, sigma = sp.symbols("mu M B sigma", real=True)
    c = S0_DOT
    X_s, X_t, X_ss, X_ts, X_tts, X_sss = (_v(n) for n in ("X_s", "X_t", "X_ss", "X_ts", "X_tts", "X_sss"))
    F = M * X_tts - B * X_sss + sigma * X_s
    return {
        "velocity_compatibility": [("compatibility", X_t + c * X_s)],
        "momentum": [
            ("momentumjump", sigma * X_s + mu * c * X_t),
            ("momentumjumpelastica", F + mu * c * X_t),
        ],
        "torque": [("momentumjumpelasticatorque", B * X_ss + M * c * X_ts)],
        "energy": [
            ("energyjump", sigma * dot(X_s, X_t) + mu * c / 2 * dot(X_t, X_t)),
            (
                "energyjumpelastica",
                B * dot(X_ss, X_ts)
                + dot(F, X_t)
                + c / 2 * (mu * dot(X_t, X_t) + M * dot(X_ts, X_ts) + B * dot(X_ss, X_ss)),
            ),
        ],
        "momentum_smooth": [("energyjumpelasticasmooth", M * X_tts - B * X_sss + sigma * X_s)],
        "energy_smooth": [
            (
                "energyjumpelasticasmooth",
                B * dot(X_ss, X_ts) + c / 2 * (M * dot(X_ts, X_ts) + B * dot(X_ss, X_ss)),
            )
        ],
    }


@cache
def bulk_entries() -> list[tuple[str, Vec]]:
    """[(label, left side of the bulk momentum equation)], the paper's sign."""
    mu, M, B, sigma, sigma_s = sp.symbols("mu M B sigma sigma_s", real=True)
    X_s, X_ss, X_tt, X_ttss, X_ssss = (_v(n) for n in ("X_s", "X_ss", "X_tt", "X_ttss", "X_ssss"))
    # ∂s(σ X_s) = σ_s X_s + σ X_ss, and ∂s(M X_tts − B X_sss) = M X_ttss − B X_ssss
    string = mu * X_tt - (sigma_s * X_s + sigma * X_ss)
    return [("bulkmomentum", string), ("bulkmomentumelastica", string - M * X_ttss + B * X_ssss)]


def same(a: Any, b: Any) -> bool:
    """Whether two scalars or two vectors are identical (their difference expands to 0)."""
    if isinstance(a, Vec) != isinstance(b, Vec):
        return False
    if isinstance(a, Vec):
        return all(sp.expand(c) == 0 for c in (a - b).terms.values())
    return sp.expand(a - b) == 0


def label(model: Model, condition: Condition) -> str:
    """The paper's label of ``condition`` when it is the paper's expression, else ""."""
    for name, expr in entries().get(condition.name, ()):
        if same(condition.expression, expr):
            return name
    return ""


def bulk_label(expression: Any) -> str:
    for name, expr in bulk_entries():
        if same(expression, expr):
            return name
    return ""


__all__ = [
    "bulk_entries",
    "bulk_label",
    "entries",
    "label",
    "same",
]
