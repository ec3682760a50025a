"""Arbitrary sheet documents shared by the sheet tests."""

from __future__ import annotations

import numpy as np

#: samples per random document
N = 5


def random_tree(seed: int, n: int = N) -> dict:
    """Arbitrary one-sided data (no condition holds), each side with its own mu."""
    rng = np.random.default_rng(seed)

    def side():
        s = rng.normal(size=(n, 2, 2))
        return {
            "X": rng.normal(size=(n, 3)),
            "X_a": rng.normal(size=(n, 2, 3)),
            "X_t": rng.normal(size=(n, 3)),
            "sigma": s + np.swapaxes(s, 1, 2),
            "X_ll": rng.normal(size=(n, 3)),
            "mu": rng.uniform(0.1, 2.0, n),
        }

    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {},
        "jump": {"lam0_dot": rng.normal(size=(n, 2)), "lam0_l": rng.normal(size=(n, 2))},
        "plus": side(),
        "minus": side(),
    }


__all__ = ["N", "random_tree"]
