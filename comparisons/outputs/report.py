"""Validation reports: report.md, self-contained report.html, metrics.json and junit.xml.

Every table is built from one column specification (:class:`Column`): the header and each row's cells
come from the same list, so no header can drift from its rows. Text that comes from scenario files or
models (names, titles, sources, reasons, messages) is escaped for each format: HTML entities in the
page, HTML, table and entity syntax in Markdown (backslash escapes, never entities), and characters XML 1.0 forbids
replaced in JUnit; in the page and in Markdown, control characters (an ANSI escape's ESC among them) and the
bidirectional controls are written as their escapes (:func:`visible`).

metrics.json schema (``docs/comparisons.md``)::

    {"schema_version": 4, "title": str, "created_utc": str, "models": [reference, compared, ...],
     "identity": {"command": [...], "judging_code": str, "environment": {...}},
     "summary": {"scenarios": int, "passed": int, "incomplete": int, "failed": int, "errors": int,
                 "not_applicable": int},
     "scenarios": {CASE: ScenarioResult.as_dict()},      CASE = NAME (two models) or "NAME vs MODEL" (more)
     "digest": sha256 of the rest}                       (comparisons.core.identity.seal)
"""

from __future__ import annotations

import base64
import datetime as dt
import html
import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from comparisons.core import identity
from comparisons.core.jsonio import dumps, json_ready
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import ERROR, FAIL, FAILED, INCOMPLETE, NOT_APPLICABLE, NOT_EVALUATED, PASS, PASSED
from scenarios.atomic import atomic_write_bytes

SCHEMA_VERSION = 4


# --------------------------------------------------------------------------- escaping
_MD_SPECIAL = re.compile(r"([\\`*_{}\[\]#!|~<>])")  # emphasis, code, links, headings, images, tables, HTML
#: an HTML entity or character reference, which Markdown would render as the character it names
_MD_ENTITY = re.compile(r"&(?=#[0-9]{1,7};|#[xX][0-9a-fA-F]{1,6};|[A-Za-z][A-Za-z0-9]{1,31};)")
#: characters XML 1.0 does not allow (C0 controls but tab, newline, carriage return; surrogates; U+FFFE/F)
_XML_FORBIDDEN = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")
#: characters a page would not show as themselves: C0 controls but tab and newline (so also ESC, which starts an
#: ANSI sequence, and CR), DEL, C1 controls, and the bidirectional controls (embeddings, overrides, isolates, marks),
#: which reorder the text around them (U+202E shows "evil.exe" as "exe.live")
_INVISIBLE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def visible(text: Any) -> str:
    """``text`` with every control and bidirectional-control character written as its escape (``\\x1b``,
    ``\\u202e``), so that a report shows what the scenario file or model wrote, in its order, and no terminal
    sequence survives into it."""
    return _INVISIBLE.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100 else f"\\u{ord(m[0]):04x}", str(text))


def md_text(text: Any) -> str:
    """Inline Markdown text that renders as the literal characters: one line, no HTML, no table or heading syntax,
    no entity (backslash escapes, never HTML entities: the Markdown source reads as the text), control and
    bidirectional characters made visible."""
    s = " ".join(visible(text).split())  # newlines (and a '# heading' after them) become plain spaces
    s = _XML_FORBIDDEN.sub("\ufffd", s)
    s = _MD_SPECIAL.sub(r"\\\1", s)
    return _MD_ENTITY.sub(r"\\&", s)


def _md_cell(text: str) -> str:
    """A generated (numeric or fixed) cell: only table syntax and HTML can matter (backslash escapes)."""
    s = visible(text).replace("|", "\\|").replace("<", "\\<").replace(">", "\\>")
    return _MD_ENTITY.sub(r"\\&", s)


def html_text(text: Any) -> str:
    """Text for the HTML page: control and bidirectional characters made visible, then entities escaped."""
    return html.escape(visible(text))


