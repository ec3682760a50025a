"""The library's entry points: load documents, check them, get a Report."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from .documents import body_of, load, parse
from .engine import DEFAULT_CHUNK, Options, evaluate_case
from .errors import JumpcheckError
from .extract import Settings as ExtractSettings
from .extract import extract
from .models.fields import is_fields
from .report import Report
from .tolerances import ToleranceLayer

Source = str | os.PathLike[str] | Mapping[str, Any] | Any


def _document(item: Source, settings: ExtractSettings | None = None) -> tuple[Any, str]:
    """(validated jump document, source label) of a path, a tree or a document.

    A field document is extracted on the fly (with ``settings``); the jump
    document then carries the extraction record, which the report shows.
    """
    if isinstance(item, (str, os.PathLike)):
        doc, source = load(item), os.fspath(item)
    elif isinstance(item, Mapping):
        doc, source = parse(dict(item), "<document>"), "<document>"
    elif hasattr(item, "model_dump"):  # an instance of a generated pydantic model
        doc, source = parse(item.model_dump(exclude_none=True), "<document>"), "<document>"
    else:
        doc, source = item, "<document>"
    if is_fields(doc):
        tree = extract_document(doc, source, settings)
        tree["extraction"]["on_the_fly"] = True
        doc = parse(tree, source)
    return doc, source


def extract_document(
    document, source: str, settings: ExtractSettings | None = None
) -> dict[str, Any]:
    """The jump-state tree extracted from a validated field document (uncertainties included)."""
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            result = extract(document, settings)
    except JumpcheckError as err:
        raise err.with_source(source) from None
    result.tree["extraction"]["source"] = source
    return result.tree


def extract_path(
    path: str | os.PathLike[str], settings: ExtractSettings | None = None
) -> dict[str, Any]:
    """Read the field document at ``path`` and return its extracted jump-state tree."""
    source = os.fspath(path)
    doc = load(source)
    if not is_fields(doc):
        raise JumpcheckError(
            f"expected a field document (kind 'fields'), got kind {doc.kind!r}",
            source=source,
            field="kind",
        )
    return extract_document(doc, source, settings)


def _expect(expect: Mapping[str, Any] | None) -> dict[str, np.ndarray]:
    from ._arrays import coerce

    out = {}
    for name, value in (expect or {}).items():
        kind = "scalar" if name == "E" else "vector"
        if name not in ("P", "E", "R"):
            raise JumpcheckError(f"unknown supply {name!r} (expected P, E or R)", field="expect")
        value = np.asarray(value, dtype=float)
        if kind == "vector" and value.size == 1:
            value = np.full(3, value.item())  # P=0: every component
        if kind == "scalar" and value.size == 1:
            value = value.reshape(())
        out[name] = coerce(value, kind)
    return out


def known_check_ids() -> set[str]:
    """Every check id of every body, and the invariance verdicts (``galilean``, ``rotation``)."""
    from .bodies import all_check_ids

    return all_check_ids() | {"galilean", "rotation"}


def make_options(
    *,
    rtol: float | None = None,
    atol: float | None = None,
    check_tolerances: Mapping[str, tuple[float | None, float | None]] | None = None,
    expect: Mapping[str, Any] | None = None,
    skip: Iterable[str] = (),
    only: Iterable[str] = (),
    boosts: Iterable[Iterable[float]] = (),
    per_sample: bool = False,
    chunk_size: int = DEFAULT_CHUNK,
    config: ToleranceLayer | None = None,
    config_expect: Mapping[str, Any] | None = None,
    extraction: ExtractSettings | None = None,
) -> Options:
    """Options from keyword arguments (as :func:`check` takes them).

    ``rtol``, ``atol``, ``check_tolerances`` and ``expect`` are the command
    line's layer, above a file's own ``tolerance`` block and ``supplies``;
    ``config`` and ``config_expect`` are the configuration's, below them.
    """
    named = (*skip, *only, *(check_tolerances or {}))
    known = known_check_ids() if named else set()  # importing every body only when needed
    for check_id in named:
        if check_id not in known:
            raise JumpcheckError(
                f"unknown check id {check_id!r} (known: {', '.join(sorted(known))})"
            )
    return Options(
        cli_tolerance=ToleranceLayer(rtol, atol, dict(check_tolerances or {})),
        config_tolerance=config or ToleranceLayer(),
        expect=_expect(expect),
        config_expect=_expect(config_expect),
        skip=frozenset(skip),
        only=frozenset(only),
        boosts=tuple(tuple(float(c) for c in b) for b in boosts),
        per_sample=per_sample,
        chunk_size=chunk_size,
        extraction=extraction,
    )


def check_document(document, source: str, options: Options):
    """The CaseReport of one validated document."""
    return evaluate_case(body_of({"body": document.body}), document, source=source, options=options)


def check(document: Source, **kwargs: Any) -> Report:
    """Check one document (a path, a parsed tree or a document model) and return its Report.

    Keyword arguments are those of :func:`make_options`: ``rtol``, ``atol``,
    ``check_tolerances`` ({id: (rtol, atol)}), ``expect`` ({"P": 0, "E": 0}),
    ``skip``, ``only``, ``boosts``, ``per_sample``, ``chunk_size``,
    ``extraction`` (:class:`jumpcheck.extract.Settings`, for field documents).
    Bad input raises :class:`~jumpcheck.errors.JumpcheckError`.
    """
    options = make_options(**kwargs)
    doc, source = _document(document, options.extraction)
    return Report(cases=[check_document(doc, source, options)])


def check_many(
    paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
    *,
    jobs: int = 1,
    progress: Callable[[int, int], None] | None = None,
    **kwargs: Any,
) -> Report:
    """Check a batch: files, directories (every ``*.json``/``*.npz`` below) and glob patterns.

    Arguments keep their order, each one's files are sorted, duplicates are
    checked once. A file that cannot be read, or a directory or pattern that
    names no file, becomes an entry of ``errors`` and the others are still
    checked. ``jobs`` worker processes (0: one per CPU) give the same Report
    as a serial run. ``progress(done, total)`` is called as files finish.
    Other keyword arguments are those of :func:`check`. No configuration file
    is read: that is the command line's business (see :mod:`jumpcheck.config`).
    """
    from .batch import check_batch

    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    return check_batch(paths, make_options(**kwargs), jobs=jobs, progress=progress)
