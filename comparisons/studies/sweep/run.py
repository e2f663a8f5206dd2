"""Running a sweep: every case not yet stored, on an executor, results streamed into the store; its results table."""

from __future__ import annotations

import functools
import json
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from comparisons.core import registry
from comparisons.core.executor import Executor
from comparisons.studies.sweep.boundary import refine_boundary
from comparisons.studies.sweep.cases import Case, make_case, run_case
from comparisons.studies.sweep.spec import SweepSpec
from comparisons.studies.sweep.store import done_keys, read_results, results_dir, stored_row, write_row
from scenarios.trajectory import atomic_write_bytes


def run_sweep(
    spec: SweepSpec,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> pd.DataFrame:
    """Run every case not yet in the results; refine the boundary if asked; write maps. Returns the table."""
    out = Path(out)
    atomic_write_bytes(out / "spec.json", json.dumps(spec.raw, indent=2, default=str).encode())

    with Executor(workers, scheduler) as ex:
        task = functools.partial(run_case, shipped=registry.runtime_specs())

        def submit(cases: list[Case]) -> None:
            stored = done_keys(out)
            todo = []
            for c in cases:
                why = stored_row(out, c.key) if c.key in stored else "absent"
                if why is not None and why != "absent":
                    log(f"{results_dir(out) / f'case-{c.key}.parquet'}: {why}; running the case again")
                if why is not None:
                    todo.append(c)
            skipped = len(cases) - len(todo)
            if skipped:
                log(f"{skipped} of {len(cases)} cases already done (resumed)")
            ex.map(task, todo, lambda row: write_row(out, row), progress, desc="sweep", unit="case",
                   key=lambda c: f"case-{c.key}")  # fmt: skip

        submit([make_case(spec, m, p) for p in spec.points for m in spec.models])
        if spec.refine_parameter:
            refine_boundary(spec, out, submit, log)
    table = results_table(spec, out, log)
    atomic_write_bytes(out / "results.csv", table.to_csv(index=False).encode())
    return table


def results_table(spec: SweepSpec, out: Path, log: Callable[[str], None] | None = None) -> pd.DataFrame:
    """The results of the cases of this spec (grid, refinement, checks), sorted by parameters and model."""
    df = read_results(out, log)
    if df.empty:
        return df
    cols = [f"p:{p}" for p in spec.parameters]
    return df.sort_values(cols + ["model"], kind="stable").reset_index(drop=True)


# --------------------------------------------------------------------------- boundary refinement
