"""Parametric sweeps on Dask: independent cases, results streamed into a Parquet dataset, resumable.

A sweep spec (TOML, ``docs/sweeps.md``)::

    base = "gg_roll_impulse_fixed_rigid"          # library name or path
    models = ["reference"]                        # or ["reference", "exudyn"]
    set = ["output.duration_orbits=1.0"]          # overrides applied to every case
    [grid]                                        # full factorial over dotted scenario keys
    "initial.roll_rate_thetadot" = [0.25, 0.5, 1.0]
    [sample]                                      # or a seeded Latin-hypercube design
    n = 16
    seed = 1
    ranges = { "booms.*.deploy_rate_mps" = [0.02, 0.5] }
    [outcome]
    large_excursion_deg = 60.0                    # large excursion: |roll| or |yaw| above it (time recorded)
    boundary = "tumbling"                         # the flag refined and contoured: "tumbling" or "large_excursion"
    map = "max_angle_deg"                         # outcome drawn on stability maps
    [refine]                                      # optional: bisect the boundary along one parameter
    parameter = "initial.roll_rate_thetadot"
    tolerance = 0.02
    [check]                                       # optional: run these models at the points that bracket
    models = ["exudyn"]                           # the refined boundary

Every case is one task: load the base scenario with the case's overrides, run one model, extract the
outcomes: the motion class of ``comparisons.core.motion`` (bounded libration or tumbling, with the tumbling time and
the deciding test) and the large-excursion time, plus peaks. A case is identified by a content hash of (scenario
inputs, model, code, outcome definition), and its row is written as ``DIR/results/case-HASH.parquet`` the moment
it finishes: a killed sweep resumes where it stopped and never repeats a finished case;
``pandas.read_parquet(DIR / "results")`` reads the table.
A failing case is a row with ``status = "failed"`` and its reason.

Refinement (:func:`refine_boundary`): adjacent grid points whose boundary flag differs bracket the boundary; each
iteration bisects all brackets at once. The maps are drawn by ``comparisons.studies.stability_map`` (which imports this
module, never the reverse).
"""

from __future__ import annotations

import functools
import hashlib
import io
import itertools
import json
import math
import os
import time
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from comparisons.core import registry
from comparisons.core.executor import Executor
from comparisons.core.motion import DEFAULT_EXCURSION_DEG, UNDETERMINED, classify
from scenarios import ScenarioError, load, read_toml
from scenarios.tables import format_number, number, show_value
from scenarios.trajectory import atomic_write_bytes

OUTCOMES = (
    "max_roll_deg",
    "max_yaw_deg",
    "max_pitch_deg",
    "max_angle_deg",
    "motion",
    "tumbling",
    "tumbling_s",
    "tumbling_orbits",
    "tumbling_test",
    "large_excursion",
    "large_excursion_s",
    "large_excursion_orbits",
    "max_tip_over_length",
    "final_spin_radps",
)
#: outcomes a map can draw (numbers)
MAP_OUTCOMES = tuple(o for o in OUTCOMES if o not in ("motion", "tumbling", "tumbling_test", "large_excursion"))
#: flags a boundary can be refined and contoured on
BOUNDARY_FLAGS = ("tumbling", "large_excursion")
#: bumped when the outcome columns change, so cached rows of an older definition are recomputed
OUTCOME_VERSION = "motion-1"
#: the most cases (parameter points x models) a spec may have: each is at least one model run (0.1 s to minutes; the
#: library's sweeps take 11-37), so 10 000 is a day or more on 2 cores, and the results folder holds one file per
#: case; a larger study is several specs. Checked before any point is built (a 10^9-point [sample] took 7.9 GB)
MAX_CASES = 10_000
#: the most bisection iterations of [refine] (each halves every bracket: 30 is a billionth of the first one)
MAX_REFINE_ITERATIONS = 30


@dataclass(frozen=True)
class SweepSpec:
    base: str
    models: tuple[str, ...]
    base_overrides: tuple[str, ...]
    parameters: tuple[str, ...]
    points: tuple[tuple[Any, ...], ...]  # one tuple of parameter values per case
    threshold_deg: float  # large-excursion threshold
    map_outcome: str
    boundary_flag: str = "tumbling"
    refine_parameter: str | None = None
    refine_tolerance: float | None = None
    refine_iterations: int = 8
    check_models: tuple[str, ...] = ()
    source: str = ""
    raw: dict = field(default_factory=dict, compare=False)

    def grid_shape(self) -> tuple[int, ...] | None:
        grid = self.raw.get("grid")
        return tuple(len(v) for v in grid.values()) if grid else None


