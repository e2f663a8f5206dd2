"""A driven hub: the hub's rotation relative to the inertial frame prescribed about one hub axis (``[hub_drive]``).

The hub turns by the angle ``theta(t)`` about the unit vector ``axis`` (hub axes, hence also fixed in the inertial
frame: a rotation about a fixed axis) starting from the scenario's initial attitude, so that
``C_BN(t) = exp(-theta(t) [axis x]) C_BN(0)`` and ``omega_BN = theta'(t) axis`` (docs/conventions.md). The hub's
other rotational freedoms are locked: its attitude is fully prescribed; its translation stays free. Two profiles:

* the standard smooth spin-up (Kane, Ryan & Banerjee 1987), ``spinup_rate_radps`` = Omega_s and
  ``spinup_time_s`` = T_s: ``theta'(t) = (Omega_s / T_s) [t - (T_s / 2 pi) sin(2 pi t / T_s)]`` for
  ``t <= T_s``, then Omega_s held;
* a time table ``t_s`` (from 0, increasing) with ``rate_radps`` (the rate piecewise linear between the entries, the
  angle its exact integral) or with ``angle_rad`` and ``rate_radps`` (the angle piecewise-cubic Hermite through
  the angles with those rates; ``angle_rad[0] = 0``). After the last entry the last rate is held.

The acceleration may jump at the table's entries (``breakpoints_s``): integrators cut their time line there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from scenarios.tables import ScenarioError, Table


@dataclass(frozen=True)
class HubDriveSpec:
    """Prescribed hub rotation theta(t) about ``axis`` (unit vector, hub axes); see the module docstring."""

    axis: tuple[float, float, float]
    profile: str
    spinup_rate_radps: float = 0.0
    spinup_time_s: float = 0.0
    t_s: tuple[float, ...] = ()
    angle_rad: tuple[float, ...] = ()
    rate_radps: tuple[float, ...] = ()

    @property
    def axis_B(self) -> NDArray[np.float64]:
        return np.array(self.axis, dtype=float)

    # ------------------------------------------------------------------ the profile
    def angle_rate_accel(self, t: float) -> tuple[float, float, float]:
        """theta [rad], theta' [rad/s], theta'' [rad/s^2] at time t >= 0 (right-continuous acceleration)."""
        if self.profile == "spinup":
            W, T = self.spinup_rate_radps, self.spinup_time_s
            if t >= T:
                return 0.5 * W * T + W * (t - T), W, 0.0
            c = 2.0 * math.pi / T
            return (
                (W / T) * (0.5 * t * t + (math.cos(c * t) - 1.0) / (c * c)),
                (W / T) * (t - math.sin(c * t) / c),
                (W / T) * (1.0 - math.cos(c * t)),
            )
        ts, rs = self.t_s, self.rate_radps
        angles = self._knot_angles()
        if t >= ts[-1]:
            return angles[-1] + rs[-1] * (t - ts[-1]), rs[-1], 0.0
        k = max(0, int(np.searchsorted(ts, t, side="right")) - 1)
        h = ts[k + 1] - ts[k]
        s = t - ts[k]
        if self.profile == "rate_table":
            acc = (rs[k + 1] - rs[k]) / h
            return angles[k] + rs[k] * s + 0.5 * acc * s * s, rs[k] + acc * s, acc
        # cubic Hermite: theta = a0 + a1 s + a2 s^2 + a3 s^3 on [t_k, t_k+1]
        a0, a1 = angles[k], rs[k]
        d = (angles[k + 1] - a0) / h
        a2 = (3.0 * d - 2.0 * rs[k] - rs[k + 1]) / h
        a3 = (rs[k] + rs[k + 1] - 2.0 * d) / (h * h)
        return (
            a0 + s * (a1 + s * (a2 + s * a3)),
            a1 + s * (2.0 * a2 + 3.0 * s * a3),
            2.0 * a2 + 6.0 * s * a3,
        )

    def _knot_angles(self) -> tuple[float, ...]:
        if self.profile == "hermite_table":
            return self.angle_rad
        ts, rs = self.t_s, self.rate_radps
        out = [0.0]
        for k in range(len(ts) - 1):
            out.append(out[-1] + 0.5 * (rs[k] + rs[k + 1]) * (ts[k + 1] - ts[k]))
        return tuple(out)

    @property
    def breakpoints_s(self) -> tuple[float, ...]:
        """Times where the acceleration (or, for the spin-up, its rate) may jump."""
        if self.profile == "spinup":
            return (self.spinup_time_s,)
        return tuple(self.t_s[1:])

    def max_abs_rate_radps(self) -> float:
        """The largest |theta'| of the profile (for the Hermite table including each interval's extremum)."""
        if self.profile == "spinup":
            return abs(self.spinup_rate_radps)
        best = max(abs(r) for r in self.rate_radps)
        if self.profile == "hermite_table":
            for k in range(len(self.t_s) - 1):
                h = self.t_s[k + 1] - self.t_s[k]
                _, _, acc0 = self.angle_rate_accel(self.t_s[k])
                _, _, acc1 = self.angle_rate_accel(self.t_s[k + 1] - 1e-12 * h)
                if acc0 * acc1 < 0.0:  # the rate (a quadratic) has its extremum inside
                    s = h * acc0 / (acc0 - acc1)
                    best = max(best, abs(self.angle_rate_accel(self.t_s[k] + s)[1]))
        return best

    def max_abs_accel_radps2(self) -> float:
        """The largest |theta''| of the profile (piecewise linear in the tables: at the entries)."""
        if self.profile == "spinup":
            return 2.0 * abs(self.spinup_rate_radps) / self.spinup_time_s
        best = 0.0
        for k in range(len(self.t_s) - 1):
            h = self.t_s[k + 1] - self.t_s[k]
            best = max(best, abs(self.angle_rate_accel(self.t_s[k])[2]))
            best = max(best, abs(self.angle_rate_accel(self.t_s[k + 1] - 1e-9 * h)[2]))
        return best

    def revolutions(self, duration_s: float) -> float:
        """Hub revolutions over the run, bounded by max |theta'| x duration / 2 pi."""
        return self.max_abs_rate_radps() * duration_s / (2.0 * math.pi)

    # ------------------------------------------------------------------ reading
    @classmethod
    def from_table(cls, t: Table) -> HubDriveSpec:
        axis = np.array(t.vector("axis", 3))
        norm = float(np.linalg.norm(axis))
        if not norm > 0.0:
            raise ScenarioError(f"{t.key('axis')}: must be a nonzero vector")
        axis_t = tuple(float(x) for x in axis / norm)
        spin = t.has("spinup_rate_radps") or t.has("spinup_time_s")
        table = t.has("t_s") or t.has("angle_rad") or t.has("rate_radps")
        if spin == table:
            raise ScenarioError(
                f"{t.key('spinup_rate_radps')}: give either the spin-up (spinup_rate_radps, spinup_time_s) or a time"
                " table (t_s with rate_radps, or t_s with angle_rad and rate_radps)"
            )
        if spin:
            spec = cls(
                axis_t,
                "spinup",
                spinup_rate_radps=t.float("spinup_rate_radps"),
                spinup_time_s=t.float("spinup_time_s", positive=True),
            )
            t.finish()
            return spec
        ts = t.float_list("t_s")
        if not t.has("rate_radps"):
            raise ScenarioError(
                f"{t.key('rate_radps')}: a time table needs the rates at its entries (with angle_rad: the angle is "
                "the piecewise-cubic Hermite through both; alone: the rate is piecewise linear)"
            )
        rates = t.float_list("rate_radps")
        if ts[0] != 0.0:
            raise ScenarioError(f"{t.key('t_s')}: the table starts at t = 0, got {ts[0]:g}")
        if any(b <= a for a, b in zip(ts[:-1], ts[1:])):
            raise ScenarioError(f"{t.key('t_s')}: times must be strictly increasing")
        if len(rates) != len(ts):
            raise ScenarioError(f"{t.key('rate_radps')}: {len(rates)} entries for {len(ts)} times")
        angles: tuple[float, ...] = ()
        profile = "rate_table"
        if t.has("angle_rad"):
            angles = t.float_list("angle_rad")
            profile = "hermite_table"
            if len(angles) != len(ts):
                raise ScenarioError(f"{t.key('angle_rad')}: {len(angles)} entries for {len(ts)} times")
            if angles[0] != 0.0:
                raise ScenarioError(
                    f"{t.key('angle_rad')}: the rotation starts from the initial attitude, angle_rad[0] = 0, "
                    f"got {angles[0]:g}"
                )
        else:
            t.used.add("angle_rad")
        spec = cls(axis_t, profile, t_s=ts, angle_rad=angles, rate_radps=rates)
        t.finish()
        return spec
