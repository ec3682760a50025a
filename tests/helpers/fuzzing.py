"""Seeded generators of hostile inputs for the fuzz test and the longer campaign
(``benchmarks/fuzz_campaign.py``): corrupted trees, JSON bytes, NPZ members and raw zip/npy
bytes, each built from the shipped samples.

``outcome(data, name)`` runs one input through :func:`jumpcheck.check` from a file and
classifies what happened: ``pass``/``fail``/``inconclusive`` (a report), ``input`` (one
JumpcheckError line), ``internal`` (the boundary caught a bug) or ``crash`` (anything else
escaped). A sound boundary never gives ``internal`` or ``crash``.
"""

from __future__ import annotations

import copy
import io
import json
import struct
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

import jumpcheck
from jumpcheck.containers.npz import dumps as tree_to_npz
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact import SAMPLES

NAMES = [
    *sorted(n for n in SAMPLES if not n.startswith("fields-")),
    "fields-string-fold",
    "fields-elastica-peel",
]


def trees() -> dict[str, dict]:
    return {name: SAMPLES[name].build() for name in NAMES}


def _junk(rng: np.random.Generator):
    choices: list[Callable[[], object]] = [
        lambda: None,
        lambda: True,
        lambda: int(rng.integers(-3, 4)),
        lambda: float("nan"),
        lambda: float("inf"),
        lambda: 1e308 * 10,
        lambda: 10**400,
        lambda: "",
        lambda: "x" * 5000,
        lambda: "\ud800",
        lambda: "line\nbreak\x1b[31m",
        lambda: [],
        lambda: {},
        lambda: [[1.0, 2.0], [3.0]],
        lambda: [1.0, 2.0, 3.0, 4.0],
        lambda: [[[[1.0]]]],
        lambda: {"reservoir": True},
        lambda: np.zeros((3, 3)),
        lambda: np.array(["a", "bc"]),
        lambda: np.array([1, 1]),
        lambda: np.array(True),
        lambda: np.zeros(0),
        lambda: [1.0, "1.0"],
        lambda: [True, 0.0, 0.0],
        lambda: b"1e-09",
        lambda: -1.0,
        lambda: 0.0,
        lambda: np.array([np.nan]),
    ]
    return choices[int(rng.integers(len(choices)))]()


def _paths(tree, prefix=()):
    for key, value in tree.items():
        yield (*prefix, key)
        if isinstance(value, dict):
            yield from _paths(value, (*prefix, key))


def mutate_tree(tree: dict, rng: np.random.Generator) -> dict:
    tree = copy.deepcopy(tree)
    for _ in range(int(rng.integers(1, 4))):
        paths = list(_paths(tree))
        if not paths:
            break
        path = paths[int(rng.integers(len(paths)))]
        node = tree
        for key in path[:-1]:
            node = node[key]
        leaf = path[-1]
        action = ("replace", "delete", "rename", "truncate", "scale")[int(rng.integers(5))]
        if action == "replace":
            node[leaf] = _junk(rng)
        elif action == "delete":
            del node[leaf]
        elif action == "rename":
            node[leaf + "_x"] = node.pop(leaf)
        elif isinstance(node[leaf], np.ndarray) and node[leaf].ndim and node[leaf].dtype.kind in "fiu":
            arr = node[leaf]
            factor = (0.0, -1.0, np.nan, 1e300)[int(rng.integers(4))]
            with np.errstate(over="ignore", invalid="ignore"):
                node[leaf] = arr[: max(0, arr.shape[0] - 1)] if action == "truncate" else arr * factor
    return tree


def _json(tree) -> bytes:
    def default(value):
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, bytes):
            return value.decode("latin-1")
        return str(value)

    return json.dumps(tree, default=default, allow_nan=True).encode("utf-8", "surrogatepass")


def mutate_json(tree: dict, rng: np.random.Generator) -> bytes:
    data = bytearray(_json(tree))
    action = int(rng.integers(9))
    if action == 8:  # only the layout changes: a valid document
        return json.dumps(json.loads(bytes(data).decode("utf-8", "surrogatepass")), indent=1).encode(
            "utf-8", "surrogatepass"
        )
    if action == 0:  # flip bytes
        for i in rng.integers(0, len(data), int(rng.integers(1, 6))):
            data[i] = int(rng.integers(256))
    elif action == 1:  # truncate
        data = data[: int(rng.integers(len(data)))]
    elif action == 2:  # a key repeated: the second copy of an object's first key
        text = data.decode("utf-8", "surrogatepass")
        at = text.index('"', 1)
        end = text.index(",", at)
        data = bytearray(
            (text[: end + 1] + " " + text[1 : end + 1] + text[end + 1 :]).encode("utf-8", "surrogatepass")
        )
    elif action == 3:  # numbers out of range
        text = data.decode("utf-8", "surrogatepass")
        for old, new in (("1.0", "1e400"), ("0.0", "1" + "0" * 5000), ("0", "-0")):
            text = text.replace(old, new, int(rng.integers(1, 3)))
        data = bytearray(text.encode("utf-8", "surrogatepass"))
    elif action == 4:  # deep nesting spliced in
        depth = int(rng.integers(10, 3000))
        at = int(rng.integers(1, len(data)))
        data[at:at] = b"[" * depth + b"]" * depth + b","
    elif action == 5:  # a long string
        data[1:1] = b'"k": "' + b"y" * int(rng.integers(100, 20000)) + b'", '
    elif action == 6:  # not UTF-8
        data[int(rng.integers(len(data)))] = 0xFF
    else:  # a lone surrogate escape in the name
        data[1:1] = b'"name": "\\ud800", '
    return bytes(data)


