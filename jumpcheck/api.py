"""The library's entry points: load documents, check them, get a Report."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Any

from .batch import check_batch
from .bodies import all_check_ids, all_supplies
from .documents import Loader
from .engine import DEFAULT_CHUNK, INVARIANCE, OVER, Options, check_document
from .errors import JumpcheckError, internal_errors
from .limits import DEFAULT, Limits
from .quantities import (
    Ambiguous,
    SupplyInfo,
    check_ids,
    declarable,
    parse_agent,
    parse_boosts,
    parse_declarations,
)
from .report import Report
from .tolerances import ToleranceLayer

if TYPE_CHECKING:
    from .extraction import Extraction
    from .extraction.sheet import SheetExtraction
    from .extraction.tip import TipExtraction

Source = str | os.PathLike[str] | Mapping[str, Any] | Any

#: the verdicts beside the bodies' checks that --skip, --only and tolerances may name
INVARIANCE_CHECKS = ("galilean", "rotation", "coordinates")


def known_check_ids() -> set[str]:
    """Every check id of every body, and the invariance verdicts (``galilean``, ``rotation``)."""
    return all_check_ids() | set(INVARIANCE_CHECKS)


def declarable_supplies() -> dict[str, SupplyInfo | Ambiguous]:
    """Every supply a document or the command line may declare, by name (any body's)."""
    return declarable(all_supplies())


def make_options(
    *,
    rtol: float | None = None,
    atol: float | None = None,
    check_tolerances: Mapping[str, tuple[float | None, float | None]] | None = None,
    expect: Mapping[str, Any] | Iterable[str] | None = None,
    skip: Iterable[str] = (),
    only: Iterable[str] = (),
    boosts: Iterable[Any] = (),
    per_sample: bool = False,
    chunk_size: int = DEFAULT_CHUNK,
    config: ToleranceLayer | None = None,
    config_expect: Mapping[str, Any] | None = None,
    agent: Any = None,
    passive: bool | None = None,
    invariance: str = "sampled",
    config_agent: Any = None,
    config_passive: bool | None = None,
    strict: bool = False,
    over: str | None = None,
) -> Options:
    """Options from keyword arguments (as :func:`check` takes them).

    ``rtol``, ``atol``, ``check_tolerances`` and ``expect`` are the command
    line's layer, above a file's own ``tolerance`` block and ``supplies``;
    ``config`` and ``config_expect`` are the configuration's, below them.
    ``expect`` is a mapping (``{"P": 0, "E": 0.5}``) or the command line's
    ``NAME=V,...`` texts. ``agent`` (who applies -P: ``"plus"``, ``"minus"``,
    ``"mean"``, ``"discontinuity"`` or a velocity) and ``passive`` override a
    file's ``jump.agent`` and ``jump.passive``; ``invariance="all"`` boosts
    every sample instead of the subsample of docs/reference/spec.md §4.
    """
    skip, only = tuple(skip), tuple(only)
    named = (*skip, *only, *(check_tolerances or {}))
    if named:  # every body is imported only when check ids need validating
        known = known_check_ids()
        check_ids(skip, known, field="skip")
        check_ids(only, known, field="only")
        check_ids(check_tolerances or {}, known, field="check_tolerances")
    supplies = declarable_supplies() if (expect or config_expect) else {}
    return Options(
        cli_tolerance=ToleranceLayer(rtol, atol, dict(check_tolerances or {})),
        config_tolerance=config or ToleranceLayer(),
        expect=parse_declarations(expect, supplies) if expect else {},
        config_expect=parse_declarations(config_expect, supplies) if config_expect else {},
        skip=frozenset(skip),
        only=frozenset(only),
        boosts=parse_boosts(boosts),
        per_sample=per_sample,
        chunk_size=chunk_size,
        agent=parse_agent(agent) if agent is not None else None,
        passive=passive,
        invariance=_choice(invariance, INVARIANCE, "invariance"),
        config_agent=parse_agent(config_agent) if config_agent is not None else None,
        config_passive=config_passive,
        strict=strict,
        over=None if over is None else _choice(over, OVER, "over"),
    )


def _choice(value: str, choices: tuple[str, ...], field: str) -> str:
    if value not in choices:
        raise JumpcheckError(f"must be one of {', '.join(choices)}, got {value!r}", field=field)
    return value


def _models(model: Any) -> tuple[str, ...]:
    """The models a check is given (see :func:`jumpcheck.documents.trusted_models`)."""
    from .documents import trusted_models

    return trusted_models(model)


def loader(
    extraction: Any = None,
    mapping: Any = None,
    *,
    limits: Limits = DEFAULT,
    strict: bool = False,
    model: Any = None,
) -> Loader:
    """The documents.Loader of :func:`check`: field documents extracted with ``extraction``,
    files and Datasets in other layouts read through ``mapping``, files read within ``limits``."""
    from .containers._layout import RoleMap

    roles = RoleMap.of(mapping) if mapping is not None else None
    return Loader(extraction, limits, strict, _models(model), roles)


def check(
    document: Source,
    *,
    extraction: Any = None,
    mapping: Any = None,
    limits: Limits = DEFAULT,
    model: Any = None,
    **kwargs: Any,
) -> Report:
    """Check one document and return its Report.

    ``document`` is a path (JSON, NPZ, HDF5, Zarr, netCDF; ``FILE::/GROUP``),
    a tree (nested dicts of numpy arrays, as the spec's document), an
    ``xarray.Dataset`` or ``DataTree``, a document model, or a validated
    document. Keyword arguments are those of :func:`make_options`: ``rtol``,
    ``atol``, ``check_tolerances`` ({id: (rtol, atol)}), ``expect`` ({"P": 0,
    "E": 0}), ``skip``, ``only``, ``boosts``, ``per_sample``, ``chunk_size``,
    ``agent``, ``passive``, ``invariance``, ``strict``, ``over`` ("record":
    declared supplies against record means, by the equivalence rule, and per-frame checks on
    measured data by their count of frames; "sample": every sample decides; default: "record"
    for documents extracted from fields, else "sample", docs/reference/spec.md §9); ``extraction``
    (:class:`jumpcheck.extraction.Settings` or a dict of them, for field
    documents), ``mapping`` (roles to names, for files and Datasets in other
    layouts: ``{"X": "position", "X_t": "velocity", "sigma": "tension"}``) and
    ``limits`` (:class:`jumpcheck.limits.Limits`). ``model``, for documents
    with body ``"model"``: a built-in model's name or a model file's path
    (trusted: it is imported), or several (a document may name any of them or
    a built-in model; one that names none is read as the first). Bad input
    raises :class:`~jumpcheck.errors.JumpcheckError`, and nothing else does:
    an unexpected exception is reported as one (an internal error, to report).
    """
    with internal_errors():
        # the models first: the options may name their check ids and supplies
        models = _models(model)
    options = make_options(**kwargs)
    with internal_errors():
        load = loader(extraction, mapping, limits=limits, strict=options.strict, model=models)
        doc, source = load(document)
        return Report(cases=[check_document(doc, source, options)])


def extract(
    document: Source,
    settings: Any = None,
    *,
    mapping: Any = None,
    limits: Limits = DEFAULT,
    model: Any = None,
) -> Extraction | TipExtraction | SheetExtraction:
    """The one-sided limits of a field document, with their uncertainties (:mod:`jumpcheck.extraction`).

    ``document``: a path (any container, ``FILE::/GROUP``), a tree, an xarray Dataset or a
    validated field document; ``settings``: :class:`jumpcheck.extraction.Settings`, a dict of
    them (``{"window": 20, "frames": "44:302"}``) or None (the body's defaults); ``mapping``:
    roles to names for files and Datasets in other layouts; ``model`` as for :func:`check` (a
    model's field document may name a built-in model). Returns an
    :class:`~jumpcheck.extraction.Extraction` (``.tree``, ``.info``); bad input raises
    :class:`~jumpcheck.errors.JumpcheckError`."""
    from .documents import extraction

    with internal_errors():
        return extraction(document, settings, mapping, limits, model)


def check_many(
    paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
    *,
    jobs: int = 1,
    progress: Callable[[int, int], None] | None = None,
    extraction: Any = None,
    mapping: Any = None,
    limits: Limits = DEFAULT,
    model: Any = None,
    client: Any = None,
    **kwargs: Any,
) -> Report:
    """Check a batch: files, directories (every document below) and glob patterns.

    Arguments keep their order, each one's files are sorted, duplicates are
    checked once. A file that cannot be read, or a directory or pattern that
    names no file, becomes an entry of ``errors`` and the others are still
    checked. ``jobs`` worker processes (0: one per CPU) give the same Report
    as a serial run; so does ``client``, a ``distributed.Client`` or a Dask
    scheduler's address (``"tcp://host:8786"``; ``jumpcheck[dask]``), which
    checks each file as one task on that cluster. ``progress(done, total)`` is
    called as files finish. Other keyword arguments are those of :func:`check`. No configuration file
    is read: that is the command line's business (see :mod:`jumpcheck.config`).
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    models = _models(model)  # first: the options may name their check ids and supplies
    options = make_options(**kwargs)
    load = loader(extraction, mapping, limits=limits, strict=options.strict, model=models)
    return check_batch(paths, options, load, jobs=jobs, progress=progress, client=client)


__all__ = [
    "INVARIANCE_CHECKS",
    "Source",
    "check",
    "check_many",
    "declarable_supplies",
    "extract",
    "known_check_ids",
    "loader",
    "make_options",
]
