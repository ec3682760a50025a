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
import functools
import inspect
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from typing import Any, ClassVar, TypeVar

import numpy as np

from ..errors import JumpcheckError
from ..formats._spec import Block
from ..kernels._jump import Jump, Term, jump
from ..kernels.supplies import AGENTS, Kinematics, derive, supply_scales
from ..quantities import STANDARD, CheckInfo, SupplyInfo

#: a transform of a state's arrays: (field, array) -> the transformed array
Transform = Callable[[dataclasses.Field[Any], np.ndarray], np.ndarray]
#: what a side kernel returns: a Term, or a Jump or list of Jumps for kernels that take both sides
_Out = TypeVar("_Out")
_Side = TypeVar("_Side")


def sides(
    document: Any,
    mu: np.ndarray,
    side: Callable[[Any, np.ndarray], _Side],
    void: Callable[[_Side, bool], _Side],
) -> tuple[_Side, _Side]:
    """The plus and minus sides of a document: each built by ``side(document_side, mu)``, but a
    void one (docs/reference/spec.md §2.1), which ``void(material_side, driven)`` builds from the
    other (a validated document has at most one)."""
    plus, minus = (None if s.void else side(s, mu) for s in (document.plus, document.minus))
    if plus is None:
        assert minus is not None, "a validated document has at most one void side"
        plus = void(minus, document.plus.driven)
    if minus is None:
        minus = void(plus, document.minus.driven)
    return plus, minus


def spatial(role: str | None = None, default: Any = dataclasses.MISSING) -> Any:
    """A dataclass field holding vectors in E³ (rotated; boosted per ``role``)."""
    return dataclasses.field(default=default, metadata={"spatial": True, "role": role})


@functools.lru_cache(maxsize=256)  # a model's states are classes made at run time
def _fields(cls: type) -> tuple[dataclasses.Field[Any], ...]:
    """A state class's fields (the same for every instance: looked up once per class)."""
    return dataclasses.fields(cls)


def _is_state(value: Any) -> bool:
    return hasattr(type(value), "__dataclass_fields__")  # dataclasses.is_dataclass of an instance


@functools.lru_cache(maxsize=256)
def _plain_init(cls: type) -> bool:
    """Whether ``dataclasses.replace`` on ``cls`` only sets the fields it is given: every field
    is an init field, nothing runs after ``__init__`` and nothing is cached on the instance
    (states are frozen records of arrays)."""
    cached = any(isinstance(v, functools.cached_property) for c in cls.__mro__ for v in vars(c).values())
    return (
        not hasattr(cls, "__post_init__")
        and not hasattr(cls, "__slots__")
        and not cached
        and all(f.init for f in dataclasses.fields(cls))
    )


def _replace(obj: Any, changes: dict[str, Any]) -> Any:
    """``dataclasses.replace(obj, **changes)``, without its keyword call of ``__init__`` where that
    would only set the fields (a state is replaced for every chunk and every transformed copy)."""
    if not changes:
        return obj
    if not _plain_init(type(obj)):  # type: ignore[arg-type]  # classes are Hashable; mypy misses it
        return dataclasses.replace(obj, **changes)
    new = object.__new__(type(obj))
    new.__dict__.update(obj.__dict__)
    new.__dict__.update(changes)
    return new


def _map(obj: Any, fn: Callable[[dataclasses.Field[Any], np.ndarray], np.ndarray]) -> Any:
    changes: dict[str, Any] = {}
    for f in _fields(type(obj)):  # type: ignore[arg-type]  # classes are Hashable; mypy misses it
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            changes[f.name] = fn(f, value)
        elif _is_state(value):
            changes[f.name] = _map(value, fn)
    return _replace(obj, changes)


def _arrays(obj: Any) -> Iterator[tuple[dataclasses.Field[Any], np.ndarray]]:
    """Every (field, array) of a state, its sides included."""
    for f in _fields(type(obj)):  # type: ignore[arg-type]  # classes are Hashable; mypy misses it
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            yield f, value
        elif _is_state(value):
            yield from _arrays(value)


