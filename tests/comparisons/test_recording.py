"""The rerun recording of a scenario (comparisons/outputs/recording.py, docs/recording.md), read back with
rerun's reader.

The trajectories are real: the reference model on gg_pitch_impulse_deploying_flexible (2000 s, 101 samples,
booms deploying 0.5 -> 100 m) and, as the second model, a perturbed copy of it renamed to "exudyn" with its
boom points as exu_boom{i}_node{k}_* columns (some NaN, as for nodes not yet deployed). No test depends on
the Exudyn model itself.
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import scenarios
from scenarios.frames import dcm_body_from_orbital
from scenarios.schema import Scenario
from scenarios.trajectory import required_columns

pytest.importorskip("rerun")

from comparisons.outputs import recording  # noqa: E402
from comparisons.outputs.recording import (  # noqa: E402
    boom_points_B,
    geometry_frame_indices,
    read_recording_columns,
    read_recording_static,
    series_name,
    write_recording,
)

SCENARIO = "gg_pitch_impulse_deploying_flexible"
OVERRIDES = ["output.duration_s=2000"]
MODELS = ("reference", "exudyn")
#: rows of the fake exudyn model whose last node is "not yet deployed" (NaN)
NAN_ROWS = slice(0, 10)

# Vec3D, Mat3x3 and strip points are float32 in rerun: compare with float32 resolution at the drawn scale
# (booms up to 100 m: eps_f32 * 100 m ~ 1e-5 m), never tighter.
F32_RTOL = 2.0**-23 * 4


@functools.cache
def _inputs() -> tuple[Scenario, dict[str, pd.DataFrame], pd.DataFrame]:
    import reference_model

    sc = scenarios.load(SCENARIO, OVERRIDES)
    ref = reference_model.simulate(sc)
    exu = fake_exudyn(ref)
    channels = [c for c in required_columns(len(sc.booms)) if c != "t_s"]
    errors = pd.DataFrame({"t_s": ref["t_s"], **{c: exu[c] - ref[c] for c in channels}})
    return sc, {"reference": ref, "exudyn": exu}, errors


def fake_exudyn(ref: pd.DataFrame) -> pd.DataFrame:
    """A second 'model': the reference trajectory perturbed, extras renamed ref_ -> exu_ (shape j -> node j)."""
    exu = ref[[c for c in ref.columns if not c.startswith("ref_") or "_shape" in c]].copy()
    exu.columns = [c.replace("ref_", "exu_").replace("_shape", "_node") for c in exu.columns]
    t = exu["t_s"].to_numpy()
    for c in ("roll_rad", "yaw_rad", "pitch_rad"):
        exu[c] = exu[c] + 1e-3 * np.sin(2e-3 * t)
    for c in [c for c in exu.columns if "_tip_" in c]:
        exu[c] = 1.05 * exu[c]
    for c in [c for c in exu.columns if c.startswith("exu_boom") and "_node8_" in c]:
        exu.loc[exu.index[NAN_ROWS], c] = np.nan
    exu.attrs = dict(ref.attrs, model="exudyn", wall_time_s=12.5)
    return exu


def make_recording(path: Path, **kw) -> Path:
    """Write the test recording (both models and their errors) to ``path``; shared with test_browser.py."""
    sc, traj, errors = _inputs()
    return write_recording(path, sc, traj, errors, **kw)


@pytest.fixture(scope="module")
def rrd(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_recording(tmp_path_factory.mktemp("rec") / f"{SCENARIO}.rrd")


@pytest.fixture(scope="module")
def temporal(rrd: Path) -> dict[str, pd.DataFrame]:
    return read_recording_columns(rrd)


@pytest.fixture(scope="module")
def static(rrd: Path) -> dict[str, dict]:
    return read_recording_static(rrd)


# --------------------------------------------------------------------------- contents
def test_entity_paths(temporal: dict[str, pd.DataFrame], static: dict[str, dict]) -> None:
    """Every schema channel of both models and every error channel is an entity /<model>/<column>.

    Plus the 3D geometry (hub pose and booms per model, static box and axes, the orbital frame) and the
    scenario text. Exact names: the entity tree is the recording's interface (docs/recording.md).
    """
    sc, traj, errors = _inputs()
    channels = [c for c in required_columns(len(sc.booms)) if c != "t_s"]
    for model in MODELS:
        for c in channels:
            assert f"/{model}/{c}" in temporal, f"/{model}/{c}"
        assert f"/{model}/hub" in temporal
        for i in (1, 2):
            assert f"/{model}/hub/boom{i}" in temporal
        assert "Boxes3D:half_sizes" in static[f"/{model}/hub/box"]
        assert "Arrows3D:vectors" in static[f"/{model}/hub/axes"]
    for c in errors.columns[1:]:
        assert f"/error/{c}" in temporal
    # drawing points are geometry, not series
    assert not [e for e in temporal if "_shape" in e or "_node" in e]
    assert "/reference/ref_boom1_av1_m" in temporal  # other extras are series
    for e in ("/orbital/axes", "/orbital/local_vertical"):
        assert e in static
    assert static["/scenario"]["TextDocument:text"]
    assert "/scenario/metadata" in static


def test_single_sim_time_timeline(rrd: Path) -> None:
    """Every temporal chunk is on the one timeline `sim_time` (a duration), nothing on log_time/log_tick."""
    import pyarrow as pa
    from rerun.chunk import RrdReader

    n_temporal = 0
    for chunk in RrdReader(str(rrd)).store().stream().to_chunks():
        if chunk.is_static:
            continue
        n_temporal += 1
        assert chunk.timeline_names == ["sim_time"], (chunk.entity_path, chunk.timeline_names)
        assert pa.types.is_duration(chunk.to_record_batch().schema.field("sim_time").type)
    assert n_temporal > 50


def test_series_values_round_trip(temporal: dict[str, pd.DataFrame]) -> None:
    """Logged scalars equal the trajectory values exactly; sim_time equals t_s.

    Exact: rerun's Scalars component is float64, so nothing is rounded. sim_time is stored in integer
    nanoseconds; the output grid (multiples of 20 s) is exact in ns, so t_s must match exactly too.
    """
    sc, traj, errors = _inputs()
    frames = {**traj, "error": errors}
    for model, df in frames.items():
        for c in df.columns:
            if c == "t_s" or "_shape" in c or "_node" in c:
                continue
            got = temporal[f"/{model}/{c}"]
            np.testing.assert_array_equal(got["t_s"].to_numpy(), df["t_s"].to_numpy(), err_msg=f"{model}/{c}")
            np.testing.assert_array_equal(got["Scalars:scalars"].to_numpy(), df[c].to_numpy(), err_msg=f"{model}/{c}")


def test_series_names_carry_units(static: dict[str, dict]) -> None:
    """Legend names are '<model> <column> [<unit>]' with the schema unit (docs/trajectory.md)."""
    assert static["/reference/roll_rad"]["SeriesLines:names"] == [["reference roll_rad [rad]"]]
    assert static["/exudyn/boom2_tip_w_m"]["SeriesLines:names"] == [["exudyn boom2_tip_w_m [m]"]]
    assert static["/reference/H_z_Nms"]["SeriesLines:names"] == [["reference H_z_Nms [N m s]"]]
    assert static["/error/omega_x_radps"]["SeriesLines:names"] == [["error (exudyn - reference) omega_x_radps [rad/s]"]]
    assert series_name("reference", "ref_boom1_av1_m") == "reference ref_boom1_av1_m [m]"


def test_hub_pose_in_orbital_frame(temporal: dict[str, pd.DataFrame]) -> None:
    """The hub transform rotates hub axes into O: mat3x3 = C_BO.T with C_BO from the logged angles, read in the
    scenario's convention (docs/conventions.md; the default convention differs at second order in the angles,
    ~1e-6 here, the size of the tolerance: the test compared with it and failed by 1.0008e-6).

    Tolerance: Mat3x3 is float32 in rerun (entries <= 1, so 1e-6 absolute). The translation (hub CM
    relative to the system CM) is ~0 here: both booms are identical and attached at the hub CM, so the
    system CM stays at the hub CM up to the (tiny, < 1 mm) deflection asymmetry.
    """
    sc, traj, _ = _inputs()
    for model, df in traj.items():
        got = temporal[f"/{model}/hub"]
        rows = geometry_frame_indices(len(df))
        np.testing.assert_array_equal(got["t_s"].to_numpy(), df["t_s"].to_numpy()[rows])
        for k, r in enumerate(rows):
            angles = (df[c].iloc[r] for c in ("roll_rad", "yaw_rad", "pitch_rad"))
            C_BO = dcm_body_from_orbital(*angles, sc.attitude.convention)  # the scenario's angle convention
            mat = np.asarray(got["Transform3D:mat3x3"].iloc[k][0]).reshape(3, 3).T  # stored column-major
            np.testing.assert_allclose(mat, C_BO.T, rtol=0, atol=1e-6)
            assert np.linalg.norm(got["Transform3D:translation"].iloc[k][0]) < 1e-3


def test_boom_strips_follow_model_points(temporal: dict[str, pd.DataFrame]) -> None:
    """Boom line strips are the model's drawing points in hub axes; NaN (undeployed) nodes are dropped.

    Tolerance: strip points are float32 in rerun; relative 4 eps_f32 with 1e-6 m absolute.
    """
    sc, traj, _ = _inputs()
    for model, df in traj.items():
        prefix, kind = ("ref", "shape") if model == "reference" else ("exu", "node")
        for i in (1, 2):
            got = temporal[f"/{model}/hub/boom{i}"]["LineStrips3D:strips"]
            assert len(got) == len(df)
            for r in (0, 5, 50, len(df) - 1):
                pts = np.array([[df[f"{prefix}_boom{i}_{kind}{j}_{c}_m"].iloc[r] for c in "xyz"] for j in range(9)])
                pts = pts[np.all(np.isfinite(pts), axis=1)]
                strip = np.asarray(got.iloc[r][0])
                if model == "exudyn" and r < 10:
                    assert len(strip) == 8  # node 8 was NaN
                np.testing.assert_allclose(strip, pts, rtol=F32_RTOL, atol=1e-6)


def test_geometry_decimated(tmp_path: Path) -> None:
    """A long trajectory is drawn at most max_geometry_frames times (first and last sample kept); series stay full."""
    out = make_recording(tmp_path / "decimated.rrd", max_geometry_frames=12)
    cols = read_recording_columns(out)
    t = _inputs()[1]["reference"]["t_s"].to_numpy()
    hub_t = cols["/reference/hub"]["t_s"].to_numpy()
    assert len(hub_t) == 12 and hub_t[0] == t[0] and hub_t[-1] == t[-1]
    assert len(cols["/reference/hub/boom1"]) == 12
    assert len(cols["/reference/roll_rad"]) == len(t)
    idx = geometry_frame_indices(100_000)
    assert len(idx) == recording.MAX_GEOMETRY_FRAMES and idx[0] == 0 and idx[-1] == 99_999


def test_straight_boom_fallback() -> None:
    """Without drawing extras a boom is the straight line of length L plus the tip deflection (first mode shape).

    Exact up to float64 rounding: root at attach_m, tip at attach + L e_x + v e_y + w e_z.
    """
    sc, traj, _ = _inputs()
    df = traj["reference"][required_columns(len(sc.booms))].copy()
    df["boom2_tip_v_m"] = 0.3
    df["boom2_tip_w_m"] = -0.2
    (strip,) = boom_points_B(df, sc, 2, [60])
    boom = sc.booms[1]
    ex, ey, ez = boom.axes_B
    L = df["boom2_length_m"].iloc[60]
    np.testing.assert_allclose(strip[0], boom.attach_m, atol=1e-12)
    np.testing.assert_allclose(strip[-1], np.asarray(boom.attach_m) + L * ex + 0.3 * ey - 0.2 * ez, atol=1e-12)
    assert strip.shape == (9, 3)


def test_single_model_without_drawing_extras(tmp_path: Path) -> None:
    """One model, schema columns only, no errors: booms are drawn with the straight-line fallback (9 points)."""
    sc, traj, _ = _inputs()
    df = traj["reference"][required_columns(len(sc.booms))].copy()
    df.attrs = dict(traj["reference"].attrs)
    cols = read_recording_columns(write_recording(tmp_path / "one.rrd", sc, {"reference": df}))
    assert not [e for e in cols if e.startswith(("/error", "/exudyn"))]
    strips = cols["/reference/hub/boom1"]["LineStrips3D:strips"]
    assert len(strips) == len(df) and all(len(s[0]) == 9 for s in strips)
    tip = np.asarray(strips.iloc[-1][0][-1])
    L, v = df["boom1_length_m"].iloc[-1], df["boom1_tip_v_m"].iloc[-1]
    np.testing.assert_allclose(tip, [L, v, df["boom1_tip_w_m"].iloc[-1]], rtol=F32_RTOL, atol=1e-6)


def test_scenario_text_and_metadata(static: dict[str, dict]) -> None:
    """The scenario's title, source and assumptions are in the markdown document and in static metadata."""
    sc = _inputs()[0]
    text = static["/scenario"]["TextDocument:text"][0][0]
    for part in (sc.title, sc.source, sc.assumptions, sc.name):
        assert part in text
    meta = {k: v[0][0] for k, v in static["/scenario/metadata"].items()}
    assert meta["scenario_hash"] == sc.content_hash
    assert meta["scenario_name"] == sc.name and meta["models"] == "reference,exudyn"
    assert '"model": "exudyn"' in meta["exudyn_attrs_json"]
    assert static["/__properties/scenario"]["scenario_name"] == [[sc.name]]  # recording property, viewer's info panel
    assert static["/__properties"]["RecordingInfo:name"] == [[sc.name]]


