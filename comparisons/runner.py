"""Run models on scenarios (with a trajectory cache), compare each with the reference, keep finished cases on disk.

The first model of a run is the reference; every other model is compared with it (one *pair* per
compared model). Layout of an output folder (``docs/comparisons.md``)::

    DIR/report.html, report.md, metrics.json, junit.xml          (written by comparisons.outputs.report)
    DIR/SCENARIO.rrd (one compared model) or SCENARIO.vs-B.rrd   (rerun recording: every model, the pair's errors)
    DIR/scenarios/SCENARIO/MODEL.parquet                         (each model's trajectory)
    DIR/scenarios/SCENARIO/partial-MODEL.parquet                 (a failed model: what it computed, up to when)
    DIR/scenarios/SCENARIO/vs-B/result.json                      (metrics, checks, verdict: the resume point)
    DIR/scenarios/SCENARIO/vs-B/errors.parquet, overlay.png, errors.png, failure.png
    DIR/cache/MODEL/SCENARIO-KEY.parquet                         (trajectory cache)
"""

from __future__ import annotations

import functools
import hashlib
import io
import math
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from comparisons.core import identity, registry
from comparisons.core.align import Aligned, AlignmentError, align
from comparisons.core.errors import InputError
from comparisons.core.jsonio import dumps, json_ready, read_json
from comparisons.core.metrics import all_metrics
from comparisons.core.outdir import inside
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR, NOT_APPLICABLE, evaluate, verdict, worst, worst_margin
from scenarios import Scenario
from scenarios import trajectory as schema
from scenarios.atomic import atomic_write_bytes
from scenarios.model_interface import ModelFailure


def simulator(model: str) -> Callable[..., pd.DataFrame]:
    """The registered model's ``simulate(scenario, *, progress=False)`` (its heavy imports stay inside it)."""
    return registry.get(model).simulate


def model_identity(model: str, scenario: Scenario) -> dict[str, Any]:
    """The installed model's identity for ``scenario``: name, version, code fingerprint, parsed options."""
    return identity.model_identity(registry.get(model), scenario)


