"""Trajectories from tools that are not Python: a CSV or Parquet file and a column map (``docs/models.md``).

A column map is a TOML file, validated like a scenario (every error names the key)::

    model = "my_simulator"                 # the name the reports use for this trajectory
    angle_convention = "roll_y0_yaw_x_pitch_z"   # optional: their angles' sequence (docs/conventions.md); default:
                                           # the scenario's own ("lips_modi", the former name, means the same)
    capabilities = ["rigid_booms"]         # optional, for certify: what the tool represents (default: everything)
    delimiter = ","                        # optional, CSV only

    [columns]                              # schema column = "their column" (unit: the schema's)
    t_s = "time"
    # or a table: their name, their unit (converted), a sign or scale, or a constant for a column they lack
    pitch_rad = { from = "theta", unit = "deg" }
    boom1_tip_v_m = { from = "tip_y", unit = "mm", scale = -1.0 }
    boom1_length_m = { value = 100.0 }

Every schema column of the scenario must be mapped (``docs/trajectory.md``) but ``orbit_fraction``, which is
computed (t / orbital period) when the map leaves it out; the file's times must be the scenario's output grid (no
interpolation: the suite compares on the grid every model is asked for). Angles in another convention than the
scenario's are converted to it (through C_BO, ``scenarios.frames``). Every read is bounded before it happens
(``comparisons.core.inputs``): the map's size and nesting, the file's size, and its row count against the
scenario's grid (Parquet: from its metadata, before loading; CSV: a row cap); only the mapped columns are loaded.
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
from comparisons.core.inputs import (
    CSV_BYTES_PER_ROW,
    MAX_COLUMNS,
    MAX_MAP_BYTES,
    MAX_TOML_DEPTH,
    MAX_TRAJECTORY_BYTES,
    max_rows,
    quote,
    regular_file,
    toml_depth,
)
from scenarios import trajectory as schema
from scenarios.frames import CONVENTIONS, angles_from_dcm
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
#: the former single name of a map's convention: the scenario's own convention (kept for the maps that name it)
SCENARIO_CONVENTION = "lips_modi"
#: the names a map's ``angle_convention`` may take: the conventions of docs/conventions.md, and the legacy alias
ANGLE_CONVENTIONS = (*CONVENTIONS, SCENARIO_CONVENTION)
#: schema columns a map may leave out: computed from the time
COMPUTED_COLUMNS = ("orbit_fraction",)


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
    angle_convention: str | None  # None (or SCENARIO_CONVENTION): the scenario's own convention
    columns: dict[str, Source]
    capabilities: frozenset[str] = field(default_factory=lambda: frozenset(CAPABILITIES))
    delimiter: str = ","
    path: str = ""

    def convention(self, scenario: Scenario) -> str:
        """The convention of the file's angles for ``scenario`` (``scenarios.frames.CONVENTIONS``)."""
        if self.angle_convention in (None, SCENARIO_CONVENTION):
            return scenario.attitude.convention
        return self.angle_convention


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ColumnMapError(f"{key}: expected a number, got {quote(value)}")
    try:
        x = float(value)
    except OverflowError as exc:
        raise ColumnMapError(f"{key}: {quote(value)} is too large") from exc
    if not math.isfinite(x) or abs(x) > 1e15:
        raise ColumnMapError(f"{key}: a finite number of magnitude <= 1e15, got {quote(value)}")
    return x


