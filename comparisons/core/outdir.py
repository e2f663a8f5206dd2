"""The output folder of a command: checked before any model runs, locked against a second run, cleaned of
the temporary files a killed run left.

A run holds an exclusive ``flock`` on ``OUT/.xval.lock`` while it writes; a second ``xval`` into the same
folder refuses at once with the first run's pid and command (the kernel drops the lock when a process dies,
so a killed run never leaves a stale lock). Once it holds the lock, a run removes the ``.*.tmp`` files of
atomic writes that a killed run could not clean up (``scenarios.atomic``).
"""

from __future__ import annotations

import contextlib
import datetime as dt
import fcntl
import os
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from comparisons.core.errors import InputError
from scenarios.atomic import file_mode, remove_stale_temporaries

LOCK_NAME = ".xval.lock"


class OutputFolderError(InputError):
    """The output folder cannot be used (not a folder, not writable, held by another run)."""


def check_writable(path: Path, option: str = "--out") -> Path:
    """Create ``path`` if needed and prove it writable with a probe file; OutputFolderError otherwise."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputFolderError(f"{option} {path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path, prefix=".xval-probe.", suffix=".tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputFolderError(f"{option} {path}: not a writable folder ({exc.strerror or exc})") from exc
    return path


@contextlib.contextmanager
def output_folder(path: Path, option: str = "--out", log: Callable[[str], None] | None = None) -> Iterator[Path]:
    """Hold ``path`` for this process: writable, locked, cleaned of stale temporary files."""
    path = check_writable(path, option)
    lock = path / LOCK_NAME
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, file_mode())
    except OSError as exc:
        raise OutputFolderError(f"{option} {path}: cannot create its lock file ({exc.strerror or exc})") from exc
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as exc:
            holder = os.pread(fd, 4096, 0).decode("utf-8", "replace").strip() or "another process"
            raise OutputFolderError(
                f"{option} {path}: another xval run is writing into this folder ({holder}); "
                "wait for it to finish or choose another folder"
            ) from exc
        stamp = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
        os.ftruncate(fd, 0)
        command = " ".join(sys.argv)[:300].encode("utf-8", "backslashreplace")  # any argument, any bytes
        os.pwrite(fd, f"pid {os.getpid()}, since {stamp}: ".encode() + command + b"\n", 0)
        removed = remove_stale_temporaries(path)
        if removed and log is not None:
            log(f"removed {len(removed)} temporary files left by an interrupted run in {path}")
        yield path
    finally:
        os.close(fd)  # releases the flock; the file stays (unlinking it would race a waiting process)


def inside(folder: Path, *parts: str) -> Path:
    """``folder / parts...``, each part one plain path component (names come from scenario files), and refused
    unless the result stays inside ``folder``."""
    for part in parts:
        if not part or part in (".", "..") or "/" in part or "\\" in part or "\x00" in part:
            raise OutputFolderError(f"{part!r} is not a plain file name: it could write outside the output folder")
    base = Path(folder).resolve()
    target = base.joinpath(*parts).resolve()
    if not target.is_relative_to(base):
        raise OutputFolderError(f"{'/'.join(parts)!r} would be written outside the output folder {folder}")
    return target
