"""First-order propagation of input uncertainties to residuals and supplies, for any body.

A document whose blocks carry ``uncertainty`` entries (extracted data) is
evaluated again with each uncertain input component moved by ``±δ``; the
change of every residual and supply, ``Δ = (q(x + δ) - q(x - δ)) / 2``, is that
component's contribution. The body's own kernels do the work, so nothing here
knows a body's equations: one pair of evaluations per uncertain component.

Contributions combine as errors of fitted limits do: the components of one
field (X_s of one side, say) come from the same fit and their truncation
errors are alike, so they add linearly, ``Σ_c |Δ_c|``; different fields add
in quadrature. A residual's uncertainty is a radius (one number per sample);
a supply's is given per component. The document is moved chunk by chunk, so
memory stays that of a chunk whatever the number of samples.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .bodies._base import components, rows
from .kernels._jump import Jump, magnitude
from .kernels.supplies import release_rate


def _replace(record, **changes):
    """A copy of an immutable Record with some fields changed."""
    values = {k: getattr(record, k) for k in type(record).__slots__}
    return type(record)(**{**values, **changes})


def _rows(record, block, start: int, stop: int):
    """Samples ``start:stop`` of every array of a validated block (a broadcast one stays)."""
    changes = {}
    for name, f in block.fields.items():
        value = getattr(record, name, None)
        if value is None:
            continue
        if isinstance(value, np.ndarray):
            changes[name] = rows(value, start, stop)
        elif f.kind == "block":
            changes[name] = _rows(value, f.block, start, stop)
    return _replace(record, **changes)


def _uncertain_blocks(body, document) -> Iterator[tuple[str, object, object]]:
    """(label, block, its uncertainty record) for each block of the document that has one."""
    for label, f in body.document.fields.items():
        if f.kind != "block" or "uncertainty" not in f.block.fields:
            continue
        block = getattr(document, label)
        delta = getattr(block, "uncertainty", None) if block is not None else None
        if delta is not None:
            yield label, block, delta


def uncertain(body, document) -> bool:
    """Whether any block of the document carries uncertainties (extracted data)."""
    return any(True for _ in _uncertain_blocks(body, document))


def perturbations(body, document) -> Iterator[tuple[str, list[tuple[object, object]]]]:
    """``(field, [(document + δ_c, document - δ_c) for each uncertain component c])``."""
    for label, block, delta in _uncertain_blocks(body, document):
        for name in type(delta).__slots__:
            d = getattr(delta, name)
            value = getattr(block, name, None)
            if d is None or value is None:
                continue
            n = max(value.shape[0], d.shape[0])
            base = np.broadcast_to(value, (n, *value.shape[1:]))
            flat = np.broadcast_to(d, base.shape).reshape(n, -1)
            pairs = []
            for c in range(flat.shape[1]):
                if not flat[:, c].any():
                    continue
                step = np.zeros_like(flat)
                step[:, c] = flat[:, c]
                step = step.reshape(base.shape)
                moved = [_replace(block, **{name: base + sign * step}) for sign in (1, -1)]
                pairs.append(tuple(_replace(document, **{label: b}) for b in moved))
            if pairs:
                yield f"{label}.{name}", pairs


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


class Propagation:
    """Perturbed evaluations of a document, chunk by chunk as the engine goes."""

    def __init__(self, body, document):
        self.body, self.document = body, document

    @classmethod
    def of(cls, body, document) -> Propagation | None:
        """The propagation for a document with uncertainties, else None."""
        return cls(body, document) if uncertain(body, document) else None

    def _changes(self, plus, minus, m: int, agent: str):
        """Half the change of every residual component and supply between two documents."""
        a = self.body.evaluate(self.body.state(plus))
        b = self.body.evaluate(self.body.state(minus))
        # a check that applies in one evaluation and not in the other (an extracted tangent that is
        # continuous only within δ) has no difference to propagate
        checks = {
            check_id: [
                np.broadcast_to(magnitude(0.5 * (ja.value - jb.value)), (m,))
                for ja, jb in zip(components(ca), components(b.checks[check_id]), strict=True)
            ]
            for check_id, ca in a.checks.items()
            if not isinstance(ca, str) and not isinstance(b.checks[check_id], str)
        }
        sa, sb = a.supplies(agent), b.supplies(agent)
        sa["G"] = Jump(release_rate(sa["A"], a.kinematics.speed)[0], sa["A"].scale)
        sb["G"] = Jump(release_rate(sb["A"], b.kinematics.speed)[0], sb["A"].scale)
        supplies = {}
        for key, qa in sa.items():
            change = np.abs(0.5 * (qa.value - sb[key].value))
            supplies[key] = np.broadcast_to(change, (m, *change.shape[1:]))
        return checks, supplies

    def chunk(self, start: int, stop: int, m: int, agent: str = "mean") -> ChunkUncertainty:
        """The uncertainties of samples ``start:stop`` (``m`` of them), A and G with ``agent``."""
        checks: dict[str, list[np.ndarray]] = {}
        supplies: dict[str, np.ndarray] = {}
        part_of_doc = _rows(self.document, self.body.document, start, stop)
        for _, pairs in perturbations(self.body, part_of_doc):
            field_checks: dict[str, list[np.ndarray]] = {}
            field_supplies: dict[str, np.ndarray] = {}
            for plus, minus in pairs:
                dc, ds = self._changes(plus, minus, m, agent)
                for check_id, parts in dc.items():
                    acc = field_checks.setdefault(check_id, [np.zeros(m) for _ in parts])
                    for total, part in zip(acc, parts, strict=True):
                        total += part
                for key, part in ds.items():
                    field_supplies[key] = field_supplies.get(key, 0.0) + part
            for check_id, parts in field_checks.items():
                acc = checks.setdefault(check_id, [np.zeros(m) for _ in parts])
                for total, part in zip(acc, parts, strict=True):
                    total += part**2
            for key, part in field_supplies.items():
                supplies[key] = supplies.get(key, 0.0) + part**2
        return ChunkUncertainty(
            {k: [np.sqrt(c) for c in v] for k, v in checks.items()},
            {k: np.sqrt(v) for k, v in supplies.items()},
            m,
        )
