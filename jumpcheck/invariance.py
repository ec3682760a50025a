"""Galilean and rotation invariance of the inferred supplies (docs/reference/spec.md §4), for any body.

Each chunk of a case is evaluated again under boosts ``X -> X + C t``,
``X_t -> X_t + C`` and under a proper rotation Q. What each supply must do
is read from the body's supply table: the invariant ones (P, E, D, and R of
an elastica) must not change under a boost and the shifted one (W) must
change by exactly ``P·C``; under Q vectors rotate and scalars stay. The
comparison uses the tolerances of docs/reference/spec.md §5 with the
scales of both evaluations (check ids ``galilean`` and ``rotation``).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from ._memory import release
from .bodies._base import (
    Transform,
    block,
    boosting,
    rotate,
    select,
    select_rows,
    stack,
    stack_transformed,
    transformed,
    turning,
    velocities,
)
from .kernels._jump import Jump, dot, magnitude, norm
from .quantities import Boost, shared_first

if TYPE_CHECKING:
    from .bodies import Body
    from .report import InvarianceVerdict
    from .tolerances import Tolerances

#: a chunk's supplies by name
Supplies: TypeAlias = dict[str, Jump]


def rotation_about(axis: Any, angle: float) -> np.ndarray:
    """The proper rotation by ``angle`` about ``axis`` (Rodrigues' formula)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    Q: np.ndarray = np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)
    return Q


#: the rotation of the invariance check: fixed, so reports are reproducible; about an
#: axis along no coordinate direction, by an angle that is no simple fraction of a turn
DEFAULT_ROTATION = rotation_about((1.0, 2.0, 3.0), 1.1)


def proper_rotation(seed: int) -> np.ndarray:
    """A random proper rotation (det = +1), the same for the same seed."""
    rng = np.random.default_rng(seed)
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    out: np.ndarray = q
    return out


def velocity_scale(state: Any, chunk: int = 1 << 16) -> float:
    """The largest material speed |X_t| of a state, over all samples (1 if all are at rest).

    Scanned ``chunk`` rows at a time, so that memory-mapped records stay out of memory.
    """
    return speed_of(largest_speed_squared(state, chunk))


def speed_of(v2: float) -> float:
    """The velocity scale from the largest |X_t|² (1 if all are at rest)."""
    v = float(np.sqrt(v2))
    return v if v > 0 else 1.0


def largest_speed_squared(state: Any, chunk: int = 1 << 16) -> float:
    """The largest |X_t|² of a state (the parts of a record: their maximum is the record's)."""
    v2 = 0.0
    for a in velocities(state):
        if a.ndim > 2:  # velocities at several points per sample (a tip's contours and arms)
            a = a.reshape(-1, a.shape[-1])
        for start in range(0, a.shape[0], chunk):
            # the largest |X_t|² (one square root at the end: it is monotonic, so max |X_t| exactly)
            v2 = max(v2, float(squares(a[start : start + chunk]).max()))
            release(a, start + chunk)
    return v2


def squares(v: np.ndarray) -> np.ndarray:
    """``v·v`` per row of a row-major (n, k) array, summed a column at a time: twice as fast as a
    row-wise dot product on this layout, and the same sums, bit for bit, as the kernels' dot
    products on their column-major chunks."""
    out: np.ndarray = v[:, 0] * v[:, 0]
    for j in range(1, v.shape[1]):
        out += v[:, j] * v[:, j]
    return out


def default_boosts(
    state: Any, extra: Iterable[Any], chunk: int = 1 << 16, v: float | None = None
) -> list[np.ndarray]:
    """Three orthogonal boosts of the case's velocity scale (``v``, else the state's), then the
    user's."""
    v = velocity_scale(state, chunk) if v is None else v
    return [v * e for e in np.eye(3)] + [np.asarray(c, dtype=float) for c in extra]


def _fmt(x: float) -> str:
    return f"{x:.3g}"


class _Comparison:
    def __init__(self, tolerances: Tolerances, check_id: str, names: tuple[str, ...]) -> None:
        self.rtol, self.atol = tolerances.for_check(check_id)
        self.max_change = {k: 0.0 for k in names}
        self.worst = {k: 0.0 for k in names}

    def compare(self, name: str, change: np.ndarray, scale: np.ndarray) -> None:
        bound = self.atol + self.rtol * scale
        ratio = change / bound
        worst = ratio.max()
        if np.isfinite(worst) and bound.min() > 0 and np.isfinite(bound.max()):
            # every bound positive and finite (the usual case): the same maxima with fewer passes
            self.max_change[name] = max(self.max_change[name], float(change.max()))
            self.worst[name] = max(self.worst[name], float(worst))
            return
        ratio = np.divide(change, bound, out=np.where(change > 0, np.inf, 0.0), where=bound > 0)
        # a change that overflowed float64 is not invariance
        ratio = np.where(np.isfinite(change) & np.isfinite(bound), ratio, np.inf)
        change = np.where(np.isfinite(change), change, np.inf)
        self.max_change[name] = max(self.max_change[name], float(change.max()))
        self.worst[name] = max(self.worst[name], float(ratio.max()))

    @property
    def passed(self) -> bool:
        return all(r <= 1.0 for r in self.worst.values())

    def failing(self) -> list[str]:
        return [k for k, r in self.worst.items() if r > 1.0]


@functools.lru_cache(maxsize=64)  # bodies derived from models are classes made at run time
def _galilean_names(body: type[Body]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The supplies a boost leaves unchanged, and those it shifts by P·C (once per body)."""
    rows = shared_first(body.supplies)
    invariant = tuple(s.name for s in rows if s.boost == Boost.INVARIANT)
    return invariant, tuple(s.name for s in rows if s.boost == Boost.SHIFT)


@functools.lru_cache(maxsize=64)
def _rotation_names(body: type[Body]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The vector and the scalar supplies a rotation is compared on (once per body)."""
    compared = [s for s in shared_first(body.supplies) if s.boost != Boost.FOLLOWS]
    vectors = tuple(s.name for s in compared if s.kind == "vector")
    return vectors, tuple(s.name for s in compared if s.kind == "scalar")


class Galilean(_Comparison):
    """Accumulates the changes of the supplies under each boost over the chunks."""

    def __init__(
        self, body: type[Body], boosts: list[np.ndarray], tolerances: Tolerances, agent: str = "mean"
    ) -> None:
        self.body, self.boosts, self.agent = body, boosts, agent
        self.n_samples = 0
        self.invariant, self.shifted = _galilean_names(body)
        super().__init__(tolerances, "galilean", (*self.invariant, *self.shifted))

    def add(self, chunk: Any, sup: Supplies, m: int, picked: np.ndarray | None = None) -> None:
        """Compare the supplies of a chunk of ``m`` samples with those of its boosts, at the
        samples ``picked`` (positions within the chunk; None: every sample)."""
        if picked is not None and picked.size == 0:
            return
        chunk, sup = subsample(chunk, sup, picked, m)
        m = m if picked is None else picked.size
        boosted = evaluate_transformed(self.body, chunk, self.transforms(chunk), m, self.agent)
        self.compare_copies(sup, boosted, m)

    def transforms(self, state: Any) -> list[Transform]:
        """The transform of the state's arrays under each boost."""
        t = self.body.times(state)
        return [boosting(C, t) for C in self.boosts]

    def copies(self, state: Any) -> list[Any]:
        """The state under each boost."""
        return [transformed(state, fn) for fn in self.transforms(state)]

    def compare_copies(self, sup: Supplies, boosted: list[Supplies], m: int) -> None:
        """Compare the supplies ``sup`` of ``m`` samples with those of each boosted copy (in the
        boosts' order)."""
        self.n_samples += m
        P = sup["P"].value
        P_size = norm(P)  # once for every boost
        for C, b_sup in zip(self.boosts, boosted, strict=True):
            for name in self.invariant:
                a, b = sup[name], b_sup[name]
                self.compare(name, magnitude(b.value - a.value), a.scale + b.scale)
            for name in self.shifted:
                a, b = sup[name], b_sup[name]
                shift = b.value - a.value - dot(P, C)
                self.compare(name, np.abs(shift), a.scale + b.scale + P_size * norm(C))

    def verdict(self, mass_failed: str | bool | None) -> InvarianceVerdict:
        """The verdict; ``mass_failed`` names the failed mass check (``mass``, ``tip_mass``), if any."""
        from .report import InvarianceVerdict

        reason = None
        bad = self.failing()
        if bad:
            parts = [f"{k} changes by up to {_fmt(self.max_change[k])}" for k in bad if k in self.invariant]
            parts += [
                f"{k} misses its shift P·C by up to {_fmt(self.max_change[k])}"
                for k in bad
                if k in self.shifted
            ]
            reason = "; ".join(parts) + " under a boost"
            if mass_failed:
                check = mass_failed if isinstance(mass_failed, str) else "mass"
                where = "at the tip" if check == "tip_mass" else "across the jump"
                reason += f" (mass is not conserved {where}: see check '{check}')"
        return InvarianceVerdict(
            kind="galilean",
            passed=not bad,
            max_change={k: self.max_change[k] for k in self.invariant},
            boosts=[c.tolist() for c in self.boosts],
            W_shift_error=max((self.max_change[k] for k in self.shifted), default=0.0),
            reason=reason,
            n_samples=self.n_samples,
        )


#: on long records the rotation is evaluated on one block of BLOCK samples in every STRIDE
ROTATION_BLOCK, ROTATION_STRIDE = 1024, 8


def fixed_blocks(start: int, n: int) -> np.ndarray:
    """The positions, within samples ``start:start + n``, of the samples of every
    ROTATION_STRIDE-th block of ROTATION_BLOCK (by global index: the same whatever the chunking)."""
    first = start // ROTATION_BLOCK
    last = (start + n - 1) // ROTATION_BLOCK if n else first - 1
    blocks = range(-(-first // ROTATION_STRIDE) * ROTATION_STRIDE, last + 1, ROTATION_STRIDE)
    if not blocks:
        return np.zeros(0, dtype=np.intp)
    stop = start + n
    spans = [np.arange(max(start, b * ROTATION_BLOCK), min(stop, (b + 1) * ROTATION_BLOCK)) for b in blocks]
    return np.concatenate(spans) - start


def subsample(state: Any, sup: Supplies, picked: np.ndarray | None, m: int) -> tuple[Any, Supplies]:
    """The samples ``picked`` of a chunk of ``m`` samples: its state (column-major) and its
    supplies; the chunk as it is when ``picked`` is None or every sample."""
    if picked is None or picked.size == m:
        return state, sup
    return select(state, picked), {k: Jump(*(select_rows(a, picked) for a in q)) for k, q in sup.items()}


def evaluate_transformed(
    body: type[Body], state: Any, transforms: list[Transform], m: int, agent: str
) -> list[Supplies]:
    """:func:`evaluate_copies` of the copies of ``state`` that ``transforms`` make, stacked
    straight from the state (:func:`~jumpcheck.bodies._base.stack_transformed`)."""
    if len(transforms) == 1:
        return [body.evaluate(transformed(state, transforms[0]), checks=False).supplies(agent)]
    sup = body.evaluate(stack_transformed(state, transforms, m), checks=False).supplies(agent)
    parts = range(len(transforms))
    return [{k: Jump(block(q.value, i, m), block(q.scale, i, m)) for k, q in sup.items()} for i in parts]


def evaluate_copies(body: type[Body], copies: list[Any], m: int, agent: str) -> list[Supplies]:
    """The supplies of each of several transformed copies of ``m`` samples, from one evaluation
    of the copies stacked (:func:`~jumpcheck.bodies._base.stack`): numpy's cost per call is
    paid once for all of them."""
    if len(copies) == 1:
        return [body.evaluate(copies[0], checks=False).supplies(agent)]
    sup = body.evaluate(stack(copies, m), checks=False).supplies(agent)
    parts = range(len(copies))
    return [{k: Jump(block(q.value, i, m), block(q.scale, i, m)) for k, q in sup.items()} for i in parts]


class Rotation(_Comparison):
    """Accumulates the changes of the supplies under one proper rotation.

    Every formula is built from dot products and linear combinations of the
    vectors, so only an implementation error (never the data) can break this;
    on long records it is evaluated on the samples of every ROTATION_STRIDE-th
    block of ROTATION_BLOCK samples (fixed blocks, so the verdict does not depend
    on the chunking), and the verdict says on how many samples.
    """

    def __init__(
        self, body: type[Body], tolerances: Tolerances, Q: np.ndarray | None = None, agent: str = "mean"
    ) -> None:
        self.body, self.agent = body, agent
        self.Q = DEFAULT_ROTATION if Q is None else Q
        self.n_samples = 0
        self.vectors, self.scalars = _rotation_names(body)
        super().__init__(tolerances, "rotation", (*self.vectors, *self.scalars))

    def add(self, chunk: Any, sup: Supplies, start: int, n: int) -> None:
        """Compare the supplies of the chunk's samples in the fixed blocks (:func:`fixed_blocks`)
        with those of the rotated state."""
        picked = fixed_blocks(start, n)
        if picked.size == 0:
            return
        part, sup = subsample(chunk, sup, picked, n)
        rotated = evaluate_transformed(self.body, part, self.transforms(), picked.size, self.agent)
        self.compare_copies(sup, rotated, picked.size)

    def transforms(self) -> list[Transform]:
        """The transform of a state's arrays under Q."""
        return [turning(self.Q)]

    def copies(self, state: Any) -> list[Any]:
        """The state rotated by Q."""
        return [rotate(state, self.Q)]

    def compare_copies(self, sup: Supplies, copies: list[Supplies], m: int) -> None:
        """Compare the supplies ``sup`` of ``m`` samples with those of the rotated copy."""
        (rotated,) = copies
        self.n_samples += m
        for name in self.vectors:
            a, b = sup[name], rotated[name]
            self.compare(name, norm(b.value - a.value @ self.Q.T), a.scale + b.scale)
        for name in self.scalars:
            a, b = sup[name], rotated[name]
            self.compare(name, np.abs(b.value - a.value), a.scale + b.scale)

    def verdict(self) -> InvarianceVerdict:
        from .report import InvarianceVerdict

        bad = self.failing()
        reason = None
        if bad:
            reason = "; ".join(f"{k} changes by up to {_fmt(self.max_change[k])}" for k in bad)
            reason += " under a rotation"
        return InvarianceVerdict(
            kind="rotation",
            passed=not bad,
            max_change=dict(self.max_change),
            rotation=self.Q.tolist(),
            reason=reason,
            n_samples=self.n_samples,
        )


#: the linear change of material coordinates of the coordinate check: sheared and stretched, fixed
DEFAULT_COORDINATES = np.array([[1.3, 0.4], [-0.2, 0.9]])


class Coordinates(_Comparison):
    """Accumulates the changes of the supplies under a linear change of material coordinates
    ``λ' = L λ`` (a body that has material coordinates and says how its state transforms,
    ``Body.change_coordinates``): every supply is a scalar or a spatial vector, so none may
    change. Like the rotation it is evaluated on the samples of the fixed blocks."""

    # body: one with change_coordinates (Body.has_coordinates), which Body itself does not declare
    def __init__(
        self, body: Any, tolerances: Tolerances, L: np.ndarray | None = None, agent: str = "mean"
    ) -> None:
        self.body, self.agent = body, agent
        self.L = DEFAULT_COORDINATES if L is None else L
        self.n_samples = 0
        self.names = tuple(s.name for s in shared_first(body.supplies) if s.boost != Boost.FOLLOWS)
        super().__init__(tolerances, "coordinates", self.names)

    def add(self, chunk: Any, sup: Supplies, start: int, n: int) -> None:
        picked = fixed_blocks(start, n)
        if picked.size == 0:
            return
        part, sup = subsample(chunk, sup, picked, n)
        (changed,) = evaluate_copies(
            self.body, [self.body.change_coordinates(part, self.L)], picked.size, self.agent
        )
        self.n_samples += picked.size
        for name in self.names:
            a, b = sup[name], changed[name]
            self.compare(name, magnitude(b.value - a.value), a.scale + b.scale)

    def verdict(self) -> InvarianceVerdict:
        from .report import InvarianceVerdict

        bad = self.failing()
        reason = None
        if bad:
            reason = "; ".join(f"{k} changes by up to {_fmt(self.max_change[k])}" for k in bad)
            reason += f" under the change of material coordinates λ' = L λ, L = {self.L.tolist()}"
        return InvarianceVerdict(
            kind="coordinates",
            passed=not bad,
            max_change=dict(self.max_change),
            reason=reason,
            n_samples=self.n_samples,
        )


def add(
    galilean: Galilean | None,
    rotation: Rotation | None,
    chunk: Any,
    sup: Supplies,
    start: int,
    m: int,
    picked: np.ndarray | None,
) -> None:
    """The invariance checks wanted (None: not wanted) on a chunk of ``m`` samples from
    ``start``, the boosts at ``picked`` (None: every sample). When the boosts and the rotation
    fall on the same samples (no mass residual singled out others), the samples are selected
    once and every copy is evaluated in one stacked evaluation."""
    fixed = fixed_blocks(start, m)
    boosted = m if picked is None else picked.size
    # the boosted samples hold the fixed blocks: as many of them means the same samples
    if galilean is None or rotation is None or fixed.size == 0 or boosted != fixed.size:
        if galilean is not None:
            galilean.add(chunk, sup, m, picked)
        if rotation is not None:
            rotation.add(chunk, sup, start, m)
        return
    part, part_sup = subsample(chunk, sup, fixed, m)
    transforms = galilean.transforms(part) + rotation.transforms()
    supplies = evaluate_transformed(galilean.body, part, transforms, fixed.size, galilean.agent)
    galilean.compare_copies(part_sup, supplies[:-1], fixed.size)
    rotation.compare_copies(part_sup, supplies[-1:], fixed.size)


__all__ = [
    "DEFAULT_COORDINATES",
    "DEFAULT_ROTATION",
    "ROTATION_BLOCK",
    "ROTATION_STRIDE",
    "Coordinates",
    "Galilean",
    "Rotation",
    "add",
    "default_boosts",
    "evaluate_copies",
    "fixed_blocks",
    "largest_speed_squared",
    "proper_rotation",
    "rotation_about",
    "speed_of",
    "squares",
    "subsample",
    "velocity_scale",
]
