"""How each model's cost grows with its work (issue 24, part 3), measured (not a test).

The time per simulated orbit of
* the reference model against the number of booms (2, 4, 8, 16; 4 modes per direction) and of modes per direction
  (2, 4, 8; 4 booms), with its compiled Radau IIA throughout (``auto`` would pick LSODA at 2 modes: a change of
  method, not of work),
* the Exudyn model against the elements per boom (4, 8, 16, 32; 2 booms),
* the Basilisk model against the links per boom (4, 8, 16; 2 booms),
on the flexible gravity-gradient case of Fig. 3 (``gg_pitch_impulse_fixed_flexible``: booms of 100 m, a pitch
impulse) with its booms spread evenly in the hub's x-y plane, each run over a fraction of an orbit; and the fitted
exponent p of time ~ work^p (least squares on the logs). Each figure's baseline is the smallest size of the same run
on the same machine (the ratio column). ``--json`` prints the results for ``benchmarks/performance.py``.

Usage: python benchmarks/bench_scaling.py [--json] [--only reference|exudyn|basilisk] [--orbits 0.1]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from machine import describe  # noqa: E402

import scenarios  # noqa: E402
from scenarios.library import library_paths  # noqa: E402

BASE = "gg_pitch_impulse_fixed_flexible"


def _toml(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _write_table(path: Path, table: dict) -> None:
    """A scenario table as TOML (the shapes the library uses: scalars, arrays, tables, an array of tables)."""
    lines = [f"{k} = {_toml(v)}" for k, v in table.items() if not isinstance(v, (dict, list)) or
             (isinstance(v, list) and not (v and isinstance(v[0], dict)))]  # fmt: skip
    for k, v in table.items():
        if isinstance(v, dict):
            lines.append(f"\n[{k}]")
            lines += [f"{kk} = {_toml(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                lines.append(f"\n[[{k}]]")
                lines += [f"{kk} = {_toml(vv)}" for kk, vv in item.items()]
    path.write_text("\n".join(lines) + "\n")


def scenario_with_booms(n: int, folder: Path, overrides: list[str]) -> scenarios.Scenario:
    """Fig. 3's case with ``n`` identical booms at azimuths 2 pi k / n in the hub's x-y plane (n = 2: the library's)."""
    table = tomllib.loads(library_paths()[BASE].read_text())
    boom = table["booms"][0]
    booms = []
    for k in range(n):
        phi = 2.0 * math.pi * k / n
        booms.append({**boom, "name": f"boom{k + 1}", "direction": [math.cos(phi), math.sin(phi), 0.0]})
    table["booms"] = booms
    table["name"] = f"scaling_{n}_booms"
    path = folder / f"scaling_{n}_booms.toml"
    _write_table(path, table)
    return scenarios.load(path, overrides)


def _time(simulate, sc) -> float:
    """CPU seconds of one run (the machine is shared: CPU time is what the work costs)."""
    t0 = time.process_time()
    simulate(sc)
    return time.process_time() - t0


def _fit(sizes: list[int], times: list[float]) -> float:
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def _series(label: str, param: str, sizes: list[int], make, simulate, orbits: float) -> dict:
    _time(simulate, make(sizes[0]))  # warm-up: numba's compilation, Exudyn's first system
    per_orbit = []
    for n in sizes:
        sc = make(n)
        per_orbit.append(_time(simulate, sc) / orbits)
    return {"label": label, "param": param, "sizes": sizes, "cpu_s_per_orbit": per_orbit,
            "exponent": _fit(sizes, per_orbit)}  # fmt: skip


def run(only: str | None, orbits: float) -> dict:
    out: dict = {"orbits": orbits, "series": []}
    dur = f"output.duration_orbits={orbits}"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if only in (None, "reference"):
            from reference_model import simulate

            fixed = 'reference.method="radau5"'  # one integrator throughout: `auto` picks LSODA at 2 modes

            out["series"].append(
                _series(
                    "reference model, booms (4 modes per direction)",
                    "booms",
                    [2, 4, 8, 16],
                    lambda n: scenario_with_booms(n, folder, [dur, fixed, "reference.modes_per_direction=4"]),
                    simulate,
                    orbits,
                )
            )
            out["series"].append(_series(
                "reference model, modes per direction (4 booms)", "modes", [2, 4, 8],
                lambda n: scenario_with_booms(4, folder, [dur, fixed, f"reference.modes_per_direction={n}"]), simulate,
                orbits))  # fmt: skip
        if only in (None, "exudyn"):
            from exudyn_model import simulate

            out["series"].append(
                _series(
                    "Exudyn model, elements per boom (2 booms)",
                    "elements",
                    [4, 8, 16, 32],
                    lambda n: scenarios.load(BASE, [dur, f"exudyn.elements_per_boom={n}"]),
                    simulate,
                    orbits,
                )
            )
        if only in (None, "basilisk"):
            from basilisk_model import simulate

            out["series"].append(
                _series(
                    "Basilisk model, links per boom (2 booms)",
                    "links",
                    [4, 8, 16],
                    lambda n: scenarios.load(BASE, [dur, f"basilisk.links_per_boom={n}"]),
                    simulate,
                    orbits / 5.0,
                )
            )
    out["machine"] = describe()
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--only", choices=["reference", "exudyn", "basilisk"])
    p.add_argument("--orbits", type=float, default=0.1, help="simulated orbits per run (Basilisk: a fifth of it)")
    args = p.parse_args(argv)
    res = run(args.only, args.orbits)
    for s in res["series"]:
        cells = ", ".join(f"{n} {s['param']}: {t:.3g} s" for n, t in zip(s["sizes"], s["cpu_s_per_orbit"]))
        print(f"{s['label']}: {cells}; exponent {s['exponent']:.2f}")
    print(res["machine"])
    if args.json:
        print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
