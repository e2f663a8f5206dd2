"""The scenario's sections but its booms: ``[orbit]``, ``[hub]``, ``[attitude]``, ``[initial]`` and ``[output]``,
each a frozen dataclass with the parser of its table."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from scenarios.frames import CONVENTIONS, DEFAULT_CONVENTION, dcm_body_from_orbital, euler_rate_matrix
from scenarios.orbit import KeplerOrbit
from scenarios.schema.ranges import (
    INERTIA_PRINCIPAL_RANGE_KGM2,
    MAX_DURATION_ORBITS,
    MAX_OUTPUT_SAMPLES,
    MAX_RATE_RADPS,
    RANGES,
)
from scenarios.tables import REQUIRED, ScenarioError, Table, in_range, number, show_value


@dataclass(frozen=True)
class OrbitSpec:
    """Keplerian orbit of the system centre of mass."""

    mu_m3ps2: float = 3.986004418e14
    earth_radius_m: float = 6378137.0
    perigee_altitude_m: float = 6.0e6
    eccentricity: float = 0.0
    true_anomaly0_rad: float = 0.0
    gravity: bool = True  # false: no gravitational forces; the orbital frame still rotates

    @cached_property
    def kepler(self) -> KeplerOrbit:
        """The Keplerian orbit (one immutable object per spec, so its own cached constants are computed once)."""
        return KeplerOrbit(
            self.mu_m3ps2, self.earth_radius_m + self.perigee_altitude_m, self.eccentricity, self.true_anomaly0_rad
        )

    @classmethod
    def from_table(cls, t: Table) -> OrbitSpec:
        spec = cls(
            mu_m3ps2=t.float("mu_m3ps2", cls.mu_m3ps2),
            earth_radius_m=t.float("earth_radius_m", cls.earth_radius_m),
            perigee_altitude_m=t.float("perigee_altitude_m", cls.perigee_altitude_m),
            eccentricity=t.float("eccentricity", cls.eccentricity),
            true_anomaly0_rad=math.radians(t.float("true_anomaly0_deg", 0.0)),
            gravity=t.bool("gravity", True),
        )
        t.finish()
        return spec


@dataclass(frozen=True)
class HubSpec:
    """Central rigid body; inertia about its own CM O_0 in hub axes."""

    mass_kg: float
    inertia_kgm2: tuple[tuple[float, float, float], ...]
    box_size_m: tuple[float, float, float] = (1.0, 1.0, 1.0)  # drawing only

    @property
    def inertia(self) -> NDArray[np.float64]:
        return np.array(self.inertia_kgm2, dtype=float)

    @classmethod
    def from_table(cls, t: Table) -> HubSpec:
        mass = t.float("mass_kg")
        raw = t.get("inertia_kgm2", REQUIRED)
        key = t.key("inertia_kgm2")
        shape_error = ScenarioError(
            f"{key}: expected a 3x3 matrix or 3 principal values (numbers), got {show_value(raw)}"
        )
        if not isinstance(raw, (list, tuple)) or len(raw) != 3:
            raise shape_error
        if all(not isinstance(row, (list, tuple)) for row in raw):  # three principal values
            d = [in_range(number(x, key, "numbers"), key, RANGES) for x in raw]
            J = np.diag(d)
        else:
            if not all(isinstance(row, (list, tuple)) and len(row) == 3 for row in raw):
                raise shape_error
            J = np.array([[in_range(number(x, key, "numbers"), key, RANGES) for x in row] for row in raw])
        if not np.allclose(J, J.T, rtol=1e-12, atol=1e-12 * np.abs(J).max()):
            raise ScenarioError(f"{key}: inertia matrix must be symmetric")
        eig = np.linalg.eigvalsh(J)
        if eig[0] <= 0.0:
            raise ScenarioError(f"{key}: inertia matrix must be positive definite (eigenvalues {eig})")
        lo, hi = INERTIA_PRINCIPAL_RANGE_KGM2
        if eig[0] < lo or eig[2] > hi:
            raise ScenarioError(f"{key}: principal moments {eig} must lie in [{lo:g}, {hi:g}] kg m^2")
        if eig[0] + eig[1] < eig[2] * (1.0 - 1e-12):
            raise ScenarioError(f"{key}: principal moments violate the triangle inequality {eig}")
        box = t.vector("box_size_m", 3, [1.0, 1.0, 1.0])
        t.finish()
        return cls(mass, tuple(tuple(float(x) for x in row) for row in J), box)  # type: ignore[arg-type]


@dataclass(frozen=True)
class AttitudeSpec:
    """How the attitude angles (initial state and trajectory columns) are defined: ``scenarios.frames.CONVENTIONS``,
    ``docs/conventions.md``."""

    convention: str = DEFAULT_CONVENTION

    @classmethod
    def from_table(cls, t: Table) -> AttitudeSpec:
        spec = cls(t.str("convention", DEFAULT_CONVENTION, choices=tuple(CONVENTIONS)))
        t.finish()
        return spec


_ANGLES = ("roll", "yaw", "pitch")


@dataclass(frozen=True)
class InitialSpec:
    """Hub attitude relative to the orbital frame at t = 0 and its rates (relative to the orbital frame), as angles
    of the scenario's attitude convention (``[attitude]``, ``AttitudeSpec``)."""

    roll_rad: float = 0.0
    yaw_rad: float = 0.0
    pitch_rad: float = 0.0
    roll_rate_radps: float = 0.0
    yaw_rate_radps: float = 0.0
    pitch_rate_radps: float = 0.0

    def C_BO(self, attitude: AttitudeSpec) -> NDArray[np.float64]:
        """``C_BO(0)``, the hub attitude relative to the orbital frame at t = 0, from the three angles in the
        scenario's attitude convention (``scenarios.frames.dcm_body_from_orbital``)."""
        return dcm_body_from_orbital(self.roll_rad, self.yaw_rad, self.pitch_rad, attitude.convention)

    def C_BN(self, orbit: OrbitSpec, attitude: AttitudeSpec) -> NDArray[np.float64]:
        """``C_BN(0) = C_BO(0) C_ON(0)``, the hub attitude relative to the inertial frame at t = 0."""
        return self.C_BO(attitude) @ orbit.kepler.dcm_orbital_from_inertial(0.0)

    def omega_BN_B(self, orbit: OrbitSpec, attitude: AttitudeSpec) -> NDArray[np.float64]:
        """``omega_BN_B(0)`` of a free hub, hub axes: the rates of the attitude angles (relative to the orbital
        frame) plus the orbital frame's rate theta'(0) about the orbit normal,
        ``E [roll', yaw', pitch'] + C_BO(0) [0, 0, theta'(0)]`` (docs/conventions.md; ``E`` is
        ``scenarios.frames.euler_rate_matrix``). A driven hub's rates are its drive's: ``Scenario.initial_omega_BN_B``.
        """
        C_BO = self.C_BO(attitude)
        thetadot = float(orbit.kepler.true_anomaly_rate_radps(0.0))
        rates = np.array([self.roll_rate_radps, self.yaw_rate_radps, self.pitch_rate_radps])
        E = euler_rate_matrix(self.roll_rad, self.yaw_rad, self.pitch_rad, attitude.convention)
        return E @ rates + C_BO @ np.array([0.0, 0.0, thetadot])

    @classmethod
    def from_table(cls, t: Table, thetadot0_radps: float) -> InitialSpec:
        values: dict[str, float] = {}
        for angle in _ANGLES:
            values[f"{angle}_rad"] = math.radians(t.float(f"{angle}_deg", 0.0))
            k_theta, k_rad = f"{angle}_rate_thetadot", f"{angle}_rate_radps"
            if t.has(k_theta) and t.has(k_rad):
                raise ScenarioError(f"{t.key(k_rad)}: give either {k_theta} or {k_rad}, not both")
            if t.has(k_theta):
                values[k_rad] = t.float(k_theta) * thetadot0_radps
                if abs(values[k_rad]) > MAX_RATE_RADPS:
                    raise ScenarioError(
                        f"{t.key(k_theta)}: {values[k_rad]:g} rad/s exceeds {MAX_RATE_RADPS:g} rad/s "
                        f"(theta'(0) = {thetadot0_radps:g} rad/s)"
                    )
            else:
                values[k_rad] = t.float(k_rad, 0.0)
            t.used.update({k_theta, k_rad})
        t.finish()
        return cls(**values)


