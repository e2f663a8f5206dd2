"""Their table file read as the column map says (CSV or Parquet): only the mapped columns, every read bounded
(size, rows, columns) before it happens (``comparisons.core.inputs``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import (
    CSV_BYTES_PER_ROW,
    MAX_COLUMNS,
    MAX_TRAJECTORY_BYTES,
    duplicates,
    max_rows,
    quote,
    regular_file,
)
from comparisons.external.column_map import ColumnMap, ColumnMapError

if TYPE_CHECKING:
    import pandas as pd


def _csv_header(path: Path, delimiter: str) -> list[str]:
    """The column names of a CSV file's first line (read alone: pandas renames a repeated name to ``name.1``)."""
    import csv

    with path.open("r", encoding="utf-8", newline="", errors="replace") as fh:
        line = fh.readline(1024**2)
    return next(csv.reader([line], delimiter=delimiter), [])


def read_table(path: Path, cmap: ColumnMap, wanted: list[str], n_grid: int) -> pd.DataFrame:
    """The mapped columns of their file, every read bounded (size, rows, columns) before it happens."""
    import pandas as pd

    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".csv", ".txt"):
        regular_file(path, "trajectory file")
        raise ColumnMapError(f"{path}: a .csv or .parquet file, got {quote(path.suffix)}")
    limit = max_rows(n_grid)
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
        try:
            meta = pq.ParquetFile(path).metadata
            names = list(pq.read_schema(path).names)
        except (OSError, ValueError) as exc:
            raise ColumnMapError(f"{path}: not readable as .parquet ({type(exc).__name__}: {quote(str(exc))})") from exc
        if meta.num_rows > limit or meta.num_columns > MAX_COLUMNS:
            raise ColumnMapError(
                f"{path}: {meta.num_rows} rows and {meta.num_columns} columns, more than a trajectory of the "
                f"scenario's {n_grid}-time grid may have (at most {limit} rows, {MAX_COLUMNS} columns)"
            )
    else:
        cap = min(MAX_TRAJECTORY_BYTES, 1024**2 + limit * CSV_BYTES_PER_ROW)
        try:
            regular_file(path, "trajectory file", cap)
        except InputError as exc:
            raise ColumnMapError(f"{exc} (a CSV of the scenario's {n_grid}-time grid: at most {limit} rows)") from None
        try:
            names = _csv_header(path, cmap.delimiter)
        except OSError as exc:
            raise ColumnMapError(f"{path}: cannot read the trajectory file ({exc.strerror or exc})") from exc
        if len(names) > MAX_COLUMNS:
            raise ColumnMapError(f"{path}: {len(names)} columns, more than {MAX_COLUMNS}")
    twice = duplicates(names)
    if twice:
        raise ColumnMapError(f"{path}: the column {quote(twice[0])} appears twice: which one is meant is not clear")
    absent = [c for c in wanted if c not in names]
    if absent:
        mapped = next(k for k, v in cmap.columns.items() if v.column == absent[0])
        shown = ", ".join(quote(n) for n in names[:20]) + (", ..." if len(names) > 20 else "")
        raise ColumnMapError(f"{path}: no column {quote(absent[0])} (mapped to {mapped}); it has {shown}")
    try:
        if suffix == ".parquet":
            raw = pd.read_parquet(path, columns=wanted)
        else:
            raw = pd.read_csv(path, sep=cmap.delimiter, usecols=wanted, nrows=limit + 1)
    except (OSError, ValueError, UnicodeDecodeError, TypeError) as exc:
        raise ColumnMapError(f"{path}: not readable as {suffix} ({type(exc).__name__}: {quote(str(exc))})") from exc
    if len(raw) > limit:
        raise ColumnMapError(
            f"{path}: more than {limit} rows, the scenario's output grid has {n_grid} times: not a trajectory of it"
        )
    return raw


def numbers(raw: pd.DataFrame, column: str, path: Path) -> np.ndarray:
    """Their column as floats; a cell that is text (not empty, not NaN spelled out) is refused naming its row and
    value (quoted short)."""
    import pandas as pd

    series = raw[column]
    try:
        values = pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)
    except (TypeError, ValueError) as exc:  # lists, structs, bytes...
        raise ColumnMapError(f"{path}: column {quote(column)} does not hold numbers ({type(exc).__name__})") from None
    bad = np.isnan(values) & series.notna().to_numpy() & ~series.map(_is_nan_text).to_numpy(dtype=bool)
    if bad.any():
        k = int(np.argmax(bad))
        raise ColumnMapError(f"{path}: column {quote(column)}, row {k + 1}: {quote(series.iloc[k])} is not a number")
    return values


def _is_nan_text(value: object) -> bool:
    """A NaN spelled out (what a tool writes for a value it does not have), or a float NaN."""
    if isinstance(value, str):
        return value.strip().lower() in ("nan", "-nan", "+nan")
    return isinstance(value, float) and math.isnan(value)
