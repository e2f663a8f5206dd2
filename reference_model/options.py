"""Options of the reference model: the ``[reference]`` table of a scenario, validated by the model itself.

Every numeric option has a documented closed range (``OPTION_RANGES``; the table in ``docs/reference-model.md``,
"Options", is generated from it) and an invalid value raises ``ScenarioError`` (a ``ValueError``) naming the key
(``reference.rtol: ...``). :func:`check_scenario` bounds what a whole scenario implies for this model (the bending
cycles of its highest modelled mode), so that no accepted scenario runs without end.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

from scenarios.schema import BoomSpec, Scenario
from scenarios.shapes import CANTILEVER_BETAS
from scenarios.tables import Range, ScenarioError, Table, range_rows_markdown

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
#: 5.3, ``simulate.resolve_method``)
METHODS = ("auto", "radau5", "dopri5", "LSODA", "Radau", "BDF", "DOP853", "RK45")
SHAPE_FUNCTIONS = ("eigen", "polynomial")

#: the reference model resolves its highest mode, so the cycles of that mode bound its cost
MAX_BENDING_CYCLES = 2.0e5
BENDING_CYCLES_REASON = (
    "the reference model resolves its highest mode, ~2 ms per cycle (analytic_spin_deploy_stiff: 3.3e4 cycles in "
    "69 s), so 2e5 is ~7 min; EI = 1e9 on 5 m booms (3e6 cycles in 20 s) hung it"
)


@dataclass(frozen=True)
class ReferenceOptions:
    """Settings of the assumed-mode reference model (defaults as in the paper; ``docs/reference-model.md``).

    ``foreshortening``: axial foreshortening (centrifugal and gravity-gradient stiffening); ``cm_shift``: the system
    CM moves with deployment and deflection; ``offsets``: attachment offsets sigma_i (false: booms attached at the
    hub CM); ``rtol`` and the ``atol_*``: the integrator's error control per state component (quaternion components,
    hub angular velocity, modal amplitudes, modal rates); ``method``: the integrator (``auto``, the compiled
    ``radau5`` or ``dopri5``, or a scipy one); ``quadrature_points``: Gauss points per boom for the modal integrals;
    ``shape_functions``: cantilever eigenfunctions (``eigen``) or ``polynomial`` (xi^2, xi^3, ...).
    """

    modes_per_direction: int = 2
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
    shape_functions: str = "eigen"

    def settings(self) -> dict[str, Any]:
        """The options as the plain dict written to ``df.attrs["model_settings"]``."""
        return asdict(self)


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
    )
    t.finish()
    return opts


def options_of(scenario: Scenario) -> ReferenceOptions:
    """The reference model's options of ``scenario``."""
    return parse_options(scenario.model_table(TABLE))


def wave_constant(boom: BoomSpec) -> float:
    """``sqrt(EI / rho)`` (m^2/s) for the frequency estimates ``omega_n = (beta_n / L)^2 sqrt(EI / rho)``: the stiffer
    plane of a uniform boom; with properties along the material (docs/reference-model.md, section 10) the largest
    EI over the smallest density anywhere on the material, so that no estimate falls below the boom's frequencies
    (min-max principle: the Rayleigh quotient int EI v''^2 / int rho v^2 is at most max EI / min rho times the
    uniform beam's for every v, and so is each eigenvalue)."""
    d = boom.distribution
    if d is None:
        return math.sqrt(max(boom.bending_stiffness_v_Nm2, boom.bending_stiffness_w_Nm2) / boom.density_kgpm)
    return math.sqrt(max(*d.bending_stiffness_v_Nm2, *d.bending_stiffness_w_Nm2) / min(d.density_kgpm))


def bending_cycles(boom: BoomSpec, modes: int, duration_s: float) -> float:
    """Oscillation cycles of the boom's highest modelled bending mode over the run: the integral of
    omega_n(L(t)) = beta_n^2 sqrt(EI / rho) / L(t)^2 (stiffer plane; :func:`wave_constant`, conservative for
    properties along the material), exact for the piecewise-linear L(t) (the integral of dt / L^2 over a linear
    segment is dt / (L_a L_b)); 0 for a rigid boom."""
    if boom.rigid:
        return 0.0
    c = CANTILEVER_BETAS[min(modes, len(CANTILEVER_BETAS)) - 1] ** 2 * wave_constant(boom)
    t, L = boom.profile.t_s, boom.profile.length_m
    T = duration_s
    integral = min(T, t[0]) / L[0] ** 2 + max(0.0, T - t[-1]) / L[-1] ** 2
    for k in range(len(t) - 1):
        a, b = t[k], min(T, t[k + 1])
        if b <= a:
            break
        La, Lb = L[k], L[k] + (L[k + 1] - L[k]) * (b - a) / (t[k + 1] - a)
        integral += (b - a) / (La * Lb)
    return c * integral / (2.0 * math.pi)


#: the cost estimate's constants (seconds, the 2-core machine; fitted to the paper suite's runs, within a factor
#: ~3 except where the excited vibration is far below what the cycles suggest): a fixed part and the seconds per
#: cycle of the highest mode and modal coordinate
COST_FIXED_S = 0.3
COST_PER_CYCLE_COORDINATE_S = 5.0e-5


def estimate_cost_s(scenario: Scenario) -> float:
    """Rough wall time of a run (``ModelSpec.cost_estimate_s``, scheduling only): the right-hand-side calls follow
    the highest mode's cycles (:func:`bending_cycles`, docs/reference-model.md 5.3) and each call's cost the number
    of modal coordinates."""
    opts = options_of(scenario)
    T = scenario.output.duration_s
    n_q = sum(0 if b.rigid else 2 * opts.modes_per_direction for b in scenario.booms)
    cycles = sum(bending_cycles(b, opts.modes_per_direction, T) for b in scenario.booms)
    return COST_FIXED_S + COST_PER_CYCLE_COORDINATE_S * cycles * n_q


def check_scenario(scenario: Scenario) -> None:
    """Refuse a scenario whose highest modelled mode oscillates more than MAX_BENDING_CYCLES times over the run
    (ScenarioError naming the boom's stiffness key and what to change)."""
    opts = options_of(scenario)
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


def options_markdown() -> str:
    """The options tables of docs/reference-model.md: the numeric ranges, and the bound on the scenario."""
    lines = range_rows_markdown(OPTION_RANGES)
    lines += [
        "",
        "| bound | limit | on | reason |",
        "|---|---|---|---|",
        f"| bending cycles | <= {MAX_BENDING_CYCLES:g} | integral of omega_n(L(t)) dt / 2 pi, n = "
        f"reference.modes_per_direction, per flexible boom | {BENDING_CYCLES_REASON} |",
    ]
    return "\n".join(lines)
