"""Refining a boundary: adjacent points whose flag differs bracket it; each iteration bisects every bracket at once."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from comparisons.studies.sweep.cases import Case, make_case
from comparisons.studies.sweep.spec import SweepSpec
from comparisons.studies.sweep.store import read_results
from scenarios.trajectory import atomic_write_bytes


def brackets(values: list[float], flags: list[bool]) -> list[tuple[float, float]]:
    """Adjacent (sorted) parameter values between which the boundary flag flips."""
    order = np.argsort(values)
    v = [values[i] for i in order]
    u = [flags[i] for i in order]
    return [(v[k], v[k + 1]) for k in range(len(v) - 1) if u[k] != u[k + 1]]


def bisect_boundary(
    oracle: Callable[[list[float]], list[bool]],
    bracket_list: list[tuple[float, float]],
    lower_flags: list[bool],
    tolerance: float,
    max_iterations: int,
) -> list[tuple[float, float]]:
    """Shrink each bracket to below ``tolerance`` by bisection; ``oracle`` evaluates a batch of midpoints at once
    (one batch per iteration, so the cases of all brackets run in parallel). ``lower_flags``: the flag at each
    bracket's lower end."""
    current = list(bracket_list)
    for _ in range(max_iterations):
        open_ = [i for i, (lo, hi) in enumerate(current) if hi - lo > tolerance]
        if not open_:
            break
        mids = [0.5 * (current[i][0] + current[i][1]) for i in open_]
        flags = oracle(mids)
        for i, mid, flag in zip(open_, mids, flags):
            lo, hi = current[i]
            current[i] = (mid, hi) if flag == lower_flags[i] else (lo, mid)
    return current


def refine_boundary(spec: SweepSpec, out: Path, submit: Callable[[list[Case]], None], log=print) -> pd.DataFrame:
    """Locate the boundary of ``spec.boundary_flag`` (tumbling, or large excursion) along ``spec.refine_parameter``
    for every value of the other parameters; ``DIR/boundary.csv`` gets one row per boundary point."""
    model = spec.models[0]
    p_ref = spec.refine_parameter
    flag = spec.boundary_flag
    others = [p for p in spec.parameters if p != p_ref]
    table = read_results(out)
    table = table[(table.model == model) & (table.status == "ok")]
    rows = []
    groups = table.groupby([f"p:{p}" for p in others]) if others else [((), table)]
    for key, group in groups:
        key = key if isinstance(key, tuple) else (key,)
        fixed = dict(zip(others, key))
        found = brackets(list(group[f"p:{p_ref}"]), list(group[flag].astype(bool)))
        if not found:
            continue

        def point(value: float, fixed: dict[str, Any] = fixed) -> tuple[Any, ...]:
            return tuple(value if p == p_ref else fixed[p] for p in spec.parameters)

        def oracle(values: list[float]) -> list[bool]:
            cases = [make_case(spec, model, point(v)) for v in values]
            submit(cases)
            res = read_results(out).set_index("case")
            return [bool(res.loc[c.key, flag]) for c in cases]

        lower_flags = [bool(group[group[f"p:{p_ref}"] == lo][flag].iloc[0]) for lo, _ in found]
        refined = bisect_boundary(oracle, found, lower_flags, spec.refine_tolerance, spec.refine_iterations)
        for (lo, hi), lower in zip(refined, lower_flags):
            row = {**{f"p:{p}": v for p, v in fixed.items()}, "flag": flag, "lower": lo, "upper": hi,
                   "boundary": 0.5 * (lo + hi), "resolution": hi - lo, f"{flag}_below": lower}  # fmt: skip
            for m in spec.check_models:  # the other model on both sides of the boundary
                cases = [make_case(spec, m, point(lo)), make_case(spec, m, point(hi))]
                submit(cases)
                res = read_results(out).set_index("case")
                flags = [res.loc[c.key, flag] for c in cases]
                row[f"{m}_{flag}_below"] = flags[0]
                row[f"{m}_{flag}_above"] = flags[1]
                row[f"{m}_agrees"] = bool(flags[0] == lower and flags[1] == (not lower))
            rows.append(row)
            log(f"{flag} boundary {fixed or ''} {p_ref} in [{lo:.4g}, {hi:.4g}]")
    boundary = pd.DataFrame(rows)
    atomic_write_bytes(Path(out) / "boundary.csv", boundary.to_csv(index=False).encode())
    return boundary
