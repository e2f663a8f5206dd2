"""Rerun recordings (``.rrd``) of a scenario: every model's time series, a pair's errors and the 3D spacecraft.

One recording per scenario, written atomically by :func:`write_recording`; its contents are described in
``docs/recording.md``. Open one with ``rerun FILE.rrd``. ``rerun-sdk`` is an optional, heavy dependency
(extra ``report``), so it is imported inside the functions only.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import zlib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from scenarios.atomic import atomic_path
from scenarios.frames import dcm_body_from_orbital
from scenarios.shapes import first_mode_shape
from scenarios.trajectory import column_unit, required_columns

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario

#: the one timeline of a recording: simulation time, a duration in seconds
TIMELINE = "sim_time"
#: at most this many 3D geometry frames per model (evenly spaced output samples, first and last included)
MAX_GEOMETRY_FRAMES = 500
#: entity of the errors (model B - model A)
ERROR_ENTITY = "error"

# drawing extras: ref_boom{i}_shape{j}_{x|y|z}_m and exu_boom{i}_node{k}_{x|y|z}_m (hub axes, from the hub CM)
_POINT_COLUMN = re.compile(r"^[a-z]+_boom(\d+)_(?:shape|node)(\d+)_([xyz])_m$")

# tab10; each channel of a panel gets its own hue, the model changes brightness and width (see _series_style)
_PALETTE = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
]
_MODEL_COLORS = [(86, 156, 255), (255, 150, 40), (120, 220, 120), (230, 90, 230)]

# panels of the blueprint: (title, channel templates); {i} is expanded over the booms
_PANELS: list[tuple[str, list[str]]] = [
    ("Attitude: roll, yaw, pitch [rad]", ["roll_rad", "yaw_rad", "pitch_rad"]),
    ("Tip deflections [m]", ["boom{i}_tip_v_m", "boom{i}_tip_w_m"]),
    ("Angular velocity, hub axes [rad/s]", ["omega_x_radps", "omega_y_radps", "omega_z_radps"]),
    ("Angular momentum, inertial [N m s]", ["H_x_Nms", "H_y_Nms", "H_z_Nms"]),
    ("Deployed lengths [m]", ["boom{i}_length_m"]),
]


# --------------------------------------------------------------------------- public API
def write_recording(
    path: str | os.PathLike[str],
    scenario: Scenario,
    trajectories: Mapping[str, pd.DataFrame],
    errors: pd.DataFrame | None = None,
    *,
    application_id: str = "xval",
    recording_id: str | None = None,
    max_geometry_frames: int = MAX_GEOMETRY_FRAMES,
) -> Path:
    """Write one ``.rrd`` recording of ``scenario`` with every trajectory (keyed by model name) and ``errors``.

    ``errors`` has a ``t_s`` column and columns named like schema channels holding (model B - model A).
    The file appears atomically: the recording is streamed into a temporary file in the same folder and
    renamed onto ``path`` only once complete, so a crash or Ctrl-C never leaves a half-written ``.rrd``
    (the temporary file is removed on any exception). Returns the path written.
    """
    import rerun as rr

    path = Path(path)
    if not trajectories:
        raise ValueError("write_recording needs at least one trajectory")
    for model, df in trajectories.items():
        _check_frame(f"trajectories[{model!r}]", df, required_columns(len(scenario.booms)))
        if not model or "/" in model or model in (ERROR_ENTITY, "orbital", "scenario"):
            raise ValueError(f"model name {model!r} is not usable as an entity path part")
    if errors is not None:
        _check_frame("errors", errors, ["t_s"])
    if max_geometry_frames < 2:
        raise ValueError("max_geometry_frames must be at least 2")

    rec = rr.RecordingStream(application_id, recording_id=recording_id)
    with atomic_path(path) as tmp:  # a crash, Ctrl-C or SIGTERM never leaves a half-written .rrd
        try:
            # only sim_time: data sent with log() must not get the automatic log_time / log_tick timelines
            rec.set_log_time_enabled(False)
            rec.set_log_tick_enabled(False)
            rec.save(tmp, default_blueprint=_blueprint(scenario, trajectories, errors))
            rec.send_recording_name(scenario.name)
            _log_scenario(rec, scenario, trajectories)
            _log_orbital_frame(rec, scenario, trajectories)
            for k, (model, df) in enumerate(trajectories.items()):
                _log_series(rec, model, df, scenario, first=k == 0)
                _log_geometry(rec, model, df, scenario, _MODEL_COLORS[k % len(_MODEL_COLORS)], max_geometry_frames)
            if errors is not None:
                _log_errors(rec, errors, scenario, list(trajectories))
            rec.flush()
        except BaseException:
            with contextlib.suppress(Exception):  # the original error is the one to report
                rec.disconnect()
            raise
        rec.disconnect()  # closes the file sink: writes the RRD footer
    return path


def geometry_frame_indices(n_samples: int, max_frames: int = MAX_GEOMETRY_FRAMES) -> NDArray[np.int64]:
    """Rows of a trajectory drawn in 3D: all of them, or ``max_frames`` evenly spaced ones (first and last kept)."""
    if n_samples <= max_frames:
        return np.arange(n_samples, dtype=np.int64)
    return np.unique(np.round(np.linspace(0, n_samples - 1, max_frames)).astype(np.int64))


def series_name(model: str, channel: str) -> str:
    """Legend name of a series: ``"<model> <channel> [<unit>]"``, e.g. ``"reference roll_rad [rad]"``."""
    unit = column_unit(channel) or _unit_from_suffix(channel)
    return f"{model} {channel} [{unit}]" if unit else f"{model} {channel}"


def boom_points_B(df: pd.DataFrame, scenario: Scenario, i: int, rows: Sequence[int]) -> list[NDArray[np.float64]]:
    """Deformed line of boom ``i`` (1-based) at ``rows``: one (n, 3) array per row, hub axes, from the hub CM.

    Uses the model's drawing extras (``*_boom{i}_shape{j}_*_m`` or ``*_boom{i}_node{k}_*_m``, NaN points
    dropped) when present, else the undeformed line of length ``boom{i}_length_m`` plus the tip deflection
    distributed with the first cantilever mode shape (``scenarios.shapes.first_mode_shape``).
    """
    cols: dict[int, dict[str, str]] = {}
    for c in df.columns:
        m = _POINT_COLUMN.match(str(c))
        if m and int(m.group(1)) == i:
            cols.setdefault(int(m.group(2)), {})[m.group(3)] = str(c)
    points = sorted(j for j, xyz in cols.items() if len(xyz) == 3)
    rows = np.asarray(rows, dtype=np.int64)
    if points:
        P = np.stack(
            [df[[cols[j]["x"], cols[j]["y"], cols[j]["z"]]].to_numpy(dtype=float)[rows] for j in points], axis=1
        )  # (rows, points, 3)
        return [p[np.all(np.isfinite(p), axis=1)] for p in P]
    boom = scenario.booms[i - 1]
    ex, ey, ez = boom.axes_B
    xi = np.linspace(0.0, 1.0, 9)
    f, _ = first_mode_shape(xi)
    L = df[f"boom{i}_length_m"].to_numpy(dtype=float)[rows]
    v = df[f"boom{i}_tip_v_m"].to_numpy(dtype=float)[rows]
    w = df[f"boom{i}_tip_w_m"].to_numpy(dtype=float)[rows]
    P = (
        np.asarray(boom.attach_m)
        + (L[:, None] * xi)[..., None] * ex
        + (v[:, None] * f)[..., None] * ey
        + (w[:, None] * f)[..., None] * ez
    )
    return list(P)


def read_recording_columns(path: str | os.PathLike[str]) -> dict[str, pd.DataFrame]:
    """Temporal data of a recording per entity path: a frame with ``t_s`` and one column per component.

    Reads with rerun's own reader (``rerun.chunk.RrdReader``), so what comes back is what a viewer loads.
    Scalars come back as float64 (a ``Scalars`` component is float64); list-valued components stay lists.
    """
    import pandas as pd
    import pyarrow as pa
    from rerun.chunk import RrdReader

    parts: dict[str, list[pd.DataFrame]] = {}
    for chunk in RrdReader(str(path)).store().stream().to_chunks():
        if chunk.is_static or TIMELINE not in chunk.timeline_names:
            continue
        batch = chunk.to_record_batch()
        data: dict[str, Any] = {"t_s": batch.column(TIMELINE).cast(pa.int64()).to_numpy() / 1e9}  # ns -> s
        for name in batch.schema.names:
            if name in (TIMELINE, "rerun.controls.RowId"):
                continue
            col = batch.column(name)
            if pa.types.is_list(col.type) and pa.types.is_floating(col.type.value_type):
                # one scalar per row (Scalars): flatten; otherwise keep the per-row lists
                lengths = pa.compute.list_value_length(col).to_numpy(zero_copy_only=False)
                if np.all(lengths == 1):
                    data[name] = col.flatten().to_numpy(zero_copy_only=False)
                    continue
            data[name] = col.to_pylist()
        parts.setdefault(chunk.entity_path, []).append(pd.DataFrame(data))
    return {
        e: pd.concat(frames, ignore_index=True).sort_values("t_s", kind="stable").reset_index(drop=True)
        for e, frames in parts.items()
    }


def read_recording_static(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Static data of a recording per entity path: component name -> list of values (rows concatenated)."""
    from rerun.chunk import RrdReader

    out: dict[str, dict[str, Any]] = {}
    for chunk in RrdReader(str(path)).store().stream().to_chunks():
        if not chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if name != "rerun.controls.RowId":
                out.setdefault(chunk.entity_path, {}).setdefault(name, []).extend(batch.column(name).to_pylist())
    return out


