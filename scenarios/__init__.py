"""The problem statement every model reads; it names no model.

The scenario schema (``scenarios.schema``: frozen, validated dataclasses) and the TOML library it loads
(``scenarios.library``, ``scenarios/library/``, the suites of ``scenarios.suites``), the acceptance criteria
(``scenarios.criteria``), the Kepler orbit (``scenarios.orbit``), the frames and attitude conventions
(``scenarios.frames``), the initial attitude and rates every model starts from (``Scenario.initial_C_BN``,
``Scenario.initial_omega_BN_B``), the trajectory schema (``scenarios.trajectory``, with ``row_columns``) and the model
interface (``scenarios.model_interface``, with ``package_version``). Each model's ``[NAME]`` options table is the
model's own and is not read here. Nothing in here computes dynamics; see ``docs/conventions.md``.
"""

from scenarios.library import (
    apply_overrides,
    library_paths,
    list_library,
    load,
    load_library,
    parse_override,
    read_toml,
)
from scenarios.schema import (
    RANGES,
    SAFE_NAME_PATTERN,
    BoomSpec,
    DeploymentProfile,
    Scenario,
    ScenarioError,
    check_safe_name,
    is_safe_name,
)

__all__ = [
    "RANGES",
    "SAFE_NAME_PATTERN",
    "BoomSpec",
    "DeploymentProfile",
    "Scenario",
    "ScenarioError",
    "apply_overrides",
    "check_safe_name",
    "is_safe_name",
    "library_paths",
    "list_library",
    "load",
    "load_library",
    "parse_override",
    "read_toml",
]
