"""Scenario schema: frozen, validated dataclasses built from a TOML table.

Every key carries its unit in its name (``_m``, ``_kg``, ``_s``, ``_deg``,
``_radps``, ...); angles given in degrees in the file are stored in radians.
Validation errors name the offending key as a dotted path (``booms[2].direction``).
Every numeric key has a documented finite range (``RANGES``) and the scenario as a whole obeys the bounds in
``IMPLIED_BOUNDS`` (output samples, duration, rates, revolutions, orbit size), so no accepted scenario can
divide by zero, overflow or run without end (each model adds its own bounds: ``ModelSpec.check_scenario``).
Names that become paths obey ``SAFE_NAME_PATTERN`` (``check_safe_name``). The key reference is
``docs/scenarios.md``, whose range tables are generated from this module (``range_table_markdown``).
"""

from __future__ import annotations

import bisect
import hashlib
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from scenarios.criteria import (
    DEFAULT_INSTABILITY_CHANNELS,
    DEFAULT_INSTABILITY_DEG,
    METRICS,
    CriteriaSpec,
    Limit,
)
from scenarios.distribution import PROPERTIES, MaterialDistribution, read_distribution
from scenarios.frames import CONVENTION_TEXT, CONVENTIONS, DEFAULT_CONVENTION
from scenarios.hub_drive import HubDriveSpec
from scenarios.hub_torque import HubTorqueSpec
from scenarios.orbit import KeplerOrbit
from scenarios.shapes import tip_fraction_from_mode1
from scenarios.tables import (
    REQUIRED,
    Range,
    ScenarioError,
    Table,
    format_number,
    in_range,
    number,
    range_rows_markdown,
    show_value,
)

# --------------------------------------------------------------------------- names
#: Scenario and boom names (they become file names and entity paths): letters, digits, ``_ . -``, not starting
#: with a dot, 1 to 100 characters. Match with ``re.fullmatch`` (``$`` alone would admit a trailing newline).
SAFE_NAME_PATTERN = r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}$"
_SAFE_NAME_RE = re.compile(SAFE_NAME_PATTERN)


def is_safe_name(value: object) -> bool:
    """True if ``value`` is a string matching :data:`SAFE_NAME_PATTERN` (safe as one path component)."""
    return isinstance(value, str) and _SAFE_NAME_RE.fullmatch(value) is not None


def check_safe_name(value: object, key: str) -> str:
    """Return ``value`` if it is a safe name, else raise ScenarioError naming ``key``.

    Safe: 1-100 characters from letters, digits, ``_``, ``.``, ``-``, not starting with a dot, so never a path
    separator, ``..``, an absolute path, a hidden file, a NUL byte or whitespace.
    """
    if not is_safe_name(value):
        raise ScenarioError(
            f"{key}: must be 1-100 characters of letters, digits, '_', '.', '-', not starting with '.' "
            f"(pattern {SAFE_NAME_PATTERN}), got {show_value(value)}"
        )
    return value  # type: ignore[return-value]


# --------------------------------------------------------------------------- ranges
#: principal moments of the hub inertia (see hub.inertia_kgm2)
INERTIA_PRINCIPAL_RANGE_KGM2 = (1e-6, 1e15)
_INERTIA_TEXT = "[" + ", ".join(format_number(x) for x in INERTIA_PRINCIPAL_RANGE_KGM2) + "]"
_DEG = "deg"
_ANGLE_TURN = "one turn either way; larger values only repeat the attitude"

