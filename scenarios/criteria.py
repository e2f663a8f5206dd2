"""Acceptance criteria of a scenario: how close a model must be to the one it is compared with (the ``[criteria]``
table).

Part of the problem statement, so it lives with the scenario; the comparisons
(``comparisons/``) evaluate it. :func:`parse_criteria` reads the ``[criteria]`` table against the ranges of the table
it is given (the schema's ``RANGES``), so this module imports nothing of the schema: no import circle. Defaults and
their reasons: ``docs/comparisons.md``.

```toml
[criteria]
large_excursion_angle_deg = 60.0              # first time |roll| or |yaw| exceeds this (ends the window)
large_excursion_channels = ["roll_rad", "yaw_rad"]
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

``instability_angle_deg`` and ``instability_channels`` are the deprecated names of the two large-excursion keys (an
angle crossing is a large excursion, not an instability: ``comparisons.core.motion`` tells libration from tumbling):
still read, with the same checks, but a table may not give a key under both names.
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
    "boom*_length_m": Limit("the deployment is prescribed: each model must follow it to 1 mm", max_abs=1e-3),
    "H_*_Nms": Limit("angular momentum is an invariant of neither model's choosing: 1 % of |H|", normalized=0.01),
    "large_excursion_time_s": Limit(
        "the two models agree whether |roll| or |yaw| passes the large-excursion angle, and when, within 5 % of an "
        "orbit (685 s at 6000 km)",
        max_abs=685.0,
    ),
    "tumbling_time_s": Limit(
        "the two models agree whether the hub tumbles (leaves its potential well, comparisons.core.motion), and when, "
        "within 5 % of an orbit (685 s at 6000 km)",
        max_abs=685.0,
    ),
}

#: the large-excursion angle and the angles it watches, when a scenario does not set them (also the defaults of the
#: motion classifier and the sweeps, ``comparisons.core.motion``)
DEFAULT_LARGE_EXCURSION_DEG = 60.0
DEFAULT_LARGE_EXCURSION_CHANNELS = ("roll_rad", "yaw_rad")
#: the documented ``[criteria]`` keys and the deprecated names still read for them
DEPRECATED_KEYS = {
    "large_excursion_angle_deg": "instability_angle_deg",
    "large_excursion_channels": "instability_channels",
}


@dataclass(frozen=True)
class CriteriaSpec:
    """A scenario's ``[criteria]``: the large excursion (the first time one of ``large_excursion_channels`` exceeds
    ``large_excursion_angle_deg`` in magnitude ends the comparison window) and the per-channel ``limits``."""

    large_excursion_angle_deg: float = DEFAULT_LARGE_EXCURSION_DEG
    large_excursion_channels: tuple[str, ...] = DEFAULT_LARGE_EXCURSION_CHANNELS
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
    angle_key = _given_name(t, "large_excursion_angle_deg")
    threshold = t.float(angle_key, DEFAULT_LARGE_EXCURSION_DEG, positive=True)
    channels_key = _given_name(t, "large_excursion_channels")
    raw_channels = t.get(channels_key, list(DEFAULT_LARGE_EXCURSION_CHANNELS))
    allowed = {"roll_rad", "yaw_rad", "pitch_rad"}
    if (
        not isinstance(raw_channels, list)
        or not raw_channels
        or not all(isinstance(c, str) for c in raw_channels)
        or not set(raw_channels) <= allowed
    ):
        raise ScenarioError(f"{t.key(channels_key)}: a non-empty list drawn from {sorted(allowed)}")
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


def _given_name(t: Table, key: str) -> str:
    """The name under which the table gives ``key``: its deprecated name if that is the one given, else the key
    (errors then name what the file says); refused when both are given."""
    old = DEPRECATED_KEYS[key]
    if t.has(old) and t.has(key):
        raise ScenarioError(f"{t.key(old)}: the deprecated name of {key}; give {key} only, not both")
    return old if t.has(old) else key
