"""The only module that writes files: trees in any container, reports as text.

A write to a regular file is atomic: a temporary file in the target's
folder, then a rename, so an interrupted run never leaves a partial file
behind. What the target is decides how:

- a symbolic link is followed: its target is replaced, the link kept;
- a device or a FIFO (``-o /dev/stdout``) is written directly, never replaced;
- an existing file keeps its mode and (where permitted) its owner; one with
  several hard links is rewritten in place after the temporary file is
  complete, so that every link sees the new contents;
- SIGTERM and SIGINT during a write remove the temporary file; after SIGKILL,
  the next write to the same target removes what was left (the temporary
  file's name carries its process id).
"""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import IO, Any, NoReturn

from .containers import CONTAINERS, Container, by_suffix

#: the marker in temporary files' names: ``.{name}.jumpcheck-{pid}.tmp``
_TEMPORARY = ".jumpcheck-"


def _temporary(target: Path) -> Path:
    return target.with_name(f".{target.name}{_TEMPORARY}{os.getpid()}.tmp")


def _remove_stale(target: Path) -> None:
    """Remove temporary files of ``target`` left by processes that no longer exist."""
    prefix = f".{target.name}{_TEMPORARY}"
    with contextlib.suppress(OSError):
        for entry in os.scandir(target.parent):
            if not (entry.name.startswith(prefix) and entry.name.endswith(".tmp")):
                continue
            pid = entry.name[len(prefix) : -len(".tmp")]
            if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextmanager
def _interruptible() -> Iterator[None]:
    """SIGTERM raises SystemExit while the block runs (so that cleanup runs); SIGINT already
    raises KeyboardInterrupt. Only in the main thread, where signal handlers can be set."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminate(signum: int, frame: FrameType | None) -> NoReturn:
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def atomic_open(path: str | os.PathLike[str], *, text: bool = True) -> Iterator[IO[Any]]:
    """A handle to write ``path`` through (see the module docstring): a temporary file beside the
    target, put in its place when the block ends; a device or FIFO is written directly.

    If the block raises (a renderer fails half-way, the disk fills up, SIGTERM),
    the temporary file is removed and the target is left as it was. Text is
    UTF-8 and written as given (no newline translation).
    """
    mode: dict[str, Any] = {"mode": "w", "encoding": "utf-8", "newline": ""} if text else {"mode": "wb"}
    target = Path(os.path.realpath(path))
    try:
        existing = os.stat(target)
    except FileNotFoundError:
        existing = None
    if existing is not None and not stat.S_ISREG(existing.st_mode):
        with open(target, **mode) as handle:  # a device, a FIFO: nothing to replace
            yield handle
        return
    _remove_stale(target)
    tmp = _temporary(target)
    with _interruptible():
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            if existing is not None:
                os.chmod(tmp, stat.S_IMODE(existing.st_mode))
                with contextlib.suppress(OSError):  # only the owner's group, or root, may do this
                    os.chown(tmp, existing.st_uid, existing.st_gid)
            with os.fdopen(fd, **mode) as handle:
                yield handle
            if existing is not None and existing.st_nlink > 1:
                _copy_into(tmp, target)
                tmp.unlink()
            else:
                os.replace(tmp, target)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise


def refuse_inputs(
    output: str | os.PathLike[str] | None, inputs: Iterable[str | os.PathLike[str] | None]
) -> None:
    """Refuse to write ``output`` when it is one of ``inputs`` (files a run reads: documents,
    models, states, configurations), or resolves to one: the same file through a symbolic
    or a hard link, or a file inside an input directory (a Zarr store). Writing there would
    replace what was read with what was written (a document with its own report)."""
    from .errors import JumpcheckError
    from .readers import STDIN, split_group

    if output is None or os.fspath(output) == STDIN:
        return
    out = os.fspath(output)
    try:
        out_stat = os.stat(out)
    except OSError:
        out_stat = None
    if out_stat is not None and not (stat.S_ISREG(out_stat.st_mode) or stat.S_ISDIR(out_stat.st_mode)):
        return  # a device or a FIFO (-o /dev/stdout) is written, never replaced
    out_real = os.path.realpath(out)
    for item in inputs:
        if item is None or os.fspath(item) == STDIN:
            continue
        path = split_group(os.fspath(item))[0]
        try:
            in_stat = os.stat(path)
        except OSError:
            continue
        same = out_stat is not None and (out_stat.st_dev, out_stat.st_ino) == (in_stat.st_dev, in_stat.st_ino)
        inside = stat.S_ISDIR(in_stat.st_mode) and out_real.startswith(os.path.realpath(path) + os.sep)
        if same or inside:
            where = "is" if same else "is inside"
            raise JumpcheckError(
                f"{where} an input of this run ({path}): write the output elsewhere", source=out
            )


def _copy_into(source: Path, target: Path) -> None:
    """Rewrite ``target`` in place with ``source``'s bytes (its hard links see them)."""
    with open(source, "rb") as src, open(target, "r+b") as dst:
        dst.truncate(0)
        while block := src.read(1 << 20):
            dst.write(block)


def atomic_write(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    with atomic_open(path, text=False) as handle:
        handle.write(data)


def write_tree(
    tree: dict[str, Any], path: str | os.PathLike[str], container: Container | None = None
) -> None:
    """Write a tree in ``container`` (default: the one its suffix names, JSON when none does):
    through the container's own ``write(tree, path)`` when it has one (a Zarr store is a
    directory), else its ``dumps`` and an atomic write."""
    container = container or by_suffix(path) or CONTAINERS["json"]
    module = container.implementation(os.fspath(path))
    if hasattr(module, "write"):
        module.write(tree, path)
    else:
        atomic_write(path, module.dumps(tree))


__all__ = [
    "atomic_open",
    "atomic_write",
    "refuse_inputs",
    "write_tree",
]
