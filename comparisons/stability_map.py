"""Stability boundary of a sweep: bisection along one parameter, maps with the boundary drawn, model checks."""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from comparisons.sweep import Case, SweepSpec, make_case, read_results
from scenarios.trajectory import atomic_write_bytes


def brackets(values: list[float], unstable: list[bool]) -> list[tuple[float, float]]:
    """Adjacent (sorted) parameter values between which the stability flag flips."""
    order = np.argsort(values)
    v = [values[i] for i in order]
    u = [unstable[i] for i in order]
    return [(v[k], v[k + 1]) for k in range(len(v) - 1) if u[k] != u[k + 1]]


def bisect_boundary(
    oracle: Callable[[list[float]], list[bool]],
    bracket_list: list[tuple[float, float]],
    lower_unstable: list[bool],
    tolerance: float,
    max_iterations: int,
) -> list[tuple[float, float]]:
    """Shrink each bracket to below ``tolerance`` by bisection; ``oracle`` evaluates a batch of midpoints at once
    (one batch per iteration, so the cases of all brackets run in parallel)."""
    current = list(bracket_list)
    for _ in range(max_iterations):
        open_ = [i for i, (lo, hi) in enumerate(current) if hi - lo > tolerance]
        if not open_:
            break
        mids = [0.5 * (current[i][0] + current[i][1]) for i in open_]
        flags = oracle(mids)
        for i, mid, flag in zip(open_, mids, flags):
            lo, hi = current[i]
            current[i] = (mid, hi) if flag == lower_unstable[i] else (lo, mid)
    return current


def refine_boundary(spec: SweepSpec, out: Path, submit: Callable[[list[Case]], None], log=print) -> pd.DataFrame:
    """Locate the boundary along ``spec.refine_parameter`` for every value of the other parameters."""
    model = spec.models[0]
    p_ref = spec.refine_parameter
    others = [p for p in spec.parameters if p != p_ref]
    table = read_results(out)
    table = table[(table.model == model) & (table.status == "ok")]
    rows = []
    groups = table.groupby([f"p:{p}" for p in others]) if others else [((), table)]
    for key, group in groups:
        key = key if isinstance(key, tuple) else (key,)
        fixed = dict(zip(others, key))
        found = brackets(list(group[f"p:{p_ref}"]), list(group.unstable.astype(bool)))
        if not found:
            continue

        def point(value: float, fixed: dict[str, Any] = fixed) -> tuple[Any, ...]:
            return tuple(value if p == p_ref else fixed[p] for p in spec.parameters)

        def oracle(values: list[float]) -> list[bool]:
            cases = [make_case(spec, model, point(v)) for v in values]
            submit(cases)
            res = read_results(out).set_index("case")
            return [bool(res.loc[c.key, "unstable"]) for c in cases]

        lower_flags = []
        for lo, _ in found:
            lower_flags.append(bool(group[group[f"p:{p_ref}"] == lo].unstable.iloc[0]))
        refined = bisect_boundary(oracle, found, lower_flags, spec.refine_tolerance, spec.refine_iterations)
        for (lo, hi), lower_unstable in zip(refined, lower_flags):
            row = {**{f"p:{p}": v for p, v in fixed.items()}, "lower": lo, "upper": hi,
                   "boundary": 0.5 * (lo + hi), "resolution": hi - lo,
                   "unstable_below": lower_unstable}  # fmt: skip
            for m in spec.check_models:  # the other model on both sides of the boundary
                cases = [make_case(spec, m, point(lo)), make_case(spec, m, point(hi))]
                submit(cases)
                res = read_results(out).set_index("case")
                flags = [res.loc[c.key, "unstable"] for c in cases]
                row[f"{m}_unstable_below"] = flags[0]
                row[f"{m}_unstable_above"] = flags[1]
                row[f"{m}_agrees"] = bool(flags[0] == lower_unstable and flags[1] == (not lower_unstable))
            rows.append(row)
            log(f"boundary {fixed or ''} {p_ref} in [{lo:.4g}, {hi:.4g}]")
    boundary = pd.DataFrame(rows)
    atomic_write_bytes(Path(out) / "boundary.csv", boundary.to_csv(index=False).encode())
    return boundary


