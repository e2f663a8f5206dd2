"""Scenario loading: the built-in library, files on disk, and ``--set`` overrides."""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from scenarios.schema import Scenario, ScenarioError

LIBRARY_DIR = Path(__file__).parent / "library"


def library_paths() -> dict[str, Path]:
    """Scenario name -> file for every TOML file of the built-in library."""
    out: dict[str, Path] = {}
    for path in sorted(LIBRARY_DIR.glob("*.toml")):
        with path.open("rb") as fh:
            name = tomllib.load(fh).get("name", path.stem)
        if name != path.stem:
            raise ScenarioError(f"{path.name}: name = {name!r} must equal the file stem {path.stem!r}")
        out[name] = path
    return out


def list_library() -> list[Scenario]:
    return [load(p) for p in library_paths().values()]


def parse_override(text: str) -> tuple[str, Any]:
    """``"booms.*.rigid=true"`` -> ``("booms.*.rigid", True)``; the value is read as TOML, else as a string."""
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected dotted.key=value")
    key, value = (s.strip() for s in text.split("=", 1))
    if not key:
        raise ScenarioError(f"--set {text!r}: empty key")
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value
    return key, parsed


#: keys that exclude each other within one table: setting one by override drops the other
EXCLUSIVE_KEYS = {
    "duration_s": ("duration_orbits",),
    "duration_orbits": ("duration_s",),
    **{f"{a}_rate_radps": (f"{a}_rate_thetadot",) for a in ("roll", "yaw", "pitch")},
    **{f"{a}_rate_thetadot": (f"{a}_rate_radps",) for a in ("roll", "yaw", "pitch")},
    "deploy_profile_t_s": ("deploy_rate_mps", "deploy_start_s"),
    "deploy_rate_mps": ("deploy_profile_t_s", "deploy_profile_length_m"),
}


def _set(table: dict[str, Any], key: str, value: Any) -> None:
    for other in EXCLUSIVE_KEYS.get(key, ()):
        table.pop(other, None)
    table[key] = value


def apply_overrides(raw: Mapping[str, Any], overrides: Iterable[str | tuple[str, Any]]) -> dict[str, Any]:
    """Return a copy of a raw scenario table with dotted-key overrides applied.

    ``booms.*.key`` sets every boom, ``booms.2.key`` the second boom (1-based),
    ``booms.NAME.key`` the boom of that name. Validation happens afterwards,
    exactly as for a file. Setting one of two exclusive keys (``output.duration_s``
    and ``output.duration_orbits``, a rate in rad/s and in theta') drops the other.
    """
    data = copy.deepcopy(dict(raw))
    for item in overrides:
        key, value = parse_override(item) if isinstance(item, str) else item
        parts = key.split(".")
        if parts[0] == "booms":
            if len(parts) != 3:
                raise ScenarioError(f"--set {key}: boom keys take the form booms.<*|index|name>.<key>")
            booms = data.get("booms", [])
            sel = parts[1]
            if sel == "*":
                targets = booms
            elif sel.isdigit():
                idx = int(sel)
                if not 1 <= idx <= len(booms):
                    raise ScenarioError(f"--set {key}: boom index {idx} out of range 1..{len(booms)}")
                targets = [booms[idx - 1]]
            else:
                targets = [b for b in booms if b.get("name") == sel]
                if not targets:
                    raise ScenarioError(f"--set {key}: no boom named {sel!r}")
            for boom in targets:
                _set(boom, parts[2], value)
            continue
        node = data
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ScenarioError(f"--set {key}: {part!r} is not a table")
            node = child
        _set(node, parts[-1], value)
    return data


def load(name_or_path: str | Path, overrides: Iterable[str | tuple[str, Any]] = ()) -> Scenario:
    """Load a library scenario by name, or a TOML file by path, and validate it."""
    path = Path(name_or_path)
    if not (path.suffix == ".toml" and path.exists()):
        paths = library_paths()
        if str(name_or_path) not in paths:
            raise ScenarioError(
                f"unknown scenario {str(name_or_path)!r}: not a .toml file and not in the library "
                f"(xval list shows {len(paths)} names)"
            )
        path = paths[str(name_or_path)]
    try:
        with path.open("rb") as fh:
            raw = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: invalid TOML: {exc}") from exc
    data = apply_overrides(raw, overrides)
    try:
        return Scenario.from_dict(data)
    except ScenarioError as exc:
        raise ScenarioError(f"{path.name}: {exc}") from exc
