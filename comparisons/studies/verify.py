"""Does a certificate or a validation folder still hold here? ``xval verify DIR [--rerun --out DIR2]``.

A reviewer receives a folder written by ``xval certify`` (``conformance.json``) or ``xval validate``
(``metrics.json``) and asks whether its verdicts are evidence about the code installed here. Part by part
(:data:`PARTS`), each result's stored identity (``comparisons.core.identity``) is checked against this machine:

* documents: the folder's documents verify their content digests (nothing was edited after it was written), and
  every ``result.json`` equals its entry in the run's document;
* evidence: every artifact a result was judged on (trajectories, errors, plots, recordings) still holds what was
  written;
* scenarios: each scenario's stored table hashes to its stored content hash, and a library scenario, rebuilt from the
  installed library with its recorded overrides, is still that table (a scenario from a file is not re-read: a path
  found in a stored file is never opened);
* models: each model is installed here with the same version, code fingerprint and parsed options;
* judging code: ``comparisons/`` and ``scenarios/`` are the same source;
* environment: the same interpreter, platform and versions of the packages that decide results.

The folder *holds* when every part does. ``--rerun`` judges every scenario again with the installed models (from the
stored tables, each verified against its hash) into ``--out`` and compares the verdicts and metrics case by case:
the verdicts *hold for the installed code* when they are identical, whatever else changed. Nothing is written into
the folder under review.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from comparisons.cache import model_identity
from comparisons.core import identity, registry
from comparisons.core.errors import InputError
from comparisons.core.jsonio import dumps, read_json
from comparisons.core.result import ScenarioResult
from comparisons.rundir import artifact_problems
from comparisons.runner import validate_scenarios
from scenarios import Scenario, ScenarioError, load_library
from scenarios.atomic import atomic_write_bytes

PARTS = ("documents", "evidence", "scenarios", "models", "judging code", "environment")


@dataclass
class Part:
    """One part of the verification: does it hold, and what changed (each line names the result and the change)."""

    name: str
    checked: int = 0
    changes: list[str] = field(default_factory=list)

    @property
    def holds(self) -> bool:
        return not self.changes

    def as_dict(self) -> dict:
        return {"part": self.name, "holds": self.holds, "checked": self.checked, "changes": self.changes}


@dataclass
class Case:
    """One stored result under review: where it sits and what it says."""

    folder: Path  # the run folder it belongs to (a certificate's suite folder, or the validation folder)
    suite: str  # the suite label ("" for a validation folder)
    key: str  # its key in the run's document
    result: ScenarioResult

    @property
    def label(self) -> str:
        return f"{self.suite}/{self.key}" if self.suite else self.key


@dataclass
class Verification:
    folder: Path
    kind: str  # "certificate" | "validation"
    parts: dict[str, Part]
    cases: list[Case]
    rerun: dict[str, Any] | None = None

    @property
    def holds(self) -> bool:
        return all(p.holds for p in self.parts.values())

    @property
    def verdict(self) -> str:
        if self.holds:
            return "HOLDS: every part of every result is what the installed code and environment would produce"
        failed = [p.name for p in self.parts.values() if not p.holds]
        text = f"DOES NOT HOLD: {', '.join(failed)} changed"
        if self.rerun is not None:
            if self.rerun["identical"] and self.parts["documents"].holds and self.parts["evidence"].holds:
                return text + "; rerun with the installed code: every verdict identical (the verdicts hold)"
            return text + f"; rerun with the installed code: {self.rerun['differ']} verdicts differ"
        return text + " (--rerun --out DIR judges again with the installed code)"

    @property
    def verdicts_hold(self) -> bool:
        """Exit status 0: the folder holds, or its rerun with the installed code gives identical verdicts (and its
        documents and evidence are intact)."""
        if self.holds:
            return True
        return (self.rerun is not None and self.rerun["identical"] and self.parts["documents"].holds
                and self.parts["evidence"].holds)  # fmt: skip

    def as_dict(self) -> dict:
        return {
            "folder": str(self.folder),
            "kind": self.kind,
            "holds": self.holds,
            "verdict": self.verdict,
            "parts": [p.as_dict() for p in self.parts.values()],
            "rerun": self.rerun,
        }


# --------------------------------------------------------------------------- reading the folder
def _read_run(folder: Path, suite: str, doc_part: Part) -> tuple[dict, list[Case]]:
    """A validation folder's metrics.json, checked, and its results (each compared with its result.json)."""
    path = folder / "metrics.json"
    doc = read_json(path, "metrics.json")
    if not isinstance(doc, dict) or not isinstance(doc.get("scenarios"), dict):
        raise InputError(f"{path}: not a metrics.json of xval validate (no 'scenarios' table)")
    where = f"{suite}/metrics.json" if suite else "metrics.json"
    doc_part.checked += 1
    problem = identity.seal_problem(doc)
    if problem is not None:
        doc_part.changes.append(f"{where}: {problem}")
    cases = []
    for key, entry in doc["scenarios"].items():
        try:
            result = ScenarioResult.from_dict(entry)
        except (TypeError, ValueError, KeyError) as exc:
            doc_part.changes.append(f"{where}: {key}: not a result of this version ({type(exc).__name__})")
            continue
        cases.append(Case(folder, suite, key, result))
        stored = _result_file(folder, result)
        doc_part.checked += 1
        if stored is None:
            doc_part.changes.append(f"{suite + '/' if suite else ''}{key}: its result.json is missing or unreadable")
            continue
        problem = identity.seal_problem(stored)
        if problem is not None:
            doc_part.changes.append(f"{suite + '/' if suite else ''}{key}: result.json: {problem}")
        elif stored.get("digest") != entry.get("digest"):
            doc_part.changes.append(f"{suite + '/' if suite else ''}{key}: result.json is not the result in {where}")
    return doc, cases


