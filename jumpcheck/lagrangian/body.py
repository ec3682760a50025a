"""The engine's body for a model: a :class:`~jumpcheck.bodies._base.Body` made at run time
from a :class:`~jumpcheck.lagrangian.derivation.Derivation`.

Everything the hand-written bodies declare by hand is read off the derivation:

- ``checks``: one row per check id of the derived conditions (``position``,
  ``velocity_compatibility``, the constraints and their derivatives,
  ``tangent_rate_compatibility``, ``mass``, the balances, ``energy``,
  ``energy_smooth``, ``constitutive`` …) in the order of the hand-written
  bodies, each continuous field's ``acceleration_compatibility`` after its
  rate compatibility, then ``dissipation``;
- ``supplies``: the standard rows, R when the density has second s-derivatives,
  and a row for each further bracket (a further field's supply);
- ``document``: the model's jump-state document (:mod:`.document`);
- the *state*: dataclasses made at run time, one field per one-sided array,
  whose metadata say how it transforms (``X`` a position, ``X_t`` a velocity,
  every other jet of a vector field a vector of E³; see
  :func:`jumpcheck.bodies._base.spatial`), so that boosts, rotations,
  chunking and uncertainty propagation need no code of the model's;
- free and driven ends: a void side (docs/reference/spec.md §2.1) has no
  material, so every flux the derivation reads off the boundary terms is zero
  there and each bracket is the material side's (for the string the paper's
  ``boundarymomentum``, ``boundaryenergy``); at a free end every bracket's
  supply is declared to vanish (:meth:`ModelBody.free_end`).

``evaluate`` calls the generated kernels once per side and returns the
checks' residuals, the brackets (``P``, ``W``, ``R`` …) and the kinematics,
from which the engine derives E, D, A and G as for every body. The body is
registered as ``model:NAME`` (:func:`jumpcheck.bodies.register`); documents
say ``"body": "model"`` and name the model.

Trust: :func:`model_body` loads what it is given, a built-in model's name or
a model file's path; :func:`document_body` resolves the model a document
names among the built-in models and the models it was handed (those named on
the command line or in the configuration), and never loads a file because a
document names it.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from .._types import Document
from ..bodies import BODIES, Body, model_key, register
from ..bodies._base import Evaluation, Partial, agent_velocity, spatial
from ..bodies.elastica import KINKED, KINKED_EVERYWHERE
from ..bodies.string import String, acceleration, free_end, missing_acceleration, no_material, void_label
from ..errors import JumpcheckError
from ..kernels import string as kinematic
from ..kernels._jump import Jump, Term, difference, jump
from ..kernels.supplies import Kinematics, energy, physical_scales
from ..quantities import DISSIPATION, CheckInfo, bulk_momentum
from ..tolerances import ATOL, RTOL
from .builtin import BUILTIN
from .codegen import Compiled, kernels
from .derivation import Derivation, derive, inputs
from .document import (
    acceleration_checks,
    acceleration_side_fields,
    describe,
    document_block,
    is_vector,
    supply_table,
)
from .model import Model, jet_name, parse_jet

if TYPE_CHECKING:
    from ..extraction._recipes import Recipe
    from ..formats._spec import Block

#: the order of the further limits of acceleration_compatibility in a recipe (the built-in ones')
_SECOND_ORDER = ((1, 1), (0, 2), (2, 0))
#: the conditions whose brackets are the standard supplies
_STANDARD_BRACKETS = {"P": "momentum", "W": "energy"}
_SMOOTH = ("momentum_smooth", "energy_smooth")


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.replace("_", "-").split("-"))


# --- the check table ------------------------------------------------------------------------------


def _rank(d: Derivation, check: str) -> int:
    """Where a check goes in the report: the hand-written bodies' order (compatibility, constraints,
    the tangent's rate, mass, balances, energy, the smooth form, laws)."""
    model = d.model
    constraints = {m.check for m in model.multipliers.values()}
    if check == "position":
        return 0
    if check == "velocity_compatibility":
        return 1
    of_X = check.startswith(("tangent", "X_"))
    if check.endswith("_continuity"):
        return 2 if of_X else 6
    if check in constraints:
        return 3
    if check.endswith("_derivatives") and check.removesuffix("_derivatives") in constraints:
        return 4
    if check.endswith("_rate_compatibility"):
        return 5 if of_X else 6
    if check == "mass":
        return 7
    if check == "energy":
        return 9
    if any(c.supply for c in d.conditions.values() if c.check == check):
        return 8
    if check == "energy_smooth":
        return 10
    if check in {law.check for law in model.laws.values()}:
        return 11
    return 12


