"""Run both models on scenarios (with a trajectory cache), compare, and keep finished cases on disk.

Layout of an output folder (``docs/comparisons.md``)::

    DIR/report.html, report.md, metrics.json, junit.xml       (written by comparisons.report)
    DIR/SCENARIO.rrd                                          (rerun recording)
    DIR/scenarios/SCENARIO/result.json                        (metrics, checks, verdict: the resume point)
    DIR/scenarios/SCENARIO/{a,b}.parquet, errors.parquet, overlay.png, errors.png
    DIR/scenarios/SCENARIO/partial-MODEL.parquet, failure.png   (a model failed: what it computed, and when)
    DIR/cache/MODEL/SCENARIO-KEY.parquet                      (trajectory cache)
"""

from __future__ import annotations

import hashlib
import inspect
import io
import json
import math
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from comparisons.align import AlignmentError, align
from comparisons.jsonio import dumps
from comparisons.metrics import all_metrics
from comparisons.outdir import inside
from comparisons.verdict import ERROR, evaluate, verdict, worst, worst_margin
from scenarios import Scenario
from scenarios import trajectory as schema
from scenarios.atomic import atomic_write_bytes

MODEL_PACKAGES = {"reference": "reference_model", "exudyn": "exudyn_model"}
ROOT = Path(__file__).resolve().parents[1]


def simulator(model: str) -> Callable[..., pd.DataFrame]:
    """The model's ``simulate``, imported only when needed (exudyn is heavy and optional)."""
    if model == "reference":
        from reference_model import simulate
    elif model == "exudyn":
        from exudyn_model import simulate  # type: ignore[attr-defined]
    else:
        raise ValueError(f"unknown model {model!r} (known: {sorted(MODEL_PACKAGES)})")
    return simulate


def code_fingerprint(model: str) -> str:
    """Hash of the model's and the problem statement's Python source: a cached trajectory is stale when either
    changes (scenario data enters the key through the scenario's own hash)."""
    return source_fingerprint((MODEL_PACKAGES[model], "scenarios"))


def source_fingerprint(packages: tuple[str, ...]) -> str:
    h = hashlib.sha256()
    for pkg in packages:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            if "__pycache__" not in path.parts:
                h.update(path.relative_to(ROOT).as_posix().encode())
                h.update(path.read_bytes())
    return h.hexdigest()


def cache_key(model: str, scenario: Scenario) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        pkg = version("deploying-boom-xval")
    except PackageNotFoundError:
        pkg = "source"
    inputs = scenario.model_input_hash(model)  # problem + this model's options; not criteria or texts
    return hashlib.sha256(f"{inputs}|{model}|{pkg}|{code_fingerprint(model)}".encode()).hexdigest()


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def run_model(
    model: str, scenario: Scenario, cache_dir: Path | None, progress: bool = False
) -> tuple[pd.DataFrame, bool]:
    """Trajectory of one model, from the cache when scenario, settings and code are unchanged."""
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / model / f"{scenario.name}-{cache_key(model, scenario)[:16]}.parquet"
        if path.exists():
            return schema.read(path), True
    simulate = simulator(model)
    accepts_progress = "progress" in inspect.signature(simulate).parameters
    df = simulate(scenario, progress=progress) if accepts_progress else simulate(scenario)
    if path is not None:
        atomic_write_bytes(path, _parquet_bytes(df))
    return df, False


@dataclass
class ScenarioResult:
    """Outcome of one scenario; ``as_dict`` is the per-scenario entry of metrics.json."""

    name: str
    title: str
    source: str
    verdict: str  # comparisons.verdict.VERDICTS: "pass" | "incomplete" | "fail" | "error"
    models: tuple[str, str]
    checks: list[dict] = field(default_factory=list)
    metrics: dict[str, dict] = field(default_factory=dict)
    worst_channel: str = ""
    worst_normalized: float | None = None
    worst_check: dict | None = None  # the check with the largest margin (measured / limit), or a failed one
    onset_s: dict[str, float | None] = field(default_factory=dict)
    window_end_s: float | None = None
    wall_time_s: dict[str, float] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    scenario_hash: str = ""
    error: str = ""
    failures: dict[str, dict] = field(default_factory=dict)  # model -> {t_s, message, partial}: a model failed
    artifacts: dict[str, str] = field(default_factory=dict)
    comparisons_code: str = ""  # fingerprint of comparisons/ + scenarios/: a result is reused only with the same

    def as_dict(self) -> dict:
        return dict(self.__dict__, models=list(self.models))

    @classmethod
    def from_dict(cls, d: dict) -> ScenarioResult:
        d = dict(d)
        d["models"] = tuple(d["models"])
        return cls(**d)


def compare_frames(
    scenario: Scenario,
    a: pd.DataFrame,
    b: pd.DataFrame,
    out_dir: Path,
    *,
    recording: bool = True,
    plots: bool = True,
) -> ScenarioResult:
    """Align, measure, judge, and write the scenario's artifacts under ``out_dir``."""
    crit = scenario.criteria
    aligned = align(a, b, math.radians(crit.instability_angle_deg), crit.instability_channels)
    metrics = all_metrics(aligned)
    checks = evaluate(crit, aligned, metrics)
    w_channel, w_value = worst(metrics)
    name = scenario.name
    case_dir = inside(out_dir, "scenarios", name)
    artifacts: dict[str, str] = {}
    for key, df in (("a", a), ("b", b), ("errors", aligned.errors)):
        atomic_write_bytes(case_dir / f"{key}.parquet", _parquet_bytes(df))
        artifacts[key] = f"scenarios/{name}/{key}.parquet"
    if plots:
        from comparisons.plots import error_png, overlay_png

        atomic_write_bytes(case_dir / "overlay.png", overlay_png(aligned, name))
        atomic_write_bytes(case_dir / "errors.png", error_png(aligned, name))
        artifacts["overlay"] = f"scenarios/{name}/overlay.png"
        artifacts["errors_plot"] = f"scenarios/{name}/errors.png"
    if recording:
        from comparisons.recording import write_recording

        write_recording(
            inside(out_dir, f"{name}.rrd"),
            scenario,
            {aligned.model_a: a, aligned.model_b: b},
            aligned.errors,
        )
        artifacts["recording"] = f"{name}.rrd"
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
        onset_s={aligned.model_a: aligned.onset_a_s, aligned.model_b: aligned.onset_b_s},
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
        comparisons_code=source_fingerprint(("comparisons", "scenarios")),
    )


