"""Trajectory rows in the shared schema (scenarios/trajectory.py) from a model state, and the trajectory frame.

Extra columns (prefix :data:`COLUMN_PREFIX`, ``exu_``):

* ``exu_boom{i}_node{k}_{x,y,z}_m``: node k (0 = attachment node, outward) of boom i, position relative to the
  hub CM O_0 in hub axes; NaN for nodes not yet created (deployment adds nodes). Rigid booms report their root
  and tip. Together with the attitude angles this draws the spacecraft in the orbital frame.
* ``exu_boom{i}_n_elements``: elements of boom i at that time.
* ``exu_cm_offset_m``: distance of the system CM from the Keplerian orbit point (orbit-attitude coupling
  neglected, so this should stay small).
* ``exu_hub_torque_{x,y,z}_Nm``: a driven hub's drive torque (``exudyn_model/drive.py``).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from exudyn_model.hub import MassProperties, deployment_at, hub_mass_properties
from exudyn_model.kinematics import cross
from exudyn_model.momentum import momentum
from exudyn_model.options import TABLE
from exudyn_model.system import ModelState
from scenarios import trajectory
from scenarios.frames import angles_from_dcm
from scenarios.schema import Scenario

#: the prefix of this model's extra trajectory columns (its ``ModelSpec.column_prefix``)
COLUMN_PREFIX = "exu_"


@lru_cache(maxsize=1024)
def _node_columns(boom: int, node: int) -> tuple[str, str, str]:
    """The column names of node ``node`` of boom ``boom`` (1-based), built once instead of in every row."""
    return tuple(f"{COLUMN_PREFIX}boom{boom}_node{node}_{c}_m" for c in "xyz")  # type: ignore[return-value]


def state_row(scenario: Scenario, state: ModelState, mass_properties: MassProperties | None = None) -> dict[str, float]:
    """The output row of ``state``; ``mass_properties``: the hub body's at ``state.t`` when the caller holds them
    (they depend on the boom lengths only), else computed here."""
    t = state.t
    hub = state.hub
    kep = scenario.orbit.kepler
    C_BN = hub.C_NB.T
    C_BO = C_BN @ kep.dcm_orbital_from_inertial(t).T
    roll, yaw, pitch = angles_from_dcm(C_BO, scenario.attitude.convention)  # the scenario's convention
    w_B = C_BN @ hub.omega_BN_N
    dep = deployment_at(scenario, t)
    mp = hub_mass_properties(scenario, dep) if mass_properties is None else mass_properties
    M, S, P, H = momentum(scenario, state, mp, dep)
    r_cm = S / M
    H_cm = H - cross(r_cm, P)  # sum (r - r_cm) x m (v - v_cm) = H_O - r_cm x P
    row: dict[str, float] = {
        "t_s": t,
        "orbit_fraction": t / kep.period_s,
        "roll_rad": float(roll),
        "yaw_rad": float(yaw),
        "pitch_rad": float(pitch),
        "omega_x_radps": w_B[0],
        "omega_y_radps": w_B[1],
        "omega_z_radps": w_B[2],
        "H_x_Nms": H_cm[0],
        "H_y_Nms": H_cm[1],
        "H_z_Nms": H_cm[2],
    }
    meshes = {m.index: m for m in state.meshes}
    for i, b in enumerate(scenario.booms):
        L = float(b.length_m_at(t))
        axes = b.axes_B
        a = np.array(b.attach_m)
        if i in meshes:
            nodes_B = (meshes[i].q[:, :3] - hub.r_BN_N) @ hub.C_NB  # rows: C_BN (r - r_hub)
            n_el = meshes[i].n_elements
        else:
            nodes_B = np.vstack((a, a + L * axes[0]))
            n_el = 0
        rel = nodes_B[-1] - a
        row[f"boom{i + 1}_length_m"] = L
        row[f"boom{i + 1}_tip_v_m"] = float(rel @ axes[1])
        row[f"boom{i + 1}_tip_w_m"] = float(rel @ axes[2])
        row[f"{COLUMN_PREFIX}boom{i + 1}_n_elements"] = float(n_el)
        for k, p in enumerate(nodes_B.tolist()):
            kx, ky, kz = _node_columns(i + 1, k)
            row[kx], row[ky], row[kz] = p
    row[f"{COLUMN_PREFIX}cm_offset_m"] = float(np.linalg.norm(r_cm))
    return row


class OutputRows:
    """A run's output rows, held as blocks of rows with the same columns (one block per compiled pass of
    ``exudyn_model/rows.py``); a block's columns are those of :func:`state_row` in its order, so the frame is the one
    ``pandas.DataFrame`` makes of the rows as dicts (later blocks' new node columns appended, NaN before)."""

    def __init__(self) -> None:
        self._blocks: list[tuple[tuple[str, ...], NDArray[np.float64]]] = []
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def append_block(self, columns: tuple[str, ...], values: NDArray[np.float64]) -> None:
        """Rows ``values`` (n, len(columns)) in time order after the rows held (n = 0: nothing)."""
        if values.shape[0] == 0:
            return
        if values.shape[1] != len(columns):
            raise ValueError(f"internal: {values.shape[1]} values per row for {len(columns)} columns")
        self._blocks.append((columns, values))
        self._n += values.shape[0]

    def frame(self) -> pd.DataFrame:
        """All rows as one frame (columns in order of first appearance)."""
        if not self._blocks:
            return pd.DataFrame()
        frames = [pd.DataFrame(v, columns=list(c)) for c, v in self._blocks]
        return frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True, sort=False)


def trajectory_frame(
    scenario: Scenario,
    rows: list[dict[str, float]] | OutputRows,
    settings: Mapping[str, Any],
    wall_time_s: float,
) -> pd.DataFrame:
    """The rows as a schema frame (pitch unwrapped) with the trajectory metadata: a whole run, or the partial one
    of a failure."""
    df = rows.frame() if isinstance(rows, OutputRows) else pd.DataFrame(rows)
    df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    df.attrs.update(trajectory.metadata(scenario, TABLE, settings, wall_time_s))
    return df


def validate(df: pd.DataFrame, scenario: Scenario) -> None:
    """The schema check of a whole run, the extra columns prefixed :data:`COLUMN_PREFIX`."""
    trajectory.validate(df, scenario, extra_prefix=COLUMN_PREFIX)