def check_conditions(d: Derivation) -> dict[str, list[str]]:
    """The model's check ids at the discontinuity, in report order, with their conditions."""
    checks = {c: names for c, names in d.checks().items() if c != "bulk"}
    order = sorted(enumerate(checks), key=lambda item: (_rank(d, item[1]), item[0]))
    return {c: checks[c] for _, c in order}


def check_rows(d: Derivation) -> tuple[CheckInfo, ...]:
    """The CheckInfo rows of the model's checks (``dissipation`` last, as for every body)."""
    from .render import condition_text

    rows = []
    for check, names in check_conditions(d).items():
        conditions = [d.conditions[n] for n in names]
        labels = list(dict.fromkeys(c.equation for c in conditions if c.equation))
        formula = "; ".join(condition_text(c, d.model) for c in conditions)
        first = conditions[0]
        description = first.description + (f" ({first.applies})" if first.applies != "always" else "")
        rows.append(CheckInfo(check, ", ".join(labels), formula, description))
    # the bulk equations, checked over the fit windows of an extraction (as for every body)
    bulk = [d.conditions[n] for n in d.checks().get("bulk", ())]
    if bulk:
        labels = list(dict.fromkeys(c.equation for c in bulk if c.equation))
        balance = "; ".join(condition_text(c, d.model).removesuffix(" = 0 (each side)") for c in bulk)
        rows.append(bulk_momentum(", ".join(labels), balance))
    return (*_with_accelerations(d, rows), DISSIPATION)


#: the position's acceleration_compatibility, as the built-in string and elastica report it
_ACCELERATION_ROW = next(c for c in String.checks if c.id == "acceleration_compatibility")


def _acceleration_row(check: str, field: str, jets: tuple[str, ...]) -> CheckInfo:
    """The row of a field's acceleration_compatibility (:func:`.document.acceleration_checks`)."""
    if field == "X":
        return _ACCELERATION_ROW
    tt, ts, ss, s = jets
    return CheckInfo(
        check,
        "",
        f"[[{tt} + 2 s0_dot {ts} + s0_dot² {ss} + s0_ddot {s}]] = 0",
        f"the time derivative of {field}'s rate compatibility along s0(t): d²/dt² {field}(s0(t), t) "
        f"is one on both sides (when both sides give {tt}, {ts}, {ss} and jump.s0_ddot is given)",
    )


def _with_accelerations(d: Derivation, rows: list[CheckInfo]) -> list[CheckInfo]:
    """``rows`` with each continuous field's acceleration_compatibility after its rate
    compatibility (the position's after ``velocity_compatibility``, as in the built-in bodies)."""
    from .derivation import continuity_ids

    out = list(rows)
    for check, field, jets in acceleration_checks(d):
        rate = continuity_ids(field, 0)[1]
        at = next((i + 1 for i, row in enumerate(out) if row.id == rate), len(out))
        out.insert(at, _acceleration_row(check, field, jets))
    return out


# --- the state ------------------------------------------------------------------------------------


def _role(name: str) -> str | None:
    field, i, j = parse_jet(name)
    if field != "X":
        return None
    return {(0, 0): "position", (1, 0): "velocity"}.get((i, j))


