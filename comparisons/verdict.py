"""Acceptance checks: a scenario's criteria applied to the metrics of an aligned pair."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from comparisons.align import Aligned
from comparisons.metrics import ChannelMetrics
from scenarios.criteria import CriteriaSpec


@dataclass
class Check:
    """One criterion on one channel: passed, failed, or skipped (metric not applicable)."""

    channel: str
    metric: str
    value: float | None
    limit: float | None
    status: str  # "passed" | "failed" | "skipped"
    reason: str
    message: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def evaluate(criteria: CriteriaSpec, aligned: Aligned, metrics: dict[str, ChannelMetrics]) -> list[Check]:
    checks: list[Check] = []
    for channel, m in metrics.items():
        lim = criteria.limit_for(channel)
        if lim is None:
            continue
        for metric, bound in lim.bounds().items():
            value = getattr(m, metric)
            if value is None or not math.isfinite(value):
                checks.append(Check(channel, metric, None, bound, "skipped", lim.reason, "not oscillatory"))
                continue
            if metric == "phase_rad":
                value = abs(value)
            ok = value <= bound
            msg = "" if ok else f"{metric} = {value:.4g} exceeds {bound:.4g}"
            checks.append(Check(channel, metric, float(value), bound, "passed" if ok else "failed", lim.reason, msg))
    lim = criteria.limit_for("onset_time_s")
    if lim is not None:
        oa, ob = aligned.onset_a_s, aligned.onset_b_s
        bound = lim.max_abs if lim.max_abs is not None else math.inf
        if oa is None and ob is None:
            checks.append(Check("onset_time_s", "max_abs", None, bound, "passed", lim.reason, "stable in both models"))
        elif oa is None or ob is None:
            who, when = (aligned.model_b, ob) if oa is None else (aligned.model_a, oa)
            msg = f"only {who} becomes unstable (at t = {when:.0f} s)"
            checks.append(Check("onset_time_s", "max_abs", None, bound, "failed", lim.reason, msg))
        else:
            d = abs(ob - oa)
            ok = d <= bound
            msg = f"onsets {oa:.0f} s and {ob:.0f} s"
            checks.append(Check("onset_time_s", "max_abs", d, bound, "passed" if ok else "failed", lim.reason, msg))
    return checks


def verdict(checks: list[Check]) -> str:
    return "fail" if any(c.status == "failed" for c in checks) else "pass"


def worst(metrics: dict[str, ChannelMetrics]) -> tuple[str, float]:
    """Channel with the largest normalized error (lengths excluded: they are prescribed)."""
    best = ("", -1.0)
    for c, m in metrics.items():
        if c.endswith("_length_m") or m.normalized is None or not math.isfinite(m.normalized):
            continue
        if m.normalized > best[1]:
            best = (c, m.normalized)
    return best
