"""The studies' model runs on Dask (``comparisons.schedule.prefetch``, ``xval paper --workers``)."""

from __future__ import annotations

import pandas as pd

import scenarios
from comparisons.cache import run_model
from comparisons.schedule import prefetch


def test_prefetch_fills_the_cache_with_the_serial_trajectories(tmp_path):
    """Jobs run on two Dask worker processes land in the cache; a study's run_model then reads them (cache hits),
    and they equal the serial, in-process trajectories exactly (the same code on the same input: no tolerance).
    Duplicates run once, a cached job is not rerun, and workers = 0 runs nothing ahead."""
    jobs = [
        ("reference", scenarios.load("gg_pitch_impulse_fixed_rigid", ["output.duration_orbits=0.1"])),
        ("reference", scenarios.load("gg_roll_impulse_fixed_rigid", ["output.duration_orbits=0.1"])),
    ]
    assert prefetch(jobs, tmp_path / "none", workers=0) == {"cached": 0, "run": 0, "failed": 0}
    counts = prefetch([*jobs, jobs[0]], tmp_path / "cache", workers=2, log=lambda m: None)
    assert counts == {"cached": 0, "run": 2, "failed": 0}
    for model, sc in jobs:
        df, hit = run_model(model, sc, tmp_path / "cache")
        assert hit
        serial, _ = run_model(model, sc, None)
        pd.testing.assert_frame_equal(df, serial, check_exact=True)
    assert prefetch(jobs, tmp_path / "cache", workers=2)["cached"] == 2


def test_workers_default_to_one_per_core_unless_the_environment_says(monkeypatch, capsys, tmp_path):
    """``--workers`` left out means one Dask worker per core (issue 14: validate, paper and sweep alike), unless
    ``$XVAL_WORKERS`` sets the default (this test session sets 0 in conftest); a bad value exits 2 naming the
    variable before any work."""
    from comparisons.cli import build_parser, main
    from comparisons.core.executor import WORKERS_ENV, cores, default_workers

    monkeypatch.delenv(WORKERS_ENV, raising=False)
    assert default_workers() is None and cores() >= 1
    for argv in (["validate", "x", "--out", "o"], ["paper", "run"], ["sweep", "s", "--out", "o"]):
        assert build_parser().parse_args(argv).workers is None  # resolved by main: env, else one per core
    monkeypatch.setenv(WORKERS_ENV, "3")
    assert default_workers() == 3
    monkeypatch.setenv(WORKERS_ENV, "many")
    out = tmp_path / "never"
    assert main(["validate", "gg_pitch_impulse_fixed_rigid", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {WORKERS_ENV}: an integer") and not out.exists(), err
