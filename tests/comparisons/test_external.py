"""Trajectories from tools that are not Python: a CSV with their own column names and units, mapped onto the
schema by a column map, compared and certified like any model.

The 'external tool' here is the reference model's own trajectory written out in other units and names (pitch in
degrees, time in minutes, tips in millimetres, a sign flipped and flipped back by the map): converted back, it
must equal the original to round-off, so its comparison with the original passes with errors near zero.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import reference_model
import scenarios
from comparisons.cli import main
from comparisons.external import parse_column_map, read_external
from scenarios import trajectory

NAME = "gg_pitch_impulse_fixed_rigid"
CERTIFIED = "analytic_pitch_libration"  # in the analytic suite, rigid, two booms
SHORT = ("output.duration_orbits=0.3",)

MAP = """
model = "their_tool"
capabilities = ["rigid_booms"]
[columns]
t_s = { from = "time", unit = "min" }
orbit_fraction = "orb"
roll_rad = { from = "roll", unit = "deg" }
yaw_rad = { from = "yaw", unit = "deg" }
pitch_rad = { from = "pitch", unit = "deg", scale = -1.0 }
omega_x_radps = "wx"
omega_y_radps = "wy"
omega_z_radps = { from = "wz", unit = "deg/s" }
boom1_length_m = { value = 100.0 }
boom2_length_m = { value = 100.0 }
boom1_tip_v_m = { from = "tip1v", unit = "mm" }
boom1_tip_w_m = { value = 0.0 }
boom2_tip_v_m = { value = 0.0 }
boom2_tip_w_m = { value = 0.0 }
H_x_Nms = "hx"
H_y_Nms = "hy"
H_z_Nms = "hz"
"""


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The reference trajectory (schema Parquet) and the same data as their tool would write it (CSV)."""
    import pandas as pd

    root = tmp_path_factory.mktemp("ext")
    folder = root / "theirs"
    folder.mkdir()
    deg = 180.0 / np.pi
    for name in (NAME, CERTIFIED):
        sc = scenarios.load(name, SHORT)
        df = reference_model.simulate(sc)
        trajectory.write(df, root / "ref" / name)
        theirs = pd.DataFrame({
            "time": df.t_s / 60.0, "orb": df.orbit_fraction, "roll": df.roll_rad * deg, "yaw": df.yaw_rad * deg,
            "pitch": -df.pitch_rad * deg, "wx": df.omega_x_radps, "wy": df.omega_y_radps,
            "wz": df.omega_z_radps * deg, "tip1v": df.boom1_tip_v_m * 1e3, "hx": df.H_x_Nms, "hy": df.H_y_Nms,
            "hz": df.H_z_Nms,
        })  # fmt: skip
        theirs.to_csv(folder / f"{name}.csv", index=False)
    (root / "map.toml").write_text(MAP)
    sc = scenarios.load(NAME, SHORT)
    return sc, trajectory.read(root / "ref" / NAME / "trajectory.parquet"), root


def test_mapped_csv_equals_the_original(exported):
    """Unit conversion and sign: the mapped CSV gives back the schema trajectory to round-off (CSV's 17-digit
    floats: relative 1e-12)."""
    import tomllib

    sc, df, root = exported
    cmap = parse_column_map(tomllib.loads(MAP))
    got = read_external(root / "theirs" / f"{NAME}.csv", cmap, sc)
    for c in ("t_s", "pitch_rad", "omega_z_radps", "H_z_Nms"):
        np.testing.assert_allclose(got[c], df[c], rtol=1e-12, atol=1e-15)
    assert got.attrs["model"] == "their_tool" and got.attrs["scenario"] == NAME


def test_compare_takes_an_external_trajectory(exported, tmp_path):
    """xval compare REF.parquet THEIRS.csv --map-b map.toml passes, with the pitch error at round-off."""
    _, _, root = exported
    ref, theirs = root / "ref" / NAME / "trajectory.parquet", root / "theirs" / f"{NAME}.csv"
    args = ["compare", str(ref), str(theirs), "--map-b", str(root / "map.toml"), "--out", str(tmp_path),
            "--no-recording", "--set", SHORT[0]]  # fmt: skip
    assert main(args) == 0
    res = json.loads((tmp_path / "metrics.json").read_text())["scenarios"][NAME]
    assert res["models"] == ["reference", "their_tool"] and res["metrics"]["pitch_rad"]["max_abs"] < 1e-12


BAD_EDITS = [
    ('pitch_rad = { from = "pitch", unit = "deg", scale = -1.0 }', 'pitch_rad = { from = "pitch", unit = "m" }',
     "columns.pitch_rad.unit"),
    ('H_z_Nms = "hz"', 'H_z_Nms = "hz"\nwarp_drive = "x"', "columns.warp_drive"),
    ('model = "their_tool"', 'model = "../evil"', "model"),
    ("boom2_tip_w_m = { value = 0.0 }", "boom2_tip_w_m = { value = nan }", "columns.boom2_tip_w_m.value"),
    ("boom2_tip_w_m = { value = 0.0 }", 'boom2_tip_w_m = { value = 0.0, from = "x" }', "columns.boom2_tip_w_m"),
]  # fmt: skip


