"""Small deterministic geometry helpers for the exact solutions."""

from __future__ import annotations

import numpy as np


def unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length."""
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def random_units(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` unit vectors, uniform on the sphere."""
    return unit(rng.standard_normal((n, 3)))


def kinked_tangents(
    rng: np.random.Generator, n: int, min_angle: float = 0.3
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of unit tangents (minus, plus) meeting at angles in [min_angle, π - min_angle]."""
    a = random_units(rng, n)
    normal = unit(np.cross(a, random_units(rng, n)))
    angle = rng.uniform(min_angle, np.pi - min_angle, n)
    b = np.cos(angle)[:, None] * a + np.sin(angle)[:, None] * np.cross(normal, a)
    return a, b
