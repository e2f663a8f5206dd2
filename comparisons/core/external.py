"""Trajectories from tools that are not Python: a CSV or Parquet file and a column map (``docs/models.md``).

A column map is a TOML file, validated like a scenario (every error names the key)::

    model = "my_simulator"                 # the name the reports use for this trajectory
    angle_convention = "lips_modi"         # the attitude angles' sequence: docs/conventions.md (only this one today)
    capabilities = ["rigid_booms"]         # optional, for certify: what the tool represents (default: everything)
    delimiter = ","                        # optional, CSV only

    [columns]                              # schema column = "their column" (unit: the schema's)
    t_s = "time"
    # or a table: their name, their unit (converted), a sign or scale, or a constant for a column they lack
    pitch_rad = { from = "theta", unit = "deg" }
    boom1_tip_v_m = { from = "tip_y", unit = "mm", scale = -1.0 }
    boom1_length_m = { value = 100.0 }

Every schema column of the scenario must be mapped (``docs/trajectory.md``); the file's times must be the
scenario's output grid (no interpolation: the suite compares on the grid every model is asked for).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from comparisons.core.errors import InputError
from scenarios import trajectory as schema
from scenarios.model_interface import CAPABILITIES

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario

#: unit -> (schema unit, factor to it)
UNITS: dict[str, tuple[str, float]] = {
    "s": ("s", 1.0), "min": ("s", 60.0), "h": ("s", 3600.0),
    "rad": ("rad", 1.0), "deg": ("rad", math.pi / 180.0),
    "rad/s": ("rad/s", 1.0), "deg/s": ("rad/s", math.pi / 180.0), "rpm": ("rad/s", 2.0 * math.pi / 60.0),
    "m": ("m", 1.0), "mm": ("m", 1e-3), "cm": ("m", 1e-2), "km": ("m", 1e3),
    "N m s": ("N m s", 1.0), "kg m^2/s": ("N m s", 1.0),
    "1": ("1", 1.0),
}  # fmt: skip
ANGLE_CONVENTIONS = ("lips_modi",)
MAX_FILE_BYTES = 2 * 1024**3


class ColumnMapError(InputError):
    """A column map or an external trajectory that cannot be read as the map says; names the key or column."""


@dataclass(frozen=True)
class Source:
    """Where one schema column comes from: their column (with unit factor and scale), or a constant."""

    column: str | None
    factor: float = 1.0
    value: float | None = None


@dataclass(frozen=True)
class ColumnMap:
    model: str
    angle_convention: str
    columns: dict[str, Source]
    capabilities: frozenset[str] = field(default_factory=lambda: frozenset(CAPABILITIES))
    delimiter: str = ","
    path: str = ""


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ColumnMapError(f"{key}: expected a number, got {value!r}")
    try:
        x = float(value)
    except OverflowError as exc:
        raise ColumnMapError(f"{key}: {value!r} is too large") from exc
    if not math.isfinite(x) or abs(x) > 1e15:
        raise ColumnMapError(f"{key}: a finite number of magnitude <= 1e15, got {value!r}")
    return x


def parse_column_map(data: Mapping[str, Any], path: str = "") -> ColumnMap:
    """Validate a column map table; errors name the key."""
    known = {"model", "angle_convention", "capabilities", "delimiter", "columns"}
    for key in data:
        if key not in known:
            raise ColumnMapError(f"{key}: unknown key (known: {sorted(known)})")
    from scenarios import check_safe_name

    model = data.get("model")
    if not isinstance(model, str):
        raise ColumnMapError("model: required, the name of the tool that made the trajectory")
    try:
        check_safe_name(model, "model")
    except ValueError as exc:
        raise ColumnMapError(str(exc)) from exc
    conv = data.get("angle_convention", "lips_modi")
    if conv not in ANGLE_CONVENTIONS:
        raise ColumnMapError(f"angle_convention: one of {list(ANGLE_CONVENTIONS)} (docs/conventions.md), got {conv!r}")
    caps = data.get("capabilities", sorted(CAPABILITIES))
    if not isinstance(caps, list) or not all(isinstance(c, str) and c in CAPABILITIES for c in caps):
        raise ColumnMapError(f"capabilities: a list drawn from {sorted(CAPABILITIES)}, got {caps!r}")
    delim = data.get("delimiter", ",")
    if not isinstance(delim, str) or len(delim) != 1 or delim in '\n\r"':
        raise ColumnMapError(f"delimiter: one character, got {delim!r}")
    raw = data.get("columns")
    if not isinstance(raw, Mapping) or not raw:
        raise ColumnMapError("columns: required table: schema column = 'their column' or {from, unit, scale, value}")
    columns: dict[str, Source] = {}
    for name, spec in raw.items():
        key = f"columns.{name}"
        unit = schema.column_unit(name)
        if not unit and name not in schema.BASE_COLUMNS:
            raise ColumnMapError(f"{key}: not a column of the trajectory schema (docs/trajectory.md)")
        if isinstance(spec, str):
            columns[name] = Source(spec)
            continue
        if not isinstance(spec, Mapping):
            raise ColumnMapError(f"{key}: their column name, or a table {{from, unit, scale}} or {{value}}")
        extra = set(spec) - {"from", "unit", "scale", "value"}
        if extra:
            raise ColumnMapError(f"{key}.{sorted(extra)[0]}: unknown key (known: from, unit, scale, value)")
        if ("from" in spec) == ("value" in spec):
            raise ColumnMapError(f"{key}: give either 'from' (their column) or 'value' (a constant)")
        their_unit = spec.get("unit", unit)
        if their_unit not in UNITS or UNITS[their_unit][0] != unit:
            ok = [u for u, (base, _) in UNITS.items() if base == unit]
            raise ColumnMapError(
                f"{key}.unit: {name} is in {unit!r}; their unit must be one of {ok}, got {their_unit!r}"
            )
        factor = UNITS[their_unit][1] * (_number(spec["scale"], f"{key}.scale") if "scale" in spec else 1.0)
        if "value" in spec:
            columns[name] = Source(None, value=_number(spec["value"], f"{key}.value") * factor)
        else:
            if not isinstance(spec["from"], str) or not spec["from"]:
                raise ColumnMapError(f"{key}.from: their column name, a string")
            columns[name] = Source(spec["from"], factor=factor)
    if "t_s" not in columns:
        raise ColumnMapError("columns.t_s: required (the time column)")
    return ColumnMap(model, conv, columns, frozenset(caps), delim, path)


def load_column_map(path: Path) -> ColumnMap:
    path = Path(path)
    if not path.is_file():
        raise ColumnMapError(f"{path}: no such column map file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError, OSError, ValueError) as exc:
        raise ColumnMapError(f"{path}: not a readable TOML column map ({type(exc).__name__}: {exc})") from exc
    try:
        return parse_column_map(data, str(path))
    except ColumnMapError as exc:
        raise ColumnMapError(f"{path.name}: {exc}") from exc


def read_external(path: Path, cmap: ColumnMap, scenario: Scenario) -> pd.DataFrame:
    """Their file as a schema trajectory of ``scenario`` (units converted, attrs set), checked against its grid."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise ColumnMapError(f"{path}: no such trajectory file")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise ColumnMapError(f"{path}: larger than {MAX_FILE_BYTES} bytes")
    try:
        if path.suffix.lower() == ".parquet":
            raw = pd.read_parquet(path)
        elif path.suffix.lower() in (".csv", ".txt"):
            raw = pd.read_csv(path, sep=cmap.delimiter)
        else:
            raise ColumnMapError(f"{path}: a .csv or .parquet file, got {path.suffix!r}")
    except ColumnMapError:
        raise
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise ColumnMapError(f"{path}: not readable as {path.suffix} ({type(exc).__name__}: {exc})") from exc
    n_booms = len(scenario.booms)
    required = schema.required_columns(n_booms)
    missing = [c for c in required if c not in cmap.columns]
    if missing:
        raise ColumnMapError(f"{cmap.path or 'column map'}: columns {missing} of the schema are not mapped")
    out: dict[str, np.ndarray] = {}
    for name in required:
        src = cmap.columns[name]
        if src.column is None:
            out[name] = np.full(len(raw), float(src.value))
            continue
        if src.column not in raw.columns:
            raise ColumnMapError(
                f"{path}: no column {src.column!r} (mapped to {name}); it has {list(raw.columns)[:20]}"
            )
        values = pd.to_numeric(raw[src.column], errors="coerce").to_numpy(dtype=float)
        bad = raw[src.column].notna().to_numpy() & np.isnan(values)  # text where a number belongs (NaN stays NaN)
        if bad.any():
            k = int(np.argmax(bad))
            raise ColumnMapError(
                f"{path}: column {src.column!r}, row {k + 1}: {raw[src.column].iloc[k]!r} is not a number"
            )
        out[name] = values * src.factor
    df = pd.DataFrame(out)
    t_expected = scenario.times_s()
    t = df["t_s"].to_numpy()
    if t.shape != t_expected.shape:
        raise ColumnMapError(
            f"{path}: {t.size} rows, the scenario's output grid has {t_expected.size} times "
            f"(0 to {t_expected[-1]:g} s every {scenario.output.step_s:g} s): write the trajectory on that grid"
        )
    off = np.abs(t - t_expected) > 1e-9 * max(1.0, float(t_expected[-1])) + 1e-6 * scenario.output.step_s
    if off.any():
        k = int(np.argmax(off))
        raise ColumnMapError(f"{path}: row {k + 1} is at t = {t[k]:.9g} s, the grid's time is {t_expected[k]:.9g} s")
    df["t_s"] = t_expected
    df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    df.attrs.update(schema.metadata(scenario, cmap.model, {"source_file": str(path), "column_map": cmap.path}, 0.0))
    df.attrs["wall_time_s"] = math.nan
    schema.validate(df, scenario)
    return df


