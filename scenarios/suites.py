"""Named suites of library scenarios (``scenarios/suites.toml``).

A suite is a table with ``description`` (a string), ``scenarios`` (names, or tables ``{name = ..., set = [...]}``),
``tags`` (library scenarios carrying any of them) and ``set`` (overrides for every entry, before the entry's own).
Every malformed entry is a ScenarioError naming the suite and the key (``suite quick: scenarios[2].set: ...``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from scenarios.library import library_paths, list_library, load, read_toml
from scenarios.schema import Scenario, ScenarioError
from scenarios.tables import show_value

SUITES_FILE = Path(__file__).with_name("suites.toml")
_SUITE_KEYS = ("description", "scenarios", "tags", "set")


@dataclass(frozen=True)
class SuiteEntry:
    name: str
    overrides: tuple[str, ...] = ()

    def load(self, extra: tuple[str, ...] = ()) -> Scenario:
        return load(self.name, self.overrides + tuple(extra))


def _read(file: str | Path | None) -> dict[str, Any]:
    return read_toml(SUITES_FILE if file is None else file)


def _strings(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
        raise ScenarioError(f"{where}: expected a list of strings, got {show_value(value)}")
    return tuple(value)


def _spec(data: dict[str, Any], name: str, option: str = "--suite") -> dict[str, Any]:
    if name not in data:
        raise ScenarioError(f"{option} {show_value(name)}: unknown suite (known: {sorted(data)})")
    spec = data[name]
    if not isinstance(spec, dict):
        raise ScenarioError(f"suite {name}: expected a table, got {show_value(spec)}")
    unknown = set(spec) - set(_SUITE_KEYS)
    if unknown:
        raise ScenarioError(f"suite {name}: unknown keys {sorted(unknown)} (known: {', '.join(_SUITE_KEYS)})")
    if "description" in spec and not isinstance(spec["description"], str):
        raise ScenarioError(f"suite {name}: description: expected a string, got {show_value(spec['description'])}")
    return spec


def suite_names(file: str | Path | None = None) -> list[str]:
    return list(_read(file))


def suite(name: str, file: str | Path | None = None, option: str = "--suite") -> list[SuiteEntry]:
    """The entries of one suite, each checked against the library (the scenarios themselves load later)."""
    return _entries(_spec(_read(file), name, option), name)


def is_suite_path(text: str) -> bool:
    """A suite given as a path (a folder of scenario files, or a ``.toml`` file), not a built-in suite's name."""
    return text.endswith(".toml") or "/" in text or Path(text).is_dir()


def suite_from_path(path: str | Path) -> list[SuiteEntry]:
    """A user's own suite: a folder of scenario files (each ``*.toml`` one entry), one scenario file, or a suite
    file (the keys of a ``suites.toml`` table at its top level: ``description``, ``scenarios`` (library names or
    scenario files relative to it), ``tags``, ``set``)."""
    path = Path(path)
    if path.is_dir():
        files = sorted(p for p in path.glob("*.toml") if p.is_file())
        if not files:
            raise ScenarioError(f"suite {path}: a folder with no scenario files (*.toml)")
        return [SuiteEntry(str(p)) for p in files]
    data = read_toml(path)
    if "hub" in data or "booms" in data:  # a scenario file, not a suite file
        return [SuiteEntry(str(path))]
    unknown = set(data) - set(_SUITE_KEYS)
    if unknown:
        raise ScenarioError(f"suite {path}: unknown keys {sorted(unknown)} (known: {', '.join(_SUITE_KEYS)})")
    return _entries(data, str(path), base=path.parent)


def _entries(spec: dict[str, Any], name: str, base: Path | None = None) -> list[SuiteEntry]:
    """Entries of a suite table; ``base``: the folder scenario files of a user's suite file are relative to."""
    common = _strings(spec.get("set", []), f"suite {name}: set")  # for every entry, before the entry's own
    items = spec.get("scenarios", [])
    if not isinstance(items, list):
        raise ScenarioError(f"suite {name}: scenarios: expected a list, got {show_value(items)}")
    entries: list[SuiteEntry] = []
    known = library_paths()
    for i, item in enumerate(items, start=1):
        where = f"suite {name}: scenarios[{i}]"
        if isinstance(item, str):
            entry_name, own = item, ()
        elif isinstance(item, dict):
            extra = set(item) - {"name", "set"}
            if extra:
                raise ScenarioError(f"{where}: unknown keys {sorted(extra)} (known: name, set)")
            if not isinstance(item.get("name"), str):
                raise ScenarioError(f"{where}.name: expected a scenario name, got {show_value(item.get('name'))}")
            entry_name, own = item["name"], _strings(item.get("set", []), f"{where}.set")
        else:
            raise ScenarioError(
                f"{where}: expected a name or a table {{name = ..., set = [...]}}, got {show_value(item)}"
            )
        if base is not None and entry_name.endswith(".toml"):  # a user's suite names its own scenario files
            file = (base / entry_name) if not Path(entry_name).is_absolute() else Path(entry_name)
            if not file.is_file():
                raise ScenarioError(f"{where}: scenario file {show_value(entry_name)} not found beside the suite")
            entry_name = str(file)
        elif entry_name not in known:
            raise ScenarioError(f"{where}: scenario {show_value(entry_name)} is not in the library")
        entries.append(SuiteEntry(entry_name, common + own))
    if "tags" in spec:
        wanted = set(_strings(spec["tags"], f"suite {name}: tags"))
        named = {e.name for e in entries}  # a scenario named explicitly keeps its own overrides
        entries += [SuiteEntry(s.name, common) for s in list_library() if wanted & set(s.tags) and s.name not in named]
    return entries


def describe(name: str, file: str | Path | None = None) -> str:
    return _spec(_read(file), name).get("description", "")
