"""The derived conditions as text and as LaTeX, with their check ids and the seed's labels.

``jumpcheck equations --model PATH [--latex]`` prints :func:`equations_text`
or :func:`equations_latex` of the model's derivation.
"""

from __future__ import annotations

from typing import Any

import sympy as sp

from .calculus import Calculus
from .derivation import Condition, Derivation, continuity_ids, derive
from .document import acceleration_checks, acceleration_side_fields
from .model import S0_DOT, Model, Vec, gram_info, parse_jet
from .paper import bulk_label

_SUP = {2: "²", 3: "³", 4: "⁴"}


# --- text ---------------------------------------------------------------------------------------


def _text_base(base: sp.Expr) -> str:
    if isinstance(base, sp.Symbol):
        return base.name
    return f"({_text_expr(base)})"


def _text_power(base: sp.Expr, e: sp.Expr) -> str:
    info = gram_info(base) if isinstance(base, sp.Symbol) else None
    if info is not None and info.u == info.w and e == sp.Rational(1, 2):
        return f"|{info.u}|"
    if e == sp.Rational(1, 2):
        return f"sqrt({_text_expr(base)})"
    text = _text_base(base)
    if e == 1:
        return text
    if e.is_Integer and int(e) in _SUP:
        return text + _SUP[int(e)]
    return f"{text}^{e}"


def _text_number(c: sp.Expr) -> str:
    if c == sp.Rational(1, 2):
        return "½"
    return str(c)


def _text_term(coefficient: sp.Expr, vector: str | None) -> tuple[bool, str]:
    """(negative, text) of one term ``coefficient · vector``."""
    c, rest = coefficient.as_coeff_Mul()
    negative = bool(c < 0)
    c = abs(c)
    num: list[str] = []
    den: list[str] = []
    for f in sp.Mul.make_args(rest) if rest != 1 else ():
        base, e = f.as_base_exp()
        (den if e.is_negative else num).append(_text_power(base, -e if e.is_negative else e))
    words = [] if c == 1 and (num or vector) else [_text_number(c)]
    words += sorted(num, key=_factor_order)
    text = " ".join(words)
    if den:
        text = (text or "1") + "/" + (den[0] if len(den) == 1 else "(" + " ".join(den) + ")")
    if vector is not None:
        text = f"{text} {vector}".strip()
    return negative, text


def _factor_order(word: str) -> tuple[int, str]:
    # parameters and multipliers first, then s0_dot, then the jets' dot products, then sums
    if word.startswith("("):
        return (3, word)
    return (2 if "·" in word or word.startswith("|") else (1 if word == "s0_dot" else 0), word)


def _join(pieces: list[tuple[bool, str]]) -> str:
    out = ""
    for i, (negative, text) in enumerate(pieces):
        if i == 0:
            out = ("−" if negative else "") + text
        else:
            out += (" − " if negative else " + ") + text
    return out or "0"


def _ordered(c: Condition) -> list[tuple[Any, str | None]]:
    return [(t.coefficient, t.vector) for t in c.terms]


def _scalar_pieces(expr: sp.Expr) -> list[tuple[bool, str]]:
    """The terms of a sum, a positive non-constant one first and the constants last."""
    terms = sorted(sp.Add.make_args(expr), key=lambda t: (t.is_number, t.has(S0_DOT), sp.default_sort_key(t)))
    pieces = [_text_term(t, None) for t in terms]
    first = next((k for k, (negative, _) in enumerate(pieces) if not negative), 0)
    return [pieces[first], *pieces[:first], *pieces[first + 1 :]]


def _text_expr(expr: Any) -> str:
    if isinstance(expr, Vec):
        return _join(
            [_text_term(t, name) for name, c in expr.terms.items() for t in sp.Add.make_args(sp.expand(c))]
        )
    return _join(_scalar_pieces(expr))


def condition_text(c: Condition, model: Model) -> str:
    """One condition as text: ``P = [[sigma X_s + mu s0_dot X_t]]``."""
    inner = _join(
        [_text_term(coef, vec) for coef, vec in _ordered(c)]
        if c.vector
        else _scalar_pieces(sp.expand(c.expression))
    )
    law = next((law for law in model.laws.values() if law.check == c.check), None)
    if law is not None:
        by_law = _text_expr(sp.factor_terms(law.definition))
        return f"{law.symbol} = ∂{law.energy}/∂{law.variable} = {by_law} (each side)"
    if c.scope == "side":
        return f"{inner} = 0 (each side)"
    if c.name == "energy":
        return f"E = [[{inner}]] − ½ P·(X_t+ + X_t−)"
    if c.name == "energy_smooth":
        return f"E = [[{inner}]]"
    if c.name == "momentum_smooth":
        return f"P = [[{inner}]] (X_s: the common tangent)"
    if c.supply:
        return f"{c.supply} = [[{inner}]]"
    if c.name == "tangent":
        return f"[[{inner}]] (= 0 where the tangent is continuous)"
    return f"[[{inner}]] = 0"


