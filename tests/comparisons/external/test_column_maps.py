"""One column map for a whole suite (docs/external/column-maps.md), through ``read_external``: boom patterns for any
boom count, lengths from the scenario, per-scenario overrides, a time offset, an epoch (a CCSDS AEM export), the
formats beyond CSV; and every bad map named by its key.

The 'tool' is the reference model's own trajectory written out in the tool's layout: read back, it must equal the
original to round-off (the truth is the trajectory it was written from), and a deliberately wrong map must not.
"""

from __future__ import annotations

import datetime as dt
import tomllib

import numpy as np
import pandas as pd
import pytest

import reference_model
import scenarios
from comparisons.external import ColumnMapError, parse_column_map, read_external
from scenarios.frames import dcm_body_from_orbital, quaternion_from_dcm

TWO = "analytic_pitch_libration"  # two rigid booms, fixed
FOUR = "spin_deploy_rigid"  # four rigid booms, deploying
SHORT = {TWO: ("output.duration_orbits=0.2",), FOUR: ("output.duration_s=120.0",)}

SUITE_MAP = """
model = "suite_tool"
[time]
column = "t"
[columns]
roll_rad = "r"
yaw_rad = "y"
pitch_rad = "p"
omega_x_radps = "wx"
omega_y_radps = "wy"
omega_z_radps = "wz"
"boom*_length_m" = { scenario = "length" }
"boom*_tip_v_m" = { from = "tip{i}v", unit = "mm" }
"boom*_tip_w_m" = { value = 0.0 }
H_x_Nms = "hx"
H_y_Nms = "hy"
H_z_Nms = "hz"

[scenarios.spin_deploy_rigid]
time = { offset_s = -100.0 }
"""


def _export(df: pd.DataFrame, n_booms: int, shift_s: float = 0.0) -> pd.DataFrame:
    out = {"t": df.t_s + shift_s, "r": df.roll_rad, "y": df.yaw_rad, "p": df.pitch_rad, "wx": df.omega_x_radps,
           "wy": df.omega_y_radps, "wz": df.omega_z_radps,
           "hx": df.H_x_Nms, "hy": df.H_y_Nms, "hz": df.H_z_Nms}  # fmt: skip
    for i in range(1, n_booms + 1):
        out[f"tip{i}v"] = df[f"boom{i}_tip_v_m"] * 1e3
    return pd.DataFrame(out)


@pytest.fixture(scope="module")
def runs():
    """The reference trajectory of a two-boom and a four-boom (deploying) scenario."""
    return {name: (sc := scenarios.load(name, SHORT[name]), reference_model.simulate(sc)) for name in SHORT}


def test_one_map_reads_a_two_and_a_four_boom_scenario(runs, tmp_path):
    """The suite map's patterns expand to each scenario's booms ({i} their numbers), the lengths come from the
    scenario's deployment profile (equal to the model's, which follows it: 1e-12 m), the four-boom scenario's
    override shifts its time back (their clock started at 100 s); every column back to round-off (CSV's 17 digits:
    1e-12 relative)."""
    cmap = parse_column_map(tomllib.loads(SUITE_MAP))
    assert cmap.overrides == (FOUR,)
    for name, (sc, df) in runs.items():
        n = len(sc.booms)
        path = tmp_path / f"{name}.csv"
        _export(df, n, shift_s=100.0 if name == FOUR else 0.0).to_csv(path, index=False)
        got = read_external(path, cmap, sc)
        assert "resampling" not in got.attrs  # on the grid: taken as written
        for c in ("pitch_rad", "omega_z_radps", "H_z_Nms", *(f"boom{i}_tip_v_m" for i in range(1, n + 1))):
            np.testing.assert_allclose(got[c], df[c], rtol=1e-12, atol=1e-15, err_msg=f"{name} {c}")
        for i in range(1, n + 1):
            np.testing.assert_allclose(got[f"boom{i}_length_m"], df[f"boom{i}_length_m"], rtol=0, atol=1e-12)
    assert np.ptp(runs[FOUR][1].boom1_length_m) > 1.0  # the four-boom case deploys: the lengths move


def test_a_boom_of_its_own_wins_over_the_pattern(runs, tmp_path):
    """``boom2_tip_v_m`` mapped by name overrides the pattern for that boom only: the column it names (boom 1's
    tip, on purpose) is what boom 2 gets, the other booms keep the pattern."""
    sc, df = runs[TWO]
    text = SUITE_MAP.replace('"boom*_tip_w_m"', 'boom2_tip_v_m = { from = "tip1v", unit = "mm" }\n"boom*_tip_w_m"')
    path = tmp_path / "own.csv"
    _export(df, 2).to_csv(path, index=False)
    got = read_external(path, parse_column_map(tomllib.loads(text)), sc)
    np.testing.assert_allclose(got.boom2_tip_v_m, df.boom1_tip_v_m, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got.boom1_tip_v_m, df.boom1_tip_v_m, rtol=1e-12, atol=1e-15)


def _kvn_epoch(t0: dt.datetime, seconds: float) -> str:
    return (t0 + dt.timedelta(seconds=float(seconds))).isoformat(timespec="microseconds")


