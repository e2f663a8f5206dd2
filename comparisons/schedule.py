"""Where and in which order the model runs of a validation or a study execute: serially in this process, or one
Dask task per model run (``comparisons.core.executor``), the longest first, cache hits resolved before any task.

A validation hands over one :class:`Plan` per scenario and a ``judge`` callback; each scenario is judged as soon as
its last model run is done, so finished scenarios reach the disk while others still run. The judging code is the
same either way, so the results are identical (but for wall times). A worker's trajectory is believed only when the
worker ran the same model code, options and environment as this process (:func:`worker_mismatch`).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from comparisons.cache import (
    cache_key,
    cached_trajectory,
    model_identity,
    run_model,
    simulator,
    stamp,
    store,
    store_entry,
)
from comparisons.core import identity, registry
from comparisons.core.result import ScenarioResult
from scenarios import Scenario
from scenarios.model_interface import ModelFailure

if TYPE_CHECKING:
    from tqdm import tqdm


@dataclass
class Plan:
    """What one scenario still needs: pairs to judge, models to run, results reused from an earlier run; and what
    its model runs gave (trajectories, cache hits, failures)."""

    scenario: Scenario
    reference: str
    pairs: list[str]  # every compared model, in order
    done: dict[str, ScenarioResult]  # compared model -> reused result
    missing: dict[str, list[str]] = field(default_factory=dict)  # model -> lacking capabilities
    frames: dict[str, pd.DataFrame] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)
    failures: dict[str, Exception] = field(default_factory=dict)
    identities: dict[str, dict[str, Any]] = field(default_factory=dict)  # model -> its installed identity
    options: dict[str, Any] = field(default_factory=dict)  # model -> its parsed options (the run's one parse)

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


#: judges the pairs of a plan whose model runs are all done, writes them and returns them in the plan's pair order
Judge = Callable[[Plan], list[ScenarioResult]]


def run_serially(
    plans: list[Plan], cache: Path | None, progress: bool, log: Callable[[str], None], judge: Judge
) -> list[ScenarioResult]:
    """Every plan's model runs in this process, one scenario after the other, each judged when its runs are done."""
    results: list[ScenarioResult] = []
    bar = progress_bar(progress, sum(len(p.pairs) for p in plans), "pair")
    for plan in plans:
        for model in plan.runs:
            t0 = time.perf_counter()
            try:
                plan.frames[model], plan.cached[model] = run_model(
                    model,
                    plan.scenario,
                    cache,
                    progress=progress,
                    ident=plan.identities[model],
                    log=log,
                    options=plan.options[model],
                )
            except Exception as exc:  # noqa: BLE001 - any failure of a model is its result; interrupts are not
                plan.failures[model] = exc
                log(f"{plan.scenario.name}: {model} FAILED: {exc}")
                continue
            how = "from cache" if plan.cached[model] else f"ran in {time.perf_counter() - t0:.1f} s"
            log(f"{plan.scenario.name}: {model} {how}")
        results += judge(plan)
        if bar is not None:
            bar.update(len(plan.pairs))
    if bar is not None:
        bar.close()
    return results


def run_on_dask(
    plans: list[Plan],
    cache: Path | None,
    progress: bool,
    log: Callable[[str], None],
    workers: int | None,
    scheduler: str | None,
    judge: Judge,
) -> list[ScenarioResult]:
    """Every plan's model runs as Dask tasks, longest first (cache hits resolved here first); a scenario is judged as
    soon as its last run finishes. Returns the results in scenario order."""
    from comparisons.core.executor import Executor

    tasks: list[Task] = []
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
                tasks.append((model, plan.scenario, plan.options[model]))
        if not waiting[k]:
            judged[k] = judge(plan)
    index = {id(p.scenario): k for k, p in enumerate(plans)}
    bar = progress_bar(progress, len(tasks), "model run")
    try:
        with Executor(workers, scheduler) as ex:
            task = functools.partial(run_model_task, shipped=registry.runtime_specs())
            for (model, sc, _), out in ex.imap(task, longest_first(tasks),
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
                    store(model, sc, cache, df, ident)
                    log(f"{sc.name}: {model} ran in {out['wall_s']:.1f} s")
                else:
                    plan.failures[model] = RemoteModelFailure(out["error"], out["t_s"], out["partial"], out["kind"])
                    log(f"{sc.name}: {model} FAILED: {out['error']}")
                waiting[k].discard(model)
                if not waiting[k]:
                    judged[k] = judge(plan)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix_str(f"{len(judged)}/{len(plans)} scenarios judged")
    finally:
        if bar is not None:
            bar.close()
    return [r for k in range(len(plans)) for r in judged[k]]


def progress_bar(progress: bool, total: int, unit: str) -> tqdm | None:
    """A tqdm bar over ``total`` units, or None when no progress is shown."""
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc="validate")


