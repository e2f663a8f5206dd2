"""Validation of scenarios: every model run on each scenario, each compared with the first model, judged and kept
on disk as it finishes (``xval validate``, and what certify and verify --rerun build on).

The first model of a run is the reference; every other model is compared with it (one *pair* per compared model).
This module plans each scenario (its inputs checked, the pairs a resumed run may reuse, the capabilities a model
lacks) and hands the plans to ``comparisons.schedule``, which runs the models and has each scenario judged by
``comparisons.judge`` when its runs are done. The output folder's layout is ``comparisons.rundir``'s; the trajectory
cache is ``comparisons.cache``'s.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from comparisons.cache import model_identity
from comparisons.core import registry
from comparisons.core.errors import InputError
from comparisons.core.result import ScenarioResult
from comparisons.judge import Writes, judge_plan
from comparisons.rundir import load_result
from comparisons.schedule import Plan, run_on_dask, run_serially
from scenarios import Scenario


def validate_scenarios(
    scenarios: Iterable[Scenario],
    out_dir: Path,
    *,
    models: tuple[str, ...] = registry.DEFAULT_PAIR,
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
    writes = Writes(recording, plots)

    def judge(plan: Plan) -> list[ScenarioResult]:
        return judge_plan(plan, out_dir, writes, log)

    if workers == 0 and not scheduler:
        return run_serially(plans, cache, progress, log, judge)
    return run_on_dask(plans, cache, progress, log, workers, scheduler, judge)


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


def _plan(sc: Scenario, out_dir: Path, models: tuple[str, ...], resume: bool, log: Callable[[str], None]) -> Plan:
    """Check the scenario against every model, reuse each pair's stored result whose identity still holds (saying
    why one is not reused), and note what each model still to run lacks."""
    reference, compared = models[0], list(models[1:])
    everyone = list(dict.fromkeys(models))
    options = registry.check_scenario(sc, everyone)  # each model's table parsed once, for everything below
    identities = {m: model_identity(m, sc, options[m]) for m in everyone}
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
    plan = Plan(sc, reference, compared, done, identities=identities, options=options)
    plan.missing = {m: registry.get(m).missing(sc, options[m]) for m in dict.fromkeys([reference, *plan.todo])}
    return plan
