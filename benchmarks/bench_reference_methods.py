"""Reference model: its compiled integrators, Radau IIA (``method = "radau5"``) and Dormand-Prince 5(4)
(``"dopri5"``), against LSODA, in the same run.

For each case: wall time of ``simulate`` with each method (compilation excluded by a short warm-up of each), the
ratios to LSODA, the compiled methods' counters (right-hand-side calls, Jacobians, LU factorisations, steps, rejected
steps), the method ``auto`` picks, and the machine. Cases: the deploying gravity-gradient
orbit, the spinning flexible deployment (4 modes) and the stiff-boom spinning deployment (EI = 1e4 N m^2, and 1e6
via overrides), each for the simulated time shown.

    python benchmarks/bench_reference_methods.py [--cases NAME ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402

CASES = {
    "gg_deploying_orbit": ("gg_pitch_impulse_deploying_flexible", []),
    "spin_flexible_100s": ("spin_deploy_flexible", ["output.duration_s=100"]),
    "spin_stiff_EI1e4_100s": ("analytic_spin_deploy_stiff", ["output.duration_s=100"]),
    "spin_stiff_EI1e6_100s": (
        "analytic_spin_deploy_stiff",
        ["booms.*.bending_stiffness_Nm2=1e6", "output.duration_s=100"],
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    import scenarios
    from reference_model import integrators, options_of, simulate
    from reference_model.method import resolve_method, stiffness_ratio

    states: list = []
    base = integrators.IntegratorState

    class Recorded(base):  # keeps the counters of each run
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            states.append(self)

    integrators.IntegratorState = Recorded
    methods = ("radau5", "dopri5", "LSODA")
    for method in methods:  # compilation / cache load outside the timings
        simulate(scenarios.load("spin_deploy_flexible", ["output.duration_s=2", f"reference.method={method}"]))
    results = []
    for key in args.cases:
        name, overrides = CASES[key]
        row = {"case": key, "scenario": name, "overrides": overrides}
        sc = scenarios.load(name, overrides)
        row["simulated_s"] = float(sc.times_s()[-1])
        row["stiffness_ratio"] = stiffness_ratio(sc, options_of(sc))
        row["auto_picks"] = resolve_method(sc, options_of(sc))
        for method in methods:
            sc = scenarios.load(name, [*overrides, f"reference.method={method}"])
            t0 = time.perf_counter()
            simulate(sc)
            row[f"{method}_s"] = time.perf_counter() - t0
            if method != "LSODA":
                c = states[-1].counters
                row[f"{method}_counters"] = dict(zip(("nfev", "njev", "nlu", "nstep", "nreject"), map(int, c)))
        row["radau5_over_LSODA"] = row["radau5_s"] / row["LSODA_s"]
        row["dopri5_over_LSODA"] = row["dopri5_s"] / row["LSODA_s"]
        results.append(row)
        if not args.json:
            print(
                f"{key:24s} {row['simulated_s']:7.0f} s simulated: radau5 {row['radau5_s']:7.2f} s, "
                f"dopri5 {row['dopri5_s']:7.2f} s, LSODA {row['LSODA_s']:7.2f} s (radau5/LSODA "
                f"{row['radau5_over_LSODA']:.2f}, dopri5/LSODA {row['dopri5_over_LSODA']:.2f}); "
                f"auto -> {row['auto_picks']} (stiffness ratio {row['stiffness_ratio']:.3g}); "
                f"radau5 {row['radau5_counters']}, dopri5 {row['dopri5_counters']}",
                flush=True,
            )
    machine = describe()
    if args.json:
        print(json.dumps({"machine": machine, "results": results}, indent=2))
    else:
        print(f"machine: {machine}")


if __name__ == "__main__":
    main()
