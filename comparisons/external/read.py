"""Their file as a schema trajectory of a scenario (``docs/external/column-maps.md``): the mapped columns in schema
units, the attitude converted from their representation to the scenario's angles and body rates, and every channel
resampled from their times onto the scenario's output grid, with the resampling error estimated per channel."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import export_row_limit, quote
from comparisons.external.column_map import ANGLE_COLUMNS, RATE_COLUMNS, ColumnMap, ColumnMapError, ScenarioMap
from scenarios import trajectory as schema
from scenarios.frames import angles_from_dcm

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario


def convert_angles(
    roll: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, source: str, target: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The attitude given by angles of convention ``source`` as angles of ``target`` (pitch in (-pi, pi]: the caller
    unwraps it)."""
    if source == target:
        return roll, yaw, pitch
    from comparisons.external.attitude import dcm_from_schema_angles

    return angles_from_dcm(dcm_from_schema_angles(roll, yaw, pitch, source), target)


def _unwrap(x: np.ndarray) -> np.ndarray:
    out = np.array(x, dtype=float)
    finite = np.isfinite(out)
    out[finite] = np.unwrap(out[finite])
    return out


def _their_times(smap: ScenarioMap, raw: np.ndarray, metadata: dict[str, Any], where: str) -> np.ndarray:
    """Their time column as scenario time: ``t * unit + offset_s``; for a file of absolute epochs (AEM: its times
    are seconds since its first epoch, which its metadata names), the map's ``time.epoch`` is scenario t = 0."""
    from comparisons.external.times import epochs_to_seconds, scenario_times, uniform_or_utc

    offset = smap.time.offset_s
    first = metadata.get("first_epoch")
    if smap.time.epoch is not None:
        if first is None:
            raise ColumnMapError(f"{where}: time.epoch is set, but the file's times are not epochs (no first epoch)")
        system = uniform_or_utc(str(metadata.get("time_system") or "UTC"))
        offset += float(epochs_to_seconds([first], smap.time.epoch, time_system=system, where=where)[0])
    return scenario_times(raw, unit_factor=smap.time.factor, offset_s=offset, where=where)


def _scenario_quantity(name: str, quantity: str, scenario: Scenario, t: np.ndarray) -> np.ndarray:
    if quantity == "orbit_fraction":
        return t / scenario.orbit.kepler.period_s
    boom = scenario.booms[int(name[4 : name.index("_")]) - 1]  # boom{i}_length_m (checked by the map)
    return np.asarray(boom.length_m_at(t), dtype=float) * np.ones_like(t)


def expected_frequencies_radps(scenario: Scenario, channels: list[str]) -> dict[str, float]:
    """The highest frequency each channel is expected to carry, from the problem statement alone, for the
    resampler's resolution check: the booms' tips their first clamped-free bending frequency at the shortest length
    the boom has (1.8751^2 sqrt(EI / rho A) / L^2, the stiffer plane; a tip body only lowers it), every other
    channel the orbital rate or the hub's initial spin, whichever is higher."""
    from scenarios.shapes import BETA1

    beta1_sq = BETA1**2
    slow = max(scenario.orbit.kepler.mean_motion_radps, float(np.linalg.norm(scenario.initial_omega_BN_B())))
    out: dict[str, float] = {}
    for c in channels:
        out[c] = slow
        if c.startswith("boom") and "_tip_" in c:
            b = scenario.booms[int(c[4 : c.index("_")]) - 1]
            if b.rigid:
                continue
            L = max(1e-3, min(b.length_start_m, b.length_final_m))
            EI = max(b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2)
            out[c] = max(slow, beta1_sq / L**2 * math.sqrt(EI / b.density_kgpm))
    return out