@dataclass(frozen=True)
class OutputSpec:
    """Common output grid ``t = 0, step, 2 step, ...`` up to the duration, which every model is asked for."""

    duration_s: float
    step_s: float

    def times_s(self) -> NDArray[np.float64]:
        n = int(math.floor(self.duration_s / self.step_s + 1e-9))
        return self.step_s * np.arange(n + 1, dtype=float)

    @classmethod
    def from_table(cls, t: Table, period_s: float) -> OutputSpec:
        if t.has("duration_orbits") and t.has("duration_s"):
            raise ScenarioError(f"{t.key('duration_s')}: give either duration_orbits or duration_s, not both")
        if t.has("duration_s"):
            duration = t.float("duration_s")
            t.used.add("duration_orbits")
            if duration > MAX_DURATION_ORBITS * period_s:
                raise ScenarioError(
                    f"{t.key('duration_s')}: {duration:g} s is {duration / period_s:.3g} orbits, "
                    f"more than {MAX_DURATION_ORBITS:g} (period {period_s:g} s)"
                )
        else:
            duration = t.float("duration_orbits", 1.0) * period_s
            t.used.add("duration_s")
            if not duration <= RANGES["output.duration_s"].hi:
                raise ScenarioError(
                    f"{t.key('duration_orbits')}: {duration:g} s exceeds {RANGES['output.duration_s'].hi:g} s "
                    f"(period {period_s:g} s)"
                )
        step = t.float("step_s", 10.0)
        if step > duration:
            raise ScenarioError(f"{t.key('step_s')}: {step} s exceeds the duration {duration} s")
        if duration / step > MAX_OUTPUT_SAMPLES:
            raise ScenarioError(f"{t.key('step_s')}: more than {MAX_OUTPUT_SAMPLES:g} output samples requested")
        t.finish()
        return cls(duration, step)
