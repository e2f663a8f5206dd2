"""Hand-derived assumed-mode model of a spacecraft with deploying flexible booms.

Derivation: ``docs/reference-model.md``. Conventions: ``docs/conventions.md``.

``SPEC`` is the model's registration (``scenarios.model_interface.ModelSpec``, entry-point group ``xval.models``
under the name ``reference``); its options table ``[reference]`` is the model's own (``reference_model/options.py``).
"""

from reference_model.options import ReferenceOptions, check_scenario, estimate_cost_s, parse_options
from reference_model.refinements import refinements, switches
from reference_model.simulate import ReferenceModelError, simulate
from scenarios.model_interface import CAPABILITIES, ModelSpec, RunHints, StudyHooks, package_version

__all__ = ["SPEC", "ReferenceModelError", "ReferenceOptions", "parse_options", "simulate"]


def _simulate(scenario, options=None, *, progress=False):
    # until the reference model takes its parsed options (issue 22, the reference model's part)
    return simulate(scenario, progress=progress)


SPEC = ModelSpec(
    name="reference",
    version=package_version(),
    description="assumed modes (cantilever eigenfunctions of s/L(t)), Kane's equations, numba; LSODA or Radau IIA",
    parse_options=parse_options,
    simulate=_simulate,
    # a flexible boom's tip body turns with the tip slope, which carries J_y = J_z only; a rigid boom's is fixed to
    # the hub and carries J_y != J_z exactly (docs/reference-model.md, sections 9.3-9.4); properties along the
    # material: section 10
    capabilities=frozenset(CAPABILITIES) - {"asymmetric_tip_inertia_on_flexible_booms"},
    column_prefix="ref_",
    check_scenario=lambda scenario, options: check_scenario(scenario),
    hints=RunHints(
        cost_estimate_s=lambda scenario, options: estimate_cost_s(scenario),
        source_packages=("reference_model", "scenarios"),
    ),  # fmt: skip
    studies=StudyHooks(
        refinements=lambda scenario, options: refinements(scenario),
        switches=lambda scenario, options: switches(scenario),
    ),  # fmt: skip
)
