"""What produced a result, and proof that a stored file is what was written (``docs/comparisons.md``, "Identity").

Everything the suite stores and later reuses, gates or reports (a cached trajectory, a pair's ``result.json``, a
run's ``metrics.json``, a baseline, a certificate) carries an *identity*: the scenario's content after overrides
(its hash, its grid, how it was loaded, the validated table itself), each model's name, version, code fingerprint and
parsed options, the fingerprint of the judging code (``comparisons/`` and ``scenarios/``), and the versions of the
packages that decide results. It is reused only when that identity equals the installed one, part by part; the
mismatch is named (:func:`scenario_changes`, :func:`model_changes`, :func:`environment_changes`). A stored
document also carries the *digest* of its own content (:func:`seal`): one that does not verify was edited after it
was written and is never believed.

A model's code fingerprint is the source of the package that holds its ``simulate`` (plus its declared
``source_packages`` and ``scenarios/``), or what its ``fingerprint`` hook returns (an external model: the files it
reads). A model whose code cannot be fingerprinted (a function with no source file) has no fingerprint: its results
are never reused.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib.util
import inspect
import json
import platform
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from comparisons.core.jsonio import json_ready

if TYPE_CHECKING:
    from scenarios.model_interface import ModelSpec
    from scenarios.schema import Scenario

#: distributions whose versions can change a model's numbers or a judgement (absent ones are recorded as absent)
RESULT_PACKAGES = ("numpy", "scipy", "numba", "llvmlite", "pandas", "pyarrow", "exudyn", "bsk", "deploying-boom-xval")
#: the packages of the judging code: a stored judgement is reused only with the same source
JUDGING_PACKAGES = ("comparisons", "scenarios")
#: the problem statement's code, shared by every model: part of each model's fingerprint
PROBLEM_PACKAGES = ("scenarios",)


# --------------------------------------------------------------------------- digests
def canonical_json(doc: Any) -> str:
    """The one serialisation every digest is taken of: strict JSON, sorted keys, no whitespace."""
    return json.dumps(json_ready(doc), sort_keys=True, separators=(",", ":"), allow_nan=False)


def sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def content_digest(doc: Mapping[str, Any]) -> str:
    """sha256 of ``doc`` without its ``digest`` key."""
    return sha256_text(canonical_json({k: v for k, v in doc.items() if k != "digest"}))


def seal(doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` with ``digest`` set to the digest of the rest of it."""
    doc["digest"] = content_digest(doc)
    return doc


def seal_problem(doc: Any) -> str | None:
    """Why a stored document's digest does not prove it unchanged (None: it verifies)."""
    if not isinstance(doc, Mapping):
        return "not a JSON object"
    digest = doc.get("digest")
    if not isinstance(digest, str) or not digest:
        return "it carries no content digest (written by an older version, or edited)"
    try:
        actual = content_digest(doc)
    except (TypeError, ValueError) as exc:
        return f"its content cannot be digested ({exc})"
    if actual != digest:
        return "its content digest does not verify: it was edited after it was written"
    return None


#: trajectory metadata that differs between two runs of the same code on the same input (not part of its digest)
VOLATILE_ATTRS = ("wall_time_s",)


def trajectory_digest(df: Any) -> str:
    """Digest of a trajectory's data: its columns (names, dtypes, values) and its metadata but the run's wall time,
    so that the same model's same output written twice has one digest (the file's bytes need not be equal)."""
    import numpy as np

    h = hashlib.sha256()
    for column in df.columns:
        values = df[column].to_numpy()
        h.update(f"{column}\0{values.dtype.str}\0".encode())
        if values.dtype.kind in "biuf":
            h.update(np.ascontiguousarray(values).tobytes())
        else:
            h.update("\0".join(map(str, values.tolist())).encode())
    attrs = {k: v for k, v in dict(df.attrs).items() if k not in VOLATILE_ATTRS}
    h.update(canonical_json(attrs).encode())
    return "trajectory:" + h.hexdigest()


# --------------------------------------------------------------------------- source fingerprints
def _module_origin(module: str) -> list[Path] | None:
    """The source files of a top-level module or package (without importing it), or None when it has none."""
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        spec = None
    if spec is None:
        loaded = sys.modules.get(module)
        file = getattr(loaded, "__file__", None)
        return [Path(file)] if file and Path(file).is_file() else None
    if spec.submodule_search_locations:
        files: list[Path] = []
        for folder in spec.submodule_search_locations:
            files += [p for p in Path(folder).rglob("*.py") if "__pycache__" not in p.parts]
        return sorted(files)
    if spec.origin and Path(spec.origin).is_file():
        return [Path(spec.origin)]
    return None


