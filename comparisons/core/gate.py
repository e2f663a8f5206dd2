"""Regression gate: a run's metrics against committed baselines (``baselines/``). It fails closed.

A baseline folder holds one ``NAME.json`` per scenario (``NAME.vs-MODEL.json`` per compared model when a run
compares several models with the reference): the compared pair of models, its verdict and, per channel, the
``normalized`` and ``max_abs`` errors of the run it was made from. The gate fails when

* a scenario of the baseline is missing from the run, or a channel of the baseline is missing from it;
* a verdict flips from pass, or the run's verdict is ``error`` (a model failed);
* a gated metric of the run is null or not finite (it could not be measured), or a baseline's is;
* a metric worsens beyond ``old * (1 + rel_drift) + floor`` (floor: 1e-4 for normalized errors, 1e-4 of
  the channel's scale for absolute ones), so round-off and harmless re-discretisations pass while real
  regressions do not.

It refuses (exit 2, each mismatch named: a finding of status ``mismatch``) a run that is not evidence of what the
baseline is of: another pair of models, or another scenario (its content hash after overrides differs: another
duration, grid, physical problem, model options or criteria; the differing keys are named). A corrupt, hand-edited
(its content digest does not verify) or identity-less metrics.json or baseline file, or a drift that is not a finite
number >= 0, is bad input (:class:`GateInputError`, exit 2), never a pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from comparisons.core import identity
from comparisons.core.errors import InputError
from comparisons.core.jsonio import dumps, read_json
from comparisons.core.verdict import ERROR, PASS
from scenarios.atomic import atomic_write_bytes

DEFAULT_REL_DRIFT = 0.10
GATED_METRICS = ("normalized", "max_abs")
#: findings that fail the gate
FAILING = ("worse", "flip", "missing", "unmeasured", "error", "mismatch")
#: findings that mean the run is not evidence of what the baseline is of: the gate refuses it (exit 2)
REFUSED = ("mismatch",)


class GateInputError(InputError):
    """A run or baseline file the gate cannot read as what it should be; the message names the file and key."""


@dataclass
class GateFinding:
    scenario: str
    channel: str
    metric: str
    baseline: float | None
    current: float | None
    status: str  # "ok" | "better" | "new" | one of FAILING
    message: str


def check_drift(rel_drift: Any) -> float:
    if isinstance(rel_drift, bool) or not isinstance(rel_drift, (int, float)):
        raise GateInputError(f"--drift: expected a number, got {rel_drift!r}")
    if not math.isfinite(rel_drift) or rel_drift < 0.0:
        raise GateInputError(f"--drift: must be a finite number >= 0, got {rel_drift}")
    return float(rel_drift)


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def read_run(metrics_json: Path) -> dict[str, dict]:
    """The ``scenarios`` table of a run's metrics.json, its shape checked."""
    doc = read_json(metrics_json, "metrics.json")
    scenarios = doc.get("scenarios") if isinstance(doc, dict) else None
    if not isinstance(scenarios, dict):
        raise GateInputError(f"{metrics_json}: no 'scenarios' table (is it a metrics.json of xval validate?)")
    problem = identity.seal_problem(doc)
    if problem is not None:
        raise GateInputError(f"{metrics_json}: {problem}; a run's metrics are gated only as written (rerun it)")
    for name, result in scenarios.items():
        if not isinstance(result, dict) or not isinstance(result.get("verdict"), str):
            raise GateInputError(f"{metrics_json}: scenarios.{name}: no verdict")
        if not isinstance(result.get("metrics", {}), dict):
            raise GateInputError(f"{metrics_json}: scenarios.{name}.metrics: expected a table")
        if not isinstance((result.get("identity") or {}).get("scenario"), dict):
            raise GateInputError(f"{metrics_json}: scenarios.{name}: no identity of its scenario (rerun it)")
    return scenarios


def read_baseline(path: Path) -> dict:
    """A baseline file, its shape checked, its digest verified and its scenario identity consistent with itself."""
    base = read_json(path, "baseline")
    if not isinstance(base, dict):
        raise GateInputError(f"{path}: expected a JSON object")
    for key, kind in (("scenario", str), ("verdict", str), ("metrics", dict), ("scenario_identity", dict)):
        if not isinstance(base.get(key), kind):
            raise GateInputError(f"{path}: '{key}' missing or not a {kind.__name__} (regenerate: xval gate --update)")
    for channel, m in base["metrics"].items():
        if not isinstance(m, dict):
            raise GateInputError(f"{path}: metrics.{channel}: expected a table")
    problem = identity.seal_problem(base)
    if problem is not None:
        raise GateInputError(f"{path}: {problem} (baselines are rewritten by xval gate --update, never by hand)")
    ident = base["scenario_identity"]
    if isinstance(ident.get("raw"), dict) and scenario_content_hash(ident["raw"]) != ident.get("content_hash"):
        raise GateInputError(f"{path}: scenario_identity: its content_hash is not the hash of its table")
    return base


def scenario_content_hash(raw: dict) -> str:
    """``Scenario.content_hash`` of a stored scenario table (the same serialisation)."""
    import hashlib
    import json

    return hashlib.sha256(json.dumps(raw, sort_keys=True, separators=(",", ":"), default=str).encode()).hexdigest()