def test_blueprint_layout(rrd: Path) -> None:
    """The file carries a blueprint: a 3D view beside time-series panels (attitude, tips, errors), scenario text."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(rrd))
    (bp,) = reader.blueprints()
    names, kinds, queries = set(), set(), []
    for chunk in reader.store(store=bp).stream().to_chunks():
        batch = chunk.to_record_batch()
        cols = batch.schema.names
        if "ViewBlueprint:display_name" in cols:
            names.update(x[0] for x in batch.column("ViewBlueprint:display_name").to_pylist())
            kinds.update(x[0] for x in batch.column("ViewBlueprint:class_identifier").to_pylist())
        if "ViewContents:query" in cols:
            queries += [q for row in batch.column("ViewContents:query").to_pylist() for q in row]
    assert {"3D", "TimeSeries", "TextDocument"} <= kinds
    for name in ("Attitude: roll, yaw, pitch [rad]", "Tip deflections [m]", "Error: Attitude: roll, yaw, pitch [rad]"):
        assert name in names
    assert "/exudyn/boom1_tip_v_m" in queries and "/error/roll_rad" in queries and "/reference/hub/**" in queries


# --------------------------------------------------------------------------- file handling
def test_rrd_verify(rrd: Path) -> None:
    """`rerun rrd verify` (the CLI of rerun-sdk 0.41) loads the file, footer included, without error."""
    exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    run = subprocess.run([exe, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "verified without error" in run.stdout + run.stderr


@pytest.mark.parametrize("failure", [KeyboardInterrupt, RuntimeError])
@pytest.mark.parametrize("where", ["_log_geometry", "_log_errors"])
def test_atomic_on_failure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: type, where: str) -> None:
    """A failure (Ctrl-C or an error) in the middle of writing leaves neither a .rrd nor a temporary file.

    The failure is injected after the series (and, for _log_errors, the geometry) were already streamed
    into the temporary file. An older recording at the same path stays byte for byte as it was.
    """
    sc, traj, errors = _inputs()
    target = tmp_path / "out.rrd"

    def fail(*args, **kwargs):
        raise failure

    monkeypatch.setattr(recording, where, fail)
    with pytest.raises(failure):
        write_recording(target, sc, traj, errors)
    assert list(tmp_path.iterdir()) == []

    target.write_bytes(b"previous recording")
    with pytest.raises(failure):
        write_recording(target, sc, traj, errors)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.rrd"]
    assert target.read_bytes() == b"previous recording"


def test_bad_input_writes_nothing(tmp_path: Path) -> None:
    """A trajectory missing schema columns is rejected before any file is created."""
    sc, traj, _ = _inputs()
    with pytest.raises(ValueError, match="missing columns"):
        write_recording(tmp_path / "x.rrd", sc, {"reference": traj["reference"].drop(columns=["roll_rad"])})
    assert list(tmp_path.iterdir()) == []


def test_rerun_not_imported_at_module_import() -> None:
    """comparisons.outputs.recording imports rerun only inside its functions (rerun-sdk is an optional, heavy extra)."""
    code = "import sys, comparisons.outputs.recording; sys.exit('rerun' in sys.modules)"
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    assert subprocess.run([sys.executable, "-c", code], env=env, timeout=60).returncode == 0
