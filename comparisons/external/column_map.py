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
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from comparisons.core.errors import InputError
from comparisons.core.inputs import (
    MAX_MAP_BYTES,
    quote,
)
from scenarios import trajectory as schema
from scenarios.frames import CONVENTIONS
from scenarios.model_interface import CAPABILITIES

if TYPE_CHECKING:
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
    """Read and validate a column map file: a regular TOML file of at most MAX_MAP_BYTES, UTF-8, nested at most
    ``scenarios.files.MAX_TOML_DEPTH`` deep (checked before parsing); errors name the file and key."""
    from scenarios.files import read_toml_file

    path = Path(path)
    data = read_toml_file(path, "column map file", MAX_MAP_BYTES, error=ColumnMapError, suffix=None)
    try:
        return parse_column_map(data, str(path))
    except ColumnMapError as exc:
        raise ColumnMapError(f"{path.name}: {exc}") from exc
