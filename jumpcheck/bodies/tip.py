"""The sheet-tip body: document -> state -> point balances (docs/reference/spec.md §2.4;
docs/reference/tips.md §3).

The state stacks what the document gives by name: every contour's points one after the other
along one axis of points (``bounds`` says where each contour lies, smallest radius first), every
arm along an axis of arms, every face's one-sided state along an axis of sides. The shared state
transforms (boosts, rotations, sample selection) then act on them as on any body's arrays.

Choices (docs/reference/tips.md §8): ``L_S = -gamma`` and ``θ^R - θ^L = -Σ_k t_k`` (A-1, A-2; the
paper fixes neither, and these make the boundary-boundary term ``d/dt ∫_∂V L_S dS``);
``∂tλ0^a`` at the tip is its total derivative (A-3); the Galilean-invariant ``E`` is absorbed by
an agent moving with the tip, ``E = D + BB`` (A-6: the paper's mean of two sides' velocities,
eq. ``energyjumpsurf``, has no counterpart where three or more pieces meet).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from ..formats.tip import DOCUMENT, SUPPLIES
from ..kernels import tip as k
from ..kernels._jump import Jump, norm
from ..kernels.sheet import contract
from ..kernels.supplies import Kinematics, absorbed
from ..quantities import CheckInfo
from . import _tip_lines
from ._base import Body, CheckResult, Evaluation, Partial, n_rows, spatial

#: how closely an arm's tangent must follow the tip's motion for ``X_t + s τ = w`` to apply
_ALONG_RTOL = 1e-9
#: beyond this fraction of adot, lam0_dot is not along the crack (e, the faces): a kinked crack
_KINK_RTOL = 1e-6
_NO_SPEED = "the tip does not move through the material (adot = 0)"
#: the checks of the point's own supplies, which a line supply without a point limit leaves
#: undefined (``j_integral`` compares the smallest contour's D and J_e, both with the lines' share)
_AT_THE_POINT = ("tip_momentum", "tip_energy", "griffith", "dissipation", "contour_independence")


def _no_limit(found: _tip_lines.Limit) -> str:
    """Why a line arm leaves the point's supplies undefined: its divergent exponents."""
    nearest = min(_tip_lines.NEAREST, found.points)
    parts = [
        f"{q} ~ l^{e[0]:.3g} ± {e[1]:.2g}"
        for q, e in found.exponents.items()
        if e is not None and e[0] + _tip_lines.Z * e[1] <= -1.0 + 1e-9
    ]
    return (
        f"the point limit does not exist: line arm {found.name} has {' and '.join(parts)} per length "
        f"over its {nearest} points nearest the tip, not integrable as l -> 0 (an exponent > -1 is; "
        "docs/reference/tips.md §7)"
    )


@dataclass(frozen=True)
class Contours:
    """Every contour's points along one axis (``(N, K, ...)``), smallest radius first."""

    n: np.ndarray
    ds: np.ndarray
    X_a: np.ndarray = spatial()
    X_t: np.ndarray = spatial("velocity")
    sigma: np.ndarray = field(default=None)  # type: ignore[arg-type]
    mu: np.ndarray = field(default=None)  # type: ignore[arg-type]
    #: (start, stop) of each contour's points, and its radius, smallest radius first
    bounds: tuple[tuple[int, int], ...] = ()
    eps: tuple[float, ...] = ()

    def part(self, c: int) -> dict[str, np.ndarray]:
        start, stop = self.bounds[c]
        return {
            "n": self.n[:, start:stop],
            "ds": self.ds[:, start:stop],
            "X_a": self.X_a[:, start:stop],
            "X_t": self.X_t[:, start:stop],
            "sigma": self.sigma[:, start:stop],
            "mu": self.mu[:, start:stop],
        }


@dataclass(frozen=True)
class Arms:
    """Every arm along one axis (``(N, A, ...)``)."""

    t: np.ndarray
    tau: np.ndarray = spatial()
    X_t: np.ndarray = spatial("velocity")
    X: np.ndarray = spatial("position")
    f: np.ndarray = field(default=None)  # type: ignore[arg-type]
    m: np.ndarray = field(default=None)  # type: ignore[arg-type]
    gamma: np.ndarray = field(default=None)  # type: ignore[arg-type]
    names: tuple[str, ...] = ()
    roles: tuple[str, ...] = ()
    has_X: tuple[bool, ...] = ()
    has_X_t: tuple[bool, ...] = ()


@dataclass(frozen=True)
class Sides:
    """The one-sided states of the faces that give one (``(N, S, ...)``), and their arms."""

    n: np.ndarray
    X_a: np.ndarray = spatial()
    sigma: np.ndarray = field(default=None)  # type: ignore[arg-type]
    arm: tuple[int, ...] = ()