#: Every numeric key (``booms[*]`` for every boom, ``*`` for any channel); each element for list-valued keys.
#: The single source of the range table in docs/scenarios.md (tests/test_scenarios.py compares the two).
RANGES: dict[str, Range] = {
    "orbit.mu_m3ps2": Range(1.0, 1e21, "m^3/s^2", "a small asteroid (Bennu: 4.9) up to the Sun (1.33e20)"),
    "orbit.earth_radius_m": Range(100.0, 1e9, "m", "central-body radius: a 100 m asteroid up to the Sun (6.96e8 m)"),
    "orbit.perigee_altitude_m": Range(0.0, 1e12, "m", "from the surface out to ~7 AU; keeps the period finite"),
    "orbit.eccentricity": Range(
        0.0,
        0.95,
        "-",
        "closed orbits up to a highly elliptic HEO; Kepler's equation converges (checked to 0.99)",
    ),
    "orbit.true_anomaly0_deg": Range(-360.0, 360.0, _DEG, _ANGLE_TURN),
    "hub.mass_kg": Range(1e-3, 1e12, "kg", "a gram-scale chip satellite up to the 'clamped root' hubs (1e9 kg)"),
    "hub.inertia_kgm2": Range(
        -1e15,
        1e15,
        "kg m^2",
        f"per entry; principal moments in {_INERTIA_TEXT} (a 10 g body up to 1e3 x the clamp hub)",
    ),
    "hub.box_size_m": Range(1e-3, 1e3, "m", "drawing only: a millimetre to a kilometre"),
    "booms[*].attach_m": Range(-1e3, 1e3, "m", "per component: within a kilometre of the hub CM"),
    "booms[*].direction": Range(-1e6, 1e6, "-", "per component (normalised); bounded so the norm cannot overflow"),
    "booms[*].normal": Range(-1e6, 1e6, "-", "per component (orthogonalised); bounded so the norm cannot overflow"),
    "booms[*].density_kgpm": Range(1e-6, 1e4, "kg/m", "a thin tether (1e-5 kg/m) up to a 10 t/m truss"),
    "booms[*].bending_stiffness_Nm2": Range(1e-3, 1e12, "N m^2", "a fibre up to a 10 m steel truss (STEM: 1-1e4)"),
    "booms[*].bending_stiffness_v_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].bending_stiffness_w_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].axial_stiffness_N": Range(1.0, 1e12, "N", "a soft tether up to a steel truss (1 m^2 steel: 2e11)"),
    "booms[*].length_start_m": Range(1e-3, 1e4, "m", "a stowed millimetre up to 10 km booms"),
    "booms[*].length_final_m": Range(1e-3, 1e4, "m", "up to 10 km booms (the paper: 100 m)"),
    "booms[*].deploy_rate_mps": Range(
        0.0, 10.0, "m/s", "real deployers run at 0.01-1 m/s; faster deployments (or ~0 s ones) break both models"
    ),
    "booms[*].deploy_start_s": Range(0.0, 1e9, "s", "within the longest duration (about 30 years)"),
    "booms[*].deploy_profile_t_s": Range(0.0, 1e9, "s", "per entry: within the longest duration; slopes <= 10 m/s"),
    "booms[*].deploy_profile_length_m": Range(1e-3, 1e4, "m", "per entry: as length_start_m / length_final_m"),
    "booms[*].tip_v_initial_fraction": Range(-0.3, 0.3, "-", "small deflections: both models are linear in them"),
    "booms[*].tip_w_initial_fraction": Range(-0.3, 0.3, "-", "small deflections: both models are linear in them"),
    "booms[*].mode1_v_initial_fraction": Range(
        -0.15, 0.15, "-", "first-mode coordinate per length, phi_1 of unit mean square: tip 2 q L, as tip_v (+-0.3)"
    ),
    "booms[*].mode1_w_initial_fraction": Range(-0.15, 0.15, "-", "as mode1_v_initial_fraction"),
    "booms[*].distribution.material_coordinate_m": Range(
        0.0, 1e4, "m", "per station, from the material tip: 0 first, length_final_m last, non-decreasing"
    ),
    "booms[*].distribution.density_kgpm": Range(1e-6, 1e4, "kg/m", "per station: as density_kgpm"),
    "booms[*].distribution.bending_stiffness_Nm2": Range(1e-3, 1e12, "N m^2", "per station: as the boom key"),
    "booms[*].distribution.bending_stiffness_v_Nm2": Range(1e-3, 1e12, "N m^2", "per station: as the boom key"),
    "booms[*].distribution.bending_stiffness_w_Nm2": Range(1e-3, 1e12, "N m^2", "per station: as the boom key"),
    "booms[*].taper.density_tip_kgpm": Range(1e-6, 1e4, "kg/m", "at the material tip: as density_kgpm"),
    "booms[*].taper.density_root_kgpm": Range(1e-6, 1e4, "kg/m", "at the material root: as density_kgpm"),
    "booms[*].taper.bending_stiffness_tip_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].taper.bending_stiffness_root_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].taper.bending_stiffness_v_tip_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].taper.bending_stiffness_v_root_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].taper.bending_stiffness_w_tip_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].taper.bending_stiffness_w_root_Nm2": Range(1e-3, 1e12, "N m^2", "as bending_stiffness_Nm2"),
    "booms[*].tip_mass_kg": Range(
        0.0, 1e6, "kg", "none (0) up to a 1000 t end body, still 1e3 x below the 'clamped root' hubs"
    ),
    "booms[*].tip_inertia_kgm2": Range(
        0.0, 1e9, "kg m^2", "per principal moment about the tip body's CM: a point (0) up to a 1000 t, 30 m body"
    ),
    "initial.roll_deg": Range(-360.0, 360.0, _DEG, _ANGLE_TURN),
    "initial.yaw_deg": Range(-89.9, 89.9, _DEG, "the roll-yaw-pitch sequence is singular at +-90 deg"),
    "initial.pitch_deg": Range(-360.0, 360.0, _DEG, _ANGLE_TURN),
    "initial.roll_rate_radps": Range(-10.0, 10.0, "rad/s", "95 rpm, beyond any spin-stabilised spacecraft with booms"),
    "initial.yaw_rate_radps": Range(-10.0, 10.0, "rad/s", "as roll_rate_radps"),
    "initial.pitch_rate_radps": Range(-10.0, 10.0, "rad/s", "as roll_rate_radps"),
    "initial.roll_rate_thetadot": Range(-1e6, 1e6, "theta'(0)", "and the rate in rad/s within +-10 rad/s"),
    "initial.yaw_rate_thetadot": Range(-1e6, 1e6, "theta'(0)", "and the rate in rad/s within +-10 rad/s"),
    "initial.pitch_rate_thetadot": Range(-1e6, 1e6, "theta'(0)", "and the rate in rad/s within +-10 rad/s"),
    "output.duration_orbits": Range(1e-6, 100.0, "orbits", "the paper's runs are 1-3 orbits; 100 is 16 days in LEO"),
    "output.duration_s": Range(1e-3, 1e9, "s", "about 30 years, and at most 100 orbits (below)"),
    "output.step_s": Range(1e-4, 1e6, "s", "and at most the duration, at most 2e6 samples (below)"),
    "criteria.instability_angle_deg": Range(1e-3, 180.0, _DEG, "an attitude angle never exceeds 180 deg"),
    "criteria.limits.*.max_abs": Range(1e-15, 1e15, "channel unit", "positive and finite in any channel unit"),
    "criteria.limits.*.rms": Range(1e-15, 1e15, "channel unit", "positive and finite in any channel unit"),
    "criteria.limits.*.normalized": Range(1e-12, 1e3, "-", "a ratio to the channel peak; 1e3 already disables it"),
    "criteria.limits.*.peak_rel": Range(1e-12, 1e3, "-", "a relative error; 1e3 already disables it"),
    "criteria.limits.*.frequency_rel": Range(1e-12, 1e3, "-", "a relative error; 1e3 already disables it"),
    "criteria.limits.*.phase_rad": Range(1e-12, math.pi, "rad", "a phase difference is at most pi"),
    "hub_drive.axis": Range(-1e6, 1e6, "-", "per component (normalised); bounded so the norm cannot overflow"),
    "hub_drive.spinup_rate_radps": Range(-10.0, 10.0, "rad/s", "as initial.roll_rate_radps (Kane et al. 1987: 6)"),
    "hub_drive.spinup_time_s": Range(
        0.1, 1e9, "s", "and the peak acceleration 2 Omega_s / T_s within the bound below (Kane et al. 1987: 15 s)"
    ),
    "hub_drive.t_s": Range(0.0, 1e9, "s", "per entry: within the longest duration"),
    "hub_drive.angle_rad": Range(-1e5, 1e5, "rad", "per entry: 1.6e4 turns, above the revolutions bound"),
    "hub_drive.rate_radps": Range(-10.0, 10.0, "rad/s", "per entry: as initial.roll_rate_radps"),
    "hub_torque.t_s": Range(0.0, 1e9, "s", "per entry: within the longest duration"),
    "hub_torque.torque_x_Nm": Range(
        -1e9, 1e9, "N m", "per entry: a reaction wheel (mN m) up to the torque that spins a 1e9 kg m^2 hub at 1 rad/s^2"
    ),
    "hub_torque.torque_y_Nm": Range(-1e9, 1e9, "N m", "per entry: as torque_x_Nm"),
    "hub_torque.torque_z_Nm": Range(-1e9, 1e9, "N m", "per entry: as torque_x_Nm"),
}