def source_fingerprint(packages: Iterable[str]) -> str | None:
    """sha256 over the source files of ``packages`` (names and bytes, in order); None when one has no source."""
    h = hashlib.sha256()
    for pkg in packages:
        files = _module_origin(pkg)
        if files is None:
            return None
        roots = [p for p in files if p.name == "__init__.py" and p.parent.name == pkg]
        base = roots[0].parent if roots else (files[0].parent if files else Path("."))
        for path in files:
            try:
                rel = path.relative_to(base).as_posix()
            except ValueError:
                rel = path.name
            h.update(f"{pkg}/{rel}\0".encode())
            h.update(path.read_bytes())
            h.update(b"\0")
    return h.hexdigest()


def judging_code() -> str:
    """Fingerprint of the comparison and problem-statement source: a stored judgement is reused only with the same."""
    return source_fingerprint(JUDGING_PACKAGES) or "unknown"


def simulate_package(simulate: Any) -> str | None:
    """The top-level package of the module that defines ``simulate`` (None: no module, e.g. ``__main__``)."""
    fn = inspect.unwrap(getattr(simulate, "func", simulate))  # functools.partial, decorated functions
    module = getattr(fn, "__module__", None)
    if not module or module == "__main__":
        return None
    return module.split(".")[0]


def model_packages(spec: ModelSpec) -> tuple[str, ...] | None:
    """The packages whose source a model's results depend on: the one holding its ``simulate``, its declared
    ``source_packages`` and the problem statement; None when ``simulate`` belongs to no importable module."""
    own = simulate_package(spec.simulate)
    if own is None:
        return None
    return tuple(dict.fromkeys((own, *spec.hints.source_packages, *PROBLEM_PACKAGES)))


def model_code(spec: ModelSpec, scenario: Scenario | None = None) -> str | None:
    """The model's code fingerprint for ``scenario`` (None: it cannot be fingerprinted, so nothing of it is reused)."""
    hook = spec.hints.fingerprint
    if hook is not None:
        try:
            value = hook(scenario)
        except Exception:  # noqa: BLE001 - a fingerprint that fails is no fingerprint: never reused
            return None
        return value if isinstance(value, str) and value else None
    packages = model_packages(spec)
    return source_fingerprint(packages) if packages is not None else None


def options_record(options: Any) -> Any:
    """Parsed model options as plain JSON data (a dataclass field by field, a mapping as is, else its repr)."""
    if dataclasses.is_dataclass(options) and not isinstance(options, type):
        return json_ready(dataclasses.asdict(options))
    if isinstance(options, Mapping):
        return json_ready(dict(options))
    if options is None:
        return None
    return repr(options)


def model_identity(spec: ModelSpec, scenario: Scenario, options: Any = None) -> dict[str, Any]:
    """Name, version, code fingerprint (and what it covers) and parsed options of ``spec`` for ``scenario``
    (``options``: the run's parsed options; None: parsed here)."""
    options = spec.options(scenario) if options is None else options
    packages = model_packages(spec) if spec.hints.fingerprint is None else None
    return {
        "name": spec.name,
        "version": str(spec.version),
        "code": model_code(spec, scenario),
        "code_covers": list(packages) if packages is not None else ["its own fingerprint hook"],
        "options": options_record(options),
    }


# --------------------------------------------------------------------------- the command
_COMMAND: list[str] = []


def set_command(argv: Iterable[str]) -> None:
    """Record the command this process runs (``xval ...``), for the documents it writes."""
    _COMMAND[:] = [str(a) for a in argv]


def command_line() -> list[str]:
    """The command recorded by :func:`set_command`, else this process's arguments."""
    return list(_COMMAND) if _COMMAND else [Path(sys.argv[0]).name, *sys.argv[1:]]


def run_identity() -> dict[str, Any]:
    """What a whole run's document (metrics.json, a certificate) records of how it was made."""
    return {"command": command_line(), "judging_code": judging_code(), "environment": environment()}


# --------------------------------------------------------------------------- environment
@functools.cache
def environment() -> dict[str, Any]:
    """The interpreter, platform and the versions of :data:`RESULT_PACKAGES` (fixed for a process)."""
    from importlib.metadata import PackageNotFoundError, version

    packages = {}
    for dist in RESULT_PACKAGES:
        try:
            packages[dist] = version(dist)
        except PackageNotFoundError:
            packages[dist] = "absent"
    return {
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "platform": f"{platform.system()}-{platform.machine()}",
        "packages": packages,
    }


# --------------------------------------------------------------------------- scenarios
def grid(scenario: Scenario) -> dict[str, Any]:
    t = scenario.times_s()
    return {"n_samples": int(t.size), "step_s": float(scenario.output.step_s), "duration_s": float(t[-1])}


