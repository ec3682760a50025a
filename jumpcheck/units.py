"""Units a document may declare (``units``), as the report, the table and the figures show them.

Nothing is converted (docs/reference/spec.md §1: the units are the user's): ``units`` only names
them. A document gives a system, ``"units": "SI"`` (or ``"cgs"``, ``"mm-g-s"``),
or an object: base units (``length``, ``mass``, ``time``, or a ``system`` to
start from) and the unit of any quantity by its name (``"sigma": "mN"``).
Every quantity's unit follows from its dimension (:data:`DIMENSIONS`, by body)
and the base units; SI and cgs use their named units (N, W, J; dyn, erg).

Two checks fail in a recognisable way when the units are mixed, and their
reason then says so (:func:`hints`): ``inextensibility`` with ``|X_s|`` a
power of ten (``X`` in mm, ``s`` in m: ``|X_s| = 1000``), and ``momentum``
when its tension part and its momentum-flux part differ by a power of ten
(``mu`` in g/m with ``sigma`` in N), or when the inferred P is a power of ten
times the declared one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .errors import JumpcheckError

#: systems of units by name: (length, mass, time), and the named units they use
SYSTEMS: dict[str, tuple[str, str, str]] = {
    "SI": ("m", "kg", "s"),
    "cgs": ("cm", "g", "s"),
    "mm-g-s": ("mm", "g", "s"),
    "mm-kg-s": ("mm", "kg", "s"),
}
#: named units: (force, energy, power) per system that has them
_NAMED = {"SI": ("N", "J", "W"), "cgs": ("dyn", "erg", "erg/s")}
BASES = ("length", "mass", "time")
#: the longest unit name a document may give
MAX_CHARS = 40

# dimensions as (length, mass, time) exponents, with a preferred form in named units:
# F force, J energy, W power, and L, M, T the base units
_FORCE, _ENERGY, _POWER = (1, 1, -2), (2, 1, -2), (2, 1, -3)
_LINE = {
    "s": ((1, 0, 0), "L"),
    "t": ((0, 0, 1), "T"),
    "s0": ((1, 0, 0), "L"),
    "X": ((1, 0, 0), "L"),
    "X_s": ((0, 0, 0), "1"),
    "X_t": ((1, 0, -1), "L/T"),
    "X_tt": ((1, 0, -2), "L/T²"),
    "s0_dot": ((1, 0, -1), "L/T"),
    "s0_ddot": ((1, 0, -2), "L/T²"),
    "sigma": (_FORCE, "F"),
    "mu": ((-1, 1, 0), "M/L"),
    "P": (_FORCE, "F"),
    "F_ext": (_FORCE, "F"),
    "E": (_POWER, "W"),
    "W": (_POWER, "W"),
    "D": (_POWER, "W"),
    "A": (_POWER, "W"),
    "G": (_FORCE, "J/L"),
}
_ELASTICA = {
    **_LINE,
    "X_ss": ((-1, 0, 0), "1/L"),
    "X_sss": ((-2, 0, 0), "1/L²"),
    "X_ts": ((0, 0, -1), "1/T"),
    "X_tts": ((0, 0, -2), "1/T²"),
    "M": ((1, 1, 0), "M·L"),
    "B": ((3, 1, -2), "F·L²"),
    "R": (_ENERGY, "F·L"),
}
_SHEET = {
    "l": ((1, 0, 0), "L"),
    "t": ((0, 0, 1), "T"),
    "lam": ((1, 0, 0), "L"),
    "X": ((1, 0, 0), "L"),
    "X_a": ((0, 0, 0), "1"),
    "X_l": ((0, 0, 0), "1"),
    "X_ll": ((-1, 0, 0), "1/L"),
    "X_t": ((1, 0, -1), "L/T"),
    "lam0_dot": ((1, 0, -1), "L/T"),
    "lam0_ddot": ((1, 0, -2), "L/T²"),
    "lam0_l": ((0, 0, 0), "1"),
    "X_tt": ((1, 0, -2), "L/T²"),
    "X_ta": ((0, 0, -1), "1/T"),
    "X_ab": ((-1, 0, 0), "1/L"),
    "sigma": ((0, 1, -2), "F/L"),
    "mu": ((-2, 1, 0), "M/L²"),
    "P": ((0, 1, -2), "F/L"),
    "F_ext": ((0, 1, -2), "F/L"),
    "E": ((1, 1, -3), "W/L"),
    "W": ((1, 1, -3), "W/L"),
    "D": ((1, 1, -3), "W/L"),
    "A": ((1, 1, -3), "W/L"),
    "G": ((0, 1, -2), "J/L²"),
}
#: per body: quantity -> (dimension, preferred form); a model's body uses the string's names
DIMENSIONS: dict[str, dict[str, tuple[tuple[int, int, int], str]]] = {
    "string": _LINE,
    "elastica": _ELASTICA,
    "sheet": _SHEET,
    "model": _ELASTICA,
}
#: every name a ``units`` object may give a unit to
QUANTITIES = sorted({name for table in DIMENSIONS.values() for name in table})


def parse(value: Any, path: str = "units") -> str | dict[str, str]:
    """A document's ``units``, validated: a system's name, or an object of base units, a
    ``system`` and quantities' units (JumpcheckError naming the field otherwise)."""
    from .quantities import suggest

    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind == "U":
        value = str(value)  # an NPZ's 0-d string
    if isinstance(value, str):
        if value not in SYSTEMS:
            raise JumpcheckError(
                f"unknown system {value[:MAX_CHARS]!r}{suggest(value, SYSTEMS)} "
                f"(one of {', '.join(SYSTEMS)}, or an object of units)",
                field=path,
            )
        return value
    if not isinstance(value, dict):
        raise JumpcheckError("expected a system's name (SI, cgs, mm-g-s) or an object of units", field=path)
    out: dict[str, str] = {}
    known = ("system", *BASES, *QUANTITIES)
    for key, unit in value.items():
        where = f"{path}.{key}"
        if key not in known:
            raise JumpcheckError(f"unknown quantity{suggest(str(key), known)}", field=where)
        if isinstance(unit, np.ndarray) and unit.ndim == 0 and unit.dtype.kind == "U":
            unit = str(unit)
        if not isinstance(unit, str) or not unit.strip():
            raise JumpcheckError("expected the unit's name (a non-empty string)", field=where)
        if len(unit) > MAX_CHARS or not unit.isprintable():
            raise JumpcheckError(f"a unit name is at most {MAX_CHARS} printable characters", field=where)
        if key == "system" and unit not in SYSTEMS:
            raise JumpcheckError(
                f"unknown system {unit!r}{suggest(unit, SYSTEMS)} (one of {', '.join(SYSTEMS)})", field=where
            )
        out[str(key)] = unit
    return out