def md_fence(text: str, lang: str = "") -> list[str]:
    """A fenced code block whose fence is longer than any backtick run inside (so the text cannot close it)."""
    longest = max((len(m) for m in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return [fence + lang, text, fence]


def xml_text(text: Any) -> str:
    """Text that is legal in XML 1.0 (ElementTree escapes <, >, & and quotes itself)."""
    return _XML_FORBIDDEN.sub("\ufffd", str(text))


def _fmt(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


# --------------------------------------------------------------------------- tables
@dataclass(frozen=True)
class Column:
    """One column of a generated table: its header and how a row item gives its cell."""

    header: str
    cell: Callable[[Any], str]
    css: Callable[[Any], str] | None = None  # HTML class of the cell (verdict colours)
    text: bool = False  # free text from scenario files or models: escaped for Markdown


def md_table(columns: Sequence[Column], items: Sequence[Any]) -> str:
    head = "| " + " | ".join(md_text(c.header) for c in columns) + " |"
    lines = [head, "|" + "---|" * len(columns)]
    for item in items:
        cells = [md_text(c.cell(item)) if c.text else _md_cell(c.cell(item)) for c in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def html_table(columns: Sequence[Column], items: Sequence[Any], table_class: str = "") -> str:
    head = "".join(f"<th>{html_text(c.header)}</th>" for c in columns)
    body = []
    for item in items:
        cells = []
        for c in columns:
            cls = f' class="{html_text(c.css(item))}"' if c.css is not None else ""
            cells.append(f"<td{cls}>{html_text(c.cell(item))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    cls = f' class="{table_class}"' if table_class else ""
    return f"<table{cls}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _verdict_css(verdict: str) -> str:
    return verdict.replace(" ", "-")


def _status_css(status: str) -> str:
    return {PASSED: PASS, FAILED: FAIL, NOT_EVALUATED: INCOMPLETE}.get(status, status).replace(" ", "-")


def _check_counts(r: ScenarioResult) -> str:
    counts = {s: sum(c["status"] == s for c in r.checks) for s in (PASSED, FAILED, NOT_EVALUATED)}
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n) or "-"


def _worst_check(r: ScenarioResult) -> str:
    c = r.worst_check
    if not c:
        return "-"
    where = f"{c['channel']} {c['metric']}"
    if c.get("margin") is None:
        return f"{where}: {c['status']}"
    return f"{_fmt(c['margin'])} ({where})"


def summary_columns(models: Sequence[str]) -> list[Column]:
    cols = [Column("scenario", lambda r: r.name, text=True)]
    if len(models) > 2:
        cols.append(Column("compared model", lambda r: r.compared, text=True))
    cols += [
        Column("verdict", lambda r: r.verdict.upper(), css=lambda r: _verdict_css(r.verdict)),
        Column("checks", _check_counts),
        Column("worst margin (measured / limit)", _worst_check, text=True),
        Column("worst channel", lambda r: r.worst_channel or "-", text=True),
        Column("worst normalized error", lambda r: _fmt(r.worst_normalized)),
    ]
    cols.append(Column(f"time {models[0]} [s]" if models else "time A [s]", lambda r: _fmt(_wall_time(r, 0))))
    label_b = f"time {models[1]} [s]" if len(models) == 2 else "time of the compared model [s]"
    cols.append(Column(label_b, lambda r: _fmt(_wall_time(r, 1))))
    cols.append(Column("source", lambda r: r.source, text=True))
    return cols


def _wall_time(r: ScenarioResult, k: int) -> float | None:
    if k >= len(r.models):
        return None
    return r.wall_time_s.get(r.models[k])


CHECK_COLUMNS = [
    Column("channel", lambda c: c["channel"], text=True),
    Column("metric", lambda c: c["metric"]),
    Column("limit", lambda c: _fmt(c["limit"], 4)),
    Column("measured", lambda c: _fmt(c["value"], 4)),
    Column("margin", lambda c: _fmt(c.get("margin"))),
    Column(
        "verdict",
        lambda c: c["status"] + (" (optional)" if c.get("optional") else ""),
        css=lambda c: _status_css(c["status"]),
    ),  # fmt: skip
    Column("evidence", lambda c: c.get("message", ""), text=True),
    Column("reason for the limit", lambda c: c.get("reason", ""), text=True),
]

CHANNEL_COLUMNS = [
    Column("channel", lambda cm: cm[0], text=True),
    Column("max abs", lambda cm: _fmt(cm[1]["max_abs"])),
    Column("rms", lambda cm: _fmt(cm[1]["rms"])),
    Column("scale", lambda cm: _fmt(cm[1]["scale"])),
    Column("normalized", lambda cm: _fmt(cm[1]["normalized"])),
    Column("peak rel", lambda cm: _fmt(cm[1]["peak_rel"])),
    Column("freq A [rad/s]", lambda cm: _fmt(cm[1]["frequency_a"])),
    Column("freq B [rad/s]", lambda cm: _fmt(cm[1]["frequency_b"])),
    Column("freq rel diff", lambda cm: _fmt(cm[1]["frequency_rel"])),
    Column("phase [rad]", lambda cm: _fmt(cm[1]["phase_rad"])),
]

FAILURE_COLUMNS = [
    Column("model", lambda f: f[0], text=True),
    Column("failure time [s]", lambda f: _fmt(f[1].get("t_s"), 6)),
    Column("reason", lambda f: f[1].get("message", ""), text=True),
    Column("partial trajectory", lambda f: f[1].get("partial") or "none", text=True),
]


# --------------------------------------------------------------------------- documents
def summary_counts(results: list[ScenarioResult]) -> dict[str, int]:
    return {
        "scenarios": len(results),
        "passed": sum(r.verdict == PASS for r in results),
        "incomplete": sum(r.verdict == INCOMPLETE for r in results),
        "failed": sum(r.verdict == FAIL for r in results),
        "errors": sum(r.verdict == ERROR for r in results),
        "not_applicable": sum(r.verdict == NOT_APPLICABLE for r in results),
    }


def run_models(results: list[ScenarioResult]) -> list[str]:
    """The run's models: the reference first, then each compared model once."""
    return list(dict.fromkeys(m for r in results for m in r.models))


def case_id(r: ScenarioResult, n_models: int) -> str:
    """Key of a result in metrics.json, junit and the baselines: the scenario name in a two-model run,
    ``NAME vs MODEL`` when several models are each compared with the reference."""
    return r.name if n_models <= 2 else f"{r.name} vs {r.compared}"


def metrics_document(results: list[ScenarioResult], title: str) -> dict:
    models = run_models(results)
    return identity.seal(
        {
            "schema_version": SCHEMA_VERSION,
            "title": title,
            "created_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "models": models,
            "identity": identity.run_identity(),
            "summary": summary_counts(results),
            "scenarios": {case_id(r, len(models)): json_ready(r.as_dict()) for r in results},
        }
    )


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _motion_text(r: ScenarioResult) -> str:
    """Each model's motion class (comparisons.core.motion), e.g. 'bounded libration; large excursion at t = 2950 s'."""
    parts = []
    for model, m in r.motion.items():
        text = m.get("kind", "?")
        if _finite(m.get("tumbling_time_s")):
            text += f" from t = {_fmt(m['tumbling_time_s'], 6)} s"
        if _finite(m.get("large_excursion_time_s")):
            text += f"; large excursion (> {_fmt(m.get('large_excursion_deg'))} deg) at t = "
            text += f"{_fmt(m['large_excursion_time_s'], 6)} s"
        parts.append(f"{model}: {text} [{m.get('test', '')}]")
    return " | ".join(parts) or "-"


def check_evidence(c: dict) -> str:
    """One check's evidence in a line: its status, channel and metric, measured, limit, margin, what happened and the
    reason for the limit (a JUnit testcase's text; a pytest failure's lines, ``comparisons.pytest_plugin``)."""
    return (
        f"{c['status']}: {c['channel']} {c['metric']}: measured {_fmt(c['value'], 6)}, limit {_fmt(c['limit'], 6)}, "
        f"margin {_fmt(c.get('margin'))}; {c.get('message', '')} (reason: {c.get('reason', '')})"
    )


def model_failure_text(model: str, failure: dict) -> str:
    """A model run that failed: ``MODEL failed at t = T s: message`` (the time when the model gave one)."""
    when = f" at t = {_fmt(failure.get('t_s'), 6)} s" if failure.get("t_s") is not None else ""
    return f"{model} failed{when}: {failure.get('message', '')}"


def result_evidence(r: ScenarioResult) -> list[str]:
    """Why a pair's result is not a pass, one line each: its worst margin, then every failed check and every required
    check that was not evaluated (:func:`check_evidence`); each model that failed; why it is not applicable; or, with
    no checks at all, why not. Empty for a pass."""
    if r.verdict == PASS:
        return []
    if r.verdict == NOT_APPLICABLE:
        return [f"not applicable: {r.error}"]
    if r.verdict == ERROR:
        failures = r.failures or {"comparison": {"message": r.error, "t_s": None}}
        return [model_failure_text(model, f) for model, f in failures.items()]
    bad = [c for c in r.checks if c["status"] == FAILED or (c["status"] == NOT_EVALUATED and not c.get("optional"))]
    lines = [f"worst margin (measured / limit): {_worst_check(r)}"] if r.worst_check else []
    lines += [check_evidence(c) for c in bad]
    if r.error or not bad:
        lines.append(f"{r.verdict}: {r.error or 'no check could be made'}")
    return lines


def junit_xml(results: list[ScenarioResult], title: str) -> bytes:
    """One testsuite per scenario, one testcase per check, each with its evidence (valid XML for any input).

    failed -> <failure> "measured X > limit Y (reason)"; not evaluated -> <failure type="not evaluated">, or
    <skipped> when the limit is optional; a model failure -> one <error> testcase per failed model.
    """
    root = ET.Element("testsuites", name=xml_text(title))
    n_models = len(run_models(results))
    for r in results:
        checks = r.checks or []
        n_fail = sum(c["status"] == FAILED or (c["status"] == NOT_EVALUATED and not c.get("optional")) for c in checks)
        suite = ET.SubElement(
            root,
            "testsuite",
            name=xml_text(case_id(r, n_models)),
            tests=str(max(1, len(checks), len(r.failures))),
            failures=str(n_fail),
            errors=str((len(r.failures) or 1) if r.verdict == ERROR else 0),
            skipped=str(sum(c["status"] == NOT_EVALUATED and bool(c.get("optional")) for c in checks)),
        )
        if r.verdict == NOT_APPLICABLE:
            suite.set("skipped", "1")
            case = ET.SubElement(suite, "testcase", classname=xml_text(r.name), name="applicability")
            ET.SubElement(case, "skipped", message=xml_text(f"not applicable: {r.error}")[:1000])
            continue
        if r.verdict == ERROR:
            failures = r.failures or {"comparison": {"message": r.error, "t_s": None}}
            for model, f in failures.items():
                case = ET.SubElement(suite, "testcase", classname=xml_text(r.name), name=xml_text(f"run {model}"))
                msg = xml_text(model_failure_text(model, f))
                ET.SubElement(case, "error", message=msg[:1000]).text = msg
            continue
        for c in checks:
            case = ET.SubElement(suite, "testcase", classname=xml_text(r.name),
                                 name=xml_text(f"{c['channel']}.{c['metric']}"))  # fmt: skip
            evidence = xml_text(check_evidence(c))
            if c["status"] == FAILED:
                if c["value"] is not None:
                    msg = f"measured {_fmt(c['value'], 6)} > limit {_fmt(c['limit'], 6)} ({c.get('reason', '')})"
                else:
                    msg = f"{c.get('message', '')} ({c.get('reason', '')})"
                ET.SubElement(case, "failure", message=xml_text(msg)[:1000], type="failed").text = evidence
            elif c["status"] == NOT_EVALUATED and c.get("optional"):
                ET.SubElement(case, "skipped", message=xml_text(c.get("message", ""))[:1000])
            elif c["status"] == NOT_EVALUATED:
                msg = xml_text(f"not evaluated: {c.get('message', '')} ({c.get('reason', '')})")
                ET.SubElement(case, "failure", message=msg[:1000], type="not evaluated").text = evidence
            ET.SubElement(case, "system-out").text = evidence
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def _summary_sentence(s: dict[str, int]) -> str:
    return (
        f"{s['scenarios']} scenarios: {s['passed']} passed, {s['incomplete']} incomplete, {s['failed']} failed, "
        f"{s['errors']} errors, {s['not_applicable']} not applicable"
    )


VERDICT_MEANING = (
    "PASS: every check holds. INCOMPLETE: a required check could not be evaluated (not a pass). "
    "FAIL: a check does not hold (a non-finite value always fails). ERROR: a model or the comparison failed. "
    "NOT APPLICABLE: a model lacks a capability the scenario needs (named), so the pair was not compared."
)


def report_markdown(results: list[ScenarioResult], title: str) -> str:
    doc = metrics_document(results, title)
    models = doc["models"]
    names = (
        f"reference A = {md_text(models[0])}, compared B = {', '.join(md_text(m) for m in models[1:])}"
        if models
        else "none"
    )
    out = [
        f"# {md_text(title)}",
        "",
        f"Models: {names}. {_summary_sentence(doc['summary'])}. Generated {doc['created_utc']}. Metrics are B - A "
        "inside the comparison window (up to the earlier large excursion); definitions in docs/comparisons.md.",
        "",
        md_text(VERDICT_MEANING),
        "",
        md_table(summary_columns(models), results),
        "",
    ]
    for r in results:
        out += [f"## {md_text(case_id(r, len(models)))}: {r.verdict.upper()}", ""]
        out += [f"{md_text(r.title)}. Models: A = {md_text(r.models[0])}, B = {md_text(r.models[1])}. "
                f"Source: {md_text(r.source)}.", ""]  # fmt: skip
        if r.verdict == NOT_APPLICABLE:
            out += [f"Not applicable: {md_text(r.error)}", ""]
            continue
        if r.verdict == ERROR:
            out += [f"Error: {md_text(r.error)}", ""]
            if r.failures:
                out += [md_table(FAILURE_COLUMNS, list(r.failures.items())), ""]
            if "failure_plot" in r.artifacts:
                out += [f"![failure]({r.artifacts['failure_plot']})", ""]
            continue
        out += [f"Motion: {md_text(_motion_text(r))}; compared up to t = {_fmt(r.window_end_s, 6)} s.", ""]
        out += ["Checks:", "", md_table(CHECK_COLUMNS, r.checks), ""]
        out += ["Metrics per channel:", "", md_table(CHANNEL_COLUMNS, list(r.metrics.items())), ""]
        for key in ("overlay", "errors_plot"):
            if key in r.artifacts:
                out += [f"![{key}]({r.artifacts[key]})", ""]
        if "recording" in r.artifacts:
            out += [f"Recording: {md_text(r.artifacts['recording'])} (open with rerun)", ""]
        settings = json.dumps(json_ready(r.settings), indent=1)  # ASCII: controls and bidi characters as \\u escapes
        out += ["<details><summary>settings</summary>", "", *md_fence(settings, "json"), "</details>", ""]
    return "\n".join(out)


CSS = """body{font-family:system-ui,sans-serif;margin:2em;max-width:1200px;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:0.85em}td,th{border:1px solid #ccc;padding:3px 8px}
th{background:#f0f0f0}.pass{background:#d8f5d8;font-weight:bold}.fail,.error{background:#f8d0d0;font-weight:bold}
.incomplete{background:#fbe7b5;font-weight:bold}.not-applicable,.none{background:#eee;color:#777}
.badges span{display:inline-block;padding:4px 12px;margin-right:6px;border-radius:4px}
img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}code{background:#f4f4f4}"""


def _embedded_image(out_dir: Path, rel: str | None, alt: str) -> str:
    if not rel:
        return ""
    path = Path(out_dir) / rel
    if not path.is_file():
        return ""
    data = base64.b64encode(path.read_bytes()).decode()
    return f"<img alt='{html_text(alt)}' src='data:image/png;base64,{data}'>"


def report_html(results: list[ScenarioResult], title: str, out_dir: Path) -> str:
    """Self-contained page: plots are embedded as data URIs so it opens offline, alone."""
    doc = metrics_document(results, title)
    s = doc["summary"]
    models = doc["models"]
    names = (
        f"reference A = <code>{html_text(models[0])}</code>, compared B = "
        + ", ".join(f"<code>{html_text(m)}</code>" for m in models[1:])
        if models
        else "none"
    )
    badges = "".join(
        f"<span class='{cls if n else 'none'}'>{n} {label}</span>"
        for cls, label, n in (
            (PASS, "passed", s["passed"]),
            (INCOMPLETE, "incomplete", s["incomplete"]),
            (FAIL, "failed", s["failed"]),
            (ERROR, "errors", s["errors"]),
            ("not-applicable", "not applicable", s["not_applicable"]),
        )
    )
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html_text(title)}</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>{html_text(title)}</h1>",
        f"<p class='badges'>{badges}</p>",
        html_table(summary_columns(models), results, "summary"),
        f"<p>Models: {names}. {html_text(_summary_sentence(s))}. Generated {doc['created_utc']}. "
        f"Errors are B - A inside the comparison window. {html_text(VERDICT_MEANING)}</p>",
    ]
    for r in results:
        cid = case_id(r, len(models))
        parts.append(f"<h2 id='{html_text(cid)}'>{html_text(cid)}: "
                     f"<span class='{_verdict_css(r.verdict)}'>{r.verdict.upper()}</span></h2>")  # fmt: skip
        parts.append(f"<p>{html_text(r.title)}. Models: A = <code>{html_text(r.models[0])}</code>, B = "
                     f"<code>{html_text(r.models[1])}</code>. Source: {html_text(r.source)}.</p>")  # fmt: skip
        if r.verdict == NOT_APPLICABLE:
            parts.append(f"<p class='not-applicable'>Not applicable: {html_text(r.error)}</p>")
            continue
        if r.verdict == ERROR:
            parts.append(f"<pre>{html_text(r.error)}</pre>")
            if r.failures:
                parts.append(html_table(FAILURE_COLUMNS, list(r.failures.items()), "failures"))
            parts.append(_embedded_image(out_dir, r.artifacts.get("failure_plot"), f"failure {r.name}"))
            continue
        parts.append("<h3>Checks</h3>")
        parts.append(html_table(CHECK_COLUMNS, r.checks, "checks"))
        parts.append("<h3>Metrics per channel</h3>")
        parts.append(html_table(CHANNEL_COLUMNS, list(r.metrics.items()), "channels"))
        for key in ("overlay", "errors_plot"):
            parts.append(_embedded_image(out_dir, r.artifacts.get(key), f"{key} {r.name}"))
        settings = html_text(json.dumps(json_ready(r.settings), indent=1))
        parts.append(f"<details><summary>settings</summary><pre>{settings}</pre></details>")
    parts.append("</body></html>")
    return "\n".join(p for p in parts if p)


def write_reports(results: list[ScenarioResult], out_dir: Path, title: str) -> dict[str, Path]:
    out_dir = Path(out_dir)
    paths = {
        "metrics": out_dir / "metrics.json",
        "junit": out_dir / "junit.xml",
        "markdown": out_dir / "report.md",
        "html": out_dir / "report.html",
    }
    doc = metrics_document(results, title)
    atomic_write_bytes(paths["metrics"], (dumps(doc, indent=2) + "\n").encode())
    atomic_write_bytes(paths["junit"], junit_xml(results, title))
    atomic_write_bytes(paths["markdown"], report_markdown(results, title).encode())
    atomic_write_bytes(paths["html"], report_html(results, title, out_dir).encode())
    return paths