def parse_column_map(data: Mapping[str, Any], path: str = "") -> ColumnMap:
    """Validate a column map table; errors name the key."""
    known = {"model", "angle_convention", "capabilities", "delimiter", "columns"}
    for key in data:
        if key not in known:
            raise ColumnMapError(f"{quote(key) if len(key) > 60 else key}: unknown key (known: {sorted(known)})")
    from scenarios import check_safe_name

    model = data.get("model")
    if not isinstance(model, str):
        raise ColumnMapError("model: required, the name of the tool that made the trajectory")
    try:
        check_safe_name(model, "model")
    except ValueError as exc:
        raise ColumnMapError(str(exc)) from exc
    conv = data.get("angle_convention")
    if conv is not None and conv not in ANGLE_CONVENTIONS:
        raise ColumnMapError(
            f"angle_convention: one of {list(CONVENTIONS)} (docs/conventions.md; default, or {SCENARIO_CONVENTION!r}: "
            f"the scenario's own), got {quote(conv)}"
        )
    caps = data.get("capabilities", sorted(CAPABILITIES))
    if not isinstance(caps, list) or not all(isinstance(c, str) and c in CAPABILITIES for c in caps):
        raise ColumnMapError(f"capabilities: a list drawn from {sorted(CAPABILITIES)}, got {quote(caps)}")
    delim = data.get("delimiter", ",")
    if not isinstance(delim, str) or len(delim) != 1 or delim in '\n\r"':
        raise ColumnMapError(f"delimiter: one character, got {quote(delim)}")
    raw = data.get("columns")
    if not isinstance(raw, Mapping) or not raw:
        raise ColumnMapError("columns: required table: schema column = 'their column' or {from, unit, scale, value}")
    columns: dict[str, Source] = {}
    for name, spec in raw.items():
        key = f"columns.{name if len(str(name)) <= 60 else quote(name)}"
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
                f"{key}.unit: {name} is in {unit!r}; their unit must be one of {ok}, got {quote(their_unit)}"
            )
        factor = UNITS[their_unit][1] * (_number(spec["scale"], f"{key}.scale") if "scale" in spec else 1.0)
        if "value" in spec:
            columns[name] = Source(None, value=_number(spec["value"], f"{key}.value") * factor)
        else:
            if not isinstance(spec["from"], str) or not spec["from"]:
                raise ColumnMapError(f"{key}.from: their column name, a string, got {quote(spec['from'])}")
            columns[name] = Source(spec["from"], factor=factor)
    if "t_s" not in columns:
        raise ColumnMapError("columns.t_s: required (the time column)")
    return ColumnMap(model, conv, columns, frozenset(caps), delim, path)


def load_column_map(path: Path) -> ColumnMap:
    """Read and validate a column map file: a regular file of at most MAX_MAP_BYTES, UTF-8, nested at most
    MAX_TOML_DEPTH deep (checked before parsing: the parser recurses per level); errors name the file and key."""
    path = Path(path)
    try:
        regular_file(path, "column map file", MAX_MAP_BYTES)
        blob = path.read_bytes()[: MAX_MAP_BYTES + 1]
    except InputError as exc:
        raise ColumnMapError(str(exc)) from None
    except OSError as exc:
        raise ColumnMapError(f"{path}: cannot read the column map ({exc.strerror or exc})") from exc
    try:
        text = blob.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ColumnMapError(f"{path}: not UTF-8 text (byte {exc.start}); TOML files are UTF-8") from None
    depth, line = toml_depth(text)
    if depth > MAX_TOML_DEPTH:
        raise ColumnMapError(f"{path}: line {line}: arrays or tables nested {depth} deep, more than {MAX_TOML_DEPTH}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ColumnMapError(f"{path}: not a readable TOML column map (TOMLDecodeError: {exc})") from None
    except (ValueError, RecursionError) as exc:  # a 5000-digit integer; nesting the depth scan missed
        what = f"{type(exc).__name__}: {quote(str(exc))}"
        raise ColumnMapError(f"{path}: not a readable TOML column map ({what})") from None
    try:
        return parse_column_map(data, str(path))
    except ColumnMapError as exc:
        raise ColumnMapError(f"{path.name}: {exc}") from exc


def _duplicates(names: list[str]) -> list[str]:
    seen: set[str] = set()
    return [n for n in names if n in seen or seen.add(n)]  # type: ignore[func-returns-value]


def _csv_header(path: Path, delimiter: str) -> list[str]:
    """The column names of a CSV file's first line (read alone: pandas renames a repeated name to ``name.1``)."""
    import csv

    with path.open("r", encoding="utf-8", newline="", errors="replace") as fh:
        line = fh.readline(1024**2)
    return next(csv.reader([line], delimiter=delimiter), [])


def _read_table(path: Path, cmap: ColumnMap, wanted: list[str], n_grid: int) -> pd.DataFrame:
    """The mapped columns of their file, every read bounded (size, rows, columns) before it happens."""
    import pandas as pd

    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".csv", ".txt"):
        regular_file(path, "trajectory file")
        raise ColumnMapError(f"{path}: a .csv or .parquet file, got {quote(path.suffix)}")
    limit = max_rows(n_grid)
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
        try:
            meta = pq.ParquetFile(path).metadata
            names = list(pq.read_schema(path).names)
        except (OSError, ValueError) as exc:
            raise ColumnMapError(f"{path}: not readable as .parquet ({type(exc).__name__}: {quote(str(exc))})") from exc
        if meta.num_rows > limit or meta.num_columns > MAX_COLUMNS:
            raise ColumnMapError(
                f"{path}: {meta.num_rows} rows and {meta.num_columns} columns, more than a trajectory of the "
                f"scenario's {n_grid}-time grid may have (at most {limit} rows, {MAX_COLUMNS} columns)"
            )
    else:
        cap = min(MAX_TRAJECTORY_BYTES, 1024**2 + limit * CSV_BYTES_PER_ROW)
        try:
            regular_file(path, "trajectory file", cap)
        except InputError as exc:
            raise ColumnMapError(f"{exc} (a CSV of the scenario's {n_grid}-time grid: at most {limit} rows)") from None
        try:
            names = _csv_header(path, cmap.delimiter)
        except OSError as exc:
            raise ColumnMapError(f"{path}: cannot read the trajectory file ({exc.strerror or exc})") from exc
        if len(names) > MAX_COLUMNS:
            raise ColumnMapError(f"{path}: {len(names)} columns, more than {MAX_COLUMNS}")
    twice = _duplicates(names)
    if twice:
        raise ColumnMapError(f"{path}: the column {quote(twice[0])} appears twice: which one is meant is not clear")
    absent = [c for c in wanted if c not in names]
    if absent:
        mapped = next(k for k, v in cmap.columns.items() if v.column == absent[0])
        shown = ", ".join(quote(n) for n in names[:20]) + (", ..." if len(names) > 20 else "")
        raise ColumnMapError(f"{path}: no column {quote(absent[0])} (mapped to {mapped}); it has {shown}")
    try:
        if suffix == ".parquet":
            raw = pd.read_parquet(path, columns=wanted)
        else:
            raw = pd.read_csv(path, sep=cmap.delimiter, usecols=wanted, nrows=limit + 1)
    except (OSError, ValueError, UnicodeDecodeError, TypeError) as exc:
        raise ColumnMapError(f"{path}: not readable as {suffix} ({type(exc).__name__}: {quote(str(exc))})") from exc
    if len(raw) > limit:
        raise ColumnMapError(
            f"{path}: more than {limit} rows, the scenario's output grid has {n_grid} times: not a trajectory of it"
        )
    return raw


