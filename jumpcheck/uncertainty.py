"""First-order propagation of input uncertainties to residuals and supplies, for any body.

A document whose blocks carry ``uncertainty`` entries (extracted data) is
evaluated again with each uncertain input component moved by ``±δ``; the
change of every residual and supply, ``Δ_c = (q(x + δ_c e_c) - q(x - δ_c e_c)) / 2``,
is that component's contribution. The body's own kernels do the work, so
nothing here knows a body's equations: one pair of evaluations per uncertain
component.

**How contributions combine.** To first order ``Δ_c = J_c δ_c`` (``J_c = ∂q/∂x_c``).
Let the error of one field (a vector limit) be ``ε`` with standard deviations
``δ_c`` and correlations ``R_cd``, its covariance ``C_cd = δ_c R_cd δ_d``. Then

    var q = J C Jᵀ = Σ_cd Δ_c R_cd Δ_d,

per component of a supply, and for a residual's radius ``E|J ε|² = Σ_cd R_cd Δ_c·Δ_d``.
The extraction measures ``R`` (``uncertainty.correlation``: a fitted vector's
error has a direction, a wake's ripple across the body, say, and a quantity
that depends on another direction of the vector hardly sees it). Where no
correlation is given the components' errors are taken to be as alike as can
be with unknown signs, the largest ``|Σ_c ±Δ_c|``: ``Σ_c |Δ_c|`` (components of one
fit share its truncation). Different fields come from different fits and add
in quadrature. A residual's uncertainty is a radius (one number per sample);
a supply's is given per component. The document is moved chunk by chunk, so
memory stays that of a chunk whatever the number of samples.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ._types import Document
from .bodies._base import CheckResult, components, rows, take
from .kernels._jump import Jump, magnitude
from .kernels.supplies import release_rate

if TYPE_CHECKING:
    from .bodies import Body
    from .formats._spec import Block


def _replace(record: Document, **changes: Any) -> Document:
    """A copy of an immutable Record with some fields changed."""
    values = {k: getattr(record, k) for k in type(record).__slots__}
    return type(record)(**{**values, **changes})


def _rows(record: Document, block: Block, start: int, stop: int) -> Document:
    """Samples ``start:stop`` of every array of a validated block (a broadcast one stays)."""
    changes: dict[str, Any] = {}
    for name, f in block.fields.items():
        value = getattr(record, name, None)
        if value is None:
            continue
        if isinstance(value, np.ndarray):
            changes[name] = rows(value, start, stop)
        elif f.kind == "block":
            changes[name] = _rows(value, f.inner, start, stop)
    return _replace(record, **changes)


def _uncertain_blocks(body: type[Body], document: Document) -> Iterator[tuple[str, Document, Document]]:
    """(label, block, its uncertainty record) for each block of the document that has one."""
    for label, f in body.document.fields.items():
        if f.kind != "block" or "uncertainty" not in f.inner.fields:
            continue
        block = getattr(document, label)
        delta = getattr(block, "uncertainty", None) if block is not None else None
        if delta is not None:
            yield label, block, delta


def uncertain(body: type[Body], document: Document) -> bool:
    """Whether any block of the document carries uncertainties (extracted data)."""
    return any(True for _ in _uncertain_blocks(body, document))


def perturbations(
    body: type[Body], document: Document
) -> Iterator[tuple[str, list[tuple[Document, ...]], np.ndarray | None]]:
    """``(field, [(document + δ_c, document - δ_c) for each uncertain component c], R)``, with ``R``
    (n, k, k) the correlation of the moved components' errors when the document gives one."""
    for label, block, delta in _uncertain_blocks(body, document):
        correlations = getattr(delta, "correlation", None)
        for name in type(delta).__slots__:
            d = getattr(delta, name)
            value = getattr(block, name, None)
            if not isinstance(d, np.ndarray) or value is None:
                continue
            n = max(value.shape[0], d.shape[0])
            base = np.broadcast_to(value, (n, *value.shape[1:]))
            flat = np.broadcast_to(d, base.shape).reshape(n, -1)
            pairs: list[tuple[Document, ...]] = []
            moved: list[int] = []
            for c in range(flat.shape[1]):
                if not flat[:, c].any():
                    continue
                step = np.zeros_like(flat)
                step[:, c] = flat[:, c]
                step = step.reshape(base.shape)
                changed = [_replace(block, **{name: base + sign * step}) for sign in (1, -1)]
                pairs.append(tuple(_replace(document, **{label: b}) for b in changed))
                moved.append(c)
            R = getattr(correlations, name, None) if correlations is not None else None
            if R is not None:
                R = R[:, moved][:, :, moved]
            if pairs:
                yield f"{label}.{name}", pairs, R


def _combine(changes: list[np.ndarray], R: np.ndarray | None, radius: bool) -> np.ndarray:
    """One field's contribution, squared, from its components' signed changes ``Δ_c`` (each (m, ...)):
    ``Σ_cd R_cd Δ_c Δ_d`` with the correlation (per component of the quantity, or summed over them
    for a residual's ``radius``), else ``(Σ_c |Δ_c|)²``."""
    D = np.stack(changes)
    if R is None:
        size = np.linalg.norm(D.reshape(*D.shape[:2], -1), axis=-1) if radius else np.abs(D)
        squared: np.ndarray = size.sum(axis=0) ** 2
        return squared
    R = np.broadcast_to(R, (D.shape[1], *R.shape[1:]))
    flat = D.reshape(D.shape[0], D.shape[1], -1)
    var = np.einsum("mcd,cmk,dmk->mk", R, flat, flat)
    var = var.sum(axis=1) if radius else var.reshape(D.shape[1:])
    nonnegative: np.ndarray = np.maximum(var, 0.0)
    return nonnegative


