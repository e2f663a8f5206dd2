"""A sweep spec (TOML, ``docs/sweeps.md``) validated into a :class:`SweepSpec`: its base scenario, models, parameter
points (a full-factorial grid or a seeded Latin hypercube), outcome definition, refinement and check."""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.core import registry
from comparisons.core.motion import DEFAULT_EXCURSION_DEG
from scenarios import ScenarioError, load, read_toml
from scenarios.tables import format_number, number, show_value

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