def expected_identity(scenario: Scenario, models: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The identity a result of ``scenario`` judged now, with these model identities (by model name), carries."""
    return {
        "scenario": identity.scenario_identity(scenario),
        "models": dict(models),
        "judging_code": identity.judging_code(),
        "environment": identity.environment(),
    }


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


def file_label(label: str) -> str:
    """A model label as a file-name part ("reference:A", a model compared with itself, -> "reference-A")."""
    return label.replace(":", "-")


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def stamp(df: pd.DataFrame, scenario: Scenario, ident: dict[str, Any]) -> pd.DataFrame:
    """Record in a trajectory's metadata what produced it (``attrs["xval_identity"]``): the model's identity, the
    scenario's and the environment's, so that a file of it, wherever it goes, says what it is."""
    df.attrs["xval_identity"] = {
        "model": ident,
        "scenario": identity.scenario_identity(scenario),
        "environment": identity.environment(),
    }
    return df


def _cache_path(model: str, scenario: Scenario, cache_dir: Path, key: str) -> Path:
    return Path(cache_dir) / file_label(model) / f"{scenario.name}-{key[:16]}.parquet"


def _store_cache(model: str, scenario: Scenario, cache_dir: Path, df: pd.DataFrame, key: str) -> None:
    """The trajectory and its sealed sidecar (key, the data's digest): a cache entry is believed only whole."""
    path = _cache_path(model, scenario, cache_dir, key)
    atomic_write_bytes(path, _parquet_bytes(df))
    sidecar = identity.seal({"key": key, "model": model, "scenario": scenario.name,
                             "trajectory": identity.trajectory_digest(df)})  # fmt: skip
    atomic_write_bytes(path.with_suffix(".json"), (dumps(sidecar, indent=1, sort_keys=True) + "\n").encode())


def _read_cache(path: Path, key: str) -> tuple[pd.DataFrame | None, str]:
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
    if cache_dir is None or not registry.get(model).cacheable:
        return None
    key = cache_key(model, scenario, ident)
    if key is None:
        return None
    path = _cache_path(model, scenario, cache_dir, key)
    if not path.exists():
        return None
    df, why = _read_cache(path, key)
    if df is None and log is not None:
        log(f"{scenario.name}: {model}: cached trajectory not used ({why}); running it again")
    return df


def run_model(
    model: str,
    scenario: Scenario,
    cache_dir: Path | None,
    progress: bool = False,
    ident: dict[str, Any] | None = None,
    log: Callable[[str], None] | None = None,
) -> tuple[pd.DataFrame, bool]:
    """Trajectory of one model, from the cache when its identity and inputs are unchanged; stamped with its identity."""
    ident = ident if ident is not None else model_identity(model, scenario)
    hit = cached_trajectory(model, scenario, cache_dir, ident, log)
    if hit is not None:
        return hit, True
    df = stamp(simulator(model)(scenario, progress=progress), scenario, ident)
    key = cache_key(model, scenario, ident)
    if cache_dir is not None and key is not None and registry.get(model).cacheable:
        _store_cache(model, scenario, cache_dir, df, key)
    return df, False


def compare_frames(
    scenario: Scenario,
    a: pd.DataFrame,
    b: pd.DataFrame,
    out_dir: Path,
    *,
    recording: bool = True,
    plots: bool = True,
    others: dict[str, pd.DataFrame] | None = None,
    recording_name: str | None = None,
    identities: dict[str, dict[str, Any]] | tuple[dict[str, Any], dict[str, Any]] | None = None,
) -> ScenarioResult:
    """Align, measure and judge the pair (a = reference, b), and write its artifacts under ``out_dir``.

    ``others``: further models' trajectories shown in the recording beside the pair; ``recording_name``: the
    .rrd file (default ``SCENARIO.rrd``); ``identities``: model name -> its identity, or the pair's two identities
    (default: what each trajectory's metadata records, ``attrs["xval_identity"]``).
    """
    from comparisons.core.motion import classify

    crit = scenario.criteria
    aligned = align(a, b, math.radians(crit.large_excursion_angle_deg), crit.large_excursion_channels)
    metrics = all_metrics(aligned)
    motions = (
        classify(a, scenario, crit.large_excursion_angle_deg),
        classify(b, scenario, crit.large_excursion_angle_deg),
    )
    checks = evaluate(crit, aligned, metrics, motions)
    w_channel, w_value = worst(metrics)
    name = scenario.name
    digests: dict[str, str] = {}
    artifacts = write_trajectories(out_dir, name, {aligned.model_a: a, aligned.model_b: b}, digests)
    pair_dir = inside(out_dir, "scenarios", name, f"vs-{file_label(aligned.model_b)}")
    rel = f"scenarios/{name}/vs-{file_label(aligned.model_b)}"
    artifacts["errors"] = _write_artifact(pair_dir / "errors.parquet", f"{rel}/errors.parquet",
                                          _parquet_bytes(aligned.errors), digests)  # fmt: skip
    if plots:
        from comparisons.outputs.plots import error_png, overlay_png

        artifacts["overlay"] = _write_artifact(pair_dir / "overlay.png", f"{rel}/overlay.png",
                                               overlay_png(aligned, name), digests)  # fmt: skip
        artifacts["errors_plot"] = _write_artifact(pair_dir / "errors.png", f"{rel}/errors.png",
                                                   error_png(aligned, name), digests)  # fmt: skip
    if recording:
        fname = _record(out_dir, scenario, aligned, others or {}, recording_name or f"{name}.rrd")
        artifacts["recording"] = fname
        digests[fname] = identity.sha256_file(inside(out_dir, fname))
    check_dicts = [c.as_dict() for c in checks]
    frames = {aligned.model_a: a, aligned.model_b: b}
    return ScenarioResult(
        name=name,
        title=scenario.title,
        source=scenario.source,
        verdict=verdict(checks),
        models=(aligned.model_a, aligned.model_b),
        checks=check_dicts,
        metrics={c: m.as_dict() for c, m in metrics.items()},
        worst_channel=w_channel,
        worst_normalized=w_value if w_value >= 0 else None,
        worst_check=worst_margin(check_dicts),
        large_excursion_s={aligned.model_a: aligned.excursion_a_s, aligned.model_b: aligned.excursion_b_s},
        motion={aligned.model_a: motions[0].as_dict(), aligned.model_b: motions[1].as_dict()},
        window_end_s=aligned.window_end_s,
        wall_time_s={label: float(df.attrs.get("wall_time_s", math.nan)) for label, df in frames.items()},
        settings={label: df.attrs.get("model_settings", {}) for label, df in frames.items()},
        scenario_hash=scenario.content_hash,
        artifacts=artifacts,
        identity=_pair_identity(scenario, frames, identities),
        artifact_digests=digests,
    )


def _pair_identity(
    scenario: Scenario, frames: dict[str, pd.DataFrame], identities: dict[str, dict] | tuple[dict, dict] | None
) -> dict:
    """The result's identity: each model's (given by model name or as (A, B), else as its trajectory records it)
    under its label."""
    models = {}
    for k, (label, df) in enumerate(frames.items()):
        base = label.split(":")[0]
        if isinstance(identities, tuple):
            models[label] = identities[k]
        elif identities is not None and base in identities:
            models[label] = identities[base]
        else:
            recorded = (df.attrs.get("xval_identity") or {}).get("model")
            models[label] = recorded if isinstance(recorded, dict) else {"name": base, "code": None}
    return expected_identity(scenario, models)


def _write_artifact(path: Path, rel: str, data: bytes, digests: dict[str, str]) -> str:
    atomic_write_bytes(path, data)
    digests[rel] = hashlib.sha256(data).hexdigest()
    return rel


def write_trajectories(
    out_dir: Path, name: str, frames: dict[str, pd.DataFrame], digests: dict[str, str] | None = None
) -> dict[str, str]:
    """Each model's trajectory as ``scenarios/NAME/MODEL.parquet``; returns artifact name -> relative path (and
    records each trajectory's data digest in ``digests``)."""
    artifacts = {}
    for label, df in frames.items():
        fname = f"{file_label(label)}.parquet"
        atomic_write_bytes(inside(out_dir, "scenarios", name, fname), _parquet_bytes(df))
        rel = f"scenarios/{name}/{fname}"
        artifacts[f"trajectory {label}"] = rel
        if digests is not None:
            digests[rel] = identity.trajectory_digest(df)
    return artifacts


def _record(out_dir: Path, sc: Scenario, aligned: Aligned, others: dict[str, pd.DataFrame], fname: str) -> str:
    from comparisons.outputs.recording import write_recording

    trajectories = {aligned.model_a: aligned.a, aligned.model_b: aligned.b}
    trajectories.update({m: df for m, df in others.items() if m not in trajectories})
    write_recording(inside(out_dir, fname), sc, trajectories, aligned.errors)
    return fname


def _result_path(out_dir: Path, name: str, compared: str) -> Path:
    return inside(out_dir, "scenarios", name, f"vs-{file_label(compared)}", "result.json")


def save_result(out_dir: Path, result: ScenarioResult) -> None:
    """``result.json`` of the pair, sealed with the digest of its own content."""
    result.digest = ""
    result.digest = identity.content_digest(json_ready(result.as_dict()))
    payload = dumps(result.as_dict(), indent=2, sort_keys=True) + "\n"
    atomic_write_bytes(_result_path(out_dir, result.name, result.compared), payload.encode())


def artifact_problems(out_dir: Path, digests: dict[str, str]) -> list[str]:
    """The artifacts whose file no longer holds what was written (missing, edited, other data)."""
    out = []
    for rel, digest in sorted(digests.items()):
        try:
            path = inside(out_dir, *rel.split("/"))
        except InputError:
            out.append(f"{rel}: not a path inside the folder")
            continue
        if not path.is_file():
            out.append(f"{rel}: missing")
            continue
        try:
            actual = identity.trajectory_digest(schema.read(path)) if digest.startswith("trajectory:") else (
                identity.sha256_file(path))  # fmt: skip
        except Exception as exc:  # noqa: BLE001 - an unreadable artifact is a changed one
            out.append(f"{rel}: unreadable ({type(exc).__name__})")
            continue
        if actual != digest:
            out.append(f"{rel}: changed since it was judged")
    return out


def identity_changes(stored: dict[str, Any], current: dict[str, Any]) -> list[str]:
    """Part by part, what differs between a stored result's identity and the installed one (empty: it holds)."""
    if not isinstance(stored, dict) or not stored:
        return ["it carries no identity (written by an older version)"]
    out = identity.scenario_changes(stored.get("scenario") or {}, current["scenario"])
    old_models, new_models = stored.get("models") or {}, current["models"]
    if set(old_models) != set(new_models):
        out.append(f"another pair: {' and '.join(sorted(old_models))} -> {' and '.join(sorted(new_models))}")
    else:
        for label, ident in new_models.items():
            out += identity.model_changes(old_models.get(label), ident)
    if stored.get("judging_code") != current["judging_code"]:
        out.append("the judging code (comparisons/, scenarios/) changed")
    out += identity.environment_changes(stored.get("environment"), current["environment"])
    return out


def load_result(
    out_dir: Path, scenario: Scenario, models: tuple[str, str], identities: dict[str, dict[str, Any]] | None = None
) -> tuple[ScenarioResult | None, str]:
    """A finished result of the same identity (scenario content, pair, each model's version, code and options, the
    judging code, the environment) whose content and artifacts verify: the resume point; else (None, why not) (an
    empty reason: there is none)."""
    label_b = f"{models[1]}:B" if models[0] == models[1] else models[1]
    path = _result_path(out_dir, scenario.name, label_b)
    if not path.exists():
        return None, ""
    try:
        doc = read_json(path, "result.json")
    except InputError:
        return None, "its result.json is unreadable"
    problem = identity.seal_problem(doc)
    if problem is not None:
        return None, problem
    try:
        result = ScenarioResult.from_dict(doc)
    except (ValueError, TypeError, KeyError) as exc:
        return None, f"it is not a result of this version ({type(exc).__name__}: {exc})"
    if result.verdict == ERROR:
        return None, "a model failed in it: failures are retried"
    if identities is None:
        identities = {m: model_identity(m, scenario) for m in dict.fromkeys(models)}
    labels = (f"{models[0]}:A", label_b) if models[0] == models[1] else tuple(models)
    if tuple(result.models) != labels:
        return None, f"another pair: {' vs '.join(result.models)} -> {' vs '.join(labels)}"
    current = expected_identity(scenario, {lab: identities[lab.split(":")[0]] for lab in labels})
    changes = identity_changes(result.identity, current)
    if changes:
        return None, "; ".join(changes)
    broken = artifact_problems(out_dir, result.artifact_digests)
    if broken:
        return None, "its evidence changed: " + "; ".join(broken[:3]) + ("; ..." if len(broken) > 3 else "")
    return result, ""


def validate_scenarios(
    scenarios: Iterable[Scenario],
    out_dir: Path,
    *,
    models: tuple[str, ...] = registry.DEFAULT_MODELS,
    use_cache: bool = True,
    resume: bool = True,
    recording: bool = True,
    plots: bool = True,
    progress: bool = True,
    log: Callable[[str], None] = print,
    workers: int | None = 0,
    scheduler: str | None = None,
) -> list[ScenarioResult]:
    """Run, compare (each model with the first) and judge each scenario; returns one result per scenario and
    compared model, in scenario order.

    ``workers = 0`` (and no ``scheduler``) runs everything here, one scenario after the other; otherwise each
    model run of each scenario is one Dask task (``comparisons.core.executor``), and a scenario is judged and
    written as soon as its last model run finishes. Either way each finished scenario is on disk before the
    run goes on, and the judging code is the same, so the results are identical (but for wall times).
    """
    out_dir = Path(out_dir)
    cache = out_dir / "cache" if use_cache else None
    scenarios = list(scenarios)
    check_unique_names(scenarios)
    plans = [_plan(sc, out_dir, models, resume, log) for sc in scenarios]
    writes = _Writes(recording, plots)
    if workers == 0 and not scheduler:
        return _validate_serially(plans, out_dir, cache, writes, progress, log)
    return _validate_on_dask(plans, out_dir, cache, writes, progress, log, workers, scheduler)


def check_unique_names(scenarios: list[Scenario]) -> None:
    """One name per scenario in a run: its folder, its result and its entry of metrics.json (so of the gate) are keyed
    by it, so two scenarios of one name would overwrite each other (InputError, exit 2)."""
    seen: dict[str, int] = {}
    for k, sc in enumerate(scenarios, start=1):
        if sc.name in seen:
            raise InputError(
                f"scenario {sc.name!r} appears twice in this run (entries {seen[sc.name]} and {k}): its results would "
                "overwrite each other; give each variant its own name (a scenario file with another `name`)"
            )
        seen[sc.name] = k


@dataclass(frozen=True)
class _Writes:
    """Which optional artifacts a validation writes: the .rrd recordings and the PNG plots (the verdicts, metrics,
    trajectories and reports are always written)."""

    recording: bool = True
    plots: bool = True


@dataclass
class _Plan:
    """What one scenario still needs: pairs to judge, models to run, results reused from an earlier run."""

    scenario: Scenario
    reference: str
    pairs: list[str]  # every compared model, in order
    done: dict[str, ScenarioResult]  # compared model -> reused result
    missing: dict[str, list[str]] = field(default_factory=dict)  # model -> lacking capabilities
    frames: dict[str, pd.DataFrame] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)
    failures: dict[str, Exception] = field(default_factory=dict)
    identities: dict[str, dict[str, Any]] = field(default_factory=dict)  # model -> its installed identity

    @property
    def todo(self) -> list[str]:
        return [m for m in self.pairs if m not in self.done]

    @property
    def runs(self) -> list[str]:
        """Models to run: the reference and every applicable compared model still to judge (each once)."""
        if not self.todo or self.missing.get(self.reference):
            return []
        runnable = [m for m in self.todo if not self.missing.get(m)]
        return list(dict.fromkeys([self.reference, *runnable])) if runnable else []


def _plan(sc: Scenario, out_dir: Path, models: tuple[str, ...], resume: bool, log: Callable[[str], None]) -> _Plan:
    reference, compared = models[0], list(models[1:])
    everyone = list(dict.fromkeys(models))
    registry.check_scenario(sc, everyone)
    identities = {m: model_identity(m, sc) for m in everyone}
    done = {}
    for m in compared:
        if not resume:
            continue
        r, why = load_result(out_dir, sc, (reference, m), identities)
        if r is not None:
            log(f"{sc.name} vs {m}: {r.verdict} (finished earlier with the same identity, reused)")
            done[m] = r
        elif why:
            log(f"{sc.name} vs {m}: the stored result is not reused: {why}")
    plan = _Plan(sc, reference, compared, done, identities=identities)
    plan.missing = {m: registry.get(m).missing(sc) for m in dict.fromkeys([reference, *plan.todo])}
    return plan


def _validate_serially(plans, out_dir, cache, writes, progress, log) -> list[ScenarioResult]:
    results: list[ScenarioResult] = []
    bar = _bar(progress, sum(len(p.pairs) for p in plans), "pair")
    for plan in plans:
        for model in plan.runs:
            t0 = time.perf_counter()
            try:
                plan.frames[model], plan.cached[model] = run_model(
                    model, plan.scenario, cache, progress=progress, ident=plan.identities[model], log=log
                )
            except Exception as exc:  # noqa: BLE001 - any failure of a model is its result; interrupts are not
                plan.failures[model] = exc
                log(f"{plan.scenario.name}: {model} FAILED: {exc}")
                continue
            how = "from cache" if plan.cached[model] else f"ran in {time.perf_counter() - t0:.1f} s"
            log(f"{plan.scenario.name}: {model} {how}")
        results += _judge(plan, out_dir, writes, log)
        if bar is not None:
            bar.update(len(plan.pairs))
    if bar is not None:
        bar.close()
    return results


def _bar(progress: bool, total: int, unit: str):
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc="validate")


