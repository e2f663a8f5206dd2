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

from comparisons.core import registry
from comparisons.core.align import Aligned, AlignmentError, align
from comparisons.core.jsonio import dumps, read_json
from comparisons.core.metrics import all_metrics
from comparisons.core.outdir import inside
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR, NOT_APPLICABLE, evaluate, verdict, worst, worst_margin
from scenarios import Scenario
from scenarios import trajectory as schema
from scenarios.atomic import atomic_write_bytes
from scenarios.model_interface import ModelFailure

ROOT = Path(__file__).resolve().parents[1]


def simulator(model: str) -> Callable[..., pd.DataFrame]:
    """The registered model's ``simulate(scenario, *, progress=False)`` (its heavy imports stay inside it)."""
    return registry.get(model).simulate


def code_fingerprint(model: str) -> str:
    """Hash of the model's and the problem statement's Python source: a cached trajectory is stale when either
    changes (scenario data enters the key through the scenario's own hash)."""
    spec = registry.get(model)
    return source_fingerprint((*spec.source_packages, "scenarios")) + f"|{spec.version}"


def _package_dir(pkg: str) -> Path | None:
    if (ROOT / pkg).is_dir():
        return ROOT / pkg
    import importlib.util

    found = importlib.util.find_spec(pkg)
    if found is None or not found.submodule_search_locations:
        return None
    return Path(next(iter(found.submodule_search_locations)))


def source_fingerprint(packages: tuple[str, ...]) -> str:
    h = hashlib.sha256()
    for pkg in packages:
        folder = _package_dir(pkg)
        if folder is None:
            h.update(f"{pkg}:absent".encode())
            continue
        for path in sorted(folder.rglob("*.py")):
            if "__pycache__" not in path.parts:
                h.update(f"{pkg}/{path.relative_to(folder).as_posix()}".encode())
                h.update(path.read_bytes())
    return h.hexdigest()


def comparisons_fingerprint() -> str:
    """Hash of the comparison and problem-statement source: a stored judgement is reused only with the same."""
    return source_fingerprint(("comparisons", "scenarios"))


def cache_key(model: str, scenario: Scenario) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        pkg = version("deploying-boom-xval")
    except PackageNotFoundError:
        pkg = "source"
    inputs = scenario.model_input_hash(model)  # problem + this model's options; not criteria or texts
    return hashlib.sha256(f"{inputs}|{model}|{pkg}|{code_fingerprint(model)}".encode()).hexdigest()


def file_label(label: str) -> str:
    """A model label as a file-name part ("reference:A", a model compared with itself, -> "reference-A")."""
    return label.replace(":", "-")


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def _cache_path(model: str, scenario: Scenario, cache_dir: Path) -> Path:
    return Path(cache_dir) / file_label(model) / f"{scenario.name}-{cache_key(model, scenario)[:16]}.parquet"


def cached_trajectory(model: str, scenario: Scenario, cache_dir: Path | None) -> pd.DataFrame | None:
    """The cached trajectory of this model, scenario, settings and code, if there is one."""
    if cache_dir is None or not registry.get(model).cacheable:
        return None
    path = _cache_path(model, scenario, cache_dir)
    return schema.read(path) if path.exists() else None


def run_model(
    model: str, scenario: Scenario, cache_dir: Path | None, progress: bool = False
) -> tuple[pd.DataFrame, bool]:
    """Trajectory of one model, from the cache when scenario, settings and code are unchanged."""
    hit = cached_trajectory(model, scenario, cache_dir)
    if hit is not None:
        return hit, True
    df = simulator(model)(scenario, progress=progress)
    if cache_dir is not None and registry.get(model).cacheable:
        atomic_write_bytes(_cache_path(model, scenario, cache_dir), _parquet_bytes(df))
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
) -> ScenarioResult:
    """Align, measure and judge the pair (a = reference, b), and write its artifacts under ``out_dir``.

    ``others``: further models' trajectories shown in the recording beside the pair; ``recording_name``: the
    .rrd file (default ``SCENARIO.rrd``).
    """
    from comparisons.core.motion import classify

    crit = scenario.criteria
    aligned = align(a, b, math.radians(crit.instability_angle_deg), crit.instability_channels)
    metrics = all_metrics(aligned)
    motions = (classify(a, scenario, crit.instability_angle_deg), classify(b, scenario, crit.instability_angle_deg))
    checks = evaluate(crit, aligned, metrics, motions)
    w_channel, w_value = worst(metrics)
    name = scenario.name
    artifacts = write_trajectories(out_dir, name, {aligned.model_a: a, aligned.model_b: b})
    pair_dir = inside(out_dir, "scenarios", name, f"vs-{file_label(aligned.model_b)}")
    rel = f"scenarios/{name}/vs-{file_label(aligned.model_b)}"
    atomic_write_bytes(pair_dir / "errors.parquet", _parquet_bytes(aligned.errors))
    artifacts["errors"] = f"{rel}/errors.parquet"
    if plots:
        from comparisons.outputs.plots import error_png, overlay_png

        atomic_write_bytes(pair_dir / "overlay.png", overlay_png(aligned, name))
        atomic_write_bytes(pair_dir / "errors.png", error_png(aligned, name))
        artifacts["overlay"] = f"{rel}/overlay.png"
        artifacts["errors_plot"] = f"{rel}/errors.png"
    if recording:
        artifacts["recording"] = _record(out_dir, scenario, aligned, others or {}, recording_name or f"{name}.rrd")
    check_dicts = [c.as_dict() for c in checks]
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
        wall_time_s={
            aligned.model_a: float(a.attrs.get("wall_time_s", math.nan)),
            aligned.model_b: float(b.attrs.get("wall_time_s", math.nan)),
        },  # fmt: skip
        settings={
            aligned.model_a: a.attrs.get("model_settings", {}),
            aligned.model_b: b.attrs.get("model_settings", {}),
        },
        scenario_hash=scenario.content_hash,
        artifacts=artifacts,
        comparisons_code=comparisons_fingerprint(),
    )