@pytest.mark.parametrize("old, new, key", BAD_EDITS)
def test_bad_column_maps_are_named(exported, tmp_path, capsys, old, new, key):
    """A map with a wrong unit, an unknown column, an unsafe model name, a NaN constant or both 'from' and
    'value': exit 2 naming the key."""
    _, _, root = exported
    assert old in MAP
    bad = tmp_path / "bad.toml"
    bad.write_text(MAP.replace(old, new))
    rc = main(["compare", str(root / "ref" / NAME / "trajectory.parquet"), str(root / "theirs" / f"{NAME}.csv"),
               "--map-b", str(bad), "--out", str(tmp_path / "o"), "--set", SHORT[0]])  # fmt: skip
    assert rc == 2
    assert key in capsys.readouterr().err


def test_an_external_file_off_the_grid_is_resampled_and_short_one_refused(exported, tmp_path):
    """Rows that are not the scenario's output grid (every other row dropped, the last kept) are resampled onto it:
    the pitch of this slow rigid libration (0.3 orbit on a 20 s grid, resampled from 40 s) comes back within the
    estimate the trajectory records (PCHIP: the estimate bounds the error within 2 %, docs/external/resampling.md),
    and that is far below the 5 % limit; a file that stops before the grid's end is refused (no extrapolation)."""
    import tomllib

    import pandas as pd

    from comparisons.core.errors import InputError

    sc, df, root = exported
    theirs = pd.read_csv(root / "theirs" / f"{NAME}.csv")
    keep = np.zeros(len(theirs), dtype=bool)
    keep[::2] = True
    keep[-1] = True
    theirs[keep].to_csv(tmp_path / "sparse.csv", index=False)
    got = read_external(tmp_path / "sparse.csv", parse_column_map(tomllib.loads(MAP)), sc)
    err = np.abs(got.pitch_rad - df.pitch_rad).max()
    info = got.attrs["resampling"]["pitch_rad"]
    assert 0.0 < err <= 1.02 * info["error_estimate"] and err < 1e-3 * np.abs(df.pitch_rad).max()
    assert info["method"] and "t_s" not in got.attrs["resampling"]
    theirs.iloc[:-3].to_csv(tmp_path / "short.csv", index=False)
    with pytest.raises(InputError, match="would extrapolate past the export's end"):
        read_external(tmp_path / "short.csv", parse_column_map(tomllib.loads(MAP)), sc)


def test_certify_a_folder_of_external_trajectories(exported, tmp_path):
    """xval certify their_tool --trajectories FOLDER --map MAP on the analytic suite: the scenario with a file
    passes, every other one is not applicable (no file, or a capability the map does not declare), naming why,
    and the tool conforms."""
    _, _, root = exported
    args = ["certify", "their_tool", "--trajectories", str(root / "theirs"), "--map", str(root / "map.toml"),
            "--suites", "analytic", "--out", str(tmp_path), "--quiet", "--set", SHORT[0]]  # fmt: skip
    assert main(args) == 0
    doc = json.loads((tmp_path / "conformance.json").read_text())
    verdicts = {r["name"]: r["verdict"] for r in doc["results"]}
    assert verdicts.pop(CERTIFIED) == "pass" and set(verdicts.values()) == {"not applicable"}
    reasons = " ".join(r["error"] for r in doc["results"])
    assert "flexible_booms" in reasons and "no analytic_pitch_eccentric.parquet, .csv" in reasons


ROLLING = "gg_roll_impulse_fixed_rigid"  # a roll impulse: roll, yaw and pitch all move (a 3D attitude history)