def _result_file(folder: Path, result: ScenarioResult) -> dict | None:
    from comparisons.rundir import file_label

    path = folder / "scenarios" / result.name / f"vs-{file_label(result.compared)}" / "result.json"
    try:
        doc = read_json(path, "result.json")
    except InputError:
        return None
    return doc if isinstance(doc, dict) else None


def read_folder(folder: Path) -> tuple[str, dict, list[Case], Part]:
    """What the folder is (a certificate or a validation folder), its main document and its results."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{folder}: not a folder (give the --out folder of xval certify or xval validate)")
    documents = Part("documents")
    if (folder / "conformance.json").is_file():
        doc = read_json(folder / "conformance.json", "conformance.json")
        if not isinstance(doc, dict) or not isinstance(doc.get("suites"), list):
            raise InputError(f"{folder / 'conformance.json'}: not a certificate of xval certify")
        documents.checked += 1
        problem = identity.seal_problem(doc)
        if problem is not None:
            documents.changes.append(f"conformance.json: {problem}")
        cases: list[Case] = []
        for s in doc["suites"]:
            label = s.get("label") if isinstance(s, dict) else None
            if not isinstance(label, str) or not label or "/" in label or label in (".", ".."):
                documents.changes.append(f"conformance.json: a suite without a usable label ({s!r:.60})")
                continue
            if not (folder / label / "metrics.json").is_file():
                documents.changes.append(f"{label}/metrics.json: missing")
                continue
            cases += _read_run(folder / label, label, documents)[1]
        stored = {(r.get("suite"), r.get("name"), tuple(r.get("models", []))): r.get("digest")
                  for r in doc.get("results", []) if isinstance(r, dict)}  # fmt: skip
        for c in cases:
            if stored.get((c.suite, c.result.name, tuple(c.result.models))) != c.result.digest:
                documents.changes.append(f"{c.label}: its result is not the one conformance.json records")
        return "certificate", doc, cases, documents
    if (folder / "metrics.json").is_file():
        doc, cases = _read_run(folder, "", documents)
        return "validation", doc, cases, documents
    raise InputError(f"{folder}: neither conformance.json (xval certify) nor metrics.json (xval validate) inside")


# --------------------------------------------------------------------------- the parts
def rebuild_scenario(stored: dict) -> tuple[Scenario | None, str]:
    """The scenario a result was judged on, from its stored table (validated like a file), if the table hashes to the
    stored content hash; else (None, why)."""
    from comparisons.core.gate import scenario_content_hash

    raw = stored.get("raw")
    if not isinstance(raw, dict):
        return None, "no table stored"
    if scenario_content_hash(raw) != stored.get("content_hash"):
        return None, "its stored table does not hash to its stored content hash"
    try:
        sc = Scenario.from_dict(raw)
    except (ScenarioError, ValueError, TypeError) as exc:
        return None, f"its stored table is not a valid scenario here ({str(exc)[:160]})"
    if sc.content_hash != stored.get("content_hash"):
        return None, "its stored table rebuilds into another scenario"
    return sc, ""


def _check_scenario(case: Case, part: Part) -> Scenario | None:
    stored = (case.result.identity or {}).get("scenario")
    part.checked += 1
    if not isinstance(stored, dict):
        part.changes.append(f"{case.label}: no scenario identity stored (written by an older version)")
        return None
    sc, why = rebuild_scenario(stored)
    if sc is None:
        part.changes.append(f"{case.label}: {why}")
        return None
    origin = stored.get("origin") or {}
    if origin.get("library"):
        overrides = [o for o in origin.get("overrides", []) if isinstance(o, str)]
        try:
            installed = load_library(str(stored.get("name")), overrides, what=f"{case.label}:")
        except ScenarioError as exc:
            part.changes.append(f"{case.label}: the installed library cannot rebuild it ({str(exc)[:160]})")
            return sc
        changes = identity.scenario_changes(stored, identity.scenario_identity(installed))
        if changes:
            part.changes.append(f"{case.label}: the installed library defines it otherwise: {'; '.join(changes)}")
    return sc


def _check_models(case: Case, sc: Scenario | None, part: Part) -> None:
    stored = (case.result.identity or {}).get("models")
    part.checked += 1
    if not isinstance(stored, dict) or not stored:
        part.changes.append(f"{case.label}: no model identity stored")
        return
    for label, ident in stored.items():
        name = label.split(":")[0]
        if name not in registry.model_names():
            part.changes.append(f"{case.label}: model {name} is not installed here, so its code cannot be checked")
            continue
        if sc is None:
            part.changes.append(f"{case.label}: model {name}: its options cannot be checked without the scenario")
            continue
        try:
            current = model_identity(name, sc)
        except (ValueError, InputError) as exc:
            part.changes.append(f"{case.label}: model {name} refuses the scenario's options here ({str(exc)[:120]})")
            continue
        part.changes += [f"{case.label}: {c}" for c in identity.model_changes(ident, current)]


def verify_folder(folder: Path) -> Verification:
    """Every part of every stored result of ``folder`` against the installed code and environment."""
    kind, _, cases, documents = read_folder(Path(folder))
    parts = {name: Part(name) for name in PARTS}
    parts["documents"] = documents
    for case in cases:
        r = case.result
        ev = parts["evidence"]
        ev.checked += len(r.artifact_digests)
        ev.changes += [f"{case.label}: {p}" for p in artifact_problems(case.folder, r.artifact_digests)]
        sc = _check_scenario(case, parts["scenarios"])
        _check_models(case, sc, parts["models"])
        parts["judging code"].checked += 1
        if (r.identity or {}).get("judging_code") != identity.judging_code():
            parts["judging code"].changes.append(f"{case.label}: judged by other comparisons/scenarios source")
        parts["environment"].checked += 1
        parts["environment"].changes += [
            f"{case.label}: {c}"
            for c in identity.environment_changes(
                (r.identity or {}).get("environment"), identity.environment()
            )  # fmt: skip
        ]
    if not cases:
        documents.changes.append("no results in the folder")
    return Verification(Path(folder), kind, parts, cases)


# --------------------------------------------------------------------------- rerun
def rerun(v: Verification, out_dir: Path, log: Callable[[str], None] = print, progress: bool = False) -> dict:
    """Judge every scenario of ``v`` again with the installed models (the stored tables, verified) into ``out_dir``,
    and compare verdicts and normalized errors case by case."""
    groups: dict[tuple[str, tuple[str, ...]], list[Case]] = {}
    rows = []
    for case in v.cases:
        models = tuple(m.split(":")[0] for m in case.result.models)
        groups.setdefault((case.suite, models), []).append(case)
    for (suite, models), cases in groups.items():
        scenarios, kept = [], []
        for c in cases:
            sc, why = rebuild_scenario((c.result.identity or {}).get("scenario") or {})
            if sc is None:
                rows.append({"case": c.label, "stored": c.result.verdict, "now": None, "same": False,
                             "max_normalized_change": None, "note": f"not rerun: {why}"})  # fmt: skip
                continue
            scenarios.append(sc)
            kept.append(c)
        if not scenarios:
            continue
        for m in models:
            registry.get(m)
        target = Path(out_dir) / suite if suite else Path(out_dir)
        fresh = validate_scenarios(scenarios, target, models=models, resume=False, recording=False, plots=False,
                                   progress=progress, log=log)  # fmt: skip
        from comparisons.outputs.report import write_reports

        write_reports(fresh, target, f"Rerun of {v.folder}" + (f": suite {suite}" if suite else ""))
        now = {(r.name, r.compared): r for r in fresh}
        for c in kept:
            r = now.get((c.result.name, c.result.compared))
            change = _max_change(c.result, r) if r is not None else None
            rows.append({"case": c.label, "stored": c.result.verdict, "now": r.verdict if r else None,
                         "same": r is not None and r.verdict == c.result.verdict,
                         "max_normalized_change": change, "note": ""})  # fmt: skip
    differ = sum(not row["same"] for row in rows)
    return {"out": str(out_dir), "cases": rows, "identical": bool(rows) and differ == 0, "differ": differ}


def _max_change(a: ScenarioResult, b: ScenarioResult) -> float | None:
    """The largest change of a channel's normalized error between the stored and the rerun result."""
    worst = 0.0
    for channel, m in a.metrics.items():
        x, y = m.get("normalized"), (b.metrics.get(channel) or {}).get("normalized")
        if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
            if (x is None) != (y is None):
                return math.inf
            continue
        worst = max(worst, abs(y - x))
    return worst


