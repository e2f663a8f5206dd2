"""The column map: where each schema column is in another tool's export (``docs/external/column-maps.md``).

A column map is a TOML file, validated like a scenario (every error names the key, exit 2)::

    model = "my_simulator"                 # the name the reports use for this trajectory
    capabilities = ["rigid_booms"]         # optional, for certify: what the tool represents (default: everything)
    format = "csv"                         # optional: csv, parquet, mat, npz, aem (default: from the file's suffix)
    delimiter = ","                        # optional, CSV only

    [time]                                 # their time column: scenario t = their t * unit + offset_s
    column = "time"
    unit = "s"
    offset_s = 0.0

    [attitude]                             # optional: their attitude in any representation (attitude.py)
    representation = "quaternion"
    columns = ["q0", "q1", "q2", "q3"]
    ...
    [rates]                                # optional: their body rates, any axes (attitude.py)

    [columns]                              # schema column = "their column" (unit: the schema's)
    pitch_rad = { from = "theta", unit = "deg" }
    "boom*_tip_v_m" = { from = "tip{i}_y", unit = "mm", scale = -1.0 }   # every boom, {i} its number
    "boom*_length_m" = { scenario = "length" }                           # the scenario's prescribed length
    boom1_tip_w_m = { value = 0.0 }                                      # a constant

    [scenarios.gg_roll_impulse_fixed_rigid]   # per-scenario overrides of any of the tables above
    time = { offset_s = -100.0 }

A map is for a whole suite: boom columns by pattern, lengths from each scenario's deployment profile, and
per-scenario overrides; :meth:`ColumnMap.for_scenario` resolves it for one scenario (its boom count, its name).
``orbit_fraction`` is computed (t / orbital period) when the map leaves it out. The former spellings stay valid:
``columns.t_s`` for the time, ``angle_convention`` for schema angles in another convention.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from comparisons.core.errors import InputError
from comparisons.core.inputs import MAX_MAP_BYTES, quote
from scenarios import trajectory as schema
from scenarios.frames import CONVENTIONS
from scenarios.model_interface import CAPABILITIES

if TYPE_CHECKING:
    from scenarios.schema import Scenario

#: unit -> (schema unit, factor to it)
UNITS: dict[str, tuple[str, float]] = {
    "s": ("s", 1.0), "min": ("s", 60.0), "h": ("s", 3600.0), "ms": ("s", 1e-3), "ns": ("s", 1e-9),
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
#: the file formats (``comparisons.external.formats``)
FORMATS = ("csv", "parquet", "mat", "npz", "aem")
#: scenario quantities a column may be taken from: name -> the schema columns it may fill
SCENARIO_QUANTITIES = {"length": "boom*_length_m", "orbit_fraction": "orbit_fraction"}
#: the schema's angle and rate columns (what ``[attitude]`` and ``[rates]`` provide)
ANGLE_COLUMNS = ("roll_rad", "yaw_rad", "pitch_rad")
RATE_COLUMNS = ("omega_x_radps", "omega_y_radps", "omega_z_radps")
#: the top-level keys of a map, and those a ``[scenarios.NAME]`` table may override
TOP_KEYS = ("model", "capabilities", "format", "delimiter", "angle_convention", "time", "attitude", "rates",
            "columns", "scenarios")  # fmt: skip
OVERRIDE_KEYS = ("format", "delimiter", "angle_convention", "time", "attitude", "rates", "columns")


class ColumnMapError(InputError):
    """A column map or an external trajectory that cannot be read as the map says; names the key or column."""


@dataclass(frozen=True)
class Source:
    """Where one schema column comes from: their column (with unit factor and scale), a constant, or a quantity of
    the scenario (``SCENARIO_QUANTITIES``)."""

    column: str | None
    factor: float = 1.0
    value: float | None = None
    scenario: str | None = None


@dataclass(frozen=True)
class TimeSpec:
    """Their time column: scenario t = their t * factor + offset_s; ``epoch``: for a file of absolute epochs (AEM),
    the epoch of scenario t = 0 (ISO 8601), else the file's first epoch."""

    column: str
    factor: float = 1.0
    offset_s: float = 0.0
    epoch: str | None = None


