"""The pytest plugin (``comparisons.pytest_plugin``, docs/external/pytest-plugin.md), shown working from a throwaway
model repository: a test file marked ``xval_certify`` run by an inner pytest (``pytester``) with ``--junitxml``.

The throwaway model is the reference model's own trajectory (so it passes by construction) with a planted pitch bias
that its options table switches on (``throwmodel.pitch_bias_rad``; 0.01 rad on a libration of about 1 deg, far
beyond any pitch limit), declaring rigid booms only (so a flexible scenario is not applicable to it). The outcomes
are therefore known without the judge: pass without the bias, fail with it, skip on the flexible scenario, fail
(NO VERDICT, fail closed) where nothing is applicable. The external-trajectories path uses a folder of the
reference model's exports under a column map that names every column as it is (it passes; a scenario without a file
is skipped). Every scenario is a rigid analytic case (under half a second of reference model each).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from importlib.metadata import entry_points
from pathlib import Path

import pytest

import comparisons.pytest_plugin.session  # noqa: F401 - imported here, so the inline sessions share its modules
import reference_model
import scenarios
from comparisons.core import registry
from scenarios import trajectory

pytest_plugins = ["pytester"]

ROOT = Path(__file__).resolve().parents[2]
#: load the plugin by its module unless the installed package already registers it (pytest11 entry point)
PLUGIN = [] if any(ep.name == "xval" for ep in entry_points(group="pytest11")) else ["-p", "comparisons.pytest_plugin"]
#: in this process the plugin module is imported already (above), so pytest cannot rewrite its asserts: say nothing
INLINE = ["-W", "ignore::pytest.PytestAssertRewriteWarning", *PLUGIN]

MODEL = """
import math
import reference_model
from scenarios.model_interface import ModelSpec


def parse_options(table):
    for key in table:
        if key != "pitch_bias_rad":
            raise ValueError(f"throwmodel.{key}: unknown key (known: pitch_bias_rad)")
    bias = table.get("pitch_bias_rad", 0.0)
    if isinstance(bias, bool) or not isinstance(bias, (int, float)) or not math.isfinite(bias):
        raise ValueError(f"throwmodel.pitch_bias_rad: a finite number, got {bias!r}")
    return {"pitch_bias_rad": float(bias)}


def simulate(scenario, options=None, *, progress=False):
    options = parse_options(scenario.model_table("throwmodel")) if options is None else options
    df = reference_model.simulate(scenario)
    df["pitch_rad"] = df["pitch_rad"] + options["pitch_bias_rad"]
    df.attrs["model"] = "throwmodel"
    return df


SPEC = ModelSpec(name="throwmodel", version="0.1", description="test only: the reference model, pitch biased",
                 parse_options=parse_options, simulate=simulate, capabilities=frozenset({"rigid_booms"}))
"""

SUITE = """
description = "the throwaway model's gate: one pass, one planted failure, one scenario it does not represent"
scenarios = [
    "analytic_pitch_libration",
    { name = "analytic_roll_yaw_libration", set = ["throwmodel.pitch_bias_rad=0.01"] },
    "analytic_cantilever_modes",
]
"""

FLEXIBLE = """
description = "nothing the throwaway model represents"
scenarios = ["analytic_cantilever_modes"]
"""

EXTERNAL = """
description = "the exported trajectories: one file present, one missing"
scenarios = ["analytic_pitch_libration", "analytic_roll_yaw_libration"]
"""

TESTS = """
import pytest
import throwmodel


@pytest.mark.xval_certify(model="throwmodel:SPEC", suites=["gate.toml"])
def test_gate(xval_scenario):
    assert xval_scenario.name in ("analytic_pitch_libration", "analytic_roll_yaw_libration")


@pytest.mark.xval_certify(model=throwmodel.SPEC, suites="./flexible.toml")
def test_nothing_applicable(xval_scenario):
    pass


