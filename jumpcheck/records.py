"""One record larger than a machine: a Zarr or HDF5 document checked as Dask arrays (``jumpcheck[dask]``).

:func:`check_record` reads nothing but the document's small fields (and its first chunk) on the
client. The record's samples are cut into *parts* of whole engine chunks (a multiple of the
chunk size: the single-process run's chunks, whatever the store's chunking); each part is one
task of a Dask graph that reads its rows of every array itself (by path, from the store: only
the small tallies travel between workers), validates them
(the same validator, so bad input is found where it is, with its global index) and runs the
engine's chunk loop on them (:class:`jumpcheck.engine.Span`), returning the accumulators of
its samples (:class:`jumpcheck.engine.Tally`). The tallies are merged in a tree of tasks in
global order (:func:`jumpcheck.engine.merge`: maxima, the first worst sample on ties, block
sums and batch sums in order, and the invariance's subsamples picked by global index), so the
report is byte for byte the single-process run's.

Two passes: the first validates every part and finds the largest material speed (the boosts'
speed is the whole record's), the second checks. A sheet with samples along its line
(``jump.l``) is refused: its line integral runs across the parts.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ._types import Document
from .errors import JumpcheckError, internal_errors
from .report import CaseReport, Report

if TYPE_CHECKING:
    from .containers._layout import Array, Group
    from .engine import Options

#: engine chunks per part (one task each): 16 chunks of 65,536 samples, about 20 MB of a string
CHUNKS_PER_PART = 16


@dataclass(frozen=True)
class Rows:
    """An array of a store with a row per sample, read a part at a time by whoever needs it
    (picklable: it names the store and the array; Dask reads it as an array-like)."""

    container: str
    path: str
    member: str
    shape: tuple[int, ...]
    dtype: np.dtype

    @property
    def ndim(self) -> int:
        return len(self.shape)

    def __getitem__(self, key: Any) -> np.ndarray:
        if self.container == "zarr":
            import zarr

            store = zarr.storage.LocalStore(self.path, read_only=True)
            return np.asarray(zarr.open_array(store=store, path=self.member, mode="r")[key])
        import h5py

        with h5py.File(self.path, "r") as handle:
            return np.asarray(handle[self.member][key])


def _container(path: str) -> str:
    lowered = os.fspath(path).rstrip("/" + os.sep).lower()
    if lowered.endswith(".zarr"):
        return "zarr"
    if lowered.endswith((".h5", ".hdf5")):
        return "hdf5"
    raise JumpcheckError(
        "a record checked as Dask arrays is a Zarr store (.zarr) or an HDF5 file (.h5, .hdf5)", source=path
    )


def _view(path: str, container: str) -> tuple[Group, Callable[[], None]]:
    """The store's groups and arrays (lazy), and a closer."""
    if container == "zarr":
        from .containers import zarr as z

        return z._view(z.open_root(path, path), path), lambda: None  # the store's own files only
    import h5py

    from .containers import hdf5 as h

    handle = h5py.File(path, "r")
    return h._view(handle, path, path), handle.close


def _skeleton(path: str, container: str) -> tuple[dict[str, Any], dict[str, Rows], int]:
    """The document tree with every array of a row per sample left as :class:`Rows`, those arrays
    by field, and the number of samples."""
    from .containers import _layout

    view, close = _view(path, container)
    try:
        arrays: dict[str, tuple[str, Any]] = {}

        def walk(group: Group, prefix: str, where: str) -> None:
            for name, member in group.members.items():
                if isinstance(member, _layout.Group):
                    walk(member, f"{prefix}{name}/", f"{where}{name}.")
                elif member.dtype.kind in "biuf" and len(member.shape) >= 1:
                    arrays[f"{where}{name}"] = (f"{prefix}{name}", member)

        walk(view, "", "")
        n = max((a.shape[0] for _, a in arrays.values()), default=1)
        rows = {
            field: Rows(container, path, member, tuple(a.shape), np.dtype(a.dtype))
            for field, (member, a) in arrays.items()
            if n > 1 and a.shape[0] == n
        }
        lazy = _replace_reads(view, rows, "")
        if not _layout.is_native(lazy):
            raise JumpcheckError(
                "a record checked as Dask arrays holds the spec's tree (no --map, no H5MD)", source=path
            )
        tree = _layout.native(lazy, path)
    finally:
        close()
    from .containers.json import check_texts
    from .limits import DEFAULT

    check_texts(tree, path, DEFAULT)
    return tree, rows, n


