"""Comparisons: metrics on synthetic signals with known answers, alignment, criteria, reports, gate."""

from __future__ import annotations

import json
import math
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import scenarios
from comparisons.cli import main
from comparisons.core.align import AlignmentError, align, large_excursion_time, wrap_angle
from comparisons.core.gate import failed, gate, update_baselines
from comparisons.core.identity import seal
from comparisons.core.metrics import all_metrics, channel_metrics, dominant_frequency
from comparisons.core.verdict import evaluate, verdict
from scenarios import trajectory
from scenarios.criteria import CriteriaSpec, Limit
from scenarios.model_interface import RunHints


def synthetic(t: np.ndarray, model: str, **channels) -> pd.DataFrame:
    """A one-boom schema trajectory, zero except for the given channels."""
    cols = {c: np.zeros_like(t) for c in trajectory.required_columns(1)}
    cols["t_s"] = t
    cols["orbit_fraction"] = t / 13705.0
    cols["boom1_length_m"] = np.full_like(t, 10.0)
    cols["H_z_Nms"] = np.full_like(t, 2.0)
    cols.update(channels)
    df = pd.DataFrame(cols)
    df.attrs.update(scenario="synthetic", model=model, n_booms=1, problem_hash="p")
    return df


T = np.arange(0.0, 2000.0, 1.0)
W = 2 * np.pi / 100.0  # 20 periods in the record


def test_dominant_frequency_resolves_far_below_the_bin():
    """Zero-padded, parabola-refined FFT peak: a 100 s sinusoid over 2000 s is found to 1e-4 (the bin is 5e-2)."""
    w, share = dominant_frequency(T, 0.3 * np.sin(1.0123 * W * T + 0.4) + 0.01 * T / T[-1])
    assert w == pytest.approx(1.0123 * W, rel=1e-4)
    assert share > 0.95


def test_metrics_of_known_phase_shift_and_frequency_offset():
    """b = A sin(w t + 0.1): phase difference 0.1 rad, no frequency difference, max error 2 A sin(0.05);
    a 1 % frequency offset is reported as 1e-2 (to 1e-4). Tolerances from the refinement above."""
    A = 0.2
    a = synthetic(T, "x", pitch_rad=A * np.sin(W * T), boom1_tip_v_m=0.1 * np.sin(W * T))
    b = synthetic(T, "y", pitch_rad=A * np.sin(W * T + 0.1), boom1_tip_v_m=0.1 * np.sin(1.01 * W * T))
    al = align(a, b, math.radians(60), ("roll_rad", "yaw_rad"))
    m = channel_metrics(al, "pitch_rad")
    assert m.oscillatory
    assert m.phase_rad == pytest.approx(0.1, abs=2e-3)
    assert m.frequency_rel == pytest.approx(0.0, abs=1e-4)
    assert m.max_abs == pytest.approx(2 * A * math.sin(0.05), rel=1e-3)
    assert m.normalized == pytest.approx(m.max_abs / A, rel=1e-3)
    assert m.rms == pytest.approx(2 * A * math.sin(0.05) / math.sqrt(2), rel=2e-2)
    assert m.peak_rel < 1e-3, "a pure phase shift leaves the amplitude unchanged"
    tip = channel_metrics(al, "boom1_tip_v_m")
    assert tip.frequency_rel == pytest.approx(0.01, abs=1e-4)
    assert channel_metrics(al, "roll_rad").normalized == 0.0
    assert not channel_metrics(al, "roll_rad").oscillatory


def test_large_excursion_and_window():
    """Roll crossing 60 deg at t = 1234 s (model b) ends the comparison window there; whether both models have
    the large excursion, and when, is judged."""
    ramp = np.where(T > 1233.5, 2.0, 0.0)
    a = synthetic(T, "x")
    b = synthetic(T, "y", roll_rad=ramp)
    assert large_excursion_time(b, math.radians(60), ("roll_rad",)) == 1234.0
    al = align(a, b, math.radians(60), ("roll_rad", "yaw_rad"))
    assert al.excursion_a_s is None and al.excursion_b_s == 1234.0 and al.window_end_s == 1234.0
    checks = evaluate(CriteriaSpec(), al, all_metrics(al))
    onset = [c for c in checks if c.channel == "large_excursion_time_s"][0]
    assert onset.status == "failed" and "only y" in onset.message
    c = synthetic(T, "z", roll_rad=np.where(T > 1500.5, 2.0, 0.0))
    al2 = align(c, b, math.radians(60), ("roll_rad",))
    onset2 = [k for k in evaluate(CriteriaSpec(), al2, all_metrics(al2)) if k.channel == "large_excursion_time_s"][0]
    assert onset2.value == pytest.approx(267.0) and onset2.status == "passed"


