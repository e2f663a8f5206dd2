"""The Basilisk model's run: the output-time loop over its simulation, failures and interrupts (docs/basilisk-model.md,
"Failures")."""

from __future__ import annotations

import time

import pandas as pd

from basilisk_model.build import BasiliskSimulation
from basilisk_model.outputs import frame, row, validate
from basilisk_model.plan import Plan
from scenarios.model_interface import ModelFailure, interrupt_cause


class BasiliskModelError(ModelFailure):
    """The Basilisk model failed or diverged; ``t_s`` (named in the message as ``at t = ... s``) and ``partial``
    (the trajectory of the output times before the failure, None when there is none) as in ModelFailure."""


def run(plan: Plan, *, progress: bool = False) -> pd.DataFrame:
    """Run the plan on its scenario's output grid and return a schema trajectory. A failure raises
    :class:`BasiliskModelError` (``t_s``, ``partial``); KeyboardInterrupt and SystemExit propagate unchanged, also
    when Basilisk's C++ layer reports them as another exception."""
    try:
        return _run(plan, progress)
    except BasiliskModelError:
        raise
    except Exception as exc:
        interrupt = interrupt_cause(exc)
        if interrupt is not None:  # an interrupt that Basilisk's C++ layer reported as another exception
            raise interrupt from None
        raise


def _run(plan: Plan, progress: bool) -> pd.DataFrame:
    scenario = plan.scenario
    t_wall = time.perf_counter()
    model = BasiliskSimulation(plan)
    times = scenario.times_s()
    out_ns = int(round(scenario.output.step_s * 1e9))
    rows: list[list[float]] = []
    extras: list[list[float]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(times), unit="out", desc=f"basilisk {scenario.name}", leave=False)
    try:
        for k, t in enumerate(times):
            if k:
                exact = plan.step_ns * plan.substeps == out_ns
                try:
                    model.run_to(k * plan.substeps * plan.step_ns if exact else k * out_ns)
                except Exception as exc:
                    if interrupt_cause(exc) is not None:
                        raise
                    t_fail = float(times[k - 1])
                    partial = frame(plan, rows, extras, time.perf_counter() - t_wall) if rows else None
                    raise BasiliskModelError(
                        f"basilisk model, scenario {scenario.name!r}: Basilisk failed ({exc}) after t = {t_fail:.3f} s",
                        t_fail,
                        partial,
                    ) from exc
            values, ex, reason = row(model, float(t))
            if reason:
                partial = frame(plan, rows, extras, time.perf_counter() - t_wall) if rows else None
                raise BasiliskModelError(
                    f"basilisk model, scenario {scenario.name!r}: {reason} at t = {float(t):.3f} s", float(t), partial
                )
            rows.append(values)
            extras.append(ex)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    df = frame(plan, rows, extras, time.perf_counter() - t_wall)
    validate(df, scenario)
    return df