class RemoteModelFailure(ModelFailure):
    """A model failure that happened on a Dask worker, rebuilt here (``kind``: the original error type)."""

    def __init__(self, message: str, t_s: float | None, partial: pd.DataFrame | None, kind: str):
        super().__init__(message, t_s, partial)
        self.kind = kind


def run_model_task(task: tuple[str, Scenario], shipped: dict[str, Any] | None = None) -> dict[str, Any]:
    """One model run as a Dask task: the trajectory, or the failure as plain data (model errors need not pickle).
    ``shipped``: the client's runtime-registered models (``registry.runtime_specs()``, sent along by cloudpickle), so
    that a worker process can run them. Interrupts are not caught."""
    model, scenario = task
    if shipped:
        registry.adopt(shipped)
    t0 = time.perf_counter()
    try:
        df = simulator(model)(scenario, progress=False)
        return {"df": df, "wall_s": time.perf_counter() - t0, "identity": model_identity(model, scenario),
                "environment": identity.environment()}  # fmt: skip
    except Exception as exc:  # noqa: BLE001 - the failure is the result, judged in the client
        partial = getattr(exc, "partial", None)
        return {"error": str(exc), "kind": type(exc).__name__, "t_s": getattr(exc, "t_s", None),
                "partial": partial if isinstance(partial, pd.DataFrame) else None}  # fmt: skip


