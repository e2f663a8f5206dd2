"""Named suites of library scenarios (``scenarios/suites.toml``)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from scenarios.library import library_paths, list_library, load
from scenarios.schema import Scenario, ScenarioError

SUITES_FILE = Path(__file__).with_name("suites.toml")


@dataclass(frozen=True)
class SuiteEntry:
    name: str
    overrides: tuple[str, ...] = ()

    def load(self, extra: tuple[str, ...] = ()) -> Scenario:
        return load(self.name, self.overrides + tuple(extra))


def suite_names() -> list[str]:
    return list(tomllib.loads(SUITES_FILE.read_text()))


def suite(name: str) -> list[SuiteEntry]:
    data = tomllib.loads(SUITES_FILE.read_text())
    if name not in data:
        raise ScenarioError(f"--suite {name}: unknown suite (known: {sorted(data)})")
    spec = data[name]
    unknown = set(spec) - {"description", "scenarios", "tags", "set"}
    if unknown:
        raise ScenarioError(f"suite {name}: unknown keys {sorted(unknown)} (known: description, scenarios, tags, set)")
    common = tuple(spec.get("set", ()))  # overrides for every entry, before the entry's own
    entries: list[SuiteEntry] = []
    known = library_paths()
    for item in spec.get("scenarios", []):
        own = () if isinstance(item, str) else tuple(item.get("set", ()))
        entry = SuiteEntry(item if isinstance(item, str) else item["name"], common + own)
        if entry.name not in known:
            raise ScenarioError(f"suite {name}: scenario {entry.name!r} is not in the library")
        entries.append(entry)
    if "tags" in spec:
        wanted = set(spec["tags"])
        entries += [SuiteEntry(s.name, common) for s in list_library() if wanted & set(s.tags)]
    return entries


def describe(name: str) -> str:
    return tomllib.loads(SUITES_FILE.read_text())[name].get("description", "")