def _err(key: str, msg: str) -> ScenarioError:
    return ScenarioError(f"{key}: {msg}")


def parse_spec(data: dict, source: str = "") -> SweepSpec:
    """Validate a sweep table; errors name the key."""
    known = {"base", "models", "set", "grid", "sample", "outcome", "refine", "check", "title", "description"}
    for key in data:
        if key not in known:
            raise _err(_key_text(key), f"unknown key (known: {sorted(known)})")
    base = data.get("base")
    if not isinstance(base, str) or not base:
        raise _err("base", "required: a library scenario name or a .toml path")
    known_models = registry.model_names()
    models = _model_list(data.get("models", [registry.DEFAULT_PAIR[0]]), "models", known_models, required=True)
    base_set = data.get("set", [])
    if not isinstance(base_set, list) or not all(isinstance(x, str) for x in base_set):
        raise _err("set", f"expected a list of KEY=VALUE overrides, got {show_value(base_set)}")
    base_set = tuple(base_set)
    load(base, base_set)  # the base must validate on its own
    grid, sample = data.get("grid"), data.get("sample")
    if bool(grid) == bool(sample):
        raise _err("grid", "give exactly one of [grid] or [sample]")
    if grid:
        if not isinstance(grid, dict):
            raise _err("grid", f"expected a table of parameter = [values], got {show_value(grid)}")
        params = tuple(grid)
        for p, values in grid.items():
            if not isinstance(values, list) or not values:
                raise _err(f"grid.{_key_text(p)}", "expected a non-empty list of values")
        n_points = math.prod(len(v) for v in grid.values())
        _check_case_count(n_points, len(models), "grid", " x ".join(str(len(v)) for v in grid.values()) + " points")
        points = tuple(itertools.product(*grid.values()))
    else:
        if not isinstance(sample, dict):
            raise _err("sample", f"expected a table (n, seed, ranges), got {show_value(sample)}")
        for key in sample:
            if key not in ("n", "seed", "ranges"):
                raise _err(f"sample.{_key_text(key)}", "unknown key (known: n, ranges, seed)")
        n, seed, ranges = sample.get("n"), sample.get("seed", 0), sample.get("ranges", {})
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise _err("sample.n", f"expected a positive integer, got {show_value(n)}")
        _check_case_count(n, len(models), "sample.n", f"{n} points")
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
            raise _err("sample.seed", f"expected an integer from 0 to 2^63 - 1, got {show_value(seed)}")
        if not isinstance(ranges, dict) or not ranges:
            raise _err("sample.ranges", "expected a table of parameter = [low, high]")
        params = tuple(ranges)
        bounds = [_sample_range(ranges[p], f"sample.ranges.{_key_text(p)}") for p in params]
        points = tuple(latin_hypercube(n, bounds, seed))
    outcome = data.get("outcome", {})
    if not isinstance(outcome, dict):
        raise _err("outcome", f"expected a table, got {show_value(outcome)}")
    if "unstable_if_angle_exceeds_deg" in outcome:
        raise _err(
            "outcome.unstable_if_angle_exceeds_deg",
            "renamed to large_excursion_deg: an angle crossing is a large excursion, not instability "
            "(tumbling is classified by comparisons.core.motion, docs/motion.md)",
        )
    for key in outcome:
        if key not in ("large_excursion_deg", "map", "boundary"):
            raise _err(f"outcome.{_key_text(key)}", "unknown key (known: large_excursion_deg, map, boundary)")
    threshold = number(outcome.get("large_excursion_deg", DEFAULT_EXCURSION_DEG), "outcome.large_excursion_deg")
    if not 0 < threshold < 180:
        raise _err("outcome.large_excursion_deg", "must be in (0, 180) deg")
    map_outcome = outcome.get("map", "max_angle_deg")
    if map_outcome not in MAP_OUTCOMES:
        raise _err("outcome.map", f"must be one of {list(MAP_OUTCOMES)}")
    flag = outcome.get("boundary", "tumbling")
    if flag not in BOUNDARY_FLAGS:
        raise _err("outcome.boundary", f"must be one of {list(BOUNDARY_FLAGS)}")
    refine = data.get("refine")
    r_param = r_tol = None
    r_iter = 8
    if refine:
        if not isinstance(refine, dict):
            raise _err("refine", f"expected a table (parameter, tolerance), got {show_value(refine)}")
        r_param, r_tol = refine.get("parameter"), refine.get("tolerance")
        r_iter = refine.get("max_iterations", 8)
        if isinstance(r_iter, bool) or not isinstance(r_iter, int) or not 1 <= r_iter <= MAX_REFINE_ITERATIONS:
            limit = f"an integer from 1 to {MAX_REFINE_ITERATIONS}"
            raise _err("refine.max_iterations", f"{limit}, got {show_value(r_iter)}")
        if not isinstance(r_param, str) or r_param not in params or not grid:
            raise _err("refine.parameter", f"must be one of the [grid] parameters {list(params)}")
        if isinstance(r_tol, bool) or not isinstance(r_tol, (int, float)) or not 0 < r_tol < math.inf:
            raise _err("refine.tolerance", "expected a positive number (in the parameter's unit)")
    check_table = data.get("check") or {}
    if not isinstance(check_table, dict):
        raise _err("check", f"expected a table (models), got {show_value(check_table)}")
    check = _model_list(check_table.get("models", []), "check.models", known_models, required=False)
    if models[0] in check:
        raise _err("check.models", f"{show_value(models[0])} is the model whose boundary is refined: checking it "
                   "against itself measures nothing; name other models")  # fmt: skip
    spec = SweepSpec(base, models, base_set, params, points, threshold, map_outcome, flag, r_param, r_tol, r_iter,
                     check, source, data)  # fmt: skip
    for point in spec.points[:1] + spec.points[-1:]:  # every parameter must be a valid override, for every model
        registry.check_scenario(load(base, base_set + case_overrides(spec.parameters, point)), models + check)
    return spec


