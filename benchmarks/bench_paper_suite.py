"""Wall time of the paper suite (``xval validate --suite paper --workers 2``) against a previous implementation,
measured in the same run (not a test).

Each run is a fresh ``xval validate`` process on an empty output folder with ``--no-cache``, so every model run is
real; the two trees alternate, so both see the same machine load, and the best of ``--repeat`` is the figure. Two
variants: the issue's command as a user runs it (plots and ``.rrd`` recordings) and the models and verdicts alone
(``--no-plots --no-recording``). Before the timed runs each tree runs the suite once untimed: the archived tree has
no numba cache, and compiling the kernels (about a minute per process) is not the suite's speed.

The judgements must be the same: every scenario's verdict, and every channel's normalized distance within ``--atol``
of the other tree's (a faster run that judges differently is no speed-up; exit 1). The values that move are counted
and the largest moves printed: a change between the trees that is meant to move results within an integrator's
tolerance (the reference model's modal tables, docs/reference-model.md 4a) shows here.

``--against REV``: the previous implementation, git revision REV (``git archive`` into a temporary folder, run with
that tree first on PYTHONPATH).

    python benchmarks/bench_paper_suite.py [--against 2ae1032] [--repeat 2] [--workers 2] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
VARIANTS = {"with plots and recordings": [], "no plots, no recordings": ["--no-plots", "--no-recording"]}


def run_suite(tree: Path, out: Path, workers: int, flags: list[str]) -> dict:
    """One ``xval validate --suite paper`` in a fresh process of ``tree``: its wall seconds and what it judged. (No CPU
    figure: the Dask workers' processes are not all reaped by the CLI, so the children's rusage undercounts them.)"""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]))
    env.pop("XVAL_WORKERS", None)
    cmd = [sys.executable, "-m", "comparisons.cli", "validate", "--suite", "paper", "--workers", str(workers),
           "--no-cache", "--quiet", "--out", str(out), *flags]  # fmt: skip
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):  # 1: some scenario failed its verdict, still a complete run
        raise RuntimeError(f"xval validate in {tree} exited {proc.returncode}:\n{proc.stderr[-3000:]}")
    doc = json.loads((out / "metrics.json").read_text())
    judged = {
        name: {"verdict": r["verdict"], "metrics": {c: m["normalized"] for c, m in r["metrics"].items()}}
        for name, r in doc["scenarios"].items()
    }
    model_s: dict[str, float] = {}  # each model's own time summed over the scenarios (as each run measured it)
    for r in doc["scenarios"].values():
        for model, seconds in (r.get("wall_time_s") or {}).items():
            if isinstance(seconds, (int, float)) and math.isfinite(seconds):
                model_s[model] = model_s.get(model, 0.0) + seconds
    return {"wall_s": wall, "model_s": model_s, "rc": proc.returncode, "summary": doc["summary"], "judged": judged}


def _same_missing(x: float | None, y: float | None) -> bool:
    """Both values absent, or both the same non-finite value (NaN is no value, and the same on both sides)."""
    if x is None or y is None:
        return x is None and y is None
    return (math.isnan(x) and math.isnan(y)) or x == y


def compare(now: dict, prev: dict, atol: float) -> dict:
    """Verdicts and metric values (each channel's normalized distance, a fraction of the channel's scale) of two
    runs: the scenarios whose verdict differs, how many values moved, the largest moves, and whether the two judge
    alike (every verdict the same, no value moved by more than ``atol``)."""
    verdicts = sorted(
        name
        for name in set(now) | set(prev)
        if name not in now or name not in prev or now[name]["verdict"] != prev[name]["verdict"]
    )
    moves: list[tuple[float, float, str, str, float | None, float | None]] = []
    total = 0
    for name in sorted(set(now) & set(prev)):
        a, b = now[name]["metrics"], prev[name]["metrics"]
        for channel in sorted(set(a) | set(b)):
            total += 1
            x, y = a.get(channel), b.get(channel)
            if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
                if not _same_missing(x, y):  # a value on one side only, or NaN on one: a move of unknown size
                    moves.append((math.inf, math.inf, name, channel, x, y))
                continue
            if x != y:
                moves.append((abs(x - y), abs(x - y) / max(abs(x), abs(y)), name, channel, x, y))
    moves.sort(reverse=True)
    largest = moves[0][0] if moves else 0.0
    return {
        "verdicts_differ": verdicts,
        "metric_values": total,
        "moved": len(moves),
        "largest_move": largest,
        "largest_relative_move": max((m[1] for m in moves), default=0.0),
        "largest_moves": [
            {"scenario": n, "channel": c, "now": x, "previous": y, "move": d, "relative": r}
            for d, r, n, c, x, y in moves[:5]
        ],
        "atol": atol,
        "same_judgements": not verdicts and largest <= atol,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--against", default="2ae1032", help="git revision of the previous implementation")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--atol", type=float, default=1e-4, help="largest move of a normalized distance accepted "
                    "(1e-4: 0.5 %% of a 0.02 limit, the tightest of the converged table)")  # fmt: skip
    ap.add_argument("--json", action="store_true", help="print one JSON document of the figures at the end")
    args = ap.parse_args()
    print(f"machine: {describe()}", flush=True)
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        prev = Path(tmp) / "previous"
        prev.mkdir()
        archive = subprocess.run(["git", "archive", args.against], cwd=ROOT, capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(prev)], input=archive.stdout, check=True)
        trees = {"this tree": ROOT, args.against: prev}
        for label, tree in trees.items():  # untimed: numba's compilation and cache load
            print(f"warm-up run in {label} ...", flush=True)
            run_suite(tree, Path(tmp) / f"warm-{len(label)}", args.workers, VARIANTS["no plots, no recordings"])
        for variant, flags in VARIANTS.items():
            runs: dict[str, list[dict]] = {label: [] for label in trees}
            for k in range(args.repeat):
                for i, (label, tree) in enumerate(trees.items()):
                    out = Path(tmp) / f"{variant[:2]}-{i}-{k}"
                    runs[label].append(run_suite(tree, out, args.workers, flags))
                    print(f"  {variant}, {label}: {runs[label][-1]['wall_s']:.1f} s wall", flush=True)
            best = {label: min(r, key=lambda x: x["wall_s"]) for label, r in runs.items()}
            now, before = best["this tree"], best[args.against]
            same = compare(now["judged"], before["judged"], args.atol)
            results[variant] = {
                "now": {k: now[k] for k in ("wall_s", "model_s", "rc", "summary")},
                "previous": {k: before[k] for k in ("wall_s", "model_s", "rc", "summary")},
                "speedup": before["wall_s"] / now["wall_s"],
                "ratio": now["wall_s"] / before["wall_s"],
                "judgements": same,
            }
            s = now["summary"]
            print(
                f"{variant}: {now['wall_s']:.1f} s wall against {before['wall_s']:.1f} s at {args.against}: "
                f"{before['wall_s'] / now['wall_s']:.2f}x; "
                f"{s['passed']} of {s['scenarios']} pass; verdicts "
                f"{'identical' if not same['verdicts_differ'] else 'DIFFER: ' + ', '.join(same['verdicts_differ'])}; "
                f"{same['moved']} of {same['metric_values']} normalized distances moved, at most by "
                f"{same['largest_move']:.2g} ({same['largest_relative_move']:.2g} relative at most)",
                flush=True,
            )
    doc = {"suite": "paper", "workers": args.workers, "against": args.against, "repeat": args.repeat,
           "variants": results, "machine": describe()}  # fmt: skip
    if args.json:
        print(json.dumps(doc, indent=2))
    return 0 if all(r["judgements"]["same_judgements"] for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
