"""Trajectory schema, atomic output files and the xval command line."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import scenarios
from comparisons.cli import main
from reference_model import simulate
from scenarios import trajectory


@pytest.fixture(scope="module")
def short_run():
    sc = scenarios.load("gg_tip_3d_one_boom", ["output.duration_s=600.0", "output.step_s=20.0"])
    return sc, simulate(sc)


def test_reference_trajectory_follows_schema(short_run):
    """Every schema column is present, on the scenario's grid, with the metadata the comparisons need."""
    sc, df = short_run
    trajectory.validate(df, sc, extra_prefix="ref_")
    with pytest.raises(trajectory.TrajectoryError, match="extras"):
        trajectory.validate(df, sc)  # the model's extras are admitted only under its own prefix
    np.testing.assert_array_equal(df.t_s.to_numpy(), sc.times_s())
    assert df.attrs["model"] == "reference" and df.attrs["scenario_hash"] == sc.content_hash
    assert df.orbit_fraction.iloc[-1] == pytest.approx(600.0 / sc.orbit.kepler.period_s)
    assert all(trajectory.column_unit(c) for c in trajectory.required_columns(2))
    assert df.boom1_tip_v_m.iloc[0] == pytest.approx(2 * 0.01 * 100.0)  # mode coordinate 0.01: tip = 2 q L


def test_validate_rejects_broken_trajectories(short_run):
    sc, df = short_run
    with pytest.raises(trajectory.TrajectoryError, match="missing"):
        trajectory.validate(df.drop(columns=["yaw_rad"]), sc, extra_prefix="ref_")
    stray = df.copy()
    stray["mystery"] = 0.0
    with pytest.raises(trajectory.TrajectoryError, match="extras prefixed 'ref_'"):
        trajectory.validate(stray, sc, extra_prefix="ref_")
    shifted = df.copy()
    shifted["t_s"] = shifted["t_s"] + 1.0
    with pytest.raises(trajectory.TrajectoryError, match="grid"):
        trajectory.validate(shifted, sc, extra_prefix="ref_")


def test_write_read_round_trip_is_atomic(short_run, tmp_path):
    """Parquet and meta.json round-trip; no temporary files are left behind."""
    _, df = short_run
    path, meta = trajectory.write(df, tmp_path)
    back = trajectory.read(path)
    pd.testing.assert_frame_equal(back, df, check_exact=True)
    assert json.loads(meta.read_text())["scenario"] == "gg_tip_3d_one_boom"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["meta.json", "trajectory.parquet"]


def test_cli_run_list_show(tmp_path, capsys):
    """xval run writes the trajectory; bad input exits 2 naming the key; list shows the library."""
    out = tmp_path / "run"
    rc = main(["run", "gg_pitch_impulse_fixed_rigid", "--out", str(out), "--quiet", "--set", "output.duration_s=300"])
    assert rc == 0
    df = trajectory.read(out / "trajectory.parquet")
    assert len(df) == 16 and df.attrs["model"] == "reference"
    assert main(["run", "gg_pitch_impulse_fixed_rigid", "--out", str(out), "--set", "booms.*.length_start_m=-1"]) == 2
    assert "booms[1].length_start_m" in capsys.readouterr().err
    assert main(["run", "no_such_scenario", "--out", str(out)]) == 2
    assert main(["list", "--tag", "fig9"]) == 0
    listed = capsys.readouterr().out
    assert "spin_deploy_flexible" in listed and "gg_pitch" not in listed
    assert main(["show", "spin_deploy_rigid"]) == 0


def test_cli_model_failure_keeps_partial_result(tmp_path, capsys):
    """A diverging run exits 1, names the time, and writes the part computed before the failure."""
    rc = main(
        ["run", "spin_deploy_flexible", "--out", str(tmp_path), "--quiet", "--set", "reference.foreshortening=false",
         "--set", "booms.*.length_start_m=35.0", "--set", "booms.*.length_final_m=35.0",
         "--set", "booms.1.tip_v_initial_fraction=0.01", "--set", "output.duration_s=2000"],
    )  # fmt: skip
    assert rc == 1
    assert "t = " in capsys.readouterr().err
    assert (tmp_path / "partial" / "trajectory.parquet").exists()
    assert not (tmp_path / "trajectory.parquet").exists()


def test_chunk_without_output_times():
    """A deployment stop between two output times can leave an integration chunk (1/40 of the run, here 500 s)
    with no output time in it: the stop at 520 s closes the chunk [500, 520) between the outputs at 400 and
    800 s. The run must go on (a sweep found this)."""
    sc = scenarios.load(
        "gg_roll_impulse_deploying_rigid",
        ["output.duration_s=20000.0", "output.step_s=400.0", "booms.*.deploy_rate_mps=0.05",
         "booms.*.length_final_m=26.5"],
    )  # fmt: skip
    df = simulate(sc)
    np.testing.assert_allclose(df.t_s, 400.0 * np.arange(51))
    assert df.boom1_length_m.iloc[-1] == pytest.approx(26.5)
