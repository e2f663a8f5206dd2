"""Which integrator a run uses (``[reference] method``, ``auto`` resolved) and the bending-frequency estimates the
choice and the scenario bound read (docs/reference-model.md, section 5.3).

The estimates use one integral, :func:`bending_radians`, of the cantilever frequency of the highest modelled mode
at the deployed length, ``omega_n(L) = (beta_n / L)^2 sqrt(EI / rho)``, over the run: :func:`stiffness_ratio` (the
radians it turns, the largest boom's) for the ``auto`` rule, :func:`bending_cycles` (its cycles per boom) for the
bound and the cost estimate (``reference_model.cost``).
"""

from __future__ import annotations

import math

import numpy as np

from reference_model.initial import initial_omega_B
from reference_model.options import ReferenceOptions
from scenarios.schema import BoomSpec, Scenario
from scenarios.shapes import CANTILEVER_BETAS

#: ``auto`` (docs/reference-model.md, section 5.3, measured over the library on the 2-core machine): radau5 when the
#: stiffness ratio (radians turned by the stiffest modelled bending mode over the run) exceeds this (stiff booms)
AUTO_STIFFNESS_RATIO = 1.0e5
#: ... else dopri5 when the hub spins: its initial inertial rate is this many orbital rates theta'(0) or more (the
#: spinning deployments: 0.05-0.1 rad/s, > 100 theta'; the gravity-gradient cases stay at 2 theta' or below). The
#: deployment then excites the bending above the tolerances and every accurate step resolves it: dopri5 was 1.7-2.9x
#: faster than the better of radau5 and LSODA on all 7 such library scenarios
AUTO_SPIN_RATE_THETADOT = 10.0
#: ... else radau5 when the modelled frequency spread (beta_n / beta_1)^2 reaches this: 6.3 with 2 modes per
#: direction, 17.5 with 3, 34.4 with 4 (the gravity-gradient cases with 4 modes: radau5 steps over their quiet high
#: modes, 2.3-4.3x faster than LSODA and 1.3-8.6x faster than dopri5). No library scenario has 3 modes; 20 puts them
#: with the 2-mode cases. Otherwise (and for all-rigid scenarios) LSODA.
AUTO_FREQUENCY_SPREAD = 20.0
#: what ``auto`` takes for a driven hub (``[hub_drive]``): its few modal coordinates are not the stiff free-hub case
#: the rule above exists for, and the compiled integrators take the free hub's state only
AUTO_DRIVEN_HUB = "LSODA"
#: what ``auto`` takes with ``quasi_static_booms = true`` (doc 5.4): only the rigid state ``[q, omega]`` is
#: integrated, 7 smooth components that are not stiff
QUASI_STATIC_METHOD = "DOP853"


def highest_beta(options: ReferenceOptions) -> float:
    """beta_n L of the highest modelled clamped-free mode (n = ``modes_per_direction``, at most the table's 8)."""
    return CANTILEVER_BETAS[options.modes_per_direction - 1]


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


def bending_radians(boom: BoomSpec, beta: float, duration_s: float) -> float:
    """Radians turned over ``[0, duration_s]`` by the boom's cantilever mode of root ``beta`` (beta_n L),
    ``int omega_n(L(t)) dt`` with ``omega_n(L) = beta^2 sqrt(EI / rho) / L^2`` (stiffer plane; :func:`wave_constant`,
    conservative for properties along the material), exact for the piecewise-linear L(t): the integral of dt / L^2
    over a linear segment is dt / (L_a L_b); 0 for a rigid boom. The one estimate the ``auto`` rule, the bound and
    the cost read."""
    if boom.rigid:
        return 0.0
    c = beta**2 * wave_constant(boom)
    t, L = boom.profile.t_s, boom.profile.length_m
    T = duration_s
    integral = min(T, t[0]) / L[0] ** 2 + max(0.0, T - t[-1]) / L[-1] ** 2
    for k in range(len(t) - 1):
        a, b = t[k], min(T, t[k + 1])
        if b <= a:
            break
        La, Lb = L[k], L[k] + (L[k + 1] - L[k]) * (b - a) / (t[k + 1] - a)
        integral += (b - a) / (La * Lb)
    return c * integral


def bending_cycles(boom: BoomSpec, modes: int, duration_s: float) -> float:
    """Oscillation cycles of the boom's highest modelled bending mode (``modes`` per direction) over the run:
    :func:`bending_radians` / 2 pi."""
    return bending_radians(boom, CANTILEVER_BETAS[modes - 1], duration_s) / (2.0 * math.pi)


def stiffness_ratio(scenario: Scenario, options: ReferenceOptions) -> float:
    """Radians turned by the highest modelled bending mode over the run (to the last output time), the largest of
    the booms' :func:`bending_radians`: the number of steps an explicit method would need, against the slow motion
    sampled on the output grid; 0 for all-rigid scenarios (docs/reference-model.md, section 5.3)."""
    t_end = float(scenario.times_s()[-1])
    return max([bending_radians(b, highest_beta(options), t_end) for b in scenario.booms] + [0.0])


def frequency_spread(options: ReferenceOptions) -> float:
    """``(beta_n / beta_1)^2``: the highest modelled cantilever frequency of a boom over its first, the same at every
    length (n = ``modes_per_direction``; docs/reference-model.md, section 5.3)."""
    return (highest_beta(options) / CANTILEVER_BETAS[0]) ** 2


def spin_rate_ratio(scenario: Scenario) -> float:
    """The hub's initial inertial rate over the orbital rate theta'(0) (docs/reference-model.md, section 5.3)."""
    return float(np.linalg.norm(initial_omega_B(scenario)) / scenario.orbit.kepler.true_anomaly_rate_radps(0.0))


def resolve_method(scenario: Scenario, options: ReferenceOptions) -> str:
    """The integrator a run uses: ``[reference] method``, with ``auto`` resolved by :func:`stiffness_ratio`,
    :func:`spin_rate_ratio` and :func:`frequency_spread` (the constants above; LSODA for all-rigid scenarios, and
    :data:`AUTO_DRIVEN_HUB` for a driven hub, :data:`QUASI_STATIC_METHOD` with ``quasi_static_booms``)."""
    if options.method != "auto":
        return options.method
    if options.quasi_static_booms:  # the rigid state alone (doc 5.4)
        return QUASI_STATIC_METHOD
    if scenario.hub_drive is not None:
        return AUTO_DRIVEN_HUB
    ratio = stiffness_ratio(scenario, options)
    if ratio == 0.0:
        return "LSODA"
    if ratio > AUTO_STIFFNESS_RATIO:
        return "radau5"
    if spin_rate_ratio(scenario) >= AUTO_SPIN_RATE_THETADOT:
        return "dopri5"
    return "radau5" if frequency_spread(options) >= AUTO_FREQUENCY_SPREAD else "LSODA"
