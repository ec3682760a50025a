"""The seed paper's method, automated: vary the one-sided action with a moving
boundary ``s0(t)`` and read the jump conditions off the boundary terms.

For the side ``s < s0(t)`` the action is ``A = ∫dt ∫^{s0(t)} ds ℒ``. A term
``A_ij·∂t^i ∂s^j δF`` of ``δℒ`` (``A_ij = ∂ℒ/∂F_{t^i s^j}``) is integrated by
parts, **time derivative first** (the paper's "privilege the time derivative"):

- in time, with the Leibniz rule for the moving limit,
  ``∫dt ∫^{s0} f ∂t g = −∫dt [s0_dot f g]_{s0} − ∫dt ∫^{s0} (D_t f) g``
  (the total time derivative integrates away);
- then in s, ``∫^{s0} f ∂s g = [f g]_{s0} − ∫^{s0} (D_s f) g``.

What is left under the integral is the bulk Euler–Lagrange equation
``Σ (−1)^{i+j} D_t^i D_s^j A_ij = 0``; at ``s0`` it leaves ``−π_m·∂s^m δF``,
where ``π_0`` is the momentum flux (``P = [[π_0]]``, eq. ``momentumjump``) and,
for a second-gradient density, ``π_1`` the couple (``R = [[π_1]]``, eq.
``momentumjumpelasticatorque``). On the side ``s > s0`` the same limit is
the lower one and every boundary term changes sign, hence the brackets.

The temporal variation ``t → t + δt`` adds ``ℒ s0_dot δt`` at the boundary
and turns ``δF`` into ``F_t δt``; with ``δt`` uniform at the end
(``∂s^m(F_t δt) = F_{t s^m} δt``) the boundary term is ``−Π δt`` with
``Π = Σ_m π_m·∂s^m F_t − s0_dot ℒ``, the multiplier terms of ℒ dropped (they
vanish with their constraints: "there is no energy associated with it").
The energy condition is the Galilean-invariant form
``E = [[Π]] − ½ P·(X_t+ + X_t−)`` (eq. ``energyjump``).

Densities with second time derivatives (``X_tt``) would leave ``∂tδX`` at the
boundary and an ``s0`` acceleration; they are refused.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator
from functools import cache
from typing import Any

import sympy as sp

from ..errors import JumpcheckError
from .calculus import Calculus, add, pair, scale, zero
from .model import S0_DOT, FieldInfo, Model, Vec, dot, gram, gram_info, jet_name, parse_jet


@dataclasses.dataclass(frozen=True)
class Term:
    """One additive term ``coefficient · vector`` (``vector`` None for a scalar term)."""

    coefficient: sp.Expr
    vector: str | None = None


@dataclasses.dataclass(frozen=True)
class Condition:
    """One derived one-sided expression.

    ``scope``: ``"bracket"`` — the condition is ``[[expression]]`` (``= 0`` for a
    compatibility or mass condition, ``= supply`` for a balance); ``"side"`` — a
    residual that must vanish on each side (a constraint, a constitutive law).
    ``equation`` is the seed paper's label when the derived expression is the
    paper's (compared symbolically).
    """

    name: str
    check: str
    scope: str
    vector: bool
    expression: Any
    equation: str = ""
    supply: str | None = None
    description: str = ""
    #: when the check applies: "always", or a sentence
    applies: str = "always"

    @property
    def terms(self) -> tuple[Term, ...]:
        """The additive terms of the one-sided expression, in a stable order."""
        return split_terms(self.expression)


def split_terms(x: Any) -> tuple[Term, ...]:
    """``x`` (expanded) as a tuple of :class:`Term`."""
    if isinstance(x, Vec):
        return tuple(
            Term(t, name) for name, c in x.terms.items() for t in sp.Add.make_args(sp.expand(c)) if t != 0
        )
    return tuple(Term(t) for t in sp.Add.make_args(sp.expand(x)) if t != 0)


@dataclasses.dataclass(frozen=True, eq=False)
class Derivation:
    """Everything derived from a model (see :func:`derive`)."""

    model: Model
    #: the bulk equations, per field, in the paper's sign (``mu X_tt − ∂s(σ X_s) = 0``)
    bulk: dict[str, Any]
    #: the bulk equations as sums of ``±∂t^i∂s^j(A_ij)`` (text), per field
    bulk_divergence: dict[str, list[tuple[int, int, int, Any]]]
    #: every condition by name, in report order
    conditions: dict[str, Condition]
    #: the mass per length ``2 ∂ℒ/∂(X_t·X_t)`` (None when ℒ is not Galilean invariant)
    mass: sp.Expr | None
    #: one-sided variables a document must give per side, and the optional ones
    side_fields: tuple[str, ...]
    optional_side_fields: tuple[str, ...]
    #: the boundary coefficients π_m of every field (field -> {m: expression})
    fluxes: dict[str, dict[int, Any]]
    #: the density with the multiplier terms dropped (the on-shell ℒ of the energy)
    lagrangian_on_shell: sp.Expr

    def checks(self) -> dict[str, list[str]]:
        """check id -> the names of its conditions, in order."""
        out: dict[str, list[str]] = {}
        for c in self.conditions.values():
            if c.check:  # "" marks a premise (the elastica's [[X_s]]), not a check
                out.setdefault(c.check, []).append(c.name)
        return out

    def supplies(self) -> dict[str, str]:
        """supply name -> the condition that brackets it (``P -> momentum``, ``W -> energy``)."""
        return {c.supply: c.name for c in self.conditions.values() if c.supply}

    def symbols(self) -> dict[str, sp.Symbol]:
        """Every scalar input symbol by name (params, scalar fields, s0_dot, quantities, laws)."""
        out = {"s0_dot": S0_DOT}
        out.update({p.name: p.symbol for p in self.model.params.values() if not p.vector})
        out.update({q.symbol.name: q.symbol for q in self.model.quantities.values()})
        out.update({law.symbol.name: law.symbol for law in self.model.laws.values()})
        return out


# --- the one-sided variation ------------------------------------------------------------------


def _jets(calc: Calculus, expr: sp.Expr) -> dict[str, set[tuple[int, int]]]:
    """The jets ``(i, j)`` of each field that ``expr`` involves (through its named quantities)."""
    out: dict[str, set[tuple[int, int]]] = {}
    for s in calc.base_symbols(expr):
        info = gram_info(s)
        names = (info.u, info.w) if info else ((s.name,) if calc.kind(s) == "scalar_jet" else ())
        for name in names:
            field, i, j = parse_jet(name)
            if field in calc.vector_fields or field in calc.scalar_fields:
                out.setdefault(field, set()).add((i, j))
    return out


def _integrate_by_parts(calc: Calculus, A: Any, i: int, j: int) -> tuple[Any, dict[int, Any]]:
    """``∫dt∫^{s0} A·∂t^i ∂s^j δF``: its bulk integrand and its boundary coefficients at the upper limit.

    Returns ``(bulk, {m: c_m})`` with ``bulk = (−1)^{i+j} D_t^i D_s^j A`` (the
    coefficient of δF under the integral) and ``c_m`` the coefficient of
    ``∂s^m δF`` at ``s = s0``. Time first: ``i = 1`` gives ``−s0_dot A`` against
    ``∂s^j δF`` and leaves ``−D_t A`` against ``∂s^j δF`` under the integral, which
    is then integrated by parts in s ``j`` times.
    """
    vector = isinstance(A, Vec)
    boundary: dict[int, Any] = {}
    g = A
    if i == 1:
        boundary[j] = scale(A, -S0_DOT)
        g = scale(calc.total(A, "t"), -1)
    for k in range(j):
        term = scale(calc.totals(g, 0, k), (-1) ** k)
        m = j - 1 - k
        boundary[m] = add(boundary.get(m, zero(vector)), term)
    bulk = scale(calc.totals(g, 0, j), (-1) ** j)
    return bulk, boundary


def _on_shell(model: Model, calc: Calculus, L: sp.Expr) -> sp.Expr:
    """ℒ without its multiplier terms, after checking each multiplies its constraint."""
    on_shell = L
    for m in model.multipliers.values():
        coefficient = calc.partial(L, m.symbol)
        if sp.diff(coefficient, m.symbol) != 0:
            raise JumpcheckError(
                f"the density must be linear in the multiplier {m.symbol}",
                source=model.source,
                field="density",
            )
        if coefficient == 0:
            raise JumpcheckError(
                f"the multiplier {m.symbol} does not appear in the density",
                source=model.source,
                field="density",
            )
        # the coefficient must vanish with the constraint: solve constraint = 0 for one of its symbols
        for target in sorted(m.constraint.free_symbols, key=str):
            roots = [r for r in sp.solve(m.constraint, target) if r.is_real is not False]
            if roots:
                break
        else:
            raise JumpcheckError(
                f"cannot solve the constraint of {m.symbol} = 0", source=model.source, field=m.symbol.name
            )
        if sp.simplify(coefficient.subs(target, roots[0])) != 0:
            raise JumpcheckError(
                f"the term of {m.symbol} in the density does not vanish with its constraint "
                f"{m.constraint} = 0",
                source=model.source,
                field="density",
            )
        on_shell = on_shell.subs(m.symbol, 0)
    return sp.expand(on_shell)


def _supply_name(model: Model, field: str, m: int) -> str:
    names = model.fields[field].supplies
    return names[m] if m < len(names) else f"{names[-1]}{m}"


def _condition_name(model: Model, field: str, m: int) -> str:
    if field == "X":
        return {0: "momentum", 1: "torque"}.get(m, f"torque{m}")
    return _supply_name(model, field, m)


def _is_continuous(calc: Calculus, continuous: set[str], term: Any, vector: str | None) -> bool:
    """Whether a term depends only on quantities that are continuous at the discontinuity."""
    if vector is not None and vector not in continuous:
        return False
    for s in calc.base_symbols(term):
        kind = calc.kind(s)
        if kind in ("param", "s0_dot"):
            continue
        info = gram_info(s)
        if info is None or info.u not in continuous or info.w not in continuous:
            return False
    return True


def _drop_continuous(calc: Calculus, continuous: set[str], x: Any) -> Any:
    terms = [t for t in split_terms(x) if not _is_continuous(calc, continuous, t.coefficient, t.vector)]
    if isinstance(x, Vec):
        out = Vec()
        for t in terms:
            assert t.vector is not None, "a term of a vector names its basis vector"
            out = out + Vec.basis(t.vector) * t.coefficient
        return out
    return sp.Add(*(t.coefficient for t in terms))


@cache
def derive(model: Model) -> Derivation:
    """Derive the bulk equations and every jump condition of ``model`` (cached per model).

    The phases, in order: the model is checked (:func:`_checked_density`); the one-sided action
    is varied field by field (:func:`_variations`: the bulk equations and the boundary fluxes);
    the jump conditions are collected, each phase a helper (compatibility, constraints, mass,
    balances, energy, the smooth form, the constraints' derivatives, the laws); and the bulk
    equations are added as residuals for field documents.
    """
    from .paper import label

    L, calc, jets = _checked_density(model)
    basis = {jet_name(f, i, j) for f, orders in jets.items() if f in calc.vector_fields for i, j in orders}
    basis |= calc.vector_params
    on_shell = _on_shell(model, calc, L)
    bulk, divergence, fluxes = _variations(model, calc, L, jets, basis)

    conditions: dict[str, Condition] = {}

    def put(found: Iterable[Condition]) -> None:
        for c in found:
            conditions[c.name] = dataclasses.replace(c, equation=label(model, c) or c.equation)

    put(_compatibility(model))
    put(_constraints(model, calc))
    mass = _mass(calc, L)
    put(_mass_condition(mass))
    put(_balances(model, fluxes))
    power = _power(model, calc, fluxes, on_shell)
    put([_energy_condition(power)])
    put(_smooth_form(model, calc, fluxes, power))
    # the one-sided fields the conditions need; then the constraints' derivatives they determine
    needed: set[str] = set()
    for c in conditions.values():
        needed |= _inputs(calc, c.expression)
    known_jets = {
        n for n in needed if parse_jet(n)[0] in model.fields or parse_jet(n)[0] in model.multipliers
    }
    put(_constraint_derivatives(model, calc, known_jets))
    put(_laws(model, calc))

    optional = tuple(sorted(law.symbol.name for law in model.laws.values()))
    required = tuple(sorted((known_jets | {"X"}) - set(optional), key=_field_order))
    conditions.update(_bulk_conditions(model, bulk))
    return Derivation(model, bulk, divergence, conditions, mass, required, optional, fluxes, on_shell)


def _checked_density(model: Model) -> tuple[sp.Expr, Calculus, dict[str, set[tuple[int, int]]]]:
    """The density, its calculus and its jets (field → the orders (i, j) of ∂t^i ∂s^j it
    involves), once the model is one that can be derived: a density and a position, known
    symbols, no s0_dot in the density, derivatives within the bounds and no second time
    derivative."""
    L = model.lagrangian
    if L is None:
        raise JumpcheckError(
            "the model has no density (call model.density)", source=model.source, field="density"
        )
    if "X" not in model.fields:
        raise JumpcheckError(
            "the model has no position (call model.position)", source=model.source, field="X"
        )
    calc = Calculus(model)
    calc.check_symbols(L, "density")
    for q in model.quantities.values():
        calc.check_symbols(q.definition, q.symbol.name)
    for mult in model.multipliers.values():
        calc.check_symbols(mult.constraint, mult.symbol.name)
        calc.check_symbols(mult.residual, mult.symbol.name)
    if S0_DOT in calc.base_symbols(L):
        raise JumpcheckError("the density may not involve s0_dot", source=model.source, field="density")
    from .bounds import MAX_ORDER, measure

    measure(L, "density", model._sizes, source=model.source)  # also a density set without model.density
    for where, expr in (("density", L), *((m.symbol.name, m.constraint) for m in model.multipliers.values())):
        for field, orders in _jets(calc, expr).items():
            if any(i + j > MAX_ORDER for i, j in orders):
                raise JumpcheckError(
                    f"derivatives of {field} of order above {MAX_ORDER} are not supported "
                    "(a bound of jumpcheck.lagrangian.bounds)",
                    source=model.source,
                    field=where,
                )
    jets = _jets(calc, L)
    for field, orders in jets.items():
        if any(i >= 2 for i, _ in orders):
            raise JumpcheckError(
                f"second time derivatives of {field} in the density are not supported "
                "(they leave ∂tδ" + field + " and the acceleration of s0 at the boundary)",
                source=model.source,
                field="density",
            )
    return L, calc, jets


def _variations(
    model: Model, calc: Calculus, L: sp.Expr, jets: dict[str, set[tuple[int, int]]], basis: set[str]
) -> tuple[dict[str, Any], dict[str, list[tuple[int, int, int, Any]]], dict[str, dict[int, Any]]]:
    """δF, field by field: the bulk equations, the terms of the divergence form, and the
    boundary fluxes (the coefficient of ∂s^m δF at s0, by m)."""
    bulk: dict[str, Any] = {}
    divergence: dict[str, list[tuple[int, int, int, Any]]] = {}
    fluxes: dict[str, dict[int, Any]] = {}
    for name, info in model.fields.items():
        by_degree = sorted(jets.get(name, ()), key=lambda ij: (ij[0] + ij[1], ij[0]))
        field_bulk = zero(info.vector)
        boundary: dict[int, Any] = {}
        parts: list[tuple[int, int, int, Any]] = []
        for i, j in by_degree:
            jet = jet_name(name, i, j)
            A = calc.gradient(L, jet, basis) if info.vector else calc.partial(L, sp.Symbol(jet, real=True))
            A = calc.restore(A)
            b, coefficients = _integrate_by_parts(calc, A, i, j)
            field_bulk = add(field_bulk, b)
            parts.append((-((-1) ** (i + j)), i, j, A))
            for m, c in coefficients.items():
                boundary[m] = add(boundary.get(m, zero(info.vector)), c)
        bulk[name] = calc.restore(scale(field_bulk, -1))
        divergence[name] = parts
        fluxes[name] = {m: calc.restore(scale(c, -1)) for m, c in sorted(boundary.items())}
    return bulk, divergence, fluxes


def _compatibility(model: Model) -> Iterator[Condition]:
    """Continuity of ∂s^k F along s0(t), and its total time derivative; with a tangent that may
    kink, whether it does."""
    for name, info in model.fields.items():
        for k in info.continuous:
            value = info_jet(info, 0, k)
            rate = add(info_jet(info, 1, k), scale(info_jet(info, 0, k + 1), S0_DOT))
            ids = continuity_ids(name, k)
            yield Condition(
                ids[0],
                ids[0],
                "bracket",
                info.vector,
                value,
                description=f"[[{jet_name(name, 0, k)}]] = 0: continuity at the discontinuity",
            )
            yield Condition(
                ids[1],
                ids[1],
                "bracket",
                info.vector,
                rate,
                equation="compatibility" if k == 0 else "",
                description=f"d/dt of [[{jet_name(name, 0, k)}(s0(t), t)]] = 0",
            )
    if model.tangent == "either":
        yield Condition(
            "tangent",
            "",
            "bracket",
            True,
            Vec.basis("X_s"),
            description="[[X_s]]: whether the tangent is continuous (the smooth form's premise)",
            applies="decides where the smooth form applies",
        )
        rate = Vec.basis("X_ts") + Vec.basis("X_ss") * S0_DOT
        yield Condition(
            "tangent_rate_compatibility",
            "tangent_rate_compatibility",
            "bracket",
            True,
            rate,
            description="d/dt of [[X_s(s0(t), t)]] = 0",
            applies="where the tangent is continuous",
        )


def _constraints(model: Model, calc: Calculus) -> Iterator[Condition]:
    """Each multiplier's constraint on each side (its derivatives: :func:`_constraint_derivatives`)."""
    for m in model.multipliers.values():
        yield Condition(
            m.check,
            m.check,
            "side",
            False,
            calc.restore(m.residual),
            description=f"the constraint of {m.symbol} on each side",
        )


def _mass(calc: Calculus, L: sp.Expr) -> Any:
    """The mass per length (2 ∂ℒ/∂(X_t·X_t)) when the density's kinetic term is that of a mass
    made of parameters, else None."""
    X_t_grams = [s for s in calc.base_symbols(L) if (info := gram_info(s)) and "X_t" in (info.u, info.w)]
    if X_t_grams == [gram("X_t", "X_t")] or not X_t_grams:
        candidate = calc.restore(2 * calc.partial(L, gram("X_t", "X_t")))
        if candidate.free_symbols <= calc.params:
            return candidate
    return None


def _mass_condition(mass: Any) -> list[Condition]:
    """Mass in flux form, for a nonzero mass."""
    if mass is None or mass == 0:
        return []
    return [
        Condition(
            "mass",
            "mass",
            "bracket",
            False,
            mass * S0_DOT,
            equation="transport",
            description="[[mu]] s0_dot = 0: the mass that crosses the discontinuity is conserved",
            applies="when a side gives its own parameters",
        )
    ]


def _balances(model: Model, fluxes: dict[str, dict[int, Any]]) -> Iterator[Condition]:
    """The balances: the coefficient of ∂s^m δF at s0, each with its supply."""
    for name, by_order in fluxes.items():
        info = model.fields[name]
        for m, flux in by_order.items():
            cname = _condition_name(model, name, m)
            supply = _supply_name(model, name, m)
            what = "force" if (name == "X" and m == 0) else ("couple" if name == "X" else "generalized force")
            yield Condition(
                cname,
                cname,
                "bracket",
                info.vector,
                flux,
                supply=supply,
                description=f"{what} supply {supply}: coefficient of ∂s^{m}δ{name} at s0",
            )


def _power(model: Model, calc: Calculus, fluxes: dict[str, dict[int, Any]], on_shell: sp.Expr) -> Any:
    """The power of the boundary fluxes, Σ flux·∂t∂s^m F, less s0_dot times the on-shell density."""
    power = sp.Integer(0)
    for name, by_order in fluxes.items():
        info = model.fields[name]
        for m, flux in by_order.items():
            power += pair(flux, info_jet(info, 1, m))
    return calc.restore(power - S0_DOT * on_shell)


def _energy_condition(power: Any) -> Condition:
    return Condition(
        "energy",
        "energy",
        "bracket",
        False,
        power,
        supply="W",
        description="power supply: E = [[Π]] − ½ P·(X_t+ + X_t−), Galilean invariant",
    )


def _smooth_form(
    model: Model, calc: Calculus, fluxes: dict[str, dict[int, Any]], power: Any
) -> list[Condition]:
    """The smooth form, where the tangent (hence the velocity) is continuous."""
    if model.tangent not in ("continuous", "either") or 0 not in fluxes.get("X", {}):
        return []
    continuous = {"X", "X_s", "X_t"}
    P_side = _drop_continuous(calc, continuous, fluxes["X"][0])
    E_side = _drop_continuous(calc, continuous, calc.restore(power - dot(fluxes["X"][0], Vec.basis("X_t"))))
    applies = "always" if model.tangent == "continuous" else "where the tangent is continuous"
    return [
        Condition(
            "momentum_smooth",
            "energy_smooth",
            "bracket",
            True,
            P_side,
            description="P with [[X_s]] = [[X_t]] = 0 (continuous X_s, X_t: pass their common value)",
            applies=applies,
        ),
        Condition(
            "energy_smooth",
            "energy_smooth",
            "bracket",
            False,
            E_side,
            description="E with [[X_s]] = [[X_t]] = 0 (a term P·X_t cancelled from both sides)",
            applies=applies,
        ),
    ]


def _constraint_derivatives(model: Model, calc: Calculus, known_jets: set[str]) -> Iterator[Condition]:
    """The derivatives of each constraint (up to third order) that the known jets determine."""
    for mult in model.multipliers.values():
        constraint = calc.restore(mult.constraint)
        for i, j in ((0, 1), (1, 0), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3)):
            d = calc.restore(calc.totals(constraint, i, j))
            if d == 0 or not _inputs(calc, d) <= known_jets:
                continue
            _, d = d.as_content_primitive()
            suffix = "t" * i + "s" * j
            yield Condition(
                f"{mult.check}_derivatives.{suffix}",
                f"{mult.check}_derivatives",
                "side",
                False,
                d,
                description=f"∂{suffix} of the constraint of {mult.symbol}",
            )