# --------------------------------------------------------------------------- logging
def _send_columns(rec: Any, entity: str, **kw: Any) -> None:
    # strict: bad data raises (and so removes the temporary file) instead of a warning and a silent gap
    rec.send_columns(entity, strict=True, **kw)


def _log_series(rec: Any, model: str, df: pd.DataFrame, scenario: Scenario, first: bool) -> None:
    """Every numeric channel (schema columns and non-drawing extras) as one Scalars entity, in one column send."""
    import rerun as rr

    times = rr.TimeColumn(TIMELINE, duration=df["t_s"].to_numpy(dtype=float))
    for channel in _series_channels(df):
        _send_columns(
            rec, f"/{model}/{channel}", indexes=[times], columns=rr.Scalars.columns(scalars=df[channel].to_numpy(float))
        )
        color, width = _series_style(channel, scenario, first=first)
        rec.log(
            f"/{model}/{channel}",
            rr.SeriesLines(names=series_name(model, channel), colors=[color], widths=[width]),
            static=True,
            strict=True,
        )


def _log_errors(rec: Any, errors: pd.DataFrame, scenario: Scenario, models: list[str]) -> None:
    import rerun as rr

    times = rr.TimeColumn(TIMELINE, duration=errors["t_s"].to_numpy(dtype=float))
    label = f"{ERROR_ENTITY} ({models[-1]} - {models[0]})" if len(models) >= 2 else ERROR_ENTITY
    for channel in _series_channels(errors):
        _send_columns(
            rec,
            f"/{ERROR_ENTITY}/{channel}",
            indexes=[times],
            columns=rr.Scalars.columns(scalars=errors[channel].to_numpy(float)),
        )
        color, _ = _series_style(channel, scenario, first=True)
        rec.log(
            f"/{ERROR_ENTITY}/{channel}",
            rr.SeriesLines(names=series_name(label, channel), colors=[color], widths=[1.5]),
            static=True,
            strict=True,
        )


