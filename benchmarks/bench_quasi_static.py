"""Reference model: the quasi-static booms (``[reference] quasi_static_booms = true``, docs/reference-model.md 5.4)
against the full model, in the same run.

For each case: CPU time of ``simulate`` for the full model (``auto``) and for the reduction (compilation excluded by
a short warm-up of each), the largest difference of every output channel relative to that channel's peak in the full
model, the de-spin law ``I_z(t) omega_z(t) = H_0`` (rigid rods of the deployed lengths) of each, the drift of
``|H|``. The tips' difference is the full model's undamped vibration, which the reduction leaves out: it is shown
against the deflection the impulsive events released (the static deflection at t = 0, where the full model starts
straight, and its jumps at the deployment-rate jumps), and the two models' means over windows of 50 s (15 first-mode
periods of the 35 m booms and more), which that vibration averages out.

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
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))  # oracles.despin_law
from machine import describe  # noqa: E402
from oracles.despin_law import spin_law_deviation  # noqa: E402

CASES = {
    "stiff_EI1e4": ("analytic_spin_deploy_stiff", []),
    "stiff_EI1e5": ("analytic_spin_deploy_stiff", ["booms.*.bending_stiffness_Nm2=1e5"]),
}


#: the windows over which the tips' means are compared (s)
WINDOW_S = 50.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    import scenarios
    from reference_model import simulate
    from scenarios import trajectory as traj_schema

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
        # the tips: the full model's free vibration, started by each jump of the static deflection (at t = 0 from the
        # straight boom, then at each deployment-rate jump), against the deflection those jumps released
        cut_times = sorted({float(t) for bb in sc.booms for t in bb.profile.breakpoints_s if 0.0 < t < qs.t_s.iloc[-1]})
        tq = qs.t_s.to_numpy()
        tips = {}
        for c in [c for c in channels if "_tip_" in c]:
            x, xq = full[c].to_numpy(), qs[c].to_numpy()
            peak = float(np.abs(x).max())
            if peak == 0:
                continue
            released = abs(xq[0])
            for tc in cut_times:
                k = int(np.searchsorted(tq, tc - 1e-9))
                released += abs(xq[k] - xq[k - 1])
            # means over windows of WINDOW_S (many first-mode periods: 3.3 s at 35 m), which the vibration averages out
            k = (tq // WINDOW_S).astype(int)
            means = [(x[k == j].mean(), xq[k == j].mean()) for j in np.unique(k) if np.count_nonzero(k == j) > 1]
            tips[c] = {
                "window_means_diff": float(max(abs(m - mq) for m, mq in means) / peak),
                "full_peak_m": peak,
                "qs_peak_m": float(np.abs(xq).max()),
                "released_m": released,
                "max_diff_over_released": float(np.abs(xq - x).max() / released),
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
        print("  tips (released: the jumps of the static deflection at t = 0 and at the rate jumps):")
        for c, d in r["tips"].items():
            print(
                f"    {c:18s} peak full {d['full_peak_m']:.3e} m, qs {d['qs_peak_m']:.3e} m; released "
                f"{d['released_m']:.3e} m; max |qs - full| = {d['max_diff_over_released']:.2f} x released; means "
                f"over {WINDOW_S:g} s differ by {d['window_means_diff']:.2e} of the peak"
            )


if __name__ == "__main__":
    main()