def _laws(model: Model, calc: Calculus) -> Iterator[Condition]:
    """Each constitutive law, as a residual where its symbol is given."""
    for law in model.laws.values():
        residual = law.symbol - calc.restore(law.definition)
        yield Condition(
            law.check,
            law.check,
            "side",
            False,
            residual,
            description=f"{law.symbol} against the law {law.symbol} = ∂{law.energy}/∂{law.variable}",
            applies=f"when {law.symbol} is given",
        )


def _bulk_conditions(model: Model, bulk: dict[str, Any]) -> dict[str, Condition]:
    """The bulk equations, as residuals for field documents (they need further jets: X_tt,
    sigma_s …); not labelled by :func:`~jumpcheck.lagrangian.paper.label` but by their own."""
    from .paper import bulk_label

    return {
        f"bulk.{name}": Condition(
            f"bulk.{name}",
            "bulk",
            "side",
            model.fields[name].vector,
            equation,
            equation=bulk_label(equation) if name == "X" else "",
            description=f"the bulk Euler–Lagrange equation of {name}",
            applies="in the bulk (field documents)",
        )
        for name, equation in bulk.items()
    }


def info_jet(info: FieldInfo, i: int, j: int) -> Any:
    name = jet_name(info.name, i, j)
    return Vec.basis(name) if info.vector else sp.Symbol(name, real=True)


