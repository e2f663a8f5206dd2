"""Reference model: the quasi-static booms (``[reference] quasi_static_booms = true``, docs/reference-model.md 5.4)
against the full model, in the same run.

For each case: CPU time of ``simulate`` for the full model (``auto``) and for the reduction (compilation excluded by
a short warm-up of each), the largest difference of every output channel relative to that channel's peak in the full
model, the de-spin law ``I_z(t) omega_z(t) = H_0`` (rigid rods of the deployed lengths) of each, the drift of
``|H|``, and the reduction's fixed point (balances, iterations, the largest contraction factor measured). The tip
channels' difference is also split into the full model's vibration about its own running mean (over the first
bending period of the longest boom) and the difference of that mean from the reduction.

    python benchmarks/bench_quasi_static.py [--cases NAME ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402

CASES = {
    "stiff_EI1e4": ("analytic_spin_deploy_stiff", []),
    "stiff_EI1e5": ("analytic_spin_deploy_stiff", ["booms.*.bending_stiffness_Nm2=1e5"]),
}


def spin_law_deviation(df, sc) -> float:
    """max |I_z(t) w_z(t) / H_0 - 1| with I_z(t) of rigid rods of the deployed lengths (booms radial from O_0)."""
    Iz = np.full(len(df), sc.hub.inertia[2, 2])
    for i, b in enumerate(sc.booms, start=1):
        Iz += b.density_kgpm * df[f"boom{i}_length_m"].to_numpy() ** 3 / 3
    H_z = Iz * df.omega_z_radps.to_numpy()
    return float(np.abs(H_z / H_z[0] - 1).max())


def running_mean(x: np.ndarray, window: int) -> np.ndarray:
    """Centred running mean over ``window`` samples (shorter at the ends)."""
    c = np.concatenate(([0.0], np.cumsum(x)))
    n = len(x)
    lo = np.clip(np.arange(n) - window // 2, 0, n)
    hi = np.clip(np.arange(n) + window // 2 + 1, 0, n)
    return (c[hi] - c[lo]) / (hi - lo)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    import scenarios
    from reference_model import simulate
    from scenarios import trajectory as traj_schema
    from scenarios.shapes import CANTILEVER_BETAS

    qs_on = ["reference.quasi_static_booms=true"]
    for extra in ([], qs_on):  # compilation / cache load outside the timings
        simulate(scenarios.load("analytic_spin_deploy_stiff", ["output.duration_s=2", *extra]))
    results = []
    for key in args.cases:
        name, overrides = CASES[key]
        sc = scenarios.load(name, overrides)
        t = time.process_time()
        full = simulate(sc)
        cpu_full = time.process_time() - t
        sc_qs = scenarios.load(name, [*overrides, *qs_on])
        t = time.process_time()
        qs = simulate(sc_qs)
        cpu_qs = time.process_time() - t
        channels = [c for c in traj_schema.row_columns(len(sc.booms)) if c not in ("t_s", "t_orbits")]
        errors = {}
        for c in channels:
            peak = float(np.abs(full[c]).max())
            errors[c] = float(np.abs(qs[c] - full[c]).max() / peak) if peak > 0 else 0.0
        # the tips: the full model's vibration about its running mean, and that mean against the reduction
        b = sc.booms[0]
        L_max = max(bb.total_length_m for bb in sc.booms)
        w1 = CANTILEVER_BETAS[0] ** 2 * np.sqrt(b.bending_stiffness_v_Nm2 / b.density_kgpm) / L_max**2
        window = max(1, int(round(2 * np.pi / w1 / sc.output.step_s)))
        tips = {}
        for c in [c for c in channels if "_tip_" in c]:
            x = full[c].to_numpy()
            peak = float(np.abs(x).max())
            if peak == 0:
                continue
            mean = running_mean(x, window)
            tips[c] = {
                "full_peak_m": peak,
                "qs_peak_m": float(np.abs(qs[c]).max()),
                "vibration_about_mean": float(np.abs(x - mean).max() / peak),
                "mean_vs_qs": float(np.abs(mean - running_mean(qs[c].to_numpy(), window)).max() / peak),
            }
        H = {}
        for label, df in (("full", full), ("qs", qs)):
            Hv = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
            H[label] = float(np.abs(Hv - Hv[0]).max() / np.linalg.norm(Hv[0]))
        results.append(
            {
                "case": key,
                "scenario": name,
                "overrides": overrides,
                "cpu_full_s": cpu_full,
                "cpu_qs_s": cpu_qs,
                "speed_up": cpu_full / cpu_qs,
                "method_full": full.attrs["model_settings"]["method_used"],
                "method_qs": qs.attrs["model_settings"]["method_used"],
                "spin_law_full": spin_law_deviation(full, sc),
                "spin_law_qs": spin_law_deviation(qs, sc_qs),
                "H_drift": H,
                "errors_rel_peak": errors,
                "tips": tips,
                "running_mean_window_s": window * sc.output.step_s,
            }
        )
    out = {"machine": describe(), "results": results}
    if args.json:
        print(json.dumps(out, indent=1))
        return
    for r in results:
        print(f"\n{r['case']} ({r['scenario']} {' '.join(r['overrides'])})")
        print(
            f"  CPU full ({r['method_full']}) {r['cpu_full_s']:.2f} s, quasi-static ({r['method_qs']}) "
            f"{r['cpu_qs_s']:.2f} s: {r['speed_up']:.1f}x"
        )
        print(f"  de-spin law max |I_z w_z / H_0 - 1|: full {r['spin_law_full']:.2e}, qs {r['spin_law_qs']:.2e}")
        print(f"  |H - H_0| / |H_0|: full {r['H_drift']['full']:.2e}, qs {r['H_drift']['qs']:.2e}")
        print("  max |qs - full| / peak(full):")
        for c, e in r["errors_rel_peak"].items():
            print(f"    {c:24s} {e:.2e}")
        print(f"  tips (running mean over {r['running_mean_window_s']:g} s):")
        for c, d in r["tips"].items():
            print(
                f"    {c:18s} peak full {d['full_peak_m']:.3e} m qs {d['qs_peak_m']:.3e} m; full's vibration about "
                f"its mean {d['vibration_about_mean']:.2e}, mean vs qs {d['mean_vs_qs']:.2e} of the peak"
            )


if __name__ == "__main__":
    main()
