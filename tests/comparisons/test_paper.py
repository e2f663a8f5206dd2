"""Paper reproduction: claims are computed from stored trajectories, and the doc table is regenerated in place."""

from __future__ import annotations

import math

import pytest

import scenarios
from comparisons.studies.paper import write_paper_pages
from comparisons.studies.paper.claims import CLAIMS
from comparisons.studies.paper.runs import load_runs
from comparisons.studies.paper.table import TABLE_BEGIN, TABLE_END, claims_markdown, evaluate_claims, update_doc
from reference_model import simulate


@pytest.fixture(scope="module")
def stored_run(tmp_path_factory):
    """A validate folder (the reference model against itself) of three paper scenarios (shortened)."""
    from comparisons.runner import validate_scenarios

    root = tmp_path_factory.mktemp("paper")
    names = ("gg_pitch_impulse_fixed_flexible", "gg_pitch_impulse_fixed_rigid", "gg_roll_impulse_fixed_rigid")
    validate_scenarios([scenarios.load(n, ["output.duration_orbits=0.3"]) for n in names], root,
                       models=("reference", "reference"), recording=False, plots=False, progress=False,
                       log=lambda _m: None)  # fmt: skip
    return root


def test_claims_evaluated_from_stored_trajectories(stored_run):
    """Claims with data get numbers and a verdict; claims without a run are 'not decidable'. The numbers are the
    physics of the library's readings (docs/paper-reproduction.md, "Readings of the paper"): peak pitch of the 100 m
    boom near the rigid closed form sin^2 phi_max = I_z / (3 (I_y - I_x)), 35.3 deg with the hub's I22 = 18 about
    the boom axis (0.2 deg: the flexible booms); the roll impulse about the along-track axis couples into yaw
    (~32 deg) but stays below 60 deg and in its well over 0.3 orbit, so neither meaning of the paper's "unstable
    within half an orbit" (4r, 4rt) is met."""
    runs = load_runs(stored_run)
    assert list(runs) == ["reference"]
    rows = {r["id"]: r for r in evaluate_claims(runs)}
    assert len(rows) == len(CLAIMS)
    assert rows["3a"]["values"]["reference"] == pytest.approx(35.3, abs=0.2)
    assert rows["3a"]["verdict"] == "confirmed"
    assert rows["3c"]["values"]["reference"] < 1.0
    assert rows["4r"]["values"]["reference"] == math.inf and rows["4r"]["verdict"] == "contradicted"
    assert rows["4rt"]["values"]["reference"] == math.inf and rows["4rt"]["verdict"] == "contradicted"
    assert "instab" not in rows["4r"]["quantity"] + rows["4rt"]["quantity"]
    assert rows["11"]["verdict"].startswith("not decidable")
    assert rows["4c"]["verdict"].startswith("not decidable")  # the flexible Fig. 4 case is not in this run
    table = claims_markdown(list(rows.values()), ["reference"])
    assert table.count("\n") == len(CLAIMS) + 1


def test_literal_readings_reproduce_the_former_library_numbers():
    """The *_literal scenarios keep the literal readings (roll about the local vertical, I22 = 18 along track, the
    physical tip fraction): the rigid closed form gives 39.6 deg of pitch there (39.7 with the flexible booms,
    0.2 deg), and the roll impulse about the vertical passes 60 deg of roll at 0.215 orbit (two output steps)."""

    sc = scenarios.load("gg_pitch_impulse_fixed_flexible_literal", ["output.duration_orbits=0.3"])
    assert math.degrees(simulate(sc).pitch_rad.abs().max()) == pytest.approx(39.7, abs=0.2)
    from comparisons.studies.paper.runs import SCENARIO_ATTR

    sc = scenarios.load("gg_roll_impulse_fixed_flexible_literal", ["output.duration_orbits=0.3"])
    df = simulate(sc)
    df.attrs[SCENARIO_ATTR] = sc  # the claims' motion classifier reads this scenario, not the library's
    rows = {r["id"]: r for r in evaluate_claims({"reference": {"gg_roll_impulse_fixed_flexible": df}})}
    assert rows["4"]["values"]["reference"] == pytest.approx(0.215, abs=0.002)
    assert rows["4c"]["verdict"] == "contradicted"  # yaw and pitch stay near 1-3 deg: the literal roll barely couples


