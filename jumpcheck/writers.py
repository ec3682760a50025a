"""The only module that writes files: trees as JSON or NPZ, reports as text.

Every write is atomic: a temporary file in the target's folder, then a rename,
so an interrupted run never leaves a partial file behind.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


def atomic_write(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    target = Path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent or ".", prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def tree_to_json(tree: dict[str, Any]) -> bytes:
    """A tree as indented JSON (numbers in full precision)."""
    import orjson

    return orjson.dumps(_jsonable(tree), option=orjson.OPT_INDENT_2) + b"\n"


def _flatten(tree: dict[str, Any], prefix: str = "") -> Iterator[tuple[str, np.ndarray]]:
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flatten(value, name + "/")
        else:
            yield name, np.asarray(value)


def tree_to_npz(tree: dict[str, Any], compressed: bool = False) -> bytes:
    """A tree as an NPZ archive with ``/``-separated member names (SPEC §6.1)."""
    import io

    buffer = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buffer, **dict(_flatten(tree)))
    return buffer.getvalue()


def write_tree(tree: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Write a tree as NPZ (``.npz``) or JSON (anything else)."""
    is_npz = Path(path).suffix.lower() == ".npz"
    atomic_write(path, tree_to_npz(tree) if is_npz else tree_to_json(tree))