def worker_mismatch(out: dict[str, Any], ident: dict[str, Any]) -> str:
    """Why a trajectory a Dask worker computed is not what this process would compute ("" when it is): the worker
    ran another version, code or options of the model, or in another environment (a remote scheduler's workers)."""
    changes = identity.model_changes(out.get("identity"), ident)
    changes += identity.environment_changes(out.get("environment"), identity.environment())
    return "; ".join(changes)


def estimated_cost_s(model: str, scenario: Scenario) -> float:
    """The model's own estimate of a run's wall time (``ModelSpec.cost_estimate_s``); 1 s when it has none or the
    estimate fails or is not a finite positive number (the run itself then reports what is wrong)."""
    estimate = registry.get(model).cost_estimate_s
    if estimate is None:
        return 1.0
    try:
        value = float(estimate(scenario))
    except Exception:  # noqa: BLE001 - an estimate orders runs only; the run meets the same problem and reports it
        return 1.0
    return value if math.isfinite(value) and value > 0.0 else 1.0


def longest_first(tasks: list[tuple[str, Scenario]]) -> list[tuple[str, Scenario]]:
    """The tasks ordered by estimated cost, longest first (stable): with the longest runs started first the last
    task to start is a short one, so the workers finish together (longest-processing-time scheduling). Only the
    order of the runs changes; each result is the same (tests/test_comparisons.py)."""
    costs = [estimated_cost_s(model, sc) for model, sc in tasks]
    order = sorted(range(len(tasks)), key=lambda k: -costs[k])
    return [tasks[k] for k in order]


