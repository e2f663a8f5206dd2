"""A model's trajectory of a scenario, run or reused from the identity-bound trajectory cache.

An entry (``CACHE/MODEL/SCENARIO-KEY.parquet`` with its sealed sidecar ``SCENARIO-KEY.json``: the key and the
data's digest) is keyed by what that model's result depends on: the physical problem and that model's options
table, the model's identity (version, code fingerprint, parsed options) and the environment. It is believed only
whole: an entry whose sidecar or data do not verify is logged and run again. A model whose code cannot be
fingerprinted is never cached.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from comparisons.core import identity, registry
from comparisons.core.errors import InputError
from comparisons.core.jsonio import dumps, read_json
from comparisons.rundir import file_label, parquet_bytes
from scenarios import Scenario
from scenarios import trajectory as schema
from scenarios.atomic import atomic_write_bytes


def simulator(model: str) -> Callable[..., pd.DataFrame]:
    """The registered model's ``simulate(scenario, options, *, progress=False)`` (its heavy imports stay inside it)."""
    return registry.get(model).simulate


def model_identity(model: str, scenario: Scenario, options: Any = None) -> dict[str, Any]:
    """The installed model's identity for ``scenario``: name, version, code fingerprint, parsed options (``options``:
    the run's; None: parsed here)."""
    return identity.model_identity(registry.get(model), scenario, options)


def cache_key(model: str, scenario: Scenario, ident: dict[str, Any] | None = None) -> str | None:
    """Key of a cached trajectory: the physical problem and this model's options table (criteria, texts and other
    models' tables do not count), the model's identity (version, code, parsed options) and the environment; None when
    the model's code cannot be fingerprinted (its trajectories are never cached)."""
    ident = ident if ident is not None else model_identity(model, scenario)
    if ident.get("code") is None:
        return None
    inputs = scenario.model_input_hash(model)
    return identity.sha256_text(
        identity.canonical_json({"inputs": inputs, "model": ident, "environment": identity.environment()})
    )


def stamp(df: pd.DataFrame, scenario: Scenario, ident: dict[str, Any]) -> pd.DataFrame:
    """Record in a trajectory's metadata what produced it (``attrs["xval_identity"]``): the model's identity, the
    scenario's and the environment's, so that a file of it, wherever it goes, says what it is."""
    df.attrs["xval_identity"] = {
        "model": ident,
        "scenario": identity.scenario_identity(scenario),
        "environment": identity.environment(),
    }
    return df


def _entry_path(model: str, scenario: Scenario, cache_dir: Path, key: str) -> Path:
    return Path(cache_dir) / file_label(model) / f"{scenario.name}-{key[:16]}.parquet"


def store_entry(model: str, scenario: Scenario, cache_dir: Path, df: pd.DataFrame, key: str) -> None:
    """The trajectory and its sealed sidecar (key, the data's digest): a cache entry is believed only whole."""
    path = _entry_path(model, scenario, cache_dir, key)
    atomic_write_bytes(path, parquet_bytes(df))
    sidecar = identity.seal({"key": key, "model": model, "scenario": scenario.name,
                             "trajectory": identity.trajectory_digest(df)})  # fmt: skip
    atomic_write_bytes(path.with_suffix(".json"), (dumps(sidecar, indent=1, sort_keys=True) + "\n").encode())


def _read_entry(path: Path, key: str) -> tuple[pd.DataFrame | None, str]:
    """The cached trajectory at ``path`` if its sidecar and data verify, else (None, why not)."""
    sidecar = path.with_suffix(".json")
    try:
        meta = read_json(sidecar, "cache sidecar")
    except InputError:
        return None, "its sidecar (key and data digest) is missing or unreadable"
    problem = identity.seal_problem(meta)
    if problem is not None:
        return None, f"its sidecar: {problem}"
    if meta.get("key") != key:
        return None, "its sidecar is of another key"
    try:
        df = schema.read(path)
    except Exception as exc:  # noqa: BLE001 - a truncated or foreign file is a cache miss, never a crash
        return None, f"it cannot be read ({type(exc).__name__})"
    if identity.trajectory_digest(df) != meta.get("trajectory"):
        return None, "its data do not match the digest written with it (edited or corrupt)"
    return df, ""


def cached_trajectory(
    model: str,
    scenario: Scenario,
    cache_dir: Path | None,
    ident: dict[str, Any] | None = None,
    log: Callable[[str], None] | None = None,
) -> pd.DataFrame | None:
    """The cached trajectory of this model, scenario, options, code and environment, if there is one that verifies
    (a corrupt or edited entry is logged and run again)."""
    if cache_dir is None or not registry.get(model).hints.cacheable:
        return None
    key = cache_key(model, scenario, ident)
    if key is None:
        return None
    path = _entry_path(model, scenario, cache_dir, key)
    if not path.exists():
        return None
    df, why = _read_entry(path, key)
    if df is None and log is not None:
        log(f"{scenario.name}: {model}: cached trajectory not used ({why}); running it again")
    return df


def store(model: str, scenario: Scenario, cache_dir: Path | None, df: pd.DataFrame, ident: dict[str, Any]) -> None:
    """Cache a trajectory of ``model`` with identity ``ident`` (its data as computed, stamped), unless there is no
    cache, the model is not cacheable or its code cannot be fingerprinted."""
    key = cache_key(model, scenario, ident)
    if cache_dir is not None and key is not None and registry.get(model).hints.cacheable:
        store_entry(model, scenario, cache_dir, df, key)


def run_model(
    model: str,
    scenario: Scenario,
    cache_dir: Path | None,
    progress: bool = False,
    ident: dict[str, Any] | None = None,
    log: Callable[[str], None] | None = None,
    options: Any = None,
) -> tuple[pd.DataFrame, bool]:
    """Trajectory of one model, from the cache when its identity and inputs are unchanged; stamped with its identity.
    ``options``: the model's parsed options of this scenario (None: parsed here, once)."""
    options = registry.get(model).options(scenario) if options is None else options
    ident = ident if ident is not None else model_identity(model, scenario, options)
    hit = cached_trajectory(model, scenario, cache_dir, ident, log)
    if hit is not None:
        return hit, True
    df = stamp(simulator(model)(scenario, options, progress=progress), scenario, ident)
    store(model, scenario, cache_dir, df, ident)
    return df, False