def _replace_reads(group: Group, rows: Mapping[str, Rows], where: str) -> Group:
    """The view with the arrays of ``rows`` read as their :class:`Rows` (nothing is read)."""
    from dataclasses import replace

    from .containers import _layout

    members: dict[str, Array | Group] = {}
    for name, member in group.members.items():
        field = f"{where}{name}"
        if isinstance(member, _layout.Group):
            members[name] = _replace_reads(member, rows, field + ".")
        elif field in rows:
            members[name] = replace(member, read=_constant(rows[field]))
        else:
            members[name] = replace(member, read=_eager(member))
    return _layout.Group(members, group.attrs)


def _constant(value: Any) -> Callable[[], Any]:
    return lambda: value


def _eager(member: Array) -> Callable[[], Any]:
    value = member.read()
    return lambda: value


def _filled(tree: Mapping[str, Any], values: Mapping[str, np.ndarray], where: str = "") -> dict[str, Any]:
    """The tree with each :class:`Rows` replaced by its part's rows."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        field = f"{where}{key}"
        if isinstance(value, Mapping):
            out[key] = _filled(value, values, field + ".")
        else:
            out[key] = values[field] if isinstance(value, Rows) else value
    return out


def _part_document(
    skeleton: dict[str, Any],
    fields: list[str],
    offset: int,
    source: str,
    models: tuple[str, ...],
    blocks: list[np.ndarray],
) -> Document:
    """The validated document of one part; a bad value's index is the record's."""
    from .documents import parse

    tree = _filled(skeleton, dict(zip(fields, blocks, strict=True)))
    try:
        return parse(tree, source, models)
    except JumpcheckError as err:
        if err.field in fields and err.index:
            raise JumpcheckError(
                err.message, source=source, field=err.field, index=(err.index[0] + offset, *err.index[1:])
            ) from None
        raise


def _read(rows: list[Rows], start: int, stop: int) -> list[np.ndarray]:
    """A part's rows of every array, read by the task that checks them (nothing travels between
    workers but the small tallies)."""
    return [r[start:stop] for r in rows]


def _prepare(
    skeleton: dict[str, Any],
    fields: list[str],
    offset: int,
    stop: int,
    source: str,
    models: tuple[str, ...],
    rows: list[Rows],
) -> tuple[float, JumpcheckError | None]:
    """First pass over a part: (its largest |X_t|², None), or (0, the error of its input)."""
    from .bodies import for_document
    from .invariance import largest_speed_squared

    try:
        with internal_errors(source):
            document = _part_document(skeleton, fields, offset, source, models, _read(rows, offset, stop))
            return largest_speed_squared(for_document(document).state(document)), None
    except JumpcheckError as err:
        return 0.0, err


def _first_of(
    a: tuple[float, JumpcheckError | None], b: tuple[float, JumpcheckError | None]
) -> tuple[float, JumpcheckError | None]:
    """The largest speed of two consecutive parts, and the first error."""
    return max(a[0], b[0]), a[1] if a[1] is not None else b[1]


def _tally(
    skeleton: dict[str, Any],
    fields: list[str],
    offset: int,
    stop: int,
    n: int,
    source: str,
    models: tuple[str, ...],
    options: Options,
    boosts: list[np.ndarray],
    rows: list[Rows],
) -> Any:
    """Second pass over a part: the engine's accumulators of its samples."""
    from .bodies import for_document
    from .engine import Span, evaluate_case

    with internal_errors(source):
        document = _part_document(skeleton, fields, offset, source, models, _read(rows, offset, stop))
        span = Span(n, offset, boosts, options.chunk_size)
        return evaluate_case(for_document(document), document, source=source, options=options, span=span)