def _state_classes(d: Derivation) -> tuple[type, type]:
    """(side, state) dataclasses of the model, with the transformation metadata of each field."""
    model = d.model
    fields: list[tuple[str, Any, Any]] = []
    for name in (*d.side_fields, *d.optional_side_fields, *acceleration_side_fields(d)):
        if is_vector(d, name):
            fields.append((name, Any, spatial(_role(name), None)))
        else:
            fields.append((name, Any, dataclasses.field(default=None)))
    for p in model.params.values():
        if not p.vector:
            fields.append((p.name, Any, dataclasses.field(default=None)))
    fields.append(("reservoir", bool, dataclasses.field(default=False)))
    # no material on this side (a free or driven end): every field None, its fluxes zero
    fields.append(("void", bool, dataclasses.field(default=False)))
    fields.append(("driven", bool, dataclasses.field(default=False)))
    camel = _camel(model.name)
    side = dataclasses.make_dataclass(f"{camel}Side", fields, frozen=True)
    state_fields: list[tuple[str, Any, Any]] = [
        ("plus", side, dataclasses.field()),
        ("minus", side, dataclasses.field()),
        ("s0_dot", Any, dataclasses.field()),
        ("t", Any, dataclasses.field(default=None)),
        #: ∂t² s0, when the document gives it (acceleration_compatibility)
        ("s0_ddot", Any, dataclasses.field(default=None)),
        #: whether a side gave its own value of a parameter in the mass (then ``mass`` is checked)
        ("own_mass", bool, dataclasses.field(default=False)),
        #: the agent's velocity, when the document gives one (jump.agent)
        ("V_agent", Any, spatial("velocity", None)),
    ]
    # constant vectors of the model rotate with the body and are not boosted
    state_fields += [(f"param_{p.name}", Any, spatial(None, None)) for p in model.params.values() if p.vector]
    state = dataclasses.make_dataclass(f"{camel}State", state_fields, frozen=True)
    return side, state


@dataclasses.dataclass(frozen=True)
class _Plan:
    """How one check is evaluated from the two sides' kernel outputs."""

    check: str
    #: "bracket", "side", "law", "mass", "tangent_rate" (where the tangent is continuous), "smooth"
    kind: str
    conditions: tuple[str, ...]
    #: the one-sided arrays each condition needs
    needs: tuple[frozenset[str], ...]


def _plans(d: Derivation) -> tuple[_Plan, ...]:
    supply_checks = {c.check for c in d.conditions.values() if c.supply}
    laws = {law.check for law in d.model.laws.values()}
    out = []
    for check, names in check_conditions(d).items():
        if check in supply_checks:
            continue  # compared with a declaration by the engine, from the brackets
        scopes = {d.conditions[n].scope for n in names}
        if check == "energy_smooth":
            kind = "smooth"
        elif check == "tangent_rate_compatibility" and d.model.tangent == "either":
            kind = "tangent_rate"
        elif check in laws:
            kind = "law"
        elif check == "mass":
            kind = "mass"
        else:
            kind = "side" if scopes == {"side"} else "bracket"
        out.append(_Plan(check, kind, tuple(names), tuple(inputs(d, n) for n in names)))
    return tuple(out)


# --- the body -------------------------------------------------------------------------------------


