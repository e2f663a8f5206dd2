"""The Exudyn model's time-step rule, the one source for the cable path, the beam3d path and the scenario bound.

The first clamped-free bending frequency of a boom of length L is omega_1 = 1.8751^2 sqrt(EI / rho) / L^2, so the
step must shrink like L^2 while booms are short, and a spinning hub needs its revolution resolved (the
generalized-alpha phase error is second order in omega h). The rule (docs/exudyn-model.md, "Time stepping"):

    h = min(step_s, max(min_step_s, 2 pi / (steps_per_revolution |omega|)),
            max(min_step_s, T1(L_i) / steps_per_bending_period) for every flexible boom i)

then rounded down to divide the output step as output_step / m with m of the form k 2^j, k in 4..7, so that output
times are step points and the step changes rarely (each change starts a new solver segment). :func:`check_scenario`
bounds the steps the rule may take over a run.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from exudyn_model.material import period_properties
from exudyn_model.options import MAX_STEPS, ExudynOptions, options_of
from scenarios.schema import BoomSpec, Scenario
from scenarios.shapes import BETA1
from scenarios.tables import ScenarioError


def first_bending_period_s(EI: float, rho: float, L: float) -> float:
    """The first clamped-free bending period of a uniform boom of length L."""
    return 2.0 * math.pi * L**2 / (BETA1**2 * math.sqrt(EI / rho))


def nice_ceil(m: int) -> int:
    """Smallest n >= m of the form k 2^j with k in 4..7 (so step changes are few and at most 25 %)."""
    if m <= 4:
        return max(m, 1)
    j = 0
    while True:
        for k in (4, 5, 6, 7):
            if k << j >= m:
                return k << j
        j += 1


def bounded_step_s(
    options: ExudynOptions, spin_radps: float, periods_s: Iterable[float], steps_per_period: float
) -> float:
    """The rule's step before its rounding to the output grid: ``step_s``, the spin rule at ``spin_radps`` and the
    bending rule at each first bending period of ``periods_s``, each floored at ``min_step_s``."""
    h = options.step_s
    if spin_radps > 0.0:
        h = min(h, max(options.min_step_s, 2.0 * math.pi / (options.steps_per_revolution * spin_radps)))
    for T1 in periods_s:
        h = min(h, max(options.min_step_s, T1 / steps_per_period))
    return h


def on_output_grid(h: float, output_step_s: float) -> float:
    """The largest step <= h of the form output_step / m, m = k 2^j with k in 4..7 (:func:`nice_ceil`)."""
    return output_step_s / nice_ceil(int(math.ceil(output_step_s / h - 1e-9)))


@dataclass(frozen=True)
class StepRule:
    """The cable path's rule for one run: the step of the output interval starting at t, with L_i(t) the deployed
    lengths (they only grow, so the rule is conservative over the interval) and ``spin_radps`` the run's rate
    estimate (the initial inertial rate, a drive's largest rate, plus what a commanded torque can add)."""

    options: ExudynOptions
    booms: tuple[BoomSpec, ...]
    #: per flexible boom (scenario index): EI and rho of its shortest period (``material.period_properties``)
    period_properties: dict[int, tuple[float, float]]
    spin_radps: float
    output_step_s: float

    @classmethod
    def of(
        cls, scenario: Scenario, options: ExudynOptions, bending_stiffness: dict[int, float], spin_radps: float
    ) -> StepRule:
        props = {i: period_properties(scenario.booms[i], EI) for i, EI in bending_stiffness.items()}
        return cls(options, scenario.booms, props, spin_radps, scenario.output.step_s)

    def interval_step_s(self, t_s: float) -> float:
        """The step of the output interval starting at ``t_s``; it divides the output step exactly."""
        periods = (
            first_bending_period_s(EI, rho, float(self.booms[i].length_m_at(t_s)))
            for i, (EI, rho) in self.period_properties.items()
        )
        h = bounded_step_s(self.options, self.spin_radps, periods, self.options.steps_per_bending_period)
        return on_output_grid(h, self.output_step_s)


def beam3d_step_s(scenario: Scenario, options: ExudynOptions, spin_radps: float) -> float:
    """The beam3d path's fixed step: the rule with ``beam3d_steps_per_bending_period`` and each boom's stiffer
    plane (the shorter period) at its fixed length. Newton of that element diverged in the first step at the cable's
    80 steps per period (measured, docs/exudyn-model.md "Anisotropic bending"), hence its own, finer count."""
    periods = (
        first_bending_period_s(
            max(b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2), b.density_kgpm, b.length_start_m
        )
        for b in scenario.booms
        if not b.rigid
    )
    h = bounded_step_s(options, spin_radps, periods, options.beam3d_steps_per_bending_period)
    return on_output_grid(h, scenario.output.step_s)


def smallest_step_s(scenario: Scenario, options: ExudynOptions) -> float:
    """The smallest step the rule can choose for this scenario: its spin rule at |omega(0)| <= |initial rate| +
    theta'(0) (a driven hub: its largest rate), and its bending rule at each flexible boom's start length (the
    shortest; lengths only grow) with the stiffer plane, the largest EI and the smallest density along the material
    (the shortest period), each floored at ``min_step_s``."""
    ini = scenario.initial
    thetadot0 = float(scenario.orbit.kepler.true_anomaly_rate_radps(0.0))
    spin = math.hypot(ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps) + thetadot0
    if scenario.hub_drive is not None:  # a driven hub spins at the drive's rates (exudyn_model/drive.py)
        spin = max(spin, scenario.hub_drive.max_abs_rate_radps())

    def period(b: BoomSpec) -> float:
        EI, rho = period_properties(b, max(b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2))
        return first_bending_period_s(EI, rho, b.length_start_m)

    per_period = (
        options.beam3d_steps_per_bending_period if options.element == "beam3d" else options.steps_per_bending_period
    )
    return bounded_step_s(options, spin, (period(b) for b in scenario.booms if not b.rigid), per_period)


def check_scenario(scenario: Scenario, options: ExudynOptions | None = None) -> None:
    """Refuse a scenario for which the step rule may take more than MAX_STEPS steps (ScenarioError naming
    ``exudyn.min_step_s``, the key that bounds it). ``options``: the scenario's parsed options (None: parsed here)."""
    h = smallest_step_s(scenario, options_of(scenario) if options is None else options)
    duration = scenario.output.duration_s
    steps = duration / h
    if steps > MAX_STEPS:
        raise ScenarioError(
            f"exudyn.min_step_s: the Exudyn step rule may go down to {h:g} s, {steps:.3g} steps over "
            f"{duration:g} s, more than {MAX_STEPS:g} (raise min_step_s or shorten the output duration)"
        )