def _reduce(items: list[Any], combine: Callable[[Any, Any], Any]) -> Any:
    """A balanced tree of ``combine`` tasks over ``items`` in order (left before right)."""
    from dask.delayed import delayed

    task = delayed(combine, pure=True)
    while len(items) > 1:
        pairs = [task(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
        items = pairs + ([items[-1]] if len(items) % 2 else [])
    return items[0]


def _compute(value: Any, client: Any) -> Any:
    if client is None:
        return value.compute(scheduler="threads")
    return client.compute(value).result()


def check_record(
    path: str | os.PathLike[str],
    *,
    client: Any = None,
    chunks_per_part: int = CHUNKS_PER_PART,
    model: Any = None,
    **kwargs: Any,
) -> Report:
    """Check one Zarr or HDF5 record as Dask arrays, a part of ``chunks_per_part`` engine chunks
    per task (see the module docstring); the Report is :func:`jumpcheck.check`'s, byte for byte.

    ``client``: a ``distributed.Client`` or a scheduler's address (none: Dask's threads here).
    Other keyword arguments are :func:`jumpcheck.check`'s (``chunk_size`` sets the engine's
    chunks). Bad input raises :class:`~jumpcheck.errors.JumpcheckError`, naming the record's
    sample where a part found it.
    """
    from .api import make_options
    from .documents import trusted_models
    from .errors import require

    require("dask", "dask", "check_record needs dask")  # before anything is read
    models = trusted_models(model)  # first: the options may name the models' check ids and supplies
    options = make_options(**kwargs)
    source = os.fspath(path)
    owned = False
    if client is not None:
        from .cluster import connect

        client, owned = connect(client)
    try:
        with internal_errors(source):
            return Report(cases=[_check(source, options, models, client, chunks_per_part)])
    finally:
        if owned:
            client.close()


def _check(
    source: str, options: Options, models: tuple[str, ...], client: Any, chunks_per_part: int
) -> CaseReport:
    from dask.delayed import delayed

    from .bodies import for_document
    from .engine import Span, evaluate_case, merge, whole_chunk
    from .invariance import default_boosts, speed_of

    if not os.path.exists(source):
        raise JumpcheckError("no such file", source=source)
    skeleton, rows, n = _skeleton(source, _container(source))
    fields = list(rows)
    chunk = whole_chunk(options.chunk_size)
    size = max(1, chunks_per_part) * chunk  # whole engine chunks: the single-process run's
    arrays = list(rows.values())
    offsets = list(range(0, n, size))
    # the record's first chunk, here: what the report takes from the document (name, body, agent)
    first = _part_document(skeleton, fields, 0, source, models, [r[0:chunk] for r in rows.values()])
    body = for_document(first)
    if body.line_element(body.state(first)) is not None:
        raise JumpcheckError(
            "a record with samples along a line (jump.l) is checked in one process: its "
            "line integral runs across the parts",
            source=source,
            field="jump.l",
        )
    prepare = delayed(_prepare, pure=True)
    checked = [prepare(skeleton, fields, o, min(n, o + size), source, models, arrays) for o in offsets]
    v2, error = _compute(_reduce(checked, _first_of), client)
    if error is not None:
        raise error
    boosts = default_boosts(None, options.boosts, v=speed_of(v2))
    tally = delayed(_tally, pure=True)
    tallies = [
        tally(skeleton, fields, o, min(n, o + size), n, source, models, options, boosts, arrays)
        for o in offsets
    ]
    merged = _compute(_reduce(tallies, merge), client)
    coordinate = _coordinate(first, rows, merged, n, options.per_sample)
    span = Span(n, 0, boosts, options.chunk_size, merged=merged, coordinate=coordinate)
    report = evaluate_case(body, first, source=source, options=options, span=span)
    assert isinstance(report, CaseReport), "a span with the merged tallies gives the report"
    return report


def _coordinate(
    first: Document, rows: Mapping[str, Rows], merged: Any, n: int, per_sample: bool
) -> tuple[str, Any] | None:
    """The record's coordinate (t, or l) where the report shows it: every sample with
    ``per_sample``, else the worst samples only (the others are zero pages, never touched)."""
    from .bodies import sample_coordinate

    found = sample_coordinate(first)
    if found is None:
        return None
    name = found[0]
    field = f"jump.{name}"
    if field not in rows:
        return found  # one value for every sample
    if per_sample:
        return name, np.asarray(rows[field][:], dtype=float)
    out = np.zeros(n)
    for accs in (merged.accs, merged.against, merged.alternatives):
        for acc in accs.values():
            out[acc.worst] = float(rows[field][acc.worst])
    return name, out


__all__ = [
    "CHUNKS_PER_PART",
    "Rows",
    "check_record",
]