def test_alignment_refuses_mismatched_grids_and_wraps_angles():
    """Different grids or scenarios are refused (never interpolated); an angle difference across +-pi is small."""
    a = synthetic(T, "x", roll_rad=np.full_like(T, math.pi - 0.01))
    b = synthetic(T, "y", roll_rad=np.full_like(T, -math.pi + 0.01))
    al = align(a, b, 10.0, ("yaw_rad",))
    np.testing.assert_allclose(al.errors.roll_rad, 0.02, atol=1e-12)
    with pytest.raises(AlignmentError, match="length"):
        align(a, synthetic(T[:-1], "y"), 1.0, ("roll_rad",))
    with pytest.raises(AlignmentError, match="differ at sample"):
        align(a, synthetic(T + 0.5, "y"), 1.0, ("roll_rad",))
    other = synthetic(T, "y")
    other.attrs["scenario"] = "else"
    with pytest.raises(AlignmentError, match="different scenarios"):
        align(a, other, 1.0, ("roll_rad",))
    other = synthetic(T, "y")
    other.attrs["problem_hash"] = "q"
    with pytest.raises(AlignmentError, match="physical problem differs"):
        align(a, other, 1.0, ("roll_rad",))
    assert wrap_angle(np.array([3 * math.pi]))[0] == pytest.approx(math.pi)