def _log_geometry(
    rec: Any, model: str, df: pd.DataFrame, scenario: Scenario, color: tuple[int, int, int], max_frames: int
) -> None:
    """Hub box, hub axes and deformed booms of one model in the orbital frame O centred at the system CM.

    ``/<model>/hub`` carries the hub pose (rotation ``C_BO.T``: hub axes -> O, translation: the hub CM
    relative to the system CM); its children are drawn in hub axes, as the models report boom points.
    """
    import rerun as rr

    rows = geometry_frame_indices(len(df), max_frames)
    t = df["t_s"].to_numpy(dtype=float)[rows]
    roll, yaw, pitch = (df[c].to_numpy(dtype=float)[rows] for c in ("roll_rad", "yaw_rad", "pitch_rad"))
    conv = scenario.attitude.convention  # the angle columns are in the scenario's convention (docs/conventions.md)
    C_OB = np.stack([dcm_body_from_orbital(a, b, c, conv).T for a, b, c in zip(roll, yaw, pitch)])  # p_O = C_OB p_B
    booms = [boom_points_B(df, scenario, i, rows) for i in range(1, len(scenario.booms) + 1)]
    cm_B = _system_cm_B(df, scenario, rows, booms)
    hub_O = -np.einsum("kij,kj->ki", C_OB, cm_B)  # the system CM is the origin of the view
    times = [rr.TimeColumn(TIMELINE, duration=t)]

    _send_columns(rec, f"/{model}/hub", indexes=times, columns=rr.Transform3D.columns(translation=hub_O, mat3x3=C_OB))
    box = np.asarray(scenario.hub.box_size_m, dtype=float)
    rec.log(
        f"/{model}/hub/box",
        rr.Boxes3D(half_sizes=[box / 2], colors=[color], labels=[f"{model} hub"], show_labels=False),
        static=True,
        strict=True,
    )
    axis = 0.75 * float(box.max())
    rec.log(
        f"/{model}/hub/axes",
        rr.Arrows3D(
            vectors=np.eye(3) * axis,
            colors=[(230, 60, 60), (60, 200, 60), (70, 110, 255)],
            labels=[f"x_B {model}", f"y_B {model}", f"z_B {model}"],
            show_labels=False,
        ),
        static=True,
        strict=True,
    )
    for i, strips in enumerate(booms, start=1):
        _send_columns(
            rec,
            f"/{model}/hub/boom{i}",
            indexes=times,
            columns=rr.LineStrips3D.columns(strips=strips, colors=[color] * len(strips)).partition([1] * len(strips)),
        )


