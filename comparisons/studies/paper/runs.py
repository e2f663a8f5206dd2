"""The stored trajectories of a validate run, as the paper study reads them: model -> scenario -> trajectory.

Each is read from ``scenarios/NAME/MODEL.parquet`` of the run's folder and believed only when it is the trajectory
its pair's result was judged on (``artifact_digests``). The models come in the run's order, the reference first, so
that every figure draws them in that order.
"""

from __future__ import annotations

import functools
from pathlib import Path

import pandas as pd

from comparisons.core import identity
from comparisons.core.errors import InputError
from comparisons.core.jsonio import read_json
from scenarios import Scenario, load_library, trajectory

Runs = dict[str, pd.DataFrame]  # scenario name -> trajectory of one model

#: ``DataFrame.attrs`` key of the Scenario a study ran (a variant of the library scenario of that name)
SCENARIO_ATTR = "xval_scenario"


def load_runs(run_dir: Path) -> dict[str, Runs]:
    """model -> scenario -> trajectory, from a validate output folder (``scenarios/NAME/MODEL.parquet``; the
    model is read from each file's metadata, so partial trajectories of failed runs are left out), the models in the
    run's order (:func:`run_order`). Each trajectory must be the one its pair's result was judged on
    (``artifact_digests``): an edited, foreign or unrecorded file is refused (ValueError naming it), never drawn or
    measured."""
    out: dict[str, Runs] = {}
    pairs: list[str] = []
    for case in sorted((Path(run_dir) / "scenarios").glob("*")):
        recorded: dict[str, str] = {}
        for result in case.glob("vs-*/result.json"):
            doc = read_json(result, "result.json")
            recorded.update((doc.get("artifact_digests") or {}) if isinstance(doc, dict) else {})
            pairs += [str(m).split(":")[0] for m in (doc.get("models") or [])] if isinstance(doc, dict) else []
        for path in sorted(case.glob("*.parquet")):
            if path.stem.startswith("partial-"):
                continue
            rel = f"scenarios/{case.name}/{path.name}"
            df = trajectory.read(path)
            if rel not in recorded:
                raise ValueError(f"{path}: no result of this run records it (rerun xval validate): not measured")
            if identity.trajectory_digest(df) != recorded[rel]:
                raise ValueError(f"{path}: not the trajectory its result was judged on (edited afterwards)")
            model = df.attrs.get("model")
            if model:
                out.setdefault(str(model), {})[case.name] = df
    return {m: out[m] for m in run_order(Path(run_dir), pairs, list(out))}


def run_order(run_dir: Path, pairs: list[str], found: list[str]) -> list[str]:
    """The models ``found`` in the run's order: as its ``metrics.json`` lists them (the reference first) when it
    verifies, then as the pairs' results name them (each reference before its compared model), then the rest."""
    listed: list[str] = []
    try:
        doc = read_json(Path(run_dir) / "metrics.json", "metrics.json")
    except InputError:
        doc = None
    if isinstance(doc, dict) and identity.seal_problem(doc) is None and isinstance(doc.get("models"), list):
        listed = [str(m).split(":")[0] for m in doc["models"]]
    return [m for m in dict.fromkeys([*listed, *pairs, *found]) if m in found]


@functools.lru_cache(maxsize=64)
def library_scenario(name: str) -> Scenario:
    """The library scenario of a stored run's folder name (a library name, never a path)."""
    return load_library(name)
