"""Batches: expand PATH arguments into files, check them serially or in worker processes.

A PATH may be a file (checked whatever its name), ``-`` (standard input), a
directory (every document below it, at any depth, hidden ones excepted: a
document is a file with a container's suffix, see :mod:`jumpcheck.containers`,
or a directory with the suffix of a container whose documents are directories,
``*.zarr``, which is not looked into), ``FILE::/GROUP`` (a group of a file)
or a glob pattern (the documents it matches, ``**`` matching any depth; a
directory it matches counts as the documents below it). A directory or a
pattern passes over the JSON reports jumpcheck wrote (known by their first
keys, see :func:`is_report`); named as a file, a report is read. Each
argument's files are sorted; arguments keep their order; a file named twice
is checked once. A directory or pattern that yields nothing is an
input error for that argument, and the others are still checked.

Results come back in that order whatever the number of workers, so a
parallel run reports exactly what a serial one does.
"""

from __future__ import annotations

import contextlib
import gc
import glob
import itertools
import os
import re
import stat
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

from .containers import directories, suffixes
from .documents import Loader
from .engine import Options, check_document, check_together, may_stack
from .errors import JumpcheckError, internal, internal_errors
from .readers import STDIN
from .report import CaseReport, InputError, RenderedCase, RenderedReport, Report

if TYPE_CHECKING:
    from concurrent.futures import Future

_GLOB_MAGIC = frozenset("*?[")

#: what a worker sends back of each case's report
T = TypeVar("T")

#: progress callback: (files done, files in the batch)
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class Expansion:
    """In argument order: the files to check, and an InputError for each argument
    (a directory, a pattern) that named none."""

    items: list[str | InputError]

    @property
    def paths(self) -> list[str]:
        return [item for item in self.items if isinstance(item, str)]

    @property
    def errors(self) -> list[InputError]:
        return [item for item in self.items if isinstance(item, InputError)]


def _is_document(name: str) -> bool:
    return name.lower().endswith(suffixes())


#: how a JSON report of jumpcheck's begins (docs/reference/spec.md §7: its first keys, in its order)
_REPORT_START = re.compile(
    rb'\A\s*\{\s*"tool"\s*:\s*"jumpcheck"\s*,\s*"version"\s*:\s*"[^"\\]{0,100}"\s*,'
    rb'\s*"report_format"\s*:'
)


def is_report(path: str) -> bool:
    """Whether ``path`` is a JSON report jumpcheck wrote (known by its content, whatever its
    name): a folder or pattern passes over such files, so a report written among the
    documents is not read back as one on the next run."""
    if not path.lower().endswith(".json"):
        return False
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            return False
        with open(path, "rb") as handle:
            return _REPORT_START.match(handle.read(512)) is not None
    except OSError:
        return False


def _is_document_directory(path: str) -> bool:
    """A directory that is one document (a Zarr store), not a folder of them."""
    return os.fspath(path).rstrip("/" + os.sep).lower().endswith(directories()) if directories() else False


def _inside_document_directory(path: str) -> bool:
    parents = os.path.normpath(path).split(os.sep)[:-1]
    return any(_is_document_directory(p) for p in parents)


def _documents_below(folder: str) -> list[str]:
    """Every document below ``folder``; hidden files and folders are passed over, as glob does.
    A directory that is a document (``*.zarr``) is one, and is not looked into."""
    found: list[str] = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        found.extend(os.path.join(root, d) for d in dirs if _is_document_directory(d))
        dirs[:] = [d for d in dirs if not _is_document_directory(d)]
        found.extend(
            path
            for f in files
            if _is_document(f) and not f.startswith(".") and not is_report(path := os.path.join(root, f))
        )
    return sorted(found)


def _expand_one(arg: str) -> list[str] | InputError:
    if arg == STDIN or os.path.isfile(arg) or (_is_document_directory(arg) and os.path.isdir(arg)):
        return [arg]
    if os.path.isdir(arg):
        found = _documents_below(arg)
        return found or InputError(arg, f"no documents ({', '.join(suffixes())}) in this directory")
    if _GLOB_MAGIC & set(arg):
        found = []
        for match in sorted(glob.glob(arg, recursive=True)):
            if _inside_document_directory(match):
                continue  # the metadata of a Zarr store (zarr.json) is no document of its own
            if os.path.isdir(match) and _is_document_directory(match):
                found.append(match)
            elif os.path.isdir(match):
                found.extend(_documents_below(match))
            elif _is_document(match) and not is_report(match):
                found.append(match)
        return found or InputError(arg, "no files match this pattern")
    return [arg]  # does not exist: reading it reports "no such file"