class RemoteModelFailure(ModelFailure):
    """A model failure that happened on a Dask worker, rebuilt here (``kind``: the original error type)."""

    def __init__(self, message: str, t_s: float | None, partial: pd.DataFrame | None, kind: str):
        super().__init__(message, t_s, partial)
        self.kind = kind


#: one model run: the model's name, the scenario and the model's parsed options of it
Task = tuple[str, Scenario, Any]


def run_model_task(task: Task, shipped: dict[str, Any] | None = None) -> dict[str, Any]:
    """One model run as a Dask task: the trajectory, or the failure as plain data (model errors need not pickle).
    ``shipped``: the client's runtime-registered models (``registry.runtime_specs()``, sent along by cloudpickle), so
    that a worker process can run them. Interrupts are not caught."""
    model, scenario, options = task
    if shipped:
        registry.adopt(shipped)
    t0 = time.perf_counter()
    try:
        df = simulator(model)(scenario, options, progress=False)
        return {"df": df, "wall_s": time.perf_counter() - t0, "identity": model_identity(model, scenario, options),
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


def estimated_cost_s(model: str, scenario: Scenario, options: Any) -> float:
    """The model's own estimate of a run's wall time (``RunHints.cost_estimate_s``); 1 s when it has none or the
    estimate fails or is not a finite positive number (the run itself then reports what is wrong)."""
    estimate = registry.get(model).hints.cost_estimate_s
    if estimate is None:
        return 1.0
    try:
        value = float(estimate(scenario, options))
    except Exception:  # noqa: BLE001 - an estimate orders runs only; the run meets the same problem and reports it
        return 1.0
    return value if math.isfinite(value) and value > 0.0 else 1.0


def longest_first(tasks: list[Task]) -> list[Task]:
    """The tasks ordered by estimated cost, longest first (stable): with the longest runs started first the last
    task to start is a short one, so the workers finish together (longest-processing-time scheduling). Only the
    order of the runs changes; each result is the same (tests/comparisons/test_comparisons.py)."""
    costs = [estimated_cost_s(model, sc, options) for model, sc, options in tasks]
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
    the cache (``comparisons.cache.run_model``), so its result is the serial one. Duplicates run once; failures are
    logged and left to the study (which meets them again and reports them). Returns the counts of cached, run and
    failed jobs. ``workers = 0`` and no scheduler: nothing is run ahead (the study runs serially)."""
    from comparisons.core.executor import Executor, check_workers

    check_workers(workers)
    counts = {"cached": 0, "run": 0, "failed": 0}
    if workers == 0 and scheduler is None:
        return counts
    todo: dict[str, Task] = {}
    keys: dict[str, tuple[str, dict[str, Any]]] = {}
    for model, sc in jobs:
        if not registry.get(model).hints.cacheable:
            continue
        options = registry.get(model).options(sc)
        ident = model_identity(model, sc, options)
        key = cache_key(model, sc, ident)
        if key is None or key in todo:
            continue
        if cached_trajectory(model, sc, cache_dir, ident, log) is not None:
            counts["cached"] += 1
            continue
        todo[key] = (model, sc, options)
        keys[key] = (key, ident)
    if not todo:
        return counts
    bar = progress_bar(progress, len(todo), "model run")
    by_task = {id(task): key for key, task in todo.items()}
    try:
        with Executor(workers, scheduler) as ex:
            run = functools.partial(run_model_task, shipped=registry.runtime_specs())
            for task, out in ex.imap(run, longest_first(list(todo.values())),
                                     key=lambda t: by_task[id(t)]):  # fmt: skip
                model, sc, _ = task
                key, ident = keys[by_task[id(task)]]
                mismatch = worker_mismatch(out, ident) if "df" in out else ""
                if "df" in out and not mismatch:
                    store_entry(model, sc, cache_dir, stamp(out["df"], sc, ident), key)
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
