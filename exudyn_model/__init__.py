"""Exudyn model of the deploying-boom spacecraft: ANCF cable booms on a rigid hub (docs/exudyn-model.md).

Independent of ``reference_model``: it reads only the problem statement in ``scenarios``. Exudyn itself is
imported inside :func:`simulate` (heavy optional dependency).

``SPEC`` is the model's registration (``scenarios.model_interface.ModelSpec``, entry-point group ``xval.models``
under the name ``exudyn``); its options table ``[exudyn]`` is the model's own (``exudyn_model/options.py``).
"""

from exudyn_model.dispatch import simulate
from exudyn_model.options import ExudynOptions, check_scenario, parse_options
from exudyn_model.refinements import refinements, switches
from exudyn_model.simulate import ExudynModelError, estimate_cost_s
from scenarios.model_interface import CAPABILITIES, ModelSpec, package_version

__all__ = ["SPEC", "ExudynModelError", "ExudynOptions", "parse_options", "simulate"]


SPEC = ModelSpec(
    name="exudyn",
    version=package_version(),
    description="Exudyn ANCF cable booms (Euler-Bernoulli, no torsion) on a rigid hub, generalized-alpha",
    simulate=simulate,
    # Exudyn's ObjectANCFCable has one isotropic bending stiffness: EI_v != EI_w is refused (ExudynModelError)
    # and the cable node's slope carries no twist, so a flexible boom's tip body must be axisymmetric (refused
    # otherwise); a rigid boom's tip body is part of the hub body with its whole inertia C J C^T, so J_y != J_z is
    # declared there (tests/test_capability_scenarios.py against the closed form).
    # exudyn.element = "beam3d" (ObjectBeamGeometricallyExact, exudyn_model/beam3d.py) takes EI_v != EI_w for
    # fixed-length booms with gravity off only, so anisotropic_bending stays undeclared (capabilities are static;
    # docs/exudyn-model.md, "Anisotropic bending")
    capabilities=frozenset(CAPABILITIES) - {"anisotropic_bending", "asymmetric_tip_inertia_on_flexible_booms"},
    column_prefix="exu_",
    source_packages=("exudyn_model", "scenarios"),
    refinements=refinements,
    parse_options=parse_options,
    check_scenario=check_scenario,
    switches=switches,
    cost_estimate_s=estimate_cost_s,
)
