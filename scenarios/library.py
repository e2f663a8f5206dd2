"""Scenario loading: the built-in library, files on disk, and ``--set`` overrides."""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from scenarios.files import read_toml_file
from scenarios.schema import Scenario, ScenarioError
from scenarios.tables import show_value

LIBRARY_DIR = Path(__file__).parent / "library"
#: largest scenario file read (the library's are ~2 kB); a bigger one is refused before reading
MAX_FILE_BYTES = 1_000_000


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a scenario (or suite) TOML file; every failure is a ScenarioError naming the path.

    Refused (``scenarios.files.read_toml_file``): a missing path, a directory or any non-regular file (a FIFO would
    block), a file not ending in ``.toml``, a file above MAX_FILE_BYTES, an unreadable file, bytes that are not
    UTF-8, nesting deeper than the parser may recurse, invalid TOML and integers too long to convert.
    """
    return read_toml_file(Path(path), "scenario file", MAX_FILE_BYTES, error=ScenarioError)


def library_paths() -> dict[str, Path]:
    """Scenario name -> file for every TOML file of the built-in library."""
    out: dict[str, Path] = {}
    for path in sorted(LIBRARY_DIR.glob("*.toml")):
        name = read_toml(path).get("name", path.stem)
        if name != path.stem:
            raise ScenarioError(f"{path.name}: name = {name!r} must equal the file stem {path.stem!r}")
        out[name] = path
    return out


def list_library() -> list[Scenario]:
    return [load(p) for p in library_paths().values()]


def _key_text(key: str) -> str:
    """A dotted key as typed, or its short repr when it is long or has unprintable characters."""
    return key if len(key) <= 200 and key.isprintable() else show_value(key)


def parse_override(text: str) -> tuple[str, Any]:
    """``"booms.*.rigid=true"`` -> ``("booms.*.rigid", True)``; the value is read as TOML, else as a string."""
    if not isinstance(text, str) or "=" not in text:
        raise ScenarioError(f"--set {show_value(text)}: expected dotted.key=value")
    key, value = (s.strip() for s in text.split("=", 1))
    if not key:
        raise ScenarioError(f"--set {show_value(text)}: empty key")
    if any(not part for part in key.split(".")):
        raise ScenarioError(f"--set {_key_text(key)}: empty segment in the dotted key")
    if "\n" in value or "\r" in value:
        raise ScenarioError(f"--set {_key_text(key)}: the value must be on one line")
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value
    except (ValueError, RecursionError) as exc:  # a 5000-digit integer; absurd nesting
        raise ScenarioError(f"--set {_key_text(key)}: value cannot be parsed ({str(exc)[:120]})") from exc
    return key, parsed


#: keys that exclude each other within one table: setting one by override drops the other
EXCLUSIVE_KEYS = {
    "duration_s": ("duration_orbits",),
    "duration_orbits": ("duration_s",),
    **{f"{a}_rate_radps": (f"{a}_rate_thetadot",) for a in ("roll", "yaw", "pitch")},
    **{f"{a}_rate_thetadot": (f"{a}_rate_radps",) for a in ("roll", "yaw", "pitch")},
    "deploy_profile_t_s": ("deploy_rate_mps", "deploy_start_s"),
    "deploy_rate_mps": ("deploy_profile_t_s", "deploy_profile_length_m"),
    # an initial deflection is given as the physical tip fraction or as the first-mode coordinate
    **{f"tip_{d}_initial_fraction": (f"mode1_{d}_initial_fraction",) for d in ("v", "w")},
    **{f"mode1_{d}_initial_fraction": (f"tip_{d}_initial_fraction",) for d in ("v", "w")},
}


def _set(table: dict[str, Any], key: str, value: Any) -> None:
    for other in EXCLUSIVE_KEYS.get(key, ()):
        table.pop(other, None)
    table[key] = value


#: a boom's sub-tables an override can reach (``booms.1.taper.density_tip_kgpm=0.05``)
BOOM_SUBTABLES = ("distribution", "taper")


def _set_property_table(boom: dict[str, Any], table: str, name: str, value: Any, key: str) -> None:
    """Set a key of a boom's ``distribution`` or ``taper`` table. A property is given once (docs/scenarios.md), so
    the boom-level key of the same property and the other table are dropped, as exclusive keys are."""
    other = BOOM_SUBTABLES[1 - BOOM_SUBTABLES.index(table)]
    boom.pop(other, None)
    if name.startswith("density"):
        boom.pop("density_kgpm", None)
    elif name.startswith("bending_stiffness"):
        for k in ("bending_stiffness_Nm2", "bending_stiffness_v_Nm2", "bending_stiffness_w_Nm2"):
            boom.pop(k, None)
    sub = boom.setdefault(table, {})
    if not isinstance(sub, dict):
        raise ScenarioError(f"--set {key}: {table!r} is not a table")
    sub[name] = value


def apply_overrides(raw: Mapping[str, Any], overrides: Iterable[str | tuple[str, Any]]) -> dict[str, Any]:
    """Return a copy of a raw scenario table with dotted-key overrides applied.

    ``booms.*.key`` sets every boom, ``booms.2.key`` the second boom (1-based),
    ``booms.NAME.key`` the boom of that name; ``booms.1.taper.density_tip_kgpm`` a key of a boom's ``distribution``
    or ``taper`` table (dropping the boom-level key of the same property). Validation happens afterwards,
    exactly as for a file. Setting one of two exclusive keys (``output.duration_s``
    and ``output.duration_orbits``, a rate in rad/s and in theta') drops the other.
    """
    data = copy.deepcopy(dict(raw))
    for item in overrides:
        if isinstance(item, str):
            key, value = parse_override(item)
        elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str) and item[0]:
            key, value = item
        else:
            raise ScenarioError(f"--set {show_value(item)}: expected 'dotted.key=value' or a (key, value) pair")
        parts = key.split(".")
        if any(not part for part in parts):
            raise ScenarioError(f"--set {_key_text(key)}: empty segment in the dotted key")
        if parts[0] == "booms":
            if not (len(parts) == 3 or (len(parts) == 4 and parts[2] in BOOM_SUBTABLES)):
                raise ScenarioError(
                    f"--set {key}: boom keys take the form booms.<*|index|name>.<key> or "
                    f"booms.<*|index|name>.<{'|'.join(BOOM_SUBTABLES)}>.<key>"
                )
            booms = data.get("booms", [])
            if not isinstance(booms, list) or not all(isinstance(b, dict) for b in booms):
                raise ScenarioError(f"--set {key}: booms: expected an array of tables [[booms]]")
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
                if len(parts) == 4:
                    _set_property_table(boom, parts[2], parts[3], value, key)
                else:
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


def _is_path_like(text: str) -> bool:
    """Read as a file, never as a library name: it ends in .toml or contains a path separator."""
    return text.endswith(".toml") or os.sep in text or bool(os.altsep and os.altsep in text)


def _exists(text: str) -> bool:
    try:
        return os.path.lexists(text)
    except (OSError, ValueError):  # a NUL byte, a name too long
        return False


def load(name_or_path: str | Path, overrides: Iterable[str | tuple[str, Any]] = ()) -> Scenario:
    """Load a library scenario by name, or a TOML file by path, and validate it.

    A ``.toml`` name or one with a path separator is a file; otherwise a library name, else an existing path
    (which ``read_toml`` refuses unless it is a regular ``.toml`` file), else an unknown name, refused naming it.
    """
    if not isinstance(name_or_path, (str, Path)):
        raise ScenarioError(f"scenario: expected a library name or a .toml path, got {show_value(name_or_path)}")
    text = str(name_or_path)
    if _is_path_like(text):
        path = Path(text)
    else:
        paths = library_paths()
        if text in paths:
            path = paths[text]
        elif _exists(text):
            path = Path(text)
        else:
            raise ScenarioError(
                f"unknown scenario {show_value(text)}: not a .toml file and not in the library "
                f"(xval list shows {len(paths)} names)"
            )
    overrides = list(overrides)
    raw = read_toml(path)
    data = apply_overrides(raw, overrides)
    try:
        scenario = Scenario.from_dict(data)
    except ScenarioError as exc:
        raise ScenarioError(f"{path.name}: {exc}") from exc
    library = path.parent.resolve() == LIBRARY_DIR.resolve()
    origin = {"source": scenario.name if library else str(path), "library": library,
              "overrides": [o if isinstance(o, str) else f"{o[0]}={json.dumps(o[1])}" for o in overrides]}  # fmt: skip
    return dataclasses.replace(scenario, origin=origin)


def load_library(name: str, overrides: Iterable[str | tuple[str, Any]] = (), what: str = "scenario") -> Scenario:
    """A scenario of the built-in library by name, never a file: for names read from stored files (a trajectory's
    metadata, a result), which must not decide which file on disk is opened (``docs/comparisons.md``)."""
    if not isinstance(name, str) or _is_path_like(name):
        raise ScenarioError(f"{what} {show_value(name)}: not a library scenario name (a name read from a file is never "
                            "opened as a path; give the file on the command line)")  # fmt: skip
    paths = library_paths()
    if name not in paths:
        raise ScenarioError(
            f"{what} {show_value(name)}: not in the scenario library (xval list shows {len(paths)} names)"
        )
    return load(paths[name], overrides)
