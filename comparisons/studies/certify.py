"""Conformance of one model against the reference model: ``xval certify MODEL --out DIR``.

Runs the named suites (by default :data:`DEFAULT_SUITES`; a suite may also be a user's own folder or file of
scenarios, ``scenarios.suites.suite_from_path``) with the pair (reference, MODEL): every scenario the model's
capabilities cover is compared and judged by its criteria; every other one is *not applicable*, with the
capability it lacks. Writes, beside the ordinary validation reports, ``conformance.md`` and ``conformance.json``:
the document a model developer attaches to their own validation report (what passed, what failed by how much,
what was not applicable and why, which declared capability each scenario exercised, and how it was made: the
command, the overrides, each model's version, code fingerprint and options, the judging code, the environment).

The outcome (:data:`OUTCOMES`): *conforms* when every applicable scenario passes and every declared capability was
exercised by one of them; *conforms on what was tested* when they pass but a declared capability was exercised by
none (it is listed as untested: nothing vouches for it); *does not conform* when one fails, is incomplete or a
model failed; *no verdict* when nothing was applicable. Only *conforms* exits 0.
"""

from __future__ import annotations

import datetime as dt
import platform
from collections.abc import Callable, Collection
from dataclasses import dataclass
from pathlib import Path

from comparisons.core import identity, registry
from comparisons.core.errors import InputError
from comparisons.core.jsonio import dumps
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR, FAIL, INCOMPLETE, NOT_APPLICABLE, PASS
from comparisons.outputs.report import Column, md_table, md_text, summary_counts, write_reports
from comparisons.runner import validate_scenarios
from scenarios import Scenario, check_safe_name, is_safe_name
from scenarios.atomic import atomic_write_bytes
from scenarios.model_interface import CAPABILITIES, required_capabilities
from scenarios.suites import SuiteEntry, is_suite_path, suite, suite_from_path

DEFAULT_SUITES = ("analytic", "paper", "capabilities")  # with these, every capability is exercised
CONFORMS = "CONFORMS"
CONFORMS_ON_TESTED = "CONFORMS ON WHAT WAS TESTED (declared capabilities untested)"
DOES_NOT_CONFORM = "DOES NOT CONFORM"
NO_VERDICT = "NO VERDICT: nothing applicable"
OUTCOMES = (CONFORMS, CONFORMS_ON_TESTED, DOES_NOT_CONFORM, NO_VERDICT)


@dataclass(frozen=True)
class Suite:
    """One suite of a certification: its label (the folder of its reports), where it came from, its entries."""

    label: str
    source: str  # a built-in suite's name, or the user's path
    entries: tuple[SuiteEntry, ...]

    def scenarios(self, overrides: tuple[str, ...]) -> list[Scenario]:
        return [entry.load(overrides) for entry in self.entries]

    def only(self, names: Collection[str], overrides: tuple[str, ...]) -> Suite:
        """This suite with only the entries whose scenario (loaded with ``overrides``) is named in ``names``."""
        keep = tuple(e for e, sc in zip(self.entries, self.scenarios(overrides)) if sc.name in names)
        return Suite(self.label, self.source, keep)


def resolve_suites(specs: tuple[str, ...], option: str = "--suites") -> list[Suite]:
    """Built-in suite names or paths to a user's own suites (a folder of scenario files, a scenario file, a suite
    file), each checked; two suites of one label are refused (their report folders would collide)."""
    if not specs:
        raise InputError(f"{option}: name at least one suite (xval suites lists them) or give a path to your own")
    out: list[Suite] = []
    for spec in specs:
        if is_suite_path(spec):
            path = Path(spec)
            stem = path.stem if path.suffix == ".toml" else path.name
            label = stem if is_safe_name(stem) else f"suite{len(out) + 1}"
            out.append(Suite(label, str(path), tuple(suite_from_path(path))))
        else:
            out.append(Suite(check_safe_name(spec, option), spec, tuple(suite(spec, option=option))))
    labels = [s.label for s in out]
    if len(set(labels)) != len(labels):
        raise InputError(f"{option}: two suites named {sorted({x for x in labels if labels.count(x) > 1})}")
    return out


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