def _key_text(key: object) -> str:
    """A key of the spec as a message names it (cut short when absurdly long)."""
    return key if isinstance(key, str) and len(key) <= 100 else show_value(key)


def _model_list(value: Any, key: str, known: list[str], required: bool) -> tuple[str, ...]:
    """A list of registered model names (non-empty when ``required``)."""
    if not isinstance(value, list) or not all(isinstance(m, str) for m in value) or (required and not value):
        what = "a non-empty list" if required else "a list"
        raise _err(key, f"{what} of registered model names ({', '.join(known)}), got {show_value(value)}")
    for m in value:
        if m not in known:
            raise _err(key, f"unknown model {show_value(m)} (registered: {', '.join(known)})")
    twice = sorted({m for m in value if value.count(m) > 1})
    if twice:
        raise _err(key, f"{show_value(twice[0])} is named twice: a model's cases against itself measure nothing")
    return tuple(value)


def _check_case_count(points: int, n_models: int, key: str, what: str) -> None:
    if points * n_models > MAX_CASES:
        raise _err(
            key,
            f"{what} x {n_models} model{'s' if n_models > 1 else ''} = {points * n_models} cases, more than "
            f"{MAX_CASES} (each case is a model run; split the study into several specs)",
        )


def _sample_range(value: Any, key: str) -> tuple[float, float]:
    """``[low, high]`` of a [sample] parameter: two finite numbers, low < high."""
    if not isinstance(value, list) or len(value) != 2:
        raise _err(key, f"expected [low, high], got {show_value(value)}")
    lo, hi = (number(v, key, "finite numbers [low, high]") for v in value)
    if not lo < hi:
        raise _err(key, f"low {format_number(lo)} must be below high {format_number(hi)}")
    return lo, hi


def load_spec(path: str | Path) -> SweepSpec:
    path = Path(path)
    if not path.exists():
        library = Path(__file__).resolve().parents[2] / "scenarios" / "sweeps" / f"{path.stem}.toml"
        if not library.exists():
            raise ScenarioError(f"{path}: no such sweep spec (library: scenarios/sweeps/)")
        path = library
    data = read_toml(path)  # a folder, non-UTF-8 bytes, invalid TOML...: a ScenarioError naming the file
    try:
        return parse_spec(data, str(path))
    except ScenarioError as exc:
        raise ScenarioError(f"{path.name}: {exc}") from exc