def _numbers(raw: pd.DataFrame, column: str, path: Path) -> np.ndarray:
    """Their column as floats; a cell that is text (not empty, not NaN spelled out) is refused naming its row and
    value (quoted short)."""
    import pandas as pd

    series = raw[column]
    try:
        values = pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)
    except (TypeError, ValueError) as exc:  # lists, structs, bytes...
        raise ColumnMapError(f"{path}: column {quote(column)} does not hold numbers ({type(exc).__name__})") from None
    bad = np.isnan(values) & series.notna().to_numpy() & ~series.map(_is_nan_text).to_numpy(dtype=bool)
    if bad.any():
        k = int(np.argmax(bad))
        raise ColumnMapError(f"{path}: column {quote(column)}, row {k + 1}: {quote(series.iloc[k])} is not a number")
    return values


def _is_nan_text(value: object) -> bool:
    """A NaN spelled out (what a tool writes for a value it does not have), or a float NaN."""
    if isinstance(value, str):
        return value.strip().lower() in ("nan", "-nan", "+nan")
    return isinstance(value, float) and math.isnan(value)


def _rot_stack(axis: int, angle: np.ndarray) -> np.ndarray:
    """Frame rotations about ``axis`` (``scenarios.frames.rot1/2/3``) for every angle, (n, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    j, k = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros((angle.size, 3, 3))
    R[:, axis, axis] = 1.0
    R[:, j, j] = c
    R[:, k, k] = c
    R[:, j, k] = s
    R[:, k, j] = -s
    return R


def dcm_stack(roll: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, convention: str) -> np.ndarray:
    """``C_BO`` of every sample, (n, 3, 3): ``scenarios.frames.dcm_body_from_orbital`` for arrays."""
    value = {"roll": np.asarray(roll, float), "yaw": np.asarray(yaw, float), "pitch": np.asarray(pitch, float)}
    C = np.broadcast_to(np.eye(3), (value["roll"].size, 3, 3))
    for name, axis in CONVENTIONS[convention]:
        C = _rot_stack(axis, value[name]) @ C
    return C


def convert_angles(
    roll: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, source: str, target: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The attitude given by angles of convention ``source`` as angles of ``target`` (pitch in (-pi, pi]: the caller
    unwraps it)."""
    if source == target:
        return roll, yaw, pitch
    return angles_from_dcm(dcm_stack(roll, yaw, pitch, source), target)


