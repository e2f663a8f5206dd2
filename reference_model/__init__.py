"""Hand-derived assumed-mode model of a spacecraft with deploying flexible booms.

Derivation: ``docs/reference-model.md``. Conventions: ``docs/conventions.md``.

``SPEC`` is the model's registration (``scenarios.model_interface.ModelSpec``, entry-point group ``xval.models``
under the name ``reference``); its options table ``[reference]`` is the model's own (``reference_model/options.py``).
"""

from reference_model.options import ReferenceOptions, check_scenario, estimate_cost_s, parse_options
from reference_model.refinements import refinements, switches
from reference_model.simulate import ReferenceModelError, simulate
from scenarios.model_interface import CAPABILITIES, ModelSpec, package_version

__all__ = ["SPEC", "ReferenceModelError", "ReferenceOptions", "parse_options", "simulate"]


SPEC = ModelSpec(
    name="reference",
    version=package_version(),
    description="assumed modes (cantilever eigenfunctions of s/L(t)), Kane's equations, numba; LSODA or Radau IIA",
    simulate=simulate,
    # a flexible boom's tip body turns with the tip slope, which carries J_y = J_z only; a rigid boom's is fixed to
    # the hub and carries J_y != J_z exactly (docs/reference-model.md, sections 9.3-9.4); properties along the
    # material: section 10
    capabilities=frozenset(CAPABILITIES) - {"asymmetric_tip_inertia_on_flexible_booms"},
    column_prefix="ref_",
    source_packages=("reference_model", "scenarios"),
    refinements=refinements,
    parse_options=parse_options,
    check_scenario=check_scenario,
    switches=switches,
    cost_estimate_s=estimate_cost_s,
)