def read_external(path: Path, cmap: ColumnMap, scenario: Scenario) -> pd.DataFrame:
    """Their file as a schema trajectory of ``scenario`` (units converted, the attitude as the scenario's angles and
    body rates, resampled onto its output grid, attrs set); every read bounded before it happens."""
    import pandas as pd

    from comparisons.external.formats import read_table
    from comparisons.external.resample import GRID_SAMPLES, ON_GRID, resample

    path = Path(path)
    smap = cmap.for_scenario(scenario)
    t_grid = scenario.times_s()
    required = schema.required_columns(len(scenario.booms))
    roles = {smap.time.column: "t_s"}
    if smap.attitude is not None:
        roles.update(dict.fromkeys(smap.attitude.columns, "[attitude]"))
    if smap.rates is not None:
        roles.update(dict.fromkeys(smap.rates.columns, "[rates]"))
    for name, src in smap.columns.items():
        if src.column is not None:
            roles.setdefault(src.column, name)
    try:
        table = read_table(path, wanted=smap.their_columns(), max_rows=export_row_limit(t_grid.size),
                           delimiter=smap.delimiter, fmt=smap.fmt, n_grid=t_grid.size, roles=roles)  # fmt: skip
    except ColumnMapError:
        raise
    except InputError as exc:
        raise ColumnMapError(str(exc)) from None
    col = table.columns
    t = _their_times(smap, col[smap.time.column], table.metadata, str(path))
    if not np.isfinite(t).all():
        k = int(np.argmax(~np.isfinite(t)))
        raise ColumnMapError(f"{path}: row {k + 1}: the time (column {quote(smap.time.column)}) is {t[k]}, not a time")
    sampled: dict[str, np.ndarray] = {}  # channels at their times, to be resampled
    derivatives: dict[str, np.ndarray] = {}
    on_grid: dict[str, np.ndarray] = {}  # channels the map computes at the grid's times
    for name, src in smap.columns.items():
        if src.column is not None:
            sampled[name] = col[src.column] * src.factor
        elif src.value is not None:
            on_grid[name] = np.full(t_grid.size, float(src.value))
        else:
            on_grid[name] = _scenario_quantity(name, str(src.scenario), scenario, t_grid)
    convention = smap.convention(scenario)
    if smap.attitude is not None:
        from comparisons.external.attitude import to_schema

        rate_values = np.column_stack([col[c] for c in smap.rates.columns]) if smap.rates is not None else None
        att = to_schema(smap.attitude, np.column_stack([col[c] for c in smap.attitude.columns]), t, scenario,
                        smap.rates, rate_values, where=str(path))  # fmt: skip
        sampled.update(roll_rad=att.roll_rad, yaw_rad=att.yaw_rad, pitch_rad=att.pitch_rad)
        if att.omega_BN_B is not None:
            sampled.update(zip(RATE_COLUMNS, att.omega_BN_B.T, strict=True))
        if att.angle_rates_radps is not None:
            derivatives.update(zip(ANGLE_COLUMNS, att.angle_rates_radps.T, strict=True))
        convention = f"{smap.attitude.representation} ({smap.attitude.frame} frame)"
    else:
        r, y, p = convert_angles(sampled["roll_rad"], sampled["yaw_rad"], sampled["pitch_rad"], convention,
                                 scenario.attitude.convention)  # fmt: skip
        sampled.update(roll_rad=r, yaw_rad=y, pitch_rad=_unwrap(p))
    res = resample(t, sampled, t_grid, derivatives=derivatives, where=str(path),
                   expected_radps=expected_frequencies_radps(scenario, list(sampled)))  # fmt: skip
    out = {**res.values, **on_grid, "t_s": t_grid}
    if "orbit_fraction" not in out:
        out["orbit_fraction"] = t_grid / scenario.orbit.kepler.period_s
    # the schema wraps roll and yaw; pitch is unwrapped (its resampling runs on the unwrapped history)
    for c in ("roll_rad", "yaw_rad"):
        outside = np.abs(out[c]) > math.pi
        if outside.any():
            out[c] = np.where(outside, np.angle(np.exp(1j * out[c])), out[c])
    df = pd.DataFrame({c: out[c] for c in required})
    settings = {"source_file": str(path), "column_map": cmap.path, "angle_convention": convention}
    df.attrs.update(schema.metadata(scenario, cmap.model, settings, 0.0))
    df.attrs["wall_time_s"] = math.nan
    exact = (ON_GRID, GRID_SAMPLES)  # the export's own samples at the grid times: nothing interpolated
    resampled = {c: {"method": res.method[c], "error_estimate": res.error_estimate[c]}
                 for c in res.values if res.method[c] not in exact}  # fmt: skip
    if resampled:
        df.attrs["resampling"] = resampled
    schema.validate(df, scenario)
    return df
