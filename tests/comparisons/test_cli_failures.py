"""The command line under interrupts and bad output folders: exit codes, messages, nothing half-done.

Subprocess tests send real signals to a real ``xval validate`` (reference model compared with itself, so only
numba's cached kernel runs); the durations are chosen so that the run is still busy when the signal arrives
(~0.5 s of model time per orbit of the rigid case; 40 orbits take far longer than the 3 s wait).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from comparisons.cli import main

NAME = "gg_pitch_impulse_fixed_rigid"
LONG = ["--set", "output.duration_orbits=40", "--set", "output.step_s=20.0"]


def _xval(*args: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from comparisons.cli import main; sys.exit(main(sys.argv[1:]))", *args]


def _start_validate(out: Path) -> subprocess.Popen:
    cmd = _xval("validate", NAME, "--out", str(out), "--models", "reference,reference", "--no-recording", *LONG)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not (out / ".xval.lock").exists() and time.monotonic() < deadline:  # the run holds its folder
        time.sleep(0.1)
    time.sleep(3.0)  # imports done, the model is integrating
    return proc


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_signals_stop_validate_with_the_resume_hint(tmp_path, sig, code, word):
    """SIGINT exits 130 and SIGTERM 143, with the resume hint; the interrupt is never recorded as a model result
    (no result.json with verdict error), and no temporary file is left behind."""
    proc = _start_validate(tmp_path)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert word in err and "resume" in err
    result = tmp_path / "scenarios" / NAME / "vs-reference-B" / "result.json"
    assert not result.exists() or json.loads(result.read_text())["verdict"] != "error"
    assert not [p for p in tmp_path.rglob("*.tmp")]


def test_a_second_validate_into_a_busy_folder_is_refused(tmp_path, capsys):
    """While one validate writes into OUT, a second one exits 2 at once with a message naming the first."""
    proc = _start_validate(tmp_path)
    try:
        assert proc.poll() is None
        rc = main(["validate", NAME, "--out", str(tmp_path), "--models", "reference,reference", "--quiet"])
        assert rc == 2
        err = capsys.readouterr().err
        assert "another xval run" in err and f"pid {proc.pid}" in err
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=120)


def test_out_that_is_a_file_is_refused_before_any_model_runs(tmp_path, capsys, monkeypatch):
    """--out naming a file (or a folder below a file) exits 2 naming --out, and no model is started."""
    import comparisons.cache as cache

    def no_model(model):
        raise AssertionError("a model ran although --out is unusable")

    monkeypatch.setattr(cache, "simulator", no_model)
    f = tmp_path / "file"
    f.write_text("x")
    for out in (f, f / "sub"):
        assert main(["validate", NAME, "--out", str(out), "--quiet"]) == 2
        assert "--out" in capsys.readouterr().err
    assert main(["run", NAME, "--out", str(f), "--quiet"]) == 2


@pytest.mark.parametrize("make", ["missing", "folder", "not_parquet"])
def test_compare_names_an_unreadable_trajectory(tmp_path, capsys, make):
    """xval compare with a missing file, a folder, or a file that is not Parquet: exit 2 naming the file."""
    path = tmp_path / "t.parquet"
    if make == "folder":
        path.mkdir()
    elif make == "not_parquet":
        path.write_bytes(os.urandom(64))
    assert main(["compare", str(path), str(path), "--out", str(tmp_path / "o")]) == 2
    assert str(path) in capsys.readouterr().err


def test_gate_and_paper_name_missing_inputs(tmp_path, capsys):
    """xval gate without a metrics.json, xval paper on a folder that does not exist: exit 2 with the path."""
    assert main(["gate", str(tmp_path), "--baseline", str(tmp_path)]) == 2
    assert "metrics.json" in capsys.readouterr().err
    assert main(["paper", str(tmp_path / "nope")]) == 2
    assert "nope" in capsys.readouterr().err


@pytest.mark.parametrize("make", ["folder", "binary", "bad_toml"])
def test_sweep_names_an_unreadable_spec(tmp_path, capsys, make):
    """xval sweep with a folder, non-UTF-8 bytes or invalid TOML as its spec: exit 2 naming the file, before any
    case runs."""
    spec = tmp_path / "spec.toml"
    if make == "folder":
        spec.mkdir()
    elif make == "binary":
        spec.write_bytes(b"\xff\xfe\x00garbage")
    else:
        spec.write_text("[sweep\nbroken = ")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "0", "--quiet"]) == 2
    assert "spec.toml" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_criteria_channels_must_be_names(capsys):
    """criteria.large_excursion_channels (or its deprecated name instability_channels) holding a list (unhashable) or
    a number: a named error, not a TypeError."""
    for key in ("large_excursion_channels", "instability_channels"):
        for value in ("[['roll_rad']]", "[1]"):
            assert main(["show", NAME, "--set", f"criteria.{key}={value}"]) == 2
            assert f"criteria.{key}" in capsys.readouterr().err


@pytest.mark.parametrize("setting, key", [("basilisk.links_per_boom=0", "basilisk.links_per_boom"),
                                          ("basilisk.nonsense=1", "basilisk.nonsense")])  # fmt: skip
def test_a_models_own_options_are_checked_before_anything_runs(tmp_path, capsys, monkeypatch, setting, key):
    """A model that validates its own options table ([basilisk]) refuses a bad one by key (exit 2) before any
    model runs, and the scenario keeps its own name (a regression: the table loop once overwrote it)."""
    import comparisons.cache as cache

    def no_model(model):
        raise AssertionError("a model ran although its options are invalid")

    monkeypatch.setattr(cache, "simulator", no_model)
    args = ["validate", NAME, "--models", "reference,basilisk", "--set", setting, "--out", str(tmp_path), "--quiet"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert key in err and err.startswith(f"error: {NAME}: ")