@dataclass(frozen=True)
class ScenarioMap:
    """A column map resolved for one scenario: every schema column's source for its booms."""

    model: str
    fmt: str | None
    delimiter: str
    time: TimeSpec
    columns: dict[str, Source]
    angle_convention: str | None = None  # schema angles in [columns]: their convention (None: the scenario's)
    attitude: Any = None  # comparisons.external.attitude.AttitudeSpec
    rates: Any = None  # comparisons.external.attitude.RatesSpec
    path: str = ""

    def convention(self, scenario: Scenario) -> str:
        """The convention of schema angles mapped in ``[columns]`` for ``scenario`` (``scenarios.frames``)."""
        if self.angle_convention in (None, SCENARIO_CONVENTION):
            return scenario.attitude.convention
        return self.angle_convention

    def their_columns(self) -> list[str]:
        """Every column of their file this map reads, each once, in a stable order."""
        names = [self.time.column]
        if self.attitude is not None:
            names += list(self.attitude.columns)
        if self.rates is not None:
            names += list(self.rates.columns)
        names += [s.column for s in self.columns.values() if s.column is not None]
        return list(dict.fromkeys(names))


@dataclass(frozen=True)
class ColumnMap:
    """A validated column map file; :meth:`for_scenario` resolves it for one scenario."""

    model: str
    table: Mapping[str, Any]
    capabilities: frozenset[str] = field(default_factory=lambda: frozenset(CAPABILITIES))
    path: str = ""

    @property
    def overrides(self) -> tuple[str, ...]:
        """The scenarios this map has a ``[scenarios.NAME]`` table for."""
        return tuple(self.table.get("scenarios", {}))

    def for_scenario(self, scenario: Scenario) -> ScenarioMap:
        """The map for ``scenario``: its ``[scenarios.NAME]`` overrides merged in, boom patterns expanded for its
        booms; a schema column of it left unmapped is an error naming the column."""
        merged, where = _merged(self.table, scenario.name)
        resolved = _resolve(merged, self.model, len(scenario.booms), self.path, where)
        missing = [c for c in schema.required_columns(len(scenario.booms))
                   if c not in resolved.columns and c not in COMPUTED_COLUMNS and c != "t_s"
                   and not (resolved.attitude is not None and c in ANGLE_COLUMNS)
                   and not (resolved.rates is not None and c in RATE_COLUMNS)]  # fmt: skip
        if missing:
            raise ColumnMapError(
                f"{self.path or 'column map'}: columns {missing} of the schema are not mapped for {scenario.name}"
                f" ({len(scenario.booms)} booms; a pattern such as 'boom*_tip_v_m' maps every boom)"
            )
        return resolved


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


def _key(name: Any) -> str:
    return str(name) if len(str(name)) <= 60 else quote(name)


