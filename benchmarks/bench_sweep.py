"""Sweep throughput: cases per minute on this machine with 1 and 2 Dask workers (and serially).

A 12-case grid of the reference model (library `analytic_pitch_libration`, one orbit each, varied initial
pitch and roll) into a fresh folder per run; the Dask cluster's start-up is timed separately.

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
    "base": "analytic_pitch_libration",
    "models": ["reference"],
    "set": ["output.duration_orbits=1.0", "output.step_s=60.0"],
    "grid": {"initial.pitch_deg": [1.0, 5.0, 10.0, 20.0, 30.0, 40.0], "initial.roll_deg": [0.0, 2.0]},
}


def main() -> None:
    from comparisons.sweep import Executor, make_case, parse_spec, run_case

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
                if ex.client is not None:  # warm the workers (imports, numba cache) before timing
                    ex.client.run(lambda: __import__("reference_model"))
                t1 = time.perf_counter()
                rows: list[dict] = []
                ex.map(cases, rows.append, progress=False)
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
