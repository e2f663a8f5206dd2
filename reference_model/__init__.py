"""Hand-derived assumed-mode model of a spacecraft with deploying flexible booms.

Derivation: ``docs/reference-model.md`` (its section "The code" maps the modules). Conventions:
``docs/conventions.md``.

``simulate(scenario)`` returns the scenario's trajectory; ``SPEC`` is the model's registration
(``scenarios.model_interface.ModelSpec``, entry-point group ``xval.models`` under the name ``reference``); its options
table ``[reference]`` is the model's own (``reference_model/options.py``).
"""

from __future__ import annotations

import pandas as pd

from reference_model import run
from reference_model.cost import check_scenario, estimate_cost_s
from reference_model.failures import ReferenceModelError, refuse_unmodelled
from reference_model.options import ReferenceOptions, options_of, parse_options
from reference_model.outputs import EXTRA_PREFIX
from reference_model.refinements import refinements, switches
from scenarios.model_interface import CAPABILITIES, ModelSpec, RunHints, StudyHooks, interrupt_cause, package_version
from scenarios.schema import Scenario

__all__ = [
    "SPEC",
    "ReferenceModelError",
    "ReferenceOptions",
    "check_scenario",
    "estimate_cost_s",
    "options_of",
    "parse_options",
    "simulate",
]


def simulate(scenario: Scenario, options: ReferenceOptions | None = None, *, progress: bool = False) -> pd.DataFrame:
    """Run the reference model on the scenario's output grid and return a schema trajectory (a pandas DataFrame,
    docs/trajectory.md).

    ``options``: the scenario's parsed ``[reference]`` table (:func:`parse_options`); None parses it here, once.
    ``progress``: show a progress bar over simulated time (tqdm, removed when done). A failure raises
    :class:`ReferenceModelError` with ``t_s`` and ``partial`` (docs/trajectory.md, "Model failures"); a
    KeyboardInterrupt or SystemExit propagates unchanged, also one that compiled code reported as another exception.
    """
    try:
        refuse_unmodelled(scenario)
        return run.trajectory(scenario, options if options is not None else options_of(scenario), progress)
    except Exception as exc:
        interrupt = interrupt_cause(exc)
        if interrupt is not None:  # an interrupt that a compiled callee reported as another exception
            raise interrupt from None
        raise


SPEC = ModelSpec(
    name="reference",
    version=package_version(),
    description="assumed modes (cantilever eigenfunctions of s/L(t)), Kane's equations, numba; Radau IIA, "
    "Dormand-Prince or LSODA",
    parse_options=parse_options,
    simulate=simulate,
    # a flexible boom's tip body turns with the tip slope, which carries J_y = J_z only; a rigid boom's is fixed to
    # the hub and carries J_y != J_z exactly (docs/reference-model.md, sections 9.3-9.4); properties along the
    # material: section 10
    capabilities=frozenset(CAPABILITIES) - {"asymmetric_tip_inertia_on_flexible_booms"},
    column_prefix=EXTRA_PREFIX,
    check_scenario=check_scenario,
    hints=RunHints(cost_estimate_s=estimate_cost_s, source_packages=("reference_model", "scenarios")),
    studies=StudyHooks(refinements=refinements, switches=switches),
)
