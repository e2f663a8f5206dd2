"""Bounds on what the command line reads (``docs/comparisons.md``, "Bounds on inputs").

Every file a command reads is checked to be a regular file before it is opened (a FIFO would block, a folder is
no file), and every read is bounded before it happens: a file's size, a table's row count from the scenario's
output grid (which is known before any trajectory is read), a text's nesting depth. A value quoted in a message
is cut short (:func:`quote`), so that a hostile input cannot make the message itself huge.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from comparisons.core.errors import InputError
from scenarios.tables import show_value

#: the most rows a trajectory of a scenario may have: twice its output grid and this many more. A file with more is
#: not a trajectory of it (the row count is checked exactly, against the grid, once read); the cap keeps a hostile
#: file from being loaded at all (a 6.8 MB Parquet file of 20 million rows takes more than 10 GB in memory)
ROW_SLACK = 1000
#: the most columns a trajectory file may have (16 booms take 59 schema columns; the models' extras a few hundred)
MAX_COLUMNS = 4096
#: bytes a CSV row may take on average (a row of 100 columns of 40-character numbers), for its byte cap
CSV_BYTES_PER_ROW = 4096
#: the largest trajectory file (Parquet or CSV) of any scenario (2e6 samples of ~60 double columns, uncompressed)
MAX_TRAJECTORY_BYTES = 2 * 1024**3
#: a column map, a small TOML file: its size and the nesting depth of its arrays and tables
MAX_MAP_BYTES = 1024**2
MAX_TOML_DEPTH = 32


def quote(value: object) -> str:
    """A user value as a message quotes it: a repr cut to about 60 characters (``scenarios.tables.show_value``)."""
    return show_value(value)


def file_kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):  # fmt: skip
        if test(mode):
            return name
    return "not a regular file"


def regular_file(path: Path, what: str, max_bytes: int | None = None) -> os.stat_result:
    """``path`` is a regular file of at most ``max_bytes`` (its stat); else InputError saying what it is instead:
    missing, a folder, a FIFO (reading it would block), a socket or device, or too large."""
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise InputError(f"{path}: no such {what}") from None
    except (OSError, ValueError) as exc:  # ValueError: an embedded NUL byte
        raise InputError(f"{path}: cannot read the {what} ({getattr(exc, 'strerror', None) or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = file_kind(st.st_mode)
        raise InputError(f"{path}: is {kind}, not a {what}" if kind.startswith("a") else f"{path}: {kind}")
    if max_bytes is not None and st.st_size > max_bytes:
        raise InputError(f"{path}: {st.st_size} bytes, more than the {max_bytes} a {what} may have")
    return st


def max_rows(n_grid: int) -> int:
    """The most rows read from a trajectory file of a scenario whose output grid has ``n_grid`` times."""
    return 2 * int(n_grid) + ROW_SLACK


def toml_depth(text: str) -> tuple[int, int]:
    """The deepest nesting of arrays and inline tables in TOML ``text`` and the line where it is reached (strings
    and comments skipped), without parsing it: the parser recurses once per level."""
    depth = deepest = 0
    line = where = 1
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        elif c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        elif c in "\"'":
            quote_ = c * 3 if text.startswith(c * 3, i) else c
            j = i + len(quote_)
            while j < n and not text.startswith(quote_, j):
                if c == '"' and text[j] == "\\":
                    j += 1
                elif text[j] == "\n":
                    if len(quote_) == 1:
                        break  # an unterminated string: the parser reports it
                    line += 1
                j += 1
            i = j + len(quote_)
            continue
        elif c in "[{":
            depth += 1
            if depth > deepest:
                deepest, where = depth, line
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1
    return deepest, where


def duplicates(names: list[str]) -> list[str]:
    """The names that appear more than once (each repeat), in order."""
    seen: set[str] = set()
    return [n for n in names if n in seen or seen.add(n)]  # type: ignore[func-returns-value]