def test_doc_table_is_replaced_between_markers_only(stored_run, tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text(f"# Title\n\nprose before\n\n{TABLE_BEGIN}\nold table\n{TABLE_END}\n\nprose after\n")
    update_doc(doc, "| new |")
    text = doc.read_text()
    assert "old table" not in text and "| new |" in text
    assert text.startswith("# Title\n\nprose before") and text.endswith("prose after\n")
    paths = write_paper_pages(stored_run, doc)
    assert paths["html"].exists() and (stored_run / "paper" / "fig3.png").exists()
    assert "35.3" in doc.read_text()
    bad = tmp_path / "nomarkers.md"
    bad.write_text("no markers")
    with pytest.raises(ValueError, match="markers"):
        update_doc(bad, "x")


def test_claim_rules_cover_the_paper_figures():
    figures = {c.figure.split()[1].rstrip("abc") for c in CLAIMS}
    assert {"3", "4", "5", "6", "7", "8", "9", "10", "11"} <= {f.rstrip(".") for f in figures}
    assert all(c.statement and c.rule for c in CLAIMS)
    assert len({c.id for c in CLAIMS}) == len(CLAIMS), "claim ids are unique"
    # a 60 deg crossing is a large excursion, never reported as an instability onset (docs/motion.md)
    assert not [c.id for c in CLAIMS if "onset" in c.quantity or "instab" in c.quantity]


def test_choice_study_reports_moving_claims(stored_run, monkeypatch, tmp_path):
    """An alternative choice reruns the model on the scenarios it applies to and lists the claims whose number
    moves: a hub four times heavier leaves the rigid pitch amplitude (inertias unchanged) where it is, while a
    changed pitch impulse obviously moves claim 3a."""
    import comparisons.studies.paper.choices as paper_choices

    choices = [
        ("heavier hub", ["hub.mass_kg=400.0"], "gg_pitch_impulse_fixed_rigid"),
        ("weaker impulse", ["initial.pitch_rate_thetadot=0.5"], "gg_pitch"),
    ]
    monkeypatch.setattr(paper_choices, "CHOICES", choices)
    rows = paper_choices.choice_study(load_runs(stored_run), tmp_path / "cache", log=lambda m: None)
    assert not [r for r in rows if r["choice"] == "heavier hub" and r["claim"] in ("3a", "3c")]
    moved = {r["claim"] for r in rows if r["choice"] == "weaker impulse"}
    assert "3a" in moved
    weak = [r for r in rows if r["choice"] == "weaker impulse" and r["claim"] == "3a"][0]
    assert weak["alternative"] < weak["library"] and weak["verdict_changes"]
    assert "(changes)" in paper_choices.choices_markdown(rows)


@pytest.mark.exudyn
def test_paper_suite_validates_at_coarse_setting(tmp_path):
    """Every paper configuration runs in both models and meets its criteria over its first 300 s, the
    free-vibration cases of Figs. 7-8 over two bending periods (suite ``paper-coarse``, on 2 local Dask workers).
    This is the CI check of the whole paper suite: the deployment phase with its splits, the roll-impulse
    transients and the spinning cases' de-spin are all inside the window. The criteria are each scenario's own
    (their reasons are in the TOMLs); nothing is relaxed for the coarse run. The verdicts are what is judged, so
    the PNG plots are not drawn (``--no-plots``; tests/comparisons/test_comparisons.py shows they do not change a
    verdict)."""
    pytest.importorskip("exudyn")
    import json

    from comparisons.cli import main

    out = tmp_path / "coarse"
    args = ["--out", str(out), "--no-recording", "--no-plots", "--quiet", "--workers", "2"]
    rc = main(["validate", "--suite", "paper-coarse", *args])
    metrics = json.loads((out / "metrics.json").read_text())
    results = metrics["scenarios"]
    assert set(results) == {s.name for s in scenarios.list_library() if "paper" in s.tags}
    failed = {
        name: (r["verdict"], r["worst_channel"], r["error"]) for name, r in results.items() if r["verdict"] != "pass"
    }
    assert not failed
    assert rc == 0 and metrics["summary"]["passed"] == len(results)
    # the free-vibration cases of Figs. 7-8 run two bending periods (2100 s) so that their frequencies are judged
    assert all(r["window_end_s"] <= (2100.0 if n.startswith("gg_tip_") else 300.0) + 1e-9 for n, r in results.items())


def test_paper_pages_refuse_a_trajectory_edited_after_judging(stored_run, tmp_path, capsys):
    """xval paper measures the claims on a run's trajectories only as they were judged: one edited afterwards (its data
    no longer match its result's artifact digest) is refused, exit 2 naming it, and nothing is drawn from it."""
    import shutil

    import pandas as pd

    from comparisons.cli import main

    run = tmp_path / "run"
    shutil.copytree(stored_run, run)
    path = run / "scenarios" / "gg_pitch_impulse_fixed_rigid" / "reference-A.parquet"
    df = pd.read_parquet(path)
    df["pitch_rad"] *= 1.01
    df.to_parquet(path)
    assert main(["paper", str(run), "--quiet"]) == 2
    assert "not the trajectory its result was judged on" in capsys.readouterr().err


def test_figures_draw_every_model_of_a_run_in_its_order(tmp_path):
    """A run of three models (the reference and two copies of it registered for this test, named so that the run's
    order is not the alphabetical one): the figures draw every model, in the run's order, the reference first and
    solid, one line style per model, each in the legend and the title; the page names them all. The claims table keeps
    its columns by name."""
    import dataclasses

    from comparisons.cli import main
    from comparisons.core import registry
    from comparisons.studies.paper.figures import FIGURES, figure, line_style

    real = registry.get("reference")

    def copy_of_reference(name: str):
        def simulate(scenario, options=None, *, progress=False):
            df = real.simulate(scenario, options, progress=progress)
            df.attrs["model"] = name
            return df

        return dataclasses.replace(real, name=name, simulate=simulate)

    order = ["reference", "zeta", "alpha"]
    name = "gg_pitch_impulse_fixed_rigid"
    for m in order[1:]:
        registry.register(copy_of_reference(m))
    try:
        out = tmp_path / "three"
        args = ["--out", str(out), "--set", "output.duration_orbits=0.1", "--no-plots", "--no-recording", "--quiet"]
        assert main(["validate", name, "--models", ",".join(order), *args]) == 0
        runs = load_runs(out)
        assert list(runs) == order
        title, _names, channels = FIGURES["fig3"]
        fig = figure(runs, title, [name], channels)
        for ax in fig.axes:
            lines = ax.get_lines()
            assert [line.get_label() for line in lines] == [f"{name} ({m})" for m in order]
            assert [line.get_linestyle() for line in lines] == ["-", "--", ":"]
        assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == [f"{name} ({m})" for m in order]
        assert fig.axes[0].get_title().endswith("(reference solid, zeta dashed, alpha dotted)")
        assert len({line_style(k) for k in range(10)}) == 10  # a style of its own for every model
        assert main(["paper", str(out), "--quiet"]) == 0
        assert "reproduced by reference, zeta, alpha</h1>" in (out / "paper" / "index.html").read_text()
        assert (
            (out / "paper" / "claims.md")
            .read_text()
            .startswith("| # | figure | paper | measured | alpha | reference | zeta |")
        )
    finally:
        for m in order[1:]:
            registry._RUNTIME.pop(m, None)
        registry.get.cache_clear()
