"""Where the work runs: in this process (``workers = 0``), on a local Dask cluster of processes (``workers = N``,
default one per core), or on an existing Dask scheduler (``scheduler = "tcp://HOST:PORT"``).

One task is one call ``fn(item)``; results come back as they finish (``as_completed``), so a caller writes each
finished piece to disk at once and an interrupted run keeps everything that finished. Used by sweeps (a task is
one case), by validation and by the studies' runs ahead of them (a task is one model run of one scenario:
``comparisons.schedule``).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from comparisons.core.errors import InputError
from scenarios.tables import show_value

#: environment variable that sets the default of ``--workers`` (a CI job or a test session sets 0: serial)
WORKERS_ENV = "XVAL_WORKERS"


def cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS tells it, else the machine's count)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):  # not on Linux
        return os.cpu_count() or 1


#: the most local workers per core: each worker is a process holding a model run (tens to hundreds of MB); beyond a
#: few per core they only compete for the same cores and memory (1000 workers on 2 cores hang the machine)
WORKERS_PER_CORE = 4


def max_workers() -> int:
    """The most local worker processes: WORKERS_PER_CORE per core this process may use."""
    return WORKERS_PER_CORE * cores()


def _workers_range() -> str:
    return f"an integer from 0 (serial) to {max_workers()} ({WORKERS_PER_CORE} per core, {cores()} cores here)"


def default_workers() -> int | None:
    """The ``--workers`` default: ``$XVAL_WORKERS`` if set (an integer from 0 to :func:`max_workers`), else None (one
    per core)."""
    text = os.environ.get(WORKERS_ENV)
    if text is None or not text.strip():
        return None
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"{WORKERS_ENV}: {_workers_range()}, got {show_value(text)}") from None
    if not 0 <= value <= max_workers():
        raise InputError(f"{WORKERS_ENV}: {_workers_range()}, got {show_value(text)}")
    return value


def check_workers(workers: Any) -> int | None:
    """``--workers``: None (one per core) or an integer from 0 (serial, in this process) to :func:`max_workers`."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or not 0 <= workers <= max_workers():
        raise InputError(f"--workers: {_workers_range()}, got {show_value(workers)}")
    return workers


#: seconds a scheduler has to send its greeting (a Dask scheduler sends it at once, before reading anything)
SCHEDULER_PROBE_S = 10.0
#: the most bytes a Dask greeting may announce (its handshake is a few hundred bytes)
MAX_GREETING_BYTES = 1 << 20
_ADDRESS = re.compile(r"(?:tcp://)?(?P<host>[A-Za-z0-9_.-]{1,253}|\[[0-9A-Fa-f:.]{2,45}\]):(?P<port>[0-9]{1,5})")


def check_scheduler(address: Any, probe: bool = True) -> str | None:
    """``--scheduler``: None, or the address of a Dask scheduler, ``tcp://HOST:PORT`` (or ``HOST:PORT``). With
    ``probe``, a scheduler must answer there within SCHEDULER_PROBE_S: a Dask scheduler greets a new connection
    first with a length-prefixed handshake, so anything else (nothing within the time, or a first message that
    announces more than MAX_GREETING_BYTES, as the bytes "HTTP/1.1" read as a length announce 3.07 EiB) is not one.
    InputError (exit 2) naming the option otherwise."""
    if address is None:
        return None
    if not isinstance(address, str) or not (m := _ADDRESS.fullmatch(address)) or not 0 < int(m["port"]) < 65536:
        raise InputError(f"--scheduler: the address of a Dask scheduler, tcp://HOST:PORT, got {show_value(address)}")
    if probe:
        _probe_scheduler(address, m["host"].strip("[]"), int(m["port"]))
    return address


