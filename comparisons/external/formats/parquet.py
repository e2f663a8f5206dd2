"""A Parquet export: the schema names the columns; the row and column counts come from the file's metadata before
anything is loaded, and only the wanted columns are loaded (behaviour and messages of the former
``comparisons.external.tables``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from comparisons.core.inputs import MAX_COLUMNS, MAX_TRAJECTORY_BYTES, quote, regular_file
from comparisons.external.formats.base import FormatError, Table, refuse_absent, refuse_duplicates
from comparisons.external.formats.delimited import numbers


def read(
    path: Path,
    *,
    wanted: Sequence[str] | None,
    max_rows: int,
    n_grid: int | None = None,
    roles: Mapping[str, str] | None = None,
) -> Table:
    """The wanted columns (all: None) of a Parquet file as floats; its row and column counts checked from its
    metadata before loading."""
    import pandas as pd
    import pyarrow.parquet as pq

    limit = int(max_rows)
    regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
    try:
        meta = pq.ParquetFile(path).metadata
        names = list(pq.read_schema(path).names)
    except (OSError, ValueError) as exc:
        raise FormatError(f"{path}: not readable as .parquet ({type(exc).__name__}: {quote(str(exc))})") from exc
    if meta.num_rows > limit or meta.num_columns > MAX_COLUMNS:
        more = f"a trajectory of the scenario's {n_grid}-time grid may have" if n_grid else "this read takes"
        raise FormatError(
            f"{path}: {meta.num_rows} rows and {meta.num_columns} columns, more than {more} "
            f"(at most {limit} rows, {MAX_COLUMNS} columns)"
        )
    refuse_duplicates(path, names)
    columns = list(names) if wanted is None else list(wanted)
    refuse_absent(path, columns, names, roles)
    try:
        raw = pd.read_parquet(path, columns=columns)
    except (OSError, ValueError, UnicodeDecodeError, TypeError) as exc:
        raise FormatError(f"{path}: not readable as .parquet ({type(exc).__name__}: {quote(str(exc))})") from exc
    if len(raw) > limit:  # the metadata said otherwise: a file that lies is refused all the same
        raise FormatError(f"{path}: more than {limit} rows")
    return Table({c: numbers(raw, c, path) for c in columns}, tuple(names), "parquet", {})