def _power(name: str, exponent: int) -> str:
    sup = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
    return name if exponent == 1 else f"{name}{str(exponent).translate(sup)}"


def _composed(dims: tuple[int, int, int], base: tuple[str, str, str]) -> str:
    """``kg·m/s²`` from exponents (length, mass, time) and base names; ``1`` when dimensionless."""
    order = ((base[1], dims[1]), (base[0], dims[0]), (base[2], dims[2]))  # mass, length, time
    up = "·".join(_power(n, e) for n, e in order if e > 0)
    down = [_power(n, -e) for n, e in order if e < 0]
    if not up and not down:
        return "1"
    text = up or "1"
    if down:
        text += "/" + ("·".join(down) if len(down) == 1 else "(" + "·".join(down) + ")")
    return text


def _named(form: str, system: str, base: tuple[str, str, str]) -> str:
    force, energy, power = _NAMED[system]
    swaps = {"F": force, "J": energy, "W": power, "L": base[0], "M": base[1], "T": base[2]}
    text = "".join(swaps.get(c, c) for c in form)
    return "1" if form == "1" else text


def table(units: str | dict[str, str] | None, body: str) -> dict[str, str] | None:
    """Every quantity of ``body`` with its unit (``system`` first when one is named), or None
    when the document gives no units."""
    if units is None:
        return None
    given = {"system": units} if isinstance(units, str) else dict(units)
    system = given.get("system")
    base = list(SYSTEMS[system] if system else ("?", "?", "?"))
    for i, name in enumerate(BASES):
        base[i] = given.get(name, base[i])
    named = system in _NAMED and tuple(base) == SYSTEMS[system]
    three = (base[0], base[1], base[2])
    out: dict[str, str] = {"system": system} if system else {}
    out.update({name: given[name] for name in BASES if name in given})
    for name, (dims, form) in DIMENSIONS.get(body, _LINE).items():
        if name in given:
            out[name] = given[name]
        elif named and system:
            out[name] = _named(form, system, three)
        elif "?" not in [b for b, e in zip(base, dims, strict=True) if e]:
            out[name] = _composed(dims, three)
    return out


def label(name: str, units: dict[str, str] | None) -> str:
    """``P (N)``: a quantity's name with its unit, for tables and axes (the name alone without one;
    a dimensionless quantity gets none)."""
    unit = (units or {}).get(name)
    return f"{name} ({unit})" if unit and unit != "1" else name


# ---- what a failing check says when the units look mixed -----------------------------------------

#: |log10 ratio - k| below this is "close to the power of ten 10^k"
DECADE = 0.05


def _decade(ratio: float) -> int | None:
    """k when ``ratio`` is within a few % of 10^k for some integer k ≠ 0, else None."""
    if not (np.isfinite(ratio) and ratio > 0):
        return None
    log = math.log10(ratio)
    k = round(log)
    return k if k != 0 and abs(log - k) < DECADE else None


