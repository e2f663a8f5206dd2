"""Regression gate: a run's metrics against committed baselines (``baselines/``).

A baseline folder holds one ``NAME.json`` per scenario: its verdict and, per channel, the
``normalized`` and ``max_abs`` errors of the run it was made from. The gate fails when a scenario
of the baseline is missing, its verdict flips from pass, or a metric worsens beyond
``old * (1 + rel_drift) + floor`` (floor: 1e-4 for normalized errors, 1e-4 of the channel's scale
for absolute ones), so round-off and harmless re-discretisations pass while real regressions do not.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from scenarios.trajectory import atomic_write_bytes

DEFAULT_REL_DRIFT = 0.10
GATED_METRICS = ("normalized", "max_abs")


@dataclass
class GateFinding:
    scenario: str
    channel: str
    metric: str
    baseline: float | None
    current: float | None
    status: str  # "ok" | "worse" | "better" | "flip" | "missing" | "new"
    message: str


def baseline_entry(result: dict) -> dict:
    return {
        "scenario": result["name"],
        "scenario_hash": result.get("scenario_hash", ""),
        "verdict": result["verdict"],
        "metrics": {
            c: {k: m.get(k) for k in (*GATED_METRICS, "scale")} for c, m in sorted(result.get("metrics", {}).items())
        },
    }


def update_baselines(metrics_json: Path, baseline_dir: Path) -> list[Path]:
    doc = json.loads(Path(metrics_json).read_text())
    written = []
    for name, result in doc["scenarios"].items():
        path = Path(baseline_dir) / f"{name}.json"
        atomic_write_bytes(path, (json.dumps(baseline_entry(result), indent=2, sort_keys=True) + "\n").encode())
        written.append(path)
    return written


def gate(metrics_json: Path, baseline_dir: Path, rel_drift: float = DEFAULT_REL_DRIFT) -> list[GateFinding]:
    doc = json.loads(Path(metrics_json).read_text())
    run = doc["scenarios"]
    findings: list[GateFinding] = []
    files = sorted(Path(baseline_dir).glob("*.json"))
    if not files:
        raise FileNotFoundError(f"no baselines (*.json) in {baseline_dir}")
    for path in files:
        base = json.loads(path.read_text())
        name = base["scenario"]
        if name not in run:
            findings.append(GateFinding(name, "", "", None, None, "missing", "scenario not in this run"))
            continue
        cur = run[name]
        if base["verdict"] == "pass" and cur["verdict"] != "pass":
            findings.append(GateFinding(name, "", "verdict", None, None, "flip", f"verdict pass -> {cur['verdict']}"))
        elif base["verdict"] != "pass" and cur["verdict"] == "pass":
            findings.append(
                GateFinding(name, "", "verdict", None, None, "better", f"verdict {base['verdict']} -> pass")
            )
        for channel, bm in base["metrics"].items():
            cm = cur.get("metrics", {}).get(channel)
            if cm is None:
                findings.append(GateFinding(name, channel, "", None, None, "missing", "channel not in this run"))
                continue
            for metric in GATED_METRICS:
                old, new = bm.get(metric), cm.get(metric)
                if old is None or new is None or not math.isfinite(old) or not math.isfinite(new):
                    continue
                floor = 1e-4 if metric == "normalized" else 1e-4 * (bm.get("scale") or 0.0)
                allowed = old * (1.0 + rel_drift) + floor
                if new > allowed:
                    msg = f"{metric} {old:.4g} -> {new:.4g} (allowed {allowed:.4g})"
                    findings.append(GateFinding(name, channel, metric, old, new, "worse", msg))
                elif new < old * (1.0 - rel_drift) - floor:
                    findings.append(GateFinding(name, channel, metric, old, new, "better", f"{old:.4g} -> {new:.4g}"))
    for name in sorted(set(run) - {json.loads(p.read_text())["scenario"] for p in files}):
        findings.append(GateFinding(name, "", "", None, None, "new", "no baseline yet (run xval gate --update)"))
    return findings


def failed(findings: list[GateFinding]) -> bool:
    return any(f.status in ("worse", "flip", "missing") for f in findings)
