"""Reading validated TOML tables: typed keys with documented ranges, errors that name the key.

The scenario schema (``scenarios/schema/``) reads the problem statement with it, and a model may read its own
options table (``[NAME]`` of a scenario, ``docs/models.md``) with it, passing its own ranges: each key read is
checked against its :class:`Range`, a key that is not read is refused, and every error is a
:class:`ScenarioError` (a ``ValueError``) whose message starts with the dotted key (``reference.rtol: ...``).
Nothing here knows a key; the ranges are the caller's.
"""

from __future__ import annotations

import builtins
import math
import re
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


class ScenarioError(ValueError):
    """A scenario file, an options table or an override is invalid; the message names the key."""


_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlong = 40


def show_value(value: object) -> str:
    """A short repr for error messages (long strings, deep lists and 5000-digit integers cannot break it)."""
    try:
        return _REPR.repr(value)
    except (ValueError, RecursionError):  # int beyond sys.get_int_max_str_digits, or absurd nesting
        if isinstance(value, int):
            return f"<integer of about {int(value.bit_length() * 0.30103)} digits>"
        return f"<{type(value).__name__}>"


def format_number(x: float) -> str:
    """``1e+21`` -> ``1e21``, ``1e-06`` -> ``1e-6``: the number as one would type it in TOML."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), f"{x:g}")


@dataclass(frozen=True)
class Range:
    """The documented range of one numeric key (closed interval) and its physical reason."""

    lo: float
    hi: float
    unit: str
    reason: str
    integer: bool = False


def range_pattern(key: str) -> str:
    """The range pattern of a concrete dotted key: ``booms[3].x`` -> ``booms[*].x``,
    ``criteria.limits.pitch_rad.max_abs`` -> ``criteria.limits.*.max_abs``."""
    pattern = re.sub(r"\[\d+\]", "[*]", key)
    if pattern.startswith("criteria.limits.") and pattern.count(".") >= 3:
        _head, _, metric = pattern.rpartition(".")
        pattern = f"criteria.limits.*.{metric}"
    return pattern


def range_for(key: str, ranges: Mapping[str, Range]) -> Range:
    """The documented range of a concrete key; a key without one is a bug of whoever reads it (KeyError)."""
    pattern = range_pattern(key)
    if pattern not in ranges:
        raise KeyError(f"{key}: no documented range (add it to the ranges of the table that reads it)")
    return ranges[pattern]


def range_rows_markdown(ranges: Mapping[str, Range]) -> list[str]:
    """A Markdown table (header, separator, one row per key) of ``ranges``: key, unit, min, max, reason."""
    lines = ["| key | unit | min | max | reason |", "|---|---|---|---|---|"]
    for key, r in ranges.items():
        lo, hi = (str(int(r.lo)), str(int(r.hi))) if r.integer else (format_number(r.lo), format_number(r.hi))
        lines.append(f"| `{key}` | {r.unit} | {lo} | {hi} | {r.reason} |")
    return lines


def number(value: Any, key: str, what: str = "a number") -> float:
    """A finite float from a TOML int/float (not a bool), else ScenarioError naming ``key``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{key}: expected {what}, got {show_value(value)}")
    try:
        x = float(value)
    except OverflowError:
        raise ScenarioError(f"{key}: {show_value(value)} is too large for a number") from None
    if not math.isfinite(x):
        raise ScenarioError(f"{key}: must be finite, got {x}")
    return x


def in_range(x: float, key: str, ranges: Mapping[str, Range]) -> float:
    """``x`` if it lies in the documented range of ``key``, else ScenarioError naming the key, range and reason."""
    r = range_for(key, ranges)
    if not r.lo <= x <= r.hi:
        raise ScenarioError(
            f"{key}: {format_number(x)} is outside the documented range [{format_number(r.lo)}, "
            f"{format_number(r.hi)}] {r.unit} ({r.reason})"
        )
    return x


#: the default that makes a key required
REQUIRED = object()