def prefetch(
    jobs: list[tuple[str, Scenario]],
    cache_dir: Path,
    workers: int | None = 0,
    scheduler: str | None = None,
    progress: bool = False,
    log: Callable[[str], None] = print,
) -> dict[str, int]:
    """Run every (model, scenario) of ``jobs`` that is not cached yet, as one task each on ``workers`` Dask
    processes (or ``scheduler``), and cache each trajectory as it finishes: a study run after it reads them from
    the cache (``run_model``), so its result is the serial one. Duplicates run once; failures are logged and left to
    the study (which meets them again and reports them). Returns the counts of cached, run and failed jobs.
    ``workers = 0`` and no scheduler: nothing is run ahead (the study runs serially)."""
    from comparisons.core.executor import Executor, check_workers

    check_workers(workers)
    counts = {"cached": 0, "run": 0, "failed": 0}
    if workers == 0 and scheduler is None:
        return counts
    todo: dict[str, tuple[str, Scenario]] = {}
    keys: dict[str, tuple[str, dict[str, Any]]] = {}
    for model, sc in jobs:
        if not registry.get(model).cacheable:
            continue
        ident = model_identity(model, sc)
        key = cache_key(model, sc, ident)
        if key is None or key in todo:
            continue
        if cached_trajectory(model, sc, cache_dir, ident, log) is not None:
            counts["cached"] += 1
            continue
        todo[key] = (model, sc)
        keys[key] = (key, ident)
    if not todo:
        return counts
    bar = _bar(progress, len(todo), "model run")
    by_task = {id(task): key for key, task in todo.items()}
    try:
        with Executor(workers, scheduler) as ex:
            run = functools.partial(run_model_task, shipped=registry.runtime_specs())
            for task, out in ex.imap(run, longest_first(list(todo.values())),
                                     key=lambda t: by_task[id(t)]):  # fmt: skip
                model, sc = task
                key, ident = keys[by_task[id(task)]]
                mismatch = worker_mismatch(out, ident) if "df" in out else ""
                if "df" in out and not mismatch:
                    _store_cache(model, sc, cache_dir, stamp(out["df"], sc, ident), key)
                    counts["run"] += 1
                elif mismatch:
                    counts["failed"] += 1
                    log(f"{sc.name}: {model}: the worker's result is not cached: {mismatch}")
                else:
                    counts["failed"] += 1
                    log(f"{sc.name}: {model} FAILED: {out['error'][:160]}")
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return counts


