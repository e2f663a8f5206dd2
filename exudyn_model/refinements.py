"""The Exudyn model's convergence parameters for ``xval converge``: elements per boom (half, default, double)
and the largest time step (double, default, half), each refined with the other at its finest; and its physics
switches for ``xval paper --switches``."""

from __future__ import annotations

from exudyn_model.options import ExudynOptions, options_of
from scenarios.model_interface import Refinement
from scenarios.schema import Scenario


def refinements(scenario: Scenario, options: ExudynOptions | None = None) -> list[Refinement]:
    """The two studies around the scenario's options (``options``: parsed already; None: parsed here)."""
    ex = options_of(scenario) if options is None else options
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


def switches(scenario: Scenario, options: ExudynOptions | None = None) -> dict[str, tuple[str, ...]]:
    """Twice the scenario's elements per boom (the model has no CM-shift or foreshortening switch: both are
    inherent in its exact kinematics). ``options``: parsed already (None: parsed here)."""
    ex = options_of(scenario) if options is None else options
    return {"refined": (f"exudyn.elements_per_boom={2 * ex.elements_per_boom}",)}