def test_criteria_scenario_limits_override_defaults():
    """A scenario's [criteria.limits] entry wins over the default for that channel; globs match booms."""
    crit = CriteriaSpec(limits={"pitch_rad": Limit("tight", normalized=0.001), "boom*_tip_v_m": Limit("r", rms=1.0)})
    a = synthetic(T, "x", pitch_rad=0.2 * np.sin(W * T))
    b = synthetic(T, "y", pitch_rad=0.2 * np.sin(W * T + 0.01))
    al = align(a, b, 1.0, ("roll_rad",))
    checks = evaluate(crit, al, all_metrics(al))
    pitch = [c for c in checks if c.channel == "pitch_rad"]
    assert [c.metric for c in pitch] == ["normalized"] and pitch[0].status == "failed"
    assert verdict(checks) == "fail"
    assert [c.metric for c in checks if c.channel == "boom1_tip_v_m"] == ["rms"]


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two reference-model runs of one scenario that differ in a model option (1 vs 2 modes)."""
    root = tmp_path_factory.mktemp("cmp")
    for name, modes in (("a", 2), ("b", 1)):
        args = ["run", "gg_pitch_impulse_fixed_flexible", "--out", str(root / name), "--quiet",
                "--set", "output.duration_orbits=0.3", "--set", f"reference.modes_per_direction={modes}"]  # fmt: skip
        assert main(args) == 0
    return root


def test_compare_round_trip_report_metrics_junit_agree(two_runs):
    """xval compare writes report.md/html, metrics.json and junit.xml that agree with each other and with the
    trajectories (max tip error recomputed here from the parquet files)."""
    out = two_runs / "out"
    rc = main(["compare", str(two_runs / "a" / "trajectory.parquet"), str(two_runs / "b" / "trajectory.parquet"),
               "--out", str(out), "--no-recording"])  # fmt: skip
    doc = json.loads((out / "metrics.json").read_text())
    res = doc["scenarios"]["gg_pitch_impulse_fixed_flexible"]
    assert rc == (0 if res["verdict"] == "pass" else 1)
    a = trajectory.read(two_runs / "a" / "trajectory.parquet")
    b = trajectory.read(two_runs / "b" / "trajectory.parquet")
    expected = float(np.abs(b.boom1_tip_v_m - a.boom1_tip_v_m).max())
    assert res["metrics"]["boom1_tip_v_m"]["max_abs"] == pytest.approx(expected, rel=1e-12)
    suites = ET.parse(out / "junit.xml").getroot()
    cases = suites.findall(".//testcase")
    assert len(cases) == len(res["checks"])
    assert int(suites.find("testsuite").get("failures")) == sum(c["status"] == "failed" for c in res["checks"])
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    assert res["verdict"].upper() in md and "data:image/png;base64," in html
    pair = out / "scenarios" / "gg_pitch_impulse_fixed_flexible" / "vs-reference-B"
    assert (pair / "overlay.png").stat().st_size > 10_000


def test_compare_refuses_different_problems(two_runs, tmp_path):
    assert main(["run", "gg_pitch_impulse_fixed_flexible", "--out", str(tmp_path / "c"), "--quiet",
                 "--set", "output.duration_orbits=0.3", "--set", "hub.mass_kg=200.0"]) == 0  # fmt: skip
    rc = main(["compare", str(two_runs / "a" / "trajectory.parquet"), str(tmp_path / "c" / "trajectory.parquet"),
               "--out", str(tmp_path / "out"), "--no-recording"])  # fmt: skip
    assert rc == 2


def test_gate_passes_on_baseline_and_fails_on_worsened_metric(two_runs, tmp_path):
    """The gate accepts the run its baselines came from and rejects a deliberately worsened metric and a
    verdict flip (in a metrics.json sealed as a run would write it; the same edit by hand is refused, exit 2)."""
    out = two_runs / "out"
    if not (out / "metrics.json").exists():
        main(["compare", str(two_runs / "a" / "trajectory.parquet"), str(two_runs / "b" / "trajectory.parquet"),
              "--out", str(out), "--no-recording"])  # fmt: skip
    base = tmp_path / "baselines"
    update_baselines(out / "metrics.json", base)
    assert not failed(gate(out / "metrics.json", base))
    assert main(["gate", str(out), "--baseline", str(base)]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    worse = json.loads(json.dumps(doc))
    m = worse["scenarios"]["gg_pitch_impulse_fixed_flexible"]["metrics"]["pitch_rad"]
    m["normalized"] = m["normalized"] * 1.5 + 1e-3
    bad_dir = tmp_path / "worse"
    bad_dir.mkdir()
    (bad_dir / "metrics.json").write_text(json.dumps(worse))  # edited by hand: its digest no longer verifies
    assert main(["gate", str(bad_dir), "--baseline", str(base)]) == 2
    (bad_dir / "metrics.json").write_text(json.dumps(seal(worse)))  # as a run with that metric would write it
    findings = gate(bad_dir / "metrics.json", base)
    assert failed(findings) and any(f.status == "worse" and f.channel == "pitch_rad" for f in findings)
    assert main(["gate", str(bad_dir), "--baseline", str(base)]) == 1
    flipped = json.loads(json.dumps(doc))
    baseline_verdict = doc["scenarios"]["gg_pitch_impulse_fixed_flexible"]["verdict"]
    if baseline_verdict == "pass":
        flipped["scenarios"]["gg_pitch_impulse_fixed_flexible"]["verdict"] = "fail"
        (bad_dir / "metrics.json").write_text(json.dumps(seal(flipped)))
        assert any(f.status == "flip" for f in gate(bad_dir / "metrics.json", base))


def test_suites_resolve_to_library_scenarios():
    from scenarios.suites import suite, suite_names

    assert {"quick", "paper", "analytic"} <= set(suite_names())
    paper = suite("paper")
    assert len(paper) >= 20 and all(scenarios.load(e.name).source.startswith("Lips & Modi") for e in paper)
    for entry in suite("quick"):
        assert entry.load().output.duration_s <= 0.51 * 13705
    coarse = suite("paper-coarse")  # a suite-level `set` reaches every entry; an entry's own set wins
    assert sorted(e.name for e in coarse) == sorted(e.name for e in paper)  # each paper case once
    durations = {e.name: e.load().output.duration_s for e in coarse}
    free_vibration = {n for n in durations if n.startswith("gg_tip_")}  # two bending periods: frequencies judged
    assert len(free_vibration) == 6 and all(durations[n] == 2100.0 for n in free_vibration)
    assert all(d == 300.0 for n, d in durations.items() if n not in free_vibration)


def test_suite_with_unknown_key_is_refused(tmp_path, monkeypatch):
    """A misspelt suite key (e.g. `sets`) is an error naming it, not a silently ignored override."""
    import scenarios.suites as suites

    f = tmp_path / "suites.toml"
    f.write_text('[s]\ntags = ["paper"]\nsets = ["output.duration_s=1.0"]\n')
    monkeypatch.setattr(suites, "SUITES_FILE", f)
    with pytest.raises(scenarios.ScenarioError, match="sets"):
        suites.suite("s")


def test_validate_resumes_finished_scenarios(tmp_path, capsys):
    """An interrupted or repeated validate reuses each finished scenario (result.json) instead of rerunning it, and
    reruns one whose result is gone; the trajectory cache is reused across runs."""
    args = ["validate", "gg_pitch_impulse_fixed_rigid", "analytic_pitch_libration", "--out", str(tmp_path),
            "--models", "reference,reference", "--no-recording", "--quiet",
            "--set", "output.duration_s=2000"]  # fmt: skip
    assert main(args) == 0
    capsys.readouterr()
    (tmp_path / "scenarios" / "analytic_pitch_libration" / "vs-reference-B" / "result.json").unlink()
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "gg_pitch_impulse_fixed_rigid vs reference: pass (finished earlier with the same identity, reused)" in out
    assert "analytic_pitch_libration: reference from cache" in out
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["summary"] == {
        "scenarios": 2,
        "passed": 2,
        "incomplete": 0,
        "failed": 0,
        "errors": 0,
        "not_applicable": 0,
    }


def test_validate_without_plots_writes_the_same_verdicts(tmp_path, capsys):
    """``--no-plots`` (CI, where nobody looks at PNGs) writes no PNG and no image into the report, and the same
    checks and metrics as a run with plots: the plots are outputs of the judgement, never inputs to it."""
    common = ["gg_pitch_impulse_fixed_rigid", "--models", "reference,reference", "--no-recording", "--quiet",
              "--set", "output.duration_s=2000"]  # fmt: skip
    docs = {}
    for tag, extra in (("plots", []), ("none", ["--no-plots"])):
        out = tmp_path / tag
        assert main(["validate", *common, "--out", str(out), *extra]) == 0
        pngs = sorted(p.name for p in out.rglob("*.png"))
        assert (pngs == []) == (tag == "none"), pngs
        assert ("data:image/png" in (out / "report.html").read_text()) == (tag == "plots")
        doc = json.loads((out / "metrics.json").read_text())["scenarios"]
        docs[tag] = {n: (r["checks"], r["metrics"], r["verdict"]) for n, r in doc.items()}
    capsys.readouterr()
    assert docs["plots"] == docs["none"]


def test_validate_bad_input_exits_2_before_running(tmp_path, capsys):
    """Bad input (unknown suite, unknown key) exits 2 naming it, and nothing is written."""
    assert main(["validate", "--suite", "nope", "--out", str(tmp_path / "x")]) == 2
    assert "unknown suite" in capsys.readouterr().err
    assert main(["validate", "gg_pitch_impulse_fixed_rigid", "--out", str(tmp_path / "y"), "--set", "orbit.x=1"]) == 2
    assert "orbit.x" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_cache_key_tracks_what_a_model_depends_on():
    """A trajectory cache entry is reused across criteria or text changes and the other model's options, and
    missed when the physics or the model's own options change."""
    from comparisons.cache import cache_key

    base = scenarios.load("gg_pitch_impulse_fixed_flexible")
    same = [
        scenarios.load(base.name, ["criteria.large_excursion_angle_deg=30"]),
        scenarios.load(base.name, ["title='another title'"]),
        scenarios.load(base.name, ["exudyn.step_s=0.5"]),
    ]
    differ = [
        scenarios.load(base.name, ["hub.mass_kg=150.0"]),
        scenarios.load(base.name, ["reference.modes_per_direction=3"]),
    ]
    key = cache_key("reference", base)
    assert all(cache_key("reference", s) == key for s in same)
    assert all(cache_key("reference", s) != key for s in differ)
    assert cache_key("exudyn", scenarios.load(base.name, ["exudyn.step_s=0.5"])) != cache_key("exudyn", base)