def _unknown(table: Mapping[str, Any], known: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in known:
            raise ColumnMapError(f"{where}{_key(key)}: unknown key (known: {sorted(known)})")


def parse_column_map(data: Mapping[str, Any], path: str = "") -> ColumnMap:
    """Validate a column map table (every ``[scenarios.NAME]`` override resolved against the top level, for any
    boom count); errors name the key."""
    from scenarios import check_safe_name, is_safe_name

    _unknown(data, TOP_KEYS, "")
    model = data.get("model")
    if not isinstance(model, str):
        raise ColumnMapError("model: required, the name of the tool that made the trajectory")
    try:
        check_safe_name(model, "model")
    except ValueError as exc:
        raise ColumnMapError(str(exc)) from exc
    caps = data.get("capabilities", sorted(CAPABILITIES))
    if not isinstance(caps, list) or not all(isinstance(c, str) and c in CAPABILITIES for c in caps):
        raise ColumnMapError(f"capabilities: a list drawn from {sorted(CAPABILITIES)}, got {quote(caps)}")
    overrides = data.get("scenarios", {})
    if not isinstance(overrides, Mapping):
        raise ColumnMapError("scenarios: a table of [scenarios.NAME] tables (per-scenario overrides)")
    for name, table in overrides.items():
        if not is_safe_name(str(name)):
            raise ColumnMapError(f"scenarios.{_key(name)}: not a scenario name")
        if not isinstance(table, Mapping):
            raise ColumnMapError(f"scenarios.{_key(name)}: a table of overrides ({list(OVERRIDE_KEYS)})")
        _unknown(table, OVERRIDE_KEYS, f"scenarios.{name}.")
    cmap = ColumnMap(model, data, frozenset(caps), path)
    # everything a scenario may meet is checked now, not at the first scenario that uses it
    for name in (None, *overrides):
        merged, where = _merged(data, name)
        _resolve(merged, model, None, path, where)
    return cmap


def _merged(table: Mapping[str, Any], scenario: str | None) -> tuple[dict[str, Any], dict[str, str]]:
    """The top-level table with ``[scenarios.NAME]`` merged in (a sub-table key by key, others replaced), and for
    each top-level key the prefix its errors name."""
    merged = {k: v for k, v in table.items() if k != "scenarios"}
    where = {k: "" for k in merged}
    override = table.get("scenarios", {}).get(scenario) if scenario is not None else None
    for key, value in (override or {}).items():
        base = merged.get(key)
        if isinstance(base, Mapping) and isinstance(value, Mapping) and key in ("time", "columns"):
            merged[key] = {**base, **value}
        else:
            merged[key] = value
        where[key] = f"scenarios.{scenario}."
    return merged, where


_BOOM_PATTERN = re.compile(r"^boom\*_(.+)$")


def _schema_unit(name: str, key: str) -> str:
    """The schema unit of a column or a ``boom*_`` pattern (its columns share one unit); refused when neither."""
    concrete = _BOOM_PATTERN.sub(r"boom1_\1", name)
    unit = schema.column_unit(concrete)
    if not unit and concrete not in schema.BASE_COLUMNS:
        raise ColumnMapError(f"{key}: not a column of the trajectory schema (docs/trajectory.md)")
    if concrete == "t_s" and name != "t_s":
        raise ColumnMapError(f"{key}: not a column of the trajectory schema (docs/trajectory.md)")
    return unit


def _source(name: str, spec: Any, key: str) -> Source:
    unit = _schema_unit(name, key)
    if isinstance(spec, str):
        return Source(spec)
    if not isinstance(spec, Mapping):
        raise ColumnMapError(f"{key}: their column name, or a table {{from, unit, scale}}, {{value}} or {{scenario}}")
    extra = set(spec) - {"from", "unit", "scale", "value", "scenario"}
    if extra:
        raise ColumnMapError(f"{key}.{sorted(extra)[0]}: unknown key (known: from, unit, scale, value, scenario)")
    given = [k for k in ("from", "value", "scenario") if k in spec]
    if len(given) != 1:
        raise ColumnMapError(
            f"{key}: give one of 'from' (their column), 'value' (a constant), 'scenario' (a quantity of the scenario)"
        )
    if "scenario" in spec:
        quantity = spec["scenario"]
        if set(spec) != {"scenario"}:
            raise ColumnMapError(f"{key}: a scenario quantity takes no unit or scale (it is in the schema's unit)")
        fits = SCENARIO_QUANTITIES.get(quantity) if isinstance(quantity, str) else None
        if fits is None:
            raise ColumnMapError(f"{key}.scenario: one of {sorted(SCENARIO_QUANTITIES)}, got {quote(quantity)}")
        if not re.fullmatch(fits.replace("*", r"(\d+|\*)"), name):
            raise ColumnMapError(f"{key}.scenario: {quantity!r} fills {fits}, not {name}")
        return Source(None, scenario=quantity)
    their_unit = spec.get("unit", unit)
    if their_unit not in UNITS or UNITS[their_unit][0] != unit:
        ok = [u for u, (base, _) in UNITS.items() if base == unit]
        raise ColumnMapError(
            f"{key}.unit: {name} is in {unit!r}; their unit must be one of {ok}, got {quote(their_unit)}"
        )
    factor = UNITS[their_unit][1] * (_number(spec["scale"], f"{key}.scale") if "scale" in spec else 1.0)
    if "value" in spec:
        return Source(None, value=_number(spec["value"], f"{key}.value") * factor)
    if not isinstance(spec["from"], str) or not spec["from"]:
        raise ColumnMapError(f"{key}.from: their column name, a string, got {quote(spec['from'])}")
    return Source(spec["from"], factor=factor)


def _time(table: Any, legacy: Source | None, where: str) -> TimeSpec:
    if table is None:
        if legacy is None or legacy.column is None:
            raise ColumnMapError(f"{where}time: required: a [time] table (column, unit, offset_s) or columns.t_s")
        return TimeSpec(legacy.column, legacy.factor)
    if legacy is not None:
        raise ColumnMapError(f"{where}time: the time is given twice ([time] and columns.t_s): keep one")
    if not isinstance(table, Mapping):
        raise ColumnMapError(f"{where}time: a table {{column, unit, offset_s, epoch}}")
    _unknown(table, ("column", "unit", "offset_s", "epoch"), f"{where}time.")
    column = table.get("column")
    if not isinstance(column, str) or not column:
        raise ColumnMapError(f"{where}time.column: required, their time column's name")
    unit = table.get("unit", "s")
    if unit not in UNITS or UNITS[unit][0] != "s":
        ok = [u for u, (base, _) in UNITS.items() if base == "s"]
        raise ColumnMapError(f"{where}time.unit: one of {ok}, got {quote(unit)}")
    offset = _number(table["offset_s"], f"{where}time.offset_s") if "offset_s" in table else 0.0
    epoch = table.get("epoch")
    if epoch is not None:
        from comparisons.external.times import TimeError, parse_epoch

        try:
            parse_epoch(epoch, f"{where}time.epoch", "UTC")
        except TimeError as exc:
            raise ColumnMapError(str(exc)) from None
    return TimeSpec(column, UNITS[unit][1], offset, None if epoch is None else str(epoch))


def _resolve(
    merged: Mapping[str, Any], model: str, n_booms: int | None, path: str, where: dict[str, str]
) -> ScenarioMap:
    """The sources of every schema column for a scenario of ``n_booms`` booms (None: check the patterns only)."""
    w = lambda k: where.get(k, "")  # noqa: E731 - the prefix an error of key k names
    fmt = merged.get("format")
    if fmt is not None and fmt not in FORMATS:
        raise ColumnMapError(
            f"{w('format')}format: one of {list(FORMATS)} (default: from the file's suffix), got {quote(fmt)}"
        )
    delim = merged.get("delimiter", ",")
    if not isinstance(delim, str) or len(delim) != 1 or delim in '\n\r"':
        raise ColumnMapError(f"{w('delimiter')}delimiter: one character, got {quote(delim)}")
    conv = merged.get("angle_convention")
    if conv is not None and conv not in ANGLE_CONVENTIONS:
        raise ColumnMapError(
            f"{w('angle_convention')}angle_convention: one of {list(CONVENTIONS)} (docs/conventions.md; default, or "
            f"{SCENARIO_CONVENTION!r}: the scenario's own), got {quote(conv)}"
        )
    raw = merged.get("columns", {})
    if not isinstance(raw, Mapping) or not (raw or "time" in merged):
        raise ColumnMapError(
            f"{w('columns')}columns: required table: schema column = 'their column' or {{from, unit, scale, value, "
            "scenario}"
        )
    sources: dict[str, Source] = {}
    patterns: dict[str, Source] = {}
    for name, spec in raw.items():
        key = f"{w('columns')}columns.{_key(name)}"
        src = _source(str(name), spec, key)
        if _BOOM_PATTERN.match(str(name)):
            patterns[str(name)] = src
        else:
            if src.column is not None and "{i}" in src.column:
                raise ColumnMapError(f"{key}.from: '{{i}}' (the boom number) belongs in a 'boom*_' pattern")
            sources[str(name)] = src
    legacy_time = sources.pop("t_s", None)
    time = _time(merged.get("time"), legacy_time, w("time") if "time" in merged else w("columns"))
    attitude = rates = None
    if merged.get("attitude") is not None:
        from comparisons.external.attitude import parse_attitude

        angles = [c for c in ANGLE_COLUMNS if c in sources]
        if angles or conv is not None:
            raise ColumnMapError(
                f"{w('attitude')}attitude: the attitude is given twice ([attitude] and "
                f"{'columns.' + angles[0] if angles else 'angle_convention'}): keep one representation"
            )
        attitude = parse_attitude(merged["attitude"], key=f"{w('attitude')}attitude")
    if merged.get("rates") is not None:
        from comparisons.external.attitude import parse_rates

        given = [c for c in RATE_COLUMNS if c in sources]
        if given:
            raise ColumnMapError(
                f"{w('rates')}rates: the body rates are given twice ([rates] and columns.{given[0]}): keep one"
            )
        if attitude is None:
            raise ColumnMapError(
                f"{w('rates')}rates: needs an [attitude] table (their rates' axes are turned with their attitude; "
                "schema angles in their columns: representation = 'schema_angles'), or map omega_* in [columns]"
            )
        rates = parse_rates(merged["rates"], key=f"{w('rates')}rates")
    if n_booms is not None:
        for name, src in patterns.items():
            for i in range(1, n_booms + 1):
                concrete = name.replace("boom*", f"boom{i}", 1)
                if concrete in sources:
                    continue  # a boom's own entry wins over the pattern
                column = src.column.replace("{i}", str(i)) if src.column is not None else None
                sources[concrete] = Source(column, src.factor, src.value, src.scenario)
    return ScenarioMap(model, fmt, delim, time, sources, conv, attitude, rates, path)


def load_column_map(path: Path) -> ColumnMap:
    """Read and validate a column map file: a regular TOML file of at most MAX_MAP_BYTES, UTF-8, nested at most
    ``scenarios.files.MAX_TOML_DEPTH`` deep (checked before parsing); errors name the file and key."""
    from scenarios.files import read_toml_file

    path = Path(path)
    data = read_toml_file(path, "column map file", MAX_MAP_BYTES, error=ColumnMapError, suffix=None)
    try:
        return parse_column_map(data, str(path))
    except ColumnMapError as exc:
        raise ColumnMapError(f"{path.name}: {exc}") from exc
