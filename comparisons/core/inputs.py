"""Bounds on what the command line reads (``docs/comparisons.md``, "Bounds on inputs").

Every file a command reads is checked to be a regular file before it is opened (a FIFO would block, a folder is
no file), and every read is bounded before it happens: a file's size, a table's row count from the scenario's
output grid (which is known before any trajectory is read), a text's nesting depth. A value quoted in a message
is cut short (:func:`quote`), so that a hostile input cannot make the message itself huge.
"""

from __future__ import annotations

import os
from pathlib import Path

from comparisons.core.errors import InputError
from scenarios import files
from scenarios.tables import show_value
from scenarios.trajectory import MAX_FILE_BYTES

#: the most rows a trajectory of a scenario may have: twice its output grid and this many more. A file with more is
#: not a trajectory of it (the row count is checked exactly, against the grid, once read); the cap keeps a hostile
#: file from being loaded at all (a 6.8 MB Parquet file of 20 million rows takes more than 10 GB in memory)
ROW_SLACK = 1000
#: the most columns a trajectory file may have (16 booms take 59 schema columns; the models' extras a few hundred)
MAX_COLUMNS = 4096
#: bytes a CSV row may take on average (a row of 100 columns of 40-character numbers), for its byte cap
CSV_BYTES_PER_ROW = 4096
#: the largest trajectory file (Parquet or CSV) of any scenario (``scenarios.trajectory``)
MAX_TRAJECTORY_BYTES = MAX_FILE_BYTES
#: a column map, a small TOML file: its size and the nesting depth of its arrays and tables
MAX_MAP_BYTES = 1024**2


def quote(value: object) -> str:
    """A user value as a message quotes it: a repr cut to about 60 characters (``scenarios.tables.show_value``)."""
    return show_value(value)


def regular_file(path: Path, what: str, max_bytes: int | None = None) -> os.stat_result:
    """``path`` is a regular file of at most ``max_bytes`` (its stat); else InputError saying what it is instead:
    missing, a folder, a FIFO (reading it would block), a socket or device, or too large (``scenarios.files``)."""
    return files.regular_file(path, what, max_bytes, error=InputError)


#: an export is resampled onto the grid, so its rows need not be the grid's: it may have this many rows per grid time
#: (a 0.02 s log for a 20 s grid) and at most MAX_EXPORT_ROWS (only its mapped columns, ~30, are loaded: < 0.5 GB)
EXPORT_ROWS_PER_GRID_TIME = 1000
MAX_EXPORT_ROWS = 2_000_000


def export_row_limit(n_grid: int) -> int:
    """The most rows read from another tool's export for a scenario whose output grid has ``n_grid`` times."""
    return max(max_rows(n_grid), min(MAX_EXPORT_ROWS, EXPORT_ROWS_PER_GRID_TIME * int(n_grid)))


def max_rows(n_grid: int) -> int:
    """The most rows read from a trajectory file of a scenario whose output grid has ``n_grid`` times."""
    return 2 * int(n_grid) + ROW_SLACK


def duplicates(names: list[str]) -> list[str]:
    """The names that appear more than once (each repeat), in order."""
    seen: set[str] = set()
    return [n for n in names if n in seen or seen.add(n)]  # type: ignore[func-returns-value]