def write_verification(v: Verification, out_dir: Path) -> dict[str, Path]:
    """``verify.md`` and ``verify.json`` into ``out_dir`` (never into the folder under review)."""
    lines = [f"# Verification of {v.folder} ({v.kind})", "", v.verdict, "", "| part | holds | checked | changes |",
             "|---|---|---|---|"]  # fmt: skip
    for p in v.parts.values():
        text = "; ".join(p.changes[:5]) + ("; ..." if len(p.changes) > 5 else "")
        lines.append(f"| {p.name} | {'yes' if p.holds else 'NO'} | {p.checked} | {text.replace('|', '/') or '-'} |")
    if v.rerun is not None:
        lines += ["", "## Rerun with the installed code", "", "| case | stored | now | same | max change of a "
                  "normalized error |", "|---|---|---|---|---|"]  # fmt: skip
        for row in v.rerun["cases"]:
            ch = row["max_normalized_change"]
            lines.append(f"| {row['case']} | {row['stored']} | {row['now'] or row['note']} | "
                         f"{'yes' if row['same'] else 'NO'} | {'-' if ch is None else f'{ch:.3g}'} |")  # fmt: skip
    paths = {"markdown": Path(out_dir) / "verify.md", "json": Path(out_dir) / "verify.json"}
    atomic_write_bytes(paths["markdown"], ("\n".join(lines) + "\n").encode())
    atomic_write_bytes(paths["json"], (dumps(v.as_dict(), indent=2) + "\n").encode())
    return paths


__all__ = ["PARTS", "Verification", "read_folder", "rerun", "verify_folder", "write_verification"]
