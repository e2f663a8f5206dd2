"""The distance between two models as each is refined (``xval converge``): does it shrink with the discretisation?

Each model declares its own convergence parameters (``StudyHooks.refinements``: the reference model its modes
per direction, the Exudyn model its elements per boom and time step); each is refined while the other model
stays at its finest setting. The distance is the worst normalized error over the attitude angles and tip
deflections (``docs/comparisons.md``); the table (``convergence.md``, ``.csv``) and ``convergence.png`` show it.
Whole histories at converged settings are ``comparisons.studies.converged``'s.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from pathlib import Path

from comparisons.cache import run_model
from comparisons.core import registry
from comparisons.core.errors import InputError
from comparisons.core.result import ScenarioResult
from comparisons.judge import compare_frames
from scenarios import Scenario, load
from scenarios.model_interface import finest
from scenarios.trajectory import atomic_write_bytes

DISTANCE_CHANNELS = ("roll_rad", "yaw_rad", "pitch_rad", "_tip_")


def distance(result: ScenarioResult) -> float | None:
    """The worst normalized error of a pair's result over the attitude angles and tip deflections."""
    values = [
        m["normalized"]
        for c, m in result.metrics.items()
        if any(k in c for k in DISTANCE_CHANNELS) and m["normalized"] is not None
    ]
    return max(values) if values else None


def refinement_points(
    sc: Scenario, models: tuple[str, str]
) -> list[tuple[str, float, tuple[str, ...], tuple[str, ...]]]:
    """(study, resolution, overrides of A, overrides of B) for every point: each model's own refinements
    (``StudyHooks.refinements``), the other model at its finest."""
    specs = [registry.get(m) for m in models]
    points = [list(s.studies.refinements(sc, s.options(sc))) if s.studies.refinements is not None else []
              for s in specs]  # fmt: skip
    fine = [finest(p) for p in points]
    rows = [(p.study, p.resolution, p.overrides, fine[1]) for p in points[0]]
    rows += [(p.study, p.resolution, fine[0], p.overrides) for p in points[1]]
    return rows


def refinement_distance(
    name: str,
    out_dir: Path,
    overrides: tuple[str, ...] = (),
    log: Callable[[str], None] = print,
    models: tuple[str, str] = registry.DEFAULT_PAIR,
) -> list[dict]:
    """Run every refinement point of the two models on the scenario ``name`` (each model from ``out_dir/cache``),
    compare them and write the distance table and plot into ``out_dir``; returns one row per point."""
    out_dir = Path(out_dir)
    base = load(name, overrides)
    rows = []
    plan = refinement_points(base, models)
    if not plan:
        raise InputError(f"converge: neither {models[0]} nor {models[1]} declares refinements (StudyHooks.refinements)")
    for study, resolution, set_a, set_b in plan:
        sc_a = load(name, overrides + tuple(set_a))
        sc_b = load(name, overrides + tuple(set_b))
        a, _ = run_model(models[0], sc_a, out_dir / "cache")
        b, _ = run_model(models[1], sc_b, out_dir / "cache")
        tag = f"{study.replace(' ', '_')}_{resolution:g}"
        result = compare_frames(sc_a, a, b, out_dir / "points" / tag, recording=False, plots=False)
        d = distance(result)
        rows.append({"study": study, "resolution": resolution, "distance": d,
                     "worst_channel": result.worst_channel, models[0]: " ".join(set_a),
                     models[1]: " ".join(set_b)})  # fmt: skip
        log(f"{study:18s} {resolution:8g}: distance {d if d is None else f'{d:.3e}'}")
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_bytes(out_dir / "convergence.csv", buf.getvalue().encode())
    lines = ["| study | resolution | distance | worst channel |", "|---|---|---|---|"]
    lines += [f"| {r['study']} | {r['resolution']:g} | {_f(r['distance'])} | {r['worst_channel']} |" for r in rows]
    atomic_write_bytes(out_dir / "convergence.md", ("\n".join(lines) + "\n").encode())
    from comparisons.outputs.plots import convergence_png

    atomic_write_bytes(out_dir / "convergence.png", convergence_png(rows, f"{name}: model distance vs refinement"))
    return rows


def _f(x) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.3e}"
