"""Wall time of a validation suite serially and on Dask, measured in the same run (the ratio is the figure).

Each run starts from an empty output folder and an empty trajectory cache, so every model run is real; the
serial run is the baseline of the ratio. The outputs must agree (verdicts and metrics), or the benchmark says
so and exits 1: a faster run that judges differently is no speed-up.

    python benchmarks/bench_validate.py [--suite paper-coarse] [--workers 2] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402


def _run(suite: str, out: Path, workers: int) -> tuple[float, dict]:
    from comparisons.cli import main

    t0 = time.perf_counter()
    rc = main(["validate", "--suite", suite, "--out", str(out), "--no-recording", "--quiet", "--workers", str(workers)])
    wall = time.perf_counter() - t0
    doc = json.loads((out / "metrics.json").read_text())
    judged = {
        k: (r["verdict"], {c: m["normalized"] for c, m in r["metrics"].items()}) for k, r in doc["scenarios"].items()
    }
    return wall, {"rc": rc, "judged": judged, "summary": doc["summary"]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--suite", default="paper-coarse")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        serial_s, serial = _run(args.suite, Path(tmp) / "serial", 0)
        dask_s, dask = _run(args.suite, Path(tmp) / "dask", args.workers)
    same = serial["judged"] == dask["judged"]
    result = {
        "suite": args.suite,
        "scenarios": serial["summary"]["scenarios"],
        "passed": serial["summary"]["passed"],
        "serial_s": serial_s,
        "dask_s": dask_s,
        "workers": args.workers,
        "speedup": serial_s / dask_s,
        "identical_judgements": same,
        "machine": describe(),
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(
            f"{args.suite}: {result['scenarios']} scenarios ({result['passed']} pass); serial {serial_s:.1f} s, "
            f"Dask with {args.workers} workers {dask_s:.1f} s: {result['speedup']:.2f}x; "
            f"judgements {'identical' if same else 'DIFFER'}; {result['machine']}"
        )
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