def scenario_identity(scenario: Scenario) -> dict[str, Any]:
    """The scenario a result is of: name, content hash (after overrides), problem hash, output grid, how it was
    loaded (library name or file, and the overrides) and the validated table itself (so a reviewer can rebuild it)."""
    return {
        "name": scenario.name,
        "content_hash": scenario.content_hash,
        "problem_hash": scenario.problem_hash,
        "grid": grid(scenario),
        "origin": dict(scenario.origin),
        "raw": json_ready(dict(scenario.raw)),
    }


def scenario_summary(ident: Mapping[str, Any]) -> dict[str, Any]:
    """The part of a scenario identity a baseline keeps (its table too, so that a mismatch can be named)."""
    return {k: ident.get(k) for k in ("name", "content_hash", "problem_hash", "grid", "raw")}


# --------------------------------------------------------------------------- naming a mismatch
def _cut(x: Any, n: int = 60) -> str:
    text = json.dumps(x, sort_keys=True, default=str) if not isinstance(x, str) else repr(x)
    return text if len(text) <= n else text[: n - 3] + "..."


def table_changes(old: Any, new: Any, prefix: str = "", limit: int = 6) -> list[str]:
    """Dotted keys whose values differ between two JSON tables, as ``key: old -> new`` (at most ``limit``)."""
    out: list[str] = []

    def walk(a: Any, b: Any, key: str) -> None:
        if len(out) > limit:
            return
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            for k in sorted(set(a) | set(b), key=str):
                walk(a.get(k, "<absent>"), b.get(k, "<absent>"), f"{key}.{k}" if key else str(k))
        elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                walk(x, y, f"{key}[{i + 1}]")
        elif a != b:
            out.append(f"{key or '(whole table)'}: {_cut(a)} -> {_cut(b)}")

    walk(old, new, prefix)
    if len(out) > limit:
        out = out[:limit] + ["..."]
    return out


def scenario_changes(stored: Mapping[str, Any], current: Mapping[str, Any]) -> list[str]:
    """What differs between two scenario identities, named: the grid first, then the keys of the table."""
    if stored.get("content_hash") == current.get("content_hash"):
        return []
    out = []
    if stored.get("name") != current.get("name"):
        out.append(f"another scenario: {stored.get('name')!r} -> {current.get('name')!r}")
    g0, g1 = stored.get("grid") or {}, current.get("grid") or {}
    if g0 != g1:
        out.append(
            "output grid: "
            + ", ".join(
                f"{k} {_cut(g0.get(k))} -> {_cut(g1.get(k))}"
                for k in sorted(set(g0) | set(g1))
                if g0.get(k) != g1.get(k)
            )  # fmt: skip
        )
    if isinstance(stored.get("raw"), Mapping) and isinstance(current.get("raw"), Mapping):
        out += table_changes(stored["raw"], current["raw"])
    elif stored.get("problem_hash") != current.get("problem_hash"):
        out.append("the physical problem differs (problem hash)")
    else:
        out.append("its criteria, texts or model options differ (content hash)")
    return out or ["its content differs (content hash)"]


def model_changes(stored: Mapping[str, Any] | None, current: Mapping[str, Any]) -> list[str]:
    """What differs between a model's stored and installed identity, named."""
    name = current.get("name")
    if not isinstance(stored, Mapping):
        return [f"model {name}: no identity was stored"]
    if current.get("code") is None:
        return [f"model {name}: its code cannot be fingerprinted, so nothing of it is reused"]
    out = []
    if stored.get("name") != name:
        out.append(f"another model: {stored.get('name')!r} -> {name!r}")
    if stored.get("version") != current.get("version"):
        out.append(f"model {name}: version {stored.get('version')} -> {current.get('version')}")
    if stored.get("code") != current.get("code"):
        old = str(stored.get("code"))[:12]
        out.append(f"model {name}: code changed (fingerprint {old} -> {str(current.get('code'))[:12]})")
    if stored.get("options") != current.get("options"):
        diff = table_changes(stored.get("options"), current.get("options"), f"{name}")
        out.append(f"model {name}: options changed ({'; '.join(diff) or 'differ'})")
    return out


def environment_changes(stored: Mapping[str, Any] | None, current: Mapping[str, Any]) -> list[str]:
    if not isinstance(stored, Mapping):
        return ["no environment was stored"]
    out = []
    for key in ("python", "implementation", "platform"):
        if stored.get(key) != current.get(key):
            out.append(f"{key} {stored.get(key)} -> {current.get(key)}")
    old, new = stored.get("packages") or {}, current.get("packages") or {}
    for dist in sorted(set(old) | set(new)):
        if old.get(dist) != new.get(dist):
            out.append(f"package {dist} {old.get(dist, 'absent')} -> {new.get(dist, 'absent')}")
    return out
