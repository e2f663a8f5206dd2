"""Stability maps of a sweep: the outcome over the grid with the tumbling boundary (libration vs tumbling,
``comparisons.core.motion``) and, separately, the large-excursion contour; refined boundary points drawn on top.

The refinement itself is ``comparisons.studies.sweep.refine_boundary`` (this module imports the sweep, never
the reverse).
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np
import pandas as pd

from comparisons.studies.sweep import SweepSpec
from scenarios.trajectory import atomic_write_bytes


def map_png(spec: SweepSpec, table: pd.DataFrame, boundary: pd.DataFrame | None) -> bytes:
    """Heat map of the map outcome over a two-parameter grid (first model) with the tumbling contour (red, cells
    marked x) and the large-excursion contour (white dashed, cells marked o when they only have a large excursion),
    or a line plot for one parameter (tumbling points red, large excursions orange); refined boundary points drawn
    on top."""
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
        exc = d[d.large_excursion.fillna(False).astype(bool) & ~d.tumbling.fillna(False).astype(bool)]
        tum = d[d.tumbling.fillna(False).astype(bool)]
        ax.plot(exc[f"p:{p}"], exc[outcome].replace([np.inf], np.nan), "o", color="orange", label="large excursion")
        ax.plot(tum[f"p:{p}"], tum[outcome].replace([np.inf], np.nan), "o", color="r", label="tumbling")
        ax.set_xlabel(p)
        ax.set_ylabel(outcome)
        if outcome in ("max_angle_deg", "max_roll_deg", "max_yaw_deg"):
            ax.axhline(spec.threshold_deg, color="k", ls=":", label="large-excursion threshold")
        if boundary is not None and len(boundary):
            for b in boundary.itertuples():
                ax.axvspan(b.lower, b.upper, color="r", alpha=0.3)
            ax.axvline(boundary.boundary.iloc[0], color="r", label=f"{spec.boundary_flag} boundary (refined)")
        ax.legend(fontsize=8)
    else:
        px, py = spec.parameters[0], spec.parameters[1]
        # the spec's grid only; refinement points are drawn as stars, not as extra columns
        grid_values = spec.raw.get("grid", {})
        xs = sorted(grid_values.get(px, df[f"p:{px}"].unique()))
        ys = sorted(grid_values.get(py, df[f"p:{py}"].unique()))
        Z = np.full((len(ys), len(xs)), np.nan)
        U = np.full((len(ys), len(xs)), np.nan)  # tumbling
        E = np.full((len(ys), len(xs)), np.nan)  # large excursion
        grid = df[df[f"p:{px}"].isin(xs) & df[f"p:{py}"].isin(ys)]
        for _, r in grid.iterrows():
            i, j = ys.index(r[f"p:{py}"]), xs.index(r[f"p:{px}"])
            value = r[outcome]
            Z[i, j] = value if np.isfinite(value) else np.nan
            U[i, j] = 1.0 if r["tumbling"] else 0.0
            E[i, j] = 1.0 if r["large_excursion"] else 0.0
        mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, Z, shading="flat")
        fig.colorbar(mesh, ax=ax, label=outcome)
        if np.nanmin(U) < 0.5 < np.nanmax(U):
            ax.contour(np.arange(len(xs)), np.arange(len(ys)), U, levels=[0.5], colors="r", linewidths=2)
        if np.nanmin(E) < 0.5 < np.nanmax(E):
            ax.contour(np.arange(len(xs)), np.arange(len(ys)), E, levels=[0.5], colors="w", linewidths=1.5,
                       linestyles="dashed")  # fmt: skip
        for i in range(len(ys)):
            for j in range(len(xs)):
                mark = "x" if U[i, j] == 1.0 else "o" if E[i, j] == 1.0 else ""
                if mark:
                    ax.text(j, i, mark, ha="center", va="center", color="w", fontsize=9)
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
    ax.set_title(f"{Path(spec.source).stem or spec.base}: {outcome} ({model})\nred: tumbling (out of the well); "
                 f"orange / white dashed: large excursion (|roll| or |yaw| > {spec.threshold_deg:g} deg)",
                 fontsize=8)  # fmt: skip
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
