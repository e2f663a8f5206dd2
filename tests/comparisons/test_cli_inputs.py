"""Every bad scenario input given to the `xval` CLI exits 2 with `error: <message naming the key or file>`.

Exercised through ``comparisons.cli.main([...])`` with ``show`` (validation only, no model runs) and, for
suites, ``validate --suite`` (which validates every entry before running anything).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from comparisons.cli import main
from scenarios import library_paths

BASE = "gg_pitch_impulse_fixed_rigid"


def xval(capsys, *argv: str) -> tuple[int, str]:
    rc = main(list(argv))
    err = capsys.readouterr().err
    return rc, err


def refused(capsys, needle: str, *argv: str) -> str:
    """Exit status 2, one `error:` line naming `needle`, no traceback."""
    rc, err = xval(capsys, *argv)
    assert rc == 2, err
    assert err.startswith("error: ") and needle in err, err
    assert "Traceback" not in err
    return err


@pytest.fixture
def scenario_file(tmp_path) -> Path:
    path = tmp_path / "mine.toml"
    path.write_text(library_paths()[BASE].read_text())
    return path


def test_a_valid_file_is_shown(capsys, scenario_file):
    """The baseline: the copied library file validates (exit 0), so each refusal below is the input's doing."""
    rc, err = xval(capsys, "show", str(scenario_file))
    assert rc == 0, err


def test_a_directory_is_refused(capsys, tmp_path):
    """A folder named x.toml, and any folder, is refused naming it (it used to be IsADirectoryError)."""
    folder = tmp_path / "x.toml"
    folder.mkdir()
    refused(capsys, "x.toml: is a folder, not a scenario file", "show", str(folder))
    refused(capsys, f"{tmp_path}: is a folder, not a scenario file", "show", str(tmp_path))


def test_a_non_utf8_file_is_refused(capsys, tmp_path):
    """Bytes that are not UTF-8 are refused naming the file (it used to be UnicodeDecodeError)."""
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    refused(capsys, "latin1.toml: not UTF-8", "show", str(path))


def test_other_suffix_missing_file_and_fifo_are_refused(capsys, tmp_path, scenario_file):
    """An existing file not ending in .toml, a missing .toml path, and a FIFO (reading it would block forever)."""
    txt = tmp_path / "scenario.txt"
    txt.write_text(scenario_file.read_text())
    refused(capsys, "scenario.txt: a scenario file must end in .toml", "show", str(txt))
    refused(capsys, "absent.toml: no such scenario file", "show", str(tmp_path / "absent.toml"))
    refused(capsys, "unknown scenario 'no_such_case'", "show", "no_such_case")
    refused(capsys, "nul.toml: cannot read", "show", str(tmp_path / "x\x00nul.toml"))
    if hasattr(os, "mkfifo"):
        fifo = tmp_path / "pipe.toml"
        os.mkfifo(fifo)
        refused(capsys, "pipe.toml: is a FIFO (named pipe), not a scenario file", "show", str(fifo))


def test_an_unreadable_file_is_refused(capsys, scenario_file, monkeypatch):
    """A permission error while reading is refused naming the file (simulated: the tests may run as root, which
    reads through chmod 000)."""
    real_open = Path.open

    def deny(self, *args, **kwargs):
        if self.name == scenario_file.name:
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(Path, "open", deny)
    refused(capsys, "mine.toml: cannot read the scenario file (Permission denied)", "show", str(scenario_file))


def test_an_oversized_file_and_invalid_toml_are_refused(capsys, tmp_path):
    """Scenario files are a few kB: one above 1 MB is refused before reading; invalid TOML names the file."""
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * 1_100_000 + "\n")
    refused(capsys, "big.toml: 1100003 bytes, more than the 1000000 a scenario file may have", "show", str(big))
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    refused(capsys, "bad.toml: invalid TOML", "show", str(bad))


