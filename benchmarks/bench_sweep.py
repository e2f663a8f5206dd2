"""Sweep throughput: cases per minute on this machine serially, with 1 and 2 local Dask workers, and through an
external scheduler (a ``dask scheduler`` process and a ``dask worker`` process of two single-threaded workers, started
here and stopped after).

A 12-case grid of the reference model (library `gg_pitch_impulse_fixed_flexible`: flexible 100 m booms, half
an orbit each, varied pitch and roll impulses, about 0.4 s a case); every worker runs one case first (imports,
numba cache) and the Dask cluster's start-up is reported separately.

    python benchmarks/bench_sweep.py [--json]
"""

from __future__ import annotations

import contextlib
import json
import subprocess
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


@contextlib.contextmanager
def external_scheduler(folder: Path):
    """A ``dask scheduler`` and a ``dask worker`` (two processes of one thread) as separate OS processes, the way a
    cluster is started by hand; yields the scheduler's address."""
    sfile = folder / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", str(sfile),
                               "--host", "127.0.0.1", "--port", "0", "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]  # fmt: skip
    try:
        for _ in range(300):
            if sfile.exists() and sfile.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sfile.read_text())["address"]
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2",
                                       "--nthreads", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))  # fmt: skip
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
            with contextlib.suppress(subprocess.TimeoutExpired):
                p.wait(timeout=20)


def main(argv: list[str] | None = None) -> int:
    from comparisons.core.executor import Executor
    from comparisons.studies.sweep import make_case, parse_spec, run_case

    as_json = "--json" in (sys.argv[1:] if argv is None else argv)
    spec = parse_spec(SPEC)
    cases = [make_case(spec, "reference", p) for p in spec.points]
    run_case(cases[0])  # numba compilation / cache load outside the timing
    print(f"machine: {describe()}")
    results = {}
    for workers in (0, 1, 2, "external"):
        with tempfile.TemporaryDirectory() as tmp, contextlib.ExitStack() as stack:
            scheduler = stack.enter_context(external_scheduler(Path(tmp))) if workers == "external" else None
            t0 = time.perf_counter()
            with Executor(workers=None if scheduler else workers, scheduler=scheduler) as ex:
                startup = time.perf_counter() - t0
                if ex.client is not None:  # warm every worker (imports, numba cache) before timing
                    ex.client.run(run_case, cases[0])
                t1 = time.perf_counter()
                rows: list[dict] = []
                ex.map(run_case, cases, rows.append, progress=False)
                wall = time.perf_counter() - t1
        rate = len(rows) / wall * 60.0
        results[workers] = rate
        label = {0: "serial", 1: "1 worker", 2: "2 workers", "external": "external"}[workers]
        print(
            f"{label:10s}: {len(rows)} cases in {wall:6.2f} s = {rate:6.1f} cases/min (cluster start {startup:.1f} s)"
        )
    print(f"scaling efficiency 2 vs 1 workers: {results[2] / (2 * results[1]):.0%}")
    if as_json:
        print(json.dumps({"cases": len(cases), "cases_per_min": {str(k): v for k, v in results.items()},
                          "machine": describe()}))  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