def capability_coverage(
    declared: frozenset[str], rows: list[tuple[str, ScenarioResult]], needs: dict[str, frozenset[str]]
) -> list[dict]:
    """Per capability of CAPABILITIES: declared or not, the judged scenarios that exercised it (required it) with their
    verdicts, and its status: ``passed`` (every one passed), ``failed``, ``untested`` (declared, exercised by none)
    or ``not declared``."""
    out = []
    for cap in CAPABILITIES:
        used = [(s, r) for s, r in rows if r.verdict != NOT_APPLICABLE and cap in needs.get(r.name, frozenset())]
        if cap not in declared:
            status = "not declared"
        elif not used:
            status = "untested"
        else:
            status = "passed" if all(r.verdict == PASS for _, r in used) else "failed"
        exercised = [{"suite": s, "scenario": r.name, "verdict": r.verdict} for s, r in used]
        out.append({"capability": cap, "declared": cap in declared, "status": status, "scenarios": exercised})
    return out


def outcome(rows: list[tuple[str, ScenarioResult]], coverage: list[dict]) -> tuple[str, str]:
    """The certificate's outcome (one of OUTCOMES) and the reason in words."""
    judged = [r for _, r in rows if r.verdict != NOT_APPLICABLE]
    if not judged:
        reasons = sorted({r.error for _, r in rows if r.error})
        return NO_VERDICT, "no scenario of the suites is applicable to the pair" + (
            f" ({'; '.join(reasons[:3])}{'; ...' if len(reasons) > 3 else ''})" if reasons else ""
        )
    bad = [r for r in judged if r.verdict != PASS]
    if bad:
        return DOES_NOT_CONFORM, f"{len(bad)} of {len(judged)} applicable scenarios do not pass"
    untested = [c["capability"] for c in coverage if c["status"] == "untested"]
    if untested:
        return CONFORMS_ON_TESTED, (
            f"all {len(judged)} applicable scenarios pass, but no applicable scenario exercised the declared "
            f"{', '.join(untested)}: nothing here vouches for {'them' if len(untested) > 1 else 'it'}"
        )
    return CONFORMS, f"all {len(judged)} applicable scenarios pass and every declared capability was exercised"


def certify(
    model: str,
    out_dir: Path,
    *,
    suites: tuple[str, ...] = DEFAULT_SUITES,
    reference: str = registry.DEFAULT_PAIR[0],
    overrides: tuple[str, ...] = (),
    resume: bool = True,
    plots: bool = True,
    progress: bool = True,
    log: Callable[[str], None] = print,
    only: Collection[str] | None = None,
    workers: int | None = 0,
    scheduler: str | None = None,
) -> dict:
    """Validate ``model`` against ``reference`` on ``suites``; returns the conformance document (also written).
    ``plots``: the PNG plots of each report (never a verdict's input). ``only``: the names of the suites' scenarios to
    run (a selection, e.g. the items of a pytest run; ``comparisons.pytest_plugin``): the certificate then lists only
    those entries, and a suite left without one is left out. ``workers``, ``scheduler``: where the model runs go
    (``comparisons.runner.validate_scenarios``; the default 0 runs them here, one after the other)."""
    if model == reference:
        raise InputError(
            f"certify: {model} against itself certifies nothing (it would agree by construction); "
            "give --reference another model (a self pair in xval validate is a determinism check)"
        )
    spec = registry.get(model)
    ref_spec = registry.get(reference)
    resolved = resolve_suites(tuple(suites))
    if only is not None:
        resolved = [part for part in (s.only(frozenset(only), overrides) for s in resolved) if part.entries]
    out_dir = Path(out_dir)
    rows: list[tuple[str, ScenarioResult]] = []
    needs: dict[str, frozenset[str]] = {}
    declared: set[str] = set()  # what the model represents with the options the suites' scenarios give it
    for s in resolved:
        scenarios = s.scenarios(overrides)
        needs.update({sc.name: required_capabilities(sc) for sc in scenarios})
        for sc in scenarios:
            declared |= spec.capabilities_with(spec.options(sc))
        results = validate_scenarios(scenarios, out_dir / s.label, models=(reference, model), recording=False,
                                     plots=plots, resume=resume, progress=progress, log=log, workers=workers,
                                     scheduler=scheduler)  # fmt: skip
        write_reports(results, out_dir / s.label, f"Conformance of {model}: suite {s.source}")
        rows += [(s.label, r) for r in results]
    coverage = capability_coverage(frozenset(declared), rows, needs)
    result, reason = outcome(rows, coverage)
    doc = identity.seal(
        {
            "model": model,
            "model_version": spec.version,
            "model_description": spec.description,
            "capabilities": sorted(declared),
            "capabilities_missing": sorted(set(CAPABILITIES) - declared),
            "reference": reference,
            "reference_version": ref_spec.version,
            "suites": [
                {
                    "label": s.label,
                    "source": s.source,
                    "entries": [{"scenario": e.name, "set": list(e.overrides)} for e in s.entries],
                }
                for s in resolved
            ],  # fmt: skip
            "overrides": list(overrides),
            "created_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "machine": f"{platform.machine()}, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}",
            "identity": {**identity.run_identity(), "models": _model_codes(rows)},
            "summary": summary_counts([r for _, r in rows]),
            "outcome": result,
            "outcome_reason": reason,
            "conforms": result == CONFORMS,
            "coverage": coverage,
            "results": [{"suite": s, **r.as_dict()} for s, r in rows],
        }
    )
    atomic_write_bytes(out_dir / "conformance.json", (dumps(doc, indent=2) + "\n").encode())
    atomic_write_bytes(out_dir / "conformance.md", conformance_markdown(doc, rows).encode())
    return doc


