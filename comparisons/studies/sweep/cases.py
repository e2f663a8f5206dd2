"""One case of a sweep (a parameter point and a model): its overrides and content hash, the run, its outcomes."""

from __future__ import annotations

import hashlib
import math
import os
import time
import uuid
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from comparisons.core import registry
from comparisons.core.motion import DEFAULT_EXCURSION_DEG, UNDETERMINED, classify
from comparisons.studies.sweep.spec import OUTCOMES, SweepSpec, case_overrides
from scenarios import load

#: bumped when the outcome columns change, so cached rows of an older definition are recomputed
OUTCOME_VERSION = "motion-1"


@dataclass(frozen=True)
class Case:
    model: str
    params: dict[str, Any]
    overrides: tuple[str, ...]  # base overrides + the case's parameters
    base: str
    threshold_deg: float
    key: str  # content hash


def make_case(spec: SweepSpec, model: str, values: tuple[Any, ...]) -> Case:
    from comparisons.cache import cache_key

    overrides = spec.base_overrides + case_overrides(spec.parameters, values)
    sc = load(spec.base, overrides)
    # a model that cannot be fingerprinted gets a key of its own each time: its stored cases are never reused
    identity = cache_key(model, sc) or f"unfingerprinted-{uuid.uuid4()}"
    key = hashlib.sha256(f"{identity}|{spec.threshold_deg}|{OUTCOME_VERSION}".encode()).hexdigest()[:20]
    return Case(model, dict(zip(spec.parameters, values)), overrides, spec.base, spec.threshold_deg, key)


def outcomes(df: pd.DataFrame, scenario: Any, threshold_deg: float = DEFAULT_EXCURSION_DEG) -> dict[str, Any]:
    """The sweep outcomes of one trajectory of ``scenario``: the motion class (``comparisons.core.motion.classify``:
    bounded libration or tumbling, its time and deciding test), the large-excursion time (first |roll| or |yaw| >
    threshold), peaks in degrees, the largest tip deflection over length and the final spin rate."""
    deg = 180.0 / math.pi
    roll, yaw = np.abs(df.roll_rad.to_numpy()) * deg, np.abs(df.yaw_rad.to_numpy()) * deg
    pitch = np.abs(df.pitch_rad.to_numpy()) * deg
    motion = classify(df, scenario, threshold_deg)
    period = float(df.t_s.iloc[-1] / df.orbit_fraction.iloc[-1]) if df.orbit_fraction.iloc[-1] > 0 else math.nan
    tip = 0.0
    i = 1
    while f"boom{i}_length_m" in df:
        L = df[f"boom{i}_length_m"].to_numpy()
        for d in "vw":
            tip = max(tip, float(np.max(np.abs(df[f"boom{i}_tip_{d}_m"].to_numpy()) / L)))
        i += 1
    t_tumble, t_exc = motion.tumbling_time_s, motion.large_excursion_time_s
    return {
        "max_roll_deg": float(roll.max()),
        "max_yaw_deg": float(yaw.max()),
        "max_pitch_deg": float(pitch.max()),
        "max_angle_deg": float(max(roll.max(), yaw.max())),
        "motion": motion.kind,
        "tumbling": motion.tumbling,
        "tumbling_s": t_tumble,
        "tumbling_orbits": t_tumble / period if math.isfinite(t_tumble) else math.inf,
        "tumbling_test": motion.test,
        "large_excursion": motion.large_excursion,
        "large_excursion_s": t_exc,
        "large_excursion_orbits": t_exc / period if math.isfinite(t_exc) else math.inf,
        "max_tip_over_length": tip,
        "final_spin_radps": float(df.omega_z_radps.iloc[-1]),
    }


def run_case(case: Case, shipped: dict[str, Any] | None = None) -> dict[str, Any]:
    """One task: never raises for a model failure; the row says what happened. ``shipped``: the client's
    runtime-registered models (``registry.runtime_specs()``), registered in a worker process that lacks them."""
    from comparisons.cache import simulator

    if shipped:
        registry.adopt(shipped)
    row: dict[str, Any] = {"case": case.key, "model": case.model, **{f"p:{k}": v for k, v in case.params.items()}}
    t0 = time.perf_counter()
    try:
        sc = load(case.base, case.overrides)
        df = simulator(case.model)(sc, registry.get(case.model).options(sc))
        row.update(outcomes(df, sc, case.threshold_deg))
        if row["motion"] == UNDETERMINED:  # a history without finite samples is no result (never "bounded")
            row.update(status="failed", reason=f"{row['tumbling_test']}: the model's trajectory is not finite")
        else:
            row.update(status="ok", reason="")
    except Exception as exc:  # a diverging solver or a bad combination is a result, not a crash
        row.update({k: math.nan for k in OUTCOMES})
        row.update(motion=None, tumbling=None, tumbling_test=None, large_excursion=None)
        row.update(status="failed", reason=f"{type(exc).__name__}: {exc}"[:500])
    row["run_time_s"] = time.perf_counter() - t0
    row["worker_pid"] = os.getpid()
    return row
