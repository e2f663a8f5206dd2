"""Options of the reference model: the ``[reference]`` table of a scenario, validated by the model itself.

Every numeric option has a documented closed range (``OPTION_RANGES``) and an invalid value raises ``ScenarioError``
(a ``ValueError``) naming the key (``reference.rtol: ...``). The documented limit on a whole scenario, the bending
cycles of the highest modelled mode (``MAX_BENDING_CYCLES``, checked by ``reference_model.cost.check_scenario``), is
stated here beside the ranges, and both tables in ``docs/reference-model.md``, "Options", are generated from them
(:func:`options_markdown`). A run parses the table once (:func:`parse_options`) and hands the options on.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from scenarios.schema import Scenario
from scenarios.tables import Range, Table, range_rows_markdown

TABLE = "reference"
_ATOL = "absolute error per state component: below 1e-20 is beneath any state's round-off, above 1e-2 is no reference"

#: every numeric option; the single source of the options table in docs/reference-model.md (tested)
OPTION_RANGES: dict[str, Range] = {
    "reference.modes_per_direction": Range(1, 8, "-", "the shape-function tables hold 8 modes", integer=True),
    "reference.rtol": Range(1e-13, 1e-2, "-", "scipy raises rtol below 100 eps (2.2e-14); above 1e-2 no reference"),
    "reference.atol_attitude": Range(1e-20, 1e-2, "-", _ATOL),
    "reference.atol_rate_radps": Range(1e-20, 1e-2, "rad/s", _ATOL),
    "reference.atol_deflection_m": Range(1e-20, 1e-2, "m", _ATOL),
    "reference.atol_deflection_rate_mps": Range(1e-20, 1e-2, "m/s", _ATOL),
    "reference.quadrature_points": Range(
        4, 128, "-", "Gauss points per boom: 128 is exact to degree 255 (the model uses >= 4 n + 8 <= 40)", integer=True
    ),
}
#: "auto": radau5 for stiff booms, dopri5 for a spinning hub, radau5 with 4 modes, else LSODA (docs/reference-model.md
#: 5.3, ``method.resolve_method``)
METHODS = ("auto", "radau5", "dopri5", "LSODA", "Radau", "BDF", "DOP853", "RK45")
SHAPE_FUNCTIONS = ("eigen", "polynomial")
#: how a uniform boom's modal integrals are taken (docs/reference-model.md 4a): "tables", constant tables computed once
#: per basis and combined with the state in each right-hand side, or "quadrature", the Gauss sums over the boom's
#: points (the oracle of the tables; booms with properties along the material always take their points, 10.2)
MODAL_INTEGRALS = ("tables", "quadrature")
#: every option with a set of values: its choices (the first the default) and what they select; the single source of
#: the choices table in docs/reference-model.md (tested)
OPTION_CHOICES: dict[str, tuple[tuple[str, ...], str]] = {
    "reference.method": (METHODS, "the integrator (5.3): `auto` by the rule of 5.3, the compiled ones, or scipy's"),
    "reference.shape_functions": (SHAPE_FUNCTIONS, "the admissible functions (3): eigenfunctions or xi^(k+1)"),
    "reference.modal_integrals": (
        MODAL_INTEGRALS,
        "a uniform boom's modal integrals (4a): constant tables, or the Gauss sums over its points (the tables' "
        "oracle); a boom with properties along its material takes its points either way (10.2)",
    ),
}

#: the bound on a scenario: the reference model resolves its highest mode, so the cycles of that mode bound its cost
MAX_BENDING_CYCLES = 2.0e5
BENDING_CYCLES_REASON = (
    "the reference model resolves its highest mode, ~2 ms per cycle (analytic_spin_deploy_stiff: 3.3e4 cycles in "
    "69 s), so 2e5 is ~7 min; EI = 1e9 on 5 m booms (3e6 cycles in 20 s) hung it"
)


@dataclass(frozen=True)
class ReferenceOptions:
    """Settings of the assumed-mode reference model (defaults as in the paper; ``docs/reference-model.md``).

    ``foreshortening``: axial foreshortening (centrifugal and gravity-gradient stiffening); ``cm_shift``: the system
    CM moves with deployment and deflection; ``offsets``: the booms' attachment points off the hub CM (false: booms
    attached at the hub CM); ``rtol`` and the ``atol_*``: the integrator's error control per state component
    (quaternion components, hub angular velocity, modal amplitudes, modal rates); ``method``: the integrator
    (``auto``, the compiled ``radau5`` or ``dopri5``, or a scipy one); ``quadrature_points``: Gauss points per boom
    for the modal integrals; ``shape_functions``: cantilever eigenfunctions (``eigen``) or ``polynomial`` (xi^2,
    xi^3, ...); ``modal_integrals``: a uniform boom's modal integrals from constant tables (``tables``) or by the
    Gauss sums over its points (``quadrature``, doc 4a); ``quasi_static_booms``: the booms' modal coordinates are not
    integrated but slaved to the static balance of their elastic rows at the current rigid state (doc 5.4, a
    reduction for booms far stiffer than every forcing, off by default; ``reference_model.quasi_static``).
    """

    # in the order of a trajectory's ``model_settings`` (reference_model.outputs.settings)
    modes_per_direction: int = 2
    shape_functions: str = "eigen"
    foreshortening: bool = True
    cm_shift: bool = True
    offsets: bool = True
    rtol: float = 1e-8
    atol_attitude: float = 1e-10
    atol_rate_radps: float = 1e-13
    atol_deflection_m: float = 1e-7
    atol_deflection_rate_mps: float = 1e-7
    method: str = "auto"
    quadrature_points: int = 16
    modal_integrals: str = "tables"
    quasi_static_booms: bool = False


def parse_options(table: Mapping[str, Any]) -> ReferenceOptions:
    """The scenario's ``[reference]`` table as :class:`ReferenceOptions`; ScenarioError naming the key otherwise."""
    t = Table(table, TABLE, OPTION_RANGES)
    d = ReferenceOptions()
    opts = ReferenceOptions(
        modes_per_direction=t.int("modes_per_direction", d.modes_per_direction),
        foreshortening=t.bool("foreshortening", d.foreshortening),
        cm_shift=t.bool("cm_shift", d.cm_shift),
        offsets=t.bool("offsets", d.offsets),
        rtol=t.float("rtol", d.rtol),
        atol_attitude=t.float("atol_attitude", d.atol_attitude),
        atol_rate_radps=t.float("atol_rate_radps", d.atol_rate_radps),
        atol_deflection_m=t.float("atol_deflection_m", d.atol_deflection_m),
        atol_deflection_rate_mps=t.float("atol_deflection_rate_mps", d.atol_deflection_rate_mps),
        method=t.str("method", d.method, choices=METHODS),
        quadrature_points=t.int("quadrature_points", d.quadrature_points),
        shape_functions=t.str("shape_functions", d.shape_functions, choices=SHAPE_FUNCTIONS),
        modal_integrals=t.str("modal_integrals", d.modal_integrals, choices=MODAL_INTEGRALS),
        quasi_static_booms=t.bool("quasi_static_booms", d.quasi_static_booms),
    )
    t.finish()
    return opts


def options_of(scenario: Scenario) -> ReferenceOptions:
    """The reference model's options of ``scenario``: the one parse of its table for the public entry points that
    are handed a scenario without its options (``simulate``, ``check_scenario``, ``estimate_cost_s``,
    ``switches``)."""
    return parse_options(scenario.model_table(TABLE))


def options_markdown() -> str:
    """The options tables of docs/reference-model.md: the numeric ranges, and the bound on the scenario."""
    lines = range_rows_markdown(OPTION_RANGES)
    lines += ["", "| key | choices (default first) | what it selects |", "|---|---|---|"]
    for key, (choices, meaning) in OPTION_CHOICES.items():
        lines.append(f"| `{key}` | {', '.join(f'`{c}`' for c in choices)} | {meaning} |")
    lines += [
        "",
        "| bound | limit | on | reason |",
        "|---|---|---|---|",
        f"| bending cycles | <= {MAX_BENDING_CYCLES:g} | integral of omega_n(L(t)) dt / 2 pi, n = "
        f"reference.modes_per_direction, per flexible boom | {BENDING_CYCLES_REASON} |",
    ]
    return "\n".join(lines)