@pytest.mark.parametrize("convention", ["roll_x0_yaw_y_pitch_z", "yaw_x0_roll_y_pitch_z", "roll_y0_yaw_x_pitch_z"])
def test_angles_of_another_convention_are_mapped_back_to_round_off(tmp_path, convention):
    """A tool that writes its attitude in another convention of docs/conventions.md: the reference trajectory's
    angles rebuilt as C_BO and written in ``convention`` (pitch unwrapped), mapped with ``angle_convention``, give
    back the scenario's own angles to round-off (1e-12 rad: CSV's 17 digits and two DCM products), and
    ``orbit_fraction``, left out of the map, is computed as t / period (the models' definition, to 1e-15)."""
    import tomllib

    import pandas as pd

    from comparisons.external.attitude import dcm_from_schema_angles as dcm_stack
    from scenarios.frames import angles_from_dcm

    sc = scenarios.load(ROLLING, SHORT)
    df = reference_model.simulate(sc)
    assert np.abs(df.roll_rad).max() > 1e-3 and np.abs(df.yaw_rad).max() > 1e-4  # the history is 3D
    C = dcm_stack(df.roll_rad.to_numpy(), df.yaw_rad.to_numpy(), df.pitch_rad.to_numpy(), sc.attitude.convention)
    roll, yaw, pitch = angles_from_dcm(C, convention)
    columns = {c: df[c] for c in trajectory.required_columns(2) if c != "orbit_fraction"}
    columns.update(roll_rad=roll, yaw_rad=yaw, pitch_rad=np.unwrap(pitch))
    pd.DataFrame(columns).to_csv(tmp_path / "theirs.csv", index=False)
    cmap = parse_column_map(tomllib.loads(
        f'model = "their_tool"\nangle_convention = "{convention}"\n[columns]\n'
        + "".join(f'{c} = "{c}"\n' for c in columns)
    ))  # fmt: skip
    got = read_external(tmp_path / "theirs.csv", cmap, sc)
    for c in ("roll_rad", "yaw_rad", "pitch_rad"):
        np.testing.assert_allclose(got[c], df[c], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.orbit_fraction, df.orbit_fraction, rtol=1e-15, atol=0)
    assert got.attrs["model_settings"]["angle_convention"] == convention


def test_the_dcm_stack_is_the_frames_dcm():
    """``attitude.dcm_from_schema_angles`` (the vectorised C_BO of the conversion) equals
    ``scenarios.frames.dcm_body_from_orbital`` sample by sample in every convention (to 1e-15: the same products in
    another order)."""
    from comparisons.external.attitude import dcm_from_schema_angles as dcm_stack
    from scenarios.frames import CONVENTIONS, dcm_body_from_orbital

    rng = np.random.default_rng(3)
    r, y, p = rng.uniform(-3, 3, 20), rng.uniform(-1.5, 1.5, 20), rng.uniform(-20, 20, 20)
    for convention in CONVENTIONS:
        stack = dcm_stack(r, y, p, convention)
        for k in range(20):
            np.testing.assert_allclose(stack[k], dcm_body_from_orbital(r[k], y[k], p[k], convention), atol=1e-15)


def test_the_legacy_convention_name_is_the_scenarios_own(exported):
    """``angle_convention = "lips_modi"`` (the map's former single name) and no angle_convention at all both mean
    the scenario's own convention: the angles pass unchanged (bit for bit against a map without the key)."""
    import tomllib

    sc, _, root = exported
    plain = read_external(root / "theirs" / f"{NAME}.csv", parse_column_map(tomllib.loads(MAP)), sc)
    legacy = read_external(root / "theirs" / f"{NAME}.csv",
                           parse_column_map(tomllib.loads('angle_convention = "lips_modi"\n' + MAP)), sc)  # fmt: skip
    for c in ("roll_rad", "yaw_rad", "pitch_rad"):
        np.testing.assert_array_equal(plain[c], legacy[c])
    assert legacy.attrs["model_settings"]["angle_convention"] == sc.attitude.convention


def test_a_stored_judgement_of_an_export_is_refused_once_its_file_or_map_changes(exported, tmp_path, capsys):
    """A certificate of a folder of exports is bound to the bytes of each file and of the map (the folder model's
    fingerprint): certified again into the same folder it is reused while both are unchanged, and refused, named,
    once the export is edited (its pitch scaled by 1.5: then the scenario fails) or the map changes."""
    import shutil

    import pandas as pd

    _, _, root = exported
    folder = tmp_path / "theirs"
    shutil.copytree(root / "theirs", folder)
    cmap = tmp_path / "map.toml"
    cmap.write_text(MAP)
    out = tmp_path / "cert"
    args = ["certify", "their_tool", "--trajectories", str(folder), "--map", str(cmap), "--suites", "analytic",
            "--out", str(out), "--set", SHORT[0], "--no-plots"]  # fmt: skip

    def _log(capsys) -> str:
        captured = capsys.readouterr()
        return captured.out + captured.err

    def verdict() -> str:
        doc = json.loads((out / "conformance.json").read_text())
        return {r["name"]: r["verdict"] for r in doc["results"]}[CERTIFIED]

    assert main(args) == 0 and verdict() == "pass"
    capsys.readouterr()
    assert main(args) == 0
    assert f"{CERTIFIED} vs their_tool: pass (finished earlier with the same identity, reused)" in _log(capsys)
    edited = pd.read_csv(folder / f"{CERTIFIED}.csv")
    edited["pitch"] *= 1.5
    edited.to_csv(folder / f"{CERTIFIED}.csv", index=False)
    assert main(args) == 1 and verdict() == "fail"
    assert f"{CERTIFIED} vs their_tool: the stored result is not reused: model their_tool: code changed" in (
        _log(capsys)
    )
    cmap.write_text(MAP.replace('H_x_Nms = "hx"', 'H_x_Nms = { from = "hx", scale = 1.0 }'))
    main(args)
    assert f"{CERTIFIED} vs their_tool: the stored result is not reused" in _log(capsys)
