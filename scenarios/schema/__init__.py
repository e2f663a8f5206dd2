"""Scenario schema: frozen, validated dataclasses built from a TOML table.

Every key carries its unit in its name (``_m``, ``_kg``, ``_s``, ``_deg``,
``_radps``, ...); angles given in degrees in the file are stored in radians.
Validation errors name the offending key as a dotted path (``booms[2].direction``).
Every numeric key has a documented finite range (``RANGES``) and the scenario as a whole obeys the bounds in
``IMPLIED_BOUNDS`` (output samples, duration, rates, revolutions, orbit size), so no accepted scenario can
divide by zero, overflow or run without end (each model adds its own bounds: ``ModelSpec.check_scenario``).
Names that become paths obey ``SAFE_NAME_PATTERN`` (``check_safe_name``). The key reference is
``docs/scenarios.md``, whose range tables are generated from this package (``range_table_markdown``).

One module per job, every public name re-exported here:

* ``names``: the names that become paths (``SAFE_NAME_PATTERN``, ``check_safe_name``, ``is_safe_name``);
* ``ranges``: ``RANGES``, ``IMPLIED_BOUNDS`` and their Markdown (``range_table_markdown``);
* ``profile``: the deployed length L(t) (``DeploymentProfile``);
* ``boom``: one boom and its ``[[booms]]`` parser (``BoomSpec``);
* ``sections``: ``[orbit]``, ``[hub]``, ``[attitude]``, ``[initial]``, ``[output]`` (``OrbitSpec``, ``HubSpec``,
  ``AttitudeSpec``, ``InitialSpec``, ``OutputSpec``);
* ``scenario``: the whole problem (``Scenario``, ``Scenario.from_dict``) and the checks across sections.

The ``[criteria]`` table is parsed in ``scenarios/criteria.py`` (``parse_criteria``).
"""

from scenarios.criteria import METRICS, CriteriaSpec, Limit, parse_criteria
from scenarios.schema.boom import BoomSpec
from scenarios.schema.names import SAFE_NAME_PATTERN, check_safe_name, is_safe_name
from scenarios.schema.profile import DeploymentProfile
from scenarios.schema.ranges import (
    IMPLIED_BOUNDS,
    INERTIA_PRINCIPAL_RANGE_KGM2,
    MAX_BOOMS,
    MAX_DEPLOY_RATE_MPS,
    MAX_DRIVE_ACCEL_RADPS2,
    MAX_DURATION_ORBITS,
    MAX_OUTPUT_SAMPLES,
    MAX_RATE_RADPS,
    MAX_REVOLUTIONS,
    MIN_BOOMS,
    MIN_ORBIT_RADIUS_PER_BOOM_REACH,
    RANGES,
    range_table_markdown,
)
from scenarios.schema.scenario import NON_PHYSICAL_KEYS, SCHEMA_KEYS, Scenario
from scenarios.schema.sections import AttitudeSpec, HubSpec, InitialSpec, OrbitSpec, OutputSpec
from scenarios.tables import ScenarioError

__all__ = [
    "IMPLIED_BOUNDS",
    "INERTIA_PRINCIPAL_RANGE_KGM2",
    "MAX_BOOMS",
    "MAX_DEPLOY_RATE_MPS",
    "MAX_DRIVE_ACCEL_RADPS2",
    "MAX_DURATION_ORBITS",
    "MAX_OUTPUT_SAMPLES",
    "MAX_RATE_RADPS",
    "MAX_REVOLUTIONS",
    "METRICS",
    "MIN_BOOMS",
    "MIN_ORBIT_RADIUS_PER_BOOM_REACH",
    "NON_PHYSICAL_KEYS",
    "RANGES",
    "SAFE_NAME_PATTERN",
    "SCHEMA_KEYS",
    "AttitudeSpec",
    "BoomSpec",
    "CriteriaSpec",
    "DeploymentProfile",
    "HubSpec",
    "InitialSpec",
    "Limit",
    "OrbitSpec",
    "OutputSpec",
    "Scenario",
    "ScenarioError",
    "check_safe_name",
    "is_safe_name",
    "parse_criteria",
    "range_table_markdown",
]