#: bounds on what a whole scenario implies (docs/scenarios.md, "Bounds on what a scenario implies")
MAX_OUTPUT_SAMPLES = 2_000_000
MAX_DURATION_ORBITS = 100.0
MAX_RATE_RADPS = 10.0
MAX_REVOLUTIONS = 1.0e4
MIN_ORBIT_RADIUS_PER_BOOM_REACH = 1.0e3
MAX_DEPLOY_RATE_MPS = RANGES["booms[*].deploy_rate_mps"].hi
MAX_DRIVE_ACCEL_RADPS2 = 100.0
#: booms of a scenario: at least one (the suite compares boom dynamics; a bare hub is no problem of it, and the
#: Exudyn model has nothing to mesh), at most MAX_BOOMS
MIN_BOOMS = 1
MAX_BOOMS = 16

#: name, bound, what it bounds, reason; the second table of docs/scenarios.md
IMPLIED_BOUNDS: tuple[tuple[str, float, str, str], ...] = (
    ("output samples", MAX_OUTPUT_SAMPLES, "duration / output.step_s + 1",
     "2e6 rows x ~40 channels is ~0.6 GB of trajectory per model"),
    ("duration in orbits", MAX_DURATION_ORBITS, "duration / orbital period (either duration key)",
     "the built-in models take ~0.5-5 s per orbit; 100 orbits stay below ~10 min"),
    ("angular rate in rad/s", MAX_RATE_RADPS, "each initial rate, also when given in theta'(0)",
     "95 rpm, beyond any spin-stabilised spacecraft with booms"),
    ("revolutions", MAX_REVOLUTIONS, "duration x (norm of the initial rates + theta'(0) [+ int |tau| dt / smallest "
     "hub moment of a [hub_torque]]) / 2 pi",
     "each revolution costs an integrator tens to 250 steps (a spin rule of 250); 1e4 is ~2.5e6 steps"),
    ("perigee radius / boom reach", MIN_ORBIT_RADIUS_PER_BOOM_REACH, "(R + perigee altitude) / largest boom reach",
     "both models neglect orbit-attitude coupling and expand gravity in size / radius"),
    ("deployment rate", MAX_DEPLOY_RATE_MPS, "every segment of a deployment profile (m/s)",
     "as deploy_rate_mps; also refuses profiles too short to represent in time"),
    ("hub drive rate in rad/s", MAX_RATE_RADPS, "max |theta'| of [hub_drive] (a Hermite table between its entries too)",
     "as the angular rate; the drive's revolutions count in the revolutions bound"),
    ("hub drive acceleration", MAX_DRIVE_ACCEL_RADPS2, "max |theta''| of [hub_drive] (rad/s^2)",
     "10 rad/s reached in 0.1 s: beyond any hub drive; both models resolve the drive's time scale"),
    ("booms", MAX_BOOMS, f"the [[booms]] tables (at least {MIN_BOOMS})",
     "the paper's program took six booms and the library's most is 6 (six_boom_skewed_deploying); 16 leaves room "
     "for studies of cost growth; the models' cost grows with every boom (1000 booms: more than 5 min for a 60 s "
     "run); a bare hub has no boom dynamics to compare"),
)  # fmt: skip


