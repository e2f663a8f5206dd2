"""Validation reports: report.md, self-contained report.html, metrics.json and junit.xml.

metrics.json schema (``docs/comparisons.md``)::

    {"schema_version": 1, "title": str, "created_utc": str, "models": [a, b],
     "summary": {"scenarios": int, "passed": int, "failed": int, "errors": int},
     "scenarios": {NAME: ScenarioResult.as_dict()}}
"""

from __future__ import annotations

import base64
import datetime as dt
import html
import json
import math
from pathlib import Path
from xml.etree import ElementTree as ET

from comparisons.runner import ScenarioResult, _json_default
from scenarios.trajectory import atomic_write_bytes

SCHEMA_VERSION = 1


def _fmt(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def metrics_document(results: list[ScenarioResult], title: str) -> dict:
    models = list(results[0].models) if results else []
    return {
        "schema_version": SCHEMA_VERSION,
        "title": title,
        "created_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "models": models,
        "summary": {
            "scenarios": len(results),
            "passed": sum(r.verdict == "pass" for r in results),
            "failed": sum(r.verdict == "fail" for r in results),
            "errors": sum(r.verdict == "error" for r in results),
        },
        "scenarios": {r.name: r.as_dict() for r in results},
    }


def junit_xml(results: list[ScenarioResult], title: str) -> bytes:
    """One testsuite per scenario, one testcase per criterion (skipped ones marked skipped)."""
    root = ET.Element("testsuites", name=title)
    for r in results:
        checks = r.checks or []
        suite = ET.SubElement(
            root,
            "testsuite",
            name=r.name,
            tests=str(max(1, len(checks))),
            failures=str(sum(c["status"] == "failed" for c in checks)),
            errors=str(int(r.verdict == "error")),
            skipped=str(sum(c["status"] == "skipped" for c in checks)),
        )
        if r.verdict == "error":
            case = ET.SubElement(suite, "testcase", classname=r.name, name="run")
            ET.SubElement(case, "error", message=r.error[:500]).text = r.error
            continue
        for c in checks:
            case = ET.SubElement(suite, "testcase", classname=r.name, name=f"{c['channel']}.{c['metric']}")
            if c["status"] == "failed":
                ET.SubElement(case, "failure", message=c["message"]).text = f"{c['message']} ({c['reason']})"
            elif c["status"] == "skipped":
                ET.SubElement(case, "skipped", message=c["message"])
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def _summary_rows(results: list[ScenarioResult]) -> list[list[str]]:
    rows = []
    for r in results:
        a, b = r.models
        rows.append(
            [
                r.name,
                r.verdict.upper(),
                r.worst_channel or "-",
                _fmt(r.worst_normalized),
                _fmt(r.wall_time_s.get(a)),
                _fmt(r.wall_time_s.get(b)),
                r.source,
            ]
        )
    return rows


SUMMARY_HEADER = [
    "scenario",
    "verdict",
    "worst channel",
    "worst normalized error",
    "time A [s]",
    "time B [s]",
    "source",
]
CHANNEL_HEADER = [
    "channel",
    "max abs",
    "rms",
    "normalized",
    "peak rel",
    "freq A [rad/s]",
    "freq rel diff",
    "phase [rad]",
]


def _channel_rows(r: ScenarioResult) -> list[list[str]]:
    return [
        [
            c,
            _fmt(m["max_abs"]),
            _fmt(m["rms"]),
            _fmt(m["normalized"]),
            _fmt(m["frequency_a"]),
            _fmt(m["frequency_rel"]),
            _fmt(m["phase_rad"]),
        ]  # fmt: skip
        for c, m in r.metrics.items()
    ]


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(x.replace("|", "/") for x in row) + " |" for row in rows]
    return "\n".join(lines)


