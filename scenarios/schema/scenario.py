"""The whole problem statement (:class:`Scenario`): its identity hashes, :meth:`Scenario.from_dict` and the checks
that need more than one section (the orbit's size against the booms, the revolutions simulated, ``[hub_drive]`` and
``[hub_torque]`` against the rest)."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from scenarios.criteria import CriteriaSpec, parse_criteria
from scenarios.frames import CONVENTIONS
from scenarios.hub_drive import HubDriveSpec
from scenarios.hub_torque import HubTorqueSpec
from scenarios.schema.boom import BoomSpec
from scenarios.schema.names import check_safe_name
from scenarios.schema.ranges import (
    MAX_BOOMS,
    MAX_DRIVE_ACCEL_RADPS2,
    MAX_RATE_RADPS,
    MAX_REVOLUTIONS,
    MIN_BOOMS,
    MIN_ORBIT_RADIUS_PER_BOOM_REACH,
    RANGES,
    schema_table,
)
from scenarios.schema.sections import AttitudeSpec, HubSpec, InitialSpec, OrbitSpec, OutputSpec
from scenarios.tables import ScenarioError, Table, show_value

#: top-level keys of the problem statement's schema; any other top-level *table* is a model's options table
#: (``[NAME]``, validated by the model registered as NAME before it runs: ``docs/models.md``)
SCHEMA_KEYS = frozenset(
    {"name", "title", "source", "assumptions", "tags", "orbit", "hub", "booms", "attitude", "initial", "output",
     "criteria", "hub_drive", "hub_torque"}
)  # fmt: skip
#: top-level keys that describe neither the physical problem nor a model: left out of the problem's identity
NON_PHYSICAL_KEYS = frozenset({"criteria", "title", "assumptions", "tags"})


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
            f"the boom reach {reach:g} m (every model treats the spacecraft as small against its orbit)"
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

    def initial_C_BN(self) -> NDArray[np.float64]:
        """The hub attitude relative to the inertial frame at t = 0, ``C_BN(0) = C_BO(0) C_ON(0)``, from
        ``[initial]`` in the ``[attitude]`` convention (``InitialSpec.C_BN``); a driven hub starts there too."""
        return self.initial.C_BN(self.orbit, self.attitude)

    def initial_omega_BN_B(self) -> NDArray[np.float64]:
        """The hub's inertial angular velocity at t = 0, hub axes: a free hub's from ``[initial]``'s angle rates and
        theta'(0) (``InitialSpec.omega_BN_B``), a driven hub's that of its drive, ``theta'(0) a``
        (docs/conventions.md, "A driven hub")."""
        if self.hub_drive is not None:
            return self.hub_drive.angle_rate_accel(0.0)[1] * self.hub_drive.axis_B
        return self.initial.omega_BN_B(self.orbit, self.attitude)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        top = schema_table(data, "")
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
        booms = tuple(BoomSpec.from_table(schema_table(b, f"booms[{i + 1}]")) for i, b in enumerate(raw_booms))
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
        except TypeError as exc:  # e.g. an unhashable entry in large_excursion_channels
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
