"""Alignment of two trajectories: same scenario, same grid, comparable channels, a common window."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from comparisons.core.motion import excursion_time
from scenarios import trajectory as schema

if TYPE_CHECKING:
    from scenarios.schema import Scenario

ANGLE_CHANNELS = ("roll_rad", "yaw_rad", "pitch_rad")


class AlignmentError(ValueError):
    """The two trajectories cannot be compared (different scenario, grid or booms)."""


def compared_channels(n_booms: int) -> list[str]:
    """Schema channels the comparisons measure (time columns excluded)."""
    cols = [*ANGLE_CHANNELS, "omega_x_radps", "omega_y_radps", "omega_z_radps"]
    for i in range(1, n_booms + 1):
        cols += schema.boom_columns(i)
    return cols + ["H_x_Nms", "H_y_Nms", "H_z_Nms"]


def wrap_angle(x: np.ndarray) -> np.ndarray:
    """Map to (-pi, pi]: angle differences are compared modulo 2 pi."""
    return np.pi - np.mod(np.pi - x, 2.0 * np.pi)


def large_excursion_time(df: pd.DataFrame, threshold_rad: float, channels: tuple[str, ...]) -> float | None:
    """First output time at which any of the given angles exceeds the threshold in magnitude (a *large
    excursion*, not an instability: ``comparisons.core.motion`` tells libration from tumbling), else None."""
    t = excursion_time(df.t_s.to_numpy(), {c: df[c].to_numpy() for c in channels}, float(np.degrees(threshold_rad)))
    return None if not np.isfinite(t) else float(t)


@dataclass
class Aligned:
    """Two trajectories on one grid, their differences (b - a) and the comparison window."""

    t_s: np.ndarray
    a: pd.DataFrame
    b: pd.DataFrame
    errors: pd.DataFrame  # t_s plus b - a per compared channel (angles wrapped)
    channels: list[str]
    excursion_a_s: float | None  # first large excursion of each model (None: none)
    excursion_b_s: float | None
    window_end_s: float  # last time compared (the earlier large excursion, or the end)

    @property
    def window(self) -> np.ndarray:
        return self.t_s <= self.window_end_s + 1e-9

    @property
    def model_a(self) -> str:
        a, b = str(self.a.attrs.get("model", "a")), str(self.b.attrs.get("model", "b"))
        return f"{a}:A" if a == b else a

    @property
    def model_b(self) -> str:
        a, b = str(self.a.attrs.get("model", "a")), str(self.b.attrs.get("model", "b"))
        return f"{b}:B" if a == b else b


def check_of_scenario(df: pd.DataFrame, scenario: Scenario, what: str) -> None:
    """Refuse (AlignmentError naming the mismatch) a trajectory that is not of ``scenario``: another scenario name,
    another physical problem, another boom count or another output grid (duration, step, samples). Model options,
    criteria and texts may differ: a trajectory is judged by the scenario given, of the same problem."""
    name = df.attrs.get("scenario")
    if name != scenario.name:
        raise AlignmentError(f"{what} is a trajectory of scenario {name!r}, not of {scenario.name!r}")
    recorded = (df.attrs.get("xval_identity") or {}).get("scenario")
    problem = df.attrs.get("problem_hash")
    if problem and problem != scenario.problem_hash:
        from comparisons.core.identity import scenario_changes, scenario_identity

        changes = scenario_changes(recorded, scenario_identity(scenario)) if isinstance(recorded, dict) else []
        raise AlignmentError(
            f"{what} is of another problem than {scenario.name!r} as given"
            + (f": {'; '.join(changes)}" if changes else " (problem hash differs)")
            + " (name the scenario it ran with --scenario and --set)"
        )
    n_file, n_scenario = df.attrs.get("n_booms", schema.count_booms(df)), len(scenario.booms)
    if n_file != n_scenario:
        raise AlignmentError(f"{what} has {n_file} booms, the scenario {n_scenario}")
    t, grid = df["t_s"].to_numpy(dtype=float), scenario.times_s()
    if t.shape != grid.shape or not np.allclose(t, grid, rtol=0.0, atol=1e-9 * max(1.0, float(grid[-1]))):
        span = f"{t.size} samples to {t[-1]:g} s" if t.size else "no samples"
        raise AlignmentError(
            f"{what}: {span}, the scenario's output grid {grid.size} samples to {grid[-1]:g} s every "
            f"{scenario.output.step_s:g} s: it is not a run of this scenario's duration and grid"
        )


def align(a: pd.DataFrame, b: pd.DataFrame, threshold_rad: float, channels: tuple[str, ...]) -> Aligned:
    """Check that a and b describe the same scenario on the same grid and build their differences.

    Raises :class:`AlignmentError` on a different scenario, boom count or output grid: comparing on
    different grids (or interpolating solver steps) would hide exactly the errors we look for.
    """
    sa, sb = a.attrs.get("scenario"), b.attrs.get("scenario")
    if sa != sb:
        raise AlignmentError(f"trajectories are of different scenarios: {sa!r} and {sb!r}")
    ha, hb = a.attrs.get("problem_hash"), b.attrs.get("problem_hash")
    if ha and hb and ha != hb:
        raise AlignmentError(
            f"scenario {sa!r}: the physical problem differs between the runs (hash {ha[:12]} vs {hb[:12]}); "
            "only model options may differ"
        )
    na, nb = a.attrs.get("n_booms", schema.count_booms(a)), b.attrs.get("n_booms", schema.count_booms(b))
    if na != nb:
        raise AlignmentError(f"trajectories have {na} and {nb} booms")
    ta, tb = a.t_s.to_numpy(), b.t_s.to_numpy()
    if ta.shape != tb.shape:
        raise AlignmentError(f"output grids differ in length: {ta.size} vs {tb.size} samples")
    for t, name in ((ta, "first"), (tb, "second")):
        if t.size and not np.isfinite(t).all():
            k = int(np.argmax(~np.isfinite(t)))
            raise AlignmentError(f"the {name} trajectory's time t_s is {t[k]} at sample {k}: not a time of the grid")
    scale = max(1.0, float(np.abs(ta).max())) if ta.size else 1.0
    close = np.abs(ta - tb) <= 1e-9 * scale
    if not close.all():
        k = int(np.argmax(~close))
        raise AlignmentError(f"output grids differ at sample {k}: t = {ta[k]} s vs {tb[k]} s")
    cols = compared_channels(int(na))
    for df, name in ((a, "first"), (b, "second")):
        missing = [c for c in cols if c not in df.columns]
        if missing:
            raise AlignmentError(f"{name} trajectory lacks {missing}")
    err = {"t_s": ta}
    for c in cols:
        d = b[c].to_numpy() - a[c].to_numpy()
        err[c] = wrap_angle(d) if c in ANGLE_CHANNELS else d
    # the window ends at the earlier large excursion: past it the motion is sensitive to every detail (near a
    # separatrix small differences grow without bound), so a history distance there says little
    exc_a = large_excursion_time(a, threshold_rad, channels)
    exc_b = large_excursion_time(b, threshold_rad, channels)
    times = [x for x in (exc_a, exc_b) if x is not None]
    end = min(times) if times else float(ta[-1])
    errors = pd.DataFrame(err)
    errors.attrs.update({"scenario": sa, "model_a": a.attrs.get("model"), "model_b": b.attrs.get("model")})
    return Aligned(ta, a, b, errors, cols, exc_a, exc_b, end)
