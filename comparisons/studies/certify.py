"""Conformance of one model against the reference model: ``xval certify MODEL --out DIR``.

Runs the named suites (by default the analytic suite and the paper suite) with the pair (reference, MODEL):
every scenario the model's capabilities cover is compared and judged by its criteria; every other one is
*not applicable*, with the capability it lacks. Writes, beside the ordinary validation reports,
``conformance.md`` and ``conformance.json``: the document a model developer attaches to their own
validation report (what passed, what failed by how much, what was not applicable and why, and the exact
model versions and settings).
"""

from __future__ import annotations

import datetime as dt
import platform
from collections.abc import Callable
from pathlib import Path

from comparisons.core import registry
from comparisons.core.jsonio import dumps
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR, FAIL, INCOMPLETE, NOT_APPLICABLE, PASS
from comparisons.outputs.report import Column, md_table, md_text, summary_counts, write_reports
from comparisons.runner import validate_scenarios
from scenarios.atomic import atomic_write_bytes
from scenarios.model_interface import CAPABILITIES

DEFAULT_SUITES = ("analytic", "paper")


def _margin(r: ScenarioResult) -> str:
    c = r.worst_check
    if not c or c.get("margin") is None:
        return "-"
    return f"{c['margin']:.3g} ({c['channel']} {c['metric']})"


def _failed_checks(r: ScenarioResult) -> str:
    bad = [c for c in r.checks if c["status"] == "failed"]
    if r.verdict == ERROR:
        return r.error
    return "; ".join(
        f"{c['channel']} {c['metric']}: {c['value']:.4g} > {c['limit']:.4g}"
        if c["value"] is not None
        else f"{c['channel']} {c['metric']}: {c['message']}"
        for c in bad
    )


CONFORMANCE_COLUMNS = [
    Column("suite", lambda sr: sr[0], text=True),
    Column("scenario", lambda sr: sr[1].name, text=True),
    Column("verdict", lambda sr: sr[1].verdict.upper()),
    Column("worst margin (measured / limit)", lambda sr: _margin(sr[1]), text=True),
    Column("failed checks, or why not applicable", lambda sr: _failed_checks(sr[1]) or sr[1].error, text=True),
    Column("source", lambda sr: sr[1].source, text=True),
]


def certify(
    model: str,
    out_dir: Path,
    *,
    suites: tuple[str, ...] = DEFAULT_SUITES,
    reference: str = registry.BUILTIN_MODELS[0],
    overrides: tuple[str, ...] = (),
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict:
    """Validate ``model`` against ``reference`` on ``suites``; returns the conformance document (also written)."""
    from scenarios.suites import suite

    spec = registry.get(model)
    ref_spec = registry.get(reference)
    out_dir = Path(out_dir)
    rows: list[tuple[str, ScenarioResult]] = []
    for name in suites:
        scenarios = [entry.load(overrides) for entry in suite(name)]
        results = validate_scenarios(
            scenarios, out_dir / name, models=(reference, model), recording=False, progress=progress, log=log
        )
        write_reports(results, out_dir / name, f"Conformance of {model}: suite {name}")
        rows += [(name, r) for r in results]
    counts = summary_counts([r for _, r in rows])
    judged = [r for _, r in rows if r.verdict != NOT_APPLICABLE]
    conforms = bool(judged) and all(r.verdict == PASS for r in judged)
    doc = {
        "model": model,
        "model_version": spec.version,
        "model_description": spec.description,
        "capabilities": sorted(spec.capabilities),
        "capabilities_missing": sorted(set(CAPABILITIES) - spec.capabilities),
        "reference": reference,
        "reference_version": ref_spec.version,
        "suites": list(suites),
        "overrides": list(overrides),
        "created_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "machine": f"{platform.machine()}, {platform.system()} {platform.release()}, "
        f"Python {platform.python_version()}",
        "summary": counts,
        "conforms": conforms,
        "results": [{"suite": s, **r.as_dict()} for s, r in rows],
    }
    atomic_write_bytes(out_dir / "conformance.json", (dumps(doc, indent=2) + "\n").encode())
    atomic_write_bytes(out_dir / "conformance.md", conformance_markdown(doc, rows).encode())
    return doc


def conformance_markdown(doc: dict, rows: list[tuple[str, ScenarioResult]]) -> str:
    s = doc["summary"]
    verdict = "CONFORMS" if doc["conforms"] else "DOES NOT CONFORM"
    missing = ", ".join(doc["capabilities_missing"]) or "none"
    out = [
        f"# Conformance of {md_text(doc['model'])} {md_text(doc['model_version'])}: {verdict}",
        "",
        f"Compared with the reference model {md_text(doc['reference'])} {md_text(doc['reference_version'])} on the "
        f"suites {md_text(', '.join(doc['suites']))} of deploying-boom-xval, each scenario judged by its own "
        f"criteria (docs/comparisons.md). Generated {doc['created_utc']} on {md_text(doc['machine'])}.",
        "",
        f"{s['scenarios']} scenarios: {s['passed']} passed, {s['failed']} failed, {s['incomplete']} incomplete, "
        f"{s['errors']} errors, {s['not_applicable']} not applicable. The model conforms when every applicable "
        "scenario passes.",
        "",
        f"Capabilities declared: {md_text(', '.join(doc['capabilities']))}. Not declared (scenarios needing them "
        f"are not applicable): {md_text(missing)}.",
        "",
    ]
    for title, keep in (
        ("Failed, incomplete or errors", lambda r: r.verdict in (FAIL, INCOMPLETE, ERROR)),
        ("Passed", lambda r: r.verdict == PASS),
        ("Not applicable", lambda r: r.verdict == NOT_APPLICABLE),
    ):
        part = [sr for sr in rows if keep(sr[1])]
        if part:
            out += [f"## {title} ({len(part)})", "", md_table(CONFORMANCE_COLUMNS, part), ""]
    out += ["Per-suite reports with every check's evidence: `SUITE/report.html`, `SUITE/report.md`, "
            "`SUITE/junit.xml`.", ""]  # fmt: skip
    return "\n".join(out)
