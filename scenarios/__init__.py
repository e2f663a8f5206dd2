"""The problem statement both models read: scenarios, orbit, frames, trajectory schema.

Nothing in here computes dynamics; see ``docs/conventions.md``.
"""

from scenarios.library import apply_overrides, library_paths, list_library, load, parse_override
from scenarios.schema import BoomSpec, DeploymentProfile, Scenario, ScenarioError

__all__ = [
    "BoomSpec",
    "DeploymentProfile",
    "Scenario",
    "ScenarioError",
    "apply_overrides",
    "library_paths",
    "list_library",
    "load",
    "parse_override",
]
