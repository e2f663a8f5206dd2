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
from comparisons.core.external import ColumnMapError, parse_column_map, read_external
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


def test_an_external_file_off_the_grid_is_refused(exported, tmp_path):
    """Rows that are not the scenario's output grid (here: every other row dropped) are refused with the row
    count; no interpolation."""
    import tomllib

    import pandas as pd

    sc, _, root = exported
    theirs = pd.read_csv(root / "theirs" / f"{NAME}.csv")
    theirs.iloc[::2].to_csv(tmp_path / "sparse.csv", index=False)
    with pytest.raises(ColumnMapError, match="output grid"):
        read_external(tmp_path / "sparse.csv", parse_column_map(tomllib.loads(MAP)), sc)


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
    assert "flexible_booms" in reasons and "no analytic_pitch_eccentric.parquet or .csv" in reasons