def _typical(values: np.ndarray) -> float:
    """The median of the positive finite values (0 when there are none)."""
    values = np.asarray(values, dtype=float).ravel()
    values = values[np.isfinite(values) & (values > 0)]
    return float(np.median(values)) if values.size else 0.0


def _norm(v: Any) -> np.ndarray:
    norms: np.ndarray = np.linalg.norm(np.atleast_2d(np.asarray(v, dtype=float)), axis=-1)
    return norms


def inextensibility_hint(document: Any) -> str | None:
    """When the sides' |X_s| is a power of ten: X and s in different length units."""
    sides = [getattr(document, label, None) for label in ("plus", "minus")]
    norms = [_norm(side.X_s) for side in sides if side is not None and getattr(side, "X_s", None) is not None]
    if not norms:
        return None
    k = _decade(_typical(np.concatenate(norms)))
    if k is None:
        return None
    return (
        f"|X_s| ≈ 1e{k}: X and s look like different length units (e.g. X in mm, s in m); "
        "give them one unit, and name it in `units`"
    )


def momentum_hint(document: Any, inferred: Any = None, declared: Any = None) -> str | None:
    """When the tension's part and the momentum flux's part of a string's or elastica's P differ by
    a power of ten (mu, sigma or the speeds in other units), or the inferred P is a power of ten
    times the declared one."""
    if inferred is not None and declared is not None:
        k = _decade(_typical(_norm(inferred)) / max(_typical(_norm(declared)), 1e-300))
        if k is not None and _typical(_norm(declared)) > 0:
            return (
                f"the inferred P is ≈ 1e{k} times the declared one: are the data and the declared "
                "supply in the same units? (see `units`)"
            )
    jump = getattr(document, "jump", None)
    s0_dot = getattr(jump, "s0_dot", None)
    params = getattr(document, "params", None)
    if s0_dot is None or params is None:
        return None
    parts = []
    for label in ("plus", "minus"):
        side = getattr(document, label, None)
        if side is None or getattr(side, "reservoir", False) or getattr(side, "sigma", None) is None:
            continue
        mu = getattr(side, "mu", None)
        mu = getattr(params, "mu", None) if mu is None else mu
        if mu is None or getattr(side, "X_t", None) is None or getattr(side, "X_s", None) is None:
            continue
        tension = np.abs(np.asarray(side.sigma, dtype=float)) * _norm(side.X_s)
        flux = np.abs(np.asarray(mu, dtype=float) * np.asarray(s0_dot, dtype=float)) * _norm(side.X_t)
        parts.append((_typical(tension), _typical(flux)))
    if not parts:
        return None
    tension = max(p[0] for p in parts)
    flux = max(p[1] for p in parts)
    k = _decade(tension / flux) if tension > 0 and flux > 0 else None
    if k is None:
        return None
    return (
        f"the tension's part of P (σ X_s) is ≈ 1e{k} times its momentum flux (μ s0_dot X_t): "
        "are mu, sigma and the speeds in one system of units? (e.g. mu in g/m with sigma in N; "
        "see `units`)"
    )


def annotate(case: Any, document: Any, declared: dict[str, Any] | None = None) -> Any:
    """``case`` (a CaseReport) with the document's units, and with a units hint in the reason of a
    failing ``inextensibility`` or ``momentum`` whose numbers look like mixed units."""
    import dataclasses

    units = table(getattr(document, "units", None), case.body)
    checks = []
    # the hints read sizes only: an overflowing product (finite inputs near 1e300) gives no hint
    with np.errstate(all="ignore"):
        for check in case.checks:
            checks.append(_hinted(check, case, document, declared))
    return dataclasses.replace(case, checks=checks, units=units)


def _hinted(check: Any, case: Any, document: Any, declared: dict[str, Any] | None) -> Any:
    """``check`` with a units hint added to its reason when it fails the way mixed units do."""
    import dataclasses

    if check.status.value != "fail" or check.id not in ("inextensibility", "momentum"):
        return check
    if check.id == "inextensibility":
        hint = inextensibility_hint(document)
    else:
        stats = case.supplies.get("P")
        hint = momentum_hint(
            document, None if stats is None else stats.mean, None if declared is None else declared.get("P")
        )
    if hint is None:
        return check
    reason = hint if check.reason is None else f"{check.reason}; {hint}"
    return dataclasses.replace(check, reason=reason)


__all__ = [
    "BASES",
    "DECADE",
    "DIMENSIONS",
    "MAX_CHARS",
    "QUANTITIES",
    "SYSTEMS",
    "annotate",
    "inextensibility_hint",
    "label",
    "momentum_hint",
    "parse",
    "table",
]
