"""Atomic file output: every file the suite writes appears whole or not at all, with the user's permissions.

One helper for every writer (trajectories, reports, recordings, baselines, docs): the data goes to a
temporary file in the target's folder (``.NAME.XXXXXXXX.tmp``), is flushed to disk, gets the mode an
ordinary ``open()`` would give it (0666 less the umask: 0644 under umask 022; ``mkstemp`` alone makes
0600, unreadable to a team sharing a report folder) and is renamed onto the target. A run killed
between those steps leaves only a temporary file, which :func:`remove_stale_temporaries` clears at the
start of the next run into that folder (``comparisons`` does so once it holds the folder's lock).
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path

#: temporary files of :func:`atomic_path`: ``.<target name>.<random>.tmp`` in the target's folder
TEMP_PREFIX = "."
TEMP_SUFFIX = ".tmp"
_TEMP_NAME = re.compile(r"^\..+\.[A-Za-z0-9_]{6,}\.tmp$")


def current_umask() -> int:
    """The process umask, read without changing it (``os.umask`` sets it, racing other threads)."""
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)  # no /proc (not Linux): the set-and-restore fallback
    os.umask(mask)
    return mask


def file_mode() -> int:
    """Mode of a new regular file under the current umask (what ``open(path, "w")`` would give)."""
    return 0o666 & ~current_umask()


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on a clean exit it becomes ``path``, on any exception it is removed.

    For writers that need a file name rather than bytes (rerun's ``save``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f"{TEMP_PREFIX}{path.name}.", suffix=TEMP_SUFFIX)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (readers never see half a file), mode 0666 less the umask."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()


def is_temporary(path: Path) -> bool:
    """True for a file name :func:`atomic_path` makes."""
    return bool(_TEMP_NAME.match(Path(path).name))


def remove_stale_temporaries(folder: Path) -> list[Path]:
    """Delete the temporary files a killed run left anywhere below ``folder``; returns what was removed.

    Only safe while no other process writes into ``folder``: callers hold its lock first.
    """
    removed: list[Path] = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for path in folder.rglob(f"{TEMP_PREFIX}*{TEMP_SUFFIX}"):
        if path.is_file() and not path.is_symlink() and is_temporary(path):
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
                removed.append(path)
    return removed