@dataclass(frozen=True)
class TipState:
    lam0_dot: np.ndarray
    X: np.ndarray = spatial("position")
    #: the tip's spatial velocity (given, or taken from an arm or a contour)
    w: np.ndarray = spatial("velocity")
    a: np.ndarray = field(default=None)  # type: ignore[arg-type]
    e: np.ndarray | None = None
    t: np.ndarray | None = None
    contours: Contours = field(default=None)  # type: ignore[assignment]
    arms: Arms = field(default=None)  # type: ignore[assignment]
    sides: Sides = field(default=None)  # type: ignore[assignment]
    steady: bool = False
    ideal: bool = False
    #: the agent's velocity, when the document gives one (tip.agent)
    V_agent: np.ndarray | None = spatial("velocity", None)
    #: the line arms' jump states at their points (arms.NAME.line), if any
    lines: _tip_lines.Lines | None = None


def _one_contour(C: Contours, c: int) -> Contours:
    """Contour ``c`` of ``C`` alone."""
    start, stop = C.bounds[c]
    cut = {name: getattr(C, name)[:, start:stop] for name in ("n", "ds", "X_a", "X_t", "sigma", "mu")}
    return replace(C, **cut, bounds=((0, stop - start),), eps=(C.eps[c],))


def _stack(values: list[np.ndarray], trailing: tuple[int, ...], axis_len: int = 0) -> np.ndarray:
    """Arrays ``(n_i, *trailing)`` (or ``(n_i, K_i, *trailing)``) one after the other along a new
    axis (or their K axes, ``axis_len`` > 0), broadcast to the largest sample count."""
    if not values:
        return np.zeros((1, 0, *trailing))
    n = max(v.shape[0] for v in values)
    parts = [np.broadcast_to(v, (n, *v.shape[1:])) for v in values]
    if axis_len:
        return np.ascontiguousarray(np.concatenate(parts, axis=1))
    return np.ascontiguousarray(np.stack(parts, axis=1))


def _conormals(document: Document, c: Document) -> tuple[np.ndarray, np.ndarray]:
    """A contour's co-normals and weights: as given, or formed from its points ``lam``."""
    if c.n is not None and c.ds is not None:
        return c.n, c.ds
    params = document.params
    a = params.a if params is not None and params.a is not None else None
    return k.polygon_contour(lam=c.lam, lam0=document.tip.lam0, X_a=c.X_a, closed=bool(c.closed), a=a)


def _contours(document: Document, mu: np.ndarray) -> Contours:
    items = sorted(document.contours.items(), key=lambda kv: float(kv[1].eps[0]))
    bounds: list[tuple[int, int]] = []
    start = 0
    for _, c in items:
        K = c.X_a.shape[1]
        bounds.append((start, start + K))
        start += K
    mus = [
        c.mu if c.mu is not None else np.broadcast_to(mu[:, None], (mu.shape[0], c.X_a.shape[1]))
        for _, c in items
    ]
    geometry = [_conormals(document, c) for _, c in items]
    return Contours(
        n=_stack([n for n, _ in geometry], (2,), 1),
        ds=_stack([ds for _, ds in geometry], (), 1),
        X_a=_stack([c.X_a for _, c in items], (2, 3), 1),
        X_t=_stack([c.X_t for _, c in items], (3,), 1),
        sigma=_stack([c.sigma for _, c in items], (2, 2), 1),
        mu=_stack(mus, (), 1),
        bounds=tuple(bounds),
        eps=tuple(float(c.eps[0]) for _, c in items),
    )


_ZERO = np.zeros(1)
_ZERO_VECTOR = np.zeros((1, 3))


def _arms(document: Document) -> tuple[Arms, Sides]:
    items = list(document.arms.items())
    tip_X = document.tip.X

    def given(v: np.ndarray | None, default: np.ndarray) -> np.ndarray:
        return v if v is not None else default

    arms = Arms(
        t=_stack([a.t for _, a in items], (2,)),
        tau=_stack([a.tau for _, a in items], (3,)),
        X_t=_stack([given(a.X_t, _ZERO_VECTOR) for _, a in items], (3,)),
        X=_stack([given(a.X, tip_X) for _, a in items], (3,)),
        f=_stack([given(a.f, _ZERO) for _, a in items], ()),
        m=_stack([given(a.m, _ZERO) for _, a in items], ()),
        gamma=_stack([given(a.gamma, _ZERO) for _, a in items], ()),
        names=tuple(name for name, _ in items),
        roles=tuple(a.role for _, a in items),
        has_X=tuple(a.X is not None for _, a in items),
        has_X_t=tuple(a.X_t is not None for _, a in items),
    )
    with_side = [(i, a.side) for i, (_, a) in enumerate(items) if a.side is not None]
    sides = Sides(
        n=_stack([s.n for _, s in with_side], (2,)),
        X_a=_stack([s.X_a for _, s in with_side], (2, 3)),
        sigma=_stack([s.sigma for _, s in with_side], (2, 2)),
        arm=tuple(i for i, _ in with_side),
    )
    return arms, sides


