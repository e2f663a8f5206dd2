"""Acceptance checks: a scenario's criteria applied to the metrics of an aligned pair. They fail closed.

Every check carries its evidence (channel, metric, limit, measured value, margin = measured / limit, status,
the limit's reason from the scenario, and a message saying what happened). Rules (``docs/comparisons.md``):

* a metric that is NaN or infinite, or a channel holding a non-finite sample inside the comparison window,
  **fails** with that reason: a model that blew up silently must never pass;
* a check that cannot be evaluated (a frequency or phase of a channel that does not oscillate in the window,
  a scenario limit that matches no compared channel) is **not evaluated**; it makes the scenario
  **incomplete**, which is not a pass, unless the limit is marked ``optional`` with an ``optional_reason``.
"""

from __future__ import annotations

import fnmatch
import math
from dataclasses import asdict, dataclass

import numpy as np

from comparisons.core.align import Aligned
from comparisons.core.metrics import ChannelMetrics
from comparisons.core.motion import MotionClass
from scenarios import trajectory as schema
from scenarios.criteria import CriteriaSpec, Limit

PASSED, FAILED, NOT_EVALUATED = "passed", "failed", "not evaluated"
#: verdicts of a scenario, from the worst: a model failed, a check failed, a check could not be made, all passed
ERROR, FAIL, INCOMPLETE, PASS = "error", "fail", "incomplete", "pass"
#: a model lacks a capability the scenario needs: the pair is not compared (and not a pass)
NOT_APPLICABLE = "not applicable"
VERDICTS = (ERROR, FAIL, INCOMPLETE, PASS, NOT_APPLICABLE)
#: metrics that exist only for oscillatory channels (NaN otherwise: not a failure, "not evaluated")
OSCILLATION_METRICS = ("frequency_rel", "phase_rad")
#: the check that every compared channel of the pair is finite inside the window
FINITE_CHECK = ("all channels", "non_finite_samples")
#: checks on the motion as a whole (comparisons.core.motion), not on a channel's history
MOTION_CHECKS = ("large_excursion_time_s", "tumbling_time_s")


@dataclass
class Check:
    """One criterion on one channel, with its evidence."""

    channel: str
    metric: str
    value: float | None  # measured (None: could not be measured)
    limit: float | None
    status: str  # PASSED | FAILED | NOT_EVALUATED
    reason: str  # why this limit (the scenario's words)
    message: str = ""  # what happened
    optional: bool = False  # not evaluated is acceptable (the limit says why)

    @property
    def margin(self) -> float | None:
        """measured / limit (below 1 passes); None when either is missing or the limit is zero."""
        if self.value is None or self.limit is None or not math.isfinite(self.value) or self.limit <= 0.0:
            return None
        if not math.isfinite(self.limit):
            return 0.0
        return self.value / self.limit

    def as_dict(self) -> dict:
        return dict(asdict(self), margin=self.margin)


def _judge(channel: str, metric: str, value: float, bound: float, lim: Limit) -> Check:
    ok = value <= bound
    msg = f"measured {value:.4g} <= limit {bound:.4g}" if ok else f"measured {value:.4g} > limit {bound:.4g}"
    return Check(channel, metric, float(value), bound, PASSED if ok else FAILED, lim.reason, msg, lim.optional)


def non_finite_samples(aligned: Aligned) -> dict[str, tuple[int, float]]:
    """Per ``model/channel``: the number of non-finite samples inside the window and the first such time."""
    w = aligned.window
    t = aligned.t_s[w]
    out: dict[str, tuple[int, float]] = {}
    for name, df in ((aligned.model_a, aligned.a), (aligned.model_b, aligned.b)):
        for c in aligned.channels:
            bad = ~np.isfinite(df[c].to_numpy(dtype=float)[w])
            if bad.any():
                out[f"{name}/{c}"] = (int(bad.sum()), float(t[int(np.argmax(bad))]))
    return out


