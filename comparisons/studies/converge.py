"""Convergence evidence: how the distance between the models shrinks as each is refined.

Three studies, each refining one discretisation while the other model stays at its finest setting:
reference-model modes per direction, Exudyn elements per boom, Exudyn time step. The distance is the
worst normalized error over the attitude angles and tip deflections (``docs/comparisons.md``).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from comparisons.runner import compare_frames, run_model
from scenarios import Scenario, load
from scenarios.trajectory import atomic_write_bytes

DISTANCE_CHANNELS = ("roll_rad", "yaw_rad", "pitch_rad", "_tip_")


def distance(result) -> float | None:
    values = [
        m["normalized"]
        for c, m in result.metrics.items()
        if any(k in c for k in DISTANCE_CHANNELS) and m["normalized"] is not None
    ]
    return max(values) if values else None


def studies(sc: Scenario) -> list[tuple[str, float, list[str], list[str]]]:
    """(study, resolution, reference overrides, exudyn overrides) for every point."""
    ex = sc.exudyn
    n_fine = 4
    e_fine, h_fine = 2 * ex.elements_per_boom, ex.step_s / 2
    points = []
    for n in (1, 2, 3, 4):
        points.append(("reference modes", float(n), [f"reference.modes_per_direction={n}"],
                       [f"exudyn.elements_per_boom={e_fine}", f"exudyn.step_s={h_fine}"]))  # fmt: skip
    for e in sorted({max(1, ex.elements_per_boom // 2), ex.elements_per_boom, e_fine}):
        points.append(("exudyn elements", float(e), [f"reference.modes_per_direction={n_fine}"],
                       [f"exudyn.elements_per_boom={e}", f"exudyn.step_s={h_fine}"]))  # fmt: skip
    for h in (2 * ex.step_s, ex.step_s, h_fine):
        points.append(("exudyn time step", 1.0 / h, [f"reference.modes_per_direction={n_fine}"],
                       [f"exudyn.elements_per_boom={e_fine}", f"exudyn.step_s={h}"]))  # fmt: skip
    return points


def converge(name: str, out_dir: Path, overrides: tuple[str, ...] = (), log=print) -> list[dict]:
    out_dir = Path(out_dir)
    base = load(name, overrides)
    rows = []
    for study, resolution, ref_set, exu_set in studies(base):
        sc_ref = load(name, overrides + tuple(ref_set))
        sc_exu = load(name, overrides + tuple(exu_set))
        a, _ = run_model("reference", sc_ref, out_dir / "cache")
        b, _ = run_model("exudyn", sc_exu, out_dir / "cache")
        tag = f"{study.replace(' ', '_')}_{resolution:g}"
        result = compare_frames(sc_ref, a, b, out_dir / "points" / tag, recording=False, plots=False)
        d = distance(result)
        rows.append({"study": study, "resolution": resolution, "distance": d,
                     "worst_channel": result.worst_channel, "reference": " ".join(ref_set),
                     "exudyn": " ".join(exu_set)})  # fmt: skip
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
