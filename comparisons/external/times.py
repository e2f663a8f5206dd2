"""Time in another tool's export: their times as the scenario's (unit and offset), and epochs (ISO 8601 or CCSDS
calendar and day-of-year forms, as a CCSDS AEM writes them) as elapsed seconds, leap seconds counted in UTC
(``docs/external/resampling.md``, "Time")."""

from __future__ import annotations

import datetime
import math
import re
from collections.abc import Sequence

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import quote


class TimeError(InputError):
    """A time or epoch of an export that cannot be read; names the key, row or epoch."""


def _prefix(where: str) -> str:
    return f"{where}: " if where else ""


def scenario_times(t_their: object, *, unit_factor: float = 1.0, offset_s: float = 0.0, where: str = "") -> np.ndarray:
    """Their times as the scenario's: ``t = t_their * unit_factor + offset_s`` (a map's unit and ``time.offset_s``:
    the scenario time of their t = 0). With factor 1 and offset 0 the times are returned bit for bit."""
    for key, v in (("unit_factor", unit_factor), ("offset_s", offset_s)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise TimeError(f"{_prefix(where)}time.{key}: a finite number, got {quote(v)}")
    if not unit_factor > 0:
        raise TimeError(f"{_prefix(where)}time.unit_factor: positive (their time runs forward), got {unit_factor}")
    t = np.array(t_their, dtype=float)
    if unit_factor == 1.0 and offset_s == 0.0:
        return t
    return t * float(unit_factor) + float(offset_s)


#: the UTC days at whose end a leap second was inserted (IERS Bulletin C; TAI - UTC = 10 s from 1972-01-01, 37 s
#: after the last); none since 2016-12-31, and none announced through LEAP_SECONDS_KNOWN_THROUGH
LEAP_SECOND_DAYS = (
    "1972-06-30", "1972-12-31", "1973-12-31", "1974-12-31", "1975-12-31", "1976-12-31", "1977-12-31",
    "1978-12-31", "1979-12-31", "1981-06-30", "1982-06-30", "1983-06-30", "1985-06-30", "1987-12-31",
    "1989-12-31", "1990-12-31", "1992-06-30", "1993-06-30", "1994-06-30", "1995-12-31", "1997-06-30",
    "1998-12-31", "2005-12-31", "2008-12-31", "2012-06-30", "2015-06-30", "2016-12-31",
)  # fmt: skip
LEAP_SECONDS_KNOWN_THROUGH = "2025-12-31"
#: the time systems an epoch may be in: UTC (leap seconds counted), or a uniform scale of SI seconds
TIME_SYSTEMS = ("UTC", "TAI", "TT", "GPS")


def uniform_or_utc(time_system: str) -> str:
    """The scale a file's epochs are differenced on: ``"UTC"`` (leap seconds counted), else ``"TAI"`` (any other
    system a CCSDS message names, TT, GPS, TDB or a mission's own, is differenced as a uniform scale: within a file
    only differences matter)."""
    return "UTC" if str(time_system).strip().upper() == "UTC" else "TAI"


_LEAP_ORDINALS = np.array([datetime.date.fromisoformat(d).toordinal() for d in LEAP_SECOND_DAYS])
_LEAP_DAYS = frozenset(_LEAP_ORDINALS.tolist())
_EPOCH = re.compile(
    r"(?P<y>\d{4})-(?:(?P<m>\d{2})-(?P<d>\d{2})|(?P<doy>\d{3}))[T ](?P<H>\d{2}):(?P<M>\d{2}):(?P<S>\d{2})"
    r"(?:\.(?P<f>\d{1,12}))?Z?"
)
_MAX_EPOCH_CHARS = 64


def parse_epoch(text: object, what: str, time_system: str) -> tuple[int, int]:
    """``(day ordinal, nanoseconds into the day)`` of an ISO 8601 / CCSDS epoch (calendar or day-of-year form)."""
    bad = f"{what}: {quote(text)} is not an epoch YYYY-MM-DDThh:mm:ss[.f][Z] or YYYY-DDDThh:mm:ss[.f][Z]"
    if not isinstance(text, str) or len(text) > _MAX_EPOCH_CHARS:
        raise TimeError(bad)
    m = _EPOCH.fullmatch(text.strip())
    if m is None:
        raise TimeError(bad + " (UTC, no zone offset)")
    year = int(m["y"])
    try:
        if m["doy"] is not None:
            doy = int(m["doy"])
            if not 1 <= doy <= (366 if (year % 4 == 0 and year % 100 != 0) or year % 400 == 0 else 365):
                raise ValueError(f"day of year {doy} out of range")
            day = datetime.date(year, 1, 1).toordinal() + doy - 1
        else:
            day = datetime.date(year, int(m["m"]), int(m["d"])).toordinal()
    except ValueError as exc:
        raise TimeError(f"{bad} ({exc})") from None
    hh, mm, ss = int(m["H"]), int(m["M"]), int(m["S"])
    if hh > 23 or mm > 59 or ss > 60:
        raise TimeError(f"{bad} (time of day out of range)")
    if ss == 60 and not (time_system == "UTC" and hh == 23 and mm == 59 and day in _LEAP_DAYS):
        raise TimeError(
            f"{what}: {quote(text)}: second 60 exists only in UTC, at 23:59:60 of a day ending in a leap second "
            f"(LEAP_SECOND_DAYS)"
        )
    frac = m["f"] or ""
    ns = int(frac[:9].ljust(9, "0")) + (1 if len(frac) > 9 and frac[9] >= "5" else 0)
    return day, ((hh * 60 + mm) * 60 + ss) * 1_000_000_000 + ns


def epochs_to_seconds(
    epochs: Sequence[object], start_epoch: str, *, time_system: str = "UTC", where: str = ""
) -> np.ndarray:
    """Seconds from ``start_epoch`` to each epoch (ISO 8601 or CCSDS strings, as an AEM writes them).

    UTC counts the leap seconds between (``LEAP_SECOND_DAYS``; 23:59:60 of such a day is a valid epoch), so the
    result is elapsed SI seconds; TAI, TT and GPS are uniform and differenced as they are. Differences are taken in
    integer nanoseconds, then made floats (exact to 1 ns over any span a scenario has)."""
    if time_system not in TIME_SYSTEMS:
        raise TimeError(f"{_prefix(where)}time system: one of {list(TIME_SYSTEMS)}, got {quote(time_system)}")
    leap = time_system == "UTC"
    d0, n0 = parse_epoch(start_epoch, f"{_prefix(where)}start epoch", time_system)
    before0 = int(np.searchsorted(_LEAP_ORDINALS, d0)) if leap else 0  # leap seconds inserted before day d0
    out = np.empty(len(epochs))
    for k, text in enumerate(epochs):
        d, ns = parse_epoch(text, f"{_prefix(where)}row {k + 1}", time_system)
        leaps = (int(np.searchsorted(_LEAP_ORDINALS, d)) - before0) if leap else 0
        out[k] = (((d - d0) * 86_400 + leaps) * 1_000_000_000 + (ns - n0)) / 1e9  # int / float: rounded once
    return out


def iso_calendar(day: int, ns: int) -> str:
    """The ISO 8601 calendar form of :func:`parse_epoch`'s ``(day ordinal, nanoseconds into the day)``."""
    date = datetime.date.fromordinal(day).isoformat()
    sec, frac = divmod(ns, 1_000_000_000)
    hh, rest = divmod(min(sec, 86_399), 3600)
    mm, ss = divmod(rest, 60)
    ss += sec - min(sec, 86_399)  # a leap second is 23:59:60
    tail = f".{frac:09d}".rstrip("0") if frac else ""
    return f"{date}T{hh:02d}:{mm:02d}:{ss:02d}{tail.rstrip('.')}"