def evaluate(
    criteria: CriteriaSpec,
    aligned: Aligned,
    metrics: dict[str, ChannelMetrics],
    motions: tuple[MotionClass, MotionClass] | None = None,
) -> list[Check]:
    """Every check of the scenario's criteria on the pair; ``motions``: each model's motion class (A, B)."""
    checks: list[Check] = []
    bad = non_finite_samples(aligned)
    n_bad = sum(n for n, _ in bad.values())
    if bad:
        first = min(bad.items(), key=lambda kv: kv[1][1])
        msg = (
            f"{n_bad} non-finite samples inside the window, first in {first[0]} at t = {first[1][1]:.6g} s"
            f" ({len(bad)} model channels affected)"
        )
    else:
        msg = f"every compared channel of the pair is finite up to t = {aligned.window_end_s:.6g} s"
    checks.append(
        Check(*FINITE_CHECK, float(n_bad), 0.0, FAILED if bad else PASSED, "a model that blew up must never pass", msg)
    )
    bad_channels = {key.split("/", 1)[1] for key in bad}
    for channel, m in metrics.items():
        lim = criteria.limit_for(channel)
        if lim is None:
            continue
        for metric, bound in lim.bounds().items():
            value = getattr(m, metric)
            if channel in bad_channels:
                checks.append(Check(channel, metric, None, bound, FAILED, lim.reason,
                                    "the channel holds non-finite samples in the window", lim.optional))  # fmt: skip
            elif metric in OSCILLATION_METRICS and not m.oscillatory:
                msg = "not oscillatory in the window (needs two periods, one frequency carrying > 20 % of the variance)"
                if lim.optional:
                    msg += f"; optional: {lim.optional_reason}"
                checks.append(Check(channel, metric, None, bound, NOT_EVALUATED, lim.reason, msg, lim.optional))
            elif value is None or not math.isfinite(value):
                checks.append(Check(channel, metric, None, bound, FAILED, lim.reason,
                                    f"the metric could not be computed ({value})", lim.optional))  # fmt: skip
            else:
                checks.append(_judge(channel, metric, abs(value) if metric == "phase_rad" else value, bound, lim))
    _add_resampling_evidence(checks, aligned)
    for pattern, lim in criteria.limits.items():
        if pattern in MOTION_CHECKS or any(fnmatch.fnmatchcase(c, pattern) for c in metrics):
            continue
        msg = "no compared channel matches this limit"
        if lim.optional:
            msg += f"; optional: {lim.optional_reason}"
        for metric, bound in lim.bounds().items():
            checks.append(Check(pattern, metric, None, bound, NOT_EVALUATED, lim.reason, msg, lim.optional))
    checks += _event_check(criteria, "large_excursion_time_s", aligned, aligned.excursion_a_s, aligned.excursion_b_s,
                           f"a large excursion (|angle| > {criteria.large_excursion_angle_deg:g} deg)")  # fmt: skip
    if motions is not None:
        ta, tb = (m.tumbling_time_s if m.tumbling else None for m in motions)
        checks += _event_check(criteria, "tumbling_time_s", aligned, ta, tb, "tumbling",
                               " / ".join(f"{n}: {m.summary()}" for n, m in zip((aligned.model_a, aligned.model_b),
                                                                                motions)))  # fmt: skip
    return checks


def _add_resampling_evidence(checks: list[Check], aligned: Aligned) -> None:
    """A channel that a trajectory resampled onto the grid (another tool's export, ``comparisons.external``) carries
    the resampling's method and estimated error in its checks' messages: the part of the measured error the
    interpolation may account for (``docs/external/resampling.md``)."""
    notes: dict[str, list[str]] = {}
    for name, df in ((aligned.model_a, aligned.a), (aligned.model_b, aligned.b)):
        for channel, info in (df.attrs.get("resampling") or {}).items():
            try:
                estimate = float(info["error_estimate"])
                method = str(info["method"])
            except (KeyError, TypeError, ValueError):
                continue
            unit = schema.column_unit(channel)
            notes.setdefault(channel, []).append(
                f"{name} resampled onto the grid ({method}), error estimate {estimate:.3g} {unit}"
            )
    if not notes:
        return
    for check in checks:
        if check.channel in notes:
            check.message = (
                "; ".join([check.message, *notes[check.channel]]) if check.message else "; ".join(notes[check.channel])
            )


def _event_check(
    criteria: CriteriaSpec, key: str, aligned: Aligned, ta: float | None, tb: float | None, what: str, detail: str = ""
) -> list[Check]:
    """Both models agree whether an event happens (a large excursion, tumbling) and, if it does, when."""
    lim = criteria.limit_for(key)
    if lim is None:
        return []
    bound = lim.max_abs if lim.max_abs is not None else math.inf
    tail = f" ({detail})" if detail else ""
    if ta is None and tb is None:
        return [Check(key, "max_abs", 0.0, bound, PASSED, lim.reason, f"neither model shows {what}{tail}")]
    if ta is None or tb is None:
        who, when = (aligned.model_b, tb) if ta is None else (aligned.model_a, ta)
        msg = f"only {who} shows {what} (at t = {when:.0f} s){tail}"
        return [Check(key, "max_abs", None, bound, FAILED, lim.reason, msg)]
    check = _judge(key, "max_abs", abs(tb - ta), bound, lim)
    check.message = f"{what} at t = {ta:.0f} s and {tb:.0f} s: {check.message}{tail}"
    return [check]


def verdict(checks: list[Check]) -> str:
    """fail if any check failed; incomplete if a required check was not evaluated (or there are no checks)."""
    if any(c.status == FAILED for c in checks):
        return FAIL
    if not checks or any(c.status == NOT_EVALUATED and not c.optional for c in checks):
        return INCOMPLETE
    return PASS


def worst(metrics: dict[str, ChannelMetrics]) -> tuple[str, float]:
    """Channel with the largest normalized error (lengths excluded: they are prescribed); a non-finite one wins."""
    best = ("", -1.0)
    for c, m in metrics.items():
        if schema.column_kind(c) == "length":
            continue
        value = m.normalized if m.normalized is not None and math.isfinite(m.normalized) else math.inf
        if value > best[1]:
            best = (c, value)
    return best


def worst_margin(checks: list[dict]) -> dict | None:
    """The evaluated check closest to (or furthest beyond) its limit: the scenario's margin at a glance."""
    rated = [c for c in checks if c.get("margin") is not None]
    failed = [c for c in checks if c["status"] == FAILED and c.get("margin") is None]
    if failed:  # a failure without a number (non-finite, a one-sided event) is worse than any ratio
        return failed[0]
    return max(rated, key=lambda c: c["margin"]) if rated else None