def _probe_scheduler(address: str, host: str, port: int) -> None:
    import socket
    import struct

    where = f"--scheduler {address}"
    try:
        with socket.create_connection((host, port), timeout=SCHEDULER_PROBE_S) as sock:
            sock.settimeout(SCHEDULER_PROBE_S)
            head = b""
            while len(head) < 8:
                chunk = sock.recv(8 - len(head))
                if not chunk:
                    raise InputError(f"{where}: the service there closed the connection; not a Dask scheduler")
                head += chunk
    except TimeoutError:
        raise InputError(
            f"{where}: no Dask scheduler greeted within {SCHEDULER_PROBE_S:g} s (a service that waits for a request, "
            "e.g. an HTTP server, or an unreachable host)"
        ) from None
    except OSError as exc:
        raise InputError(f"{where}: no Dask scheduler answers there ({exc.strerror or exc})") from None
    (length,) = struct.unpack("<Q", head)
    if not 0 < length <= MAX_GREETING_BYTES:
        raise InputError(
            f"{where}: not a Dask scheduler: the service there greets with {show_value(head)}, not a Dask handshake"
        )


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """SIGINT ignored and blocked while local worker processes are spawned. The workers inherit the ignoring (an
    ignored signal stays ignored across exec, and Python then installs no KeyboardInterrupt handler): a Ctrl-C at
    the terminal reaches the whole process group, and only this process answers it, with one line, closing the
    cluster itself. Blocked, a Ctrl-C during the spawning stays pending (Linux keeps a blocked signal even when it is
    ignored) and is taken when the handler is back; a thread started before that does not block it can still take
    it while it is ignored (then it is lost: press Ctrl-C again)."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: signals are not ours to change
        yield
        return
    mask = hasattr(signal, "pthread_sigmask")
    if mask:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if mask:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _silence_dask() -> None:
    """No log lines from Dask while a cluster is closed after an interrupt: the interrupt's one line says it all."""
    import logging

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


class Executor:
    """Runs tasks serially (workers = 0) or on Dask (a local cluster of processes, or a given scheduler)."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        self.workers = check_workers(workers)
        self.scheduler = check_scheduler(scheduler, probe=False)
        self.client = None
        self.cluster = None

    @property
    def parallel(self) -> bool:
        return self.client is not None

    def __enter__(self) -> Executor:
        if self.scheduler or self.workers != 0:
            from dask.distributed import Client, LocalCluster

            if self.scheduler:
                check_scheduler(self.scheduler)  # a Dask scheduler greets there, before Dask reads from it
                try:
                    self.client = Client(self.scheduler, timeout="20s")
                except (OSError, TimeoutError, ValueError, MemoryError) as exc:
                    raise InputError(
                        f"--scheduler {self.scheduler}: no Dask scheduler answers there ({type(exc).__name__}: "
                        f"{show_value(str(exc))})"
                    ) from None
            else:
                n = self.workers or cores()
                try:
                    with _sigint_deferred():  # no dashboard; the scheduler's own HTTP routes on a free local
                        # port (by default it takes 8787 and warns on stderr when another cluster holds it)
                        self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                                    dashboard_address=None, silence_logs=40,
                                                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})  # fmt: skip
                    self.client = Client(self.cluster)
                except BaseException as exc:  # an interrupt while starting: close what started, quietly
                    self.__exit__(type(exc))
                    raise
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is not None and issubclass(exc_type, KeyboardInterrupt):
            _silence_dask()
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def imap(self, fn: Callable[[Any], Any], items: Iterable[Any], key: Callable[[Any], str] | None = None) -> Iterator:
        """``(item, result)`` pairs in the order the tasks finish (serially: in order). A task's exception is
        raised when its result is taken."""
        items = list(items)
        if self.client is None:
            for item in items:
                yield item, fn(item)
            return
        from dask.distributed import as_completed

        futures = {}
        for k, item in enumerate(items):
            name = key(item) if key is not None else f"task-{k}"
            futures[self.client.submit(fn, item, key=name, pure=False)] = item
        try:
            for fut in as_completed(futures):
                yield futures[fut], fut.result()
        finally:
            for fut in futures:  # an interrupt or an error: nothing keeps running behind the caller's back
                fut.cancel()

    def map(
        self,
        fn: Callable[[Any], Any],
        items: list[Any],
        on_result: Callable[[Any], None],
        progress: bool,
        desc: str = "tasks",
        unit: str = "task",
        key: Callable[[Any], str] | None = None,
    ) -> None:
        """Call ``on_result(fn(item))`` for every item as it finishes, with a progress bar."""
        bar = None
        if progress and items:
            from tqdm import tqdm

            bar = tqdm(total=len(items), unit=unit, desc=desc)
        try:
            for _, result in self.imap(fn, items, key):
                on_result(result)
                if bar is not None:
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