def map_png(spec: SweepSpec, table: pd.DataFrame, boundary: pd.DataFrame | None) -> bytes:
    """Heat map of the map outcome over a two-parameter grid (first model) with the stability contour, or a line
    plot for one parameter; refined boundary points drawn on top."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model = spec.models[0]
    df = table[(table.model == model)]
    outcome = spec.map_outcome
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    if len(spec.parameters) == 1:
        p = spec.parameters[0]
        d = df.sort_values(f"p:{p}")
        y = d[outcome].replace([np.inf], np.nan)
        ax.plot(d[f"p:{p}"], y, "o-", label=f"{outcome} ({model})")
        ax.set_xlabel(p)
        ax.set_ylabel(outcome)
        if outcome.startswith("max_") and outcome.endswith("_deg"):
            ax.axhline(spec.threshold_deg, color="k", ls=":", label="criterion")
        if boundary is not None and len(boundary):
            for b in boundary.itertuples():
                ax.axvspan(b.lower, b.upper, color="r", alpha=0.3)
            ax.axvline(boundary.boundary.iloc[0], color="r", label="boundary (refined)")
        ax.legend(fontsize=8)
    else:
        px, py = spec.parameters[0], spec.parameters[1]
        # the spec's grid only; refinement points are drawn as stars, not as extra columns
        grid_values = spec.raw.get("grid", {})
        xs = sorted(grid_values.get(px, df[f"p:{px}"].unique()))
        ys = sorted(grid_values.get(py, df[f"p:{py}"].unique()))
        Z = np.full((len(ys), len(xs)), np.nan)
        U = np.full((len(ys), len(xs)), np.nan)
        grid = df[df[f"p:{px}"].isin(xs) & df[f"p:{py}"].isin(ys)]
        for _, r in grid.iterrows():
            i, j = ys.index(r[f"p:{py}"]), xs.index(r[f"p:{px}"])
            value = r[outcome]
            Z[i, j] = value if np.isfinite(value) else np.nan
            U[i, j] = 1.0 if r["unstable"] else 0.0
        mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, Z, shading="flat")
        fig.colorbar(mesh, ax=ax, label=outcome)
        if np.nanmin(U) < 0.5 < np.nanmax(U):
            ax.contour(np.arange(len(xs)), np.arange(len(ys)), U, levels=[0.5], colors="r", linewidths=2)
        for i in range(len(ys)):
            for j in range(len(xs)):
                if U[i, j] == 1.0:
                    ax.text(j, i, "x", ha="center", va="center", color="w", fontsize=9)
        ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
        ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
        ax.set_xlabel(px)
        ax.set_ylabel(py)
        if boundary is not None and len(boundary) and spec.refine_parameter in (px, py):
            # refined boundary points, placed on the index axes by interpolation along the refined parameter
            refined_is_x = spec.refine_parameter == px
            other = py if refined_is_x else px
            axis_ref, axis_other = (xs, ys) if refined_is_x else (ys, xs)
            for _, b in boundary.iterrows():
                pos_ref = float(np.interp(b["boundary"], axis_ref, np.arange(len(axis_ref))))
                pos_other = axis_other.index(b[f"p:{other}"])
                ax.plot(*((pos_ref, pos_other) if refined_is_x else (pos_other, pos_ref)), "r*", ms=12)
    ax.set_title(f"{Path(spec.source).stem or spec.base}: {outcome} ({model}); x / red line: unstable "
                 f"(|roll| or |yaw| > {spec.threshold_deg:g} deg)", fontsize=8)  # fmt: skip
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def write_maps(spec: SweepSpec, table: pd.DataFrame, out: Path) -> dict[str, Path]:
    out = Path(out)
    bpath = out / "boundary.csv"
    boundary = pd.read_csv(bpath) if bpath.exists() and bpath.stat().st_size > 1 else None
    png = map_png(spec, table, boundary)
    atomic_write_bytes(out / "stability_map.png", png)
    rows = "" if boundary is None else boundary.to_html(index=False)
    failed = table[table.status != "ok"]
    page = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>stability map</title></head>"
        "<body style='font-family:system-ui;margin:2em'>"
        f"<h1>Sweep {html.escape(spec.base)}</h1><p>{len(table)} cases, {len(failed)} failed.</p>"
        f"<img alt='stability map' src='data:image/png;base64,{base64.b64encode(png).decode()}'>"
        f"<h2>Boundary</h2>{rows or '<p>no refinement</p>'}"
        f"<h2>Cases</h2>{table.to_html(index=False, float_format=lambda x: f'{x:.4g}')}</body></html>"
    )
    atomic_write_bytes(out / "stability_map.html", page.encode())
    return {"png": out / "stability_map.png", "html": out / "stability_map.html"}