def _bulk_parts(d: Derivation, field: str) -> list[tuple[bool, str]]:
    """The bulk equation as ``±∂t^i∂s^j(A_ij)``, expanded where A_ij has constant coefficients."""
    calc = Calculus(d.model)
    pieces: list[tuple[bool, str]] = []
    for sign, i, j, A in sorted(d.bulk_divergence[field], key=lambda part: (-part[1], part[2])):
        constant = all(
            c.free_symbols <= calc.params for c in (A.terms.values() if isinstance(A, Vec) else [A])
        )
        if constant:
            expanded = calc.totals(A, i, j)
            terms = expanded.terms.items() if isinstance(expanded, Vec) else [(None, expanded)]
            for vec, c in terms:
                for t in sp.Add.make_args(sp.expand(c)):
                    negative, text = _text_term(t, vec)
                    pieces.append((negative != (sign < 0), text))
            continue
        operator = ("∂t" * i) + ("∂s" * j)
        coefficients = A.terms.values() if isinstance(A, Vec) else sp.Add.make_args(A)
        if all(_text_term(c, None)[0] for c in coefficients):
            A, sign = -A, -sign  # ∂s(−sigma X_s) reads as −∂s(sigma X_s), − −k phi as + k phi
        pieces.append((sign < 0, f"{operator}({_text_expr(A)})" if operator else _text_expr(A)))
    return pieces


def _quantity_text(expr: sp.Expr) -> str:
    return _text_expr(expr)


def _accelerations(d: Derivation) -> dict[str, list[tuple[str, str, tuple[str, ...]]]]:
    """Each continuous field's acceleration_compatibility (:func:`.document.acceleration_checks`),
    by the rate compatibility it follows in the listings."""
    out: dict[str, list[tuple[str, str, tuple[str, ...]]]] = {}
    for check, field, jets in acceleration_checks(d):
        out.setdefault(continuity_ids(field, 0)[1], []).append((check, field, jets))
    return out


def _acceleration_text(field: str, jets: tuple[str, ...]) -> str:
    tt, ts, ss, s = jets
    note = "   [compatibility]" if field == "X" else ""
    applies = f"   (when {tt}, {ts}, {ss}, s0_ddot are given)"
    return f"[[{tt} + 2 s0_dot {ts} + s0_dot² {ss} + s0_ddot {s}]] = 0{note}{applies}"


def _acceleration_latex(d: Derivation, field: str, check: str) -> str:
    vector = d.model.fields[field].vector
    tt, ts, ss, s = (
        _latex_jet(jet, vector) for jet in next(j for c, _, j in acceleration_checks(d) if c == check)
    )
    inner = rf"{tt} + 2\partial_t s_0{ts} + \left(\partial_t s_0\right)^2{ss} + \partial_t^2 s_0{s}"
    tag = check.replace("_", r"\_") + (", compatibility" if field == "X" else "")
    return rf"& \left\llbracket {inner} \right\rrbracket = 0 \tag{{{tag}}}"


def equations_text(model: Model | Derivation) -> str:
    """The derived conditions of a model as plain text, one per line, with check ids."""
    d = model if isinstance(model, Derivation) else derive(model)
    m = d.model
    lines = [f"model {m.name}" + (f" — {m.doc}" if m.doc else "")]
    if m.section:
        lines.append(f'seed section: "{m.section}"')
    lines.append(f"density     ℒ = {_text_expr(m.lagrangian)}")
    for q in m.quantities.values():
        lines.append(
            f"quantity    {q.symbol} = {_quantity_text(q.definition)}" + (f"   ({q.doc})" if q.doc else "")
        )
    for mult in m.multipliers.values():
        lines.append(f"constraint  {_text_expr(mult.constraint)} = 0, multiplier {mult.symbol}")
    for field in m.fields:
        label = bulk_label(d.bulk[field])
        lines.append(
            f"{f'bulk ({field})':<11} {_join(_bulk_parts(d, field))} = 0" + (f"   [{label}]" if label else "")
        )
    lines.append("")
    at_jump = [c for c in d.conditions.values() if c.check != "bulk"]  # the bulk is printed above
    after = _accelerations(d)
    width = max(
        len(c) for c in [c.check for c in at_jump] + [a[0] for found in after.values() for a in found]
    )
    seen: set[str] = set()
    for c in at_jump:
        check = (c.check or "(premise)") if c.check not in seen else ""
        seen.add(c.check)
        note = f"   [{c.equation}]" if c.equation else ""
        applies = f"   ({c.applies})" if c.applies not in ("always",) else ""
        lines.append(f"{check:<{width}}  {condition_text(c, m)}{note}{applies}")
        for acceleration, field, jets in after.pop(c.check, ()):
            lines.append(f"{acceleration:<{width}}  {_acceleration_text(field, jets)}")
    lines.append("")
    optional = (*d.optional_side_fields, *acceleration_side_fields(d))
    lines.append(
        f"per side: {', '.join(d.side_fields)}"
        + (f"; optional: {', '.join(optional)}" if optional else "")
        + f"; params: {', '.join(m.params)}; jump: s0_dot (s0_ddot optional)"
    )
    lines.append(
        "a side may be void (a free or driven end): nothing lies beyond it, its fluxes are zero, "
        "so each bracket is the other side's alone"
    )
    return "\n".join(lines) + "\n"


