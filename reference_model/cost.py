"""What a run will cost the reference model, before it runs: the bound that refuses a scenario it cannot resolve in
reasonable time (:func:`check_scenario`) and the rough wall-time estimate that orders parallel runs
(:func:`estimate_cost_s`), both from the cycles of the highest modelled bending mode (``method.bending_cycles``).

Both take the parsed options when the caller holds them, and parse the scenario's ``[reference]`` table otherwise.
"""

from __future__ import annotations

from collections.abc import Mapping

from reference_model.method import bending_cycles
from reference_model.options import MAX_BENDING_CYCLES, ReferenceOptions, options_of
from reference_model.quasi_static import refuse_quasi_static
from scenarios.schema import Scenario
from scenarios.tables import ScenarioError

#: the cost estimate's constants (seconds, the 2-core machine; fitted to the paper suite's runs, within a factor
#: ~3 except where the excited vibration is far below what the cycles suggest): a fixed part and the seconds per
#: cycle of the highest mode and modal coordinate
COST_FIXED_S = 0.3
COST_PER_CYCLE_COORDINATE_S = 5.0e-5


def estimate_cost_s(scenario: Scenario, options: ReferenceOptions | None = None) -> float:
    """Rough wall time of a run (``RunHints.cost_estimate_s``, scheduling only): the right-hand-side calls follow
    the highest mode's cycles (docs/reference-model.md 5.3) and each call's cost the number of modal coordinates."""
    opts = options if options is not None else options_of(scenario)
    T = scenario.output.duration_s
    n_q = sum(0 if b.rigid else 2 * opts.modes_per_direction for b in scenario.booms)
    cycles = sum(bending_cycles(b, opts.modes_per_direction, T) for b in scenario.booms)
    return COST_FIXED_S + COST_PER_CYCLE_COORDINATE_S * cycles * n_q


def check_scenario(scenario: Scenario, options: ReferenceOptions | None = None) -> None:
    """Refuse a scenario whose highest modelled mode oscillates more than MAX_BENDING_CYCLES times over the run
    (ScenarioError naming the boom's stiffness key and what to change)."""
    opts = options if options is not None else options_of(scenario)
    if opts.quasi_static_booms:  # the modes are not integrated, so their cycles do not bound the run (doc 5.4)
        refuse_quasi_static(scenario, opts)
        return
    raw_booms = scenario.raw.get("booms", [])
    duration = scenario.output.duration_s
    for i, b in enumerate(scenario.booms):
        cycles = bending_cycles(b, opts.modes_per_direction, duration)
        if cycles > MAX_BENDING_CYCLES:
            given = raw_booms[i] if i < len(raw_booms) and isinstance(raw_booms[i], Mapping) else {}
            plane = "v" if b.bending_stiffness_v_Nm2 >= b.bending_stiffness_w_Nm2 else "w"
            # name the key the stiffer plane's value came from (a per-plane key overrides the common one)
            which = f"bending_stiffness_{plane}_Nm2" if f"bending_stiffness_{plane}_Nm2" in given else (
                "bending_stiffness_Nm2")  # fmt: skip
            raise ScenarioError(
                f"booms[{i + 1}].{which}: mode {opts.modes_per_direction} of this boom oscillates {cycles:.3g} times "
                f"over {duration:g} s, more than the reference model's {MAX_BENDING_CYCLES:g} (a stiffer, shorter or "
                "lighter boom, more modes or a longer duration than it can resolve; rigid = true treats it as "
                "rigid, fewer reference.modes_per_direction lowers it)"
            )