def write_trajectories(out_dir: Path, name: str, frames: dict[str, pd.DataFrame]) -> dict[str, str]:
    """Each model's trajectory as ``scenarios/NAME/MODEL.parquet``; returns artifact name -> relative path."""
    artifacts = {}
    for label, df in frames.items():
        fname = f"{file_label(label)}.parquet"
        atomic_write_bytes(inside(out_dir, "scenarios", name, fname), _parquet_bytes(df))
        artifacts[f"trajectory {label}"] = f"scenarios/{name}/{fname}"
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
    payload = dumps(result.as_dict(), indent=2, sort_keys=True) + "\n"
    atomic_write_bytes(_result_path(out_dir, result.name, result.compared), payload.encode())


def load_result(out_dir: Path, scenario: Scenario, models: tuple[str, str]) -> ScenarioResult | None:
    """A finished result of the same scenario (hash) and pair, or None: the resume point."""
    label_b = f"{models[1]}:B" if models[0] == models[1] else models[1]
    path = _result_path(out_dir, scenario.name, label_b)
    if not path.exists():
        return None
    try:
        result = ScenarioResult.from_dict(read_json(path, "result.json"))
    except (ValueError, TypeError, KeyError):
        return None
    stored = tuple(m.split(":")[0] for m in result.models)  # "reference:A" when a model is compared with itself
    if result.scenario_hash != scenario.content_hash or stored != tuple(models):
        return None
    if result.comparisons_code != comparisons_fingerprint():
        return None  # metrics or criteria code changed: the stored judgement is stale
    if result.verdict == ERROR:  # failures are retried
        return None
    return result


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
    plans = [_plan(sc, out_dir, models, resume, log) for sc in scenarios]
    writes = _Writes(recording, plots)
    if workers == 0 and not scheduler:
        return _validate_serially(plans, out_dir, cache, writes, progress, log)
    return _validate_on_dask(plans, out_dir, cache, writes, progress, log, workers, scheduler)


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
    done = {}
    for m in compared:
        r = load_result(out_dir, sc, (reference, m)) if resume else None
        if r is not None:
            log(f"{sc.name} vs {m}: {r.verdict} (finished earlier, reused)")
            done[m] = r
    plan = _Plan(sc, reference, compared, done)
    plan.missing = {m: registry.get(m).missing(sc) for m in dict.fromkeys([reference, *plan.todo])}
    registry.check_scenario(sc, plan.missing)
    return plan


