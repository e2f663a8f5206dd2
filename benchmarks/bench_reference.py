"""Wall time of the reference model on the benchmark case of issue 2.

One orbit of the deploying two-boom gravity-gradient case (library
``gg_pitch_impulse_deploying_flexible``: 0.5 -> 100 m at 0.1 m/s, 2 modes per
direction, rtol 1e-8). The first run (numba compilation / cache load) is
reported separately; the figure is the best of the timed repeats.

    python benchmarks/bench_reference.py [--repeat 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--scenario", default="gg_pitch_impulse_deploying_flexible")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    import scenarios
    from reference_model import simulate

    sc = scenarios.load(args.scenario)
    t0 = time.perf_counter()
    simulate(sc)
    first = time.perf_counter() - t0
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        df = simulate(sc)
        times.append(time.perf_counter() - t0)
    result = {
        "scenario": sc.name,
        "simulated_s": float(df.t_s.iloc[-1]),
        "first_run_s": first,
        "best_s": min(times),
        "median_s": statistics.median(times),
        "real_time_factor": float(df.t_s.iloc[-1]) / min(times),
        "machine": describe(),
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(
            f"{sc.name}: {result['simulated_s']:.0f} s simulated in {result['best_s']:.3f} s "
            f"(median {result['median_s']:.3f} s, first run {first:.2f} s incl. JIT cache), "
            f"{result['real_time_factor']:.0f}x real time on {result['machine']}"
        )


if __name__ == "__main__":
    main()
