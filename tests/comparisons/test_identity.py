"""A result is bound to what produced it (docs/comparisons.md, "Identity"): nothing stored is reused, gated or believed
unless its identity (scenario content, each model's version, code and options, the judging code, the environment)
matches and its content digest verifies.

The model under test here is a small package written into a temporary folder and registered for the process
(``registry.register``): it runs the reference model and reports its pitch times ``SIGN``. Its source is on disk, so
editing it (``SIGN = -1.0``, a sign bug such as a flipped torque) changes its code fingerprint exactly as an edit of a
real model would. Every expected outcome is exact (a reuse or not, an exit status, a named change): no tolerances.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

import scenarios
from comparisons.cli import main
from comparisons.core import identity, registry

NAME = "gg_pitch_impulse_fixed_rigid"
SHORT = ["--set", "output.duration_orbits=0.1", "--set", "output.step_s=20.0"]
QUIET = ["--no-recording", "--no-plots", "--quiet"]


@pytest.fixture
def plant(tmp_path, monkeypatch):
    """Install (write, import, register) the test model (tests/planted/editable.py); returns a function that
    rewrites it (sign, version)."""
    folder = tmp_path / "site"
    monkeypatch.syspath_prepend(str(folder))
    monkeypatch.syspath_prepend(str(Path(__file__).parents[1] / "planted"))
    monkeypatch.setattr(registry, "_RUNTIME", dict(registry._RUNTIME))
    import editable

    def install(sign: float = 1.0, version: str = "1.0"):
        return editable.install(folder, sign, version)

    install()
    yield install
    sys.modules.pop("plantmodel", None)
    registry.get.cache_clear()


def _validate(out: Path, capsys, *extra: str) -> tuple[int, str]:
    rc = main(["validate", NAME, "--models", "reference,plant", "--out", str(out), *QUIET, *SHORT, *extra])
    return rc, capsys.readouterr().out


def test_a_changed_model_is_judged_again(plant, tmp_path, capsys):
    """A validation rerun into the folder of a good run after the model's code changed (its pitch sign flipped) judges
    it again and fails; the log names the change. Before, the stored PASS was reused (load_result checked the scenario,
    the pair and the comparisons code, never the model's code): exit 0 for a broken model."""
    assert _validate(tmp_path, capsys)[0] == 0  # a good run first
    rc, out = _validate(tmp_path, capsys)
    assert rc == 0 and "finished earlier with the same identity, reused" in out
    plant(sign=-1.0)
    rc, out = _validate(tmp_path, capsys)
    assert "not reused: model plant: code changed" in out
    assert rc == 1 and "FAIL" in out


def test_a_version_bump_alone_is_judged_again(plant, tmp_path, capsys):
    """The model's version is part of its identity: the same code under another version is not reused, named."""
    assert _validate(tmp_path, capsys)[0] == 0
    plant(version="1.1")
    rc, out = _validate(tmp_path, capsys)
    assert rc == 0 and "model plant: version 1.0 -> 1.1" in out and "reused)" not in out


def test_a_model_without_source_is_never_reused(plant, tmp_path, capsys, monkeypatch):
    """A model whose simulate belongs to no importable module (e.g. defined in __main__) cannot be fingerprinted: its
    trajectories are not cached and its results never reused."""
    import dataclasses

    spec = registry.get("plant")

    def simulate(scenario, options=None, *, progress=False):
        return spec.simulate(scenario, options, progress=progress)

    simulate.__module__ = "__main__"
    registry.register(dataclasses.replace(spec, simulate=simulate))
    for _ in range(2):
        rc, out = _validate(tmp_path, capsys)
        assert rc == 0 and "reused)" not in out
    assert "its code cannot be fingerprinted" in out
    assert not (tmp_path / "cache" / "plant").exists()


def test_an_edited_result_is_judged_again(plant, tmp_path, capsys):
    """A hand-edited result.json (checks emptied, worst_normalized -1, the verdict kept) is not believed: its digest
    does not verify, so the pair is judged again and the log says why. Before, it was reused and reported
    'PASS worst -1'."""
    assert _validate(tmp_path, capsys)[0] == 0
    path = tmp_path / "scenarios" / NAME / "vs-plant" / "result.json"
    doc = json.loads(path.read_text())
    doc.update(checks=[], worst_normalized=-1)
    path.write_text(json.dumps(doc))
    rc, out = _validate(tmp_path, capsys)
    assert "not reused: its content digest does not verify" in out and "worst -1" not in out
    assert json.loads(path.read_text())["checks"], "judged again: the checks are back"


def test_an_edited_or_corrupt_cache_entry_is_run_again(plant, tmp_path, capsys):
    """A cached trajectory whose data were edited, or whose file is truncated, is not used: the model runs again and
    the log says why (before, a truncated cache file was a traceback and an edited one was believed)."""
    assert _validate(tmp_path, capsys, "--no-resume")[0] == 0
    cached = next((tmp_path / "cache" / "plant").glob("*.parquet"))
    import pandas as pd

    df = pd.read_parquet(cached)
    df["pitch_rad"] *= -1.0
    df.to_parquet(cached)
    rc, out = _validate(tmp_path, capsys, "--no-resume")
    assert rc == 0 and "cached trajectory not used (its data do not match the digest written with it" in out
    cached.write_bytes(cached.read_bytes()[:100])
    rc, out = _validate(tmp_path, capsys, "--no-resume")
    assert rc == 0 and "cached trajectory not used" in out


def test_two_scenarios_of_one_name_are_refused(tmp_path, capsys):
    """Two scenarios of one name in one run would share a folder, a result and an entry of metrics.json (so of the
    gate): refused before anything runs (exit 2). Before: '2/2 pass' with one entry in metrics.json."""
    rc = main(["validate", NAME, NAME, "--out", str(tmp_path), *QUIET, *SHORT])
    assert rc == 2 and "appears twice in this run" in capsys.readouterr().err
    assert not (tmp_path / "metrics.json").exists()


def test_self_pairs_certify_and_converge_are_refused(tmp_path, capsys):
    """certify MODEL against itself certifies nothing and converge of a model against itself measures nothing: both
    exit 2 naming it (before: CONFORMS, and a convergence table of zeros). validate keeps a self pair, labelled a
    determinism check."""
    assert main(["certify", "reference", "--out", str(tmp_path / "c"), "--suites", "analytic", *SHORT]) == 2
    assert "against itself certifies nothing" in capsys.readouterr().err
    assert main(["converge", NAME, "--models", "reference,reference", "--out", str(tmp_path / "v")]) == 2
    assert "names one model twice" in capsys.readouterr().err
    assert (
        main(["validate", NAME, "--models", "reference,reference", "--out", str(tmp_path / "d"), *QUIET, *SHORT]) == 0
    )
    assert "a determinism check, not a validation" in capsys.readouterr().out


# --------------------------------------------------------------------------- the gate
@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """A two-scenario validation (reference against itself) and its baselines."""
    root = tmp_path_factory.mktemp("gate")
    args = ["validate", NAME, "gg_roll_impulse_fixed_rigid", "--models", "reference,reference", "--out",
            str(root / "run"), *QUIET, "--set", "output.duration_s=600", "--set", "output.step_s=20.0"]  # fmt: skip
    assert main(args) == 0
    assert main(["gate", str(root / "run"), "--baseline", str(root / "base"), "--update"]) == 0
    return root


def test_the_gate_refuses_a_run_of_another_duration(quick_run, tmp_path, capsys):
    """A shorter run of the baseline's scenarios is not evidence for the full-duration baselines: the gate refuses it
    (exit 2) naming the grid and the key. Before, a 60 s run passed the full-duration baseline ('BETTER')."""
    args = ["validate", NAME, "gg_roll_impulse_fixed_rigid", "--models", "reference,reference", "--out",
            str(tmp_path), *QUIET, "--set", "output.duration_s=60", "--set", "output.step_s=20.0"]  # fmt: skip
    assert main(args) == 0
    capsys.readouterr()
    assert main(["gate", str(tmp_path), "--baseline", str(quick_run / "base")]) == 2
    err = capsys.readouterr().err
    assert "another scenario than the baseline" in err and "duration_s 600.0 -> 60.0" in err


def test_the_gate_refuses_an_edited_baseline(quick_run, tmp_path, capsys):
    """A baseline whose scenario hash was edited by hand is refused (exit 2): its digest no longer verifies. Before,
    an edited scenario_hash passed."""
    import shutil

    base = tmp_path / "base"
    shutil.copytree(quick_run / "base", base)
    path = base / f"{NAME}.json"
    doc = json.loads(path.read_text())
    doc["scenario_identity"]["content_hash"] = "0" * 64
    path.write_text(json.dumps(doc))
    assert main(["gate", str(quick_run / "run"), "--baseline", str(base)]) == 2
    assert "digest does not verify" in capsys.readouterr().err
    path.write_text(json.dumps(identity.seal(doc)))  # resealed: still refused, its hash is not its table's
    assert main(["gate", str(quick_run / "run"), "--baseline", str(base)]) == 2
    assert "not the hash of its table" in capsys.readouterr().err
    assert main(["gate", str(quick_run / "run"), "--baseline", str(quick_run / "base")]) == 0


# --------------------------------------------------------------------------- compare
@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two 60 s runs of the flexible Fig. 3 case written by xval run (reference, 2 and 1 modes)."""
    root = tmp_path_factory.mktemp("compare")
    for tag, modes in (("a", 2), ("b", 1)):
        args = ["run", "gg_pitch_impulse_fixed_flexible", "--out", str(root / tag), "--quiet",
                "--set", "output.duration_s=60", "--set", f"reference.modes_per_direction={modes}"]  # fmt: skip
        assert main(args) == 0
    return root


def _compare(runs: Path, out: Path, *extra: str) -> int:
    return main(["compare", str(runs / "a" / "trajectory.parquet"), str(runs / "b" / "trajectory.parquet"),
                 "--out", str(out), "--no-recording", "--no-plots", *extra])  # fmt: skip


def test_compare_rebuilds_the_scenario_its_files_ran(runs, tmp_path):
    """Without --scenario, compare judges the files against the library scenario with the overrides the first file
    records (here output.duration_s=60 and its modes), and metrics.json records that scenario's hash: the file's."""
    assert _compare(runs, tmp_path) in (0, 1)
    doc = json.loads((tmp_path / "metrics.json").read_text())
    result = doc["scenarios"]["gg_pitch_impulse_fixed_flexible"]
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", ["output.duration_s=60", "reference.modes_per_direction=2"])
    import pandas as pd

    assert sc.content_hash == pd.read_parquet(runs / "a" / "trajectory.parquet").attrs["scenario_hash"]
    assert result["identity"]["scenario"]["content_hash"] == sc.content_hash
    assert result["identity"]["scenario"]["grid"]["duration_s"] == 60.0


def test_compare_refuses_files_of_another_scenario_or_grid(runs, tmp_path, capsys):
    """--scenario of another scenario (the rigid case, on flexible-boom files) and --set output.duration_s=30 on 60 s
    files are refused (exit 2) naming the mismatch; nothing is judged. Before, both gave PASS."""
    assert _compare(runs, tmp_path / "x", "--scenario", "gg_pitch_impulse_fixed_rigid") == 2
    assert "is a trajectory of scenario 'gg_pitch_impulse_fixed_flexible', not of 'gg_pitch_impulse_fixed_rigid'" in (
        capsys.readouterr().err)  # fmt: skip
    assert _compare(runs, tmp_path / "y", "--set", "output.duration_s=30") == 2
    err = capsys.readouterr().err
    assert "another problem" in err and "output.duration_s" in err
    assert not (tmp_path / "x" / "metrics.json").exists() and not (tmp_path / "y" / "metrics.json").exists()


def test_a_scenario_name_in_a_file_is_never_a_path(runs, tmp_path, capsys):
    """The scenario named in a trajectory's metadata is looked up in the library only: a file naming another TOML file
    as its scenario is refused (exit 2) and that file is never read. Before, it was loaded and used to judge."""
    import pandas as pd

    other = tmp_path / "other.toml"
    other.write_text(scenarios.library_paths()[NAME].read_text())
    forged = tmp_path / "forged.parquet"
    df = pd.read_parquet(runs / "a" / "trajectory.parquet")
    df.attrs = {"scenario": str(other), "model": "x"}
    df.to_parquet(forged)
    rc = main(["compare", str(forged), str(forged), "--out", str(tmp_path / "o"), "--no-recording"])
    assert rc == 2 and "is never opened as a path" in capsys.readouterr().err


# --------------------------------------------------------------------------- certificates and verify
def _suite_file(tmp_path: Path) -> Path:
    path = tmp_path / "mysuite.toml"
    path.write_text(f'description = "one rigid case"\nscenarios = ["{NAME}"]\n')
    return path


def test_a_certificate_says_how_it_was_made(plant, tmp_path, capsys):
    """conformance.md names the --set overrides (a certificate of runs cut short says so), both models' code
    fingerprints, the judging code and the environment, and a user's own suite file counts (--suite PATH). Before,
    the overrides and the code identity were missing."""
    rc = main(["certify", "plant", "--suite", str(_suite_file(tmp_path)), "--out", str(tmp_path / "c"), "--quiet",
               *SHORT])  # fmt: skip
    assert rc == 0, capsys.readouterr()
    md = (tmp_path / "c" / "conformance.md").read_text()
    assert "output.duration" in md and "output.step" in md
    spec_code = identity.model_code(registry.get("plant"))
    assert spec_code[:16] in md and identity.judging_code()[:16] in md and "numpy" in md
    doc = json.loads((tmp_path / "c" / "conformance.json").read_text())
    assert identity.seal_problem(doc) is None and doc["outcome"] == "CONFORMS"
    assert [c["status"] for c in doc["coverage"] if c["declared"]] == ["passed"]


def test_certify_with_nothing_applicable_gives_no_verdict(plant, tmp_path, capsys):
    """A suite of which nothing is applicable (flexible booms for a rigid model) gives 'no verdict: nothing
    applicable' with the reason, exit 1; before it said DOES NOT CONFORM although its rule was met."""
    flexible = tmp_path / "flexible.toml"
    flexible.write_text('scenarios = ["gg_pitch_impulse_fixed_flexible", "spin_deploy_flexible"]\n')
    rc = main(["certify", "plant", "--suite", str(flexible), "--out", str(tmp_path / "c"), "--quiet", *SHORT])
    out = capsys.readouterr().out
    assert rc == 1 and "NO VERDICT: nothing applicable" in out and "plant lacks flexible_booms" in out


def test_certify_refuses_an_empty_suite_list(tmp_path, capsys):
    """--suites '' names no suite: exit 2, naming --suites (before: exit 1 'DOES NOT CONFORM')."""
    assert main(["certify", "exudyn", "--suites", "", "--out", str(tmp_path)]) == 2
    assert "--suites" in capsys.readouterr().err


def test_verify_a_certificate_end_to_end(plant, tmp_path, capsys):
    """xval verify on a certificate: it holds as written (exit 0); after the model's code changes it does not hold,
    naming the model's part (exit 1), and --rerun judges again with the installed code and reports that the verdicts
    now differ; an edited result is named under documents."""
    cert = tmp_path / "c"
    assert main(["certify", "plant", "--suite", str(_suite_file(tmp_path)), "--out", str(cert), "--quiet", *SHORT]) == 0
    capsys.readouterr()
    assert main(["verify", str(cert)]) == 0
    assert "HOLDS" in capsys.readouterr().out
    plant(sign=-1.0)
    assert main(["verify", str(cert)]) == 1
    out = capsys.readouterr().out
    assert "models        CHANGED" in out and "model plant: code changed" in out
    assert main(["verify", str(cert), "--rerun", "--out", str(tmp_path / "v"), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "0 of 1 verdicts identical" in out
    assert "| pass | fail | NO |" in (tmp_path / "v" / "verify.md").read_text()
    result = next(cert.glob("mysuite/scenarios/*/vs-plant/result.json"))
    doc = json.loads(result.read_text())
    doc["verdict"] = "pass"
    doc["metrics"] = {}
    result.write_text(json.dumps(doc))
    assert main(["verify", str(cert)]) == 1
    assert "documents     CHANGED" in capsys.readouterr().out


def test_verify_a_validation_folder_and_its_evidence(tmp_path, capsys):
    """xval verify on a validation folder: holds (exit 0); a trajectory the verdict was judged on, edited afterwards,
    is named under evidence (exit 1); --rerun of the intact folder reproduces every verdict (exit 0)."""
    run = tmp_path / "run"
    assert main(["validate", NAME, "--models", "reference,reference", "--out", str(run), *QUIET, *SHORT]) == 0
    assert main(["verify", str(run), "--rerun", "--out", str(tmp_path / "v1"), "--quiet"]) == 0
    assert "1 of 1 verdicts identical" in capsys.readouterr().out
    import pandas as pd

    path = run / "scenarios" / NAME / "reference-B.parquet"
    df = pd.read_parquet(path)
    df["pitch_rad"] += 1e-3
    df.to_parquet(path)
    assert main(["verify", str(run)]) == 1
    out = capsys.readouterr().out
    assert "evidence      CHANGED" in out and "reference-B.parquet: changed since it was judged" in out


def test_verify_refuses_what_is_not_a_run_folder(tmp_path, capsys):
    """A folder with neither conformance.json nor metrics.json, a file, and --rerun without --out: exit 2, named."""
    assert main(["verify", str(tmp_path)]) == 2
    assert "neither conformance.json" in capsys.readouterr().err
    assert main(["verify", str(tmp_path / "nope")]) == 2
    assert main(["verify", str(tmp_path), "--rerun"]) == 2
    assert "--out" in capsys.readouterr().err


def test_identity_digests_are_exact():
    """seal / seal_problem: a sealed document verifies; any change of a value, a key or a nested entry does not; the
    digest ignores key order (canonical JSON). trajectory_digest ignores the run's wall time only."""
    import numpy as np
    import pandas as pd

    doc = identity.seal({"b": [1, 2.5, None], "a": {"x": "y"}})
    assert identity.seal_problem(doc) is None
    assert identity.seal_problem(dict(reversed(list(doc.items())))) is None
    for edit in ({"b": [1, 2.5, 0]}, {"a": {"x": "z"}}, {"c": 1}):
        assert identity.seal_problem({**doc, **edit}) is not None
    assert "no content digest" in identity.seal_problem({"a": 1})
    df = pd.DataFrame({"t_s": np.arange(3.0), "pitch_rad": [0.0, 0.1, 0.2]})
    df.attrs = {"model": "m", "wall_time_s": 1.0}
    d0 = identity.trajectory_digest(df)
    df.attrs["wall_time_s"] = 2.0
    assert identity.trajectory_digest(df) == d0
    df.loc[1, "pitch_rad"] = np.nextafter(0.1, 1.0)
    assert identity.trajectory_digest(df) != d0


def test_validate_with_nothing_applicable_says_so(plant, tmp_path, capsys):
    """Every pair not applicable (a rigid-only model on a flexible case): exit 1 with 'no verdict: nothing applicable'
    and the missing capability named on the console (before: exit 1 and '0/1 scenarios pass', no reason)."""
    rc = main(["validate", "gg_pitch_impulse_fixed_flexible", "--models", "reference,plant", "--out", str(tmp_path),
               *QUIET, *SHORT])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 1 and "no verdict: nothing applicable" in out and "plant lacks flexible_booms" in out


def test_certify_names_the_suites_option_in_its_errors(tmp_path, capsys):
    """An unknown suite given to certify --suites is named as --suites (before: '--suite nope')."""
    assert main(["certify", "exudyn", "--suites", "nope", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--suites 'nope': unknown suite" in err
