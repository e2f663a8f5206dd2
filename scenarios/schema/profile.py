"""The prescribed deployed length of a boom, L(t) (:class:`DeploymentProfile`), and the check of its rates."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from scenarios.schema.ranges import MAX_DEPLOY_RATE_MPS
from scenarios.tables import ScenarioError


@dataclass(frozen=True)
class DeploymentProfile:
    """Prescribed deployed length L(t): piecewise linear through (t_s, length_m), held outside."""

    t_s: tuple[float, ...]
    length_m: tuple[float, ...]

    def length_at(self, t_s: Any) -> Any:
        """L(t) for a time or an array of times. A plain float takes numpy.interp's formula in Python arithmetic
        (bit-identical, ~20x cheaper than converting the tables for one point: the Exudyn model's outputs ask for
        single times)."""
        if type(t_s) is not float:
            return np.interp(t_s, self.t_s, self.length_m)
        t, L = self.t_s, self.length_m
        if not t_s >= t[0]:  # below the table: its first length; NaN (no comparison holds): NaN, as numpy.interp
            return L[0] if t_s < t[0] else math.nan
        if t_s >= t[-1]:
            return L[-1]
        j = bisect.bisect_right(t, t_s) - 1
        if t[j] == t_s:
            return L[j]
        slope = (L[j + 1] - L[j]) / (t[j + 1] - t[j])
        return slope * (t_s - t[j]) + L[j]

    def rate_at(self, t_s: float) -> float:
        """dL/dt on the segment containing t (right-continuous at breakpoints)."""
        t, L = self.t_s, self.length_m
        if t_s < t[0] or t_s >= t[-1]:
            return 0.0
        k = int(np.searchsorted(t, t_s, side="right")) - 1
        return (L[k + 1] - L[k]) / (t[k + 1] - t[k])

    @property
    def breakpoints_s(self) -> tuple[float, ...]:
        """Times where dL/dt jumps (segment ends whose neighbouring rates differ)."""
        t, L = self.t_s, self.length_m
        rates = [0.0] + [(L[k + 1] - L[k]) / (t[k + 1] - t[k]) for k in range(len(t) - 1)] + [0.0]
        return tuple(t[k] for k in range(len(t)) if not math.isclose(rates[k], rates[k + 1], abs_tol=1e-15))

    @property
    def is_fixed(self) -> bool:
        return self.length_m[0] == self.length_m[-1]


def check_profile_rates(profile: DeploymentProfile, key: str) -> None:
    """Every segment of L(t) lasts a representable time and deploys at most MAX_DEPLOY_RATE_MPS."""
    t, L = profile.t_s, profile.length_m
    for k in range(len(t) - 1):
        dt = t[k + 1] - t[k]
        if not dt > 0.0 or (L[k + 1] - L[k]) > MAX_DEPLOY_RATE_MPS * dt * (1.0 + 1e-9):
            raise ScenarioError(
                f"{key}: deploying {L[k + 1] - L[k]:g} m in {dt:g} s (from t = {t[k]:g} s) exceeds "
                f"{MAX_DEPLOY_RATE_MPS:g} m/s or is too short to represent; a model needs a finite deployment time"
            )