class ModelBody(Body):
    """A body derived from a model; :func:`body_class` makes one subclass per derivation."""

    derivation: ClassVar[Derivation]
    model_name: ClassVar[str]
    _side_class: ClassVar[type]
    _state_class: ClassVar[type]
    _plans: ClassVar[tuple[_Plan, ...]]
    #: extra brackets: supply name -> its condition
    _brackets: ClassVar[dict[str, str]]
    #: the compiled kernels: with every check, supplies only (boosts, rotations), the smooth forms
    _full: ClassVar[Any]
    _supplies_only: ClassVar[Any]
    _smooth: ClassVar[Any]
    _vectors: ClassVar[frozenset[str]]
    _vector_params: ClassVar[tuple[str, ...]]
    _mass_params: ClassVar[frozenset[str]]
    #: the continuous fields' acceleration_compatibility: (check id, field, its four jets, vector)
    _accelerations: ClassVar[tuple[tuple[str, str, tuple[str, ...], bool], ...]]
    #: the supplies that vanish at a free end: every bracket (P, W and each further one), by size
    _vanish: ClassVar[tuple[tuple[str, int], ...]]
    #: every model's documents may have a void side (a free or driven end, docs/reference/spec.md
    #: §2.1): nothing lies beyond it, so its fluxes are zero and each bracket is the material
    #: side's alone (``d.model.reservoir`` says whether a side may be a reservoir)
    void_sides: ClassVar[bool] = True

    void = staticmethod(void_label)

    @classmethod
    def free_end(cls, state: Any) -> dict[str, np.ndarray]:
        """At a free end (a void side that is not driven) every bracket's supply vanishes: P and W
        (eqs. ``boundarymomentum``, ``boundaryenergy`` of the string), the couple R and each
        further field's supply: the one-sided brackets with nothing on the void side."""
        return free_end(state, cls._vanish)

    @classmethod
    def state(cls, document: Document) -> Any:
        d = cls.derivation
        own = False
        sides = []
        for label in ("plus", "minus"):
            s = getattr(document, label)
            if s.void:  # nothing beyond the end: no field, no parameter of its own
                sides.append(cls._side_class(void=True, driven=bool(s.driven)))
                continue
            reservoir = bool(getattr(s, "reservoir", False))
            values: dict[str, Any] = {"reservoir": reservoir}
            for name in (*d.side_fields, *d.optional_side_fields, *acceleration_side_fields(d)):
                value = getattr(s, name, None)
                if value is None and reservoir and name in d.side_fields:
                    # a heap at rest: no tension unless given, material at rest (boosted with the data)
                    if name == "X_t":
                        value = np.zeros((1, 3))
                    elif not is_vector(d, name):
                        value = np.zeros(1)
                values[name] = value
            for p in d.model.params.values():
                if p.vector:
                    continue
                value = getattr(s, p.name, None)
                own |= value is not None and p.name in cls._mass_params
                values[p.name] = value if value is not None else getattr(document.params, p.name)
            sides.append(cls._side_class(**values))
        vectors = {f"param_{n}": getattr(document.params, n) for n in cls._vector_params}
        return cls._state_class(
            plus=sides[0],
            minus=sides[1],
            s0_dot=document.jump.s0_dot,
            t=document.jump.t,
            s0_ddot=document.jump.s0_ddot,
            own_mass=own,
            V_agent=agent_velocity(document),
            **vectors,
        )

    @classmethod
    def extraction_recipe(cls) -> dict[str, Any]:
        """What field extraction must estimate for this model's jump documents (plain data, in the
        terms of :mod:`jumpcheck.extraction`'s recipes): ``limits``, each one-sided jet of the
        position by name -> (time derivatives, space derivatives) of ``fields.X``; ``scalars``,
        each scalar side field -> whether it is required (a multiplier such as the string's
        tension) or optional (a law's symbol, such as the extensible string's ``sigma``: the law
        gives it when the record does not); ``kink_order``, the lowest s-derivative of X that
        may jump (1: the tangent, a corner; 2: the curvature, where the tangent is continuous);
        ``unsupported``, the side fields extraction cannot estimate (jets of further fields);
        ``second``, the further jets of X that only acceleration_compatibility reads (the
        built-in recipes' ``second``: written when they can be had)."""
        d = cls.derivation
        limits = {}
        scalars = {}
        unsupported = []
        for name in (*d.side_fields, *d.optional_side_fields):
            field, i, j = parse_jet(name)
            if field == "X":
                limits[name] = (i, j)
            elif not is_vector(d, name) and i + j == 0 and field not in d.model.fields:
                scalars[name] = name in d.side_fields
            else:
                unsupported.append(name)
        # the further jets of the position's acceleration_compatibility (a recipe's ``second``, in
        # the built-in recipes' order: X_ts, X_ss, X_tt)
        jets = [parse_jet(name)[1:] for name in acceleration_side_fields(d) if parse_jet(name)[0] == "X"]
        second = {jet_name("X", i, j): (i, j) for i, j in sorted(jets, key=_SECOND_ORDER.index)}
        return {
            "limits": limits,
            "scalars": scalars,
            "kink_order": 1 if d.model.tangent == "free" else 2,
            "unsupported": unsupported,
            "second": second,
        }

    @classmethod
    def bulk_balance(cls) -> Any:
        """The bulk residual field extraction evaluates over the one-sided windows: the
        derivation's ``bulk.X`` with its sensitivities (:func:`jumpcheck.lagrangian.bulk.balance`)."""
        from .bulk import balance

        return balance(cls.derivation)

    @staticmethod
    def reservoir(state: Any) -> str | None:
        return next((n for n in ("plus", "minus") if getattr(state, n).reservoir), None)

    @classmethod
    def _arrays(cls, side: Any, compiled: Compiled) -> dict[str, Any]:
        """A side's arrays for a kernel; what a reservoir does not give is 0 (no X, X_s: no term)."""
        out: dict[str, Any] = {}
        for name in compiled.required:
            if name == "s0_dot" or name in cls._vector_params:
                continue  # common to both sides (_common)
            value = getattr(side, name, None)
            if value is None:
                value = np.zeros((1, 3)) if name in cls._vectors else np.zeros(1)
            out[name] = value
        for name in compiled.optional:
            value = getattr(side, name, None)
            if value is not None:
                out[name] = value
        return out

    @classmethod
    def _common(cls, state: Any) -> dict[str, Any]:
        common = {"s0_dot": state.s0_dot}
        common.update({n: getattr(state, f"param_{n}") for n in cls._vector_params})
        return common

    @classmethod
    def _sides(
        cls, state: Any, compiled: Compiled
    ) -> tuple[dict[str, Any], dict[str, Any], dict[str, Term], dict[str, Term]]:
        """Each side's arrays and the kernels' terms on them: ``(plus, minus, p, m)``. A void side
        has nothing: every term of its fluxes is zero (its brackets are the material side's
        alone, the paper's ``boundarymomentum``, ``boundaryenergy``), and it moves with the end's
        material (its X_t is the other side's: the mean material velocity of E is that of the
        end, as for the built-in bodies)."""
        common = cls._common(state)
        void = void_label(state)
        material = [n for n in ("plus", "minus") if n != void]
        arrays = {n: {**cls._arrays(getattr(state, n), compiled), **common} for n in material}
        terms: dict[str, dict[str, Term]] = {n: compiled.function(**arrays[n]) for n in material}
        if void:
            arrays[void] = arrays[material[0]]
            terms[void] = {name: _nothing(t) for name, t in terms[material[0]].items()}
        return arrays["plus"], arrays["minus"], terms["plus"], terms["minus"]

    @classmethod
    def evaluate(cls, state: Any, *, checks: bool = True) -> Evaluation:
        compiled = cls._full if checks else cls._supplies_only
        common = cls._common(state)
        plus, minus, p, m = cls._sides(state, compiled)
        brackets = {name: jump(p[c], m[c]) for name, c in {**_STANDARD_BRACKETS, **cls._brackets}.items()}
        moving = [
            side["velocity_compatibility"].value
            for side, s in ((p, state.plus), (m, state.minus))
            if not s.reservoir and not s.void
        ]
        w = moving[0] if len(moving) == 1 else 0.5 * (moving[0] + moving[1])
        kinematics = Kinematics.of(
            X_t_plus=plus["X_t"],
            X_t_minus=minus["X_t"],
            w=w,
            speed=np.abs(state.s0_dot),
            V_agent=state.V_agent,
        )
        results = cls._checks(state, p, m, plus, minus, brackets, kinematics) if checks else {}
        physical = cls._physical(state, p, m, common, brackets, kinematics)
        return Evaluation(results, brackets, kinematics, physical)

    @classmethod
    def _physical(
        cls,
        state: Any,
        p: dict[str, Term],
        m: dict[str, Term],
        common: dict[str, Any],
        brackets: dict[str, Jump],
        kinematics: Kinematics,
    ) -> dict[str, Any] | None:
        """The invariant scales of P and E (docs/reference/spec.md §9, :func:`physical_scales`) from the
        derived side terms themselves: each side's force is its momentum term at rest
        (``X_t = 0``), its mass flux the part of that term proportional to ``X_t``, and the
        sizes of its energy terms at rest (what no boost changes: the elastica's bending
        bracket) enter the scale of E. The model's own brackets keep the sizes of their terms.
        Galilean invariance (a momentum term linear in X_t) is what these scales assume. A void
        side has no force, no mass flux and no energy term."""
        compiled = cls._supplies_only
        forces: list[np.ndarray] = []
        fluxes: list[np.ndarray] = []
        extra: list[np.ndarray] = []
        for side, full in ((state.plus, p), (state.minus, m)):
            shape = np.shape(full["momentum"].value)
            if side.void:
                forces.append(np.zeros(shape))
                fluxes.append(np.zeros(shape[:1]))
                extra.append(np.zeros_like(full["energy"].scale))
                continue
            args = {**cls._arrays(side, compiled), **common}
            if "X_t" not in args:
                return None
            rest = compiled.function(**{**args, "X_t": np.zeros((1, 3))})
            f = np.broadcast_to(rest["momentum"].value, shape)
            # the flux from a probe velocity along x as fast as the faster side (1 where both
            # rest): the momentum term is linear in X_t, and with a probe of that size the
            # flux's rounding, times [[X_t]] in the scales, stays at the rounding of the force
            size = np.broadcast_to(np.maximum(kinematics.X_t_plus_norm, kinematics.X_t_minus_norm), shape[:1])
            size = np.where(size > 0, size, 1.0)
            probe = np.zeros(shape)
            probe[:, 0] = size
            pushed = compiled.function(**{**args, "X_t": probe})
            flux = (np.broadcast_to(pushed["momentum"].value, shape)[:, 0] - f[:, 0]) / size
            forces.append(f)
            fluxes.append(flux)
            extra.append(rest["energy"].scale)
        out = physical_scales(forces[0], forces[1], fluxes[0], fluxes[1], kinematics, extra[0] + extra[1])
        out.update({name: brackets[name].scale for name in cls._brackets})
        return out

    @classmethod
    def _checks(
        cls,
        state: Any,
        p: dict[str, Term],
        m: dict[str, Term],
        plus: dict[str, Any],
        minus: dict[str, Any],
        brackets: dict[str, Jump],
        kinematics: Kinematics,
    ) -> dict[str, Any]:
        sides = tuple((s, out) for s, out in ((state.plus, p), (state.minus, m)) if not s.void)
        reservoir, void = cls.reservoir(state), void_label(state)
        results: dict[str, Any] = cls._accelerations_of(state, reservoir or void)
        if void:  # the conditions that need material on both sides: none beyond a free end
            nothing = no_material(void)
            results.update(
                {plan.check: nothing for plan in cls._plans if plan.kind not in ("mass", "side", "law")}
            )
        lacking: list[str] = []
        if reservoir:
            side = getattr(state, reservoir)
            given = cls.derivation.side_fields
            lacking = [n for n in given if n in cls._vectors and getattr(side, n) is None]
        smooth = None
        if cls.derivation.model.tangent == "either":
            kink = jump(p["tangent"], m["tangent"])
            smooth = kink.residual <= ATOL + RTOL * kink.scale
        for plan in cls._plans:
            names = plan.conditions
            if plan.check in results:
                continue
            if plan.kind == "mass":
                # at a void end the flux is the material side's alone (what crosses the end would
                # leave the body into nothing), as for the built-in bodies
                results[plan.check] = (
                    [jump(p[n], m[n]) for n in names]
                    if state.own_mass or void
                    else f"no per-side {', '.join(sorted(cls._mass_params))} given"
                )
            elif plan.kind == "tangent_rate":
                rates = [jump(p[n], m[n]) for n in names]
                assert smooth is not None, "a tangent_rate plan is made for tangent 'either' alone"
                results[plan.check] = Partial.where(smooth, rates, KINKED_EVERYWHERE)
            elif plan.kind == "smooth":
                results[plan.check] = cls._smooth_form(state, plus, minus, brackets, kinematics, smooth)
            elif plan.kind == "bracket":
                needed = set().union(*plan.needs)
                if reservoir and needed & set(lacking):
                    results[plan.check] = f"the {reservoir} side is a reservoir: no {', '.join(lacking)}"
                else:
                    results[plan.check] = [jump(p[n], m[n]) for n in names]
            else:  # one-sided residuals, on each side that gives what they need (a law: its symbol)
                parts = [
                    Jump(out[n].value, out[n].scale)
                    for s, out in sides
                    for n, needs in zip(names, plan.needs, strict=True)
                    if n in out and all(getattr(s, f, None) is not None for f in needs)
                ]
                if parts:
                    results[plan.check] = parts
                elif plan.kind == "law":
                    law = next(law for law in cls.derivation.model.laws.values() if law.check == plan.check)
                    rule = f"{law.symbol} = ∂{law.energy}/∂{law.variable}"
                    results[plan.check] = f"{law.symbol} is not given: the law {rule} gives it"
                else:
                    fields = sorted(set().union(*plan.needs))
                    results[plan.check] = f"no side gives {', '.join(fields)}"
        return results

    @classmethod
    def _accelerations_of(cls, state: Any, one_sided: str | None) -> dict[str, Any]:
        """Each continuous field's acceleration_compatibility (the position's as
        :func:`~jumpcheck.bodies.string.acceleration` gives the built-in string's), or why not."""
        out: dict[str, Any] = {}
        for check, _, jets, vector in cls._accelerations:
            if one_sided:
                out[check] = acceleration(state, one_sided)
                continue
            missing = missing_acceleration(state, jets[:3], "s0_ddot", state.s0_ddot)
            if missing:
                out[check] = missing
                continue
            out[check] = [
                jump(
                    *(
                        _spatial_acceleration(getattr(state, n), jets, vector, state)
                        for n in ("plus", "minus")
                    )
                )
            ]
        return out

    @classmethod
    def _smooth_form(
        cls,
        state: Any,
        plus: dict[str, Any],
        minus: dict[str, Any],
        brackets: dict[str, Jump],
        kinematics: Kinematics,
        smooth: np.ndarray | None,
    ) -> Any:
        """Where the tangent is continuous, the simplified conditions against P and E (as the
        elastica's ``energy_smooth``): X, X_s and X_t take their common (mean) value."""
        if smooth is not None and not smooth.all():
            return KINKED
        common = cls._common(state)
        mean: dict[str, Any] = {
            f: 0.5 * (plus[f] + minus[f]) for f in ("X", "X_s", "X_t") if f in plus and f in minus
        }
        ps = cls._smooth.function(**{**cls._arrays(state.plus, cls._smooth), **common, **mean})
        ms = cls._smooth.function(**{**cls._arrays(state.minus, cls._smooth), **common, **mean})
        P, W = brackets["P"], brackets["W"]
        return [
            difference(jump(ps["momentum_smooth"], ms["momentum_smooth"]), P),
            difference(jump(ps["energy_smooth"], ms["energy_smooth"]), energy(P, W, kinematics)),
        ]