@pytest.mark.xval_certify(trajectories="exports", column_map="map.toml", name="my_tool", suites=["external.toml"])
def test_exports(xval_scenario):
    assert xval_scenario.result.models == ("reference", "my_tool")
"""


@pytest.fixture(scope="module")
def exports(tmp_path_factory) -> Path:
    """The reference model's trajectory of analytic_pitch_libration as a CSV of schema columns, and a column map
    naming each column as it is (the exported-trajectories path, without conversions: test_external.py has those)."""
    folder = tmp_path_factory.mktemp("exports")
    sc = scenarios.load("analytic_pitch_libration")
    df = reference_model.simulate(sc)
    columns = trajectory.required_columns(len(sc.booms))
    df[columns].to_csv(folder / f"{sc.name}.csv", index=False)
    lines = ['model = "my_tool"', 'capabilities = ["rigid_booms"]', "[columns]"]
    (folder / "map.toml").write_text("\n".join([*lines, *(f'{c} = "{c}"' for c in columns)]) + "\n")
    return folder


def _repository(pytester: pytest.Pytester, exports: Path) -> None:
    """The throwaway model repository: its model package, its suites, its exports and its test file."""
    pytester.makepyfile(throwmodel=MODEL)
    pytester.syspathinsert()
    (pytester.path / "gate.toml").write_text(SUITE)
    (pytester.path / "flexible.toml").write_text(FLEXIBLE)
    (pytester.path / "external.toml").write_text(EXTERNAL)
    (pytester.path / "exports").mkdir()
    for file in exports.glob("*.csv"):
        (pytester.path / "exports" / file.name).write_bytes(file.read_bytes())
    (pytester.path / "map.toml").write_bytes((exports / "map.toml").read_bytes())
    pytester.makepyfile(test_conformance=TESTS)


def _cases(junit: Path) -> dict[str, ET.Element]:
    return {case.get("name"): case for case in ET.parse(junit).getroot().iter("testcase")}


def test_outcomes_evidence_and_certificates(pytester, exports, monkeypatch):
    """The throwaway repository's own test command (a subprocess: the user's CI) with --junitxml: one item per
    scenario of the markers' suites (ids: the scenario names); the bias-free scenario passes, the planted bias fails
    with the check's evidence (check, measured, limit, margin, reason) as the failure message, the flexible scenario
    is skipped naming the capability the model lacks, a certification with nothing applicable fails (NO VERDICT), the
    exported trajectory passes and the scenario without a file is skipped. The certificates (conformance.json / .md,
    one folder per model) are beside the JUnit report. Run again into the same folder with one item selected (-k),
    the certificate lists that scenario alone."""
    _repository(pytester, exports)
    monkeypatch.setenv("PYTHONPATH", str(ROOT))  # this tree's code, not an installed copy's
    junit = pytester.path / "reports" / "junit.xml"
    result = pytester.runpytest_subprocess(*PLUGIN, f"--junitxml={junit}", "-rA", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=2, failed=2, skipped=2)
    cases = _cases(junit)
    assert sorted(cases) == sorted([
        "test_gate[analytic_pitch_libration]", "test_gate[analytic_roll_yaw_libration]",
        "test_gate[analytic_cantilever_modes]", "test_nothing_applicable[analytic_cantilever_modes]",
        "test_exports[analytic_pitch_libration]", "test_exports[analytic_roll_yaw_libration]",
    ])  # fmt: skip
    failed = cases["test_gate[analytic_roll_yaw_libration]"].find("failure")
    assert failed is not None
    message = failed.get("message")
    assert "analytic_roll_yaw_libration (suite gate): FAIL, throwmodel against reference" in message
    assert "failed: pitch_rad normalized: measured" in message and "limit" in message
    assert "margin" in message and "reason:" in message
    skipped = cases["test_gate[analytic_cantilever_modes]"].find("skipped")
    assert skipped is not None and "flexible_booms" in skipped.get("message")
    closed = cases["test_nothing_applicable[analytic_cantilever_modes]"].find("failure")
    assert closed is not None and "NO VERDICT" in closed.get("message")
    assert cases["test_exports[analytic_pitch_libration]"].find("failure") is None
    no_file = cases["test_exports[analytic_roll_yaw_libration]"].find("skipped")
    assert no_file is not None and "no analytic_roll_yaw_libration.parquet, .csv" in no_file.get("message")

    out = junit.parent / "xval-conformance"
    doc = json.loads((out / "throwmodel" / "conformance.json").read_text())
    assert doc["outcome"] == "DOES NOT CONFORM"
    assert [r["name"] for r in doc["results"]] == [
        "analytic_pitch_libration", "analytic_roll_yaw_libration", "analytic_cantilever_modes"
    ]  # fmt: skip
    assert doc["identity"]["command"][0] == "pytest"
    assert (out / "throwmodel" / "conformance.md").read_text().startswith("# Conformance of throwmodel 0.1")
    assert (out / "throwmodel" / "gate" / "junit.xml").is_file()
    assert json.loads((out / "throwmodel-2" / "conformance.json").read_text())["outcome"].startswith("NO VERDICT")
    assert json.loads((out / "my_tool" / "conformance.json").read_text())["summary"]["passed"] == 1
    result.stdout.fnmatch_lines(["*xval conformance*", "xval certify throwmodel against reference: DOES NOT CONFORM*"])

    again = pytester.runpytest_subprocess(*PLUGIN, f"--xval-out={out}", "-k", "test_gate and pitch", "-p",
                                          "no:cacheprovider")  # fmt: skip
    again.assert_outcomes(passed=1, deselected=5)
    doc = json.loads((out / "throwmodel" / "conformance.json").read_text())
    assert [r["name"] for r in doc["results"]] == ["analytic_pitch_libration"]
    assert [e["scenario"] for s in doc["suites"] for e in s["entries"]] == ["analytic_pitch_libration"]


def test_collection_gives_one_item_per_scenario_and_releases_the_model(pytester, exports):
    """Collected only (no model runs): the ids are the scenario names of each marker's suites, in suite order, the
    model given as 'module:SPEC' and as the ModelSpec object is one registration, and the session's end unregisters
    what it registered (this process's registry is as before)."""
    _repository(pytester, exports)
    before = registry.model_names()
    result = pytester.runpytest(*INLINE, "--co", "-q", "-p", "no:cacheprovider")
    result.stdout.fnmatch_lines([
        "test_conformance.py::test_gate[[]analytic_pitch_libration[]]",
        "test_conformance.py::test_gate[[]analytic_roll_yaw_libration[]]",
        "test_conformance.py::test_gate[[]analytic_cantilever_modes[]]",
        "test_conformance.py::test_nothing_applicable[[]analytic_cantilever_modes[]]",
        "test_conformance.py::test_exports[[]analytic_pitch_libration[]]",
        "test_conformance.py::test_exports[[]analytic_roll_yaw_libration[]]",
    ])  # fmt: skip
    assert result.ret == 0
    assert registry.model_names() == before


BAD_MARKERS = {
    "sutes=: unknown argument": '@pytest.mark.xval_certify(model="throwmodel:SPEC", sutes=["analytic"])',
    "model 'nosuchmodel' is not registered": '@pytest.mark.xval_certify(model="nosuchmodel")',
    "'throwmodel:NOPE' does not load": '@pytest.mark.xval_certify(model="throwmodel:NOPE")',
    "column_map= (their TOML map) together": '@pytest.mark.xval_certify(trajectories="exports")',
    "reference against itself certifies nothing": '@pytest.mark.xval_certify(model="reference")',
    "registered by an installed package": "@pytest.mark.xval_certify(model=dataclasses.replace(reference_model.SPEC, "
    'version="fork"))',
    "suites= 'nosuch': unknown suite": '@pytest.mark.xval_certify(model="throwmodel:SPEC", suites=["nosuch"])',
    "throwmodel.colour: unknown key": '@pytest.mark.xval_certify(model="throwmodel:SPEC", suites=["analytic"], '
    'overrides=["throwmodel.colour=1"])',
}


def test_a_marker_that_cannot_be_used_is_a_collection_error_naming_it(pytester, exports):
    """Each unusable marker (an unknown argument, an unregistered model, a reference that does not load, half of an
    external folder's arguments, the reference certified against itself, a ModelSpec taking an installed model's
    name, an unknown suite, an override the model refuses) is a collection error whose message names what is wrong,
    before any model runs; a marked test without the fixture too; the fixture without the marker fails its item."""
    _repository(pytester, exports)
    for k, marker in enumerate(BAD_MARKERS.values()):
        pytester.makepyfile(**{f"test_bad{k}": f"import dataclasses\nimport pytest\nimport reference_model\n\n\n"
                               f"{marker}\ndef test_x(xval_scenario):\n    pass\n"})  # fmt: skip
    pytester.makepyfile(test_nofixture='import pytest\n\n\n@pytest.mark.xval_certify(model="throwmodel:SPEC")\n'
                        "def test_x():\n    pass\n")  # fmt: skip
    result = pytester.runpytest(*INLINE, "--co", "-p", "no:cacheprovider", *(f"test_bad{k}.py" for k in
                                range(len(BAD_MARKERS))), "test_nofixture.py")  # fmt: skip
    text = result.stdout.str()
    missing = [m for m in BAD_MARKERS if m not in text]
    assert not missing, text
    assert "the test must take the xval_scenario fixture" in text
    assert f"{len(BAD_MARKERS) + 1} errors" in text
    assert "Traceback" not in text
    pytester.makepyfile(test_unmarked="def test_x(xval_scenario):\n    pass\n")
    result = pytester.runpytest(*INLINE, "-p", "no:cacheprovider", "test_unmarked.py")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*xval_scenario: mark the test @pytest.mark.xval_certify*"])


def test_unused_the_plugin_costs_nothing(pytester, monkeypatch):
    """The plugin loads in every session of an environment that installs the suite (this repository's own tests
    among them): importing it imports no module of the suite beyond itself and nothing heavy (numpy, pandas), and a
    session without the marker gets no item, no output folder, no summary section and none of those imports. The
    entry point pyproject.toml declares loads it (pytest finds it in an installed distribution's metadata)."""
    code = (
        "import sys, comparisons.pytest_plugin; print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('numpy', 'pandas', 'scenarios', 'reference_model', 'numba') or (m.startswith('comparisons.') and not "
        "m.startswith('comparisons.pytest_plugin'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    pytester.makepyfile(
        test_plain="import sys\n\n\ndef test_plain():\n    heavy = [m for m in sys.modules if m.split('.')[0] in "
        "('numpy', 'pandas', 'scenarios') or m.startswith('comparisons.studies')]\n    assert heavy == []\n"
    )
    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    result = pytester.runpytest_subprocess(*PLUGIN, "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1)
    assert "xval conformance" not in result.stdout.str()  # no summary section (the header may list the plugin)
    assert not (pytester.path / ".xval").exists()
    with open(ROOT / "pyproject.toml", "rb") as fh:
        declared = tomllib.load(fh)["project"]["entry-points"]["pytest11"]
    assert declared == {"xval": "comparisons.pytest_plugin"}
    # the entry point as an installed distribution declares it (a dist-info folder on the path), and no -p: pytest
    # loads the plugin by itself
    dist = pytester.path / "site" / "xval_probe-0.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: xval-probe\nVersion: 0\n")
    (dist / "entry_points.txt").write_text("[pytest11]\n" + "".join(f"{k} = {v}\n" for k, v in declared.items()))
    monkeypatch.setenv("PYTHONPATH", f"{ROOT}:{dist.parent}")
    help_text = pytester.runpytest_subprocess("--help").stdout.str()
    assert "--xval-out=DIR" in help_text and "--xval-workers=N" in help_text


def _check(channel, metric, value, limit, status, optional=False):
    margin = value / limit if value is not None and limit else None
    return {"channel": channel, "metric": metric, "value": value, "limit": limit, "status": status, "margin": margin,
            "reason": f"why {metric}", "message": f"what {metric}", "optional": optional}  # fmt: skip


def test_result_evidence_names_every_check_that_keeps_a_scenario_from_passing():
    """The failure text (comparisons.outputs.report.result_evidence), on hand-composed results: a pass has none; a
    failure lists its worst margin and each failed check and each required check not evaluated (check, measured,
    limit, margin, what happened, the limit's reason), not the passed ones nor an optional one not evaluated; a model
    failure names the model and the time; not applicable names what is missing. The JUnit error of a model failure
    is the same text."""
    from comparisons.core.result import ScenarioResult
    from comparisons.outputs.report import junit_xml, result_evidence

    checks = [_check("pitch_rad", "normalized", 0.2, 0.05, "failed"), _check("roll_rad", "max_abs", 1e-4, 1e-3,
              "passed"), _check("yaw_rad", "frequency_rel", None, 0.01, "not evaluated"),
              _check("tip", "phase_rad", None, 0.1, "not evaluated", optional=True)]  # fmt: skip
    failed = ScenarioResult("s", "t", "src", "fail", ("reference", "m"), checks=checks, worst_check=checks[0])
    lines = result_evidence(failed)
    assert lines[0] == "worst margin (measured / limit): 4 (pitch_rad normalized)"
    assert lines[1] == ("failed: pitch_rad normalized: measured 0.2, limit 0.05, margin 4; what normalized (reason: "
                        "why normalized)")  # fmt: skip
    assert lines[2].startswith("not evaluated: yaw_rad frequency_rel: measured -, limit 0.01")
    assert len(lines) == 3
    assert result_evidence(ScenarioResult("s", "t", "src", "pass", ("reference", "m"), checks=checks[1:2])) == []
    na = ScenarioResult("s", "t", "src", "not applicable", ("reference", "m"), error="m lacks flexible_booms: ...")
    assert result_evidence(na) == ["not applicable: m lacks flexible_booms: ..."]
    crashed = ScenarioResult("s", "t", "src", "error", ("reference", "m"), error="m failed",
                             failures={"m": {"t_s": 12.5, "message": "diverged", "partial": None}})  # fmt: skip
    assert result_evidence(crashed) == ["m failed at t = 12.5 s: diverged"]
    error = ET.fromstring(junit_xml([crashed], "t")).find(".//error")
    assert error is not None and error.get("message") == "m failed at t = 12.5 s: diverged"


def test_the_command_line_replaces_suites_adds_overrides_and_checks_workers(pytester, exports):
    """--xval-suites replaces every marker's suites (a path from the invocation folder), --xval-set is one more
    override for every scenario (a refused one is a collection error naming it), and --xval-workers outside its
    range is a usage error naming the option; all before any model runs."""
    _repository(pytester, exports)
    result = pytester.runpytest(*INLINE, "--co", "-q", "-p", "no:cacheprovider", "--xval-suites=flexible.toml")
    result.stdout.fnmatch_lines([
        "test_conformance.py::test_gate[[]analytic_cantilever_modes[]]",
        "test_conformance.py::test_nothing_applicable[[]analytic_cantilever_modes[]]",
        "test_conformance.py::test_exports[[]analytic_cantilever_modes[]]",
        "3 tests collected*",
    ])  # fmt: skip
    result = pytester.runpytest(*INLINE, "--co", "-q", "-p", "no:cacheprovider", "--xval-set=output.step_s=-1")
    assert "output.step_s" in result.stdout.str() and result.ret == pytest.ExitCode.INTERRUPTED
    result = pytester.runpytest(*INLINE, "--co", "-q", "-p", "no:cacheprovider", "--xval-workers=-1")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    assert "--xval-workers" in result.stderr.str()
