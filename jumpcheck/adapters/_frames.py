"""What every recorder shares: frames collected one by one, stacked into a field document.

A recorder appends one frame at a time (time, node positions and velocities,
tensions); :class:`Frames` checks that time advances, stacks the frames into
the arrays of docs/reference/spec.md §6.2 and adds what the caller knows and the simulator
cannot tell (where the discontinuity is, which side is a heap, the declared
supplies). Only numpy is imported here.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..errors import JumpcheckError

#: top-level blocks of a field document that a recorder takes from its caller
EXTRA_BLOCKS = ("name", "track", "plus", "minus", "supplies", "tolerance")


class Frames:
    """Frames of one body on a fixed grid of nodes: ``s`` (n) and ``s_sigma`` (k).

    ``mu`` is the mass per unit length (the string's only parameter).
    """

    def __init__(self, s: np.ndarray, s_sigma: np.ndarray, mu: float) -> None:
        self.s = np.asarray(s, dtype=float)
        self.s_sigma = np.asarray(s_sigma, dtype=float)
        self.mu = float(mu)
        self._t: list[float] = []
        self._X: list[np.ndarray] = []
        self._X_t: list[np.ndarray] = []
        self._sigma: list[np.ndarray] = []

    @property
    def n_frames(self) -> int:
        """How many frames have been recorded."""
        return len(self._t)

    def append(self, t: float, X: np.ndarray, X_t: np.ndarray, sigma: np.ndarray) -> None:
        """Add the frame at time ``t`` (copies of the arrays are kept)."""
        t = float(t)
        if self._t and not t > self._t[-1]:
            raise JumpcheckError(
                f"the frame at t = {t!r} is not after the previous one (t = {self._t[-1]!r}): "
                "record each kept frame once, after the step that reaches it",
                field="fields.t",
            )
        self._t.append(t)
        self._X.append(np.array(X, dtype=float))
        self._X_t.append(np.array(X_t, dtype=float))
        self._sigma.append(np.array(sigma, dtype=float))

    def document(self, **extra: Any) -> dict[str, Any]:
        """The field-document tree (``kind: "fields"``, ``body: "string"``) of the frames so far.

        ``extra`` adds the blocks the simulator cannot know: ``name``,
        ``track`` (``{"s0": ...}``, one per frame), ``plus``/``minus``
        (``{"reservoir": True}`` for a heap), ``supplies``, ``tolerance``;
        they are passed through as given.
        """
        unknown = sorted(set(extra) - set(EXTRA_BLOCKS))
        if unknown:
            raise JumpcheckError(
                f"a recorder takes only {', '.join(EXTRA_BLOCKS)} besides its fields",
                field=unknown[0],
            )
        if not self._t:
            raise JumpcheckError(
                "no frame recorded yet: call record() after the steps you keep", field="fields.t"
            )
        tree: dict[str, Any] = {
            "jumpcheck": 1,
            "kind": "fields",
            "body": "string",
            "params": {"mu": self.mu},
            "fields": {
                "s": self.s.copy(),
                "t": np.array(self._t),
                "X": np.stack(self._X),
                "X_t": np.stack(self._X_t),
                "sigma": np.stack(self._sigma),
                "s_sigma": self.s_sigma.copy(),
            },
        }
        tree.update({key: extra[key] for key in EXTRA_BLOCKS if key in extra})
        return tree

    def save(self, path: str | os.PathLike[str], **extra: Any) -> None:
        """Write :meth:`document` to ``path``: NPZ for a ``.npz`` name, JSON otherwise (atomically)."""
        from ..writers import write_tree

        write_tree(self.document(**extra), path)