def _validate_on_dask(plans, out_dir, cache, writes, progress, log, workers, scheduler) -> list[ScenarioResult]:
    from comparisons.core.executor import Executor

    tasks: list[tuple[str, Scenario]] = []
    waiting: dict[int, set[str]] = {}
    judged: dict[int, list[ScenarioResult]] = {}
    for k, plan in enumerate(plans):  # cache hits are resolved here; only real runs become tasks
        waiting[k] = set()
        for model in plan.runs:
            hit = cached_trajectory(model, plan.scenario, cache, plan.identities[model], log)
            if hit is not None:
                plan.frames[model], plan.cached[model] = hit, True
                log(f"{plan.scenario.name}: {model} from cache")
            else:
                waiting[k].add(model)
                tasks.append((model, plan.scenario))
        if not waiting[k]:
            judged[k] = _judge(plan, out_dir, writes, log)
    index = {id(p.scenario): k for k, p in enumerate(plans)}
    bar = _bar(progress, len(tasks), "model run")
    try:
        with Executor(workers, scheduler) as ex:
            task = functools.partial(run_model_task, shipped=registry.runtime_specs())
            for (model, sc), out in ex.imap(task, longest_first(tasks),
                                            key=lambda t: f"{t[0]}-{t[1].name}-{id(t[1])}"):  # fmt: skip
                k = index[id(sc)]
                plan = plans[k]
                ident = plan.identities[model]
                mismatch = worker_mismatch(out, ident) if "df" in out else ""
                if mismatch:
                    message = f"the Dask worker ran other code or another environment than this process: {mismatch}"
                    plan.failures[model] = RemoteModelFailure(message, None, None, "WorkerMismatch")
                    log(f"{sc.name}: {model} FAILED: {message}")
                elif "df" in out:
                    df = stamp(out["df"], sc, ident)
                    plan.frames[model], plan.cached[model] = df, False
                    key = cache_key(model, sc, ident)
                    if cache is not None and key is not None and registry.get(model).cacheable:
                        _store_cache(model, sc, cache, df, key)
                    log(f"{sc.name}: {model} ran in {out['wall_s']:.1f} s")
                else:
                    plan.failures[model] = RemoteModelFailure(out["error"], out["t_s"], out["partial"], out["kind"])
                    log(f"{sc.name}: {model} FAILED: {out['error']}")
                waiting[k].discard(model)
                if not waiting[k]:
                    judged[k] = _judge(plan, out_dir, writes, log)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix_str(f"{len(judged)}/{len(plans)} scenarios judged")
    finally:
        if bar is not None:
            bar.close()
    return [r for k in range(len(plans)) for r in judged[k]]