def _identity(path: str, folders: dict[str, str]) -> str:
    """What tells two names of one file apart: its real path (``folders``: the real paths of
    the folders met so far, each resolved once for all its files rather than once a file)."""
    if path == STDIN:
        return path
    folder, name = os.path.split(path)
    if name in ("", ".", "..") or os.path.islink(path):
        return os.path.realpath(path)
    real = folders.get(folder)
    if real is None:
        real = folders[folder] = os.path.realpath(folder)
    return os.path.join(real, name)


def expand(args: Iterable[str | os.PathLike[str]]) -> Expansion:
    """The files named by PATH arguments (see the module docstring)."""
    items: list[str | InputError] = []
    seen: set[str] = set()
    folders: dict[str, str] = {}
    for arg in (os.fspath(a) for a in args):
        result = _expand_one(arg)
        if isinstance(result, InputError):
            items.append(result)
            continue
        for path in result:
            key = _identity(path, folders)
            if key not in seen:
                seen.add(key)
                items.append(path)
    return Expansion(items)


def check_file(path: str, options: Options, loader: Loader | None = None) -> CaseReport | InputError:
    """One file's CaseReport, or the InputError that says why it could not be checked."""
    try:
        with internal_errors(path):
            doc, source = (loader or Loader())(path)
            return check_document(doc, source, options)
    except JumpcheckError as err:
        return InputError(path, err.with_source(path).located())


def worker_count(jobs: int) -> int:
    """``jobs``, with 0 meaning every CPU this process may use."""
    if jobs < 0:
        raise JumpcheckError(f"must be 0 (every CPU) or more, got {jobs}", field="jobs")
    if jobs:
        return jobs
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        return os.cpu_count() or 1


def _run(
    paths: list[str],
    options: Options,
    loader: Loader,
    jobs: int,
    progress: Progress | None,
    client: Any = None,
) -> Iterator[CaseReport | InputError]:
    """The result of each path, in order (one task per file on ``client``'s Dask cluster, if given)."""
    if client is not None:
        from functools import partial

        from .cluster import run_files  # only runs on a cluster import dask

        yield from run_files(paths, partial(check_file, options=options, loader=loader), client, progress)
        return
    total = len(paths)
    workers = min(worker_count(jobs), total)
    if workers <= 1:
        done = 0
        for start in range(0, total, SERIAL_FILES):
            task = paths[start : start + SERIAL_FILES]
            for result in check_files(task, options, loader):
                done += 1
                if progress:
                    progress(done, total)
                yield result
        return
    yield from _run_pool(paths, options, loader, workers, progress, _as_is)


def _as_is(case: CaseReport) -> CaseReport:
    """A case's report as a worker sends it back when nothing is rendered there."""
    return case


#: files checked together in a serial run (read, then checked: :func:`check_files`)
SERIAL_FILES = 256

#: files per task of a worker pool at most: a task's cost (pickling the options and the
#: loader, a round trip through the pool's queues) is paid once for its files, whose small
#: documents are checked together, while a batch still makes several tasks per worker to even
#: the load
CHUNK_FILES = 256


