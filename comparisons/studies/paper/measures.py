"""What the paper's claims measure on one model's stored runs: peaks, differences, times of excursions and tumbling,
frequency ratios, trends.

Each measure is written for the trajectories it reads and made into a claim's measure by :func:`measure`: the claim
names the scenarios, and the measure of a model's runs is None when the model has no run of one of them (the claim
is then not decidable for that model).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from comparisons.core.motion import DEFAULT_EXCURSION_DEG, MotionClass, classify, excursion_time
from comparisons.studies.paper.runs import SCENARIO_ATTR, Runs, library_scenario
from scenarios import ScenarioError

DEG = 180.0 / math.pi

#: a claim's measure: one model's runs -> the measured value, or None when a scenario it reads has no run
Measure = Callable[[Runs], float | None]


def measure(fn: Callable[..., float | None] | None = None, *, scenarios: int = 1, with_name: bool = False) -> Any:
    """Make ``fn(df, *args)`` of a scenario's trajectory into the factory of a claim's measure, ``fn(NAME, *args)``
    (``scenarios=2``: ``fn(df_a, df_b, *args)`` into ``fn(A, B, *args)``). The measure is None when a named scenario
    has no run; ``with_name``: ``fn`` also gets the first scenario's name as ``scenario_name`` (to find the scenario
    itself)."""

    def decorate(f: Callable[..., float | None]) -> Callable[..., Measure]:
        @functools.wraps(f)
        def factory(*args: Any, **kwargs: Any) -> Measure:
            names, rest = args[:scenarios], args[scenarios:]
            extra = {"scenario_name": names[0]} if with_name else {}

            def of(runs: Runs) -> float | None:
                if any(name not in runs for name in names):
                    return None
                return f(*(runs[name] for name in names), *rest, **kwargs, **extra)

            return of

        return factory

    return decorate if fn is None else decorate(fn)


def motion(df: pd.DataFrame, scenario_name: str, threshold_deg: float = DEFAULT_EXCURSION_DEG) -> MotionClass | None:
    """The motion class (``comparisons.core.motion``) of a stored run of a library scenario (or of the variant a study
    ran, kept in ``df.attrs[SCENARIO_ATTR]``); None when the scenario is not in the library."""
    sc = df.attrs.get(SCENARIO_ATTR)
    if sc is None:
        try:
            sc = library_scenario(scenario_name)
        except ScenarioError:
            return None
    return classify(df, sc, threshold_deg)


def _orbits_at(df: pd.DataFrame, t: float) -> float:
    """The orbit fraction of the first output time at or after ``t``; inf for never."""
    return math.inf if math.isinf(t) else float(df.orbit_fraction.to_numpy()[np.searchsorted(df.t_s, t)])


@measure
def peak_deg(df: pd.DataFrame, channel: str, until_orbit: float | None = None) -> float:
    """Peak |channel| [deg] (up to the orbit fraction ``until_orbit``)."""
    sel = df if until_orbit is None else df[df.orbit_fraction <= until_orbit]
    return float(np.abs(sel[channel]).max() * DEG)


@measure
def excursion_orbits(df: pd.DataFrame, threshold_deg: float = DEFAULT_EXCURSION_DEG) -> float:
    """Orbit fraction of the first large excursion (|roll| or |yaw| above the threshold); inf if never."""
    return _orbits_at(df, excursion_time(df.t_s, {"roll_rad": df.roll_rad, "yaw_rad": df.yaw_rad}, threshold_deg))


@measure(with_name=True)
def tumbling_orbits(df: pd.DataFrame, *, scenario_name: str) -> float | None:
    """Orbit fraction at which the hub leaves its potential well (``comparisons.core.motion``); inf when the motion is
    a bounded libration over the run."""
    m = motion(df, scenario_name)
    return None if m is None else _orbits_at(df, m.tumbling_time_s)


@measure
def coupled_peak_deg(df: pd.DataFrame) -> float:
    """The smaller of the peaks of |yaw| and |pitch| [deg]: how large both undisturbed angles of a roll impulse get."""
    return float(min(np.abs(df.yaw_rad).max(), np.abs(df.pitch_rad).max()) * DEG)


@measure
def coupling_ratio(df: pd.DataFrame) -> float | None:
    """The larger of the peaks of |yaw| and |pitch| over the peak of |roll| [-]: the share of a roll impulse's
    amplitude that the coupling passes on."""
    roll = float(np.abs(df.roll_rad).max())
    other = float(max(np.abs(df.yaw_rad).max(), np.abs(df.pitch_rad).max()))
    return other / roll if roll > 0.0 else None


@measure(scenarios=2)
def max_diff_deg(a: pd.DataFrame, b: pd.DataFrame, channel: str) -> float:
    """Largest |channel of A - channel of B| [deg] of two scenarios on the same grid."""
    return float(np.abs(a[channel] - b[channel]).max() * DEG)


def decreasing(measures: list[Measure]) -> Measure:
    """1.0 if the measured times (inf when never) are all finite and strictly decrease along the list (growing
    disturbance), else 0.0; None when one of them has no run."""

    def of(runs: Runs) -> float | None:
        values = [m(runs) for m in measures]
        if any(v is None for v in values):
            return None
        finite = [v for v in values if math.isfinite(v)]
        return 1.0 if len(finite) == len(values) and all(x > y for x, y in zip(values, values[1:])) else 0.0

    return of


@measure
def first_reversal_orbits(df: pd.DataFrame) -> float:
    """Orbit fraction of the first sign change of the pitch rate (the 'early reversal')."""
    rate = np.gradient(df.pitch_rad.to_numpy(), df.t_s.to_numpy())
    change = np.nonzero(np.sign(rate[1:]) != np.sign(rate[:-1]))[0]
    return float(df.orbit_fraction.iloc[change[0] + 1]) if change.size else math.inf


@measure
def tip_ratio_after(df: pd.DataFrame, after_orbit: float) -> float:
    """Largest |tip deflection| / deployed length over all booms after the given orbit fraction, in %."""
    sel = df[df.orbit_fraction >= after_orbit]
    worst = 0.0
    i = 1
    while f"boom{i}_length_m" in sel:
        for d in "vw":
            worst = max(worst, float((np.abs(sel[f"boom{i}_tip_{d}_m"]) / sel[f"boom{i}_length_m"]).max()))
        i += 1
    return 100.0 * worst


@measure
def rate_change_after_deployment(df: pd.DataFrame, deploy_end_s: float) -> float | None:
    """Spread of the spin rate omega_z after the last deployment stop, in % of the initial spin rate (the scale
    of the paper's plot, on which a constant rate is judged)."""
    w = df.omega_z_radps[df.t_s > deploy_end_s + 60.0]
    return float(100.0 * (w.max() - w.min()) / abs(df.omega_z_radps.iloc[0])) if len(w) else None


@measure(scenarios=2)
def tip_frequency_ratio(a: pd.DataFrame, b: pd.DataFrame) -> float | None:
    """Dominant tip-vibration frequency of scenario B over that of scenario A."""
    from comparisons.core.metrics import dominant_frequency

    wa, _ = dominant_frequency(a.t_s.to_numpy(), a.boom1_tip_v_m.to_numpy())
    wb, _ = dominant_frequency(b.t_s.to_numpy(), b.boom1_tip_v_m.to_numpy())
    return float(wb / wa) if math.isfinite(wa) and math.isfinite(wb) else None


@measure
def excursion_minutes(df: pd.DataFrame, threshold_deg: float = DEFAULT_EXCURSION_DEG) -> float:
    """Minutes to the first large excursion (|roll| or |yaw| above the threshold); inf if never."""
    return excursion_time(df.t_s, {"roll_rad": df.roll_rad, "yaw_rad": df.yaw_rad}, threshold_deg) / 60.0


@measure(with_name=True)
def tumbling_minutes(df: pd.DataFrame, *, scenario_name: str) -> float | None:
    """Minutes to tumbling (for a spinner: its spin axis turned past 90 deg from the orbit normal); inf when
    bounded over the run."""
    m = motion(df, scenario_name)
    return None if m is None else m.tumbling_time_s / 60.0
