"""Parametric sweeps: boundary finder, spec validation, Dask execution, resume, failures."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from comparisons.studies.stability_map import write_maps
from comparisons.studies.sweep import (
    bisect_boundary,
    brackets,
    latin_hypercube,
    load_spec,
    parse_spec,
    read_results,
    run_sweep,
)
from scenarios import ScenarioError

ROOT = Path(__file__).resolve().parents[2]
SMALL = """
base = "analytic_pitch_libration"
models = ["reference"]
set = ["output.duration_s=1200.0", "output.step_s=60.0"]
[grid]
"initial.pitch_deg" = {pitch}
"initial.roll_deg" = [0.0, 1.0]
[outcome]
large_excursion_deg = 45.0
"""


def write_spec(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_bisection_finds_a_known_boundary():
    """Synthetic outcome, unstable above 0.3700: brackets find the flip and bisection narrows it below the
    tolerance while always containing the true boundary, one batch of midpoints per iteration."""
    values = [0.0, 0.25, 0.5, 0.75, 1.0]
    flags = [v > 0.37 for v in values]
    found = brackets(values, flags)
    assert found == [(0.25, 0.5)]
    calls = []

    def oracle(xs):
        calls.append(list(xs))
        return [x > 0.37 for x in xs]

    (lo, hi), = bisect_boundary(oracle, found, [False], tolerance=0.002, max_iterations=20)  # fmt: skip
    assert lo <= 0.37 < hi and hi - lo <= 0.002
    assert len(calls) == int(np.ceil(np.log2(0.25 / 0.002)))
    # a boundary with instability below it (e.g. too slow a deployment) is handled the same way
    (lo, hi), = bisect_boundary(lambda xs: [x < 0.6 for x in xs], [(0.5, 0.75)], [True], 0.01, 20)  # fmt: skip
    assert lo < 0.6 <= hi


def test_latin_hypercube_is_stratified_and_reproducible():
    pts = np.array(latin_hypercube(10, [(0.0, 1.0), (5.0, 7.0)], seed=3))
    assert pts.shape == (10, 2)
    assert sorted(np.floor(pts[:, 0] * 10).astype(int)) == list(range(10)), "one point per stratum"
    assert np.array_equal(pts, np.array(latin_hypercube(10, [(0.0, 1.0), (5.0, 7.0)], seed=3)))


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ('base = "analytic_pitch_libration"\nfoo = 1\n[grid]\n"initial.pitch_deg" = [1.0]', "foo"),
        ('base = "analytic_pitch_libration"', "grid"),
        ('base = "analytic_pitch_libration"\n[grid]\n"initial.pitch_deg" = []', "grid.initial.pitch_deg"),
        ('base = "analytic_pitch_libration"\n[grid]\n"initial.nope_deg" = [1.0]', "initial.nope_deg"),
        ('base = "analytic_pitch_libration"\nmodels = ["abaqus"]\n[grid]\n"initial.pitch_deg" = [1.0]', "models"),
        ('base = "analytic_pitch_libration"\n[grid]\n"initial.pitch_deg" = [1.0]\n[refine]\nparameter = "x"\n'
         'tolerance = 1', "refine.parameter"),
        ('base = "analytic_pitch_libration"\n[grid]\n"initial.pitch_deg" = [1.0]\n[outcome]\n'
         'unstable_if_angle_exceeds_deg = 60.0', "large_excursion_deg"),
        ('base = "analytic_pitch_libration"\n[grid]\n"initial.pitch_deg" = [1.0]\n[outcome]\nboundary = "onset"',
         "outcome.boundary"),
        ('base = "analytic_pitch_libration"\n[grid]\n"initial.pitch_deg" = [1.0]\n[outcome]\nmap = "motion"',
         "outcome.map"),
    ],
)  # fmt: skip
def test_bad_specs_name_the_key(tmp_path, text, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_spec(write_spec(tmp_path / "s.toml", text))


def _comparable(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=["run_time_s", "worker_pid"]).sort_values("case").reset_index(drop=True)


def test_local_cluster_of_two_workers_matches_serial(tmp_path):
    """The same sweep on a Dask local cluster of two worker processes and serially gives identical tables
    (deterministic models, hashed cases); the distributed cases ran in worker processes."""
    spec = load_spec(write_spec(tmp_path / "s.toml", SMALL.format(pitch="[1.0, 20.0, 50.0]")))
    serial = run_sweep(spec, tmp_path / "serial", workers=0, progress=False, log=lambda m: None)
    dist = run_sweep(spec, tmp_path / "dask", workers=2, progress=False, log=lambda m: None)
    assert len(serial) == 6
    pd.testing.assert_frame_equal(_comparable(serial), _comparable(dist))
    assert set(dist.worker_pid) - {os.getpid()}, "cases must run in the workers"
    assert set(serial.worker_pid) == {os.getpid()}
    # 50 deg initial pitch librates in its well and is no large excursion (roll/yaw); outcomes are the trajectory's
    row = serial[(serial["p:initial.pitch_deg"] == 50.0) & (serial["p:initial.roll_deg"] == 0.0)].iloc[0]
    assert row.max_pitch_deg == pytest.approx(50.0, abs=0.5) and not row.tumbling and not row.large_excursion
    assert row.motion == "bounded libration" and row.tumbling_s == np.inf and row.large_excursion_s == np.inf
    paths = write_maps(spec, serial, tmp_path / "serial")
    assert paths["png"].stat().st_size > 5_000 and "stability map" in paths["html"].read_text()


def test_failing_case_is_recorded_not_fatal(tmp_path):
    """A diverging case (no foreshortening on a boom spun above its bending frequency) becomes a failed row with
    the model's reason; the other cases complete."""
    text = """
base = "spin_deploy_flexible"
models = ["reference"]
set = ["booms.*.length_start_m=35.0", "booms.*.length_final_m=35.0", "booms.1.tip_v_initial_fraction=0.01",
       "output.duration_s=600.0", "output.step_s=5.0"]
[grid]
"reference.foreshortening" = [true, false]
"""
    spec = load_spec(write_spec(tmp_path / "f.toml", text))
    table = run_sweep(spec, tmp_path / "out", workers=0, progress=False, log=lambda m: None)
    ok = table[table["p:reference.foreshortening"]]
    bad = table[~table["p:reference.foreshortening"].astype(bool)]
    assert list(ok.status) == ["ok"] and list(bad.status) == ["failed"]
    assert "ReferenceModelError" in bad.reason.iloc[0] and "t = " in bad.reason.iloc[0]