class Table:
    """Reads keys from one TOML table, checking types and the documented ``ranges``, and rejects leftovers
    (:meth:`finish`). ``path`` is the table's dotted name in the file ("" for the top level)."""

    def __init__(self, data: Any, path: str, ranges: Mapping[str, Range]):
        if not isinstance(data, Mapping):
            raise ScenarioError(f"{path or 'scenario'}: expected a table, got {show_value(data)}")
        self.data = dict(data)
        self.path = path
        self.ranges = ranges
        self.used: set[str] = set()
        self.known: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def has(self, name: str) -> bool:
        self.known.add(name)
        return name in self.data

    def get(self, name: str, default: Any) -> Any:
        """The raw value of ``name`` (``default`` when absent), marked as read."""
        self.used.add(name)
        if name not in self.data:
            if default is REQUIRED:
                raise ScenarioError(f"{self.key(name)}: required key is missing")
            return default
        return self.data[name]

    def float(self, name: str, default: Any = None, *, min: float | None = None, positive: bool = False) -> float:
        """A number within the key's documented range; ``min``/``positive`` add to it."""
        if default is None:
            default = REQUIRED
        key = self.key(name)
        value = in_range(number(self.get(name, default), key), key, self.ranges)
        if positive and value <= 0.0:
            raise ScenarioError(f"{key}: must be positive, got {value}")
        if min is not None and value < min:
            raise ScenarioError(f"{key}: must be >= {min}, got {value}")
        return value

    def opt_float(self, name: str, **kw: Any) -> float | None:
        return self.float(name, **kw) if self.has(name) else (self.used.add(name) or None)

    def int(self, name: str, default: Any = None, *, min: int | None = None) -> int:
        """An integer within the key's documented range."""
        key = self.key(name)
        value = self.get(name, REQUIRED if default is None else default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{key}: expected an integer, got {show_value(value)}")
        r = range_for(key, self.ranges)
        if (min is not None and value < min) or not r.lo <= value <= r.hi:
            lo = int(r.lo) if min is None else builtins.max(int(r.lo), min)
            raise ScenarioError(
                f"{key}: {show_value(value)} is outside the documented range [{lo}, {int(r.hi)}] ({r.reason})"
            )
        return value

    def bool(self, name: str, default: Any = None) -> bool:
        value = self.get(name, REQUIRED if default is None else default)
        if not isinstance(value, bool):
            raise ScenarioError(f"{self.key(name)}: expected true or false, got {show_value(value)}")
        return value

    def str(self, name: str, default: Any = None, *, choices: tuple[str, ...] | None = None) -> str:
        value = self.get(name, REQUIRED if default is None else default)
        if not isinstance(value, str):
            raise ScenarioError(f"{self.key(name)}: expected a string, got {show_value(value)}")
        if choices is not None and value not in choices:
            raise ScenarioError(f"{self.key(name)}: must be one of {list(choices)}, got {show_value(value)}")
        return value

    def vector(self, name: str, n: int = 3, default: Any = None) -> tuple[float, ...]:
        """``n`` numbers, each within the key's documented range."""
        key = self.key(name)
        value = self.get(name, REQUIRED if default is None else default)
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise ScenarioError(f"{key}: expected a list of {n} numbers, got {show_value(value)}")
        return tuple(in_range(number(item, key, "finite numbers"), key, self.ranges) for item in value)

    def float_list(self, name: str) -> tuple[float, ...]:
        """At least two numbers, each within the key's documented range."""
        key = self.key(name)
        value = self.get(name, REQUIRED)
        if not isinstance(value, (list, tuple)) or len(value) < 2:
            raise ScenarioError(f"{key}: expected a list of at least two numbers, got {show_value(value)}")
        return tuple(in_range(number(item, key, "finite numbers"), key, self.ranges) for item in value)

    def table(self, name: str, required: bool = False) -> Table:
        self.used.add(name)
        if name not in self.data:
            if required:
                raise ScenarioError(f"{self.key(name)}: required table is missing")
            return Table({}, self.key(name), self.ranges)
        return Table(self.data[name], self.key(name), self.ranges)

    def finish(self) -> None:
        """Refuse any key that was not read, naming it and the known keys."""
        unknown = sorted(set(self.data) - self.used, key=str)
        if unknown:
            first = unknown[0]
            name = first if isinstance(first, str) and len(first) <= 100 else show_value(first)
            raise ScenarioError(f"{self.key(name)}: unknown key (known: {sorted(self.used | self.known)})")