def _nothing(t: Term) -> Term:
    """The term of a void side: nothing, of the shape of the material side's ``t``."""
    return Term((np.zeros_like(t.value),), (np.zeros_like(t.scale),))


def _spatial_acceleration(side: Any, jets: tuple[str, ...], vector: bool, state: Any) -> Term:
    """One side of ``F_tt + 2 s0_dot F_ts + s0_dot² F_ss + s0_ddot F_s`` (the kernel of the built-in
    bodies, :func:`~jumpcheck.kernels.string.spatial_acceleration`; a scalar field's jets as
    vectors of one component): ``d²/dt² F(s0(t), t)`` on that side."""
    tt, ts, ss, s = (np.asarray(getattr(side, n)) for n in jets)
    if not vector:
        tt, ts, ss, s = (np.reshape(a, (-1, 1)) for a in (tt, ts, ss, s))
    out = kinematic.spatial_acceleration(
        X_tt=tt, X_ts=ts, X_ss=ss, X_s=s, s0_dot=state.s0_dot, s0_ddot=state.s0_ddot
    )
    if vector:
        return out
    return Term(tuple(np.reshape(v, np.shape(v)[:1]) for v in out.values), out.sizes)


_BOUNDARY = {"momentumjump": "boundarymomentum", "energyjump": "boundaryenergy"}