def mutate_npz_members(tree: dict, rng: np.random.Generator) -> bytes:
    """An NPZ whose members have wrong dtypes, shapes, orders or compression."""
    flat = dict(_flatten(tree))
    keys = list(flat)
    for _ in range(int(rng.integers(1, 3))):
        key = keys[int(rng.integers(len(keys)))]
        value = np.asarray(flat[key])
        action = int(rng.integers(6))
        if action == 0 and value.ndim:
            flat[key] = np.asfortranarray(np.atleast_2d(value))
        elif action == 1:
            flat[key] = np.zeros(value.shape or (2,), dtype="V8")
        elif action == 2:
            flat[key] = np.array([str(value.ravel()[:1])])
        elif action == 3 and value.dtype.kind in "fiu":
            flat[key] = value.astype(np.float32)
        elif action == 4:
            flat[key] = np.array(["x" * 100] * 3)
        else:
            flat[key] = np.array(value.tolist() if value.ndim else [value.item()], dtype=object)
    buffer = io.BytesIO()
    with zipfile.ZipFile(
        buffer, "w", zipfile.ZIP_DEFLATED if rng.integers(2) else zipfile.ZIP_STORED
    ) as archive:
        for key, value in flat.items():
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=True)
            archive.writestr(key + ".npy", member.getvalue())
    return buffer.getvalue()


def _flatten(tree: dict, prefix: str = "") -> Iterator[tuple[str, object]]:
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flatten(value, f"{prefix}{key}/")
        else:
            yield prefix + key, value


def mutate_zip(tree: dict, rng: np.random.Generator) -> bytes:
    """Raw corruption of an NPZ archive's bytes: headers, flags, methods, lengths, the data."""
    data = bytearray(tree_to_npz(tree, compressed=bool(rng.integers(2))))
    local = [i for i in range(len(data) - 4) if data[i : i + 4] == b"PK\x03\x04"]
    central = [i for i in range(len(data) - 4) if data[i : i + 4] == b"PK\x01\x02"]
    action = int(rng.integers(9))
    if action == 0:  # random byte flips
        for i in rng.integers(0, len(data), int(rng.integers(1, 8))):
            data[i] = int(rng.integers(256))
    elif action == 1:
        data = data[: int(rng.integers(len(data)))]
    elif action == 2 and central:  # encrypted or patched-data flags
        at = central[int(rng.integers(len(central)))]
        data[at + 8] |= (0x1, 0x20)[int(rng.integers(2))]
    elif action == 3 and central:  # unsupported compression methods
        at = central[int(rng.integers(len(central)))]
        struct.pack_into("<H", data, at + 10, (6, 9, 99)[int(rng.integers(3))])
    elif action == 4:  # a .npy header-length field
        at = data.find(b"\x93NUMPY")
        if at >= 0:
            struct.pack_into("<H", data, at + 8, int(rng.integers(0, 200)))
    elif action == 5:  # a declared shape of 10^12 rows
        at = data.find(b"'shape': (")
        if at >= 0:
            data[at + 10 : at + 10] = b"1000000000000"
    elif action == 6:  # a bare .npy file
        buffer = io.BytesIO()
        np.save(buffer, np.zeros((4, 3)))
        data = bytearray(buffer.getvalue())
    elif action == 7 and local:  # the uncompressed size in a local header
        at = local[int(rng.integers(len(local)))]
        struct.pack_into("<I", data, at + 22, int(rng.integers(0, 1 << 32)))
    else:  # the data of a member
        at = data.find(b"\x93NUMPY")
        if at >= 0:
            for i in rng.integers(at + 128, min(len(data), at + 2048), 4):
                data[int(i)] = int(rng.integers(256))
    return bytes(data)


def outcome(data: bytes | dict, suffix: str, folder: Path) -> tuple[str, str]:
    """(kind, message) of checking one input: pass/fail/inconclusive, input, internal, crash."""
    if isinstance(data, dict):
        return classify(lambda: jumpcheck.check(data))
    path = folder / f"case{suffix}"
    path.write_bytes(data)
    return classify(lambda: jumpcheck.check(path))


def classify(check: Callable[[], jumpcheck.Report]) -> tuple[str, str]:
    """(kind, message) of one check: pass/fail/inconclusive, input, internal, crash."""
    try:
        report = check()
    except JumpcheckError as err:
        message = str(err)
        kind = "internal" if "internal error" in message else "input"
        return kind, message
    except Exception as err:  # anything else is a crash of the boundary
        return "crash", f"{type(err).__name__}: {err}"
    return report.cases[0].status.value, ""


GENERATORS = {
    "tree": (mutate_tree, None),
    "json": (mutate_json, ".json"),
    "npz-members": (mutate_npz_members, ".npz"),
    "zip": (mutate_zip, ".npz"),
}