def range_table_markdown() -> str:
    """The two range tables of docs/scenarios.md, generated from RANGES and IMPLIED_BOUNDS."""
    lines = range_rows_markdown(RANGES)
    lines += ["", "| bound | limit | on | reason |", "|---|---|---|---|"]
    for name, value, on, reason in IMPLIED_BOUNDS:
        limit = (">= " if name.startswith("perigee") else "<= ") + format_number(value)
        if name == "booms":
            limit = f"{MIN_BOOMS} to {MAX_BOOMS}"
        lines.append(f"| {name} | {limit} | {on} | {reason} |")
    return "\n".join(lines)


def _table(data: Any, path: str) -> Table:
    """A table of the scenario file, read against the schema's RANGES."""
    return Table(data, path, RANGES)


# --------------------------------------------------------------------------- sections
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


def _check_profile_rates(profile: DeploymentProfile, key: str) -> None:
    """Every segment of L(t) lasts a representable time and deploys at most MAX_DEPLOY_RATE_MPS."""
    t, L = profile.t_s, profile.length_m
    for k in range(len(t) - 1):
        dt = t[k + 1] - t[k]
        if not dt > 0.0 or (L[k + 1] - L[k]) > MAX_DEPLOY_RATE_MPS * dt * (1.0 + 1e-9):
            raise ScenarioError(
                f"{key}: deploying {L[k + 1] - L[k]:g} m in {dt:g} s (from t = {t[k]:g} s) exceeds "
                f"{MAX_DEPLOY_RATE_MPS:g} m/s or is too short to represent; both models need a finite deployment time"
            )