def _log_orbital_frame(rec: Any, scenario: Scenario, trajectories: Mapping[str, pd.DataFrame]) -> None:
    """Static: the orbital frame axes at the system CM, the local vertical, and 'x0 up' view coordinates."""
    import rerun as rr

    span = _drawing_span_m(scenario, trajectories)
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_X_UP, static=True, strict=True)  # local vertical up on screen
    rec.log(
        "/orbital/axes",
        rr.Arrows3D(
            vectors=np.eye(3) * 0.35 * span,
            colors=[(255, 80, 80), (80, 220, 80), (90, 140, 255)],
            labels=["x0 local vertical (outward)", "y0 along track", "z0 orbit normal"],
            radii=[0.004 * span],
        ),
        static=True,
        strict=True,
    )
    rec.log(
        "/orbital/local_vertical",
        rr.LineStrips3D(
            [[[-1.2 * span, 0.0, 0.0], [1.2 * span, 0.0, 0.0]]],
            colors=[(160, 160, 160)],
            radii=[0.0015 * span],
            labels=["local vertical (Earth at -x0)"],
        ),
        static=True,
        strict=True,
    )


def _log_scenario(rec: Any, scenario: Scenario, trajectories: Mapping[str, pd.DataFrame]) -> None:
    """The scenario text as a markdown document plus static metadata (also as recording properties)."""
    import rerun as rr

    lines = [
        f"# {scenario.title}",
        "",
        f"**Scenario** `{scenario.name}` (hash `{scenario.content_hash[:12]}`)  ",
        f"**Source** {scenario.source}",
        "",
        "## Assumptions",
        "",
        scenario.assumptions or "(none stated)",
        "",
        "## Models",
        "",
        "| model | samples | wall time [s] | package version |",
        "|---|---|---|---|",
    ]
    for model, df in trajectories.items():
        wall = df.attrs.get("wall_time_s")
        wall_s = f"{wall:.2f}" if isinstance(wall, (int, float)) else "?"
        lines.append(f"| {model} | {len(df)} | {wall_s} | {df.attrs.get('package_version', '?')} |")
    lines += [
        "",
        f"Time series on the `{TIMELINE}` timeline (seconds since t = 0). The 3D view is the orbital frame O "
        "centred at the system CM: x0 local vertical (outward, up), y0 along track, z0 orbit normal.",
    ]
    rec.log("/scenario", rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN), static=True, strict=True)
    meta: dict[str, Any] = {
        "scenario_name": scenario.name,
        "scenario_title": scenario.title,
        "scenario_source": scenario.source,
        "scenario_assumptions": scenario.assumptions,
        "scenario_hash": scenario.content_hash,
        "scenario_tags": ",".join(scenario.tags),
        "n_booms": len(scenario.booms),
        "models": ",".join(trajectories),
        "timeline": TIMELINE,
    }
    for model, df in trajectories.items():
        meta[f"{model}_attrs_json"] = json.dumps(df.attrs, sort_keys=True, default=str)
    rec.log("/scenario/metadata", rr.AnyValues(**meta), static=True, strict=True)
    rec.send_property("scenario", rr.AnyValues(**{k: v for k, v in meta.items() if not k.endswith("_json")}))