def _metric(document: Document, contours: Contours) -> np.ndarray:
    """params.a; else the ds-weighted mean of X_a·X_b over the smallest contour; else the identity."""
    params = document.params
    if params is not None and params.a is not None:
        return params.a
    if contours.bounds:
        part = contours.part(0)
        metric = np.einsum("nkai,nkbi->nkab", part["X_a"], part["X_a"])
        total = part["ds"].sum(axis=1)
        if (total > 0).all():
            return np.einsum("nk,nkab->nab", part["ds"], metric) / total[:, None, None]
    return np.eye(2)[None]


def _along(a: np.ndarray, lam0_dot: np.ndarray, t: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Whether each arm's tangent follows the tip's motion, ``lam0_dot = s_k t_k`` (``(N, A)``)."""
    gap = lam0_dot[:, None, :] - s[..., None] * t
    size = np.sqrt(np.maximum(k.material_dot(a, lam0_dot, lam0_dot), 0.0))[:, None] + np.abs(s)
    return np.sqrt(np.maximum(k.material_dot(a, gap, gap), 0.0)) <= _ALONG_RTOL * size


def _tip_velocity(
    document: Document, lam0_dot: np.ndarray, a: np.ndarray, arms: Arms, contours: Contours
) -> np.ndarray:
    """tip.w, else X_t + s τ of the first face or strand along the tip's motion, else the
    ds-weighted mean of X_t + lam0_dot^a X_a over the smallest contour of a steady tip."""
    if document.tip.w is not None:
        return document.tip.w
    s = k.arm_rates(a=a, lam0_dot=lam0_dot, t=arms.t)
    along = _along(a, lam0_dot, arms.t, s)
    for i, role in enumerate(arms.roles):
        if role != "line" and along[:, i].all():
            return arms.X_t[:, i] + s[:, i, None] * arms.tau[:, i]
    if contours.bounds and document.tip.steady:
        part = contours.part(0)
        moving = part["X_t"] + np.einsum("na,nkai->nki", lam0_dot, part["X_a"])
        total = part["ds"].sum(axis=1)
        if (total > 0).all():
            return np.einsum("nk,nki->ni", part["ds"], moving) / total[:, None]
    raise JumpcheckError(
        "required: no face or strand follows the tip's motion and there is no steady contour to "
        "take the tip's velocity from",
        field="tip.w",
    )


@dataclass(frozen=True)
class TipEvaluation(Evaluation):
    """A tip's evaluation: its supplies are derived with the tip's own agents (:meth:`supplies`)."""

    #: the velocity (and its size) of each agent a name can give: ``arm:NAME``, ``contour-mean``
    agents: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    def supplies(self, agent: str = "tip") -> dict[str, Jump]:
        """P, W and the tip's brackets; ``D = A(w)``, ``E = D + BB``, and ``A`` with ``agent``."""
        b, kin = self.brackets, self.kinematics
        P, W = b["P"], b["W"]
        D = absorbed(P, W, kin.w, norm(kin.w))
        E = Jump(D.value + b["BB"].value, D.scale + b["BB"].scale)
        if agent in ("tip", "discontinuity"):
            A = D
        elif agent == "velocity":
            assert kin.V_agent is not None, "the agent 'velocity' comes with its V_agent"
            A = absorbed(P, W, kin.V_agent, norm(kin.V_agent))
        elif agent in self.agents:
            A = absorbed(P, W, *self.agents[agent])
        else:
            arms = ", ".join(name for name in self.agents if name.startswith("arm:")) or "no arm gives X_t"
            raise JumpcheckError(
                f"a sheet tip's agent is 'tip', 'arm:NAME' (an arm with X_t: {arms}), 'contour-mean' "
                f"(with a contour) or a velocity, not {agent!r}",
                field="agent",
            )
        D_lim = absorbed(b["P_limit"], b["W_limit"], kin.w, norm(kin.w))
        E_lim = Jump(D_lim.value + b["BB"].value, D_lim.scale + b["BB"].scale)
        out = {k_: v for k_, v in b.items() if k_ != "W_limit"}
        return {**out, "E": E, "D": D, "A": A, "E_limit": E_lim}

    def _agent_velocity(self, agent: str) -> np.ndarray:
        kin = self.kinematics
        if agent == "velocity" and kin.V_agent is not None:
            return kin.V_agent
        if agent in self.agents:
            return self.agents[agent][0]
        return kin.w

    def scales(self, agent: str = "tip") -> dict[str, np.ndarray] | None:
        """The physical, Galilean-invariant scale of every supply with ``agent`` (docs/reference/spec.md §9).

        ``physical`` holds the sizes of the invariant terms of ``P`` and of ``D = A(w)``
        (:func:`jumpcheck.kernels.tip.invariant_sizes` over the smallest contour, and the arms') and
        of the boundary-boundary term ``Σ |gamma_k| |s_k|``. ``E = D + BB``; ``A(V) = D + P·(w - V)``
        has ``scale_D + scale_P |V - w|``, invariant for every agent that moves with the data (the
        tip, an arm's material, the contour's mean, a velocity given as data); ``W = A(0)`` is not
        invariant, and neither is its scale."""
        if self.physical is None:
            return None
        w = self.kinematics.w
        sP, sD, sBB = self.physical["P"], self.physical["D"], self.physical["BB"]

        def of(V: np.ndarray) -> np.ndarray:
            return sD + sP * norm(V - w)

        return {
            "P": sP,
            "E": sD + sBB,
            "D": sD,
            "W": of(np.zeros_like(w)),
            "A": of(self._agent_velocity(agent)),
            "E_limit": sD + sBB,
            "P_limit": sP,
        }


class SheetTip(Body):
    name = "sheet-tip"
    document = DOCUMENT
    discontinuity = "tip"
    section = (
        "Point discontinuities in line discontinuities in a sheet, and a crack as a time-dependent boundary"
    )
    supplies = SUPPLIES
    checks = (
        CheckInfo("tip_position", "", "X_k - X_tip = 0", "every arm that gives X meets at the tip"),
        CheckInfo(
            "tip_velocity_compatibility",
            "velocityjumpsurf",
            "X_t + lam0_dot^a X_a = w (steady contours); X_t,k + s_k τ_k = w (arms along the motion)",
            "one spatial velocity for the tip, from every sector and arm",
        ),
        CheckInfo(
            "tip_mass",
            "transport",
            "M = Σ_Γ ds mu V_n + Σ_k m_k s_k = 0",
            "no mass is created at the tip (else P and E are not Galilean invariant)",
        ),
        CheckInfo(
            "tip_momentum",
            "spatiallagrangian",
            "P = Σ_Γ ds n_a[sigma^ab X_b + mu V_n X_t] + Σ_k [f_k τ_k + m_k s_k X_t,k]",
            "force supply P at the tip against the declared one",
        ),
        CheckInfo(
            "tip_energy",
            "temporallagrangian",
            "E = W + BB - P·w, W = Σ_Γ ds [n_a sigma^ab X_b·X_t + ½ mu V_n |X_t|²] + "
            "Σ_k [f_k τ_k·X_t,k + ½ m_k s_k |X_t,k|²]",
            "power supply E at the tip against the declared one",
        ),
        CheckInfo(
            "griffith",
            "temporallagrangian",
            "G(tip) - G_c = (D + BB)/adot = 0 (when tip.ideal)",
            "an ideal tip: the energy delivered per length of crack is the faces' fracture energy",
        ),
        CheckInfo(
            "free_faces",
            "boundarymomentumsurf",
            "n_a sigma^ab X_b = 0 on each face's side",
            "crack faces are free material boundaries (faces with a side state)",
        ),
        CheckInfo(
            "contour_independence",
            "",
            "P_c - P_0, W_c - W_0, M_c - M_0 = 0 over the contours",
            "the contour terms, less the line supplies each contour crosses, do not depend on the contour "
            "(two or more contours)",
        ),
        CheckInfo(
            "lines",
            "velocityjumpsurf, transport",
            "the sheet body's checks at each line arm's points (arms.NAME.line)",
            "the lines that end at the tip are line discontinuities: position, tangents, metric, "
            "compatibility and mass at their points",
        ),
        CheckInfo(
            "j_integral",
            "",
            "D - adot J_e = 0 (when tip.steady)",
            "a steady tip: the power absorbed moving with the tip is adot times the contour integral J_e",
        ),
        CheckInfo(
            "dissipation",
            "",
            "E >= 0 (when passive)",
            "a passive tip cannot create energy: G(tip) >= G_c (tip.passive, --passive)",
        ),
    )

    @classmethod
    def state(cls, document: Document) -> TipState:
        params = document.params
        mu = params.mu if params is not None and params.mu is not None else np.ones(1)
        contours = _contours(document, mu)
        arms, sides = _arms(document)
        tip = document.tip
        a = _metric(document, contours)
        w = _tip_velocity(document, tip.lam0_dot, a, arms, contours)
        agent = tip.agent
        return TipState(
            lam0_dot=tip.lam0_dot,
            X=tip.X,
            w=w,
            a=a,
            e=tip.e,
            t=tip.t,
            contours=contours,
            arms=arms,
            sides=sides,
            steady=bool(tip.steady),
            ideal=bool(tip.ideal),
            V_agent=agent if isinstance(agent, np.ndarray) else None,
            lines=_tip_lines.lines_of(document, mu),
        )

    @classmethod
    def default_agent(cls, state: TipState) -> str:
        return "tip"

    @staticmethod
    def notes(state: TipState) -> dict[str, str]:
        """docs/reference/tips.md A-9: a kinked crack, where the tip does not run along the crack
        (``|lam0_dot - adot e|_a`` beyond :data:`_KINK_RTOL` adot for a given ``e``, or a face whose
        tangent does not follow the motion, ``lam0_dot ≠ s_k t_k``). ``θ^R = -θ^L`` then fails and
        ``G = A/adot`` (per length of the path the tip runs) and ``J_e`` (along e) measure different
        things: a warning on the checks that compare them, not a failure."""
        a, lam0_dot = state.a, state.lam0_dot
        adot = k.material_speed(a=a, lam0_dot=lam0_dot)
        gaps = []
        if state.e is not None:
            e = state.e / k.material_speed(a=a, lam0_dot=state.e)[:, None]
            gap = lam0_dot - adot[:, None] * e
            gaps.append(np.sqrt(np.maximum(k.material_dot(a, gap, gap), 0.0)))
        faces = [i for i, role in enumerate(state.arms.roles) if role == "face"]
        if faces:
            t = state.arms.t[:, faces]
            s = k.arm_rates(a=a, lam0_dot=lam0_dot, t=t)
            gap = lam0_dot[:, None, :] - s[..., None] * t
            gaps.append(np.sqrt(np.maximum(k.material_dot(a, gap, gap), 0.0)).max(axis=1))
        if not gaps:
            return {}
        n = n_rows(state)
        gap, adot = np.broadcast_arrays(np.maximum.reduce(gaps), adot)
        ratio = np.broadcast_to(np.divide(gap, adot, out=np.zeros(adot.shape), where=adot > 0), (n,))
        kinked = ratio > _KINK_RTOL
        if not kinked.any():
            return {}
        note = (
            f"the tip does not run along its crack at {int(kinked.sum())} of {kinked.size} samples "
            f"(largest |lam0_dot - adot e|/adot, e or a face's tangent, {float(ratio.max()):.3g}): a "
            "kinked crack (docs/reference/tips.md §8, A-9); G = A/adot is per length of the tip's "
            "path, J_e along e"
        )
        return {"griffith": note, "j_integral": note, "dissipation": note}

    @staticmethod
    def point_limits(state: TipState) -> tuple[dict[str, str], dict[str, Any] | None]:
        """Whether each line arm's P and E per length have a point limit (docs/reference/tips.md
        §7): the exponent of ``|P|``, ``|E| ~ l^p`` over the points nearest the tip
        (:func:`~jumpcheck.bodies._tip_lines.exponent`). ``∫_0 P_line dS`` exists iff ``p > -1``; a
        line with ``p <= -1`` beyond its uncertainty makes the point's own balances
        (:data:`_AT_THE_POINT`) n/a with that reason. The report's ``arms.NAME.line`` gives them."""
        if state.lines is None:
            return {}, None
        found = _tip_lines.limits(state.lines, n_rows(state), state.w)
        arms = {f.name: {"line": f.entry()} for f in found}
        reasons = [_no_limit(f) for f in found if f.integrable is False]
        if not reasons:
            return {}, arms
        return dict.fromkeys(_AT_THE_POINT, "; ".join(reasons)), arms

    @staticmethod
    def spreads(document: Document) -> bool:
        """A measured tip (one extracted from fields: it has an ``extraction`` block) with two or
        more contours measures its own uncertainty: the spread of its supplies over the radii."""
        return getattr(document, "extraction", None) is not None and len(document.contours) >= 2

    @classmethod
    def spread(
        cls, state: TipState, m: int, agent: str
    ) -> tuple[dict[str, list[np.ndarray]], dict[str, np.ndarray]]:
        """δ of a measured tip's supplies: half their range over the contours, each contour
        evaluated alone with the arms (docs/reference/spec.md §9: the extraction's own systematic
        estimate; the contour terms of an exact field do not depend on the radius, the tip
        formulation's §3.4, so what they do is what the fields leave unresolved: noise, an
        interpolation, a term that grows with eps). ``griffith`` gets E's δ over ``adot``, and
        ``tip_mass`` M's; the other checks compare data the contours give once."""
        C = state.contours
        values: list[dict[str, np.ndarray]] = []
        for c in range(len(C.bounds)):
            ev = cls.evaluate(replace(state, contours=_one_contour(C, c)), checks=False)
            sup = {name: q.value for name, q in ev.supplies(agent).items()}
            adot = sup["adot"]
            sup["G"] = np.divide(
                sup["A"], adot, out=np.zeros(np.broadcast(sup["A"], adot).shape), where=adot > 0
            )
            values.append({name: np.broadcast_to(v, (m, *np.shape(v)[1:])) for name, v in sup.items()})
        spread = {
            name: 0.5
            * (np.max([v[name] for v in values], axis=0) - np.min([v[name] for v in values], axis=0))
            for name in values[0]
        }
        adot = values[0]["adot"]
        griffith = np.divide(spread["E"], adot, out=np.zeros(m), where=adot > 0)
        return {"griffith": [griffith], "tip_mass": [spread["M"]]}, spread

    has_coordinates = True

    @classmethod
    def change_coordinates(cls, state: TipState, L: np.ndarray) -> TipState:
        """The state in material coordinates ``λ' = L λ`` (docs/reference/tips.md §4): ``lam0_dot``,
        ``e``, the arms' ``t`` and the stresses contravariant (``sigma' = L sigma Lᵀ``), the
        co-normals, frames ``X_a`` and the metric covariant; ``ds`` is metric length."""
        L_inv = np.linalg.inv(L)

        def up(v: np.ndarray) -> np.ndarray:
            return np.einsum("ab,...b->...a", L, v)

        def down(v: np.ndarray) -> np.ndarray:
            return np.einsum("...b,ba->...a", v, L_inv)

        def frame(X_a: np.ndarray) -> np.ndarray:
            return np.einsum("...bi,ba->...ai", X_a, L_inv)

        def stress(s: np.ndarray) -> np.ndarray:
            return np.einsum("ac,...cd,bd->...ab", L, s, L)

        C, sides = state.contours, state.sides
        return replace(
            state,
            lam0_dot=up(state.lam0_dot),
            e=None if state.e is None else up(state.e),
            a=np.einsum("ca,...cd,db->...ab", L_inv, state.a, L_inv),
            contours=replace(C, n=down(C.n), X_a=frame(C.X_a), sigma=stress(C.sigma)),
            arms=replace(state.arms, t=up(state.arms.t)),
            sides=replace(sides, n=down(sides.n), X_a=frame(sides.X_a), sigma=stress(sides.sigma)),
            lines=_tip_lines.changed(state.lines, up, frame, stress),
        )

    @classmethod
    def evaluate(cls, state: TipState, *, checks: bool = True) -> TipEvaluation:
        """The tip's brackets (first contour plus arms, and their eps -> 0 limits), kinematics,
        physical sizes, agents and, with ``checks``, the check results."""
        a, lam0_dot, arms, C = state.a, state.lam0_dot, state.arms, state.contours
        adot = k.material_speed(a=a, lam0_dot=lam0_dot)
        moving = adot > 0
        e = cls._direction(state, lam0_dot, adot, moving)
        s = k.arm_rates(a=a, lam0_dot=lam0_dot, t=arms.t)
        on_arms = k.arm_fluxes(f=arms.f, m=arms.m, s=s, tau=arms.tau, X_t=arms.X_t)
        n = n_rows(state)
        lines = (
            _tip_lines.evaluate(state.lines, n, state.w, checks=checks) if state.lines is not None else None
        )
        per_contour, D_contour = cls._fluxes(state, lines, on_arms)
        first = per_contour[0] + on_arms if per_contour else on_arms
        BB = k.boundary_boundary(gamma=arms.gamma, s=s)
        J_contour = k.contour_release(**C.part(0), w=state.w, e=e) if per_contour else None
        J_e = k.energy_release(J_contour=J_contour, a=a, t=arms.t, e=e, f=arms.f, m=arms.m, s=s)
        limit = cls._limit(np.array(C.eps), per_contour, on_arms)
        G_c = np.divide(-BB.value, adot, out=np.zeros(np.broadcast(BB.value, adot).shape), where=moving)
        reach = C.eps[0] if C.bounds else None
        brackets = {
            "P": first.P,
            "W": first.W,
            "G_c": Jump(G_c, np.divide(BB.scale, adot, out=np.zeros_like(G_c), where=moving)),
            "J_e": J_e,
            "BB": BB,
            "M": first.M,
            "adot": Jump(adot, adot),
            "P_limit": limit[0],
            "W_limit": limit[1],
            "P_lines": lines.total("P", reach) if lines else Jump(np.zeros((1, 3)), np.zeros(1)),
            "E_lines": lines.total("E", reach) if lines else Jump(np.zeros(1), np.zeros(1)),
            "D_lines": lines.total("D", reach) if lines else Jump(np.zeros(1), np.zeros(1)),
        }
        kinematics = Kinematics.of(
            X_t_plus=state.w, X_t_minus=state.w, w=state.w, speed=adot, V_agent=state.V_agent
        )
        agents = cls._agents(state, bool(per_contour))
        physical = cls._physical(state, s, bool(per_contour), BB)
        if lines is not None and reach is not None:  # the sizes of what was subtracted
            physical["P"] = physical["P"] + brackets["P_lines"].scale
            physical["D"] = physical["D"] + brackets["D_lines"].scale
        results: dict[str, CheckResult] = {}
        if checks:
            results = cls._checks(state, per_contour, first, s, adot, J_e, BB, physical, D_contour)
            results["lines"] = (
                lines.residuals if lines else "no line arm gives its jump state (arms.NAME.line)"
            )
        return TipEvaluation(results, brackets, kinematics, physical, agents=agents)

    @staticmethod
    def _fluxes(
        state: TipState, lines: _tip_lines.LineResults | None, on_arms: k.Fluxes
    ) -> tuple[list[k.Fluxes], Jump]:
        """Each contour's fluxes less the supplies of the line arms it crosses (the tip
        formulation's §3.4: ``∫_0^eps P_line dS`` and the share of ``W``, so that what is left is
        the point's own at every radius), and ``D = A(w)`` of the smallest contour with the arms
        before that subtraction (``j_integral``: ``J_e``'s contour integral holds the lines'
        share too, ``D_line = adot J_line`` per length on a steady line)."""
        C, w = state.contours, state.w
        raw = [k.contour_fluxes(**C.part(c), lam0_dot=state.lam0_dot) for c in range(len(C.bounds))]
        first = raw[0] + on_arms if raw else on_arms
        D_contour = absorbed(first.P, first.W, w, norm(w))
        if lines is None:
            return raw, D_contour
        out = []
        for fluxes, eps in zip(raw, C.eps, strict=True):
            P, W = lines.subtracted(eps, np.broadcast_to(w, (n_rows(state), 3)))
            out.append(
                k.Fluxes(
                    Jump(fluxes.P.value - P.value, fluxes.P.scale + P.scale),
                    Jump(fluxes.W.value - W.value, fluxes.W.scale + W.scale),
                    fluxes.M,
                )
            )
        return out, D_contour

    @staticmethod
    def _direction(state: TipState, lam0_dot: np.ndarray, adot: np.ndarray, moving: np.ndarray) -> np.ndarray:
        """The unit direction e of the tip's motion: the declared ``e`` normalised, else
        lam0_dot / adot where the tip moves (zero where it is at rest)."""
        if state.e is not None:
            e: np.ndarray = state.e / k.material_speed(a=state.a, lam0_dot=state.e)[:, None]
            return e
        return np.divide(
            lam0_dot,
            adot[:, None],
            out=np.zeros(np.broadcast(lam0_dot, adot[:, None]).shape),
            where=moving[:, None],
        )

    @staticmethod
    def _limit(eps: np.ndarray, per_contour: list[k.Fluxes], on_arms: k.Fluxes) -> list[Jump]:
        """P and W at eps -> 0: the contours' fluxes extrapolated by the least-squares line through
        ``(eps_c, q_c)`` (:func:`~jumpcheck.kernels.tip.extrapolation_weights`), plus the arms'
        fluxes; the arms' alone when no contour is given."""
        if not per_contour:
            return [on_arms.P, on_arms.W]
        weights = k.extrapolation_weights(eps)
        return [
            Jump(
                sum(wc * getattr(fc, q).value for wc, fc in zip(weights, per_contour, strict=True))
                + getattr(on_arms, q).value,
                sum(abs(wc) * getattr(fc, q).scale for wc, fc in zip(weights, per_contour, strict=True))
                + getattr(on_arms, q).scale,
            )
            for q in ("P", "W")
        ]

    @staticmethod
    def _agents(state: TipState, contours: bool) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The velocities an agent may move with: each arm's declared X_t and, with contours, the
        length-weighted mean X_t of the innermost contour."""
        arms = state.arms
        agents = {
            f"arm:{name}": (arms.X_t[:, i], norm(arms.X_t[:, i]))
            for i, name in enumerate(arms.names)
            if arms.has_X_t[i]
        }
        if contours:
            part = state.contours.part(0)
            total = part["ds"].sum(axis=1)
            mean = np.einsum("nk,nki->ni", part["ds"], part["X_t"]) / np.where(total > 0, total, 1.0)[:, None]
            agents["contour-mean"] = (mean, norm(mean))
        return agents

    @staticmethod
    def _physical(state: TipState, s: np.ndarray, contours: bool, BB: Jump) -> dict[str, Any]:
        """The physical sizes of P, D (the arms' and, with contours, the innermost contour's) and BB."""
        arms = state.arms
        sizes = [k.arm_invariant_sizes(f=arms.f, m=arms.m, s=s, tau=arms.tau, X_t=arms.X_t, w=state.w)]
        if contours:
            sizes.append(k.invariant_sizes(**state.contours.part(0), lam0_dot=state.lam0_dot, w=state.w))
        physical: dict[str, Any] = {  # arrays: sizes is never empty, so no sum is the int 0
            "P": sum(p for p, _ in sizes),
            "D": sum(d for _, d in sizes),
            "BB": BB.scale,
        }
        return physical

    @staticmethod
    def _checks(
        state: TipState,
        per_contour: list[k.Fluxes],
        first: k.Fluxes,
        s: np.ndarray,
        adot: np.ndarray,
        J_e: Jump,
        BB: Jump,
        physical: dict[str, Any],
        D_contour: Jump,
    ) -> dict[str, CheckResult]:
        """The checks; those that compare the power D are stated on its invariant scale
        (``physical``, docs/reference/spec.md §9), so that their verdicts do not depend on the frame."""
        arms, w = state.arms, state.w
        results: dict[str, CheckResult] = {}
        given = [i for i in range(len(arms.names)) if arms.has_X[i]]
        results["tip_position"] = [
            Jump(arms.X[:, i] - state.X, norm(arms.X[:, i]) + norm(state.X)) for i in given
        ] or "no arm gives its position X"
        results["tip_velocity_compatibility"] = SheetTip._compatibility(state, s)
        results["tip_mass"] = [first.M]
        moving = adot > 0
        D = absorbed(first.P, first.W, w, norm(w))
        if state.ideal:
            safe = np.where(moving, adot, 1.0)
            griffith = Jump((D.value + BB.value) / safe, (physical["D"] + physical["BB"]) / safe)
            results["griffith"] = Partial.where(moving, [griffith], _NO_SPEED)
        else:
            results["griffith"] = "the tip is not declared ideal (tip.ideal)"
        if state.sides.arm:
            sides = state.sides
            results["free_faces"] = [
                k.traction_free(n=sides.n[:, j], sigma=sides.sigma[:, j], X_a=sides.X_a[:, j])
                for j in range(len(sides.arm))
            ]
        else:
            results["free_faces"] = "no face gives its one-sided state (arms.NAME.side)"
        if len(per_contour) >= 2:
            base = per_contour[0]
            results["contour_independence"] = [
                Jump(
                    getattr(fc, q).value - getattr(base, q).value,
                    getattr(fc, q).scale + getattr(base, q).scale,
                )
                for fc in per_contour[1:]
                for q in ("P", "W", "M")
            ]
        else:
            results["contour_independence"] = "fewer than two contours"
        if state.steady:
            results["j_integral"] = [
                Jump(D_contour.value - adot * J_e.value, physical["D"] + adot * J_e.scale)
            ]
        else:
            results["j_integral"] = "the tip is not declared steady (tip.steady)"
        return results

    @staticmethod
    def _compatibility(state: TipState, s: np.ndarray) -> CheckResult:
        """``X_t + lam0_dot^a X_a = w`` at every point of every contour of a steady tip; for each
        face or strand along the motion ``X_t,k + s_k τ_k = w``; for a face with a side state
        otherwise ``X_t,k + lam0_dot^a X_a(side) = w``. Each is sized by its invariant terms,
        ``|X_t - w|`` and ``|lam0_dot^a| |X_a|`` (``|s_k| |τ_k|``): a boost does not change them."""
        arms, C, w, lam0_dot = state.arms, state.contours, state.w, state.lam0_dot
        parts: list[Jump] = []
        applies: list[np.ndarray] = []
        n = n_rows(state)  # the samples of the chunk
        if state.steady and C.bounds:
            moving = C.X_t + np.einsum("na,nkai->nki", lam0_dot, C.X_a) - w[:, None, :]
            # sized by the velocity relative to the tip, which a boost does not change
            relative = norm(C.X_t - w[:, None, :])
            size = relative + np.einsum("na,nka->nk", np.abs(lam0_dot), norm(C.X_a))
            parts.append(Jump(moving, np.sqrt(np.einsum("nk,nk->n", size, size))))
            applies.append(np.ones(n, dtype=bool))
        along = _along(state.a, lam0_dot, arms.t, s)
        sides = dict(zip(state.sides.arm, range(len(state.sides.arm)), strict=True))
        for i, role in enumerate(arms.roles):
            if role == "line":
                continue
            follow = np.broadcast_to(along[:, i], (n,))
            r_along = arms.X_t[:, i] + s[:, i, None] * arms.tau[:, i] - w
            relative = norm(arms.X_t[:, i] - w)
            size = relative + np.abs(s[:, i]) * norm(arms.tau[:, i])
            if i in sides:
                X_a = state.sides.X_a[:, sides[i]]
                r_side = arms.X_t[:, i] + contract(lam0_dot, X_a) - w
                size_side = relative + np.einsum("na,na->n", np.abs(lam0_dot), norm(X_a))
                value = np.where(follow[:, None], r_along, r_side)
                parts.append(Jump(value, np.where(follow, size, size_side)))
                applies.append(np.ones(n, dtype=bool))
            else:
                parts.append(Jump(np.where(follow[:, None], r_along, 0.0), size))
                applies.append(follow)
        if not parts:
            return "no steady contour, and no face or strand"
        return Partial(
            parts,
            np.logical_or.reduce(applies),
            "no steady contour, and no face or strand follows the tip's motion or gives its side state",
        )


__all__ = [
    "Arms",
    "Contours",
    "SheetTip",
    "Sides",
    "TipEvaluation",
    "TipState",
]
