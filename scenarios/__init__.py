"""The problem statement both models read: scenarios, orbit, frames, trajectory schema.

Nothing in here computes dynamics; see ``docs/conventions.md``.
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