@dataclass(frozen=True)
class ChunkUncertainty:
    """Uncertainties of one chunk: per check, per residual component (radius, (m,)); per supply."""

    checks: dict[str, list[np.ndarray]]
    supplies: dict[str, np.ndarray]
    m: int

    def check(self, check_id: str, count: int) -> list[np.ndarray]:
        """Per residual component of ``check_id``; zero when no input moves it."""
        return self.checks.get(check_id) or [np.zeros(self.m)] * count

    def supply(self, key: str, like: np.ndarray) -> np.ndarray:
        """Per component of supply ``key`` (shaped like its values); zero when nothing moves it."""
        if key in self.supplies:
            return self.supplies[key]
        return np.zeros((self.m, *np.shape(like)[1:]))

    def radius(self, key: str, like: np.ndarray) -> np.ndarray:
        """The uncertainty of a supply as one number per sample (a vector's radius)."""
        return magnitude(self.supply(key, like))


class Spread:
    """Uncertainties a body measures itself, chunk by chunk, from data a measured document gives
    redundantly (a sheet tip's contours at several radii: :meth:`Body.spread`)."""

    def __init__(self, body: type[Body], state: Any) -> None:
        self.body, self.state = body, state

    def chunk(self, start: int, stop: int, m: int, agent: str = "mean") -> ChunkUncertainty:
        """The uncertainties of samples ``start:stop`` (``m`` of them), A and G with ``agent``."""
        checks, supplies = self.body.spread(take(self.state, start, stop), m, agent)
        return ChunkUncertainty(checks, supplies, m)


def _parts(result: CheckResult) -> list[Jump]:
    """The residual components of a check result (none for a check that does not apply)."""
    return [] if isinstance(result, str) else components(result)


class Propagation:
    """Perturbed evaluations of a document, chunk by chunk as the engine goes."""

    def __init__(self, body: type[Body], document: Document) -> None:
        self.body, self.document = body, document

    @classmethod
    def of(cls, body: type[Body], document: Document, state: Any = None) -> Propagation | Spread | None:
        """The propagation for a document with uncertainties, else None; a body that measures
        the spread of a measured document itself (``body.spreads``) gives :class:`Spread` of
        ``state`` (the state as the engine evaluates it, its agent's velocity included)."""
        if state is not None and body.spreads(document):
            return Spread(body, state)
        return cls(body, document) if uncertain(body, document) else None

    def _changes(
        self, plus: Document, minus: Document, m: int, agent: str
    ) -> tuple[dict[str, list[np.ndarray]], dict[str, np.ndarray]]:
        """Half the (signed) change of every residual component and supply between two documents."""
        a = self.body.evaluate(self.body.state(plus))
        b = self.body.evaluate(self.body.state(minus))
        # a check that applies in one evaluation and not in the other (an extracted tangent that is
        # continuous only within δ) has no difference to propagate
        checks = {
            check_id: [
                np.broadcast_to(0.5 * (ja.value - jb.value), (m, *np.shape(ja.value)[1:]))
                for ja, jb in zip(_parts(ca), _parts(b.checks[check_id]), strict=True)
            ]
            for check_id, ca in a.checks.items()
            if not isinstance(ca, str) and not isinstance(b.checks[check_id], str)
        }
        sa, sb = a.supplies(agent), b.supplies(agent)
        sa["G"] = Jump(release_rate(sa["A"], a.kinematics.speed)[0], sa["A"].scale)
        sb["G"] = Jump(release_rate(sb["A"], b.kinematics.speed)[0], sb["A"].scale)
        supplies: dict[str, np.ndarray] = {}
        for key, qa in sa.items():
            change = 0.5 * (qa.value - sb[key].value)
            supplies[key] = np.broadcast_to(change, (m, *np.shape(change)[1:]))
        return checks, supplies

    def chunk(self, start: int, stop: int, m: int, agent: str = "mean") -> ChunkUncertainty:
        """The uncertainties of samples ``start:stop`` (``m`` of them), A and G with ``agent``."""
        checks: dict[str, list[np.ndarray]] = {}
        supplies: dict[str, np.ndarray] = {}
        part_of_doc = _rows(self.document, self.body.document, start, stop)
        for _, pairs, R in perturbations(self.body, part_of_doc):
            changes = [self._changes(plus, minus, m, agent) for plus, minus in pairs]
            for check_id in dict.fromkeys(k for dc, _ in changes for k in dc):
                # a pair in which the check does not apply moves nothing
                first = next(dc[check_id] for dc, _ in changes if check_id in dc)
                parts = [dc.get(check_id, [np.zeros_like(c) for c in first]) for dc, _ in changes]
                acc = checks.setdefault(check_id, [np.zeros(m) for _ in first])
                for j, total in enumerate(acc):
                    total += _combine([p[j] for p in parts], R, radius=True)
            for key in changes[0][1]:
                part = _combine([ds[key] for _, ds in changes], R, radius=False)
                supplies[key] = supplies.get(key, 0.0) + part
        return ChunkUncertainty(
            {k: [np.sqrt(c) for c in v] for k, v in checks.items()},
            {k: np.sqrt(v) for k, v in supplies.items()},
            m,
        )


__all__ = [
    "ChunkUncertainty",
    "Propagation",
    "perturbations",
    "uncertain",
]
