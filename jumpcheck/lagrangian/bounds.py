"""Bounds on what a model may make the derivation do: the size of its expressions, before sympy
expands or differentiates them, and the time the derivation and the kernels' generation take.

A model file is trusted code, but its density is data for sympy: ``(lambda - 1)**(10**10)``
would be expanded into ten billion terms, ``(EA + K lambda + lambda**2)**60`` into 1891 before
it is differentiated, and a tower of powers recurses past Python's stack. Each expression a
model declares is therefore measured first, without recursion and without expanding it:

- ``MAX_TERMS``: the number of terms its expansion would have (a sum adds its terms, a product
  multiplies them, a power ``b**n`` of a sum of ``k`` terms has ``C(n + k - 1, k - 1)``); every
  subexpression counts, a named quantity counts with its definition;
- ``MAX_DEPTH``: how deeply it nests (a named quantity with its definition);
- ``MAX_NODES``: how many distinct subexpressions it has;
- ``MAX_ORDER``: the highest derivative ``∂t^i ∂s^j`` of a field in it (``i + j``).

The derivation and the kernels' generation then run within ``SECONDS`` each (where a timer can
interrupt them: in the main thread, on a system with ``SIGALRM``, when no other timer is
set). Anything beyond a bound is a one-line :class:`~jumpcheck.errors.JumpcheckError`.
"""

from __future__ import annotations

import math
import signal
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from types import FrameType
from typing import Any

import sympy as sp

from ..errors import JumpcheckError

#: terms of the expansion of any subexpression (the built-in models have at most 5)
MAX_TERMS = 512
#: nesting depth of an expression, its named quantities' definitions included
MAX_DEPTH = 48
#: distinct subexpressions of one expression
MAX_NODES = 20_000
#: the highest derivative of a field in a density (i + j of ∂t^i ∂s^j; the elastica's is 2)
MAX_ORDER = 4
#: seconds the derivation, and then the kernels' generation, may take (the built-in models:
#: well under one)
SECONDS = 10.0


def _power(n: int, terms: int) -> int:
    """Terms of ``(a_1 + ... + a_terms)**n`` expanded (capped above MAX_TERMS)."""
    if terms <= 1 or n == 0:
        return 1
    if n > MAX_TERMS:
        return MAX_TERMS + 1
    return min(math.comb(n + terms - 1, terms - 1), MAX_TERMS + 1)


def _exponent(e: sp.Expr) -> int | None:
    """The integer that bounds a numeric exponent's multinomial (None: not a number)."""
    if e.is_Integer:
        return abs(int(e))
    if e.is_Rational or e.is_Float:
        return math.ceil(abs(float(e))) if math.isfinite(float(e)) else MAX_TERMS + 1
    return None


def measure(
    expr: Any, where: str, known: Mapping[Any, tuple[int, int]] | None = None, *, source: str | None = None
) -> tuple[int, int]:
    """``(terms, depth)`` of ``expr`` (see the module docstring); ``known`` gives those of named
    quantities by symbol. A JumpcheckError naming ``where`` when a bound is exceeded."""
    known = known or {}
    expr = sp.sympify(expr)
    sizes: dict[Any, tuple[int, int]] = {}
    stack: list[tuple[Any, bool]] = [(expr, False)]
    while stack:
        node, ready = stack.pop()
        if node in sizes:
            continue
        if not ready:
            if len(sizes) + len(stack) > MAX_NODES:
                raise _too(where, f"more than {MAX_NODES} distinct subexpressions", source)
            stack.append((node, True))
            stack.extend((arg, False) for arg in node.args if arg not in sizes)
            if len(stack) > MAX_NODES:
                raise _too(where, f"more than {MAX_NODES} distinct subexpressions", source)
            continue
        children = [sizes[arg] for arg in node.args]
        depth = 1 + max((d for _, d in children), default=0)
        if node in known:
            terms, inner = known[node]
            depth = max(depth, inner)
        elif node.is_Add:
            terms = sum(t for t, _ in children)
        elif node.is_Mul:
            terms = math.prod(min(t, MAX_TERMS + 1) for t, _ in children)
        elif node.is_Pow:
            n = _exponent(node.exp)
            terms = _power(n, children[0][0]) if n is not None else 1
        else:
            terms = 1
        if depth > MAX_DEPTH:
            raise _too(where, f"nested more than {MAX_DEPTH} deep", source)
        if terms > MAX_TERMS:
            raise _too(where, f"its expansion has more than {MAX_TERMS} terms", source)
        sizes[node] = (terms, depth)
    return sizes[expr]


def _too(where: str, what: str, source: str | None) -> JumpcheckError:
    return JumpcheckError(
        f"too large for the derivation: {what} (a bound of jumpcheck.lagrangian.bounds)",
        source=source,
        field=where,
    )


class _Overtime(BaseException):
    """Raised by the timer inside sympy (a BaseException: sympy's ``except Exception`` lets it by)."""


@contextmanager
def deadline(what: str, source: str | None, field: str, seconds: float | None = None) -> Iterator[None]:
    """Run the block within ``seconds`` (default SECONDS) where a timer can interrupt it;
    a JumpcheckError ``{what} takes longer than N s`` otherwise."""
    seconds = SECONDS if seconds is None else seconds
    usable = (
        hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
        and signal.getitimer(signal.ITIMER_REAL)[0] == 0
    )
    if not usable:
        yield
        return
    state = {"armed": True}

    def alarm(signum: int, frame: FrameType | None) -> None:
        if state["armed"]:
            raise _Overtime

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    except _Overtime:
        raise JumpcheckError(
            f"{what} takes longer than {seconds:g} s (a bound of jumpcheck.lagrangian.bounds): "
            "simplify the model",
            source=source,
            field=field,
        ) from None
    finally:
        state["armed"] = False
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


__all__ = [
    "MAX_DEPTH",
    "MAX_NODES",
    "MAX_ORDER",
    "MAX_TERMS",
    "SECONDS",
    "deadline",
    "measure",
]