def read_external(path: Path, cmap: ColumnMap, scenario: Scenario) -> pd.DataFrame:
    """Their file as a schema trajectory of ``scenario`` (units converted, angles in the scenario's convention, attrs
    set), checked against its grid; every read bounded before it happens."""
    import pandas as pd

    path = Path(path)
    n_booms = len(scenario.booms)
    required = schema.required_columns(n_booms)
    missing = [c for c in required if c not in cmap.columns and c not in COMPUTED_COLUMNS]
    if missing:
        raise ColumnMapError(f"{cmap.path or 'column map'}: columns {missing} of the schema are not mapped")
    t_expected = scenario.times_s()
    mapped = [c for c in required if c in cmap.columns]
    wanted = list(dict.fromkeys(cmap.columns[c].column for c in mapped if cmap.columns[c].column is not None))
    try:
        raw = _read_table(path, cmap, wanted, t_expected.size)
    except ColumnMapError:
        raise
    except InputError as exc:
        raise ColumnMapError(str(exc)) from None
    out: dict[str, np.ndarray] = {}
    for name in mapped:
        src = cmap.columns[name]
        if src.column is None:
            out[name] = np.full(len(raw), float(src.value))
        else:
            out[name] = _numbers(raw, src.column, path) * src.factor
    t = out["t_s"]
    if t.shape != t_expected.shape:
        raise ColumnMapError(
            f"{path}: {t.size} rows, the scenario's output grid has {t_expected.size} times "
            f"(0 to {t_expected[-1]:g} s every {scenario.output.step_s:g} s): write the trajectory on that grid"
        )
    if not np.isfinite(t).all():
        k = int(np.argmax(~np.isfinite(t)))
        column = quote(cmap.columns["t_s"].column)
        raise ColumnMapError(f"{path}: row {k + 1}: the time (column {column}) is {t[k]}, not a time of the grid")
    tol = 1e-9 * max(1.0, float(t_expected[-1])) + 1e-6 * scenario.output.step_s
    off = ~(np.abs(t - t_expected) <= tol)
    if off.any():
        k = int(np.argmax(off))
        raise ColumnMapError(f"{path}: row {k + 1} is at t = {t[k]:.9g} s, the grid's time is {t_expected[k]:.9g} s")
    out["t_s"] = t_expected
    if "orbit_fraction" not in out:
        out["orbit_fraction"] = t_expected / scenario.orbit.kepler.period_s
    target = scenario.attitude.convention
    out["roll_rad"], out["yaw_rad"], out["pitch_rad"] = convert_angles(
        out["roll_rad"], out["yaw_rad"], out["pitch_rad"], cmap.convention(scenario), target
    )
    pitch = np.array(out["pitch_rad"], dtype=float)
    finite = np.isfinite(pitch)
    pitch[finite] = np.unwrap(pitch[finite])
    out["pitch_rad"] = pitch
    df = pd.DataFrame({c: out[c] for c in required})
    settings = {"source_file": str(path), "column_map": cmap.path, "angle_convention": cmap.convention(scenario)}
    df.attrs.update(schema.metadata(scenario, cmap.model, settings, 0.0))
    df.attrs["wall_time_s"] = math.nan
    schema.validate(df, scenario)
    return df


def _unreadable(path: Path, exc: BaseException) -> InputError:
    return InputError(f"{path}: not a readable Parquet trajectory ({type(exc).__name__}: {quote(str(exc))})")


#: the largest meta.json beside a schema trajectory (its attrs: a few kB)
MAX_META_BYTES = 1024**2


