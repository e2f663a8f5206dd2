"""Sweep throughput: cases per minute on this machine with 1 and 2 Dask workers (and serially).

A 12-case grid of the reference model (library `gg_pitch_impulse_fixed_flexible`: flexible 100 m booms, half
an orbit each, varied pitch and roll impulses, about 0.4 s a case); every worker runs one case first (imports,
numba cache) and the Dask cluster's start-up is reported separately.

    python benchmarks/bench_sweep.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402

SPEC = {
    "base": "gg_pitch_impulse_fixed_flexible",
    "models": ["reference"],
    "set": ["output.duration_orbits=0.5", "output.step_s=20.0"],
    "grid": {"initial.pitch_rate_thetadot": [0.2, 0.4, 0.6, 0.8, 1.0, 1.2], "initial.roll_rate_thetadot": [0.0, 0.1]},
}


def main() -> None:
    from comparisons.core.executor import Executor
    from comparisons.studies.sweep import make_case, parse_spec, run_case

    spec = parse_spec(SPEC)
    cases = [make_case(spec, "reference", p) for p in spec.points]
    run_case(cases[0])  # numba compilation / cache load outside the timing
    print(f"machine: {describe()}")
    results = {}
    for workers in (0, 1, 2):
        with tempfile.TemporaryDirectory():
            t0 = time.perf_counter()
            with Executor(workers=workers) as ex:
                startup = time.perf_counter() - t0
                if ex.client is not None:  # warm every worker (imports, numba cache) before timing
                    ex.client.run(run_case, cases[0])
                t1 = time.perf_counter()
                rows: list[dict] = []
                ex.map(run_case, cases, rows.append, progress=False)
                wall = time.perf_counter() - t1
        rate = len(rows) / wall * 60.0
        results[workers] = rate
        label = "serial" if workers == 0 else f"{workers} worker{'s' if workers > 1 else ''}"
        print(
            f"{label:10s}: {len(rows)} cases in {wall:6.2f} s = {rate:6.1f} cases/min (cluster start {startup:.1f} s)"
        )
    print(f"scaling efficiency 2 vs 1 workers: {results[2] / (2 * results[1]):.0%}")


if __name__ == "__main__":
    main()