@dataclass(frozen=True)
class BoomSpec:
    """One cantilevered, deploying, uniform Euler-Bernoulli boom.

    Boom axes (hub components): ``e_x`` the undeformed boom axis, ``e_z`` the
    normal (out-of-plane deflection w), ``e_y = e_z x e_x`` (in-plane v).
    """

    name: str
    attach_m: tuple[float, float, float]
    direction: tuple[float, float, float]  # unit e_x
    normal: tuple[float, float, float]  # unit e_z, orthogonalised against e_x
    density_kgpm: float
    bending_stiffness_v_Nm2: float  # EI for deflection v (bending in the boom x-y plane)
    bending_stiffness_w_Nm2: float  # EI for deflection w (bending in the boom x-z plane)
    axial_stiffness_N: float
    length_start_m: float
    length_final_m: float
    profile: DeploymentProfile
    tip_v_initial_fraction: float = 0.0  # the tip deflection / L(0) (also when given as mode1_v_initial_fraction)
    tip_w_initial_fraction: float = 0.0
    rigid: bool = False
    #: the first-mode coordinate as given (None: the tip fraction was given); tip fraction = 2 q (scenarios.shapes)
    mode1_v_initial_fraction: float | None = None
    mode1_w_initial_fraction: float | None = None
    #: tip body at the outer end of the material (docs/conventions.md): its mass and its principal moments of
    #: inertia about its own CM in boom axes (x_i, y_i, z_i)
    tip_mass_kg: float = 0.0
    tip_inertia_kgm2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: properties varying along the material (scenarios/distribution.py; docs/conventions.md "Material coordinate");
    #: None: uniform. With a distribution, ``density_kgpm`` and the two bending stiffnesses above hold the
    #: material's length-averages (for estimates); the physics reads :meth:`property_at` and :meth:`material_mass_kg`.
    distribution: MaterialDistribution | None = None

    @property
    def is_uniform(self) -> bool:
        return self.distribution is None

    def property_at(self, sigma_m: Any, prop: str) -> NDArray[np.float64]:
        """Property ``prop`` (``density_kgpm``, ``bending_stiffness_v_Nm2`` or ``bending_stiffness_w_Nm2``) at the
        material coordinate ``sigma_m`` (arc length from the material tip; a point at arc length s from O_i at time
        t has sigma = L_i(t) - s)."""
        if self.distribution is not None:
            return self.distribution.at(sigma_m, prop)
        return np.full(np.shape(sigma_m), float(getattr(self, prop)))

    def material_mass_kg(self, sigma0_m: float, sigma1_m: float) -> float:
        """Exact mass of the material between two material coordinates (the deployed part at length L: 0 to L)."""
        if self.distribution is not None:
            return self.distribution.mass_kg(sigma0_m, sigma1_m)
        lo, hi = max(0.0, sigma0_m), min(self.length_final_m, sigma1_m)
        return self.density_kgpm * max(0.0, hi - lo)

    def material_moment_kgm(self, sigma0_m: float, sigma1_m: float, power: int = 1) -> float:
        """Exact ``int rho(sigma) sigma^power d sigma`` between two material coordinates."""
        if self.distribution is not None:
            return self.distribution.integral("density_kgpm", sigma0_m, sigma1_m, power)
        lo, hi = max(0.0, sigma0_m), min(self.length_final_m, sigma1_m)
        q = power + 1
        return self.density_kgpm * max(0.0, hi**q - lo**q) / q

    @property
    def has_tip_body(self) -> bool:
        """True if the boom carries a tip mass or tip inertia."""
        return self.tip_mass_kg > 0.0 or any(j > 0.0 for j in self.tip_inertia_kgm2)

    @cached_property
    def axes_B(self) -> NDArray[np.float64]:
        """Rows e_x, e_y, e_z in hub components (so ``C_iB = axes_B``); computed once per spec, read-only."""
        ex = np.array(self.direction)
        ez = np.array(self.normal)
        axes = np.vstack((ex, np.cross(ez, ex), ez))
        axes.flags.writeable = False
        return axes

    @property
    def total_length_m(self) -> float:
        """Length of the whole boom (deployed plus stowed)."""
        return self.length_final_m

    @property
    def total_mass_kg(self) -> float:
        """Boom material (deployed plus stowed) and the tip body."""
        return self.material_mass_kg(0.0, self.total_length_m) + self.tip_mass_kg

    def length_m_at(self, t_s: Any) -> Any:
        return self.profile.length_at(t_s)

    @classmethod
    def from_table(cls, t: Table) -> BoomSpec:
        name = check_safe_name(t.str("name"), t.key("name"))
        attach = t.vector("attach_m", 3, [0.0, 0.0, 0.0])
        d = np.array(t.vector("direction"))
        if np.linalg.norm(d) < 1e-12:
            raise ScenarioError(f"{t.key('direction')}: zero-length direction")
        ex = d / np.linalg.norm(d)
        n = np.array(t.vector("normal"))
        nz = n - (n @ ex) * ex
        if np.linalg.norm(nz) < 1e-9 * max(1.0, np.linalg.norm(n)):
            raise ScenarioError(f"{t.key('normal')}: zero or parallel to the boom direction")
        ez = nz / np.linalg.norm(nz)
        rho = t.opt_float("density_kgpm")
        EI = t.opt_float("bending_stiffness_Nm2")
        EIv = t.opt_float("bending_stiffness_v_Nm2")
        EIw = t.opt_float("bending_stiffness_w_Nm2")
        EIv = EIv if EIv is not None else EI
        EIw = EIw if EIw is not None else EI
        EA = t.float("axial_stiffness_N", 1.0e6)
        has_table = t.has("deploy_profile_t_s") or t.has("deploy_profile_length_m")
        if has_table:
            for k in ("deploy_rate_mps", "deploy_start_s"):
                if t.has(k):
                    raise ScenarioError(f"{t.key(k)}: give either a rate or a deploy_profile table, not both")
            times = t.float_list("deploy_profile_t_s")
            lengths = t.float_list("deploy_profile_length_m")
            if len(times) != len(lengths):
                raise ScenarioError(
                    f"{t.key('deploy_profile_length_m')}: must have as many entries as deploy_profile_t_s"
                )
            if any(b <= a for a, b in zip(times, times[1:])):
                raise ScenarioError(f"{t.key('deploy_profile_t_s')}: times must increase strictly")
            if times[0] < 0.0:
                raise ScenarioError(f"{t.key('deploy_profile_t_s')}: times must be >= 0")
            if any(b < a for a, b in zip(lengths, lengths[1:])):
                raise ScenarioError(f"{t.key('deploy_profile_length_m')}: lengths must not decrease (no retraction)")
            L0 = t.float("length_start_m", lengths[0])
            Lf = t.float("length_final_m", lengths[-1])
            if not (math.isclose(L0, lengths[0]) and math.isclose(Lf, lengths[-1])):
                raise ScenarioError(
                    f"{t.key('deploy_profile_length_m')}: first/last entries must equal length_start_m/length_final_m"
                )
            profile = DeploymentProfile(times, lengths)
            _check_profile_rates(profile, t.key("deploy_profile_t_s"))
        else:
            L0 = t.float("length_start_m")
            Lf = t.float("length_final_m", L0)
            if Lf < L0:
                raise ScenarioError(f"{t.key('length_final_m')}: {Lf} m is below length_start_m = {L0} m")
            rate = t.float("deploy_rate_mps", 0.0)
            t0 = t.float("deploy_start_s", 0.0)
            if Lf > L0 and rate <= 0.0:
                raise ScenarioError(
                    f"{t.key('deploy_rate_mps')}: must be positive when length_final_m > length_start_m"
                )
            if Lf > L0:
                profile = DeploymentProfile((t0, t0 + (Lf - L0) / rate), (L0, Lf))
                _check_profile_rates(profile, t.key("deploy_rate_mps"))
            else:
                profile = DeploymentProfile((0.0, 1.0), (L0, L0))
        v0 = t.float("tip_v_initial_fraction", 0.0)
        w0 = t.float("tip_w_initial_fraction", 0.0)
        modes: dict[str, float | None] = {}
        for d, tip in (("v", v0), ("w", w0)):
            q = t.opt_float(f"mode1_{d}_initial_fraction")
            if q is not None and q != 0.0 and tip != 0.0:
                raise ScenarioError(
                    f"{t.key(f'mode1_{d}_initial_fraction')}: give either tip_{d}_initial_fraction or "
                    f"mode1_{d}_initial_fraction, not both"
                )
            modes[d] = q
        # the mode coordinate is held as the tip fraction it implies (scenarios.shapes): both models read that
        if modes["v"]:
            v0 = tip_fraction_from_mode1(modes["v"])
        if modes["w"]:
            w0 = tip_fraction_from_mode1(modes["w"])
        rigid = t.bool("rigid", False)
        if rigid and (v0 or w0):
            raise ScenarioError(f"{t.key('rigid')}: a rigid boom cannot have an initial tip deflection")
        tip_mass, tip_inertia = _tip_body(t)
        uniform_keys = {"density_kgpm": t.key("density_kgpm")}
        for d in ("v", "w"):
            own = f"bending_stiffness_{d}_Nm2"
            uniform_keys[own] = t.key(own if t.has(own) or EI is None else "bending_stiffness_Nm2")
        uniform = {"density_kgpm": rho, "bending_stiffness_v_Nm2": EIv, "bending_stiffness_w_Nm2": EIw}
        distribution = read_distribution(t, Lf, uniform, uniform_keys)
        if distribution is None:
            if rho is None:
                raise ScenarioError(f"{t.key('density_kgpm')}: required (or a [booms.distribution] / [booms.taper])")
            if EIv is None or EIw is None:
                raise ScenarioError(
                    f"{t.key('bending_stiffness_Nm2')}: required (or both bending_stiffness_v_Nm2 and _w_Nm2)"
                )
        else:  # the uniform fields hold the material's length-averages (estimates only; models read the distribution)
            rho, EIv, EIw = (distribution.mean(p) for p in PROPERTIES)
        t.finish()
        return cls(
            name=name,
            attach_m=attach,
            direction=tuple(ex),  # type: ignore[arg-type]
            normal=tuple(ez),  # type: ignore[arg-type]
            density_kgpm=rho,
            bending_stiffness_v_Nm2=EIv,
            bending_stiffness_w_Nm2=EIw,
            axial_stiffness_N=EA,
            length_start_m=L0,
            length_final_m=Lf,
            profile=profile,
            tip_v_initial_fraction=v0,
            tip_w_initial_fraction=w0,
            rigid=rigid,
            mode1_v_initial_fraction=modes["v"],
            mode1_w_initial_fraction=modes["w"],
            tip_mass_kg=tip_mass,
            tip_inertia_kgm2=tip_inertia,
            distribution=distribution,
        )