def _model_codes(rows: list[tuple[str, ScenarioResult]]) -> dict[str, dict]:
    """Each model's version and the code fingerprints its results were made with (one, unless a model's fingerprint
    depends on the scenario, as an external folder's files do)."""
    out: dict[str, dict] = {}
    for _, r in rows:
        for ident in (r.identity.get("models") or {}).values():
            entry = out.setdefault(str(ident.get("name")), {"version": ident.get("version"), "code": []})
            code = ident.get("code") or "cannot be fingerprinted"
            if code not in entry["code"]:
                entry["code"].append(code)
    return out


COVERAGE_COLUMNS = [
    Column("capability", lambda c: c["capability"]),
    Column("status", lambda c: c["status"].upper() if c["status"] in ("failed", "untested") else c["status"]),
    Column(
        "exercised by (scenario: verdict)",
        lambda c: ", ".join(f"{x['scenario']}: {x['verdict']}" for x in c["scenarios"]) or "-",
        text=True,
    ),  # fmt: skip
    Column("what it is", lambda c: CAPABILITIES[c["capability"]], text=True),
]


def conformance_markdown(doc: dict, rows: list[tuple[str, ScenarioResult]]) -> str:
    s = doc["summary"]
    missing = ", ".join(doc["capabilities_missing"]) or "none"
    ident = doc["identity"]
    models = ident.get("models", {})
    overrides = ", ".join(f"`{md_text(o)}`" for o in doc["overrides"]) or "none (the scenarios as their suites define)"
    suites = "; ".join(f"{md_text(x['source'])} ({len(x['entries'])} scenarios)" for x in doc["suites"])
    out = [
        f"# Conformance of {md_text(doc['model'])} {md_text(doc['model_version'])}: {doc['outcome']}",
        "",
        f"{md_text(doc['outcome_reason'])}.",
        "",
        f"Compared with the reference model {md_text(doc['reference'])} {md_text(doc['reference_version'])} on the "
        f"suites {suites} of deploying-boom-xval, each scenario judged by its own criteria (docs/comparisons.md). "
        f"Generated {doc['created_utc']} on {md_text(doc['machine'])}.",
        "",
        f"{s['scenarios']} scenarios: {s['passed']} passed, {s['failed']} failed, {s['incomplete']} incomplete, "
        f"{s['errors']} errors, {s['not_applicable']} not applicable. The model conforms when every applicable "
        "scenario passes and every capability it declares was exercised by one of them.",
        "",
        "## How it was made",
        "",
        f"- command: `{md_text(' '.join(ident.get('command', [])))}`",
        f"- overrides applied to every scenario (`--set`): {overrides}",
    ]
    for name in (doc["model"], doc["reference"]):
        m = models.get(name, {})
        codes = ", ".join(f"`{str(c)[:16]}`" for c in m.get("code", [])) or "-"
        out.append(f"- model {md_text(name)}: version {md_text(m.get('version', '?'))}, code fingerprint {codes}")
    env = ident.get("environment", {})
    pkgs = ", ".join(f"{k} {v}" for k, v in sorted((env.get("packages") or {}).items()))
    out += [
        f"- judging code (comparisons/, scenarios/): `{str(ident.get('judging_code', ''))[:16]}`",
        f"- environment: Python {md_text(env.get('python', '?'))} on {md_text(env.get('platform', '?'))}; "
        f"{md_text(pkgs)}",
        "- each result's full identity (scenario table, each model's options) is in `conformance.json`; "
        "`xval verify DIR` checks it against the installed code",
        "",
        "## Capability coverage",
        "",
        f"Declared: {md_text(', '.join(doc['capabilities']))}. Not declared (scenarios needing them are not "
        f"applicable): {md_text(missing)}. A declared capability no applicable scenario exercised is *untested*.",
        "",
        md_table(COVERAGE_COLUMNS, [c for c in doc["coverage"] if c["declared"]]),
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
