"""A CSV (or other delimited text) export: the header names the columns; only the wanted columns are parsed, and
the read is bounded before it happens (a byte cap from the row cap, the header alone first, a row cap).

Named ``delimited`` so as not to shadow the standard library's ``csv``. The behaviour and messages are those of the
former ``comparisons.external.tables`` (removed) (``tests/comparisons/test_external.py``, ``test_hostile_inputs.py``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import CSV_BYTES_PER_ROW, MAX_COLUMNS, MAX_TRAJECTORY_BYTES, quote, regular_file
from comparisons.external.formats.base import FormatError, Table, refuse_absent, refuse_duplicates

if TYPE_CHECKING:
    import pandas as pd

#: the longest header line read (the header is read alone: pandas renames a repeated name to ``name.1``)
MAX_HEADER_BYTES = 1024**2


def header(path: Path, delimiter: str) -> list[str]:
    """The column names of a delimited file's first line (read alone, at most MAX_HEADER_BYTES)."""
    import csv

    with path.open("r", encoding="utf-8", newline="", errors="replace") as fh:
        line = fh.readline(MAX_HEADER_BYTES)
    return next(csv.reader([line], delimiter=delimiter), [])


def byte_cap(max_rows: int) -> int:
    """The largest delimited file of ``max_rows`` rows read: the header and CSV_BYTES_PER_ROW a row."""
    return min(MAX_TRAJECTORY_BYTES, MAX_HEADER_BYTES + max_rows * CSV_BYTES_PER_ROW)


def read(
    path: Path,
    *,
    wanted: Sequence[str] | None,
    max_rows: int,
    delimiter: str = ",",
    n_grid: int | None = None,
    roles: Mapping[str, str] | None = None,
) -> Table:
    """The wanted columns (all: None) of a delimited file as floats, every read bounded before it happens."""
    import pandas as pd

    limit = int(max_rows)
    try:
        regular_file(path, "trajectory file", byte_cap(limit))
    except InputError as exc:
        grid = f"the scenario's {n_grid}-time grid" if n_grid else "this read"
        raise FormatError(f"{exc} (a CSV of {grid}: at most {limit} rows)") from None
    try:
        names = header(path, delimiter)
    except OSError as exc:
        raise FormatError(f"{path}: cannot read the trajectory file ({exc.strerror or exc})") from exc
    if len(names) > MAX_COLUMNS:
        raise FormatError(f"{path}: {len(names)} columns, more than {MAX_COLUMNS}")
    refuse_duplicates(path, names)
    columns = list(names) if wanted is None else list(wanted)
    refuse_absent(path, columns, names, roles)
    try:
        raw = pd.read_csv(path, sep=delimiter, usecols=columns, nrows=limit + 1)
    except (OSError, ValueError, UnicodeDecodeError, TypeError) as exc:
        raise FormatError(f"{path}: not readable as {path.suffix.lower()} ({type(exc).__name__}: "
                          f"{quote(str(exc))})") from exc  # fmt: skip
    if len(raw) > limit:
        if n_grid:
            what = f"the scenario's output grid has {n_grid} times: not a trajectory of it"
        else:
            what = "more than this read takes"
        raise FormatError(f"{path}: more than {limit} rows, {what}")
    return Table({c: numbers(raw, c, path) for c in columns}, tuple(names), "csv", {"delimiter": delimiter})


def numbers(raw: pd.DataFrame, column: str, path: Path) -> np.ndarray:
    """Their column as floats; a cell that is text (not empty, not NaN spelled out) is refused naming its row and
    value (quoted short)."""
    import pandas as pd

    series = raw[column]
    try:
        values = pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)
    except (TypeError, ValueError) as exc:  # lists, structs, bytes...
        raise FormatError(f"{path}: column {quote(column)} does not hold numbers ({type(exc).__name__})") from None
    bad = np.isnan(values) & series.notna().to_numpy() & ~series.map(is_nan_text).to_numpy(dtype=bool)
    if bad.any():
        k = int(np.argmax(bad))
        raise FormatError(f"{path}: column {quote(column)}, row {k + 1}: {quote(series.iloc[k])} is not a number")
    return np.ascontiguousarray(values, dtype=np.float64)


def is_nan_text(value: object) -> bool:
    """A NaN spelled out (what a tool writes for a value it does not have), or a float NaN."""
    if isinstance(value, str):
        return value.strip().lower() in ("nan", "-nan", "+nan")
    return isinstance(value, float) and math.isnan(value)