def report_markdown(results: list[ScenarioResult], title: str) -> str:
    doc = metrics_document(results, title)
    s = doc["summary"]
    a, b = (doc["models"] + ["A", "B"])[:2]
    out = [
        f"# {title}",
        "",
        f"Models: A = `{a}`, B = `{b}`. {s['scenarios']} scenarios: {s['passed']} passed, {s['failed']} failed, "
        f"{s['errors']} errors. Generated {doc['created_utc']}. Metrics are B - A inside the comparison window "
        "(up to the earlier instability onset); definitions in docs/comparisons.md.",
        "",
        _md_table(SUMMARY_HEADER, _summary_rows(results)),
        "",
    ]
    for r in results:
        out += [f"## {r.name}: {r.verdict.upper()}", "", f"{r.title}. Source: {r.source}.", ""]
        if r.error:
            out += [f"Error: `{r.error}`", ""]
            continue
        onset = ", ".join(f"{m}: {_fmt(v, 5) if v is not None else 'stable'}" for m, v in r.onset_s.items())
        out += [f"Instability onset [s]: {onset}; compared up to t = {_fmt(r.window_end_s, 6)} s.", ""]
        failed = [c for c in r.checks if c["status"] == "failed"]
        if failed:
            out += ["Failed criteria:", ""] + [f"- {c['channel']} {c['message']} ({c['reason']})" for c in failed]
            out += [""]
        out += [_md_table(CHANNEL_HEADER, _channel_rows(r)), ""]
        for key in ("overlay", "errors_plot"):
            if key in r.artifacts:
                out += [f"![{key}]({r.artifacts[key]})", ""]
        if "recording" in r.artifacts:
            out += [f"Recording: `{r.artifacts['recording']}` (open with `rerun {r.artifacts['recording']}`)", ""]
        out += ["<details><summary>settings</summary>", "", "```json",
                json.dumps(r.settings, indent=1, default=_json_default), "```", "</details>", ""]  # fmt: skip
    return "\n".join(out)


def _html_table(header: list[str], rows: list[list[str]], verdict_col: int | None = None) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = []
        for k, x in enumerate(row):
            cls = f' class="{x.lower()}"' if k == verdict_col else ""
            cells.append(f"<td{cls}>{html.escape(x)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


CSS = """body{font-family:system-ui,sans-serif;margin:2em;max-width:1100px;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:0.85em}td,th{border:1px solid #ccc;padding:3px 8px}
th{background:#f0f0f0}.pass{background:#d8f5d8;font-weight:bold}.fail,.error{background:#f8d0d0;font-weight:bold}
img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}code{background:#f4f4f4}"""


def report_html(results: list[ScenarioResult], title: str, out_dir: Path) -> str:
    """Self-contained page: plots are embedded as data URIs so it opens offline, alone."""
    doc = metrics_document(results, title)
    s = doc["summary"]
    a, b = (doc["models"] + ["A", "B"])[:2]
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f"<p>Models: A = <code>{html.escape(a)}</code>, B = <code>{html.escape(b)}</code>. "
        f"{s['scenarios']} scenarios: {s['passed']} passed, {s['failed']} failed, {s['errors']} errors. "
        f"Generated {doc['created_utc']}. Errors are B - A inside the comparison window.</p>",
        _html_table(SUMMARY_HEADER, _summary_rows(results), verdict_col=1),
    ]
    for r in results:
        parts.append(f"<h2 id='{html.escape(r.name)}'>{html.escape(r.name)}: "
                     f"<span class='{r.verdict}'>{r.verdict.upper()}</span></h2>")  # fmt: skip
        parts.append(f"<p>{html.escape(r.title)}. Source: {html.escape(r.source)}.</p>")
        if r.error:
            parts.append(f"<pre>{html.escape(r.error)}</pre>")
            continue
        failed = [c for c in r.checks if c["status"] == "failed"]
        if failed:
            items = "".join(f"<li>{html.escape(c['channel'])}: {html.escape(c['message'])} "
                            f"({html.escape(c['reason'])})</li>" for c in failed)  # fmt: skip
            parts.append(f"<p>Failed criteria:</p><ul>{items}</ul>")
        parts.append(_html_table(CHANNEL_HEADER, _channel_rows(r)))
        for key in ("overlay", "errors_plot"):
            path = Path(out_dir) / r.artifacts.get(key, "missing")
            if path.exists():
                data = base64.b64encode(path.read_bytes()).decode()
                parts.append(f"<img alt='{key} {html.escape(r.name)}' src='data:image/png;base64,{data}'>")
        settings = html.escape(json.dumps(r.settings, indent=1, default=_json_default))
        parts.append(f"<details><summary>settings</summary><pre>{settings}</pre></details>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_reports(results: list[ScenarioResult], out_dir: Path, title: str) -> dict[str, Path]:
    out_dir = Path(out_dir)
    paths = {
        "metrics": out_dir / "metrics.json",
        "junit": out_dir / "junit.xml",
        "markdown": out_dir / "report.md",
        "html": out_dir / "report.html",
    }
    doc = metrics_document(results, title)
    atomic_write_bytes(paths["metrics"], (json.dumps(doc, indent=2, default=_json_default) + "\n").encode())
    atomic_write_bytes(paths["junit"], junit_xml(results, title))
    atomic_write_bytes(paths["markdown"], report_markdown(results, title).encode())
    atomic_write_bytes(paths["html"], report_html(results, title, out_dir).encode())
    return paths