def _boundary_equations(rows: tuple[CheckInfo, ...]) -> dict[str, str]:
    """The seed labels of the supply checks at a free or driven end: the string's
    ``boundarymomentum`` and ``boundaryenergy`` where the jump's label is ``momentumjump``,
    ``energyjump``; any other bracket keeps its own (the one-sided bracket at the end)."""
    return {row.id: _BOUNDARY[row.equation] for row in rows if row.equation in _BOUNDARY}


@cache
def body_class(d: Derivation) -> type[ModelBody]:
    """The Body of a derivation (made once per derivation; not registered)."""
    model = d.model
    k = kernels(d)
    # a further bracket's condition is named as its check (torque, a further field's supply)
    brackets = {s.name: s.check for s in supply_table(d) if s.check and s.name not in ("P", "E", "W")}
    supply_conditions = {
        *_STANDARD_BRACKETS.values(),
        *(c.name for c in d.conditions.values() if c.supply),
        "velocity_compatibility",
    }
    side, state = _state_classes(d)
    rows = check_rows(d)
    supplies = supply_table(d)
    kinds = {row.name: 3 if row.kind == "vector" else 0 for row in supplies}
    vanish = (("P", 3), *((name, kinds[name]) for name in brackets), ("W", 0))
    accelerations = tuple(
        (check, field, jets, model.fields[field].vector) for check, field, jets in acceleration_checks(d)
    )
    namespace = {
        "name": model_key(model.name),
        "section": model.section or model.doc or f"the model {model.name}",
        "checks": rows,
        "supplies": supplies,
        "boundary_equations": _boundary_equations(rows),
        "_accelerations": accelerations,
        "_vanish": vanish,
        "document": document_block(d),
        "derivation": d,
        "model_name": model.name,
        "_side_class": side,
        "_state_class": state,
        "_plans": _plans(d),
        "_brackets": brackets,
        "_full": k.compiled(),
        "_supplies_only": k.compiled(tuple(n for n in d.conditions if n in supply_conditions)),
        "_smooth": k.compiled(_SMOOTH) if all(n in d.conditions for n in _SMOOTH) else None,
        "_vectors": frozenset(n for n in (*d.side_fields, *d.optional_side_fields) if is_vector(d, n)),
        "_vector_params": tuple(p.name for p in model.params.values() if p.vector),
        "_mass_params": frozenset(s.name for s in d.mass.free_symbols) if d.mass is not None else frozenset(),
        "__doc__": f"The body derived from the model {model.name}" + (f": {model.doc}" if model.doc else "."),
    }
    return type(f"{_camel(model.name)}Body", (ModelBody,), namespace)


