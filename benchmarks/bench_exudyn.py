"""Wall time of one orbit of the Exudyn model, with the previous implementation and the reference model measured
in the same run (not a test).

Cases: (a) gg_pitch_impulse_fixed_flexible (two 100 m booms), (b) gg_pitch_impulse_deploying_flexible, at the
mesh the convergence study (tests/exudyn/test_exudyn_convergence.py, docs/exudyn-model.md) calls converged. Every model
run is a fresh Python process (the same harness for all), runs alternate between the implementations, and the best
of ``--repeat`` is reported: the machine is shared, so the figures that carry are the ratios of the same run. CPU
time of the process is printed next to the wall time (less sensitive to other load on the machine). Each timed
run follows a warm-up run in its process (for Exudyn the case cut to 50 s), in both trees: the one-time cost of a
process (numba's cache load, Exudyn's first-call setup, ~0.25 s) is not the model's speed.

``--against REV``: the previous implementation, the git revision REV of this repository (``git archive`` into a
temporary folder, run with that tree first on PYTHONPATH); ``--against none`` skips it. The reference model's time
on the same case (best of the repeats after one warm-up run, numba cache) is the other model's figure.

Usage: python benchmarks/bench_exudyn.py [--elements N] [--step H] [--against REV] [--repeat K] [--no-reference]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CASES = ("gg_pitch_impulse_fixed_flexible", "gg_pitch_impulse_deploying_flexible")


def _overrides(args: argparse.Namespace) -> list[str]:
    return [f"exudyn.elements_per_boom={args.elements}", f"exudyn.step_s={args.step}"]


def worker(model: str, name: str, overrides: list[str]) -> None:
    """One timed run in this process, after the imports and a warm-up run (numba's cache load, Exudyn's first-call
    setup: ~0.25 s that a suite pays once per process, not per run; for Exudyn a 50 s cut of the case); prints a
    JSON line."""
    import scenarios

    if model == "exudyn":
        import exudyn  # noqa: F401 - imported inside simulate(); not part of the model's time

        from exudyn_model import simulate
    else:
        from reference_model import simulate
    sc = scenarios.load(name, overrides=overrides if model == "exudyn" else [])
    if model == "exudyn":
        simulate(scenarios.load(name, overrides=[*overrides, "output.duration_s=50"]))
    else:
        simulate(sc)  # numba compilation / cache load
    t0, c0 = time.perf_counter(), time.process_time()
    df = simulate(sc)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    st = df.attrs.get("model_settings", {})
    out = {"wall_s": wall, "cpu_s": cpu, "simulated_s": float(df.t_s.iloc[-1])}
    out.update({k: st[k] for k in ("steps", "segments", "spectral_radius") if k in st})
    print(json.dumps(out))


def run(tree: Path, model: str, name: str, overrides: list[str]) -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", model, name, *overrides]
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{model} {name} in {tree} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def best(runs: list[dict]) -> dict:
    b = dict(min(runs, key=lambda r: r["wall_s"]))
    b["cpu_s"] = min(r["cpu_s"] for r in runs)
    return b


def line(label: str, r: dict) -> str:
    T = r["simulated_s"]
    extra = f", {r['steps']} steps, {r['segments']} segments" if "steps" in r else ""
    return (
        f"  {label:28s} {r['wall_s']:6.2f} s wall = {T / r['wall_s']:6.0f} x real time"
        f"  (cpu {r['cpu_s']:6.2f} s = {T / r['cpu_s']:6.0f} x{extra})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elements", type=int, default=8)
    ap.add_argument("--step", type=float, default=4.0)
    ap.add_argument("--against", default="da53bef", help="git revision of the previous implementation, or 'none'")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-reference", action="store_true", help="skip the reference model's figure")
    ap.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    ap.add_argument("--json", action="store_true", help="print one JSON document of the figures at the end")
    args = ap.parse_args()
    if args.worker:
        worker(args.worker[0], args.worker[1], args.worker[2:])
        return
    ov = _overrides(args)
    results: list[dict] = []
    print(f"machine: {describe()}")
    print(f"mesh {args.elements} elements/boom, h <= {args.step} s; best of {args.repeat} fresh processes per figure")
    with tempfile.TemporaryDirectory() as tmp:
        prev: Path | None = None
        if args.against.lower() != "none":
            prev = Path(tmp) / "previous"
            prev.mkdir()
            archive = subprocess.run(["git", "archive", args.against], cwd=ROOT, capture_output=True, check=True)
            subprocess.run(["tar", "-x", "-C", str(prev)], input=archive.stdout, check=True)
        for name in CASES:
            now, before = [], []
            for _ in range(args.repeat):  # alternate, so both see the same machine load
                now.append(run(ROOT, "exudyn", name, ov))
                if prev is not None:
                    before.append(run(prev, "exudyn", name, ov))
            print(f"{name} ({now[0]['simulated_s']:.0f} s simulated, spectral radius {now[0]['spectral_radius']}):")
            b_now = best(now)
            print(line("exudyn model (this tree)", b_now))
            row = {"scenario": name, "exudyn": b_now, "against": args.against}
            if before:
                b_prev = best(before)
                print(line(f"exudyn model @ {args.against}", b_prev))
                print(
                    f"  speed-up vs {args.against}: {b_prev['wall_s'] / b_now['wall_s']:.2f}x wall, "
                    f"{b_prev['cpu_s'] / b_now['cpu_s']:.2f}x cpu"
                )
                row["previous"] = b_prev
            if not args.no_reference:
                ref = best([run(ROOT, "reference", name, []) for _ in range(args.repeat)])
                print(line("reference model", ref))
                print(f"  exudyn / reference wall time: {b_now['wall_s'] / ref['wall_s']:.1f}")
                row["reference"] = ref
            results.append(row)
    if args.json:
        print(json.dumps({"machine": describe(), "results": results}, indent=2))


if __name__ == "__main__":
    main()
