"""The documented range of every numeric key of a scenario (:data:`RANGES`), the bounds on what a scenario implies
as a whole (:data:`IMPLIED_BOUNDS`) and their Markdown, the range tables of ``docs/scenarios.md``
(:func:`range_table_markdown`; ``tests/scenarios/test_scenarios.py`` holds the page equal to it)."""

from __future__ import annotations

import math
from typing import Any

from scenarios.tables import Range, Table, format_number, range_rows_markdown

#: principal moments of the hub inertia (see hub.inertia_kgm2)
INERTIA_PRINCIPAL_RANGE_KGM2 = (1e-6, 1e15)
_INERTIA_TEXT = "[" + ", ".join(format_number(x) for x in INERTIA_PRINCIPAL_RANGE_KGM2) + "]"
_DEG = "deg"
_ANGLE_TURN = "one turn either way; larger values only repeat the attitude"

#: Every numeric key (``booms[*]`` for every boom, ``*`` for any channel); each element for list-valued keys.
#: The single source of the range table in docs/scenarios.md (tests/scenarios/test_scenarios.py compares the two).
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
        0.0, 10.0, "m/s", "real deployers run at 0.01-1 m/s; faster deployments (or ~0 s ones) break the models"
    ),
    "booms[*].deploy_start_s": Range(0.0, 1e9, "s", "within the longest duration (about 30 years)"),
    "booms[*].deploy_profile_t_s": Range(0.0, 1e9, "s", "per entry: within the longest duration; slopes <= 10 m/s"),
    "booms[*].deploy_profile_length_m": Range(1e-3, 1e4, "m", "per entry: as length_start_m / length_final_m"),
    "booms[*].tip_v_initial_fraction": Range(-0.3, 0.3, "-", "small deflections: linear bending holds"),
    "booms[*].tip_w_initial_fraction": Range(-0.3, 0.3, "-", "small deflections: linear bending holds"),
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
    "criteria.large_excursion_angle_deg": Range(1e-3, 180.0, _DEG, "an attitude angle never exceeds 180 deg"),
    "criteria.instability_angle_deg": Range(
        1e-3, 180.0, _DEG, "the deprecated name of large_excursion_angle_deg, the same range"
    ),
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
     "the models neglect orbit-attitude coupling and expand gravity in size / radius"),
    ("deployment rate", MAX_DEPLOY_RATE_MPS, "every segment of a deployment profile (m/s)",
     "as deploy_rate_mps; also refuses profiles too short to represent in time"),
    ("hub drive rate in rad/s", MAX_RATE_RADPS, "max |theta'| of [hub_drive] (a Hermite table between its entries too)",
     "as the angular rate; the drive's revolutions count in the revolutions bound"),
    ("hub drive acceleration", MAX_DRIVE_ACCEL_RADPS2, "max |theta''| of [hub_drive] (rad/s^2)",
     "10 rad/s reached in 0.1 s: beyond any hub drive; a model must resolve the drive's time scale"),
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


def schema_table(data: Any, path: str) -> Table:
    """A table of the scenario file, read against the schema's RANGES."""
    return Table(data, path, RANGES)