def model_fields(body: type[ModelBody], recipe: Recipe) -> Block:
    """The field document (a Block) of a model's body, whose scalar fields are those of ``recipe``
    (:func:`jumpcheck.extraction._recipes.recipe_for`): each given as ``fields.<name>`` at
    ``fields.s_<name>``, required as in the jump document."""
    from ..formats.fields import model_fields_block

    d = body.derivation
    fields = body.document.fields
    scalars = tuple(
        (name, required, f"{name}, the {describe(d, name)}" if describe(d, name) != name else name)
        for name, required in recipe.scalars.items()
    )
    return model_fields_block(
        body.model_name,
        f"Model{_camel(body.model_name)}",
        fields["params"].inner,
        fields["supplies"].inner,
        scalars,
        d.model.reservoir,
        void=body.void_sides,
    )


# --- loading and resolving ------------------------------------------------------------------------


def model_body(spec: str) -> type[ModelBody]:
    """The registered body of a model: ``spec`` is a built-in model's name or a model file's path
    (trusted: it is imported). Loaded, derived and registered on first use."""
    from .loader import load_model

    spec = str(spec)
    model = load_model(spec)
    if spec not in BUILTIN and model.name in BUILTIN:
        raise JumpcheckError(
            f"the model file calls its model {model.name!r}, the name of a built-in model: give it another",
            source=spec,
            field="model",
        )
    body = _body(model)
    if BODIES.get(body.name) is not body:
        register(body)
    return body


