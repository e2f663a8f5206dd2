"""Schema trajectory files the suite wrote (``xval run``'s ``trajectory.parquet``, ``docs/trajectory.md``): their
metadata without loading rows, and the file as a trajectory of a scenario, every read bounded."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import (
    MAX_COLUMNS,
    MAX_TRAJECTORY_BYTES,
    duplicates,
    max_rows,
    quote,
    regular_file,
)
from scenarios import trajectory as schema
from scenarios.trajectory import MAX_META_BYTES

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario


def _unreadable(path: Path, exc: BaseException) -> InputError:
    return InputError(f"{path}: not a readable Parquet trajectory ({type(exc).__name__}: {quote(str(exc))})")


def stored_attrs(path: Path) -> dict[str, Any]:
    """The metadata of a schema trajectory file (``docs/trajectory.md``) without loading its rows: the attrs in its
    Parquet footer, else those of a ``meta.json`` beside it, else none. InputError naming the file when it is not
    a regular Parquet file of a bounded size."""
    import json

    import pyarrow.parquet as pq

    path = Path(path)
    regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, ValueError) as exc:  # pyarrow raises ArrowInvalid (a ValueError) on a non-Parquet file
        raise _unreadable(path, exc) from exc
    attrs: Any = {}
    try:
        if b"PANDAS_ATTRS" in meta:
            attrs = json.loads(meta[b"PANDAS_ATTRS"])
        elif path.with_name("meta.json").is_file():
            side = path.with_name("meta.json")
            regular_file(side, "trajectory metadata file", MAX_META_BYTES)
            attrs = json.loads(side.read_text(encoding="utf-8"))
    except (ValueError, RecursionError, OSError) as exc:
        raise InputError(f"{path}: its metadata is not readable JSON ({type(exc).__name__})") from None
    return attrs if isinstance(attrs, dict) else {}


def read_schema_trajectory(path: Path, scenario: Scenario, label: str) -> pd.DataFrame:
    """A trajectory file in the schema (``xval run``'s ``trajectory.parquet``) of ``scenario``, its row and column
    counts bounded from the Parquet metadata before any row is loaded. A file without metadata (a tool that writes
    the schema's columns but no attrs) is taken as a trajectory of ``scenario`` and labelled ``label``. Refused
    (InputError naming the file and column): a repeated column name, a schema column that does not hold numbers,
    a time that is not finite."""
    import pandas as pd
    import pyarrow.parquet as pq

    from scenarios import is_safe_name

    path = Path(path)
    attrs = stored_attrs(path)
    n_grid = scenario.times_s().size
    limit = max_rows(n_grid)
    try:
        meta = pq.ParquetFile(path).metadata
        names = list(pq.read_schema(path).names)
    except (OSError, ValueError) as exc:
        raise _unreadable(path, exc) from exc
    if meta.num_rows > limit or meta.num_columns > MAX_COLUMNS:
        raise InputError(
            f"{path}: {meta.num_rows} rows and {meta.num_columns} columns, more than a trajectory of {scenario.name} "
            f"(its grid has {n_grid} times) may have (at most {limit} rows, {MAX_COLUMNS} columns)"
        )
    twice = duplicates(names)
    if twice:
        raise InputError(f"{path}: the column {quote(twice[0])} appears twice: which one is meant is not clear")
    try:
        df = pd.read_parquet(path)
    except (OSError, ValueError, TypeError) as exc:
        raise _unreadable(path, exc) from exc
    for c in df.columns:
        if not (schema.column_unit(str(c)) or c in schema.BASE_COLUMNS):
            continue
        if not pd.api.types.is_numeric_dtype(df[c]) or pd.api.types.is_bool_dtype(df[c]):
            first = df[c].iloc[0] if len(df) else None
            raise InputError(f"{path}: column {c} holds {df[c].dtype} values ({quote(first)}), not numbers")
    if "t_s" in df.columns:
        t = df["t_s"].to_numpy(dtype=float)
        if not np.isfinite(t).all():
            k = int(np.argmax(~np.isfinite(t)))
            raise InputError(f"{path}: row {k + 1}: t_s is {t[k]}, not a time of the grid")
    if not df.attrs.get("scenario"):
        df.attrs.clear()
        df.attrs.update(attrs)
    if not df.attrs.get("scenario"):  # no metadata: a trajectory of the scenario given, named by its file
        model = path.stem if is_safe_name(path.stem) and path.stem != "trajectory" else label
        df.attrs.update(schema.metadata(scenario, model, {"source_file": str(path)}, math.nan))
    return df
