"""Wall time of one orbit of the Exudyn model (not a test).

Cases: (a) gg_pitch_impulse_fixed_flexible (two 100 m booms), (b) gg_pitch_impulse_deploying_flexible, at the
mesh the convergence study (tests/test_exudyn_convergence.py, docs/exudyn-model.md) calls converged.
Usage: python benchmarks/bench_exudyn.py [--elements N] [--step H]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import scenarios
from exudyn_model import simulate

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--elements", type=int, default=8)
    ap.add_argument("--step", type=float, default=4.0)
    ap.add_argument("--spectral-radius", type=float, default=None)
    args = ap.parse_args()
    print(f"machine: {describe()}")
    for name in ("gg_pitch_impulse_fixed_flexible", "gg_pitch_impulse_deploying_flexible"):
        sc = scenarios.load(name, overrides=[f"exudyn.elements_per_boom={args.elements}", f"exudyn.step_s={args.step}"])
        t0 = time.perf_counter()
        df = simulate(sc)
        wall = time.perf_counter() - t0
        T = float(df.t_s.iloc[-1])
        st = df.attrs["model_settings"]
        print(
            f"{name}: {T:.0f} s simulated in {wall:.2f} s wall = {T / wall:.0f} x real time "
            f"({st['steps']} steps, {st['segments']} segments, {args.elements} elements/boom, h <= {args.step} s, "
            f"spectral radius {st['spectral_radius']})"
        )


if __name__ == "__main__":
    main()