def _judge(plan: _Plan, out_dir: Path, writes: _Writes, log: Callable[[str], None]) -> list[ScenarioResult]:
    """Every pair of a scenario whose model runs are done: compared, failed or not applicable; written at once."""
    sc, reference = plan.scenario, plan.reference
    fresh: dict[str, ScenarioResult] = {}
    many = len(plan.pairs) > 1
    for model in plan.todo:
        lacking = {m: plan.missing[m] for m in (reference, model) if plan.missing.get(m)}
        identities = plan.identities
        if lacking:
            result = _not_applicable_result(sc, (reference, model), lacking, identities)
        elif reference in plan.failures or model in plan.failures:
            pair_failures = {m: plan.failures[m] for m in (reference, model) if m in plan.failures}
            result = _failure_result(sc, out_dir, (reference, model), plan.frames, pair_failures, plots=writes.plots,
                                     identities=identities)  # fmt: skip
        else:
            try:
                others = {m: df for m, df in plan.frames.items() if m not in (reference, model)}
                rrd = f"{sc.name}.vs-{file_label(model)}.rrd" if many else None
                result = compare_frames(sc, plan.frames[reference], plan.frames[model], out_dir,
                                        recording=writes.recording, plots=writes.plots, others=others,
                                        recording_name=rrd, identities=identities)  # fmt: skip
                result.cached = {m: plan.cached[m] for m in (reference, model)}
            except (AlignmentError, schema.TrajectoryError) as exc:
                log(f"{sc.name}: ERROR {exc}")
                result = _error_result(sc, (reference, model), f"{type(exc).__name__}: {exc}", traceback.format_exc(4),
                                       identities)  # fmt: skip
        save_result(out_dir, result)
        kind = " [determinism check: a model against itself]" if result.determinism_check else ""
        log(f"{sc.name} vs {model}: {result.verdict}{kind} ({result.worst_text()})")
        fresh[model] = result
    return [plan.done[m] if m in plan.done else fresh[m] for m in plan.pairs]