def test_resume_redoes_results_of_other_comparison_code(tmp_path, capsys, monkeypatch):
    """A stored result is reused only by the same comparisons code: after a change to the metrics or criteria
    code the scenario is judged again (its trajectories still come from the cache), and the log says why."""
    import comparisons.core.identity as identity

    args = ["validate", "gg_pitch_impulse_fixed_rigid", "--out", str(tmp_path), "--models", "reference,reference",
            "--no-recording", "--quiet", "--set", "output.duration_s=1000"]  # fmt: skip
    assert main(args) == 0
    capsys.readouterr()
    monkeypatch.setattr(identity, "judging_code", lambda: "other comparison code")
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "finished earlier" not in out and "reference from cache" in out
    assert "not reused: the judging code (comparisons/, scenarios/) changed" in out


def test_validate_on_dask_gives_the_serial_results(tmp_path):
    """Each model run of each scenario as one Dask task (2 local workers): the stored results are identical to a
    serial run's but for wall times and cache flags, in the same order, and a rerun reuses them."""
    names = ["gg_pitch_impulse_fixed_rigid", "analytic_pitch_libration", "gg_roll_impulse_fixed_rigid"]
    common = ["--models", "reference,reference", "--no-recording", "--quiet", "--set", "output.duration_s=3000"]

    def results(out):
        doc = json.loads((out / "metrics.json").read_text())
        keep = {}
        for name, r in doc["scenarios"].items():
            r = {k: v for k, v in r.items() if k not in ("wall_time_s", "cached", "digest")}
            keep[name] = r
        return list(doc["scenarios"]), keep

    assert main(["validate", *names, "--out", str(tmp_path / "serial"), *common]) == 0
    assert main(["validate", *names, "--out", str(tmp_path / "dask"), "--workers", "2", *common]) == 0
    order_s, serial = results(tmp_path / "serial")
    order_d, parallel = results(tmp_path / "dask")
    assert order_s == order_d == names
    assert serial == parallel
    assert sorted(p.name for p in (tmp_path / "dask" / "cache" / "reference").iterdir()) == sorted(
        p.name for p in (tmp_path / "serial" / "cache" / "reference").iterdir()
    )


