"""What each body's jump document needs from the fields, and how its discontinuity shows.

A limit is named as in the jump document and given by how many time and
space derivatives of the position it takes: ``X_ts`` is ``(1, 1)``. A scalar
side field (the tension ``sigma``) is fitted from ``fields.<name>`` at
``fields.s_<name>`` (``fields.sigma`` at ``fields.s_sigma``) like a
position-level field.

``kink_order`` is the order of the lowest s-derivative that jumps (1: a kink
in the tangent, a string's corner; 2: a jump in curvature, an elastica's
contact): tracking looks for it and places the discontinuity where the two
one-sided fits of the derivative below it meet.

The recipe of a body derived from a model (:mod:`jumpcheck.lagrangian.body`)
is made from what the model's jump document requires
(:meth:`~jumpcheck.lagrangian.body.ModelBody.extraction_recipe`); it follows
the built-in body of its kink order (its ``family``: ``"string"`` for a
corner, ``"elastica"`` for a jump in curvature) for the defaults of the time
fits, the candidate degrees and the fits that locate an untracked
discontinuity. No code of a model's is involved.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..errors import JumpcheckError


def _tension() -> dict[str, bool]:
    return {"sigma": True}


@dataclass(frozen=True)
class Recipe:
    #: limit name -> (time derivatives, space derivatives) of X
    limits: dict[str, tuple[int, int]]
    kink_order: int
    #: what tracking maximises, for the extraction report
    indicator: str
    #: the scalar side fields, each fitted from fields.<name> at fields.s_<name>: name -> required
    #: (an optional one, a law's tension, is fitted only when the document gives it)
    scalars: dict[str, bool] = field(default_factory=_tension)
    #: the built-in body whose defaults, candidate degrees and tracking fits this recipe follows
    family: str = "string"
    #: how the body is named in messages ("a string", "the model extensible-string")
    label: str = "a string"
    #: the registry name of the body ("string", "model:extensible-string")
    body: str = "string"
    #: the further limits of acceleration_compatibility (docs/reference/spec.md §2.1), written when the
    #: settings allow all of them and they can be had at every frame; they steer no choice of the others
    second: dict[str, tuple[int, int]] = field(default_factory=dict)


RECIPES: dict[str, Recipe] = {
    "string": Recipe(
        limits={"X": (0, 0), "X_s": (0, 1), "X_t": (1, 0)},
        kink_order=1,
        indicator="largest turning angle between consecutive links",
        second={"X_ts": (1, 1), "X_ss": (0, 2), "X_tt": (2, 0)},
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
        family="elastica",
        label="an elastica",
        body="elastica",
        second={"X_tt": (2, 0)},
    ),
}

#: kink order -> the built-in body whose extraction a model's follows
FAMILIES = {1: "string", 2: "elastica"}


def recipe_for(body: Any) -> Recipe:
    """The recipe of ``body``: a Recipe, a body's registry name, or a body class.

    A body without one (the sheet; a model whose jump document needs what the
    fields cannot give, such as jets of a further field) is a JumpcheckError
    saying so, located at ``body``.
    """
    if isinstance(body, Recipe):
        return body
    name = body if isinstance(body, str) else getattr(body, "name", None)
    if name in RECIPES:
        return RECIPES[name]
    cls = body
    if isinstance(body, str):
        from ..bodies import BODIES

        cls = BODIES.get(body)
    make = getattr(cls, "extraction_recipe", None)
    if make is None:
        choices = ", ".join(repr(b) for b in RECIPES)
        raise JumpcheckError(
            f"field documents of a {name} are not supported (only {choices} and models)", field="body"
        )
    return _model_recipe(cls.name, cls.model_name, make())


def _model_recipe(body: str, model: str, spec: dict[str, Any]) -> Recipe:
    label = f"the model {model}"
    if spec["unsupported"]:
        names = ", ".join(spec["unsupported"])
        raise JumpcheckError(
            f"field documents of {label} are not supported: its jump document needs {names}, which "
            "extraction does not estimate (it fits the position's jets and scalar fields such as "
            "a tension)",
            field="body",
        )
    family = FAMILIES[min(spec["kink_order"], max(FAMILIES))]
    base = RECIPES[family]
    # in the order of the built-in recipes: position-level jets first, by order
    limits = dict(sorted(spec["limits"].items(), key=lambda item: item[1]))
    return Recipe(
        limits=limits,
        kink_order=spec["kink_order"],
        indicator=base.indicator,
        scalars=dict(spec["scalars"]),
        second=dict(spec.get("second", {})),
        family=family,
        label=label,
        body=body,
    )
