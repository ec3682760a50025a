"""A sheet tip from fields: contours built at several radii, their spread as the uncertainty.

The fields are given on a polar mesh that moves with the tip: nodes at
``λ = λ0(t) + r_i (cos θ_j, sin θ_j)`` in material coordinates, for radii ``r`` and angles
``θ`` from one crack face to the other (a full turn for a closed contour), at every frame. A
mesh of this kind never interpolates across a crack: the faces are its edges in θ.

:func:`tip_from_fields` interpolates the fields in r onto circles of several radii (local cubic
Lagrange interpolation at every θ node), builds each contour's co-normal and quadrature weights
from the metric (the co-normal of a circle ``r = const`` is ``∂_a r`` normalised in ``a``, its
length element ``r |(-sin θ, cos θ)|_a dθ``, trapezoid weights in θ), and writes a sheet-tip
jump tree (docs/reference/spec.md §2.4) with one contour per radius and the arms as given. Every radius is
also evaluated on its own: the spread of the supplies over the radii (half the range) is reported as
their uncertainty in the tree's ``extraction`` block, beside the values at each radius and the
extrapolation to eps = 0.

>>> from jumpcheck.extraction.tip import tip_from_fields       # doctest: +SKIP
>>> result = tip_from_fields(tree, radii=[0.02, 0.05, 0.1])  # doctest: +SKIP
>>> result.info["uncertainty"]["G"]                          # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from ..formats._spec import Block, Field, grid, validate
from ..formats.tip import ARM, PARAMS, TIP

MESH = Block(
    "SheetTipMesh",
    "Fields on a polar mesh around the tip: m frames × nr radii × nθ angles.",
    {
        "t": grid(1, "time of the m frames", required=True, increasing=True),
        "r": grid(1, "material radii of the mesh's rings, nr (> 0)", required=True, increasing=True),
        "theta": grid(
            1, "angles of the mesh's rays, nθ, from one face to the other", required=True, increasing=True
        ),
        "X_a": grid(5, "∂aX, m × nr × nθ × 2 × 3", required=True),
        "X_t": grid(4, "material velocity, m × nr × nθ × 3", required=True),
        "sigma": grid(5, "surface stress sigma^ab, m × nr × nθ × 2 × 2", required=True),
        "mu": grid(3, "mass per area, m × nr × nθ"),
    },
)

TRACK = Block(
    "SheetTipTrack",
    "Where the tip is in each frame.",
    {
        "lam0": grid(2, "material position of the tip, m × 2", required=True),
        "lam0_dot": grid(2, "material velocity of the tip, m × 2", required=True),
        "X": grid(2, "spatial position of the tip, m × 3", required=True),
        "w": grid(2, "spatial velocity of the tip, m × 3"),
    },
)

#: the tip's flags and agent (its position and motion come from the track)
TIP_FLAGS = Block(
    "SheetTipFlags",
    "The tip's agent and flags.",
    {k_: TIP.fields[k_] for k_ in ("w", "e", "agent", "passive", "steady", "ideal")},
)

DOCUMENT = Block(
    "SheetTipFieldsDocument",
    "A sheet tip's fields on a polar mesh around it.",
    {
        "jumpcheck": Field("literal", "format version", required=True, choices=(1,)),
        "kind": Field("literal", "document kind", required=True, choices=("fields",)),
        "body": Field("literal", "the body", required=True, choices=("sheet-tip",)),
        "name": Field("str", "case name shown in reports"),
        "params": Field("block", "material parameters", block=PARAMS),
        "fields": Field("block", "the fields on the mesh", required=True, block=MESH),
        "track": Field("block", "the tip in each frame", required=True, block=TRACK),
        "tip": Field(
            "block", "the tip's flags and agent (lam0, lam0_dot, X come from track)", block=TIP_FLAGS
        ),
        "arms": Field("map", "the arms that end at the tip (per frame, or broadcast)", block=ARM, default={}),
    },
)

#: the supplies whose spread over the radii is reported
SPREAD = ("P", "E", "W", "D", "A", "G", "J_e", "M")


@dataclass(frozen=True)
class TipExtraction:
    """The sheet-tip jump tree (one contour per radius) and how it was obtained."""

    tree: dict[str, Any]
    info: dict[str, Any]


def _check_mesh(doc: Document) -> None:
    f = doc.fields
    m, nr, nt = f.t.shape[0], f.r.shape[0], f.theta.shape[0]
    object.__setattr__(doc, "n_samples", m)
    if not (f.r > 0).all():
        raise JumpcheckError("radii must be > 0", field="fields.r")
    if nr < 4:
        raise JumpcheckError(f"needs at least 4 rings for cubic interpolation, got {nr}", field="fields.r")
    if nt < 2:
        raise JumpcheckError(f"needs at least 2 rays, got {nt}", field="fields.theta")
    if f.theta[-1] - f.theta[0] > 2 * np.pi * (1 + 1e-12):
        raise JumpcheckError("the rays span more than a full turn", field="fields.theta")
    want = {"X_a": (m, nr, nt, 2, 3), "X_t": (m, nr, nt, 3), "sigma": (m, nr, nt, 2, 2), "mu": (m, nr, nt)}
    for name, shape in want.items():
        value = getattr(f, name)
        if value is not None and value.shape != shape:
            have = "×".join(map(str, value.shape))
            raise JumpcheckError(
                f"has shape {have}, expected {'×'.join(map(str, shape))}", field=f"fields.{name}"
            )
    for name, width in (("lam0", 2), ("lam0_dot", 2), ("X", 3), ("w", 3)):
        value = getattr(doc.track, name)
        if value is not None and value.shape != (m, width):
            raise JumpcheckError(f"expected {m} × {width} (one row per frame)", field=f"track.{name}")


def _cubic_weights(r: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """The 4 nodes of ``r`` nearest ``eps`` (as a slice start) and their Lagrange weights."""
    i = int(np.clip(np.searchsorted(r, eps) - 2, 0, r.size - 4))
    nodes = r[i : i + 4]
    weights = np.array(
        [np.prod([(eps - nodes[q]) / (nodes[p] - nodes[q]) for q in range(4) if q != p]) for p in range(4)]
    )
    return np.arange(i, i + 4), weights


def _ring(values: np.ndarray, index: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """``values`` (m, nr, nθ, ...) interpolated to one ring: (m, nθ, ...)."""
    return np.einsum("p,mp...->m...", weights, values[:, index])


def _contour(doc: Document, eps: float) -> dict[str, np.ndarray]:
    """The contour of radius eps: the fields interpolated onto it, the co-normal ``∂_a r``
    normalised in the metric at each point (``params.a``, else ``X_a·X_b`` there) and the
    trapezoid weights of the length element ``eps |(-sin θ, cos θ)|_a dθ``."""
    f = doc.fields
    index, weights = _cubic_weights(f.r, eps)
    theta = f.theta
    X_a = _ring(f.X_a, index, weights)
    if doc.params is not None and doc.params.a is not None:
        a = np.broadcast_to(doc.params.a[:, None], (X_a.shape[0], theta.size, 2, 2))
    else:
        a = np.einsum("mkai,mkbi->mkab", X_a, X_a)
    radial = np.stack([np.cos(theta), np.sin(theta)], -1)  # ∂_a r, covariant
    along = np.stack([-np.sin(theta), np.cos(theta)], -1)
    n = radial / np.sqrt(np.einsum("mkab,ka,kb->mk", np.linalg.inv(a), radial, radial))[..., None]
    length = eps * np.sqrt(np.einsum("mkab,ka,kb->mk", a, along, along))
    dtheta = np.diff(theta)
    trapezoid = np.zeros(theta.size)
    trapezoid[:-1] += 0.5 * dtheta
    trapezoid[1:] += 0.5 * dtheta
    contour = {
        "eps": eps,
        "n": n,
        "ds": length * trapezoid,
        "X_a": X_a,
        "X_t": _ring(f.X_t, index, weights),
        "sigma": _ring(f.sigma, index, weights),
    }
    if f.mu is not None:
        contour["mu"] = _ring(f.mu, index, weights)
    return contour


def _tree(doc: Document, radii: list[float]) -> dict[str, Any]:
    from ..formats._spec import as_tree

    contours = {f"r{i}": _contour(doc, eps) for i, eps in enumerate(radii)}
    tip = as_tree(doc.tip, TIP_FLAGS) if doc.tip is not None else {}
    track = doc.track
    tip.update(lam0=track.lam0, lam0_dot=track.lam0_dot, X=track.X, t=doc.fields.t)
    if track.w is not None:
        tip["w"] = track.w
    tree: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet-tip",
        "tip": tip,
        "contours": contours,
        "arms": {name: as_tree(arm, ARM) for name, arm in doc.arms.items()},
    }
    if doc.name is not None:
        tree["name"] = doc.name
    if doc.params is not None:
        tree["params"] = as_tree(doc.params, PARAMS)
    return tree


def _supplies(tree: dict[str, Any], agent: str) -> dict[str, np.ndarray]:
    from ..bodies.tip import SheetTip

    doc = validate(tree, SheetTip.document)
    sup = SheetTip.evaluate(SheetTip.state(doc), checks=False).supplies(agent)
    values = {name: q.value for name, q in sup.items()}
    adot = values["adot"]
    values["G"] = np.divide(values["A"], adot, out=np.zeros_like(values["A"]), where=adot > 0)
    return values


def tip_from_fields(document: Any, *, radii: Any = None, count: int = 4) -> TipExtraction:
    """The sheet-tip jump tree of a tip's field document (:data:`DOCUMENT`), with one contour at
    each of ``radii`` (default ``count`` radii spaced geometrically between the second ring and
    the last but one), and ``info``: the radii, each supply at each radius, the extrapolation to
    eps = 0, and the spread (half the range over the radii) as each supply's uncertainty.
    Bad input raises :class:`~jumpcheck.errors.JumpcheckError` naming the field."""
    doc: Document = document if isinstance(document, DOCUMENT.record) else validate(document, DOCUMENT)
    r = doc.fields.r
    if radii is None:
        radii = np.geomspace(r[1], r[-2], count)
    radii = sorted(float(x) for x in np.atleast_1d(np.asarray(radii, dtype=float)))
    if not radii or radii[0] < r[0] or radii[-1] > r[-1] or len(set(radii)) != len(radii):
        raise JumpcheckError(f"distinct radii within the mesh ({r[0]:g} to {r[-1]:g})", field="radii")
    tree = _tree(doc, radii)
    agent = tree["tip"].get("agent", "tip")
    agent = "velocity" if isinstance(agent, np.ndarray) else agent
    per_radius = []
    for name in tree["contours"]:
        single = {**tree, "contours": {name: tree["contours"][name]}}
        per_radius.append(_supplies(single, agent))
    limit = _supplies(tree, agent) if len(radii) > 1 else per_radius[0]
    at = {
        q: np.stack([np.broadcast_to(v[q], np.shape(per_radius[0][q])) for v in per_radius]) for q in SPREAD
    }
    info = {
        "method": "polar mesh: cubic interpolation in r, trapezoid in θ",
        "radii": radii,
        "values": {q: v.tolist() for q, v in at.items()},
        "limit": {"P": limit["P_limit"].tolist(), "E": limit["E_limit"].tolist()},
        "uncertainty": {q: (0.5 * (v.max(axis=0) - v.min(axis=0))).tolist() for q, v in at.items()},
    }
    m = doc.fields.t.shape[0]
    tree["extraction"] = {
        "settings": {"method": info["method"], "radii": ", ".join(f"{x:g}" for x in radii)},
        "frames": {"total": m, "selected": m, "used": m, "skipped": 0},
        "uncertainty": info["uncertainty"],
    }
    return TipExtraction(tree, info)


def extract_document(document: Any, settings: Any = None) -> TipExtraction:
    """:func:`tip_from_fields` of a validated document, as ``jumpcheck extract`` and on-the-fly
    extraction call it: ``settings`` may be a dict with ``radii`` (a list) or ``count``; the
    string and elastica settings (windows, gaps) do not apply to a polar mesh and are ignored."""
    chosen = settings if isinstance(settings, dict) else {}
    unknown = set(chosen) - {"radii", "count"}
    if unknown:
        raise JumpcheckError(
            f"a sheet tip's extraction takes radii and count, not {sorted(unknown)}", field="settings"
        )
    return tip_from_fields(document, radii=chosen.get("radii"), count=int(chosen.get("count", 4)))


DOCUMENT = dataclasses.replace(DOCUMENT, finish=_check_mesh)


__all__ = [
    "DOCUMENT",
    "MESH",
    "SPREAD",
    "TIP_FLAGS",
    "TRACK",
    "TipExtraction",
    "extract_document",
    "tip_from_fields",
]
