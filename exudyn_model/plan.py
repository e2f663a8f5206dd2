"""The plan of one Exudyn run, built once from the scenario and its parsed options, and the run's cost estimate.

Everything the cable path needs before it runs and never changes during it: the options, EA and EI per flexible boom,
the step rule and the step of every output interval, the Newton tolerance, the segment breakpoints (deployment-rate
breakpoints and commanded-torque entries) and the booms' constant arrays. Refusals of what the cable cannot
represent happen here, before t = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exudyn_model.failures import ExudynModelError
from exudyn_model.hub import MassProperties, deployment_at, hub_mass_properties
from exudyn_model.initial import initial_omega_B
from exudyn_model.loads import BoomConstants
from exudyn_model.material import period_properties
from exudyn_model.options import ExudynOptions, options_of
from exudyn_model.step_rule import StepRule
from exudyn_model.torque import commanded_rate_estimate_radps, torque_breakpoints
from scenarios.schema import Scenario

#: Newton's absolute tolerance per unit of the largest generalised force in its residual, the hub's gyroscopic
#: J_max |omega|^2 or the cable's EA (about 60 round-off floors of the hub terms, measured 1.6e-16 J omega^2, and 3
#: of the axial ones, ~3e-15 EA; newton_absolute_tolerance)
NEWTON_TOLERANCE_PER_FORCE = 1.0e-14
#: elements per boom up to which the axial round-off floor is the one measured at the default 8 (above it the floor
#: grows like elements^1.5: newton_absolute_tolerance)
NEWTON_FLOOR_ELEMENTS = 8
#: flexible booms of the cases the growth of the axial floor with the elements was measured on (the gravity-gradient
#: satellite's two; the floor sums the round-off of every boom's coordinates into one norm: newton_absolute_tolerance)
NEWTON_FLOOR_BOOMS = 2
#: the margin of the axial term beyond NEWTON_FLOOR_ELEMENTS (times sqrt(booms / NEWTON_FLOOR_BOOMS)), reached at
#: 3x that many elements: the stalls measured at 32-128 elements were 1-3.6x the n^1.5 extrapolation of the floor
#: at 8 (newton_absolute_tolerance)
NEWTON_FLOOR_MARGIN = 3.0

#: the cost estimate's constants (seconds, the 2-core machine; fitted to the paper suite's runs, within ~40 %): per
#: time step (solver, hub, pre-step callback) and per time step and ANCF element
COST_PER_STEP_S = 3.0e-4
COST_PER_STEP_ELEMENT_S = 3.0e-5


def stiffness(scenario: Scenario, options: ExudynOptions) -> tuple[dict[int, float], dict[int, float]]:
    """EA and EI of every flexible boom (scenario index), refusing anisotropic bending (the cable has one EI).

    EI: the uniform value; for a boom with a distribution the largest EI along the material (the step rule's
    estimate; the elements get their own material's mean, exudyn_model/material.py). EA: the options' axial
    stiffness, or the boom's own (``exudyn.boom_axial_stiffness``)."""
    EA: dict[int, float] = {}
    EI: dict[int, float] = {}
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        if not math.isclose(b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2, rel_tol=1e-12):
            raise ExudynModelError(
                f"booms[{i + 1}].bending_stiffness_v_Nm2: Exudyn's ObjectANCFCable has one isotropic bending stiffness;"
                f" v ({b.bending_stiffness_v_Nm2}) and w ({b.bending_stiffness_w_Nm2}) differ (exudyn.element ="
                " 'beam3d' takes them for fixed-length booms, gravity off)"
            )
        if b.distribution is not None and b.distribution.is_anisotropic():
            raise ExudynModelError(
                f"booms[{i + 1}].distribution.bending_stiffness_v_Nm2: Exudyn's ObjectANCFCable has one isotropic "
                "bending stiffness; v and w differ along the material"
            )
        EI[i] = period_properties(b, b.bending_stiffness_v_Nm2)[0]
        EA[i] = options.axial_stiffness_N or b.axial_stiffness_N
    return EA, EI


def spin_estimate_radps(scenario: Scenario, mp0: MassProperties) -> float:
    """The hub rate the spin rule resolves: the initial inertial rate (deployment only de-spins), a driven hub's
    largest rate, plus the rate a commanded torque can add (``torque.commanded_rate_estimate_radps`` with the hub
    body's inertia at t = 0, ``mp0``)."""
    spin = float(np.linalg.norm(initial_omega_B(scenario)))
    if scenario.hub_drive is not None:  # a driven hub spins at the drive's rates (exudyn_model/drive.py)
        spin = max(spin, scenario.hub_drive.max_abs_rate_radps())
    if scenario.hub_torque is not None:  # a commanded torque may spin the hub up: the rate it adds (an estimate)
        spin += commanded_rate_estimate_radps(scenario, mp0.inertia_cm_B)
    return spin


def newton_absolute_tolerance(
    scenario: Scenario, options: ExudynOptions, EA: dict[int, float], mp0: MassProperties
) -> tuple[float, float]:
    """Newton's absolute tolerance for this model [N] and the generalised force it is scaled by [N].

    Exudyn's Newton iteration stops when ``|r| <= relativeTolerance |r_0|`` or ``|r| <= absoluteTolerance``, ``r``
    the whole residual vector (the ODE2 residual ``M a - f + C_q^T lambda`` in generalised forces and the constraint
    equations, one L2 norm) and ``r_0`` its value at the predicted start of the step (Exudyn's
    ``CSolverBase::Newton`` and ``CSolverImplicitSecondOrderTimeInt::ComputeNewtonResidual``). The norm cannot fall
    below round-off, ~1e-16 times the largest terms in it. Two such terms are known:

    * for a spinning hub, the gyroscopic terms of its Euler-parameter equations, ``F = J_max |omega_BN(0)|^2``
      (J_max the largest principal inertia of the hub body about O_0, ``mp0``; the initial rate is the estimate,
      as for the spin rule): the residual stalled at 1.5e-7 to 2e-7 N, 1.6e-16 F, for J = 1e9 kg m^2 at 1.1 rad/s;
    * the cable's axial force ``EA eps r'``, whose strain ``eps`` is a difference of O(1) numbers: ``F = EA`` (the
      largest EA used): at EA = 1e7 N (the literature cases) the residual stalled between 3e-8 and 5e-8 N.

    The axial floor grows with the elements per boom ``n`` above the default 8: the slope of an element is a
    difference of nodal positions of the boom's reach over its length (a relative round-off of ~n 1e-16 per
    coordinate), summed into one L2 norm over ~sqrt(n) more coordinates, so the axial force counts
    ``EA (n / 8)^1.5`` (measured on ``gg_pitch_impulse_fixed_flexible``, EA = 1e5 N: the residual stalled in
    (1e-8, 2e-8] N at 64 elements, in (2e-8, 4e-8] N at 96 and 128, so the configured 1e-8 N failed the first
    step from 64 elements on; the factor gave 2.3e-8 and 6.4e-8 N, and is 1 up to 8 elements).

    That extrapolation falls short of the floor beyond 8 elements, more so with more booms (the norm sums the
    round-off of every flexible boom's coordinates; the growth with ``n`` was measured with two): the stalls
    measured at 32-128 elements were 1-3.6 times ``3e-15 EA (n / 8)^1.5 sqrt(N / 2)`` for N flexible booms
    (``gg_pitch_impulse_fixed_flexible`` above; ``spin_deploy_boom1_displaced``, four booms at 32 elements, 320 and
    640 steps per bending period: the residual after Newton's second iteration, which sits on the floor, had a
    median of 6e-9 to 9.5e-9 N and a largest value of 1.4e-8 N over 700 s, the same at h = 0.025 and 0.0125 s, so
    every step met the 1e-8 N tolerance by a few 1e-9 N, the relative test never, and one step at t = 1007 s stalled
    at 1.0e-8 to 1.2e-8 N for its 25 iterations: a Newton failure). So beyond 8 elements on more than two flexible
    booms the axial term gets the margin ``min(n / 8, 3 sqrt(N / 2))``: 1 at 8 elements, so that the tolerance is
    continuous in ``n`` and every run at 8 elements or fewer keeps the tolerance and force scale it had, three floors
    (with the boom count) from 34 elements on: ``F_axial = EA max(1, n / 8)^1.5 min(max(1, n / 8), 3 sqrt(N / 2))``,
    3.2e-8 N for those four booms at 32 elements. On one or two booms the margin is 1 at every ``n``: the
    extrapolation was measured on two, no stall was seen there, and a margin on them loosened the two-boom fixed
    orbits' Newton iteration into their results (measured: applied to two booms too, it raised Exudyn's own change of
    `gg_pitch_impulse_fixed_flexible`'s tip, by its time-step study, from 0.0027 to 0.0139 in the converged table).

    The tolerance is ``max(newton_absolute_tolerance, 1e-14 F)`` over both (``EA``: the axial stiffness used per
    flexible boom, :func:`stiffness`): about 60 floors of the hub terms and 3 of the axial ones, never tighter than
    configured; the configured 1e-8 N for every library scenario but the EA = 1e7 N literature cases (1e-7 N).
    """
    J = float(np.linalg.eigvalsh(mp0.inertia_ref_B).max())
    w = float(np.linalg.norm(initial_omega_B(scenario)))
    growth = max(1.0, options.elements_per_boom / NEWTON_FLOOR_ELEMENTS)
    margin = 1.0  # NEWTON_FLOOR_BOOMS or fewer: the extrapolation measured on them, unchanged
    if len(EA) > NEWTON_FLOOR_BOOMS:
        margin = min(growth, NEWTON_FLOOR_MARGIN * math.sqrt(len(EA) / NEWTON_FLOOR_BOOMS))
    axial = max(EA.values(), default=0.0) * growth**1.5 * margin
    F = max(J * w * w, axial)
    return max(options.newton_absolute_tolerance, NEWTON_TOLERANCE_PER_FORCE * F), F


def step_rule(scenario: Scenario, options: ExudynOptions, EI: dict[int, float], mp0: MassProperties) -> StepRule:
    """The cable path's step rule of this run (``step_rule.StepRule`` with :func:`spin_estimate_radps`)."""
    return StepRule.of(scenario, options, EI, spin_estimate_radps(scenario, mp0))


@dataclass(frozen=True)
class ExudynPlan:
    """Everything the cable path's run needs that is known before it starts (see the module docstring)."""

    scenario: Scenario
    options: ExudynOptions
    EA: dict[int, float]  # axial stiffness used per flexible boom (scenario index)
    EI: dict[int, float]  # bending stiffness per flexible boom (the largest along the material)
    rule: StepRule
    steps_s: NDArray[np.float64]  # the step of every output interval
    newton_absolute_tolerance_N: float
    newton_force_scale_N: float
    out_times: NDArray[np.float64]
    breakpoints_s: tuple[float, ...]  # where segments end: rate breakpoints and torque entries inside (0, t_end)
    deploying: bool  # some boom deploys during the run
    consts: BoomConstants

    @property
    def t_end_s(self) -> float:
        return float(self.out_times[-1])

    @classmethod
    def of(cls, scenario: Scenario, options: ExudynOptions) -> ExudynPlan:
        """The plan of ``scenario`` with its parsed ``options``; ExudynModelError (``t_s`` None) for what the cable
        cannot represent."""
        EA, EI = stiffness(scenario, options)
        for i, b in enumerate(scenario.booms):
            if not b.rigid and b.tip_inertia_kgm2[1] != b.tip_inertia_kgm2[2]:  # not declared: refuse, never run wrong
                raise ExudynModelError(
                    f"booms[{i + 1}].tip_inertia_kgm2: a tip body with J_y != J_z ({b.tip_inertia_kgm2[1]:g}, "
                    f"{b.tip_inertia_kgm2[2]:g}) on a flexible boom: the cable's tip node has no twist, so its slope "
                    "carries J_y = J_z only (docs/exudyn-model.md, 'Tip bodies'); a rigid boom takes J_y != J_z"
                )
        out_times = scenario.times_s()
        if len(out_times) < 2:
            raise ExudynModelError("output grid needs at least two times")
        mp0 = hub_mass_properties(scenario, deployment_at(scenario, 0.0))
        rule = step_rule(scenario, options, EI, mp0)
        steps = np.array([rule.interval_step_s(float(t)) for t in out_times[:-1]])
        abs_tol, F = newton_absolute_tolerance(scenario, options, EA, mp0)
        t_end = float(out_times[-1])
        breakpoints = sorted(
            {tb for b in scenario.booms for tb in b.profile.breakpoints_s if 0.0 < tb < t_end}
            | torque_breakpoints(scenario, t_end)  # a commanded torque's entries: each segment has one piece of it
        )
        return cls(
            scenario=scenario,
            options=options,
            EA=EA,
            EI=EI,
            rule=rule,
            steps_s=steps,
            newton_absolute_tolerance_N=abs_tol,
            newton_force_scale_N=F,
            out_times=out_times,
            breakpoints_s=tuple(breakpoints),
            deploying=any(not b.profile.is_fixed for b in scenario.booms),
            consts=BoomConstants.of(scenario),
        )


def estimate_cost_s(scenario: Scenario, options: ExudynOptions | None = None) -> float:
    """Rough wall time of a run (``RunHints.cost_estimate_s``, scheduling only), from the step rule, which is known
    before the run, and the fully deployed mesh. ``options``: the scenario's parsed options (None: parsed here).
    The steps are counted by bisection of the output intervals, evaluating the rule only where the step changes
    (the deployment phases): a 1371-row run takes ~0.1 s, in the client, before any run starts."""
    opt = options_of(scenario) if options is None else options
    _, EI = stiffness(scenario, opt)
    step = step_rule(scenario, opt, EI, hub_mass_properties(scenario, deployment_at(scenario, 0.0))).interval_step_s
    starts = scenario.times_s()[:-1]
    dt = scenario.output.step_s

    def steps(i: int, j: int, hi: float, hj: float) -> float:  # steps of intervals i .. j (inclusive)
        if hi == hj:
            return (j - i + 1) * dt / hi
        if j - i <= 1:
            return dt / hi + (dt / hj if j > i else 0.0)
        m = (i + j) // 2
        hm = step(float(starts[m]))
        return steps(i, m, hi, hm) + steps(m + 1, j, step(float(starts[m + 1])), hj)

    last = len(starts) - 1
    total = steps(0, last, step(float(starts[0])), step(float(starts[last])))
    elements = sum(0 if b.rigid else opt.elements_per_boom for b in scenario.booms)
    return total * (COST_PER_STEP_S + COST_PER_STEP_ELEMENT_S * elements)