def _blueprint(scenario: Scenario, trajectories: Mapping[str, pd.DataFrame], errors: pd.DataFrame | None) -> Any:
    """3D view and scenario text on the left; attitude, tip deflections, errors and the rest on the right."""
    import rerun.blueprint as rrb

    n = len(scenario.booms)
    models = list(trajectories)
    frames = [*trajectories.values(), *([errors] if errors is not None else [])]

    def channels(templates: Iterable[str]) -> list[str]:
        return [tpl.format(i=i) for tpl in templates for i in (range(1, n + 1) if "{i}" in tpl else [0])]

    # the whole run on the time axis: without it the plots follow the time cursor over a short window
    t_start = min(float(np.nanmin(df["t_s"].to_numpy(dtype=float))) for df in frames)
    t_end = max(float(np.nanmax(df["t_s"].to_numpy(dtype=float))) for df in frames)
    axis_x = rrb.TimeAxis(
        view_range=rrb.TimeRange(
            start=rrb.TimeRangeBoundary.absolute(seconds=t_start), end=rrb.TimeRangeBoundary.absolute(seconds=t_end)
        )
    )

    def series_view(title: str, contents: list[str]) -> Any:
        return rrb.TimeSeriesView(name=title, origin="/", contents=contents, axis_x=axis_x)

    panels = {
        title: series_view(title, [f"/{m}/{c}" for m in models for c in channels(tpls)]) for title, tpls in _PANELS
    }
    error_views: list[Any] = []
    if errors is not None:
        present = set(errors.columns)
        for title, tpls in _PANELS:
            chans = [c for c in channels(tpls) if c in present]
            if chans:
                error_views.append(series_view(f"Error: {title}", [f"/{ERROR_ENTITY}/{c}" for c in chans]))
    right = [panels[_PANELS[0][0]], panels[_PANELS[1][0]]]
    if error_views:
        right.append(rrb.Tabs(*error_views, active_tab=0))
    right.append(rrb.Tabs(*(panels[title] for title, _ in _PANELS[2:]), active_tab=0))
    span = _drawing_span_m(scenario, trajectories)
    view3d = rrb.Spatial3DView(
        name="Spacecraft in the orbital frame (system CM)",
        origin="/",
        contents=["/orbital/**"] + [f"/{m}/hub/**" for m in models],
        # mostly from the orbit normal (pitch happens in the orbit plane), local vertical up
        eye_controls=rrb.EyeControls3D(
            position=[0.4 * span, 0.6 * span, 2.0 * span], look_target=[0.0, 0.0, 0.0], eye_up=[1.0, 0.0, 0.0]
        ),
    )
    left = rrb.Vertical(view3d, rrb.TextDocumentView(name="Scenario", origin="/scenario"), row_shares=[3, 1])
    return rrb.Blueprint(
        rrb.Horizontal(left, rrb.Vertical(*right), column_shares=[1, 1]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(state="collapsed", timeline=TIMELINE),  # the slider only: room for the plots
        auto_views=False,
    )


# --------------------------------------------------------------------------- helpers
def _check_frame(what: str, df: Any, required: Sequence[str]) -> None:
    if not hasattr(df, "columns"):
        raise TypeError(f"{what}: expected a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise ValueError(f"{what}: missing columns {missing}")
    t = df["t_s"].to_numpy(dtype=float)
    if len(t) == 0 or not np.all(np.isfinite(t)):
        raise ValueError(f"{what}: t_s must be non-empty and finite")


def _series_channels(df: pd.DataFrame) -> list[str]:
    """Numeric columns to log as time series: all but t_s and the drawing point columns."""
    out = []
    for c in df.columns:
        name = str(c)
        if name == "t_s" or _POINT_COLUMN.match(name):
            continue
        if df[c].dtype.kind in "fiub":
            out.append(name)
    return out


def _series_style(channel: str, scenario: Scenario, *, first: bool) -> tuple[tuple[int, int, int], float]:
    """Colour by the channel's place in its panel; the first model (the reference of the comparison) full width,
    any other model lighter."""
    n = len(scenario.booms)
    hue = zlib.crc32(channel.encode()) % len(_PALETTE)  # extras: stable across runs (hash() is salted)
    for _, tpls in _PANELS:
        names = [tpl.format(i=i) for tpl in tpls for i in (range(1, n + 1) if "{i}" in tpl else [0])]
        if channel in names:
            hue = names.index(channel) % len(_PALETTE)
            break
    color = _PALETTE[hue]
    if first:
        return color, 2.5
    light = tuple(int(round(c + 0.45 * (255 - c))) for c in color)
    return light, 1.5  # type: ignore[return-value]


def _system_cm_B(
    df: pd.DataFrame, scenario: Scenario, rows: NDArray[np.int64], booms: list[list[NDArray[np.float64]]]
) -> NDArray[np.float64]:
    """System CM relative to the hub CM, hub axes, from the drawn geometry (drawing only).

    Hub mass at the hub CM, stowed boom mass at the attachment point, deployed mass spread along the drawn
    polyline (segment midpoints weighted by segment length and the density of the material there,
    docs/conventions.md "Material coordinate"), tip bodies at the drawn tip.
    """
    total = scenario.total_mass_kg
    cm = np.zeros((len(rows), 3))
    for i, (boom, strips) in enumerate(zip(scenario.booms, booms), start=1):
        L = df[f"boom{i}_length_m"].to_numpy(dtype=float)[rows]
        stowed = np.array([boom.material_mass_kg(x, boom.length_final_m) for x in L])
        cm += stowed[:, None] * np.asarray(boom.attach_m)
        for k, p in enumerate(strips):
            deployed = boom.material_mass_kg(0.0, float(L[k]))
            if len(p) < 2:
                cm[k] += deployed * (p[0] if len(p) else np.asarray(boom.attach_m))
                continue
            seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
            if seg.sum() <= 0.0:
                continue
            mid = 0.5 * (p[1:] + p[:-1])
            s_mid = (np.cumsum(seg) - 0.5 * seg) * (L[k] / seg.sum())  # arc length from O_i, scaled to L
            w = seg * boom.property_at(L[k] - s_mid, "density_kgpm")
            cm[k] += deployed * (w @ mid) / w.sum()
        for k, p in enumerate(strips):  # the tip body at the drawn tip
            if boom.tip_mass_kg > 0.0:
                cm[k] += boom.tip_mass_kg * (p[-1] if len(p) else np.asarray(boom.attach_m))
    return cm / total


def _drawing_span_m(scenario: Scenario, trajectories: Mapping[str, pd.DataFrame]) -> float:
    """Size of the drawn spacecraft: the longest deployed boom, or the hub box if larger."""
    span = max(scenario.hub.box_size_m)
    for df in trajectories.values():
        for i, boom in enumerate(scenario.booms, start=1):
            col = f"boom{i}_length_m"
            L = float(np.nanmax(df[col].to_numpy(dtype=float))) if col in df else boom.length_final_m
            span = max(span, L + float(np.linalg.norm(boom.attach_m)))
    return span if math.isfinite(span) and span > 0 else 1.0


def _unit_from_suffix(channel: str) -> str:
    """Unit of a model extra from its name's suffix (``_m``, ``_rad``, ...)."""
    for suffix, unit in (("_radps", "rad/s"), ("_rad", "rad"), ("_Nms", "N m s"), ("_mps", "m/s"), ("_m", "m")):
        if channel.endswith(suffix):
            return unit
    return ""
