"""Their file as a schema trajectory of a scenario (``docs/models.md``, "Trajectories from other tools"): the
mapped columns in schema units, angles in the scenario's convention, checked against its output grid."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import (
    quote,
)
from comparisons.external.column_map import COMPUTED_COLUMNS, ColumnMap, ColumnMapError
from comparisons.external.tables import numbers, read_table
from scenarios import trajectory as schema
from scenarios.frames import CONVENTIONS, angles_from_dcm

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario


def _rot_stack(axis: int, angle: np.ndarray) -> np.ndarray:
    """Frame rotations about ``axis`` (``scenarios.frames.rot1/2/3``) for every angle, (n, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    j, k = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros((angle.size, 3, 3))
    R[:, axis, axis] = 1.0
    R[:, j, j] = c
    R[:, k, k] = c
    R[:, j, k] = s
    R[:, k, j] = -s
    return R


def dcm_stack(roll: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, convention: str) -> np.ndarray:
    """``C_BO`` of every sample, (n, 3, 3): ``scenarios.frames.dcm_body_from_orbital`` for arrays."""
    value = {"roll": np.asarray(roll, float), "yaw": np.asarray(yaw, float), "pitch": np.asarray(pitch, float)}
    C = np.broadcast_to(np.eye(3), (value["roll"].size, 3, 3))
    for name, axis in CONVENTIONS[convention]:
        C = _rot_stack(axis, value[name]) @ C
    return C


def convert_angles(
    roll: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, source: str, target: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The attitude given by angles of convention ``source`` as angles of ``target`` (pitch in (-pi, pi]: the caller
    unwraps it)."""
    if source == target:
        return roll, yaw, pitch
    return angles_from_dcm(dcm_stack(roll, yaw, pitch, source), target)


def read_external(path: Path, cmap: ColumnMap, scenario: Scenario) -> pd.DataFrame:
    """Their file as a schema trajectory of ``scenario`` (units converted, angles in the scenario's convention, attrs
    set), checked against its grid; every read bounded before it happens."""
    import pandas as pd

    path = Path(path)
    n_booms = len(scenario.booms)
    required = schema.required_columns(n_booms)
    missing = [c for c in required if c not in cmap.columns and c not in COMPUTED_COLUMNS]
    if missing:
        raise ColumnMapError(f"{cmap.path or 'column map'}: columns {missing} of the schema are not mapped")
    t_expected = scenario.times_s()
    mapped = [c for c in required if c in cmap.columns]
    wanted = list(dict.fromkeys(cmap.columns[c].column for c in mapped if cmap.columns[c].column is not None))
    try:
        raw = read_table(path, cmap, wanted, t_expected.size)
    except ColumnMapError:
        raise
    except InputError as exc:
        raise ColumnMapError(str(exc)) from None
    out: dict[str, np.ndarray] = {}
    for name in mapped:
        src = cmap.columns[name]
        if src.column is None:
            out[name] = np.full(len(raw), float(src.value))
        else:
            out[name] = numbers(raw, src.column, path) * src.factor
    t = out["t_s"]
    if t.shape != t_expected.shape:
        raise ColumnMapError(
            f"{path}: {t.size} rows, the scenario's output grid has {t_expected.size} times "
            f"(0 to {t_expected[-1]:g} s every {scenario.output.step_s:g} s): write the trajectory on that grid"
        )
    if not np.isfinite(t).all():
        k = int(np.argmax(~np.isfinite(t)))
        column = quote(cmap.columns["t_s"].column)
        raise ColumnMapError(f"{path}: row {k + 1}: the time (column {column}) is {t[k]}, not a time of the grid")
    tol = 1e-9 * max(1.0, float(t_expected[-1])) + 1e-6 * scenario.output.step_s
    off = ~(np.abs(t - t_expected) <= tol)
    if off.any():
        k = int(np.argmax(off))
        raise ColumnMapError(f"{path}: row {k + 1} is at t = {t[k]:.9g} s, the grid's time is {t_expected[k]:.9g} s")
    out["t_s"] = t_expected
    if "orbit_fraction" not in out:
        out["orbit_fraction"] = t_expected / scenario.orbit.kepler.period_s
    target = scenario.attitude.convention
    out["roll_rad"], out["yaw_rad"], out["pitch_rad"] = convert_angles(
        out["roll_rad"], out["yaw_rad"], out["pitch_rad"], cmap.convention(scenario), target
    )
    pitch = np.array(out["pitch_rad"], dtype=float)
    finite = np.isfinite(pitch)
    pitch[finite] = np.unwrap(pitch[finite])
    out["pitch_rad"] = pitch
    df = pd.DataFrame({c: out[c] for c in required})
    settings = {"source_file": str(path), "column_map": cmap.path, "angle_convention": cmap.convention(scenario)}
    df.attrs.update(schema.metadata(scenario, cmap.model, settings, 0.0))
    df.attrs["wall_time_s"] = math.nan
    schema.validate(df, scenario)
    return df