def latin_hypercube(n: int, ranges: list[tuple[float, float]], seed: int) -> list[tuple[float, ...]]:
    """n points, one per stratum in every dimension, reproducible from the seed."""
    rng = np.random.default_rng(seed)
    cols = []
    for lo, hi in ranges:
        u = (rng.permutation(n) + rng.random(n)) / n
        cols.append(lo + u * (hi - lo))
    return [tuple(float(c[i]) for c in cols) for i in range(n)]


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else str(v)


def case_overrides(params: Iterable[str], values: Iterable[Any]) -> tuple[str, ...]:
    return tuple(f"{p}={_toml_value(v)}" for p, v in zip(params, values))


@dataclass(frozen=True)
class Case:
    model: str
    params: dict[str, Any]
    overrides: tuple[str, ...]  # base overrides + the case's parameters
    base: str
    threshold_deg: float
    key: str  # content hash


def make_case(spec: SweepSpec, model: str, values: tuple[Any, ...]) -> Case:
    from comparisons.cache import cache_key

    overrides = spec.base_overrides + case_overrides(spec.parameters, values)
    sc = load(spec.base, overrides)
    # a model that cannot be fingerprinted gets a key of its own each time: its stored cases are never reused
    identity = cache_key(model, sc) or f"unfingerprinted-{uuid.uuid4()}"
    key = hashlib.sha256(f"{identity}|{spec.threshold_deg}|{OUTCOME_VERSION}".encode()).hexdigest()[:20]
    return Case(model, dict(zip(spec.parameters, values)), overrides, spec.base, spec.threshold_deg, key)


def outcomes(df: pd.DataFrame, scenario: Any, threshold_deg: float = DEFAULT_EXCURSION_DEG) -> dict[str, Any]:
    """The sweep outcomes of one trajectory of ``scenario``: the motion class (``comparisons.core.motion.classify``:
    bounded libration or tumbling, its time and deciding test), the large-excursion time (first |roll| or |yaw| >
    threshold), peaks in degrees, the largest tip deflection over length and the final spin rate."""
    deg = 180.0 / math.pi
    roll, yaw = np.abs(df.roll_rad.to_numpy()) * deg, np.abs(df.yaw_rad.to_numpy()) * deg
    pitch = np.abs(df.pitch_rad.to_numpy()) * deg
    motion = classify(df, scenario, threshold_deg)
    period = float(df.t_s.iloc[-1] / df.orbit_fraction.iloc[-1]) if df.orbit_fraction.iloc[-1] > 0 else math.nan
    tip = 0.0
    i = 1
    while f"boom{i}_length_m" in df:
        L = df[f"boom{i}_length_m"].to_numpy()
        for d in "vw":
            tip = max(tip, float(np.max(np.abs(df[f"boom{i}_tip_{d}_m"].to_numpy()) / L)))
        i += 1
    t_tumble, t_exc = motion.tumbling_time_s, motion.large_excursion_time_s
    return {
        "max_roll_deg": float(roll.max()),
        "max_yaw_deg": float(yaw.max()),
        "max_pitch_deg": float(pitch.max()),
        "max_angle_deg": float(max(roll.max(), yaw.max())),
        "motion": motion.kind,
        "tumbling": motion.tumbling,
        "tumbling_s": t_tumble,
        "tumbling_orbits": t_tumble / period if math.isfinite(t_tumble) else math.inf,
        "tumbling_test": motion.test,
        "large_excursion": motion.large_excursion,
        "large_excursion_s": t_exc,
        "large_excursion_orbits": t_exc / period if math.isfinite(t_exc) else math.inf,
        "max_tip_over_length": tip,
        "final_spin_radps": float(df.omega_z_radps.iloc[-1]),
    }


