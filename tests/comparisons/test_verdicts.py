"""Verdicts fail closed and show their evidence; reports escape what scenario files put in them.

The trajectories are short reference-model runs of the rigid Fig. 3 configuration (one pitch libration
period is ~0.58 orbit, so 0.6 orbit holds about one period), compared with themselves or with a copy that
a test corrupts on purpose: the truths are constructed (a NaN placed at a known time, a limit on a channel
that is identically zero), so every expected verdict is exact, with no tolerance.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import reference_model
import scenarios
from comparisons.cli import main
from comparisons.core import verdict as V
from comparisons.core.identity import seal
from comparisons.judge import compare_frames
from comparisons.outputs.report import CHECK_COLUMNS, junit_xml, md_text, report_html, report_markdown, xml_text
from scenarios import trajectory

NAME = "gg_pitch_impulse_fixed_rigid"
SHORT = ("output.duration_orbits=0.6", "output.step_s=20.0")


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """A reference trajectory, a copy that turns NaN after t = 50 s, and their parquet files."""
    root = tmp_path_factory.mktemp("verdicts")
    sc = scenarios.load(NAME, SHORT)
    a = reference_model.simulate(sc)
    b = a.copy()
    b.attrs = dict(a.attrs)
    cols = [c for c in b.columns if c not in ("t_s", "orbit_fraction")]
    b.loc[b.t_s > 50.0, cols] = np.nan
    trajectory.write(a, root / "a")
    trajectory.write(b, root / "nan")
    return sc, a, b, root


def _statuses(result) -> dict[tuple[str, str], str]:
    return {(c["channel"], c["metric"]): c["status"] for c in result.checks}


def test_nan_after_50_s_fails_with_the_time_named(pair, tmp_path):
    """A model that blows up silently (NaN from t = 60 s, the first output after 50 s) fails: the finiteness
    check fails naming the model and the first bad time, and every check on a poisoned channel fails rather
    than being skipped. (Before: 'checks: 15 skipped, 1 passed' and PASS.)"""
    sc, a, b, _ = pair
    result = compare_frames(sc, a, b, tmp_path, recording=False, plots=False)
    assert result.verdict == V.FAIL
    finite = next(c for c in result.checks if (c["channel"], c["metric"]) == V.FINITE_CHECK)
    assert finite["status"] == V.FAILED and "t = 60 s" in finite["message"] and finite["value"] > 0
    pitch = [c for c in result.checks if c["channel"] == "pitch_rad"]
    assert pitch and all(c["status"] == V.FAILED for c in pitch)
    assert not any(c["status"] == "skipped" for c in result.checks)


def test_nan_trajectory_fails_compare_and_the_gate(pair, tmp_path, capsys):
    """Through the command line: xval compare of the clean pair passes and becomes the baseline; the NaN
    trajectory exits 1 with verdict fail, and the gate fails on it (its metrics are unmeasured)."""
    _, _, _, root = pair
    a = str(root / "a" / "trajectory.parquet")
    assert main(["compare", a, a, "--out", str(tmp_path / "clean"), "--no-recording"]) == 0
    assert main(["gate", str(tmp_path / "clean"), "--baseline", str(tmp_path / "base"), "--update"]) == 0
    rc = main(["compare", a, str(root / "nan" / "trajectory.parquet"), "--out", str(tmp_path / "bad"),
               "--no-recording"])  # fmt: skip
    assert rc == 1
    doc = json.loads((tmp_path / "bad" / "metrics.json").read_text())
    assert doc["scenarios"][NAME]["verdict"] == "fail"
    capsys.readouterr()
    assert main(["gate", str(tmp_path / "bad"), "--baseline", str(tmp_path / "base")]) == 1
    out = capsys.readouterr().out
    assert "FLIP" in out and "UNMEASURED" in out and "gate FAILED" in out


def test_a_check_that_cannot_be_evaluated_makes_the_scenario_incomplete(pair, tmp_path):
    """A frequency limit on yaw, which is identically zero in a pitch-only libration, cannot be evaluated: the
    scenario is incomplete (not a pass); the same limit marked optional with a reason passes. A limit naming a
    channel the trajectories do not have is not evaluated either."""
    _, a, _, _ = pair
    limit = ("criteria.limits.yaw_rad.frequency_rel=0.01", "criteria.limits.yaw_rad.reason='yaw must oscillate'")
    sc = scenarios.load(NAME, SHORT + limit)
    result = compare_frames(sc, a, a, tmp_path / "x", recording=False, plots=False)
    assert _statuses(result)[("yaw_rad", "frequency_rel")] == V.NOT_EVALUATED
    assert result.verdict == V.INCOMPLETE
    optional = ("criteria.limits.yaw_rad.optional=true", "criteria.limits.yaw_rad.optional_reason='planar case'")
    sc = scenarios.load(NAME, SHORT + limit + optional)
    assert compare_frames(sc, a, a, tmp_path / "y", recording=False, plots=False).verdict == V.PASS
    ghost = ("criteria.limits.boom7_tip_v_m.normalized=0.1", "criteria.limits.boom7_tip_v_m.reason='no such boom'")
    sc = scenarios.load(NAME, SHORT + ghost)
    result = compare_frames(sc, a, a, tmp_path / "z", recording=False, plots=False)
    assert _statuses(result)[("boom7_tip_v_m", "normalized")] == V.NOT_EVALUATED
    assert result.verdict == V.INCOMPLETE


def test_incomplete_exits_1_from_validate(tmp_path, capsys):
    """xval validate exits 1 for an incomplete scenario: only PASS is success."""
    args = ["validate", NAME, "--out", str(tmp_path), "--models", "reference,reference", "--no-recording",
            "--quiet", *sum((["--set", s] for s in SHORT), []),
            "--set", "criteria.limits.yaw_rad.frequency_rel=0.01",
            "--set", "criteria.limits.yaw_rad.reason='yaw must oscillate'"]  # fmt: skip
    assert main(args) == 1
    assert "INCOMPLETE" in capsys.readouterr().out


def test_verdict_ladder():
    """fail beats incomplete beats pass; an empty list of checks is incomplete (nothing was shown)."""
    ok = V.Check("c", "normalized", 0.1, 1.0, V.PASSED, "r")
    bad = V.Check("c", "max_abs", 2.0, 1.0, V.FAILED, "r")
    unknown = V.Check("c", "frequency_rel", None, 1.0, V.NOT_EVALUATED, "r")
    excused = V.Check("c", "phase_rad", None, 1.0, V.NOT_EVALUATED, "r", optional=True)
    assert V.verdict([ok]) == V.PASS and V.verdict([ok, excused]) == V.PASS
    assert V.verdict([ok, unknown]) == V.INCOMPLETE and V.verdict([]) == V.INCOMPLETE
    assert V.verdict([ok, unknown, bad]) == V.FAIL
    assert ok.margin == pytest.approx(0.1) and bad.margin == pytest.approx(2.0) and unknown.margin is None


@pytest.mark.parametrize("drift", ["nan", "inf", "-0.1"])
def test_gate_refuses_a_drift_that_is_not_finite_and_nonnegative(pair, tmp_path, drift, capsys):
    """--drift nan used to pass everything, and a negative drift was accepted: both are bad input (exit 2)."""
    _, _, _, root = pair
    a = str(root / "a" / "trajectory.parquet")
    assert main(["compare", a, a, "--out", str(tmp_path / "r"), "--no-recording"]) == 0
    assert main(["gate", str(tmp_path / "r"), "--baseline", str(tmp_path / "b"), "--update"]) == 0
    capsys.readouterr()
    assert main(["gate", str(tmp_path / "r"), "--baseline", str(tmp_path / "b"), f"--drift={drift}"]) == 2
    assert "--drift" in capsys.readouterr().err


def test_gate_fails_closed_on_corrupt_or_incomplete_inputs(pair, tmp_path, capsys):
    """Corrupt metrics.json or baseline: exit 2 naming the file. A null metric, a missing channel, a missing
    scenario: the gate fails (exit 1), each finding named."""
    _, _, _, root = pair
    a = str(root / "a" / "trajectory.parquet")
    run, base = tmp_path / "r", tmp_path / "b"
    assert main(["compare", a, a, "--out", str(run), "--no-recording"]) == 0
    assert main(["gate", str(run), "--baseline", str(base), "--update"]) == 0
    good = (run / "metrics.json").read_text()

    (run / "metrics.json").write_text("{not json")
    capsys.readouterr()
    assert main(["gate", str(run), "--baseline", str(base)]) == 2
    assert "metrics.json" in capsys.readouterr().err

    doc = json.loads(good)
    doc["scenarios"][NAME]["metrics"]["pitch_rad"]["normalized"] = None
    del doc["scenarios"][NAME]["metrics"]["roll_rad"]
    (run / "metrics.json").write_text(json.dumps(doc))  # edited by hand: refused, never believed
    assert main(["gate", str(run), "--baseline", str(base)]) == 2
    assert "digest does not verify" in capsys.readouterr().err
    (run / "metrics.json").write_text(json.dumps(seal(doc)))  # as a run that could not measure them writes it
    assert main(["gate", str(run), "--baseline", str(base)]) == 1
    out = capsys.readouterr().out
    assert re.search(r"UNMEASURED .*pitch_rad", out) and re.search(r"MISSING .*roll_rad", out)

    doc["scenarios"] = {}
    (run / "metrics.json").write_text(json.dumps(seal(doc)))
    assert main(["gate", str(run), "--baseline", str(base)]) == 1
    assert "MISSING" in capsys.readouterr().out

    (run / "metrics.json").write_text(good)
    (base / f"{NAME}.json").write_bytes(b"\xff\xfe not utf-8")
    assert main(["gate", str(run), "--baseline", str(base)]) == 2
    assert f"{NAME}.json" in capsys.readouterr().err
    (base / f"{NAME}.json").write_text(json.dumps({"scenario": NAME, "verdict": "pass"}))
    assert main(["gate", str(run), "--baseline", str(base)]) == 2
    assert "'metrics'" in capsys.readouterr().err


HOSTILE = {
    "title": "<script>alert(1)</script> | pipe\n# heading",
    "source": "<img src=x onerror=alert(2)> `tick` **bold** [link](http://x)",
    "reason": "a | b <b>bold</b>\n## injected",
}


def _md_tables(md: str) -> list[list[str]]:
    """Each Markdown table as its lines (header, rule, rows)."""
    tables, current = [], []
    for line in md.splitlines():
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    return tables + ([current] if current else [])


def _md_cells(line: str) -> int:
    """Cells of a Markdown table row: pipes not escaped by a backslash, minus the outer two."""
    return len(re.findall(r"(?<!\\)\|", line)) - 1


@pytest.fixture(scope="module")
def hostile_results(pair, tmp_path_factory):
    """Results of a scenario whose title, source and criteria reason hold HTML, table and heading syntax, plus
    one failing and one not-evaluated check, and a model failure."""
    _, a, b, _ = pair
    over = [
        ("title", HOSTILE["title"]),
        ("source", HOSTILE["source"]),
        ("criteria.limits.yaw_rad.frequency_rel", 0.01),
        ("criteria.limits.yaw_rad.reason", HOSTILE["reason"]),
    ]
    sc = scenarios.load(NAME, [*SHORT, *over])
    out = tmp_path_factory.mktemp("hostile")
    good = compare_frames(sc, a, a, out, recording=False, plots=False)
    bad = compare_frames(sc, a, b, out / "bad", recording=False, plots=False)
    bad.name = "second"
    return [good, bad]


def test_every_generated_table_row_has_the_headers_cell_count(hostile_results):
    """Markdown and HTML tables: every row has as many cells as its header (the old per-channel table had an
    8-column header over 7-cell rows), with pipes inside the reason text."""
    md = report_markdown(hostile_results, "t")
    tables = _md_tables(md)
    assert len(tables) >= 5  # summary, and checks + channels of each scenario
    for lines in tables:
        n = _md_cells(lines[0])
        assert all(_md_cells(line) == n for line in lines[2:]), lines[0]
    page = report_html(hostile_results, "t", ".")
    for table in re.findall(r"<table.*?</table>", page, flags=re.S):
        n = len(re.findall(r"<th>", table))
        rows = re.findall(r"<tr>(.*?)</tr>", re.search(r"<tbody>(.*)</tbody>", table, re.S).group(1), re.S)
        assert all(len(re.findall(r"<td", row)) == n for row in rows)
    assert [c.header for c in CHECK_COLUMNS][:6] == ["channel", "metric", "limit", "measured", "margin", "verdict"]


def test_reports_show_the_evidence_of_every_check(hostile_results):
    """Each check appears with limit, measured value, margin, verdict and the TOML's reason, in Markdown, HTML
    and JUnit; a JUnit failure says 'measured X > limit Y (reason)'."""
    good, bad = hostile_results
    md = report_markdown(hostile_results, "t")
    assert "not evaluated" in md and "failed" in md and "incomplete" in md.lower()
    check = next(c for c in good.checks if c["channel"] == "pitch_rad" and c["metric"] == "normalized")
    assert f"{check['limit']:.4g}" in md and md_text(check["reason"]) in md
    root = ET.fromstring(junit_xml(hostile_results, "t"))
    failures = [f.get("message") for f in root.iter("failure")]
    assert any(re.match(r"measured .* > limit .* \(", m) for m in failures) or any("non-finite" in m for m in failures)
    assert any(f.get("type") == "not evaluated" for f in root.iter("failure"))
    for case in root.iter("testcase"):
        assert "limit" in case.find("system-out").text


def test_markdown_and_html_escape_scenario_text(hostile_results):
    """Scenario text is shown literally: no raw <script> or <img onerror>, no table cell or heading injected. The
    Markdown escapes with backslashes, never with HTML entities (its source reads as the text: no '&lt;' or
    '&amp;'); rendered by a CommonMark renderer (markdown-it, when installed) it holds no tag of the text."""
    md = report_markdown(hostile_results, "t")
    assert not re.search(r"(?<!\\)<(script|img|b>)", md), "an unescaped tag"
    assert "&lt;" not in md and "&amp;" not in md and "&gt;" not in md
    assert not any(line.startswith("# heading") or line.startswith("## injected") for line in md.splitlines())
    try:
        from markdown_it import MarkdownIt
    except ImportError:
        pass
    else:
        rendered = MarkdownIt("commonmark").enable("table").render(md)
        assert "<script>" not in rendered and "<img src=x" not in rendered and "<b>bold</b>" not in rendered
        assert "&lt;script&gt;alert(1)&lt;/script&gt;" in rendered
    page = report_html(hostile_results, "t", ".")
    assert "<script>" not in page and "<img src=x" not in page and "&lt;script&gt;" in page


def test_junit_is_valid_xml_for_control_characters(hostile_results):
    """A title with an escape character (--title $'bad\\x1btitle') and NUL made junit.xml ill-formed; now it
    parses, with the characters replaced."""
    raw = junit_xml(hostile_results, "bad\x1btitle\x00")
    root = ET.fromstring(raw)
    assert root.get("name") == "bad\ufffdtitle\ufffd"
    assert xml_text("a\x07b\tc\n") == "a\ufffdb\tc\n"


def test_model_failure_keeps_partial_trajectories_in_validate(tmp_path, monkeypatch):
    """A model that fails mid-run: validate records error (not pass), keeps the failed model's partial
    trajectory and the other model's full one in the scenario folder, plots them with the failure time, and
    the report shows the failure table; junit has one error per failed model."""
    import comparisons.cache as cache

    real = cache.simulator("reference")

    class Boom(RuntimeError):
        def __init__(self, partial):
            super().__init__("diverged at t = 100 s")
            self.partial, self.t_s = partial, 100.0

    def failing(sc, options=None, progress=False):
        df = real(sc)
        raise Boom(df[df.t_s <= 100.0].copy())

    monkeypatch.setattr(cache, "simulator", lambda model: failing if model == "exudyn" else real)
    rc = main(["validate", NAME, "--out", str(tmp_path), "--no-recording", "--quiet",
               *sum((["--set", s] for s in SHORT), [])])  # fmt: skip
    assert rc == 1
    case = tmp_path / "scenarios" / NAME
    res = json.loads((case / "vs-exudyn" / "result.json").read_text())
    assert res["verdict"] == "error" and res["failures"]["exudyn"]["t_s"] == 100.0
    partial = trajectory.read(tmp_path / res["failures"]["exudyn"]["partial"])
    assert partial.t_s.max() == pytest.approx(100.0) and len(partial) == 6
    assert (case / "reference.parquet").exists()
    assert (case / "vs-exudyn" / "failure.png").stat().st_size > 5_000
    assert "diverged at t = 100 s" in (tmp_path / "report.md").read_text()
    root = ET.parse(tmp_path / "junit.xml").getroot()
    assert [e.get("message") for e in root.iter("error")][0].startswith("exudyn failed at t = 100 s")


def test_models_that_disagree_on_tumbling_fail(pair, tmp_path):
    """A copy of the rigid pitch libration whose pitch is tripled (peak ~119 deg, past the 90 deg ridge of the
    gravity-gradient potential) tumbles by comparisons.core.motion's angle test; the original librates. The
    tumbling check fails naming the model that tumbles; both motion classes are stored with the result."""
    sc, a, _, _ = pair
    b = a.copy()
    b.attrs = dict(a.attrs)
    b["pitch_rad"] = 3.0 * a["pitch_rad"]
    result = compare_frames(sc, a, b, tmp_path, recording=False, plots=False)
    tumbling = next(c for c in result.checks if c["channel"] == "tumbling_time_s")
    assert tumbling["status"] == V.FAILED and "only reference:B shows tumbling" in tumbling["message"]
    assert result.motion["reference:A"]["kind"] == "bounded libration"
    assert result.motion["reference:B"]["kind"] == "tumbling"
    same = compare_frames(sc, a, a, tmp_path / "same", recording=False, plots=False)
    check = next(c for c in same.checks if c["channel"] == "tumbling_time_s")
    assert check["status"] == V.PASSED and "neither model shows tumbling" in check["message"]
