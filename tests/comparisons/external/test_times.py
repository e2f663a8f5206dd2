"""Time in an export (comparisons/external/times.py): their times as the scenario's, epochs (ISO 8601 and CCSDS
forms) as elapsed seconds with UTC's leap seconds counted; every refusal named. Truths: numpy.datetime64's count,
IERS Bulletin C's leap seconds, hand arithmetic."""

from __future__ import annotations

import datetime
import math

import numpy as np
import pytest

from comparisons.external.times import TimeError, epochs_to_seconds, iso_calendar, parse_epoch, scenario_times


def test_scenario_times_scale_and_offset():
    """scenario t = their t * factor + offset; factor 1 and offset 0 return the times bit for bit; a factor that
    is not positive or a value that is not finite is refused naming the key."""
    t = np.array([0.0, 1.5, 3.0])
    assert np.array_equal(scenario_times(t, unit_factor=60.0, offset_s=-30.0), [-30.0, 60.0, 150.0])
    assert scenario_times(t).tobytes() == t.tobytes()
    with pytest.raises(TimeError, match="time.unit_factor: positive"):
        scenario_times(t, unit_factor=0.0)
    with pytest.raises(TimeError, match="time.offset_s: a finite number"):
        scenario_times(t, offset_s=math.nan)


def test_epochs_to_seconds_iso_and_ccsds_forms():
    """Calendar and day-of-year forms (CCSDS AEM), with or without Z, fractions to the nanosecond; the elapsed
    times match numpy.datetime64's (an independent count; no leap second in the span)."""
    epochs = ["2024-03-01T12:00:00Z", "2024-061T12:00:01.5", "2024-03-01T12:01:00.000000001Z", "2024-03-02 12:00:00"]
    got = epochs_to_seconds(epochs, "2024-03-01T12:00:00")
    iso = [e.rstrip("Z").replace(" ", "T").replace("2024-061", "2024-03-01") for e in epochs]
    ref = (np.array(iso, dtype="datetime64[ns]") - np.datetime64("2024-03-01T12:00:00", "ns")) / np.timedelta64(1, "s")
    assert np.array_equal(got, ref)
    assert got[2] == 60.000000001


def test_utc_epochs_count_leap_seconds():
    """Across the leap second of 2016-12-31, 23:59:59 to 00:00:00 is 2 s (23:59:60 is an epoch); 1972-01-01 to
    2017-01-01 is the civil count plus 27 s (TAI - UTC went from 10 s to 37 s, IERS Bulletin C); in TAI or GPS the
    same strings are differenced uniformly."""
    leap = ["2016-12-31T23:59:59Z", "2016-12-31T23:59:60Z", "2017-01-01T00:00:00Z", "2017-001T00:00:01"]
    assert np.array_equal(epochs_to_seconds(leap, leap[0]), [0.0, 1.0, 2.0, 3.0])
    civil = (datetime.date(2017, 1, 1) - datetime.date(1972, 1, 1)).days * 86400
    assert epochs_to_seconds(["2017-01-01T00:00:00"], "1972-01-01T00:00:00")[0] == civil + 27
    assert epochs_to_seconds(["2017-01-01T00:00:00"], "1972-01-01T00:00:00", time_system="TAI")[0] == civil
    assert epochs_to_seconds([leap[2]], leap[0], time_system="GPS")[0] == 1.0


@pytest.mark.parametrize(
    ("epoch", "system", "message"),
    [
        ("2024-02-30T00:00:00Z", "UTC", r"row 1: '2024-02-30T00:00:00Z' is not an epoch .*day is out of range"),
        ("2024-367T00:00:00", "UTC", "day of year 367 out of range"),
        ("2024-03-01T12:00:00+01:00", "UTC", "no zone offset"),
        ("2024-03-01T24:00:00", "UTC", "time of day out of range"),
        ("2024-03-01T23:59:60Z", "UTC", "second 60 exists only in UTC, at 23:59:60 of a day ending in a leap second"),
        ("2016-12-31T23:59:60", "TAI", "second 60 exists only in UTC"),
        ("2024-03-01T12:00:00", "UT1", r"time system: one of \['UTC', 'TAI', 'TT', 'GPS'\]"),
        (12.5, "UTC", "12.5 is not an epoch"),
    ],
)
def test_epoch_refusals(epoch, system, message):
    """A date that does not exist, a zone offset (UTC strings only), a time of day out of range, second 60 off a
    leap second, an unknown time system, a number for an epoch: refused naming the row."""
    with pytest.raises(TimeError, match=message):
        epochs_to_seconds([epoch], "2016-01-01T00:00:00", time_system=system)


def test_iso_calendar_is_the_inverse_of_parse_epoch():
    """The calendar form of a parsed epoch parses back to the same (day, ns), the day-of-year form included."""
    for text in ("2024-061T12:00:01.5", "2016-12-31T23:59:60.25Z", "1999-12-31T00:00:00"):
        day, ns = parse_epoch(text, "x", "UTC")
        assert parse_epoch(iso_calendar(day, ns), "x", "UTC") == (day, ns)
    assert iso_calendar(*parse_epoch("2024-061T12:00:01.5", "x", "UTC")) == "2024-03-01T12:00:01.5"