def run_case(case: Case, shipped: dict[str, Any] | None = None) -> dict[str, Any]:
    """One task: never raises for a model failure; the row says what happened. ``shipped``: the client's
    runtime-registered models (``registry.runtime_specs()``), registered in a worker process that lacks them."""
    from comparisons.cache import simulator

    if shipped:
        registry.adopt(shipped)
    row: dict[str, Any] = {"case": case.key, "model": case.model, **{f"p:{k}": v for k, v in case.params.items()}}
    t0 = time.perf_counter()
    try:
        sc = load(case.base, case.overrides)
        df = simulator(case.model)(sc, registry.get(case.model).options(sc))
        row.update(outcomes(df, sc, case.threshold_deg))
        if row["motion"] == UNDETERMINED:  # a history without finite samples is no result (never "bounded")
            row.update(status="failed", reason=f"{row['tumbling_test']}: the model's trajectory is not finite")
        else:
            row.update(status="ok", reason="")
    except Exception as exc:  # a diverging solver or a bad combination is a result, not a crash
        row.update({k: math.nan for k in OUTCOMES})
        row.update(motion=None, tumbling=None, tumbling_test=None, large_excursion=None)
        row.update(status="failed", reason=f"{type(exc).__name__}: {exc}"[:500])
    row["run_time_s"] = time.perf_counter() - t0
    row["worker_pid"] = os.getpid()
    return row


def results_dir(out: Path) -> Path:
    return Path(out) / "results"


def done_keys(out: Path) -> set[str]:
    """Keys of the cases with a results file (not verified: :func:`stored_row` reads one)."""
    return {p.stem.removeprefix("case-") for p in results_dir(out).glob("case-*.parquet")}


def stored_row(out: Path, key: str) -> str | None:
    """Why the stored result of case ``key`` cannot be used (unreadable, truncated, not one row of that case), or
    None when it can."""
    path = results_dir(out) / f"case-{key}.parquet"
    try:
        df = pd.read_parquet(path)
    except Exception as exc:  # noqa: BLE001 - any unreadable file (truncated, not Parquet) is a case to redo
        return f"unreadable ({type(exc).__name__}: {show_value(str(exc))})"
    if len(df) != 1 or "case" not in df.columns or "status" not in df.columns or df["case"].iloc[0] != key:
        return "not the one row of this case"
    return None


def write_row(out: Path, row: dict[str, Any]) -> None:
    buf = io.BytesIO()
    pd.DataFrame([row]).to_parquet(buf, index=False)
    atomic_write_bytes(results_dir(out) / f"case-{row['case']}.parquet", buf.getvalue())


def read_results(out: Path, log: Callable[[str], None] | None = None) -> pd.DataFrame:
    """Every stored row; a file that cannot be read is left out (named through ``log``): a sweep run over it
    redoes that case (:func:`run_sweep`)."""
    frames = []
    for f in sorted(results_dir(out).glob("case-*.parquet")):
        try:
            frames.append(pd.read_parquet(f))
        except Exception as exc:  # noqa: BLE001 - a truncated file of a case no longer in the spec
            if log is not None:
                log(f"{f}: unreadable ({type(exc).__name__}), left out of the table")
    if not frames:
        return pd.DataFrame()
    return pd.concat(frames, ignore_index=True)