def _result_path(out_dir: Path, name: str) -> Path:
    return inside(out_dir, "scenarios", name, "result.json")


def save_result(out_dir: Path, result: ScenarioResult) -> None:
    payload = dumps(result.as_dict(), indent=2, sort_keys=True) + "\n"
    atomic_write_bytes(_result_path(out_dir, result.name), payload.encode())


def load_result(out_dir: Path, scenario: Scenario, models: tuple[str, str]) -> ScenarioResult | None:
    """A finished result of the same scenario (hash) and models, or None: the resume point."""
    path = _result_path(out_dir, scenario.name)
    if not path.exists():
        return None
    try:
        result = ScenarioResult.from_dict(json.loads(path.read_text()))
    except (ValueError, TypeError, KeyError):
        return None
    stored = tuple(m.split(":")[0] for m in result.models)  # "reference:A" when a model is compared with itself
    if result.scenario_hash != scenario.content_hash or stored != tuple(models):
        return None
    if result.comparisons_code != source_fingerprint(("comparisons", "scenarios")):
        return None  # metrics or criteria code changed: the stored judgement is stale
    if result.verdict == ERROR:  # failures are retried
        return None
    return result


def validate_scenarios(
    scenarios: Iterable[Scenario],
    out_dir: Path,
    *,
    models: tuple[str, str] = ("reference", "exudyn"),
    use_cache: bool = True,
    resume: bool = True,
    recording: bool = True,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> list[ScenarioResult]:
    """Run, compare and judge each scenario; each finished scenario is on disk before the next starts."""
    out_dir = Path(out_dir)
    cache = out_dir / "cache" if use_cache else None
    items = list(scenarios)
    results: list[ScenarioResult] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(items), unit="scenario", desc="validate")
    for sc in items:
        done = load_result(out_dir, sc, models) if resume else None
        if done is not None:
            log(f"{sc.name}: {done.verdict} (finished earlier, reused)")
            results.append(done)
        else:
            results.append(_validate_one(sc, out_dir, models, cache, recording, progress, log))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return results


def _validate_one(sc, out_dir, models, cache, recording, progress, log) -> ScenarioResult:
    frames: dict[str, pd.DataFrame] = {}
    cached: dict[str, bool] = {}
    failures: dict[str, Exception] = {}
    for model in models:
        t0 = time.perf_counter()
        try:
            frames[model], cached[model] = run_model(model, sc, cache, progress=progress)
        except Exception as exc:  # noqa: BLE001 - any failure of a model is its result; interrupts are not Exceptions
            failures[model] = exc
            log(f"{sc.name}: {model} FAILED: {exc}")
            continue
        log(f"{sc.name}: {model} {'from cache' if cached[model] else f'ran in {time.perf_counter() - t0:.1f} s'}")
    if failures:
        result = _failure_result(sc, out_dir, models, frames, failures, plots=True)
    else:
        try:
            result = compare_frames(sc, frames[models[0]], frames[models[1]], out_dir, recording=recording)
            result.cached = cached
        except (AlignmentError, schema.TrajectoryError) as exc:
            log(f"{sc.name}: ERROR {exc}")
            result = _error_result(sc, models, f"{type(exc).__name__}: {exc}", traceback.format_exc(limit=4))
    save_result(out_dir, result)
    log(f"{sc.name}: {result.verdict} (worst {result.worst_channel} {result.worst_normalized})")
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
        sc, models, "; ".join(f"{m}: {type(e).__name__}: {e}" for m, e in failures.items()),
        "".join("".join(traceback.format_exception(e, limit=6)) for e in failures.values()),
    )  # fmt: skip
    case_dir = inside(out_dir, "scenarios", sc.name)
    shown: dict[str, pd.DataFrame] = {}
    for key, model in zip("ab", models):
        if model in frames:
            atomic_write_bytes(case_dir / f"{key}.parquet", _parquet_bytes(frames[model]))
            result.artifacts[key] = f"scenarios/{sc.name}/{key}.parquet"
            shown[model] = frames[model]
    for model, exc in failures.items():
        partial = getattr(exc, "partial", None)
        t_s = getattr(exc, "t_s", None)
        entry = {"t_s": float(t_s) if t_s is not None else None, "message": str(exc), "partial": ""}
        if isinstance(partial, pd.DataFrame) and len(partial):
            atomic_write_bytes(case_dir / f"partial-{model}.parquet", _parquet_bytes(partial))
            entry["partial"] = f"scenarios/{sc.name}/partial-{model}.parquet"
            shown[model] = partial
        result.failures[model] = entry
    if plots and shown:
        from comparisons.plots import failure_png

        failed = {m: (e["t_s"], e["message"]) for m, e in result.failures.items()}
        atomic_write_bytes(case_dir / "failure.png", failure_png(sc.name, shown, failed))
        result.artifacts["failure_plot"] = f"scenarios/{sc.name}/failure.png"
    result.comparisons_code = source_fingerprint(("comparisons", "scenarios"))
    return result