def stored_attrs(path: Path) -> dict[str, Any]:
    """The metadata of a schema trajectory file (``docs/trajectory.md``) without loading its rows: the attrs in its
    Parquet footer, else those of a ``meta.json`` beside it, else none. InputError naming the file when it is not
    a regular Parquet file of a bounded size."""
    import json

    import pyarrow.parquet as pq

    path = Path(path)
    regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, ValueError) as exc:  # pyarrow raises ArrowInvalid (a ValueError) on a non-Parquet file
        raise _unreadable(path, exc) from exc
    attrs: Any = {}
    try:
        if b"PANDAS_ATTRS" in meta:
            attrs = json.loads(meta[b"PANDAS_ATTRS"])
        elif path.with_name("meta.json").is_file():
            side = path.with_name("meta.json")
            regular_file(side, "trajectory metadata file", MAX_META_BYTES)
            attrs = json.loads(side.read_text(encoding="utf-8"))
    except (ValueError, RecursionError, OSError) as exc:
        raise InputError(f"{path}: its metadata is not readable JSON ({type(exc).__name__})") from None
    return attrs if isinstance(attrs, dict) else {}


def read_schema_trajectory(path: Path, scenario: Scenario, label: str) -> pd.DataFrame:
    """A trajectory file in the schema (``xval run``'s ``trajectory.parquet``) of ``scenario``, its row and column
    counts bounded from the Parquet metadata before any row is loaded. A file without metadata (a tool that writes
    the schema's columns but no attrs) is taken as a trajectory of ``scenario`` and labelled ``label``. Refused
    (InputError naming the file and column): a repeated column name, a schema column that does not hold numbers,
    a time that is not finite."""
    import pandas as pd
    import pyarrow.parquet as pq

    from scenarios import is_safe_name

    path = Path(path)
    attrs = stored_attrs(path)
    n_grid = scenario.times_s().size
    limit = max_rows(n_grid)
    try:
        meta = pq.ParquetFile(path).metadata
        names = list(pq.read_schema(path).names)
    except (OSError, ValueError) as exc:
        raise _unreadable(path, exc) from exc
    if meta.num_rows > limit or meta.num_columns > MAX_COLUMNS:
        raise InputError(
            f"{path}: {meta.num_rows} rows and {meta.num_columns} columns, more than a trajectory of {scenario.name} "
            f"(its grid has {n_grid} times) may have (at most {limit} rows, {MAX_COLUMNS} columns)"
        )
    twice = _duplicates(names)
    if twice:
        raise InputError(f"{path}: the column {quote(twice[0])} appears twice: which one is meant is not clear")
    try:
        df = pd.read_parquet(path)
    except (OSError, ValueError, TypeError) as exc:
        raise _unreadable(path, exc) from exc
    for c in df.columns:
        if not (schema.column_unit(str(c)) or c in schema.BASE_COLUMNS):
            continue
        if not pd.api.types.is_numeric_dtype(df[c]) or pd.api.types.is_bool_dtype(df[c]):
            first = df[c].iloc[0] if len(df) else None
            raise InputError(f"{path}: column {c} holds {df[c].dtype} values ({quote(first)}), not numbers")
    if "t_s" in df.columns:
        t = df["t_s"].to_numpy(dtype=float)
        if not np.isfinite(t).all():
            k = int(np.argmax(~np.isfinite(t)))
            raise InputError(f"{path}: row {k + 1}: t_s is {t[k]}, not a time of the grid")
    if not df.attrs.get("scenario"):
        df.attrs.clear()
        df.attrs.update(attrs)
    if not df.attrs.get("scenario"):  # no metadata: a trajectory of the scenario given, named by its file
        model = path.stem if is_safe_name(path.stem) and path.stem != "trajectory" else label
        df.attrs.update(schema.metadata(scenario, model, {"source_file": str(path)}, math.nan))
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
        from scenarios.model_interface import ModelSpec, RunHints

        folder, cmap = Path(self.folder), self.cmap

        def simulate(scenario: Scenario, options: Any = None, *, progress: bool = False) -> pd.DataFrame:
            path = trajectory_file(folder, scenario.name)
            if path is None:
                raise ColumnMapError(f"{folder}: no {scenario.name}.parquet or .csv")
            return read_external(path, cmap, scenario)

        class _FolderSpec(ModelSpec):
            """A folder is applicable to the scenarios it holds a file of: a per-scenario fact no capability set can
            state, so the folder's spec adds it to what the capabilities miss."""

            def missing(self, scenario: Scenario, options: Any = None) -> list[str]:
                out = super().missing(scenario, options)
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
            parse_options=dict,  # a folder of files takes no options
            simulate=simulate,
            capabilities=cmap.capabilities,
            # never cached (the files may change under the same names); its identity is the files' digest
            hints=RunHints(cacheable=False, fingerprint=fingerprint),
        )
