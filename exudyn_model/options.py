"""Options of the Exudyn model: the ``[exudyn]`` table of a scenario, validated by the model itself.

Every numeric option has a documented closed range (``OPTION_RANGES``; the table in ``docs/exudyn-model.md``,
"Options", is generated from it) and an invalid value raises ``ScenarioError`` (a ``ValueError``) naming the key
(``exudyn.step_s: ...``). ``MAX_STEPS`` is the bound ``step_rule.check_scenario`` puts on the steps the model's step
rule may take over a run, so that no accepted scenario runs without end.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from scenarios.schema import Scenario
from scenarios.tables import Range, ScenarioError, Table, range_rows_markdown

#: the model's name: its options table [exudyn], its registration (SPEC.name), the model of its trajectories
TABLE = "exudyn"

#: every numeric option; the single source of the options table in docs/exudyn-model.md (tested)
OPTION_RANGES: dict[str, Range] = {
    "exudyn.elements_per_boom": Range(
        1, 128, "-", "converged at 8 (docs/exudyn-model.md); 128 is 16x that at a few thousand unknowns", integer=True
    ),
    "exudyn.step_s": Range(1e-5, 100.0, "s", "largest step: 100 s resolves gravity-gradient libration (~0.6 orbit)"),
    "exudyn.min_step_s": Range(1e-6, 100.0, "s", "and at most step_s; the Exudyn step count is bounded below"),
    "exudyn.steps_per_bending_period": Range(1.0, 1e4, "-", "one step per period (quasi-static) up to far-converged"),
    "exudyn.steps_per_revolution": Range(1.0, 1e5, "-", "one step per revolution up to far-converged"),
    "exudyn.spectral_radius": Range(0.0, 1.0, "-", "generalized-alpha rho_inf is defined on [0, 1]"),
    "exudyn.axial_stiffness_N": Range(1.0, 1e12, "N", "as booms[*].axial_stiffness_N"),
    "exudyn.newton_relative_tolerance": Range(1e-16, 1e-2, "-", "double precision (1e-16) up to a loose 1 %"),
    "exudyn.newton_absolute_tolerance": Range(1e-16, 1.0, "-", "double precision up to a loose 1 (residual units)"),
    "exudyn.newton_contractivity": Range(
        1e-3, 1.0, "-", "1e-3: a Jacobian whenever an iteration gains less than 1000x; 1: only at the iteration limit"
    ),
    "exudyn.beam3d_shear_stiffness_N": Range(1.0, 1e12, "N", "as booms[*].axial_stiffness_N"),
    "exudyn.beam3d_torsional_stiffness_Nm2": Range(1e-3, 1e12, "N m^2", "as booms[*].bending_stiffness_Nm2"),
    "exudyn.beam3d_radius_of_gyration_m": Range(
        1e-4, 1.0, "m", "rotary inertia rho r^2 of a 0.1 mm wire up to a 1 m truss; must be > 0 (mass matrix)"
    ),
    "exudyn.beam3d_steps_per_bending_period": Range(1.0, 1e5, "-", "as steps_per_bending_period"),
}
LINEAR_SOLVERS = ("EigenSparse", "EXUdense")
#: the boom element: the ANCF cable (isotropic EI, deployment) or the 3D geometrically exact beam (EI_v != EI_w,
#: fixed-length booms only; exudyn_model/beam3d.py)
ELEMENTS = ("cable", "beam3d")

#: the largest number of steps the step rule may imply over a run
MAX_STEPS = 2.0e7
STEPS_REASON = (
    "Exudyn takes ~1e3 steps/s (README); the estimate is a worst case (deploying paper case: 1.4e6, 9754 taken)"
)


@dataclass(frozen=True)
class ExudynOptions:
    """Settings of the Exudyn ANCF model (``docs/exudyn-model.md``).

    ``elements_per_boom``: elements of a fully deployed boom (converged: docs/exudyn-model.md); ``step_s``: largest
    time step (the solver uses output_step / m <= this); ``min_step_s``: lower bound of the deployment-phase step
    rule; ``steps_per_bending_period``: deployment-phase rule h <= T1(L) / this; ``steps_per_revolution``: spin rule
    h <= 2 pi / (this |omega_BN(0)|); ``spectral_radius``: generalized-alpha numerical damping (rho_inf);
    ``axial_stiffness_N``: EA used for every flexible boom (None: the boom's own EA); ``newton_*_tolerance``: the
    Newton iteration's; ``modified_newton``: one Jacobian per step, reused by that step's iterations (Exudyn's
    ``useModifiedNewton`` with ``modifiedNewtonJacUpdatePerStep``; false: full Newton, a Jacobian per iteration; at
    the default 1e-8 N it is faster and more accurate than full Newton at 1e-7: docs/performance.md, "Modified
    Newton at a tighter tolerance"); ``newton_contractivity``: the modified Newton iteration takes a new Jacobian
    when an iteration reduces the residual by less than this factor (Exudyn's ``modifiedNewtonContractivity``, its
    default 0.5 kept: the cable's iterations alternate ~0.07 and ~0.57 and take 1.3 Jacobians per step; 0.7 takes
    one and is 1.16x faster on the fixed orbit, but moves the results within Newton's tolerance (a claims-table
    cell in its third digit), so it is an option, not the default: docs/performance.md, "Issue 24, part 2");
    ``linear_solver``: Exudyn LinearSolverType (EigenSparse or EXUdense);
    ``lobatto_axial_integration``: ANCF useReducedOrderIntegration = 2 (else 0, full Gauss);
    ``momentum_projection``: after each element split, give the whole model the rigid velocity change that restores
    its momentum and angular momentum (``momentum.restore_momentum``; a rate jump's reaction is the hub's,
    ``momentum.hub_takes_momentum``); false leaves the split's jump in place, so that conservation across splits is
    measured, not imposed (docs/exudyn-model.md, "What the momentum projection hides"). Either way the jumps are
    recorded (``model_settings.momentum_events``). ``element``: ``"cable"`` (ObjectANCFCable) or ``"beam3d"``
    (ObjectBeamGeometricallyExact: anisotropic bending, fixed-length booms, gravity off; exudyn_model/beam3d.py),
    with its section's ``beam3d_shear_stiffness_N`` (GA; None: the EA used), ``beam3d_torsional_stiffness_Nm2``
    (GJ; None: the larger EI), ``beam3d_radius_of_gyration_m`` (rotary inertia rho r^2 per bending axis) and
    ``beam3d_steps_per_bending_period`` (its step rule; Newton fails at the cable's 80: docs/exudyn-model.md).
    """

    elements_per_boom: int = 8
    step_s: float = 4.0
    min_step_s: float = 0.01
    steps_per_bending_period: float = 80.0
    steps_per_revolution: float = 250.0
    spectral_radius: float = 0.6
    axial_stiffness_N: float | None = 1.0e5
    newton_relative_tolerance: float = 1e-10
    newton_absolute_tolerance: float = 1e-8
    modified_newton: bool = True
    newton_contractivity: float = 0.5
    linear_solver: str = "EigenSparse"
    lobatto_axial_integration: bool = True
    momentum_projection: bool = True
    element: str = "cable"
    beam3d_shear_stiffness_N: float | None = None
    beam3d_torsional_stiffness_Nm2: float | None = None
    beam3d_radius_of_gyration_m: float = 0.1
    beam3d_steps_per_bending_period: float = 640.0


def parse_options(table: Mapping[str, Any]) -> ExudynOptions:
    """The scenario's ``[exudyn]`` table as :class:`ExudynOptions`; ScenarioError naming the key otherwise."""
    t = Table(table, TABLE, OPTION_RANGES)
    d = ExudynOptions()
    ea = t.opt_float("axial_stiffness_N") if t.has("axial_stiffness_N") else d.axial_stiffness_N
    if t.has("boom_axial_stiffness") and t.bool("boom_axial_stiffness"):
        ea = None
    t.used.add("boom_axial_stiffness")
    opts = ExudynOptions(
        elements_per_boom=t.int("elements_per_boom", d.elements_per_boom),
        step_s=t.float("step_s", d.step_s),
        min_step_s=t.float("min_step_s", d.min_step_s),
        steps_per_bending_period=t.float("steps_per_bending_period", d.steps_per_bending_period),
        steps_per_revolution=t.float("steps_per_revolution", d.steps_per_revolution),
        spectral_radius=t.float("spectral_radius", d.spectral_radius),
        axial_stiffness_N=ea,
        newton_relative_tolerance=t.float("newton_relative_tolerance", d.newton_relative_tolerance),
        newton_absolute_tolerance=t.float("newton_absolute_tolerance", d.newton_absolute_tolerance),
        modified_newton=t.bool("modified_newton", d.modified_newton),
        newton_contractivity=t.float("newton_contractivity", d.newton_contractivity),
        linear_solver=t.str("linear_solver", d.linear_solver, choices=LINEAR_SOLVERS),
        lobatto_axial_integration=t.bool("lobatto_axial_integration", d.lobatto_axial_integration),
        momentum_projection=t.bool("momentum_projection", d.momentum_projection),
        element=t.str("element", d.element, choices=ELEMENTS),
        beam3d_shear_stiffness_N=t.opt_float("beam3d_shear_stiffness_N"),
        beam3d_torsional_stiffness_Nm2=t.opt_float("beam3d_torsional_stiffness_Nm2"),
        beam3d_radius_of_gyration_m=t.float("beam3d_radius_of_gyration_m", d.beam3d_radius_of_gyration_m),
        beam3d_steps_per_bending_period=t.float("beam3d_steps_per_bending_period", d.beam3d_steps_per_bending_period),
    )
    if opts.min_step_s > opts.step_s:
        raise ScenarioError(f"{t.key('min_step_s')}: {opts.min_step_s} s exceeds step_s = {opts.step_s} s")
    t.finish()
    return opts


def options_of(scenario: Scenario) -> ExudynOptions:
    """The Exudyn model's options of ``scenario``: for the entry points called without parsed options (the public
    ``simulate``, ``check_scenario``, ``estimate_cost_s``, the refinements); everything below them receives the
    parsed options."""
    return parse_options(scenario.model_table(TABLE))


def options_markdown() -> str:
    """The options tables of docs/exudyn-model.md: the numeric ranges, and the bound on the scenario."""
    lines = range_rows_markdown(OPTION_RANGES)
    lines += [
        "",
        "| bound | limit | on | reason |",
        "|---|---|---|---|",
        f"| Exudyn steps | <= {MAX_STEPS:g} | duration / the smallest step exudyn.* allows (worst case) | "
        f"{STEPS_REASON} |",
    ]
    return "\n".join(lines)