def continuity_ids(field: str, k: int) -> tuple[str, str]:
    """The check ids of ``[[∂s^k F]] = 0`` and of its rate along ``s0(t)`` (``position``,
    ``velocity_compatibility`` for X itself)."""
    if field == "X":
        return {
            0: ("position", "velocity_compatibility"),
            1: ("tangent_continuity", "tangent_rate_compatibility"),
        }.get(k, (f"X_{'s' * k}_continuity", f"X_{'s' * k}_rate_compatibility"))
    name = jet_name(field, 0, k)
    return f"{name}_continuity", f"{name}_rate_compatibility"


def _field_order(name: str) -> tuple[bool, str, int, int, str]:
    field, i, j = parse_jet(name)
    return (field != "X", field, i + j, i, name)


def _inputs(calc: Calculus, x: Any) -> set[str]:
    """Names of the per-side arrays an expression needs (jets of fields, multipliers, law symbols)."""
    out: set[str] = set()
    exprs = list(x.terms.values()) if isinstance(x, Vec) else [x]
    if isinstance(x, Vec):
        out |= {n for n in x.terms if n not in calc.vector_params}
    for e in exprs:
        for s in calc.base_symbols(e) | (e.free_symbols & {law for law in calc.named.values()}):
            info = gram_info(s)
            if info:
                out |= {n for n in (info.u, info.w) if n not in calc.vector_params}
            elif calc.kind(s) == "scalar_jet":
                out.add(s.name)
            elif s in calc.named.values():
                out.add(s.name)
    return out


def inputs(derivation: Derivation, name: str) -> frozenset[str]:
    """The one-sided arrays (jets, multipliers, law symbols) that the condition ``name`` needs."""
    return frozenset(_inputs(Calculus(derivation.model), derivation.conditions[name].expression))


__all__ = [
    "Condition",
    "Derivation",
    "Term",
    "continuity_ids",
    "derive",
    "info_jet",
    "inputs",
    "split_terms",
]
