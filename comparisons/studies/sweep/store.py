"""The results of a sweep, one Parquet file per finished case (``DIR/results/case-HASH.parquet``), written the moment
it finishes: what is done is never repeated."""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from scenarios.tables import show_value
from scenarios.trajectory import atomic_write_bytes


def results_dir(out: Path) -> Path:
    return Path(out) / "results"


def done_keys(out: Path) -> set[str]:
    """Keys of the cases with a results file (not verified: :func:`stored_row` reads one)."""
    return {p.stem.removeprefix("case-") for p in results_dir(out).glob("case-*.parquet")}


def stored_row(out: Path, key: str) -> str | None:
    """Why the stored result of case ``key`` cannot be used (unreadable, truncated, not one row of that case), or
    None when it can."""
    path = results_dir(out) / f"case-{key}.parquet"
    try:
        df = pd.read_parquet(path)
    except Exception as exc:  # noqa: BLE001 - any unreadable file (truncated, not Parquet) is a case to redo
        return f"unreadable ({type(exc).__name__}: {show_value(str(exc))})"
    if len(df) != 1 or "case" not in df.columns or "status" not in df.columns or df["case"].iloc[0] != key:
        return "not the one row of this case"
    return None


def write_row(out: Path, row: dict[str, Any]) -> None:
    buf = io.BytesIO()
    pd.DataFrame([row]).to_parquet(buf, index=False)
    atomic_write_bytes(results_dir(out) / f"case-{row['case']}.parquet", buf.getvalue())


def read_results(out: Path, log: Callable[[str], None] | None = None) -> pd.DataFrame:
    """Every stored row; a file that cannot be read is left out (named through ``log``): a sweep run over it
    redoes that case (:func:`run_sweep`)."""
    frames = []
    for f in sorted(results_dir(out).glob("case-*.parquet")):
        try:
            frames.append(pd.read_parquet(f))
        except Exception as exc:  # noqa: BLE001 - a truncated file of a case no longer in the spec
            if log is not None:
                log(f"{f}: unreadable ({type(exc).__name__}), left out of the table")
    if not frames:
        return pd.DataFrame()
    return pd.concat(frames, ignore_index=True)