def _validate_serially(plans, out_dir, cache, writes, progress, log) -> list[ScenarioResult]:
    results: list[ScenarioResult] = []
    bar = _bar(progress, sum(len(p.pairs) for p in plans), "pair")
    for plan in plans:
        for model in plan.runs:
            t0 = time.perf_counter()
            try:
                plan.frames[model], plan.cached[model] = run_model(model, plan.scenario, cache, progress=progress)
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
        return {"df": simulator(model)(scenario, progress=False), "wall_s": time.perf_counter() - t0}
    except Exception as exc:  # noqa: BLE001 - the failure is the result, judged in the client
        partial = getattr(exc, "partial", None)
        return {"error": str(exc), "kind": type(exc).__name__, "t_s": getattr(exc, "t_s", None),
                "partial": partial if isinstance(partial, pd.DataFrame) else None}  # fmt: skip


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
    for model, sc in jobs:
        if not registry.get(model).cacheable:
            continue
        key = cache_key(model, sc)
        if key in todo:
            continue
        if _cache_path(model, sc, cache_dir).exists():
            counts["cached"] += 1
            continue
        todo[key] = (model, sc)
    if not todo:
        return counts
    bar = _bar(progress, len(todo), "model run")
    try:
        with Executor(workers, scheduler) as ex:
            task = functools.partial(run_model_task, shipped=registry.runtime_specs())
            for (model, sc), out in ex.imap(task, longest_first(list(todo.values())),
                                            key=lambda t: cache_key(*t)):  # fmt: skip
                if "df" in out:
                    atomic_write_bytes(_cache_path(model, sc, cache_dir), _parquet_bytes(out["df"]))
                    counts["run"] += 1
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
            hit = cached_trajectory(model, plan.scenario, cache)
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
                if "df" in out:
                    plan.frames[model], plan.cached[model] = out["df"], False
                    if cache is not None and registry.get(model).cacheable:
                        atomic_write_bytes(_cache_path(model, sc, cache), _parquet_bytes(out["df"]))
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
        if lacking:
            result = _not_applicable_result(sc, (reference, model), lacking)
        elif reference in plan.failures or model in plan.failures:
            pair_failures = {m: plan.failures[m] for m in (reference, model) if m in plan.failures}
            result = _failure_result(sc, out_dir, (reference, model), plan.frames, pair_failures, plots=writes.plots)
        else:
            try:
                others = {m: df for m, df in plan.frames.items() if m not in (reference, model)}
                rrd = f"{sc.name}.vs-{file_label(model)}.rrd" if many else None
                result = compare_frames(sc, plan.frames[reference], plan.frames[model], out_dir,
                                        recording=writes.recording, plots=writes.plots, others=others,
                                        recording_name=rrd)  # fmt: skip
                result.cached = {m: plan.cached[m] for m in (reference, model)}
            except (AlignmentError, schema.TrajectoryError) as exc:
                log(f"{sc.name}: ERROR {exc}")
                result = _error_result(sc, (reference, model), f"{type(exc).__name__}: {exc}", traceback.format_exc(4))
        save_result(out_dir, result)
        log(f"{sc.name} vs {model}: {result.verdict} ({result.worst_text()})")
        fresh[model] = result
    return [plan.done[m] if m in plan.done else fresh[m] for m in plan.pairs]


def _not_applicable_result(sc: Scenario, models: tuple[str, str], lacking: dict[str, list[str]]) -> ScenarioResult:
    """A pair that cannot be compared because a model lacks what the scenario needs: said, never run wrong."""
    result = _error_result(sc, models, "")
    result.verdict = NOT_APPLICABLE
    result.missing = lacking
    result.error = "; ".join(f"{m} lacks {', '.join(reasons)}" for m, reasons in lacking.items())
    result.comparisons_code = comparisons_fingerprint()
    return result


def _error_result(sc: Scenario, models: tuple[str, ...], error: str, tb: str = "") -> ScenarioResult:
    return ScenarioResult(
        name=sc.name,
        title=sc.title,
        source=sc.source,
        verdict=ERROR,
        models=tuple(models),  # type: ignore[arg-type]
        scenario_hash=sc.content_hash,
        error=error,
        settings={"traceback": tb} if tb else {},
    )


def _failure_result(sc, out_dir, models, frames, failures, plots: bool) -> ScenarioResult:
    """An error result that keeps the evidence: each failed model's partial trajectory, the finished ones, a plot."""
    result = _error_result(
        sc, models, "; ".join(f"{m}: {getattr(e, 'kind', type(e).__name__)}: {e}" for m, e in failures.items()),
        "".join("".join(traceback.format_exception(e, limit=6)) for e in failures.values()),
    )  # fmt: skip
    shown = {m: frames[m] for m in models if m in frames}
    result.artifacts.update(write_trajectories(out_dir, sc.name, shown))
    for model, exc in failures.items():
        partial = getattr(exc, "partial", None)
        t_s = getattr(exc, "t_s", None)
        entry = {"t_s": float(t_s) if t_s is not None else None, "message": str(exc), "partial": ""}
        if isinstance(partial, pd.DataFrame) and len(partial):
            fname = f"partial-{file_label(model)}.parquet"
            atomic_write_bytes(inside(out_dir, "scenarios", sc.name, fname), _parquet_bytes(partial))
            entry["partial"] = f"scenarios/{sc.name}/{fname}"
            shown[model] = partial
        result.failures[model] = entry
    if plots and shown:
        from comparisons.outputs.plots import failure_png

        pair_dir = inside(out_dir, "scenarios", sc.name, f"vs-{file_label(models[1])}")
        failed = {m: (e["t_s"], e["message"]) for m, e in result.failures.items()}
        atomic_write_bytes(pair_dir / "failure.png", failure_png(sc.name, shown, failed))
        result.artifacts["failure_plot"] = f"scenarios/{sc.name}/vs-{file_label(models[1])}/failure.png"
    result.comparisons_code = comparisons_fingerprint()
    return result