def test_killed_sweep_resumes_without_repeating_cases(tmp_path):
    """Kill a running sweep after some cases finished; the rerun completes the grid, leaves the finished case
    files untouched (same mtime) and says how many it skipped."""
    spec_path = write_spec(tmp_path / "k.toml", SMALL.format(pitch="[1.0, 5.0, 10.0, 20.0, 30.0, 40.0]"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "comparisons.cli", "sweep", str(spec_path), "--out", str(out), "--workers", "0",
           "--quiet"]  # fmt: skip
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / "results").glob("case-*.parquet"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = {p.name: p.stat().st_mtime_ns for p in (out / "results").glob("case-*.parquet")}
    assert 3 <= len(first) < 12, "the kill must land mid-sweep"
    for path in (out / "results").glob("case-*.parquet"):  # every result file that exists is complete
        assert len(pd.read_parquet(path)) == 1
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{len(first)} of 12 cases already done" in done.stdout
    after = {p.name: p.stat().st_mtime_ns for p in (out / "results").glob("case-*.parquet")}
    assert len(after) == 12
    assert all(after[name] == mtime for name, mtime in first.items()), "finished cases must not be redone"
    assert len(read_results(out)) == 12


def test_library_sweep_specs_validate():
    """Every spec of scenarios/sweeps/ validates (base scenario, overrides, refinement parameter)."""
    specs = sorted((ROOT / "scenarios" / "sweeps").glob("*.toml"))
    assert len(specs) >= 3
    for path in specs:
        spec = load_spec(path)
        assert spec.points and spec.refine_parameter in spec.parameters
        assert spec.check_models == ("exudyn",)


def test_parse_spec_rejects_two_designs():
    data = {"base": "analytic_pitch_libration", "grid": {"initial.pitch_deg": [1.0]},
            "sample": {"n": 2, "ranges": {"initial.pitch_deg": [0.0, 1.0]}}}  # fmt: skip
    with pytest.raises(ScenarioError, match="exactly one"):
        parse_spec(data)


def test_sweep_on_an_existing_scheduler(tmp_path):
    """--scheduler ADDRESS: the same sweep runs unchanged on a cluster it did not start (here a separate
    local cluster standing in for a remote one) and gives the serial table."""
    from dask.distributed import LocalCluster

    spec = load_spec(write_spec(tmp_path / "s.toml", SMALL.format(pitch="[1.0, 20.0]")))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = run_sweep(spec, tmp_path / "remote", scheduler=cluster.scheduler_address, progress=False,
                           log=lambda m: None)  # fmt: skip
        assert cluster.scheduler_address.startswith("tcp://")
    serial = run_sweep(spec, tmp_path / "serial", workers=0, progress=False, log=lambda m: None)
    pd.testing.assert_frame_equal(_comparable(remote), _comparable(serial))


def test_refinement_follows_the_tumbling_boundary_not_the_60_deg_crossing(tmp_path):
    """Rigid Fig. 4 configuration at the literal reading (roll about the local vertical, I22 along track: the
    configuration the numbers below were derived for), one orbit, psi'(0) = 0.9 and 1.1 theta': both are large
    excursions (roll past
    60 deg), only 1.1 tumbles (roll out of its well), so the tumbling flag brackets a boundary between them and
    the large-excursion flag does not. Bisected to 0.05 theta', it lies where the rigid-body physics puts it:
    above the one-axis separatrix estimate n sqrt((I_z - I_y)/I_x) = 0.994 theta' minus the bracket (the coupled
    case of psi'(0) = theta' stays bounded for two orbits, tests/comparisons/test_motion.py) and below 1.1."""
    text = """
base = "gg_roll_impulse_fixed_rigid"
set = ["output.duration_orbits=1.0", "output.step_s=20.0", 'attitude.convention="roll_x0_yaw_y_pitch_z"',
       "hub.inertia_kgm2=[1535.0, 18.0, 1535.0]"]
[grid]
"initial.roll_rate_thetadot" = [0.9, 1.1]
[outcome]
boundary = "tumbling"
[refine]
parameter = "initial.roll_rate_thetadot"
tolerance = 0.05
"""
    spec = load_spec(write_spec(tmp_path / "r.toml", text))
    table = run_sweep(spec, tmp_path / "out", workers=0, progress=False, log=lambda m: None)
    grid = table[table["p:initial.roll_rate_thetadot"].isin([0.9, 1.1])].set_index("p:initial.roll_rate_thetadot")
    assert list(grid.large_excursion) == [True, True] and list(grid.tumbling) == [False, True]
    assert grid.loc[1.1, "tumbling_test"].startswith("angle: roll")
    assert 0.0 < grid.loc[0.9, "large_excursion_orbits"] < 1.0 and grid.loc[0.9, "motion"] == "bounded libration"
    boundary = pd.read_csv(tmp_path / "out" / "boundary.csv")
    assert len(boundary) == 1 and boundary.flag.iloc[0] == "tumbling" and not boundary.tumbling_below.iloc[0]
    assert 0.94 <= boundary.lower.iloc[0] < boundary.upper.iloc[0] <= 1.1 and boundary.resolution.iloc[0] <= 0.05
    paths = write_maps(spec, table, tmp_path / "out")
    assert paths["png"].stat().st_size > 5_000
