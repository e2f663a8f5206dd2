"""The output folder of a validation: where each file goes, artifacts written with their digests, and the pairs'
results saved sealed and read back only when their identity and evidence still verify (the resume point).

Layout (``docs/comparisons.md``)::

    DIR/report.html, report.md, metrics.json, junit.xml          (written by comparisons.outputs.report)
    DIR/SCENARIO.rrd (one compared model) or SCENARIO.vs-B.rrd   (rerun recording: every model, the pair's errors)
    DIR/scenarios/SCENARIO/MODEL.parquet                         (each model's trajectory)
    DIR/scenarios/SCENARIO/partial-MODEL.parquet                 (a failed model: what it computed, up to when)
    DIR/scenarios/SCENARIO/vs-B/result.json                      (metrics, checks, verdict: the resume point)
    DIR/scenarios/SCENARIO/vs-B/errors.parquet, overlay.png, errors.png, failure.png
    DIR/cache/MODEL/SCENARIO-KEY.parquet, SCENARIO-KEY.json      (trajectory cache: comparisons.cache)
"""

from __future__ import annotations

import hashlib
import io
from pathlib import Path
from typing import Any

import pandas as pd

from comparisons.core import identity
from comparisons.core.errors import InputError
from comparisons.core.jsonio import dumps, json_ready, read_json
from comparisons.core.outdir import inside
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR
from scenarios import Scenario
from scenarios import trajectory as schema
from scenarios.atomic import atomic_write_bytes


def file_label(label: str) -> str:
    """A model label as a file-name part ("reference:A", a model compared with itself, -> "reference-A")."""
    return label.replace(":", "-")


def parquet_bytes(df: pd.DataFrame) -> bytes:
    """``df`` as the bytes of a Parquet file (what every stored trajectory and error table is)."""
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def write_artifact(path: Path, rel: str, data: bytes, digests: dict[str, str]) -> str:
    """Write ``data`` to ``path`` and record its sha256 under its path relative to the folder, ``rel``."""
    atomic_write_bytes(path, data)
    digests[rel] = hashlib.sha256(data).hexdigest()
    return rel


def write_trajectories(
    out_dir: Path, name: str, frames: dict[str, pd.DataFrame], digests: dict[str, str] | None = None
) -> dict[str, str]:
    """Each model's trajectory as ``scenarios/NAME/MODEL.parquet``; returns artifact name -> relative path (and
    records each trajectory's data digest in ``digests``)."""
    artifacts = {}
    for label, df in frames.items():
        fname = f"{file_label(label)}.parquet"
        atomic_write_bytes(inside(out_dir, "scenarios", name, fname), parquet_bytes(df))
        rel = f"scenarios/{name}/{fname}"
        artifacts[f"trajectory {label}"] = rel
        if digests is not None:
            digests[rel] = identity.trajectory_digest(df)
    return artifacts


def artifact_problems(out_dir: Path, digests: dict[str, str]) -> list[str]:
    """The artifacts whose file no longer holds what was written (missing, edited, other data)."""
    out = []
    for rel, digest in sorted(digests.items()):
        try:
            path = inside(out_dir, *rel.split("/"))
        except InputError:
            out.append(f"{rel}: not a path inside the folder")
            continue
        if not path.is_file():
            out.append(f"{rel}: missing")
            continue
        try:
            actual = identity.trajectory_digest(schema.read(path)) if digest.startswith("trajectory:") else (
                identity.sha256_file(path))  # fmt: skip
        except Exception as exc:  # noqa: BLE001 - an unreadable artifact is a changed one
            out.append(f"{rel}: unreadable ({type(exc).__name__})")
            continue
        if actual != digest:
            out.append(f"{rel}: changed since it was judged")
    return out


def expected_identity(scenario: Scenario, models: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The identity a result of ``scenario`` judged now, with these model identities (by model label), carries."""
    return {
        "scenario": identity.scenario_identity(scenario),
        "models": dict(models),
        "judging_code": identity.judging_code(),
        "environment": identity.environment(),
    }


def identity_changes(stored: dict[str, Any], current: dict[str, Any]) -> list[str]:
    """Part by part, what differs between a stored result's identity and the installed one (empty: it holds)."""
    if not isinstance(stored, dict) or not stored:
        return ["it carries no identity (written by an older version)"]
    out = identity.scenario_changes(stored.get("scenario") or {}, current["scenario"])
    old_models, new_models = stored.get("models") or {}, current["models"]
    if set(old_models) != set(new_models):
        out.append(f"another pair: {' and '.join(sorted(old_models))} -> {' and '.join(sorted(new_models))}")
    else:
        for label, ident in new_models.items():
            out += identity.model_changes(old_models.get(label), ident)
    if stored.get("judging_code") != current["judging_code"]:
        out.append("the judging code (comparisons/, scenarios/) changed")
    out += identity.environment_changes(stored.get("environment"), current["environment"])
    return out


def _result_path(out_dir: Path, name: str, compared: str) -> Path:
    return inside(out_dir, "scenarios", name, f"vs-{file_label(compared)}", "result.json")


def save_result(out_dir: Path, result: ScenarioResult) -> None:
    """``result.json`` of the pair, sealed with the digest of its own content."""
    result.digest = ""
    result.digest = identity.content_digest(json_ready(result.as_dict()))
    payload = dumps(result.as_dict(), indent=2, sort_keys=True) + "\n"
    atomic_write_bytes(_result_path(out_dir, result.name, result.compared), payload.encode())


def load_result(
    out_dir: Path, scenario: Scenario, models: tuple[str, str], identities: dict[str, dict[str, Any]]
) -> tuple[ScenarioResult | None, str]:
    """A finished result of the same identity (scenario content, pair, each model's version, code and options as in
    ``identities``, by model name; the judging code, the environment) whose content and artifacts verify: the resume
    point; else (None, why not) (an empty reason: there is none)."""
    label_b = f"{models[1]}:B" if models[0] == models[1] else models[1]
    path = _result_path(out_dir, scenario.name, label_b)
    if not path.exists():
        return None, ""
    try:
        doc = read_json(path, "result.json")
    except InputError:
        return None, "its result.json is unreadable"
    problem = identity.seal_problem(doc)
    if problem is not None:
        return None, problem
    try:
        result = ScenarioResult.from_dict(doc)
    except (ValueError, TypeError, KeyError) as exc:
        return None, f"it is not a result of this version ({type(exc).__name__}: {exc})"
    if result.verdict == ERROR:
        return None, "a model failed in it: failures are retried"
    labels = (f"{models[0]}:A", label_b) if models[0] == models[1] else tuple(models)
    if tuple(result.models) != labels:
        return None, f"another pair: {' vs '.join(result.models)} -> {' vs '.join(labels)}"
    current = expected_identity(scenario, {lab: identities[lab.split(":")[0]] for lab in labels})
    changes = identity_changes(result.identity, current)
    if changes:
        return None, "; ".join(changes)
    broken = artifact_problems(out_dir, result.artifact_digests)
    if broken:
        return None, "its evidence changed: " + "; ".join(broken[:3]) + ("; ..." if len(broken) > 3 else "")
    return result, ""