def _tasks(paths: list[str], workers: int) -> list[list[str]]:
    """The paths in consecutive tasks of at most CHUNK_FILES, about eight per worker (standard
    input, which workers do not have, is a task of its own, read here)."""
    size = max(1, min(CHUNK_FILES, -(-len(paths) // (8 * workers))))
    tasks: list[list[str]] = []
    for path in paths:
        if path == STDIN:
            tasks += [[path], []]
        elif not tasks or len(tasks[-1]) >= size:
            tasks.append([path])
        else:
            tasks[-1].append(path)
    return [task for task in tasks if task]


def check_files(paths: list[str], options: Options, loader: Loader) -> list[CaseReport | InputError]:
    """The results of several files, in order (a task of a worker pool, or of a serial run):
    each file is read on its own (one that fails is an InputError and changes no other's
    result); small documents of one layout are then checked together
    (:func:`jumpcheck.engine.check_together`), each report exactly the one :func:`check_file`
    gives."""
    with fewer_collections():
        loaded: list[tuple[Any, str] | CaseReport | InputError] = []
        for path in paths:
            read = _read(path, loader)
            # one that is checked alone is checked now: the task holds no large document
            if not isinstance(read, InputError) and not may_stack(read[0]):
                loaded.append(_check_loaded(path, *read, options))
            else:
                loaded.append(read)
        documents = [item for item in loaded if isinstance(item, tuple)]
        checked = iter(check_together(documents, options) if documents else [])
    results: list[CaseReport | InputError] = []
    for path, item in zip(paths, loaded, strict=True):
        if not isinstance(item, tuple):
            results.append(item)
            continue
        report = next(checked)
        results.append(report if report is not None else _check_loaded(path, *item, options))
    return results


#: objects allocated between two collections of the youngest generation while a batch is read
#: and checked (Python's default is 700): its trees, documents and reports are many small objects
#: that live to its end, and every full collection walks all of them again (the 2,000 files of
#: benchmarks/bench_small_files.py take 14 % less CPU)
GC_THRESHOLD = 100_000


@contextlib.contextmanager
def fewer_collections() -> Iterator[None]:
    """Collect reference cycles less often while a batch is read and checked (it makes almost
    none; memory is freed by reference counting); the thresholds are restored afterwards."""
    before = gc.get_threshold()
    gc.set_threshold(max(before[0], GC_THRESHOLD), *before[1:])
    try:
        yield
    finally:
        gc.set_threshold(*before)


def _read(path: str, loader: Loader) -> tuple[Any, str] | InputError:
    """A file's validated document and source label, or the InputError that says why not."""
    try:
        with internal_errors(path):
            document: tuple[Any, str] = loader(path)
            return document
    except JumpcheckError as err:
        return InputError(path, err.with_source(path).located())


def _check_loaded(path: str, document: Any, source: str, options: Options) -> CaseReport | InputError:
    """:func:`check_file` of a document read already."""
    try:
        with internal_errors(path):
            return check_document(document, source, options)
    except JumpcheckError as err:
        return InputError(path, err.with_source(path).located())


def _shaped(
    paths: list[str], options: Options, loader: Loader, shape: Callable[[CaseReport], T]
) -> list[T | InputError]:
    """A worker's task: :func:`check_files`, each case's report then as ``shape`` makes it (the
    report itself, or its part of the output: :class:`jumpcheck.render.CaseParts`)."""
    return [r if isinstance(r, InputError) else shape(r) for r in check_files(paths, options, loader)]


def _run_pool(
    paths: list[str],
    options: Options,
    loader: Loader,
    workers: int,
    progress: Progress | None,
    shape: Callable[[CaseReport], T],
) -> Iterator[T | InputError]:
    """The result of each path, in order, from a pool of ``workers`` processes started once;
    the files go to them in consecutive tasks of several files each (:func:`_tasks`), and each
    case's report comes back as ``shape`` makes it in the worker."""
    total = len(paths)
    counter = itertools.count(1)  # next() on it is atomic: callbacks run in the pool's thread

    def tick(files: int) -> None:
        for _ in range(files):
            done = next(counter)
            if progress:
                progress(done, total)

    def ticker(files: int) -> Callable[[Future[Any]], None]:
        return lambda _: tick(files)

    from concurrent.futures import ProcessPoolExecutor  # only parallel runs pay its import
    from concurrent.futures.process import BrokenProcessPool

    tasks = _tasks(paths, workers)
    with ProcessPoolExecutor(max_workers=workers, mp_context=_context()) as pool:
        futures: list[Future[list[T | InputError]] | None] = []
        try:
            for task in tasks:
                # worker processes have no standard input: read "-" here
                future = None if task == [STDIN] else pool.submit(_shaped, task, options, loader, shape)
                if future is not None:
                    future.add_done_callback(ticker(len(task)))
                futures.append(future)
            for task, future in zip(tasks, futures, strict=True):
                if future is None:
                    result = _shape(check_file(STDIN, options, loader), shape)
                    tick(1)
                    yield result
                    continue
                try:
                    yield from future.result()
                except BrokenProcessPool:
                    # a worker died (killed, out of memory, a crash in a library): check the files
                    # the pool still owed one by one, each in a process of its own
                    for path in task:
                        yield _shape(_alone(path, options, loader), shape)
        except BaseException:
            for future in futures:
                if future is not None:
                    future.cancel()
            raise


def _context() -> Any:
    """How the pool's workers start: forked on Linux when this process runs no other thread
    (a forked worker has jumpcheck and numpy imported already: a pool of two starts in about
    0.04 s, against 0.34 s from a fork server that preloads jumpcheck, the start Python 3.14
    makes the default on Linux, and 0.55 s spawned), else the platform's default (forking a
    process whose other threads may hold locks can deadlock the child; macOS does not fork
    safely at all)."""
    import multiprocessing
    import sys
    import threading

    if sys.platform.startswith("linux") and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return None


def _shape(result: CaseReport | InputError, shape: Callable[[CaseReport], T]) -> T | InputError:
    return result if isinstance(result, InputError) else shape(result)


def _alone(path: str, options: Options, loader: Loader) -> CaseReport | InputError:
    """Check one file in a fresh worker process of its own: if that process dies too, the file
    is the one that kills it, and it is recorded as an internal error."""
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    with ProcessPoolExecutor(max_workers=1, mp_context=_context()) as pool:
        try:
            return pool.submit(check_file, path, options, loader).result()
        except BrokenProcessPool as err:
            return InputError(path, internal(RuntimeError(f"the process checking it died ({err})")).message)


def check_batch(
    args: Iterable[str | os.PathLike[str]] | Expansion,
    options: Options,
    loader: Loader | None = None,
    *,
    jobs: int = 1,
    progress: Progress | None = None,
    client: Any = None,
) -> Report:
    """Expand ``args`` (unless they are an :class:`Expansion` already) and check every file;
    unreadable ones become ``errors`` entries.

    ``jobs`` worker processes (0: one per CPU), or one task per file on a Dask cluster:
    ``client`` is a ``distributed.Client`` or a scheduler's address (:mod:`jumpcheck.cluster`;
    ``jobs`` is then unused). The Report is the same for any ``jobs`` and on any cluster.
    ``progress(done, total)`` is called as files finish.
    """
    expansion = args if isinstance(args, Expansion) else expand(args)
    owned = None
    if client is not None:
        from .cluster import connect

        client, owned = connect(client)
    try:
        with fewer_collections():
            return _report(
                expansion, _run(expansion.paths, options, loader or Loader(), jobs, progress, client)
            )
    finally:
        if owned:
            client.close()


def render_batch(
    expansion: Expansion,
    options: Options,
    loader: Loader,
    parts: Callable[[CaseReport], RenderedCase],
    *,
    jobs: int,
    progress: Progress | None = None,
) -> RenderedReport:
    """:func:`check_batch` in ``jobs`` worker processes (0: one per CPU) that send back each
    case's part of the output, ``parts(case)`` (:meth:`jumpcheck.render.Renderer.parts`), in
    place of its report; a renderer writes the RenderedReport as it writes the Report (a
    file read here, standard input or one checked again after a worker died, is rendered here)."""
    paths = expansion.paths
    workers = min(worker_count(jobs), len(paths))
    with fewer_collections():
        if workers <= 1:
            serial = _run(paths, options, loader, 1, progress)
            results: Iterator[RenderedCase | InputError] = (_shape(r, parts) for r in serial)
        else:
            results = _run_pool(paths, options, loader, workers, progress, parts)
        cases, errors = _collect(expansion, results)
    return RenderedReport(cases, errors)


def _collect(expansion: Expansion, results: Iterator[T | InputError]) -> tuple[list[T], list[InputError]]:
    """The cases and the errors, in the order of the expansion's items."""
    cases: list[T] = []
    errors: list[InputError] = []
    for item in expansion.items:
        result = next(results) if isinstance(item, str) else item
        if isinstance(result, InputError):
            errors.append(result)
        else:
            cases.append(result)
    return cases, errors


def _report(expansion: Expansion, results: Iterator[CaseReport | InputError]) -> Report:
    return Report(*_collect(expansion, results))


__all__ = ["Expansion", "check_batch", "check_file", "check_files", "expand", "render_batch", "worker_count"]