def test_parallel_runs_start_longest_first(monkeypatch):
    """Scheduling (comparisons.schedule.longest_first): the tasks are ordered by the models' own cost estimates,
    longest first, ties in their given order; a model without an estimate, an estimate that raises, NaN, inf or a
    non-positive value count as 1 s (the estimate orders runs, it never stops one)."""
    import dataclasses

    from comparisons import schedule
    from comparisons.core import registry

    real = registry.get("reference")
    estimates = {"a": 5.0, "b": 0.5, "c": float("nan"), "d": 20.0, "e": -3.0, "f": "boom", "g": 5.0, "h": float("inf")}

    def estimate(sc, options):
        value = estimates[sc.name]
        if value == "boom":
            raise RuntimeError("no estimate")
        return value

    specs = {"est": dataclasses.replace(real, name="est", hints=RunHints(cost_estimate_s=estimate)),
             "none": dataclasses.replace(real, name="none", hints=RunHints())}  # fmt: skip
    monkeypatch.setattr(registry, "get", lambda name: specs[name])
    base = scenarios.load("gg_pitch_impulse_fixed_rigid")
    tasks = [("est", dataclasses.replace(base, name=n), None) for n in estimates] + [("none", base, None)]
    order = [(m, sc.name) for m, sc, _ in schedule.longest_first(tasks)]
    assert order == [("est", "d"), ("est", "a"), ("est", "g"), ("est", "c"), ("est", "e"), ("est", "f"),
                     ("est", "h"), ("none", base.name), ("est", "b")]  # fmt: skip


def test_model_cost_estimates_rank_the_library():
    """Both models' cost estimates (RunHints.cost_estimate_s) are finite and positive on every library scenario
    and rank the four-boom spinning deployments above every rigid gravity-gradient case, the ordering that parallel
    validation needs (the estimates are rough: fitted to the paper suite's runs, docs/comparisons.md)."""
    import exudyn_model
    import reference_model

    library = {sc.name: sc for sc in scenarios.list_library()}
    for spec in (reference_model.SPEC, exudyn_model.SPEC):
        costs = {}
        for name, sc in library.items():
            if spec.missing(sc):
                continue
            try:
                costs[name] = spec.hints.cost_estimate_s(sc, spec.options(sc))
            except scenarios.ScenarioError:  # a scenario the model refuses (its run reports it)
                continue
            assert math.isfinite(costs[name]) and costs[name] > 0.0, (spec.name, name)
        spinning = [costs[n] for n in ("spin_deploy_flexible", "spin_deploy_boom1_displaced")]
        rigid = [c for n, c in costs.items() if n.startswith("gg_") and n.endswith("_rigid")]
        assert rigid and min(spinning) > max(rigid), spec.name


