"""The reference model's convergence parameter for ``xval converge``: modes per direction (1 to 4)."""

from __future__ import annotations

from scenarios.model_interface import Refinement
from scenarios.schema import Scenario


def refinements(scenario: Scenario) -> list[Refinement]:
    return [Refinement("reference modes", float(n), (f"reference.modes_per_direction={n}",)) for n in (1, 2, 3, 4)]