def run_sweep(
    spec: SweepSpec,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> pd.DataFrame:
    """Run every case not yet in the results; refine the boundary if asked; write maps. Returns the table."""
    out = Path(out)
    atomic_write_bytes(out / "spec.json", json.dumps(spec.raw, indent=2, default=str).encode())

    with Executor(workers, scheduler) as ex:
        task = functools.partial(run_case, shipped=registry.runtime_specs())

        def submit(cases: list[Case]) -> None:
            stored = done_keys(out)
            todo = []
            for c in cases:
                why = stored_row(out, c.key) if c.key in stored else "absent"
                if why is not None and why != "absent":
                    log(f"{results_dir(out) / f'case-{c.key}.parquet'}: {why}; running the case again")
                if why is not None:
                    todo.append(c)
            skipped = len(cases) - len(todo)
            if skipped:
                log(f"{skipped} of {len(cases)} cases already done (resumed)")
            ex.map(task, todo, lambda row: write_row(out, row), progress, desc="sweep", unit="case",
                   key=lambda c: f"case-{c.key}")  # fmt: skip

        submit([make_case(spec, m, p) for p in spec.points for m in spec.models])
        if spec.refine_parameter:
            refine_boundary(spec, out, submit, log)
    table = results_table(spec, out, log)
    atomic_write_bytes(out / "results.csv", table.to_csv(index=False).encode())
    return table


def results_table(spec: SweepSpec, out: Path, log: Callable[[str], None] | None = None) -> pd.DataFrame:
    """The results of the cases of this spec (grid, refinement, checks), sorted by parameters and model."""
    df = read_results(out, log)
    if df.empty:
        return df
    cols = [f"p:{p}" for p in spec.parameters]
    return df.sort_values(cols + ["model"], kind="stable").reset_index(drop=True)


# --------------------------------------------------------------------------- boundary refinement
def brackets(values: list[float], flags: list[bool]) -> list[tuple[float, float]]:
    """Adjacent (sorted) parameter values between which the boundary flag flips."""
    order = np.argsort(values)
    v = [values[i] for i in order]
    u = [flags[i] for i in order]
    return [(v[k], v[k + 1]) for k in range(len(v) - 1) if u[k] != u[k + 1]]


def bisect_boundary(
    oracle: Callable[[list[float]], list[bool]],
    bracket_list: list[tuple[float, float]],
    lower_flags: list[bool],
    tolerance: float,
    max_iterations: int,
) -> list[tuple[float, float]]:
    """Shrink each bracket to below ``tolerance`` by bisection; ``oracle`` evaluates a batch of midpoints at once
    (one batch per iteration, so the cases of all brackets run in parallel). ``lower_flags``: the flag at each
    bracket's lower end."""
    current = list(bracket_list)
    for _ in range(max_iterations):
        open_ = [i for i, (lo, hi) in enumerate(current) if hi - lo > tolerance]
        if not open_:
            break
        mids = [0.5 * (current[i][0] + current[i][1]) for i in open_]
        flags = oracle(mids)
        for i, mid, flag in zip(open_, mids, flags):
            lo, hi = current[i]
            current[i] = (mid, hi) if flag == lower_flags[i] else (lo, mid)
    return current


def refine_boundary(spec: SweepSpec, out: Path, submit: Callable[[list[Case]], None], log=print) -> pd.DataFrame:
    """Locate the boundary of ``spec.boundary_flag`` (tumbling, or large excursion) along ``spec.refine_parameter``
    for every value of the other parameters; ``DIR/boundary.csv`` gets one row per boundary point."""
    model = spec.models[0]
    p_ref = spec.refine_parameter
    flag = spec.boundary_flag
    others = [p for p in spec.parameters if p != p_ref]
    table = read_results(out)
    table = table[(table.model == model) & (table.status == "ok")]
    rows = []
    groups = table.groupby([f"p:{p}" for p in others]) if others else [((), table)]
    for key, group in groups:
        key = key if isinstance(key, tuple) else (key,)
        fixed = dict(zip(others, key))
        found = brackets(list(group[f"p:{p_ref}"]), list(group[flag].astype(bool)))
        if not found:
            continue

        def point(value: float, fixed: dict[str, Any] = fixed) -> tuple[Any, ...]:
            return tuple(value if p == p_ref else fixed[p] for p in spec.parameters)

        def oracle(values: list[float]) -> list[bool]:
            cases = [make_case(spec, model, point(v)) for v in values]
            submit(cases)
            res = read_results(out).set_index("case")
            return [bool(res.loc[c.key, flag]) for c in cases]

        lower_flags = [bool(group[group[f"p:{p_ref}"] == lo][flag].iloc[0]) for lo, _ in found]
        refined = bisect_boundary(oracle, found, lower_flags, spec.refine_tolerance, spec.refine_iterations)
        for (lo, hi), lower in zip(refined, lower_flags):
            row = {**{f"p:{p}": v for p, v in fixed.items()}, "flag": flag, "lower": lo, "upper": hi,
                   "boundary": 0.5 * (lo + hi), "resolution": hi - lo, f"{flag}_below": lower}  # fmt: skip
            for m in spec.check_models:  # the other model on both sides of the boundary
                cases = [make_case(spec, m, point(lo)), make_case(spec, m, point(hi))]
                submit(cases)
                res = read_results(out).set_index("case")
                flags = [res.loc[c.key, flag] for c in cases]
                row[f"{m}_{flag}_below"] = flags[0]
                row[f"{m}_{flag}_above"] = flags[1]
                row[f"{m}_agrees"] = bool(flags[0] == lower and flags[1] == (not lower))
            rows.append(row)
            log(f"{flag} boundary {fixed or ''} {p_ref} in [{lo:.4g}, {hi:.4g}]")
    boundary = pd.DataFrame(rows)
    atomic_write_bytes(Path(out) / "boundary.csv", boundary.to_csv(index=False).encode())
    return boundary
