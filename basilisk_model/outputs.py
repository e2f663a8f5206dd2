"""Trajectory rows of the Basilisk model from its simulation's state, the divergence test, and the trajectory frame.

Extra columns (prefix :data:`COLUMN_PREFIX`, ``bsk_``): ``bsk_cm_orbit_error_m``, the distance of the system CM
(from the model's own link kinematics) from the Kepler position; ``bsk_step_s``, the dynamics step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from basilisk_model.attitude import mrp_to_dcm
from basilisk_model.chain import tip_deflection
from basilisk_model.options import TABLE
from basilisk_model.plan import Plan
from scenarios import trajectory
from scenarios.frames import angles_from_dcm
from scenarios.schema import Scenario

if TYPE_CHECKING:
    from basilisk_model.build import BasiliskSimulation

#: the prefix of this model's extra trajectory columns (its ``ModelSpec.column_prefix``)
COLUMN_PREFIX = "bsk_"
EXTRA_COLUMNS = (f"{COLUMN_PREFIX}cm_orbit_error_m", f"{COLUMN_PREFIX}step_s")
#: a tip deflection beyond this fraction of the boom length counts as divergence
DEFLECTION_LIMIT_FRACTION = 0.5


def row(model: BasiliskSimulation, t: float) -> tuple[list[float], list[float], str]:
    """Schema columns (pitch wrapped), extras, and a divergence reason ("" when fine) of the current state."""
    sc_spec = model.plan.scenario
    r_B, sigma, omega = model.hub_state()
    C_BN = mrp_to_dcm(sigma)
    C_BO = C_BN @ model.orbit.dcm_orbital_from_inertial(t).T
    roll, yaw, pitch = angles_from_dcm(C_BO, sc_spec.attitude.convention)
    row = [t, t / model.orbit.period_s, float(roll), float(yaw), float(pitch), *omega]
    frames, c_B = model.configuration()
    tips = {c.index: tip_deflection(c, f[2]) for c, f in zip(model.plan.chains, frames)}
    reason = ""
    thetas = model.thetas()
    if not (np.all(np.isfinite(r_B)) and np.all(np.isfinite(sigma)) and np.all(np.isfinite(omega))) or not all(
        np.all(np.isfinite(th)) for th in thetas
    ):
        reason = "non-finite state (the solution diverged)"
    for i, b in enumerate(sc_spec.booms):
        v, w = tips.get(i, (0.0, 0.0))
        row += [float(b.length_start_m), v, w]
        if not reason and max(abs(v), abs(w)) > DEFLECTION_LIMIT_FRACTION * b.length_start_m:
            reason = (
                f"boom {i + 1} ({b.name}) tip deflection {max(abs(v), abs(w)):.4g} m exceeds "
                f"{DEFLECTION_LIMIT_FRACTION:.0%} of its length {b.length_start_m:.4g} m (the solution diverged)"
            )
    row += list(model.angular_momentum_N())
    r_C = r_B + C_BN.T @ c_B
    r_K, _ = model.orbit.state_N(t)
    extras = [float(np.linalg.norm(r_C - np.asarray(r_K))), model.plan.step_ns * 1e-9]
    return row, extras, reason


def frame(plan: Plan, rows: list[list[float]], extras: list[list[float]], wall_s: float) -> pd.DataFrame:
    """The rows (schema columns and extras) as a schema frame, pitch unwrapped, with the trajectory metadata."""
    cols = trajectory.row_columns(len(plan.scenario.booms))  # the order row() builds
    df = pd.DataFrame(np.array(rows, dtype=float).reshape(len(rows), len(cols)), columns=cols)
    if len(df):
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    ex = pd.DataFrame(
        np.array(extras, dtype=float).reshape(len(extras), len(EXTRA_COLUMNS)), columns=list(EXTRA_COLUMNS)
    )
    df = pd.concat([df, ex], axis=1)
    df.attrs.update(trajectory.metadata(plan.scenario, TABLE, plan.settings, wall_s))
    return df


def validate(df: pd.DataFrame, scenario: Scenario) -> None:
    """The schema check, the extras prefixed :data:`COLUMN_PREFIX`."""
    trajectory.validate(df, scenario, extra_prefix=COLUMN_PREFIX)