def test_an_aem_export_with_an_epoch(runs, tmp_path):
    """A CCSDS AEM (KVN, version 1.0) of the attitude as quaternions of C_BN (A2B, scalar first, EME2000 taken as
    the scenario's inertial frame) at epochs from 2026-12-24T06:00:00 UTC (no rates: the map gives constants for
    the columns an attitude file lacks), mapped with ``time.epoch`` 60 s before the first epoch and an offset that
    takes it back: the angles come back to the epochs' microsecond rounding (times to 1e-6 s: angles within 1e-9
    rad); without the offset the export starts 60 s after the scenario and is refused (no extrapolation)."""
    sc, df = runs[TWO]
    C_BO = [dcm_body_from_orbital(r, y, p, sc.attitude.convention) for r, y, p in
            zip(df.roll_rad, df.yaw_rad, df.pitch_rad)]  # fmt: skip
    C_BN = [c @ sc.orbit.kepler.dcm_orbital_from_inertial(t) for c, t in zip(C_BO, df.t_s)]
    q = np.array([quaternion_from_dcm(c) for c in C_BN])
    t0 = dt.datetime(2026, 12, 24, 6, 0, 0)
    lines = [f"{_kvn_epoch(t0, s)} " + " ".join(repr(float(x)) for x in row) for s, row in zip(df.t_s, q)]
    (tmp_path / f"{TWO}.aem").write_text("\n".join([
        "CCSDS_AEM_VERS = 1.0", "CREATION_DATE = 2026-12-24T07:00:00", "ORIGINATOR = TEST", "",
        "META_START", "OBJECT_NAME = SAT", "OBJECT_ID = 2026-001A", "CENTER_NAME = EARTH",
        "REF_FRAME_A = EME2000", "REF_FRAME_B = SC_BODY_1", "ATTITUDE_DIR = A2B", "TIME_SYSTEM = UTC",
        f"START_TIME = {_kvn_epoch(t0, 0)}", f"STOP_TIME = {_kvn_epoch(t0, df.t_s.iloc[-1])}",
        "ATTITUDE_TYPE = QUATERNION", "QUATERNION_TYPE = FIRST", "META_STOP", "",
        "DATA_START", *lines, "DATA_STOP", "",
    ]))  # fmt: skip
    text = """
model = "aem_tool"
[time]
column = "EPOCH"
epoch = "2026-12-24T05:59:00Z"
offset_s = -60.0
[attitude]
representation = "quaternion"
columns = ["QC", "Q1", "Q2", "Q3"]
scalar = "first"
matrix = "C_BR"
frame = "inertial"
[columns]
omega_x_radps = { value = 0.0 }
omega_y_radps = { value = 0.0 }
omega_z_radps = { value = 0.0 }
"boom*_length_m" = { scenario = "length" }
"boom*_tip_v_m" = { value = 0.0 }
"boom*_tip_w_m" = { value = 0.0 }
H_x_Nms = { value = 0.0 }
H_y_Nms = { value = 0.0 }
H_z_Nms = { value = 0.0 }
"""
    got = read_external(tmp_path / f"{TWO}.aem", parse_column_map(tomllib.loads(text)), sc)
    for c in ("roll_rad", "yaw_rad", "pitch_rad"):
        np.testing.assert_allclose(got[c], df[c], rtol=0, atol=1e-9, err_msg=c)
    off = parse_column_map(tomllib.loads(text.replace("offset_s = -60.0", "offset_s = 0.0")))
    with pytest.raises(ValueError, match="extrapolate"):  # the epoch then starts the export 60 s late
        read_external(tmp_path / f"{TWO}.aem", off, sc)


def test_a_mat_and_an_npz_export(runs, tmp_path):
    """The same export as a MATLAB struct-with-time (scipy.io.savemat, Simulink's To Workspace layout) and as an npz
    of arrays: every column back to round-off (binary doubles: exact)."""
    import scipy.io

    sc, df = runs[TWO]
    ex = _export(df, 2)
    names = [c for c in ex.columns if c != "t"]
    scipy.io.savemat(tmp_path / f"{TWO}.mat", {"simout": {
        "time": ex.t.to_numpy()[:, None],
        "signals": {"values": ex[names].to_numpy(), "dimensions": float(len(names)), "label": ""},
        "blockName": "model/To Workspace"}})  # fmt: skip
    col = {n: f"simout.signals.values(:,{k + 1})" for k, n in enumerate(names)}
    entries = {"roll_rad": "r", "yaw_rad": "y", "pitch_rad": "p", "omega_x_radps": "wx", "omega_y_radps": "wy",
               "omega_z_radps": "wz", "H_x_Nms": "hx", "H_y_Nms": "hy", "H_z_Nms": "hz"}  # fmt: skip
    text = "\n".join([
        'model = "simulink_tool"', "[time]", 'column = "simout.time"', "[columns]",
        *(f'{k} = "{col[v]}"' for k, v in entries.items()),
        *(f'boom{i}_tip_v_m = {{ from = "{col[f"tip{i}v"]}", unit = "mm" }}' for i in (1, 2)),
        '"boom*_tip_w_m" = { value = 0.0 }', '"boom*_length_m" = { scenario = "length" }',
    ])  # fmt: skip
    got = read_external(tmp_path / f"{TWO}.mat", parse_column_map(tomllib.loads(text)), sc)
    for c in ("pitch_rad", "omega_z_radps", "boom1_tip_v_m", "H_y_Nms"):
        np.testing.assert_allclose(got[c], df[c], rtol=1e-15, atol=1e-18, err_msg=c)
    np.savez(tmp_path / f"{TWO}.npz", **{k: ex[k].to_numpy() for k in ex.columns})
    got = read_external(tmp_path / f"{TWO}.npz", parse_column_map(tomllib.loads(SUITE_MAP)), sc)
    for c in ("pitch_rad", "omega_z_radps", "boom1_tip_v_m", "H_y_Nms"):
        np.testing.assert_allclose(got[c], df[c], rtol=1e-15, atol=1e-18, err_msg=c)