def _labelled(models: tuple[str, str], identities: dict[str, dict] | None) -> dict[str, dict]:
    labels = (f"{models[0]}:A", f"{models[1]}:B") if models[0] == models[1] else models
    return {lab: (identities or {}).get(lab.split(":")[0], {"name": lab.split(":")[0], "code": None}) for lab in labels}


def _not_applicable_result(
    sc: Scenario, models: tuple[str, str], lacking: dict[str, list[str]], identities: dict[str, dict] | None = None
) -> ScenarioResult:
    """A pair that cannot be compared because a model lacks what the scenario needs: said, never run wrong."""
    result = _error_result(sc, models, "", identities=identities)
    result.verdict = NOT_APPLICABLE
    result.missing = lacking
    result.error = "; ".join(f"{m} lacks {', '.join(reasons)}" for m, reasons in lacking.items())
    return result


def _error_result(
    sc: Scenario, models: tuple[str, ...], error: str, tb: str = "", identities: dict[str, dict] | None = None
) -> ScenarioResult:
    labelled = _labelled(models, identities)  # type: ignore[arg-type]
    return ScenarioResult(
        name=sc.name,
        title=sc.title,
        source=sc.source,
        verdict=ERROR,
        models=tuple(labelled),  # type: ignore[arg-type]
        scenario_hash=sc.content_hash,
        error=error,
        settings={"traceback": tb} if tb else {},
        identity=expected_identity(sc, labelled),
    )


def _failure_result(sc, out_dir, models, frames, failures, plots: bool, identities=None) -> ScenarioResult:
    """An error result that keeps the evidence: each failed model's partial trajectory, the finished ones, a plot."""
    result = _error_result(
        sc, models, "; ".join(f"{m}: {getattr(e, 'kind', type(e).__name__)}: {e}" for m, e in failures.items()),
        "".join("".join(traceback.format_exception(e, limit=6)) for e in failures.values()), identities,
    )  # fmt: skip
    shown = {m: frames[m] for m in models if m in frames}
    result.artifacts.update(write_trajectories(out_dir, sc.name, shown, result.artifact_digests))
    for model, exc in failures.items():
        partial = getattr(exc, "partial", None)
        t_s = getattr(exc, "t_s", None)
        entry = {"t_s": float(t_s) if t_s is not None else None, "message": str(exc), "partial": ""}
        if isinstance(partial, pd.DataFrame) and len(partial):
            fname = f"partial-{file_label(model)}.parquet"
            entry["partial"] = _write_artifact(inside(out_dir, "scenarios", sc.name, fname),
                                               f"scenarios/{sc.name}/{fname}", _parquet_bytes(partial),
                                               result.artifact_digests)  # fmt: skip
            shown[model] = partial
        result.failures[model] = entry
    if plots and shown:
        from comparisons.outputs.plots import failure_png

        folder = f"vs-{file_label(result.compared)}"
        failed = {m: (e["t_s"], e["message"]) for m, e in result.failures.items()}
        result.artifacts["failure_plot"] = _write_artifact(
            inside(out_dir, "scenarios", sc.name, folder, "failure.png"), f"scenarios/{sc.name}/{folder}/failure.png",
            failure_png(sc.name, shown, failed), result.artifact_digests,
        )  # fmt: skip
    return result