def _tip_body(t: Table) -> tuple[float, tuple[float, float, float]]:
    """``tip_mass_kg`` and ``tip_inertia_kgm2`` (three principal moments in boom axes) of a ``[[booms]]`` table.

    The moments of a real body obey the triangle inequality (J_x + J_y >= J_z for every ordering)."""
    mass = t.float("tip_mass_kg", 0.0)
    J = t.vector("tip_inertia_kgm2", 3, [0.0, 0.0, 0.0])
    s = sorted(J)
    if s[0] + s[1] < s[2] * (1.0 - 1e-12):
        raise ScenarioError(f"{t.key('tip_inertia_kgm2')}: principal moments violate the triangle inequality {J}")
    return mass, (float(J[0]), float(J[1]), float(J[2]))


@dataclass(frozen=True)
class AttitudeSpec:
    """How the attitude angles (initial state and trajectory columns) are defined: ``scenarios.frames.CONVENTIONS``,
    ``docs/conventions.md``."""

    convention: str = DEFAULT_CONVENTION

    @property
    def description(self) -> str:
        return CONVENTION_TEXT[self.convention]

    @classmethod
    def from_table(cls, t: Table) -> AttitudeSpec:
        spec = cls(t.str("convention", DEFAULT_CONVENTION, choices=tuple(CONVENTIONS)))
        t.finish()
        return spec


_ANGLES = ("roll", "yaw", "pitch")
#: top-level keys of the problem statement's schema; any other top-level *table* is a model's options table
#: (``[NAME]``, validated by the model registered as NAME before it runs: ``docs/models.md``)
SCHEMA_KEYS = frozenset(
    {"name", "title", "source", "assumptions", "tags", "orbit", "hub", "booms", "attitude", "initial", "output",
     "criteria", "hub_drive", "hub_torque"}
)  # fmt: skip
#: top-level keys that describe neither the physical problem nor a model: left out of the problem's identity
NON_PHYSICAL_KEYS = frozenset({"criteria", "title", "assumptions", "tags"})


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
    """Common output grid ``t = 0, step, 2 step, ...`` up to the duration, which both models are asked for."""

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


