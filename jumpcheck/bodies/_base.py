"""What a body is to the rest of jumpcheck, and the state transforms all bodies share.

A *state* is a frozen dataclass of float64 arrays with a leading sample axis
(length N, or 1 to broadcast), made from a validated document. Its fields say,
in their metadata, how they transform:

- ``spatial``: a vector (or a stack of vectors, last axis) in E³, rotated by Q;
- ``role="velocity"``: ``X_t``, shifted by C under a Galilean boost;
- ``role="position"``: ``X``, shifted by C t when the sample times are known.

Sides are nested dataclasses (``plus``, ``minus``); a side may be ``None``-valued
where a reservoir does not define a field.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from typing import Any, ClassVar

import numpy as np

from ..kernels._jump import Jump
from ..kernels.supplies import dissipation, energy
from ..models._spec import Block


def spatial(role: str | None = None, default: Any = dataclasses.MISSING) -> Any:
    """A dataclass field holding vectors in E³ (rotated; boosted per ``role``)."""
    return dataclasses.field(default=default, metadata={"spatial": True, "role": role})


def _map(obj: Any, fn: Callable[[dataclasses.Field, np.ndarray], np.ndarray]) -> Any:
    changes = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            changes[f.name] = fn(f, value)
        elif dataclasses.is_dataclass(value):
            changes[f.name] = _map(value, fn)
    return dataclasses.replace(obj, **changes)


def _arrays(obj: Any) -> Iterator[tuple[dataclasses.Field, np.ndarray]]:
    """Every (field, array) of a state, its sides included."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            yield f, value
        elif dataclasses.is_dataclass(value):
            yield from _arrays(value)


def rows(a: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Samples ``start:stop`` of an array; a broadcast (length-1) array stays as it is."""
    return a[start:stop] if a.shape[0] > 1 else a


def select_rows(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The samples ``index`` of an array; a broadcast (length-1) array stays as it is."""
    return a[index] if a.shape[0] > 1 else a


def select(state: Any, index: np.ndarray) -> Any:
    """The samples ``index`` (an integer array) of a state, column-major."""
    return _map(state, lambda f, a: np.asfortranarray(select_rows(a, index)))


def take(state: Any, start: int, stop: int) -> Any:
    """The samples ``start:stop`` of a state, column-major.

    Kernels broadcast scalars over vectors (``sigma[:, None] * X_s``) and dot
    rows; with the sample axis contiguous for each component (Fortran order)
    numpy runs these about three times faster than on row-major (N, 3) arrays,
    and the results stay column-major.
    """
    return _map(state, lambda f, a: np.asfortranarray(rows(a, start, stop)))


def release(state: Any, stop: int) -> None:
    """Let the memory-mapped arrays of a state drop their rows before ``stop``."""
    from .._memory import release as release_rows

    for _, a in _arrays(state):
        release_rows(a, stop)


def rotate(state: Any, Q: np.ndarray) -> Any:
    """Every spatial vector ``v -> Q v``."""
    return _map(state, lambda f, a: np.asfortranarray(a @ Q.T) if f.metadata.get("spatial") else a)


def velocities(state: Any) -> list[np.ndarray]:
    """Every velocity-role array (``X_t`` of each side) of a state."""
    return [a for f, a in _arrays(state) if f.metadata.get("role") == "velocity"]


def boost(state: Any, C: np.ndarray, t: np.ndarray | None) -> Any:
    """Galilean boost ``X -> X + C t``, ``X_t -> X_t + C`` (other fields unchanged)."""

    def shift(f: dataclasses.Field, a: np.ndarray) -> np.ndarray:
        role = f.metadata.get("role")
        if role == "velocity":
            return a + C
        if role == "position" and t is not None:
            return a + t[:, None] * C
        return a

    return _map(state, shift)


@dataclasses.dataclass(frozen=True)
class CheckInfo:
    """A check's identity: its id, the seed equation label(s), and what it asserts."""

    id: str
    equation: str
    formula: str
    description: str


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """What a body computes for a block of samples.

    ``checks`` maps a check id to its residual components (each a Jump whose
    value must vanish) or to the reason the check does not apply. ``P`` and
    ``W`` are the momentum jump and the energy bracket; ``X_t_plus``,
    ``X_t_minus``, ``w`` (the discontinuity's spatial velocity) and ``speed``
    (``|s0_dot|`` or ``|V_n|``) feed the derived supplies. ``extra`` holds
    further body supplies (the elastica's torque ``R``).
    """

    checks: dict[str, list[Jump] | str]
    P: Jump
    W: Jump
    X_t_plus: np.ndarray
    X_t_minus: np.ndarray
    w: np.ndarray
    speed: np.ndarray
    extra: dict[str, Jump] = dataclasses.field(default_factory=dict)
    #: norms the body computed already ("X_t_plus", "X_t_minus"), reused by the supplies
    norms: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)

    def supplies(self) -> dict[str, Jump]:
        """P, E, W, D and the body's extras (e.g. R), per sample (SPEC §3).

        ``F_ext = -P`` is not computed per sample: the report derives it from P.
        """
        out = {
            "P": self.P,
            "E": energy(
                self.P,
                self.W,
                self.X_t_plus,
                self.X_t_minus,
                self.norms.get("X_t_plus"),
                self.norms.get("X_t_minus"),
            ),
            "W": self.W,
            "D": dissipation(self.P, self.W, self.w),
        }
        out.update(self.extra)
        return out


class Body(ABC):
    """A kind of thin body: its document, its checks and how to evaluate them."""

    name: ClassVar[str]
    #: the seed paper's section for this body
    section: ClassVar[str]
    #: the checks this body reports, in report order (supply checks included)
    checks: ClassVar[tuple[CheckInfo, ...]]
    #: supply check id -> supply name
    supply_checks: ClassVar[dict[str, str]] = {"momentum": "P", "energy": "E"}
    #: what the speed in G = E / speed is
    speed_name: ClassVar[str] = "|s0_dot|"
    #: the format of this body's jump-state document (see jumpcheck.models)
    document: ClassVar[Block]

    @classmethod
    @abstractmethod
    def state(cls, document: Any) -> Any:
        """The state dataclass of a validated document."""

    @classmethod
    @abstractmethod
    def evaluate(cls, state: Any, *, checks: bool = True) -> Evaluation:
        """Residuals and brackets for every sample of ``state`` (``checks=False``: supplies only)."""

    @staticmethod
    def times(state: Any) -> np.ndarray | None:
        """Sample times, when the document gave them (used by boosts of X)."""
        return getattr(state, "t", None)

    @staticmethod
    def line_element(state: Any) -> tuple[np.ndarray, np.ndarray] | None:
        """``(l, dS/dl)`` per sample when the samples lie along a line (a sheet's
        discontinuity), else None. The engine then integrates P and E along it."""
        return None

    @classmethod
    def info(cls, check_id: str) -> CheckInfo:
        return next(c for c in cls.checks if c.id == check_id)
