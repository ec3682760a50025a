"""Convergence and coverage of field extraction, measured on the manufactured motions and on
simulated chains.

:func:`compare` samples a motion, extracts the limits and evaluates P and E
(with their propagated uncertainties) next to the exact values at the same
frames; :func:`convergence` repeats it on refined grids and measures the
observed order. :func:`compare_run` does the same for a simulated chain
(:mod:`jumpcheck.exact.chains`) against its known answer, and
:class:`Calibration` sums up how well δ describes the errors. The tests and
``benchmarks/bench_extract_*.py`` use them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .chains import ChainRun
from .fields import Motion, sample

RESOLUTIONS = (50, 100, 200, 400)


@dataclass(frozen=True)
class Comparison:
    """Extracted and exact supplies at the frames extraction used."""

    n: int
    h: float
    t: np.ndarray
    P: np.ndarray
    E: np.ndarray
    P_exact: np.ndarray
    E_exact: np.ndarray
    #: propagated uncertainties: P per component, E
    dP: np.ndarray
    dE: np.ndarray

    @property
    def error_P(self) -> np.ndarray:
        """``|P - P_exact|`` per frame."""
        return np.linalg.norm(self.P - self.P_exact, axis=1)

    @property
    def error_E(self) -> np.ndarray:
        return np.abs(self.E - self.E_exact)

    @property
    def radius_P(self) -> np.ndarray:
        """The uncertainty of P as a radius, ``|δP|``."""
        return np.linalg.norm(self.dP, axis=1)

    def coverage(self, factor: float = 3.0) -> tuple[float, float]:
        """Fractions of frames whose true error lies within ``factor`` δ, for P and E."""
        return (
            float(np.mean(self.error_P <= factor * self.radius_P)),
            float(np.mean(self.error_E <= factor * self.dE)),
        )


def _supplies(
    tree: dict[str, Any],
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    from ..bodies import for_document
    from ..documents import parse
    from ..uncertainty import Propagation, uncertain

    doc = parse(tree)
    body = for_document(doc)
    sup = body.evaluate(body.state(doc)).supplies()
    P, E = sup["P"].value, sup["E"].value
    if not uncertain(body, doc):
        return P, E, None, None
    unc = Propagation(body, doc).chunk(0, doc.n_samples, doc.n_samples)
    return P, E, unc.supply("P", P), unc.supply("E", E)


def compare(motion: Motion, n: int, settings: Any = None, **sample_options: Any) -> Comparison:
    """Sample ``motion`` on ``n`` nodes, extract, and compare P and E with the exact ones."""
    from ..api import extract
    from ..documents import parse

    tree = sample(motion, n, **sample_options)
    result = extract(parse(tree), settings)
    t = result.tree["jump"]["t"]
    P, E, dP, dE = _supplies(result.tree)
    assert dP is not None, "an extracted document carries its uncertainties"
    assert dE is not None, "an extracted document carries its uncertainties"
    P_exact, E_exact, _, _ = _supplies(motion.limits(t))
    h = float(tree["fields"]["s"][1] - tree["fields"]["s"][0])
    return Comparison(n, h, t, P, E, P_exact, E_exact, dP, dE)


def observed_order(h: Sequence[float], error: Sequence[float]) -> float:
    """Least-squares slope of log(error) against log(h)."""
    return float(np.polyfit(np.log(h), np.log(error), 1)[0])


def convergence(
    motion: Motion, settings: Any = None, resolutions: Sequence[int] = RESOLUTIONS, **sample_options: Any
) -> dict[str, Any]:
    """Max errors of P and E over the frames at each resolution, and the observed orders."""
    rows = [compare(motion, n, settings, **sample_options) for n in resolutions]
    h = [r.h for r in rows]
    P = [float(r.error_P.max()) for r in rows]
    E = [float(r.error_E.max()) for r in rows]
    return {
        "n": list(resolutions),
        "frames": [r.t.size for r in rows],
        "error_P": P,
        "error_E": E,
        "order_P": observed_order(h, P),
        "order_E": observed_order(h, E) if min(E) > 0 else float("nan"),
    }


def compare_run(run: ChainRun, settings: Any = None) -> tuple[Comparison, Any]:
    """Extract a simulated chain run (:mod:`jumpcheck.exact.chains`) and compare P and E with its
    known answer at the frames extraction used; returns the comparison and the extraction."""
    from ..api import extract
    from ..documents import parse
    from ..extraction import Extraction

    result = extract(parse(run.tree), settings)
    assert isinstance(result, Extraction), "a chain's fields are a string's, not a sheet tip's"
    frames = result.frames
    P, E, dP, dE = _supplies(result.tree)
    assert dP is not None, "an extracted document carries its uncertainties"
    assert dE is not None, "an extracted document carries its uncertainties"
    s = run.tree["fields"]["s"]
    comparison = Comparison(
        int(s.size),
        float(s[1] - s[0]),
        result.tree["jump"]["t"],
        P,
        E,
        run.answer["P"][frames],
        run.answer["E"][frames],
        dP,
        dE,
    )
    return comparison, result


@dataclass(frozen=True)
class Calibration:
    """How well δ describes the actual errors of some quantity over many frames."""

    #: fraction of frames whose error exceeds COVERAGE · δ
    outside: float
    #: median δ over median |error|: 1.5 for errors normal with standard deviation δ
    sharpness: float
    frames: int

    @classmethod
    def of(cls, error: np.ndarray, delta: np.ndarray, coverage: float = 3.0) -> Calibration:
        error, delta = np.asarray(error, dtype=float), np.asarray(delta, dtype=float)
        middle = float(np.median(error))
        return cls(
            float(np.mean(error > coverage * delta)),
            float(np.median(delta) / middle) if middle > 0 else float("inf"),
            int(error.size),
        )


__all__ = [
    "RESOLUTIONS",
    "Calibration",
    "Comparison",
    "compare",
    "compare_run",
    "convergence",
    "observed_order",
]