def _plain_table(table: Mapping[str, Any], path: str) -> dict[str, Any]:
    """A model's options table as plain JSON-able data (its model validates the keys); a value that cannot be
    stored (a 5000-digit integer, absurd nesting) is refused naming its key."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        try:
            out[str(k)] = json.loads(json.dumps(v, default=str))
        except (ValueError, TypeError, RecursionError):
            raise ScenarioError(f"{path}.{k}: {show_value(v)} cannot be stored (too large or nested)") from None
    return out


def _check_orbit_size(orbit: OrbitSpec, booms: tuple[BoomSpec, ...]) -> None:
    """The perigee radius is at least MIN_ORBIT_RADIUS_PER_BOOM_REACH x the largest boom reach."""
    reach = max((b.length_final_m + math.sqrt(sum(a * a for a in b.attach_m)) for b in booms), default=0.0)
    radius = orbit.earth_radius_m + orbit.perigee_altitude_m
    if reach > 0.0 and radius < MIN_ORBIT_RADIUS_PER_BOOM_REACH * reach:
        raise ScenarioError(
            f"orbit.perigee_altitude_m: perigee radius {radius:g} m is below {MIN_ORBIT_RADIUS_PER_BOOM_REACH:g} x "
            f"the boom reach {reach:g} m (both models treat the spacecraft as small against its orbit)"
        )


def _check_implied_bounds(output: OutputSpec, initial: InitialSpec, thetadot0_radps: float, raw_output: Any) -> None:
    """Bounds on what the scenario as a whole implies (``IMPLIED_BOUNDS``): the revolutions simulated.
    The output-grid and duration bounds are checked in OutputSpec, the orbit size in _check_orbit_size; bounds on
    what a scenario implies for one model (its steps, its modes' cycles) are that model's (``check_scenario``)."""
    given = "duration_s" if isinstance(raw_output, Mapping) and "duration_s" in raw_output else "duration_orbits"
    duration_key = f"output.{given}"
    spin = math.hypot(initial.roll_rate_radps, initial.yaw_rate_radps, initial.pitch_rate_radps)
    revolutions = output.duration_s * (spin + thetadot0_radps) / (2.0 * math.pi)
    if revolutions > MAX_REVOLUTIONS:
        raise ScenarioError(
            f"{duration_key}: {output.duration_s:g} s at |initial rate| {spin:g} rad/s + theta'(0) "
            f"{thetadot0_radps:g} rad/s is {revolutions:.3g} revolutions, more than {MAX_REVOLUTIONS:g}"
        )


@dataclass(frozen=True)
class Scenario:
    """A complete problem statement: spacecraft, orbit, initial state, output grid and model options."""

    name: str
    title: str
    source: str
    assumptions: str
    orbit: OrbitSpec
    hub: HubSpec
    booms: tuple[BoomSpec, ...]
    initial: InitialSpec
    output: OutputSpec
    criteria: CriteriaSpec = field(default_factory=CriteriaSpec)
    tags: tuple[str, ...] = ()
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)
    attitude: AttitudeSpec = field(default_factory=AttitudeSpec)
    #: the models' options tables ([NAME] -> its keys, unvalidated here: each model validates its own)
    model_tables: Mapping[str, Mapping[str, Any]] = field(default_factory=dict, repr=False, compare=False)
    #: the prescribed hub rotation ([hub_drive], scenarios/hub_drive.py); None: the hub moves freely
    hub_drive: HubDriveSpec | None = None
    #: the commanded hub torque ([hub_torque], scenarios/hub_torque.py); None: no torque
    hub_torque: HubTorqueSpec | None = None
    #: how the scenario was made: ``{"source": library name or file path, "library": bool, "overrides": [...]}``
    #: (set by ``scenarios.load``; empty for a table given directly); part of what a stored result records
    origin: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def total_mass_kg(self) -> float:
        return self.hub.mass_kg + sum(b.total_mass_kg for b in self.booms)

    @property
    def content_hash(self) -> str:
        """sha256 of the validated raw table (overrides applied): the scenario's identity for caching."""
        blob = json.dumps(self.raw, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def _physical(self) -> dict[str, Any]:
        return {k: v for k, v in self.raw.items() if k not in NON_PHYSICAL_KEYS and k not in self.model_tables}

    @property
    def problem_hash(self) -> str:
        """sha256 of the physical problem only (model option tables and criteria left out): two runs of
        different model settings describe the same problem when these agree."""
        blob = json.dumps(self._physical(), sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def model_input_hash(self, model_table: str) -> str:
        """sha256 of what one model's result depends on: the physical problem and that model's own options
        table (``[model_table]``); criteria, texts and other models' tables are left out."""
        physical = self._physical()
        physical[model_table] = self.raw.get(model_table, {})
        blob = json.dumps(physical, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def model_table(self, name: str) -> Mapping[str, Any]:
        """The options table ``[name]`` of the scenario (empty when the file has none); its model validates it."""
        return self.model_tables.get(name, {})

    def times_s(self) -> NDArray[np.float64]:
        return self.output.times_s()

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        top = _table(data, "")
        name = check_safe_name(top.str("name"), "name")
        title = top.str("title", name)
        source = top.str("source")
        if not source.strip():
            raise ScenarioError("source: must name the paper figure or reference the scenario reproduces")
        assumptions = top.str("assumptions", "")
        raw_tags = top.get("tags", [])
        if not isinstance(raw_tags, list) or not all(isinstance(x, str) for x in raw_tags):
            raise ScenarioError("tags: expected a list of strings")
        orbit = OrbitSpec.from_table(top.table("orbit"))
        hub = HubSpec.from_table(top.table("hub", required=True))
        top.used.add("booms")
        raw_booms = data.get("booms", [])
        if not isinstance(raw_booms, list):
            raise ScenarioError(f"booms: expected an array of tables [[booms]], got {show_value(raw_booms)}")
        if not MIN_BOOMS <= len(raw_booms) <= MAX_BOOMS:
            raise ScenarioError(
                f"booms: {len(raw_booms)} [[booms]] tables; a scenario has {MIN_BOOMS} to {MAX_BOOMS} booms "
                "(docs/scenarios.md, bounds)"
            )
        booms = tuple(BoomSpec.from_table(_table(b, f"booms[{i + 1}]")) for i, b in enumerate(raw_booms))
        names = [b.name for b in booms]
        if len(set(names)) != len(names):
            raise ScenarioError(f"booms: boom names must be unique, got {names}")
        _check_orbit_size(orbit, booms)
        kepler = orbit.kepler
        thetadot0 = float(kepler.true_anomaly_rate_radps(0.0))
        attitude = AttitudeSpec.from_table(top.table("attitude"))
        initial = InitialSpec.from_table(top.table("initial"), thetadot0)
        middle = CONVENTIONS[attitude.convention][1][0]  # the sequence is singular where its middle angle is 90 deg
        limit = RANGES["initial.yaw_deg"].hi
        if abs(math.degrees(getattr(initial, f"{middle}_rad"))) > limit:
            raise ScenarioError(
                f"initial.{middle}_deg: {math.degrees(getattr(initial, f'{middle}_rad')):g} deg is beyond "
                f"+-{limit:g} deg, the singularity of the attitude convention {attitude.convention!r}"
            )
        output = OutputSpec.from_table(top.table("output"), kepler.period_s)
        hub_drive = _hub_drive(top, data, output)
        hub_torque = _hub_torque(top, data, output, initial, thetadot0, hub)
        model_tables = {}
        for key in data:
            if key in SCHEMA_KEYS:
                continue
            if not isinstance(key, str) or not isinstance(data[key], Mapping):
                continue  # refused by top.finish() below as an unknown key
            check_safe_name(key, f"[{key}]")
            model_tables[key] = _plain_table(data[key], key)
            top.used.add(key)
        try:
            criteria = parse_criteria(top.table("criteria"))
        except TypeError as exc:  # e.g. an unhashable entry in instability_channels
            raise ScenarioError(f"criteria: malformed table ({exc})") from exc
        top.finish()
        _check_implied_bounds(output, initial, thetadot0, data.get("output"))
        return cls(
            name=name,
            title=title,
            source=source,
            assumptions=assumptions,
            orbit=orbit,
            hub=hub,
            booms=booms,
            initial=initial,
            output=output,
            criteria=criteria,
            tags=tuple(raw_tags),
            raw=json.loads(json.dumps(dict(data), default=str)),
            attitude=attitude,
            model_tables=model_tables,
            hub_drive=hub_drive,
            hub_torque=hub_torque,
        )


def _hub_drive(top: Table, data: Mapping[str, Any], output: OutputSpec) -> HubDriveSpec | None:
    """The ``[hub_drive]`` table (None when absent), with its bounds: the drive prescribes the hub's rates, so no
    initial rate may be given; its rate, acceleration and revolutions are bounded (``IMPLIED_BOUNDS``)."""
    if "hub_drive" not in data:
        top.used.add("hub_drive")
        return None
    drive = HubDriveSpec.from_table(top.table("hub_drive"))
    initial = data.get("initial", {})
    given = [k for k in initial if "rate" in str(k)] if isinstance(initial, Mapping) else []
    if given:
        raise ScenarioError(
            f"initial.{given[0]}: a driven hub ([hub_drive]) has the rates of its prescribed rotation; give no "
            "initial rate"
        )
    if drive.max_abs_rate_radps() > MAX_RATE_RADPS:
        raise ScenarioError(
            f"hub_drive.rate_radps: the profile reaches {drive.max_abs_rate_radps():g} rad/s, more than "
            f"{MAX_RATE_RADPS:g} rad/s"
        )
    if drive.max_abs_accel_radps2() > MAX_DRIVE_ACCEL_RADPS2:
        key = "spinup_time_s" if drive.profile == "spinup" else "t_s"
        raise ScenarioError(
            f"hub_drive.{key}: the profile's acceleration reaches {drive.max_abs_accel_radps2():g} rad/s^2, more "
            f"than {MAX_DRIVE_ACCEL_RADPS2:g} rad/s^2"
        )
    if drive.revolutions(output.duration_s) > MAX_REVOLUTIONS:
        raise ScenarioError(
            f"output.duration_s: {output.duration_s:g} s at the hub drive's {drive.max_abs_rate_radps():g} rad/s is "
            f"{drive.revolutions(output.duration_s):.3g} revolutions, more than {MAX_REVOLUTIONS:g}"
        )
    return drive


def _hub_torque(
    top: Table, data: Mapping[str, Any], output: OutputSpec, initial: InitialSpec, thetadot0: float, hub: HubSpec
) -> HubTorqueSpec | None:
    """The ``[hub_torque]`` table (None when absent). Refused with ``[hub_drive]`` (a prescribed rotation takes any
    torque through its drive). The rate the command can add, ``int |tau| dt / J_min`` with J_min the hub's smallest
    principal moment (a bound: the booms only add inertia), counts in the revolutions bound (``IMPLIED_BOUNDS``)."""
    if "hub_torque" not in data:
        top.used.add("hub_torque")
        return None
    if "hub_drive" in data:
        raise ScenarioError(
            "hub_torque: a driven hub ([hub_drive]) has its rotation prescribed, the drive takes any torque; give "
            "either [hub_drive] or [hub_torque], not both"
        )
    spec = HubTorqueSpec.from_table(top.table("hub_torque"))
    j_min = float(np.linalg.eigvalsh(np.asarray(hub.inertia, dtype=float))[0])
    added = spec.abs_integral_bound_Nms() / j_min
    spin = math.hypot(initial.roll_rate_radps, initial.yaw_rate_radps, initial.pitch_rate_radps)
    revolutions = output.duration_s * (spin + thetadot0 + added) / (2.0 * math.pi)
    if revolutions > MAX_REVOLUTIONS:
        raise ScenarioError(
            f"hub_torque.t_s: the command can add up to {added:.4g} rad/s (int |tau| dt / smallest hub moment); over "
            f"{output.duration_s:g} s that is up to {revolutions:.3g} revolutions, more than {MAX_REVOLUTIONS:g}"
        )
    return spec


def parse_criteria(t: Table) -> CriteriaSpec:
    """The ``[criteria]`` table of a scenario (``scenarios/criteria.py``)."""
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
        sub = _table(limits_table.data[channel], limits_table.key(channel))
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
