"""The Exudyn model's convergence parameters for ``xval converge``: elements per boom (half, default, double)
and the largest time step (double, default, half), each refined with the other at its finest."""

from __future__ import annotations

from scenarios.model_interface import Refinement
from scenarios.schema import Scenario


def refinements(scenario: Scenario) -> list[Refinement]:
    ex = scenario.exudyn
    e_fine, h_fine = 2 * ex.elements_per_boom, ex.step_s / 2
    points = [
        Refinement("exudyn elements", float(e), (f"exudyn.elements_per_boom={e}", f"exudyn.step_s={h_fine}"))
        for e in sorted({max(1, ex.elements_per_boom // 2), ex.elements_per_boom, e_fine})
    ]
    points += [
        Refinement("exudyn time step", 1.0 / h, (f"exudyn.elements_per_boom={e_fine}", f"exudyn.step_s={h}"))
        for h in (2 * ex.step_s, ex.step_s, h_fine)
    ]
    return points