#: models whose kernels could not be generated (not tried again)
_FAILED: dict[Any, JumpcheckError] = {}


def _body(model: Model) -> type[ModelBody]:
    """The body of a loaded model, its kernels generated within the bounds of :mod:`.bounds`."""
    from .bounds import deadline

    if model in _FAILED:
        err = _FAILED[model]
        raise JumpcheckError(err.message, source=err.source, field=err.field)
    try:
        with deadline("generating the kernels", model.source, "density"):
            return body_class(derive(model))
    except JumpcheckError as err:
        _FAILED[model] = err
        raise
    except (RecursionError, MemoryError) as err:  # beyond what the bounds measure: one line
        _FAILED[model] = JumpcheckError(
            f"generating the kernels fails: {type(err).__name__}", source=model.source, field="density"
        )
        raise JumpcheckError(_FAILED[model].message, source=model.source, field="density") from None


#: what a document's ``model`` may name
def _names(given: list[type[ModelBody]]) -> str:
    builtin = ", ".join(BUILTIN)
    mine = ", ".join(repr(b.model_name) for b in given)
    return f"a built-in model ({builtin})" + (f" or the model given with --model ({mine})" if given else "")


def document_body(named: Any, trusted: tuple[str, ...] = ()) -> type[ModelBody]:
    """The body of a model document whose ``model`` field is ``named`` (None: not given).

    ``trusted`` are the models named on the command line or in the configuration (built-in
    names or paths): a document may name one of them or a built-in model, and a document that
    names none is read as the first of them. Nothing else is loaded.
    """
    given = [model_body(spec) for spec in trusted]
    if named is None:
        if not given:
            raise JumpcheckError(
                f"a model document names its model: {_names(given)}, or is checked with --model PATH",
                field="model",
            )
        return given[0]
    if not isinstance(named, str):
        raise JumpcheckError("expected the name of a model (a string)", field="model")
    for body in given:
        if body.model_name == named:
            return body
    if named in BUILTIN:
        return model_body(named)
    from ..limits import shown

    raise JumpcheckError(f"unknown model {shown(named)}: a document may name {_names(given)}", field="model")


__all__ = ["ModelBody", "body_class", "check_conditions", "check_rows", "document_body", "model_body"]