def test_every_channel_has_the_documented_floor_of_its_kind():
    """Each compared channel's scale floor comes from its kind in the trajectory schema, never from a substring of its
    name (``"_rad"`` is inside ``"_radps"``, which once floored the body rates at 1e-3 rad/s instead of 1e-6): the
    table of docs/comparisons.md, held channel by channel for six booms."""
    from comparisons.core.align import compared_channels
    from comparisons.core.metrics import scale_floor

    expected = {"roll_rad": 1e-3, "yaw_rad": 1e-3, "pitch_rad": 1e-3,
                "omega_x_radps": 1e-6, "omega_y_radps": 1e-6, "omega_z_radps": 1e-6,
                "H_x_Nms": 1e-4, "H_y_Nms": 1e-4, "H_z_Nms": 1e-4}  # fmt: skip
    for i in range(1, 7):
        expected.update({f"boom{i}_length_m": 1.0, f"boom{i}_tip_v_m": 1e-4, f"boom{i}_tip_w_m": 1e-4})
    assert {c: scale_floor(c) for c in compared_channels(6)} == expected
    assert scale_floor("ref_boom1_axial_m") == 0.0 and scale_floor("boom0_tip_v_m") == 0.0  # not schema columns


def test_a_body_rate_bias_of_a_tenth_of_the_orbital_rate_fails():
    """A bias of 4e-5 rad/s (9 % of the orbital rate) on omega_x of a pitch-only libration, where omega_x is at rest,
    used to pass (normalized 0.04 against the 1e-3 floor of angles); against the rates' own 1e-6 rad/s floor it is
    40 times the peak and fails, while a bias of 1e-8 rad/s (1 % of the floor, round-off level) still passes."""
    sc = scenarios.load("gg_pitch_impulse_fixed_rigid", ["output.duration_orbits=0.25", "output.step_s=20.0"])
    import reference_model
    from comparisons.judge import compare_frames

    a = reference_model.simulate(sc)
    for bias, expected in ((4e-5, "fail"), (1e-8, "pass")):
        b = a.copy()
        b.attrs = dict(a.attrs, model="biased")
        b["omega_x_radps"] = b["omega_x_radps"] + bias
        result = compare_frames(sc, a, b, Path(tempfile.mkdtemp()), recording=False, plots=False)
        rate = next(c for c in result.checks if c["channel"] == "omega_x_radps")
        assert result.verdict == expected and result.metrics["omega_x_radps"]["scale"] == 1e-6, (bias, rate)


def test_a_run_parses_each_model_table_once(tmp_path, monkeypatch, capsys):
    """The contract's options are parsed once per model and table: `xval certify` (its input check, the coverage of
    declared capabilities, the resume check, the identity, the cost estimate and the run) and a second `xval validate`
    into the same folder call the model's parse_options once for the one table they share (ModelSpec.options), and
    the model's simulate receives those parsed options."""
    import dataclasses

    from comparisons.core import registry
    from scenarios import model_interface

    real = registry.get("reference")
    calls, received = [], []

    def parse(table):
        calls.append(dict(table))
        return real.parse_options(table)

    def simulate(scenario, options=None, *, progress=False):
        received.append(options)
        df = real.simulate(scenario, options, progress=progress)
        df.attrs["model"] = "counted"
        return df

    monkeypatch.setattr(registry, "_RUNTIME", dict(registry._RUNTIME))
    monkeypatch.setattr(model_interface, "_PARSED", {})
    registry.register(dataclasses.replace(real, name="counted", parse_options=parse, simulate=simulate))
    suite_file = tmp_path / "s.toml"
    suite_file.write_text('scenarios = ["gg_pitch_impulse_fixed_rigid"]\n')
    args = ["--out", str(tmp_path / "c"), "--quiet", "--no-plots", "--set", "output.duration_s=200"]
    assert main(["certify", "counted", "--suite", str(suite_file), *args]) in (0, 1)
    validate = ["validate", "gg_pitch_impulse_fixed_rigid", "--models", "reference,counted", "--no-recording"]
    assert main([*validate, *args[2:], "--out", str(tmp_path / "v")]) == 0
    assert calls == [{}], calls
    assert received and all(r is received[0] and r is not None for r in received)
