"""The sheet-tip jump-state document (docs/reference/spec.md §2.4; docs/reference/tips.md §2).

A tip is the point where a sheet's line discontinuities and free edges end and meet (a crack
tip, a tear tip, a slitting knife, the junction of a trouser tear). The document gives the tip's
state (``tip``), zero or more contours around it (``contours``, a map name -> contour) whose
points carry the bulk fields, and the arms that end at it (``arms``, a map name -> arm: crack
faces, fold and seam lines, concentrated strands). Every array has a leading sample axis (N, or
1 to broadcast); a contour's arrays add an axis of K points after it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from ..quantities import Boost, SupplyInfo
from ..tolerances import RANK_RTOL, SYMMETRY_RTOL
from ._base import document_block
from ._spec import Block, Field, array, named_vector

#: the agents a tip document may name; ``arm:NAME`` moves with that arm's material at the tip
AGENT_NAMES = ("tip", "discontinuity", "contour-mean", "arm:")
#: the roles of an arm
ROLES = ("face", "line", "strand")

P = SupplyInfo(
    "P",
    "vector",
    "force",
    "force supply at the tip, Σ_Γ ds n_a[sigma^ab X_b + mu V_n X_t] + Σ_k [f τ + m s X_t]: the "
    "concentrated external force on the sheet there is F_ext = -P",
    check="tip_momentum",
)
E = SupplyInfo(
    "E",
    "scalar",
    "power",
    "power supply at the tip, Galilean invariant: E = D + BB (the agent moves with the tip); E > 0 "
    "is power taken out of the sheet at the tip",
    check="tip_energy",
    derived=True,
    alternative="W",
    nonnegative="dissipation",
)
W = SupplyInfo(
    "W",
    "scalar",
    "power",
    "the energy bracket at the tip (stress power and convected kinetic energy over the contour and "
    "the arms): the power absorbed by an agent at rest in the frame of the data",
    check="tip_energy",
    boost=Boost.SHIFT,
)
D = SupplyInfo(
    "D", "scalar", "power", "power absorbed by an agent moving with the tip, W - P·w", derived=True
)
A = SupplyInfo(
    "A", "scalar", "power", "power absorbed at the tip with the case's agent, A(V) = W - P·V", derived=True
)
G = SupplyInfo(
    "G",
    "scalar",
    "energy per length",
    "energy release rate A / adot: the energy delivered to the tip, with the case's agent, per unit "
    "length of crack growth (the face energy not subtracted)",
    boost=Boost.FOLLOWS,
    derived=True,
)
F_EXT = SupplyInfo(
    "F_ext",
    "vector",
    "force",
    "the concentrated external force on the sheet at the tip, -P",
    boost=Boost.FOLLOWS,
    derived=True,
)
G_C = SupplyInfo(
    "G_c",
    "scalar",
    "energy per length",
    "the fracture energy the declared faces carry, -BB / adot (2 gamma for a straight crack); 0 where "
    "the tip does not move",
)
J_E = SupplyInfo(
    "J_e",
    "scalar",
    "energy per length",
    "the contour integral of the energy-momentum tensor along e, with the arms' share; D = adot J_e "
    "for a steady tip that conserves mass",
)
BB = SupplyInfo(
    "BB",
    "scalar",
    "power",
    "the boundary-boundary term L_S ∂tλ0^a (θ^R_a - θ^L_a) = Σ_k gamma_k s_k "
    "(-2 gamma adot for a straight crack)",
)
M = SupplyInfo("M", "scalar", "mass rate", "mass created at the tip per unit time (0 when mass is conserved)")
ADOT = SupplyInfo("adot", "scalar", "speed", "the tip's material speed |lam0_dot|_a")
P_LIMIT = SupplyInfo(
    "P_limit",
    "vector",
    "force",
    "P with the contour terms extrapolated linearly to eps = 0 (P itself with fewer than two contours)",
)
E_LIMIT = SupplyInfo(
    "E_limit",
    "scalar",
    "power",
    "E with the contour terms extrapolated linearly to eps = 0 (E itself with fewer than two contours)",
)

P_LINES = SupplyInfo(
    "P_lines",
    "vector",
    "force",
    "the line arms' P per length integrated over the part of each line inside the smallest contour "
    "(arms.NAME.line; 0 without): what that contour's P held of the lines' supplies, subtracted "
    "from P (each contour's at its own radius)",
)
E_LINES = SupplyInfo(
    "E_lines",
    "scalar",
    "power",
    "the line arms' E per length (with their sides' mean velocity, eq. energyjumpsurf) integrated "
    "over the part of each line inside the smallest contour",
)
D_LINES = SupplyInfo(
    "D_lines",
    "scalar",
    "power",
    "the line arms' W - P·w per length (w the tip's velocity) integrated over the part of each line "
    "inside the smallest contour, E_lines + ∫ P_line·(X̄_t - w) dS: what was subtracted from D and E",
)

#: the supplies of a tip, in report order
SUPPLIES = (P, E, W, D, A, G, F_EXT, G_C, J_E, BB, M, ADOT, P_LIMIT, E_LIMIT, P_LINES, E_LINES, D_LINES)

PARAMS = Block(
    "SheetTipParams",
    "Material parameters.",
    {
        "mu": array("scalar", "mass per area (required unless every contour gives mu)", sign="positive"),
        "a": array(
            "matrix",
            "reference metric a_ab at the tip (N×2×2); default the ds-weighted mean of X_a·X_b over "
            "the smallest contour, else the identity",
        ),
    },
)

TIP = Block(
    "SheetTipState",
    "The tip λ0(t): where it is and how it moves.",
    {
        "lam0": array("pair", "the tip's material position λ0^a", required=True),
        "lam0_dot": array("pair", "the tip's total material velocity dλ0^a/dt", required=True),
        "X": array("vector", "the tip's spatial position", required=True),
        "w": array(
            "vector",
            "the tip's spatial velocity; default X_t + s τ of the first face or strand along the "
            "tip's motion, else of the smallest contour (steady tips)",
        ),
        "e": array("pair", "the crack direction e^a (normalised in a); default lam0_dot / adot"),
        "t": array("scalar", "time of each sample (boosts then move X)"),
        "agent": named_vector(
            "who applies -P: 'tip' (default, also 'discontinuity'), 'arm:NAME' (that arm's material "
            "at the tip: a substrate, a waist), 'contour-mean' (the ds-weighted mean X_t of the "
            "smallest contour) or a velocity (boosted with the data)",
            AGENT_NAMES,
        ),
        "passive": Field("bool", "the tip cannot create energy: check E >= 0 (G(tip) >= G_c)"),
        "steady": Field(
            "bool", "fields stationary in the tip's frame: checks j_integral and steady compatibility"
        ),
        "ideal": Field("bool", "the tip dissipates nothing (E = 0): checks griffith, G(tip) = G_c"),
    },
)

CONTOUR = Block(
    "SheetTipContour",
    "A contour around the tip, sampled at K points (arrays N×K×…).",
    {
        "eps": array(
            "scalar",
            "nominal radius (one number; used for the limit eps -> 0)",
            required=True,
            sign="positive",
        ),
        "n": array("points_pair", "unit co-normal n_a (covariant) pointing away from the tip (or give lam)"),
        "ds": array("points", "quadrature weights (metric length; or give lam)", sign="nonnegative"),
        "lam": array(
            "points_pair",
            "material positions of the points, in order along the contour: without n and ds the tool "
            "forms them (central differences, trapezoid weights in the metric)",
        ),
        "closed": Field("bool", "with lam: the contour closes on itself (default: it runs face to face)"),
        "X_a": array("points_frame", "∂aX at each point", required=True),
        "X_t": array("points_vector", "material velocity at each point", required=True),
        "sigma": array("points_matrix", "surface stress sigma^ab (symmetric)", required=True),
        "mu": array("points", "mass per area at each point", sign="positive"),
    },
)

FACE_SIDE = Block(
    "SheetTipFaceSide",
    "The one-sided state of a crack face at points near the tip (checks free_faces).",
    {
        "n": array("pair", "co-normal of the face, pointing out of the material", required=True),
        "X_a": array("frame", "∂aX on the face", required=True),
        "sigma": array("matrix", "surface stress sigma^ab on the face (symmetric)", required=True),
    },
)

LINE_JUMP = Block(
    "SheetTipLineJump",
    "The line λ0(l, t) at L points approaching the tip (arrays N×L×…).",
    {
        "l": array(
            "points", "metric distance of each point from the tip along the line (> 0)", required=True
        ),
        "lam0_dot": array("points_pair", "∂tλ0^a at each point", required=True),
        "lam0_l": array("points_pair", "∂lλ0^a at each point", required=True),
    },
)

LINE_SIDE = Block(
    "SheetTipLineSide",
    "One side's limits at the line's points (arrays N×L×…), as a sheet document's side.",
    {
        "X": array("points_vector", "position", required=True),
        "X_a": array("points_frame", "tangents ∂aX", required=True),
        "X_t": array("points_vector", "material velocity", required=True),
        "sigma": array("points_matrix", "surface stress sigma^ab (symmetric)", required=True),
        "mu": array("points", "this side's mass per area (default params.mu)", sign="positive"),
    },
)

LINE = Block(
    "SheetTipLine",
    "A line's jump state at points approaching the tip: the sheet body's checks and P, E per length "
    "(docs/reference/spec.md §2.2), with the points along an axis after the sample axis.",
    {
        "jump": Field("block", "the line at its points", required=True, block=LINE_JUMP),
        "plus": Field("block", "the side that ν = θ × N points into", required=True, block=LINE_SIDE),
        "minus": Field("block", "the other side", required=True, block=LINE_SIDE),
    },
)

ARM = Block(
    "SheetTipArm",
    "A curve of ∂V that ends at the tip.",
    {
        "role": Field(
            "literal",
            "'face' (a free edge), 'line' (a fold, a seam) or 'strand' (a concentrated force or mass)",
            required=True,
            choices=ROLES,
        ),
        "t": array("pair", "unit material tangent t^a, pointing away from the tip", required=True),
        "tau": array("vector", "spatial unit tangent t^a X_a on the arm", required=True),
        "X": array("vector", "position at the tip (checked against tip.X)"),
        "X_t": array("vector", "material velocity at the tip (faces, strands, and lines that carry f or m)"),
        "f": array("scalar", "concentrated tension (force; default 0)"),
        "m": array("scalar", "concentrated mass per length (default 0)", sign="nonnegative"),
        "gamma": array("scalar", "edge energy per length gamma = -L_S (default 0)"),
        "side": Field("block", "a face's one-sided state near the tip", block=FACE_SIDE),
        "line": Field("block", "a line's jump state at points approaching the tip", block=LINE),
    },
)


def _first(bad: np.ndarray) -> int:
    return int(np.argmax(bad))


def _symmetric(s: np.ndarray, field: str) -> None:
    size = np.sqrt(np.einsum("...ab,...ab->...", s, s))
    bad = ~(np.abs(s[..., 0, 1] - s[..., 1, 0]) <= SYMMETRY_RTOL * size)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise JumpcheckError("not symmetric: sigma^12 differs from sigma^21", field=field, index=index)


def _rank(X_a: np.ndarray, field: str) -> None:
    X_1, X_2 = X_a[..., 0, :], X_a[..., 1, :]
    cross = np.linalg.norm(np.cross(X_1, X_2), axis=-1)
    bad = ~(cross > RANK_RTOL * np.linalg.norm(X_1, axis=-1) * np.linalg.norm(X_2, axis=-1))
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise JumpcheckError("X_1 and X_2 must span a plane (rank 2)", field=field, index=index)


def _finish(doc: Document) -> None:
    with np.errstate(over="ignore", invalid="ignore"):  # an overflowing entry fails the check it meets
        _check(doc)


def _check_line(arm: Any, where: str, params_mu: Any) -> None:
    """A line block: on a line arm, every array with the same number of points, frames of rank 2,
    symmetric stresses, a mass per area, and points at positive distances from the tip."""
    if arm.role != "line":
        raise JumpcheckError("only a line has a line jump state", field=f"{where}.line")
    line = arm.line
    K = line.jump.l.shape[1]
    blocks = {"jump": line.jump, "plus": line.plus, "minus": line.minus}
    for label, block in blocks.items():
        for key in ("l", "lam0_dot", "lam0_l", "X", "X_a", "X_t", "sigma", "mu"):
            value = getattr(block, key, None)
            if value is not None and value.shape[1] != K:
                message = f"has {value.shape[1]} points, but jump.l has {K}"
                raise JumpcheckError(message, field=f"{where}.line.{label}.{key}")
    if not (line.jump.l > 0).all():
        raise JumpcheckError("distances from the tip must be > 0", field=f"{where}.line.jump.l")
    if K > 1 and not (np.diff(line.jump.l, axis=1) > 0).all():
        raise JumpcheckError(
            "the points must be ordered away from the tip (increasing l)", field=f"{where}.line.jump.l"
        )
    for label in ("plus", "minus"):
        side = blocks[label]
        _rank(side.X_a, f"{where}.line.{label}.X_a")
        _symmetric(side.sigma, f"{where}.line.{label}.sigma")
        if side.mu is None and params_mu is None:
            raise JumpcheckError("required unless both sides give mu", field="params.mu")


def _check(doc: Document) -> None:
    """The checks of a tip document beyond its fields' own: its contours, arms, parameters and
    agent."""
    params_mu = doc.params.mu if doc.params is not None else None
    for name, c in doc.contours.items():
        _check_contour(c, f"contours.{name}", params_mu)
    for name, arm in doc.arms.items():
        _check_arm(arm, f"arms.{name}", params_mu)
    if doc.params is not None and doc.params.a is not None:
        a = doc.params.a
        _symmetric(a, "params.a")
        bad = ~((a[:, 0, 0] > 0) & (a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0] > 0))
        if bad.any():
            raise JumpcheckError("must be positive definite", field="params.a", index=(_first(bad),))
    _check_agent(doc)
    if doc.tip.e is not None and not (np.abs(doc.tip.e) > 0).any(axis=-1).all():
        raise JumpcheckError(
            "must not be zero", field="tip.e", index=(_first(~(np.abs(doc.tip.e) > 0).any(-1)),)
        )


def _check_contour(c: Any, where: str, params_mu: Any) -> None:
    """A contour: one radius, its points given (lam, or n and ds), every field on them."""
    if c.eps.shape[0] != 1:
        raise JumpcheckError("one number (the contour's nominal radius)", field=f"{where}.eps")
    if c.lam is None and (c.n is None or c.ds is None):
        missing = "n" if c.n is None else "ds"
        raise JumpcheckError("required unless lam gives the contour's points", field=f"{where}.{missing}")
    ref = "n" if c.n is not None else "lam"
    K = getattr(c, ref).shape[1]
    if c.lam is not None and c.n is None and K < 2 + bool(c.closed):
        least = 2 + bool(c.closed)
        raise JumpcheckError(f"needs at least {least} points to form co-normals", field=f"{where}.lam")
    for key in ("n", "ds", "lam", "X_a", "X_t", "sigma", "mu"):
        value = getattr(c, key)
        if value is not None and value.shape[1] != K:
            message = f"has {value.shape[1]} points, but {ref} has {K}"
            raise JumpcheckError(message, field=f"{where}.{key}")
    _rank(c.X_a, f"{where}.X_a")
    _symmetric(c.sigma, f"{where}.sigma")
    if c.mu is None and params_mu is None:
        raise JumpcheckError(f"required unless every contour gives mu ({where} does not)", field="params.mu")


def _check_arm(arm: Any, where: str, params_mu: Any) -> None:
    """An arm: a velocity where it moves material or carries f or m; its line's jump state; a side
    only on a face."""
    carries = any(v is not None and (v != 0).any() for v in (arm.f, arm.m))
    if arm.X_t is None and (arm.role != "line" or carries):
        what = "a line that carries f or m" if arm.role == "line" else f"a {arm.role}"
        raise JumpcheckError(f"required for {what}", field=f"{where}.X_t")
    if arm.line is not None:
        _check_line(arm, where, params_mu)
    if arm.side is not None:
        if arm.role != "face":
            raise JumpcheckError("only a face has a one-sided state here", field=f"{where}.side")
        _rank(arm.side.X_a, f"{where}.side.X_a")
        _symmetric(arm.side.sigma, f"{where}.side.sigma")


def _check_agent(doc: Document) -> None:
    """An agent ``arm:NAME`` names an arm with a velocity; ``contour-mean`` needs a contour."""
    agent = doc.tip.agent
    if isinstance(agent, str) and agent.startswith("arm:"):
        arm = doc.arms.get(agent[4:])
        if arm is None or arm.X_t is None:
            known = ", ".join(f"arm:{k}" for k, v in doc.arms.items() if v.X_t is not None) or "none"
            raise JumpcheckError(
                f"no arm {agent[4:]!r} with a velocity X_t (known: {known})", field="tip.agent"
            )
    if isinstance(agent, str) and agent == "contour-mean" and not doc.contours:
        raise JumpcheckError("'contour-mean' needs a contour", field="tip.agent")


DOCUMENT = document_block(
    "sheet-tip",
    "A point where a sheet's line discontinuities and free edges end and meet (a crack or tear tip).",
    {
        "params": Field("block", "material parameters", block=PARAMS, default=None),
        "tip": Field("block", "the tip's state", required=True, block=TIP),
        "contours": Field("map", "contours around the tip, by name", block=CONTOUR, default={}),
        "arms": Field("map", "the arms that end at the tip, by name", block=ARM, default={}),
    },
    _finish,
    supplies=SUPPLIES,
    name="SheetTip",
    who="a sheet tip",
)


__all__ = [
    "ADOT",
    "AGENT_NAMES",
    "ARM",
    "BB",
    "CONTOUR",
    "DOCUMENT",
    "D_LINES",
    "E_LIMIT",
    "E_LINES",
    "FACE_SIDE",
    "F_EXT",
    "G_C",
    "J_E",
    "PARAMS",
    "P_LIMIT",
    "P_LINES",
    "ROLES",
    "SUPPLIES",
    "TIP",
    "A",
    "D",
    "E",
    "G",
    "M",
    "P",
    "W",
]
