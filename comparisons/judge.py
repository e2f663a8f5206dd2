"""Judging a pair: align the two trajectories, measure, check against the scenario's criteria, and write the
evidence (:func:`compare_frames`); and the result of every other outcome of a pair, each bound to its identity: a
model that failed (its partial trajectory kept), trajectories that cannot be compared, a model that lacks what the
scenario needs (:func:`judge_plan` decides which, for every pair of a scenario, and saves each).
"""

from __future__ import annotations

import math
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from comparisons.core import identity
from comparisons.core.align import Aligned, AlignmentError, align
from comparisons.core.metrics import all_metrics
from comparisons.core.outdir import inside
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR, NOT_APPLICABLE, evaluate, verdict, worst, worst_margin
from comparisons.rundir import (
    expected_identity,
    file_label,
    parquet_bytes,
    save_result,
    write_artifact,
    write_trajectories,
)
from comparisons.schedule import Plan
from scenarios import Scenario
from scenarios import trajectory as schema


@dataclass(frozen=True)
class Writes:
    """Which optional artifacts a validation writes: the .rrd recordings and the PNG plots (the verdicts, metrics,
    trajectories and reports are always written)."""

    recording: bool = True
    plots: bool = True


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
    artifacts["errors"] = write_artifact(pair_dir / "errors.parquet", f"{rel}/errors.parquet",
                                         parquet_bytes(aligned.errors), digests)  # fmt: skip
    if plots:
        from comparisons.outputs.plots import error_png, overlay_png

        artifacts["overlay"] = write_artifact(pair_dir / "overlay.png", f"{rel}/overlay.png",
                                              overlay_png(aligned, name), digests)  # fmt: skip
        artifacts["errors_plot"] = write_artifact(pair_dir / "errors.png", f"{rel}/errors.png",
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


def _record(out_dir: Path, sc: Scenario, aligned: Aligned, others: dict[str, pd.DataFrame], fname: str) -> str:
    from comparisons.outputs.recording import write_recording

    trajectories = {aligned.model_a: aligned.a, aligned.model_b: aligned.b}
    trajectories.update({m: df for m, df in others.items() if m not in trajectories})
    write_recording(inside(out_dir, fname), sc, trajectories, aligned.errors)
    return fname


def judge_plan(plan: Plan, out_dir: Path, writes: Writes, log: Callable[[str], None]) -> list[ScenarioResult]:
    """Every pair of a scenario whose model runs are done: compared, failed or not applicable; written at once.
    Returns every pair's result (reused or fresh) in the plan's pair order."""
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
            result = _failure_result(sc, out_dir, (reference, model), plan.frames, pair_failures,
                                     plots=writes.plots, identities=identities)  # fmt: skip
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
                result = _error_result(sc, (reference, model), f"{type(exc).__name__}: {exc}",
                                       traceback.format_exc(4), identities)  # fmt: skip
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
    sc: Scenario, models: tuple[str, str], error: str, tb: str = "", identities: dict[str, dict] | None = None
) -> ScenarioResult:
    """A pair that could not be judged (``error``, with the traceback ``tb`` in its settings), bound to its
    identity."""
    labelled = _labelled(models, identities)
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


def _failure_result(
    sc: Scenario,
    out_dir: Path,
    models: tuple[str, str],
    frames: dict[str, pd.DataFrame],
    failures: dict[str, Exception],
    plots: bool,
    identities: dict[str, dict] | None = None,
) -> ScenarioResult:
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
            entry["partial"] = write_artifact(inside(out_dir, "scenarios", sc.name, fname),
                                              f"scenarios/{sc.name}/{fname}", parquet_bytes(partial),
                                              result.artifact_digests)  # fmt: skip
            shown[model] = partial
        result.failures[model] = entry
    if plots and shown:
        from comparisons.outputs.plots import failure_png

        folder = f"vs-{file_label(result.compared)}"
        failed = {m: (e["t_s"], e["message"]) for m, e in result.failures.items()}
        result.artifacts["failure_plot"] = write_artifact(
            inside(out_dir, "scenarios", sc.name, folder, "failure.png"), f"scenarios/{sc.name}/{folder}/failure.png",
            failure_png(sc.name, shown, failed), result.artifact_digests,
        )  # fmt: skip
    return result
