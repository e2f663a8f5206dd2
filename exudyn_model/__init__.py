"""Exudyn model of the deploying-boom spacecraft: ANCF cable booms on a rigid hub (docs/exudyn-model.md).

Independent of ``reference_model``: it reads only the problem statement in ``scenarios``. Exudyn itself is
imported inside the runs (heavy optional dependency).

``SPEC`` is the model's registration (``scenarios.model_interface.ModelSpec``, entry-point group ``xval.models``
under the name ``exudyn``); its options table ``[exudyn]`` is the model's own (``exudyn_model/options.py``).
:func:`simulate` is the public entry point; the option-taking hooks (:func:`simulate`, :func:`check_scenario`,
:func:`estimate_cost_s`, :func:`capabilities`, ``refinements``, ``switches``) take the parsed options, parsing the
scenario's table only when given none.
"""

from __future__ import annotations

import pandas as pd

from exudyn_model import beam3d, cable
from exudyn_model.failures import ExudynModelError
from exudyn_model.options import TABLE, ExudynOptions, options_of, parse_options
from exudyn_model.outputs import COLUMN_PREFIX
from exudyn_model.plan import ExudynPlan, estimate_cost_s
from exudyn_model.refinements import refinements, switches
from exudyn_model.step_rule import check_scenario
from scenarios.model_interface import CAPABILITIES, ModelSpec, RunHints, StudyHooks, package_version
from scenarios.schema import Scenario

__all__ = [
    "SPEC",
    "ExudynModelError",
    "ExudynOptions",
    "capabilities",
    "check_element",
    "check_scenario",
    "estimate_cost_s",
    "parse_options",
    "simulate",
]

#: what the cable path represents. Exudyn's ObjectANCFCable has one isotropic bending stiffness: EI_v != EI_w is
#: refused (ExudynModelError) and the cable node's slope carries no twist, so a flexible boom's tip body must be
#: axisymmetric (refused otherwise); a rigid boom's tip body is part of the hub body with its whole inertia C J C^T,
#: so J_y != J_z is declared there (tests/cross_model/test_capability_scenarios.py against the closed form)
CABLE_CAPABILITIES = frozenset(CAPABILITIES) - {"anisotropic_bending", "asymmetric_tip_inertia_on_flexible_booms"}
#: what the beam3d path represents (exudyn.element = "beam3d", ObjectBeamGeometricallyExact, exudyn_model/beam3d.py):
#: EI_v != EI_w on fixed-length uniform booms with gravity off, no tip bodies, no hub drive or torque (docs/exudyn-
#: model.md, "Anisotropic bending"; beam3d.unsupported refuses the rest, naming the key)
BEAM3D_CAPABILITIES = (
    CABLE_CAPABILITIES
    - {
        "deployment",
        "gravity_gradient_on_booms",
        "driven_hub",
        "commanded_hub_torque",
        "tip_masses",
        "asymmetric_tip_inertia",
        "varying_properties",
    }
) | {"anisotropic_bending"}


def capabilities(options: ExudynOptions) -> frozenset[str]:
    """The capabilities the model represents with ``options``: the cable's, or with ``element = "beam3d"`` the
    geometrically exact beam's, which adds ``anisotropic_bending``."""
    return BEAM3D_CAPABILITIES if options.element == "beam3d" else CABLE_CAPABILITIES


def check_element(scenario: Scenario, options: ExudynOptions | None = None) -> None:
    """The model's own bounds on a whole scenario (``ModelSpec.check_scenario``): the cable's step count
    (``step_rule.check_scenario``); for the beam3d element, what it cannot run although no capability says so (gravity
    on rigid booms: the element has no gravity loads), refused with ``ValueError`` naming the key. A scenario that
    needs a capability the element lacks is left to be reported not applicable."""
    opts = options_of(scenario) if options is None else options
    if opts.element != "beam3d":
        check_scenario(scenario, opts)
        return
    from scenarios.model_interface import required_capabilities

    why = beam3d.unsupported(scenario) if required_capabilities(scenario) <= BEAM3D_CAPABILITIES else None
    if why is not None:
        raise ValueError(why)


def simulate(scenario: Scenario, options: ExudynOptions | None = None, *, progress: bool = False) -> pd.DataFrame:
    """Run the Exudyn model of ``scenario`` and return its trajectory (schema of scenarios.trajectory), with the
    element ``options.element`` selects: the ANCF cable (``exudyn_model/cable.py``) or the geometrically exact beam
    (``exudyn_model/beam3d.py``).

    ``options``: the scenario's parsed ``[exudyn]`` table (None: parsed here, once). ``progress``: a progress bar
    over simulated time. A failure raises :class:`ExudynModelError` with ``t_s`` and ``partial`` (docs/trajectory.md,
    "Model failures"); a KeyboardInterrupt or SystemExit, also one raised while Exudyn is solving, propagates
    unchanged.
    """
    opts = options_of(scenario) if options is None else options
    if opts.element == "beam3d":
        return beam3d.run(scenario, opts, progress=progress)
    return cable.run(ExudynPlan.of(scenario, opts), progress=progress)


SPEC = ModelSpec(
    name=TABLE,
    version=package_version(),
    description="Exudyn ANCF cable booms (Euler-Bernoulli, no torsion) on a rigid hub, generalized-alpha; "
    "geometrically exact 3D beams with exudyn.element = 'beam3d'",
    parse_options=parse_options,
    simulate=simulate,
    capabilities=capabilities,
    column_prefix=COLUMN_PREFIX,
    check_scenario=check_element,
    hints=RunHints(cost_estimate_s=estimate_cost_s, source_packages=("exudyn_model", "scenarios")),
    studies=StudyHooks(refinements=refinements, switches=switches),
)
