"""Batches on a Dask cluster (``jumpcheck[dask]``): one task per file, reports as a serial run's.

``--scheduler ADDRESS`` (or ``check_many(..., client=...)``) sends each file to
a ``dask.distributed`` worker as one task, :func:`jumpcheck.batch.check_file`
with the batch's options and loader (plain frozen values, pickled with the
task). Results come back in the batch's order whatever order the workers
finish in, so the report is the serial run's; a file that cannot be read is
an error entry, as it is serially; a file whose worker dies on every try
(``distributed`` retries a task on another worker when one is lost) is
recorded as an internal error and the others are checked. Standard input is
read here, in the client.

Dask is imported only by this module, and this module only when a scheduler
is asked for.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from .errors import JumpcheckError, internal
from .readers import STDIN
from .report import CaseReport, InputError

#: how long a scheduler may take to answer before ``--scheduler`` gives up (seconds)
CONNECT_TIMEOUT = 10


def _distributed() -> Any:
    from .errors import require

    return require("distributed", "dask", "a scheduler needs dask.distributed", field="scheduler")


def connect(scheduler: Any) -> tuple[Any, bool]:
    """``(client, owned)``: a ``distributed.Client`` given as it is (not owned), or one connected to
    a scheduler's address (``tcp://host:8786``; owned: the caller closes it). An address that
    does not answer within CONNECT_TIMEOUT seconds is a JumpcheckError of one line."""
    distributed = _distributed()
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    if not isinstance(scheduler, str) or not scheduler:
        what = f"expected a scheduler's address or a Client, got {scheduler!r}"
        raise JumpcheckError(what, field="scheduler")
    _probe(scheduler)
    try:
        return distributed.Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False), True
    except Exception as err:  # whatever answered is not a scheduler we can use: one line
        _forget(err, distributed)
        text = " ".join(str(err).split()) or type(err).__name__
        if len(text) > 160:
            text = text[:157] + "..."
        raise JumpcheckError(f"cannot reach the scheduler {scheduler}: {text}", field="scheduler") from None


#: the largest first message a Dask scheduler sends (its handshake: a few hundred bytes)
HANDSHAKE_BYTES = 1 << 20


def _probe(scheduler: str) -> None:
    """Before distributed connects (and allocates whatever the first 8 bytes it reads say): a
    ``tcp://`` address must answer within CONNECT_TIMEOUT with the length of a Dask handshake.
    A Dask server writes its handshake as soon as it accepts; anything else (an HTTP server,
    a silent port) is a JumpcheckError of one line."""
    import socket
    import struct

    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(scheduler)
        if scheme != "tcp":
            return  # tls://, inproc://, ucx://: distributed's own checks
        host, port = parse_host_port(location)
    except (ValueError, TypeError) as err:
        raise JumpcheckError(f"not a scheduler's address ({err})", field="scheduler") from None
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT) as probe:
            header = b""
            while len(header) < 8:
                chunk = probe.recv(8 - len(header))
                if not chunk:
                    break
                header += chunk
    except OSError as err:
        what = f"no answer within {CONNECT_TIMEOUT:g} s" if isinstance(err, TimeoutError) else err.strerror
        what = what or type(err).__name__
        raise JumpcheckError(f"cannot reach the scheduler {scheduler}: {what}", field="scheduler") from None
    length = struct.unpack("<Q", header)[0] if len(header) == 8 else 0
    if not 0 < length <= HANDSHAKE_BYTES:
        raise JumpcheckError(
            f"cannot reach the scheduler {scheduler}: what answers there is not a Dask scheduler",
            field="scheduler",
        )


def _forget(err: BaseException, distributed: Any) -> None:
    """The Client whose constructor raised ``err`` would, when collected, wait 20 s to close
    and print a traceback: close it briefly here, and make its ``__del__`` do nothing."""
    tb = err.__traceback__
    while tb is not None:
        client = tb.tb_frame.f_locals.get("self")
        if isinstance(client, distributed.Client):
            try:
                client.close(timeout=1)
            except Exception:  # a client that never connected may not close cleanly
                pass
            client._Client__loop = None
            return
        tb = tb.tb_next


def _died(path: str, err: BaseException) -> InputError:
    return InputError(path, internal(RuntimeError(f"the worker checking it died ({err})")).message)


def run_files(
    paths: list[str],
    check: Callable[[str], CaseReport | InputError],
    client: Any,
    progress: Callable[[int, int], None] | None = None,
) -> Iterator[CaseReport | InputError]:
    """The result of each path, in order: ``check(path)`` as one task on ``client``'s cluster (a
    picklable callable: :func:`jumpcheck.batch.check_file` with the batch's options and loader);
    ``progress(done, total)`` as files finish (in the order they finish).

    A task whose worker died (on every try ``distributed`` allows) may only have shared the
    worker with the file that killed it: once the others are done, each such file is tried
    again alone, and a file that kills its worker then too is recorded as an internal error.
    """
    distributed = _distributed()
    total = len(paths)
    futures = {i: client.submit(check, path, pure=False) for i, path in enumerate(paths) if path != STDIN}
    by_key = {f.key: i for i, f in futures.items()}
    results: dict[int, CaseReport | InputError] = {}
    suspects: list[int] = []
    done, following = 0, 0

    def finished(i: int, result: CaseReport | InputError) -> None:
        nonlocal done
        results[i] = result
        done += 1
        if progress:
            progress(done, total)

    try:
        for i, path in enumerate(paths):
            if path == STDIN:  # workers have no standard input: read it here
                finished(i, check(path))
        for future in distributed.as_completed(list(futures.values()), loop=client.loop):
            i = by_key[future.key]
            try:
                finished(i, future.result())
            except distributed.KilledWorker:
                suspects.append(i)
                continue
            except Exception as err:  # a lost scheduler, a task that could not run: this file's error
                finished(i, InputError(paths[i], internal(err).message))
            while following in results and not suspects:  # in order, as soon as they are in
                yield results.pop(following)
                following += 1
        for i in sorted(suspects):
            try:
                finished(i, client.submit(check, paths[i], pure=False).result())
            except distributed.KilledWorker as err:
                finished(i, _died(paths[i], err))
            except Exception as err:
                finished(i, InputError(paths[i], internal(err).message))
        while following in results:
            yield results.pop(following)
            following += 1
    finally:
        for future in futures.values():
            future.release()


__all__ = [
    "CONNECT_TIMEOUT",
    "HANDSHAKE_BYTES",
    "connect",
    "run_files",
]