def trajectory_file(folder: Path, scenario_name: str) -> Path | None:
    """``FOLDER/NAME.parquet`` or ``FOLDER/NAME.csv``, whichever exists."""
    for suffix in (".parquet", ".csv"):
        path = Path(folder) / f"{scenario_name}{suffix}"
        if path.is_file():
            return path
    return None


@dataclass(frozen=True)
class ExternalModelSpec:
    """Builds the ModelSpec of a folder of external trajectories (one file per scenario) and a column map: the
    model's simulate reads the file; a scenario without a file is not applicable to it."""

    folder: Path
    cmap: ColumnMap

    def spec(self):
        from scenarios.model_interface import ModelSpec

        folder, cmap = Path(self.folder), self.cmap

        def simulate(scenario: Scenario, *, progress: bool = False) -> pd.DataFrame:
            path = trajectory_file(folder, scenario.name)
            if path is None:
                raise ColumnMapError(f"{folder}: no {scenario.name}.parquet or .csv")
            return read_external(path, cmap, scenario)

        class _FolderSpec(ModelSpec):
            def missing(self, scenario: Scenario) -> list[str]:
                out = super().missing(scenario)
                if trajectory_file(folder, scenario.name) is None:
                    out.append(f"trajectory: no {scenario.name}.parquet or .csv in {folder}")
                return out

        def fingerprint(scenario: Scenario | None) -> str | None:
            """What the 'model's' result of a scenario is: the bytes of its file and of the column map (a stored
            judgement of it is reused only while both are unchanged)."""
            import hashlib

            path = trajectory_file(folder, scenario.name) if scenario is not None else None
            files = [Path(cmap.path)] if cmap.path else []
            files += [path] if path is not None else []
            h = hashlib.sha256()
            for file in files:
                if not file.is_file():
                    return None
                h.update(f"{file.name}\0".encode())
                with file.open("rb") as fh:
                    for block in iter(lambda fh=fh: fh.read(1 << 20), b""):
                        h.update(block)
            return "files:" + h.hexdigest()

        return _FolderSpec(
            name=cmap.model,
            version="external",
            description=f"trajectories read from {folder} with the column map {cmap.path}",
            simulate=simulate,
            capabilities=cmap.capabilities,
            source_packages=(),
            cacheable=False,  # the files may change under the same names
            fingerprint=fingerprint,
        )
