"""What each body's jump document needs from the fields, and how its discontinuity shows.

A limit is named as in the jump document and given by how many time and
space derivatives of the position it takes: ``X_ts`` is ``(1, 1)``. The
tension is fitted from ``fields.sigma`` like a position-level field.

``kink_order`` is the order of the lowest s-derivative that jumps (1: a kink
in the tangent, a string's corner; 2: a jump in curvature, an elastica's
contact): tracking looks for it and places the discontinuity where the two
one-sided fits of the derivative below it meet.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Recipe:
    #: limit name -> (time derivatives, space derivatives) of X
    limits: dict[str, tuple[int, int]]
    kink_order: int
    #: what tracking maximises, for the extraction report
    indicator: str


RECIPES: dict[str, Recipe] = {
    "string": Recipe(
        limits={"X": (0, 0), "X_s": (0, 1), "X_t": (1, 0)},
        kink_order=1,
        indicator="largest turning angle between consecutive links",
    ),
    "elastica": Recipe(
        limits={
            "X": (0, 0),
            "X_s": (0, 1),
            "X_ss": (0, 2),
            "X_sss": (0, 3),
            "X_t": (1, 0),
            "X_ts": (1, 1),
            "X_tts": (2, 1),
        },
        kink_order=2,
        indicator="largest jump in the second difference X_ss",
    ),
}