def baseline_entry(case: str, result: dict) -> dict:
    return identity.seal(
        {
            "scenario": case,
            "models": list(result.get("models", [])),
            "scenario_identity": identity.scenario_summary(result["identity"]["scenario"]),
            "verdict": result["verdict"],
            "metrics": {
                c: {k: m.get(k) for k in (*GATED_METRICS, "scale")}
                for c, m in sorted(result.get("metrics", {}).items())
            },
        }
    )


def update_baselines(metrics_json: Path, baseline_dir: Path) -> list[Path]:
    """Rewrite the baselines from a run; refused when the run has an error or an unmeasured metric."""
    run = read_run(metrics_json)
    for name, result in run.items():
        if result["verdict"] == ERROR:
            raise GateInputError(f"{metrics_json}: {name} has verdict error: a failed run cannot be a baseline")
        for channel, m in result.get("metrics", {}).items():
            for metric in GATED_METRICS:
                if not _finite(m.get(metric)):
                    raise GateInputError(f"{metrics_json}: {name}.{channel}.{metric} is not a finite number")
    written = []
    for case, result in run.items():
        path = Path(baseline_dir) / f"{case.replace(' vs ', '.vs-')}.json"
        atomic_write_bytes(path, (dumps(baseline_entry(case, result), indent=2, sort_keys=True) + "\n").encode())
        written.append(path)
    return written


def gate(metrics_json: Path, baseline_dir: Path, rel_drift: float = DEFAULT_REL_DRIFT) -> list[GateFinding]:
    rel_drift = check_drift(rel_drift)
    run = read_run(metrics_json)
    baseline_dir = Path(baseline_dir)
    if not baseline_dir.is_dir():
        raise GateInputError(f"--baseline {baseline_dir}: not a folder")
    files = sorted(baseline_dir.glob("*.json"))
    if not files:
        raise GateInputError(f"--baseline {baseline_dir}: no baselines (*.json)")
    findings: list[GateFinding] = []
    gated: set[str] = set()
    for path in files:
        base = read_baseline(path)
        name = base["scenario"]
        gated.add(name)
        if name not in run:
            findings.append(GateFinding(name, "", "", None, None, "missing", "scenario not in this run"))
            continue
        findings += _gate_scenario(name, base, run[name], rel_drift)
    for name in sorted(set(run) - gated):
        findings.append(GateFinding(name, "", "", None, None, "new", "no baseline yet (run xval gate --update)"))
    return findings


def _gate_scenario(name: str, base: dict, cur: dict, rel_drift: float) -> list[GateFinding]:
    out: list[GateFinding] = []
    if list(cur.get("models", [])) != list(base.get("models", [])):
        msg = f"the baseline compares {' vs '.join(base['models'])}, this run {' vs '.join(cur.get('models', []))}"
        return [GateFinding(name, "", "models", None, None, "mismatch", msg)]
    changes = identity.scenario_changes(base["scenario_identity"], cur["identity"]["scenario"])
    if changes:
        msg = "the run is of another scenario than the baseline: " + "; ".join(changes)
        return [GateFinding(name, "", "scenario", None, None, "mismatch", msg)]
    if cur["verdict"] == ERROR:
        out.append(GateFinding(name, "", "verdict", None, None, "error", f"a model failed: {cur.get('error', '')}"))
    elif base["verdict"] == PASS and cur["verdict"] != PASS:
        out.append(GateFinding(name, "", "verdict", None, None, "flip", f"verdict pass -> {cur['verdict']}"))
    elif base["verdict"] != PASS and cur["verdict"] == PASS:
        out.append(GateFinding(name, "", "verdict", None, None, "better", f"verdict {base['verdict']} -> pass"))
    if cur["verdict"] == ERROR:
        return out
    metrics = cur.get("metrics", {})
    for channel, bm in base["metrics"].items():
        cm = metrics.get(channel)
        if not isinstance(cm, dict):
            out.append(GateFinding(name, channel, "", None, None, "missing", "channel not in this run"))
            continue
        for metric in GATED_METRICS:
            old, new = bm.get(metric), cm.get(metric)
            if not _finite(old):
                msg = f"the baseline's {metric} is {old!r}, not a number: fix the baseline"
                out.append(GateFinding(name, channel, metric, None, None, "unmeasured", msg))
                continue
            if not _finite(new):
                msg = f"{metric} could not be measured in this run ({new!r})"
                out.append(GateFinding(name, channel, metric, old, None, "unmeasured", msg))
                continue
            scale = bm.get("scale")
            floor = 1e-4 if metric == "normalized" else 1e-4 * (scale if _finite(scale) else 0.0)
            allowed = old * (1.0 + rel_drift) + floor
            if new > allowed:
                msg = f"{metric} {old:.4g} -> {new:.4g} (allowed {allowed:.4g})"
                out.append(GateFinding(name, channel, metric, old, new, "worse", msg))
            elif new < old * (1.0 - rel_drift) - floor:
                out.append(GateFinding(name, channel, metric, old, new, "better", f"{old:.4g} -> {new:.4g}"))
            else:
                out.append(GateFinding(name, channel, metric, old, new, "ok", f"{old:.4g} -> {new:.4g}"))
    return out


def failed(findings: list[GateFinding]) -> bool:
    return any(f.status in FAILING for f in findings)


def refused(findings: list[GateFinding]) -> list[GateFinding]:
    """Findings that make the run no evidence for the baselines (the gate exits 2 naming them)."""
    return [f for f in findings if f.status in REFUSED]
