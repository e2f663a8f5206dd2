"""Acceptance criteria of a scenario: how close a model must be to the one it is compared with (the ``[criteria]``
table).

Part of the problem statement, so it lives with the scenario; the comparisons
(``comparisons/``) evaluate it. :func:`parse_criteria` reads the ``[criteria]`` table against the ranges of the table
it is given (the schema's ``RANGES``), so this module imports nothing of the schema: no import circle. Defaults and
their reasons: ``docs/comparisons.md``.

```toml
[criteria]
instability_angle_deg = 60.0     # large excursion: first time |roll| or |yaw| exceeds this (ends the window)
instability_channels = ["roll_rad", "yaw_rad"]
[criteria.limits.pitch_rad]      # per channel (glob patterns allowed: "boom*_tip_v_m")
normalized = 0.02                # max |error| / channel peak
max_abs = 0.01                   # in the channel's unit
reason = "..."                   # required: why this number
optional = true                  # optional: the check may be "not evaluated" without making the scenario
optional_reason = "..."          #   incomplete (e.g. a frequency of a channel that may not oscillate); needs a reason
[criteria.limits.large_excursion_time_s]   # also tumbling_time_s (comparisons.core.motion)
max_abs = 300.0
reason = "..."
```
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field

from scenarios.tables import ScenarioError, Table

METRICS = ("max_abs", "rms", "normalized", "peak_rel", "frequency_rel", "phase_rad")


@dataclass(frozen=True)
class Limit:
    """Upper bounds on the metrics of one channel (None: not checked), with the reason for them."""

    reason: str
    max_abs: float | None = None
    rms: float | None = None
    normalized: float | None = None
    peak_rel: float | None = None
    frequency_rel: float | None = None
    phase_rad: float | None = None
    optional: bool = False  # a check that cannot be evaluated does not make the scenario incomplete
    optional_reason: str = ""

    def bounds(self) -> dict[str, float]:
        return {m: getattr(self, m) for m in METRICS if getattr(self, m) is not None}


#: defaults, used for every channel a scenario does not set; docs/comparisons.md explains them
DEFAULT_LIMITS: dict[str, Limit] = {
    "roll_rad": Limit("two discretisations of one physics: 5 % of the peak libration", normalized=0.05),
    "yaw_rad": Limit("two discretisations of one physics: 5 % of the peak libration", normalized=0.05),
    "pitch_rad": Limit("two discretisations of one physics: 5 % of the peak libration", normalized=0.05),
    "omega_*_radps": Limit("body rates follow the angles: 5 % of the peak rate", normalized=0.05),
    "boom*_tip_*_m": Limit(
        "tip vibration is the most discretisation-sensitive output: 10 % of its peak", normalized=0.10
    ),
    "boom*_length_m": Limit("the deployment is prescribed: both models must follow it to 1 mm", max_abs=1e-3),
    "H_*_Nms": Limit("angular momentum is an invariant of neither model's choosing: 1 % of |H|", normalized=0.01),
    "large_excursion_time_s": Limit(
        "both models agree whether |roll| or |yaw| passes the large-excursion angle, and when, within 5 % of an "
        "orbit (685 s at 6000 km)",
        max_abs=685.0,
    ),
    "tumbling_time_s": Limit(
        "both models agree whether the hub tumbles (leaves its potential well, comparisons.core.motion), and when, "
        "within 5 % of an orbit (685 s at 6000 km)",
        max_abs=685.0,
    ),
}

DEFAULT_INSTABILITY_DEG = 60.0
DEFAULT_INSTABILITY_CHANNELS = ("roll_rad", "yaw_rad")


@dataclass(frozen=True)
class CriteriaSpec:
    instability_angle_deg: float = DEFAULT_INSTABILITY_DEG
    instability_channels: tuple[str, ...] = DEFAULT_INSTABILITY_CHANNELS
    limits: dict[str, Limit] = field(default_factory=dict)

    def limit_for(self, channel: str) -> Limit | None:
        """Scenario limit (exact name, then glob) before the defaults (exact, then glob)."""
        for table in (self.limits, DEFAULT_LIMITS):
            if channel in table:
                return table[channel]
            for pattern, lim in table.items():
                if fnmatch.fnmatchcase(channel, pattern):
                    return lim
        return None


def parse_criteria(t: Table) -> CriteriaSpec:
    """The ``[criteria]`` table of a scenario; its numbers are checked against the ranges ``t`` carries (the schema's
    ``RANGES``), each limit's table read with them too."""
    threshold = t.float("instability_angle_deg", DEFAULT_INSTABILITY_DEG, positive=True)
    raw_channels = t.get("instability_channels", list(DEFAULT_INSTABILITY_CHANNELS))
    allowed = {"roll_rad", "yaw_rad", "pitch_rad"}
    if (
        not isinstance(raw_channels, list)
        or not raw_channels
        or not all(isinstance(c, str) for c in raw_channels)
        or not set(raw_channels) <= allowed
    ):
        raise ScenarioError(f"{t.key('instability_channels')}: a non-empty list drawn from {sorted(allowed)}")
    limits_table = t.table("limits")
    limits: dict[str, Limit] = {}
    for channel in list(limits_table.data):
        sub = Table(limits_table.data[channel], limits_table.key(channel), limits_table.ranges)
        limits_table.used.add(channel)
        reason = sub.str("reason")
        if not reason.strip():
            raise ScenarioError(f"{sub.key('reason')}: every limit needs a reason")
        values = {m: sub.opt_float(m, positive=True) for m in METRICS}
        if all(v is None for v in values.values()):
            raise ScenarioError(f"{sub.path}: give at least one of {list(METRICS)}")
        optional = sub.bool("optional", False)
        optional_reason = sub.str("optional_reason", "")
        if optional and not optional_reason.strip():
            raise ScenarioError(
                f"{sub.key('optional_reason')}: an optional limit needs the reason it may go unevaluated"
            )
        if optional_reason and not optional:
            raise ScenarioError(f"{sub.key('optional_reason')}: given without optional = true")
        sub.finish()
        limits[channel] = Limit(reason=reason, **values, optional=optional, optional_reason=optional_reason)
    limits_table.finish()
    t.finish()
    return CriteriaSpec(threshold, tuple(raw_channels), limits)