def rows(a: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Samples ``start:stop`` of an array; a broadcast (length-1) array stays as it is."""
    return a[start:stop] if a.shape[0] > 1 else a


def select_rows(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The samples ``index`` of an array; a broadcast (length-1) array stays as it is."""
    return a[index] if a.shape[0] > 1 else a


def select(state: Any, index: np.ndarray) -> Any:
    """The samples ``index`` (an integer array) of a state, column-major (gathered straight into
    that layout: the transpose of a column-major array is row-major, and ``take`` along its last
    axis writes a row-major result, whose transpose is column-major again)."""
    return _map(state, lambda f, a: np.take(a.T, index, axis=-1).T if a.shape[0] > 1 else a)


def take(state: Any, start: int, stop: int) -> Any:
    """The samples ``start:stop`` of a state, column-major.

    Kernels broadcast scalars over vectors (``sigma[:, None] * X_s``) and dot
    rows; with the sample axis contiguous for each component (Fortran order)
    numpy runs these about three times faster than on row-major (N, 3) arrays,
    and the results stay column-major.
    """
    return _map(state, lambda f, a: np.asfortranarray(rows(a, start, stop)))


def stack(states: list[Any], m: int) -> Any:
    """The states (each of ``m`` samples, or broadcast) one after the other: ``len(states) * m``
    samples, column-major, so that one evaluation serves several transformed copies of a chunk.

    An array that is the same broadcast (length-1) array in every copy stays broadcast; any
    other is laid out as ``len(states)`` blocks of ``m`` rows. Every kernel works row by row, so
    the rows of each block are the rows of that copy's own evaluation.
    """

    def merge(objs: list[Any]) -> Any:
        changes: dict[str, Any] = {}
        for f in _fields(type(objs[0])):  # type: ignore[arg-type]  # classes are Hashable; mypy misses it
            values = [getattr(o, f.name) for o in objs]
            first = values[0]
            if isinstance(first, np.ndarray):
                if first.shape[0] == 1 and all(v is first for v in values):
                    continue
                out = np.empty((len(values) * m, *first.shape[1:]), order="F")
                for k, v in enumerate(values):
                    out[k * m : (k + 1) * m] = v
                changes[f.name] = out
            elif _is_state(first):
                changes[f.name] = merge(values)
        return _replace(objs[0], changes)

    return merge(states)


def layout(state: Any, n: int) -> tuple[Any, ...] | None:
    """What a state of ``n`` samples must share with another to be evaluated with it in one
    stacked evaluation (:func:`concatenate`): which fields it has, their shapes beyond the sample
    axis, every field that is not an array, and the value of each broadcast (length-1) array,
    which stays broadcast as it is in the state's own evaluation. None when an array has
    neither ``n`` rows nor one."""
    out: list[Any] = []
    for name, value in vars(state).items():  # a dataclass's fields, in their order
        if isinstance(value, np.ndarray):
            rows_ = value.shape[0]
            if rows_ == n:
                out.append((name, value.shape[1:], value.dtype.str))
            elif rows_ == 1:
                out.append((name, value.shape, value.dtype.str, value.tobytes()))
            else:
                return None
        elif _is_state(value):
            inner = layout(value, n)
            if inner is None:
                return None
            out.append((name, inner))
        else:
            out.append((name, value))
    return tuple(out)


def concatenate(states: list[Any], n: int) -> Any:
    """States of ``n`` samples each and one :func:`layout`, one after the other: ``len(states) * n``
    samples, column-major; the broadcast arrays (the same in every state) stay broadcast. Every
    kernel of a :attr:`Body.stackable` body works row by row, so the rows of each block are those
    of that state's own evaluation."""
    first = states[0]
    changes: dict[str, Any] = {}
    for f in _fields(type(first)):  # type: ignore[arg-type]  # classes are Hashable; mypy misses it
        value = getattr(first, f.name)
        if isinstance(value, np.ndarray):
            if value.shape[0] == n:
                changes[f.name] = np.asfortranarray(np.concatenate([getattr(s, f.name) for s in states]))
        elif _is_state(value):
            changes[f.name] = concatenate([getattr(s, f.name) for s in states], n)
    return _replace(first, changes)


def stack_transformed(state: Any, transforms: list[Transform], m: int) -> Any:
    """``stack([_map(state, fn) for fn in transforms], m)`` in one walk over the state's fields,
    with no copy of the state made for each transform (a chunk's boosts and rotation)."""
    changes = {}
    for f in _fields(type(state)):  # type: ignore[arg-type]  # classes are Hashable; mypy misses it
        a = getattr(state, f.name)
        if isinstance(a, np.ndarray):
            values = [fn(f, a) for fn in transforms]
            first = values[0]
            if first.shape[0] == 1 and all(v is first for v in values):
                if first is not a:
                    changes[f.name] = first
                continue
            out = np.empty((len(values) * m, *first.shape[1:]), order="F")
            for k, v in enumerate(values):
                out[k * m : (k + 1) * m] = v
            changes[f.name] = out
        elif _is_state(a):
            changes[f.name] = stack_transformed(a, transforms, m)
    return _replace(state, changes)


def transformed(state: Any, fn: Transform) -> Any:
    """The state with ``fn`` applied to each array (its sides' included)."""
    return _map(state, fn)


def block(a: np.ndarray, k: int, m: int) -> np.ndarray:
    """Rows ``k m : (k + 1) m`` of a stacked array (:func:`stack`); a broadcast array as it is."""
    return a[k * m : (k + 1) * m] if a.shape[0] > 1 else a


def n_rows(state: Any) -> int:
    """The rows of a state: its longest array's (a broadcast array has one)."""
    return max(a.shape[0] for _, a in _arrays(state))


def sample_coordinate(document: Any, body: type[Body] | None = None) -> tuple[str, np.ndarray] | None:
    """The samples' coordinate: l along a sheet's line (its samples lie along it), else t, from
    the document's block that describes the discontinuity (``body.discontinuity``: ``jump``; a
    tip's ``tip``; ``jump`` without a body). None when the document has neither."""
    block = getattr(document, body.discontinuity if body is not None else "jump", None)
    for key in ("l", "t"):
        value = getattr(block, key, None)
        if value is not None:
            return key, value
    return None


def turning(Q: np.ndarray) -> Transform:
    """The transform of a state's arrays under the rotation ``Q`` (:func:`rotate`)."""

    def turn(f: dataclasses.Field[Any], a: np.ndarray) -> np.ndarray:
        if not f.metadata.get("spatial"):
            return a
        # (Q a^T)^T of a column-major (n, 3) array is column-major with no copy
        return (Q @ a.T).T if a.ndim == 2 else np.asfortranarray(a @ Q.T)

    return turn


def rotate(state: Any, Q: np.ndarray) -> Any:
    """Every spatial vector ``v -> Q v``."""
    return _map(state, turning(Q))


def velocities(state: Any) -> list[np.ndarray]:
    """Every velocity-role array (``X_t`` of each side) of a state."""
    return [a for f, a in _arrays(state) if f.metadata.get("role") == "velocity"]


def boosting(C: np.ndarray, t: np.ndarray | None) -> Transform:
    """The transform of a state's arrays under the Galilean boost ``C`` (:func:`boost`), ``t``
    the samples' times (None: unknown)."""

    def shift(f: dataclasses.Field[Any], a: np.ndarray) -> np.ndarray:
        role = f.metadata.get("role")
        if role == "velocity":
            return a + C
        if role == "position" and t is not None:
            # a stack of positions per sample (a tip's arms, N×A×3) moves with the sample's time
            return a + t.reshape(-1, *([1] * (a.ndim - 1))) * C
        return a

    return shift


def boost(state: Any, C: np.ndarray, t: np.ndarray | None) -> Any:
    """Galilean boost ``X -> X + C t``, ``X_t -> X_t + C`` (other fields unchanged)."""
    return _map(state, boosting(C, t))


def agent_velocity(document: Any) -> np.ndarray | None:
    """The agent's velocity when the document's ``jump.agent`` gives one (else None: a name)."""
    agent = getattr(document.jump, "agent", None)
    return agent if isinstance(agent, np.ndarray) else None


@functools.cache
def _keywords(kernel: Callable[..., Any]) -> tuple[str, ...]:
    return tuple(inspect.signature(kernel).parameters)


def apply(kernel: Callable[..., _Out], side: Any, **shared: Any) -> _Out:
    """A side kernel on one side: each keyword it takes is ``shared[name]`` if given, else the
    side's attribute of that name (attributes the side lacks or holds as None are left to
    the kernel's defaults)."""
    arguments: dict[str, Any] = {}
    for name in _keywords(kernel):
        value = shared[name] if name in shared else getattr(side, name, None)
        if value is not None:
            arguments[name] = value
    return kernel(**arguments)


def bracket(kernel: Callable[..., Term], plus: Any, minus: Any, **shared: Any) -> Jump:
    """``[[kernel]]``: the side kernel on the plus side minus the same on the minus side."""
    return jump(apply(kernel, plus, **shared), apply(kernel, minus, **shared))


@dataclasses.dataclass(frozen=True)
class Partial:
    """A check that applies at some samples only: its residual components (zero where it does
    not apply), where it applies, and why it is n/a when it applies at no sample of a case."""

    components: list[Jump]
    applies: np.ndarray
    reason: str

    @classmethod
    def where(cls, applies: np.ndarray, components: list[Jump], reason: str) -> Partial:
        """The components with their residuals set to zero where ``applies`` is false."""
        masked: list[Jump] = []
        for c in components:
            keep = np.broadcast_to(applies, c.value.shape[:1]).reshape(-1, *([1] * (c.value.ndim - 1)))
            masked.append(Jump(np.where(keep, c.value, 0.0), c.scale))
        return cls(masked, np.asarray(applies), reason)


#: what a body gives for one check: residual components, the reason it does not apply, or both
CheckResult = list[Jump] | str | Partial


def components(result: list[Jump] | Partial) -> list[Jump]:
    """The residual components of a check result that applies (at some samples)."""
    return result.components if isinstance(result, Partial) else result


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """What a body computes for a block of samples.

    ``checks`` maps a check id to its residual components (each a Jump whose
    value must vanish), to the reason the check does not apply, or to a
    :class:`Partial` check;
    ``brackets`` holds the body's supplies by name (at least ``P``, the
    momentum jump, and ``W``, the energy bracket); ``kinematics`` the
    velocities that the derived supplies need; ``physical`` the Galilean-invariant scales of
    ``P`` and ``E`` (:func:`jumpcheck.kernels.supplies.physical_scales`, docs/reference/spec.md §9), and of
    any other bracket whose terms' sizes are invariant already (the elastica's ``R``), when the body
    knows them.
    """

    checks: dict[str, CheckResult]
    brackets: dict[str, Jump]
    kinematics: Kinematics
    physical: dict[str, np.ndarray] | None = None

    def supplies(self, agent: str = "mean") -> dict[str, Jump]:
        """The brackets and the supplies derived from them with ``agent``
        (:func:`jumpcheck.kernels.supplies.derive`); an agent this body has not (a sheet tip's
        ``tip``, say) is a JumpcheckError located at ``agent``."""
        if agent not in AGENTS or (agent == "velocity" and self.kinematics.V_agent is None):
            raise JumpcheckError(
                f"{agent!r} is not an agent of this body (plus, minus, mean, discontinuity or a "
                "velocity; tip, arm:NAME and contour-mean are a sheet tip's)",
                field="agent",
            )
        return derive(self.brackets, self.kinematics, agent)

    def scales(self, agent: str = "mean") -> dict[str, np.ndarray] | None:
        """The physical scale of every supply with ``agent`` (None when the body has none:
        a declared supply is then compared on the scale of its terms, docs/reference/spec.md §5)."""
        if self.physical is None:
            return None
        return supply_scales(self.physical, self.kinematics, agent)


class Body(ABC):
    """A kind of thin body: its document, its tables of checks and supplies, and how to evaluate them.

    ``checks`` and ``supplies`` are the body's rows (:mod:`jumpcheck.quantities`),
    in report order; every other module reads them. A supply check (one named
    by a supply's ``check``) is computed by the engine from the supplies; the
    others come from :meth:`evaluate`.
    """

    name: ClassVar[str]
    #: the seed paper's section for this body
    section: ClassVar[str]
    #: the checks this body reports, in report order (supply checks included)
    checks: ClassVar[tuple[CheckInfo, ...]]
    #: the supplies this body reports, in report order
    supplies: ClassVar[tuple[SupplyInfo, ...]] = STANDARD
    #: the format of this body's jump-state document (see jumpcheck.formats)
    document: ClassVar[Block]
    #: the document's block that describes the discontinuity (its agent, passive, t, l)
    discontinuity: ClassVar[str] = "jump"
    #: whether :meth:`evaluate` works row by row and decides nothing from the samples' values
    #: (no branch on ``.all()`` or ``.any()`` of them): then small documents of one layout are
    #: evaluated together, their samples stacked (:func:`concatenate`), and each gets exactly
    #: the rows of its own evaluation
    stackable: ClassVar[bool] = False

    @classmethod
    @abstractmethod
    def state(cls, document: Any) -> Any:
        """The state dataclass of a validated document."""

    @classmethod
    @abstractmethod
    def evaluate(cls, state: Any, *, checks: bool = True) -> Evaluation:
        """Residuals, brackets and kinematics for every sample of ``state``
        (``checks=False``: brackets and kinematics only)."""

    @staticmethod
    def reservoir(state: Any) -> str | None:
        """The side (``plus``, ``minus``) that is a reservoir at rest, if any: the default agent."""
        return None

    #: the seed labels of the supply checks at a free or driven end (a void side), by check id
    boundary_equations: ClassVar[dict[str, str]] = {}

    @staticmethod
    def void(state: Any) -> str | None:
        """The side (``plus``, ``minus``) that is void, if any: nothing beyond a free or driven end
        (docs/reference/spec.md §2.1). Its brackets are then the material side's alone."""
        return None

    @staticmethod
    def free_end(state: Any) -> dict[str, np.ndarray]:
        """The supplies that vanish at a free (not driven) end, as declarations: its boundary
        conditions (empty when no side is void or the end is driven)."""
        return {}

    @classmethod
    def default_agent(cls, state: Any) -> str:
        """The agent when neither the document nor the options name one: the reservoir side,
        else the mean material velocity (docs/reference/spec.md §3)."""
        return cls.reservoir(state) or "mean"

    @staticmethod
    def notes(state: Any) -> dict[str, str]:
        """Warnings about a case, by the id of the check whose verdict they qualify (shown as its
        reason): what the data do not break but a reader of that verdict should know."""
        return {}

    @staticmethod
    def point_limits(state: Any) -> tuple[dict[str, str], dict[str, Any] | None]:
        """Checks whose quantity has no limit at the discontinuity for this case, by id with the
        reason (reported n/a, neither pass nor fail), and the report's entries on it (a sheet
        tip's ``arms``; None: the body reports none)."""
        return {}, None

    @staticmethod
    def spreads(document: Any) -> bool:
        """Whether the body measures the uncertainty of a measured document itself, from data the
        document gives redundantly (a sheet tip's contours at several radii), rather than from the
        ``uncertainty`` blocks of its fields (docs/reference/spec.md §9). Then :meth:`spread` gives it."""
        return False

    @classmethod
    def spread(
        cls, state: Any, m: int, agent: str
    ) -> tuple[dict[str, list[np.ndarray]], dict[str, np.ndarray]]:
        """The uncertainty of a chunk of ``m`` samples (when :meth:`spreads`): per check, a radius
        per residual component; per supply, δ per component (A and G with ``agent``). A body
        whose documents give nothing redundant measures none: no radius and no δ."""
        return {}, {}

    #: whether the body has ``change_coordinates(state, L)``, its state in material coordinates
    #: ``λ' = L λ`` (then the ``coordinates`` invariance runs: the sheet tip's, TIPS §4)
    has_coordinates: ClassVar[bool] = False

    @staticmethod
    def times(state: Any) -> np.ndarray | None:
        """Sample times, when the document gave them (used by boosts of X)."""
        return getattr(state, "t", None)

    @staticmethod
    def line_element(state: Any) -> tuple[np.ndarray, np.ndarray] | None:
        """``(l, dS/dl)`` per sample when the samples lie along a line (a sheet's
        discontinuity), else None. The engine then integrates P and E along it."""
        return None