BAD = [
    ('"boom*_tip_w_m" = { value = 0.0 }', '"boom*_tip_w_m" = { scenario = "length" }',
     r"columns\.boom\*_tip_w_m\.scenario: 'length' fills boom\*_length_m, not boom\*_tip_w_m"),
    ('"boom*_length_m" = { scenario = "length" }', '"boom*_length_m" = { scenario = "speed" }',
     r"columns\.boom\*_length_m\.scenario: one of \['length', 'orbit_fraction'\]"),
    ('"boom*_length_m" = { scenario = "length" }', '"boom*_length_m" = { scenario = "length", unit = "mm" }',
     r"a scenario quantity takes no unit or scale"),
    ('roll_rad = "r"', 'roll_rad = "r"\nt_s = "t"', r"time: the time is given twice"),
    ('time = { offset_s = -100.0 }', 'time = { offset_s = -100.0 }\nmodel = "x"',
     r"scenarios\.spin_deploy_rigid\.model: unknown key"),
    ('time = { offset_s = -100.0 }', 'time = { offset_s = "soon" }',
     r"scenarios\.spin_deploy_rigid\.time\.offset_s: expected a number"),
    ('column = "t"', 'column = "t"\nepoch = "yesterday"', r"time\.epoch: 'yesterday' is not an epoch"),
    ('H_x_Nms = "hx"', 'H_x_Nms = "hx"\nboom1_tip_v_m = "tip{i}v"', r"'\{i\}' \(the boom number\) belongs in a"),
    ('roll_rad = "r"', 'roll_rad = "r"\n"boom*_t_s" = "x"', r"columns\.boom\*_t_s: not a column of the trajectory"),
    ('[columns]', '[attitude]\nrepresentation = "mrp"\ncolumns = ["a", "b", "c"]\nframe = "inertial"\nmatrix = '
     '"C_BR"\n[columns]', r"attitude: the attitude is given twice \(\[attitude\] and columns\.roll_rad\)"),
    ('[columns]', '[rates]\ncolumns = ["a", "b", "c"]\n[columns]',
     r"rates: the body rates are given twice \(\[rates\] and columns\.omega_x_radps\)"),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "message"), BAD)
def test_a_bad_map_is_named_by_its_key(old, new, message):
    """Each edit of the suite map is refused when the map is read (not when its scenario comes), naming the key:
    a scenario quantity for a column it cannot fill, an unknown quantity, a unit on one; the time given twice; an
    override of a key it may not override or with a bad value; a bad epoch; ``{i}`` outside a pattern; a pattern
    of no schema column; the attitude twice; the rates twice."""
    assert old in SUITE_MAP
    with pytest.raises(ColumnMapError, match=message):
        parse_column_map(tomllib.loads(SUITE_MAP.replace(old, new, 1)))


def test_rates_need_an_attitude_table():
    """``[rates]`` without ``[attitude]`` is refused naming the key (their rates' axes turn with their attitude)."""
    text = SUITE_MAP.replace('omega_x_radps = "wx"\nomega_y_radps = "wy"\nomega_z_radps = "wz"\n', "")
    text = text.replace("[columns]", '[rates]\ncolumns = ["wx", "wy", "wz"]\n[columns]', 1)
    with pytest.raises(ColumnMapError, match=r"^rates: needs an \[attitude\] table"):
        parse_column_map(tomllib.loads(text))


def test_a_column_a_scenario_needs_is_named_when_unmapped(runs):
    """A map without a tip pattern reads a map, but not a scenario: the columns it leaves unmapped are named with
    the scenario and its boom count."""
    sc, _ = runs[FOUR]
    cmap = parse_column_map(tomllib.loads(SUITE_MAP.replace('"boom*_tip_v_m" = { from = "tip{i}v", unit = "mm" }\n',
                                                            "")))  # fmt: skip
    with pytest.raises(ColumnMapError, match=r"boom1_tip_v_m.*not mapped for spin_deploy_rigid \(4 booms"):
        cmap.for_scenario(sc)
