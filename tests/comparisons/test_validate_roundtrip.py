"""End to end: xval validate with both real models on a short scenario; report, metrics, junit and the rerun
recording are read back and must agree with each other and with the stored trajectories."""

from __future__ import annotations

import json
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import tool

from comparisons.cli import main
from scenarios import trajectory

pytestmark = pytest.mark.exudyn


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    out = tmp_path_factory.mktemp("validate")
    rc = main(["validate", "gg_pitch_impulse_fixed_flexible", "--out", str(out), "--quiet",
               "--set", "output.duration_orbits=0.1", "--set", "output.step_s=20.0"])  # fmt: skip
    return out, rc


def test_validate_outputs_agree(validated):
    """metrics.json verdict <-> exit code <-> junit failures <-> report summary; errors.parquet = b - a."""
    out, rc = validated
    doc = json.loads((out / "metrics.json").read_text())
    res = doc["scenarios"]["gg_pitch_impulse_fixed_flexible"]
    assert doc["models"] == ["reference", "exudyn"]
    assert rc == (0 if res["verdict"] == "pass" else 1)
    junit = ET.parse(out / "junit.xml").getroot()
    assert int(junit.find("testsuite").get("failures")) == sum(c["status"] == "failed" for c in res["checks"])
    assert res["verdict"].upper() in (out / "report.md").read_text()
    case = out / "scenarios" / "gg_pitch_impulse_fixed_flexible"
    a, b, e = (trajectory.read(case / k) for k in ("reference.parquet", "exudyn.parquet", "vs-exudyn/errors.parquet"))
    assert a.attrs["model"] == "reference" and b.attrs["model"] == "exudyn"
    np.testing.assert_array_equal(a.t_s, b.t_s)
    np.testing.assert_allclose(e.pitch_rad, b.pitch_rad - a.pitch_rad, atol=1e-15)
    assert res["metrics"]["pitch_rad"]["max_abs"] == pytest.approx(float(np.abs(e.pitch_rad).max()), rel=1e-12)


def test_recording_matches_trajectories(validated):
    """The .rrd holds both models and the errors on the sim_time timeline with the trajectories' values
    (float64 scalars: exact), and `rerun rrd verify` accepts it."""
    from comparisons.outputs.recording import read_recording_columns

    out, _ = validated
    rrd = out / "gg_pitch_impulse_fixed_flexible.rrd"
    cols = read_recording_columns(rrd)
    case = out / "scenarios" / "gg_pitch_impulse_fixed_flexible"
    files = {"reference": "reference.parquet", "exudyn": "exudyn.parquet", "error": "vs-exudyn/errors.parquet"}
    for key, entity in (
        ("reference", "/reference/pitch_rad"),
        ("exudyn", "/exudyn/pitch_rad"),
        ("error", "/error/pitch_rad"),
    ):
        df = trajectory.read(case / files[key])
        got = cols[entity]
        np.testing.assert_allclose(got.t_s, df.t_s, atol=1e-9)
        value = [c for c in got.columns if c != "t_s"][0]
        np.testing.assert_allclose(got[value].to_numpy(float), df.pitch_rad, rtol=0, atol=0)
    rerun = tool("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    proc = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_converge_reports_shrinking_distance(tmp_path):
    """xval converge refines each model in turn and writes the table and plot; the distance between the models
    must fall from 1 to 2 reference modes (one mode cannot represent the quasi-static load shape: seen 1.2 -> 0.04
    on longer runs)."""
    import csv

    rc = main(["converge", "gg_pitch_impulse_fixed_flexible", "--out", str(tmp_path),
               "--set", "output.duration_s=1500", "--set", "output.step_s=20.0"])  # fmt: skip
    assert rc == 0
    rows = list(csv.DictReader((tmp_path / "convergence.csv").open()))
    studies = {r["study"] for r in rows}
    assert studies == {"reference modes", "exudyn elements", "exudyn time step"}
    modes = {float(r["resolution"]): float(r["distance"]) for r in rows if r["study"] == "reference modes"}
    assert modes[2.0] < 0.5 * modes[1.0]
    assert (tmp_path / "convergence.png").stat().st_size > 5_000
    assert "| reference modes |" in (tmp_path / "convergence.md").read_text()