# --- LaTeX --------------------------------------------------------------------------------------


def _latex_jet(name: str, vector: bool) -> str:
    field, i, j = parse_jet(name)
    body = r"\mathbf{" + field + "}" if vector else sp.latex(sp.Symbol(field))
    ops = ""
    if i:
        ops += r"\partial_t" + (f"^{i}" if i > 1 else "")
    if j:
        ops += r"\partial_s" + (f"^{j}" if j > 1 else "")
    return ops + body


def _latex_names(d: Derivation, exprs: list[Any]) -> dict[sp.Symbol, str]:
    names: dict[sp.Symbol, str] = {S0_DOT: r"\partial_t s_0"}
    scalar = set(d.model.scalar_fields())
    for e in exprs:
        for s in e.free_symbols:
            info = gram_info(s)
            if info is not None:
                names[s] = f"{_latex_jet(info.u, True)}\\cdot{_latex_jet(info.w, True)}"
            elif parse_jet(s.name)[0] in scalar and "_" in s.name:
                names[s] = _latex_jet(s.name, False)
    return names


def _latex_expr(d: Derivation, expr: Any) -> str:
    if isinstance(expr, Vec):
        pieces = []
        for name, c in expr.terms.items():
            c = sp.factor(c)
            vec = _latex_jet(name, True)
            if c == 1:
                pieces.append(vec)
            elif c == -1:
                pieces.append("-" + vec)
            else:
                text = sp.latex(c, symbol_names=_latex_names(d, [c]))
                pieces.append(f"\\left({text}\\right){vec}" if isinstance(c, sp.Add) else f"{text}{vec}")
        out = " + ".join(pieces) or "0"
        return out.replace("+ -", "- ")
    return sp.latex(expr, symbol_names=_latex_names(d, [expr]), order="none")


def condition_latex(d: Derivation, c: Condition) -> str:
    inner = _latex_expr(d, c.expression)
    bracket = r"\left\llbracket " + inner + r" \right\rrbracket"
    law = next((law for law in d.model.laws.values() if law.check == c.check), None)
    if law is not None:
        return f"{sp.latex(law.symbol)} = {_latex_expr(d, sp.factor_terms(law.definition))}"
    if c.scope == "side":
        return f"{inner} = 0"
    if c.name == "energy":
        return (
            bracket
            + r" = E + \tfrac{1}{2}\mathbf{P}\cdot"
            + r"\left(\partial_t\mathbf{X}^+ + \partial_t\mathbf{X}^-\right)"
        )
    if c.name == "energy_smooth":
        return bracket + " = E"
    if c.supply or c.name == "momentum_smooth":
        supply = c.supply or "P"
        return bracket + " = " + (r"\mathbf{" + supply + "}" if c.vector else supply)
    return bracket + " = 0"


def equations_latex(model: Model | Derivation) -> str:
    """The derived conditions as a LaTeX ``align`` block, each line tagged with its check id."""
    d = model if isinstance(model, Derivation) else derive(model)
    lines = [r"\begin{align}"]
    density = sp.latex(sp.expand(d.model.lagrangian), symbol_names=_latex_names(d, [d.model.lagrangian]))
    lines.append(r"\mathcal{L} &= " + density + r" \notag \\")
    for field in d.model.fields:
        label = bulk_label(d.bulk[field])
        tag = r" \tag{" + (label or f"bulk {field}") + "}"
        lines.append(f"0 &= {_latex_expr(d, d.bulk[field])}{tag} \\\\")
    conditions = [c for c in d.conditions.values() if c.check != "bulk"]
    after = _accelerations(d)
    rows = []
    for c in conditions:
        tag = (c.check or "premise").replace("_", r"\_") + (f", {c.equation}" if c.equation else "")
        rows.append(f"& {condition_latex(d, c)} \\tag{{{tag}}}")
        rows += [_acceleration_latex(d, field, check) for check, field, _ in after.pop(c.check, ())]
    lines += [row + ("" if i == len(rows) - 1 else r" \\") for i, row in enumerate(rows)]
    lines.append(r"\end{align}")
    return "\n".join(lines) + "\n"


__all__ = [
    "condition_latex",
    "condition_text",
    "equations_latex",
    "equations_text",
]