@pytest.mark.parametrize(
    ("setting", "key"),
    [
        ("name=../../../x", "name"),
        ("name=/etc/passwd", "name"),
        ("name=" + "a" * 300, "name"),
        ('name="a\\u0000b"', "name"),  # a NUL byte through a TOML escape
        ("booms.1.name=a/b", "booms[1].name"),
        ("hub.mass_kg=" + "9" * 400, "hub.mass_kg"),
        ("hub.mass_kg=" + "9" * 5000, "--set hub.mass_kg"),
        ("hub.mass_kg=1e400", "hub.mass_kg"),
        ("hub.inertia_kgm2=[true, true, true]", "hub.inertia_kgm2"),
        ("orbit.earth_radius_m=1e-300", "orbit.earth_radius_m"),
        ("booms.*.deploy_rate_mps=1e300", "booms[1].deploy_rate_mps"),
        ("initial.roll_rate_thetadot=1e300", "initial.roll_rate_thetadot"),
        ("exudyn.elements_per_boom=100000000000", "exudyn.elements_per_boom"),
        ("reference.quadrature_points=100000000000", "reference.quadrature_points"),
    ],
)
def test_bad_settings_exit_2_naming_the_key(capsys, setting, key):
    """Each --set from the issue (unsafe names, 400- and 5000-digit integers, 1e400, booleans as inertia, values
    that divided by zero or hung a model, 71 PiB allocations) exits 2 naming the key."""
    refused(capsys, key, "show", BASE, "--set", setting)


def test_model_breaking_pairs_exit_2(capsys):
    """Settings that only break a model together: a zero-altitude orbit about a 1e-300 m body (ZeroDivisionError),
    a 1e300 s run with 10 samples (the reference model hung)."""
    refused(capsys, "orbit.earth_radius_m", "show", BASE, "--set", "orbit.earth_radius_m=1e-300", "--set",
            "orbit.perigee_altitude_m=0")  # fmt: skip
    refused(capsys, "output.duration_s", "show", BASE, "--set", "output.duration_s=1e300", "--set",
            "output.step_s=1e299")  # fmt: skip


def test_a_bad_name_in_a_file_exits_2(capsys, tmp_path, scenario_file):
    """The name check applies to files too (not only to overrides)."""
    text = scenario_file.read_text().replace(f'name = "{BASE}"', 'name = "../../etc/x"', 1)
    path = tmp_path / "traversal.toml"
    path.write_text(text)
    refused(capsys, "traversal.toml: name:", "show", str(path))


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("s = 3\n", "suite s: expected a table"),
        ("[s]\nscenarios = [{ set = [] }]\n", r"suite s: scenarios[1].name"),
        ('[s]\nscenarios = [{ name = "gg_roll_rate_1p0", set = "x" }]\n', r"suite s: scenarios[1].set"),
        ('[s]\ntags = "paper"\n', "suite s: tags"),
    ],
)
def test_malformed_suites_exit_2(capsys, tmp_path, monkeypatch, text, needle):
    """A malformed suites.toml entry stops `xval validate --suite` with exit 2 before any model runs (it used to
    raise KeyError / TypeError)."""
    import scenarios.suites as suites

    path = tmp_path / "suites.toml"
    path.write_text(text)
    monkeypatch.setattr(suites, "SUITES_FILE", path)
    refused(capsys, needle, "validate", "--suite", "s", "--out", str(tmp_path / "out"), "--quiet")
    assert not (tmp_path / "out").exists()


def test_model_tables_are_checked_by_their_models_before_anything_runs(capsys, tmp_path):
    """The problem statement names no model: a top-level table other than the schema's is the options table of the
    registered model of that name. One that names no model is refused (exit 2, naming the table and the registered
    models); a bad key of a model's table is refused by that model, naming the key, before any model runs (no
    trajectory written); a bound a model places on the whole scenario (the reference model's bending cycles) too."""
    err = refused(capsys, "[colour]", "show", BASE, "--set", "colour.x=1")
    assert "registered" in err and "reference" in err
    out = tmp_path / "run"
    refused(
        capsys, "reference.rtol", "validate", BASE, "--out", str(out), "--no-recording", "--set", "reference.rtol=1"
    )
    assert not list(out.glob("scenarios/*/*.parquet"))
    refused(capsys, "exudyn.colour", "validate", BASE, "--out", str(out), "--no-recording", "--set", "exudyn.colour=1")
    refused(capsys, "booms[1].bending_stiffness_Nm2", "run", "spin_deploy_flexible", "--out", str(tmp_path / "r"),
            "--set", "booms.*.bending_stiffness_Nm2=1e9")  # fmt: skip


def test_help_lists_every_command():
    """The CLI's docstring, shown by ``xval --help``, lists every command the parser takes, in the parser's order."""
    import argparse

    import comparisons.cli as cli

    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    listed = [line.split()[1] for line in cli.__doc__.splitlines() if line.strip().startswith("xval ")]
    assert listed == list(commands)
