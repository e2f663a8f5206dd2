"""Where the work runs: in this process (``workers = 0``), on a local Dask cluster of processes (``workers = N``,
default one per core), or on an existing Dask scheduler (``scheduler = "tcp://HOST:PORT"``).

One task is one call ``fn(item)``; results come back as they finish (``as_completed``), so a caller writes each
finished piece to disk at once and an interrupted run keeps everything that finished. Used by sweeps (a task is
one case) and by validation (a task is one model run of one scenario).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from comparisons.core.errors import InputError

#: environment variable that sets the default of ``--workers`` (a CI job or a test session sets 0: serial)
WORKERS_ENV = "XVAL_WORKERS"


def cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS tells it, else the machine's count)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):  # not on Linux
        return os.cpu_count() or 1


def default_workers() -> int | None:
    """The ``--workers`` default: ``$XVAL_WORKERS`` if set (an integer >= 0), else None (one per core)."""
    text = os.environ.get(WORKERS_ENV)
    if text is None or not text.strip():
        return None
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"{WORKERS_ENV}: an integer from 0 (serial) to 1024, got {text!r}") from None
    if not 0 <= value <= 1024:
        raise InputError(f"{WORKERS_ENV}: an integer from 0 (serial) to 1024, got {text!r}")
    return value


def check_workers(workers: Any) -> int | None:
    """``--workers``: None (one per core) or an integer >= 0 (0: serial, in this process)."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or not 0 <= workers <= 1024:
        raise InputError(f"--workers: an integer from 0 (serial) to 1024, got {workers!r}")
    return workers


class Executor:
    """Runs tasks serially (workers = 0) or on Dask (a local cluster of processes, or a given scheduler)."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        self.workers = check_workers(workers)
        self.scheduler = scheduler
        self.client = None
        self.cluster = None

    @property
    def parallel(self) -> bool:
        return self.client is not None

    def __enter__(self) -> Executor:
        if self.scheduler or self.workers != 0:
            from dask.distributed import Client, LocalCluster

            if self.scheduler:
                try:
                    self.client = Client(self.scheduler, timeout="20s")
                except (OSError, TimeoutError) as exc:
                    raise InputError(f"--scheduler {self.scheduler}: no Dask scheduler answers there ({exc})") from exc
            else:
                n = self.workers or cores()
                self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=40)  # fmt: skip
                self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc: object) -> None:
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
