"""The deployment mechanisms' loads on the hub when rigid booms deploy (docs/exudyn-model.md, "The deployment
mechanism").

Flexible boom: the material leaves the hub body (as a point mass at O_i, with the hub's velocity) and enters the boom
moving at U relative to it; the mechanism that pushes it out reacts on the hub with the thrust -rho U^2 e_i at O_i
(for flexible booms alone the compiled kernel applies it, ``kernel.step_loads``). Rigid boom: part of the hub body,
its growth redistributes mass within the body at fixed body velocity and its sliding material carries momentum, so
the correction is -(dP/dp) p' of the hub body with the rigid lengths changed (central difference about the end of
the step, exact on a linear piece of the profile), plus the Coriolis reaction of the sliding material (its momentum
turns with the body). That needs the whole model state, so it is computed here, in Python.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hub import Deployment, hub_mass_properties, rigid_flow_momentum_B
from exudyn_model.kinematics import cross
from exudyn_model.material import exit_density
from exudyn_model.momentum import momentum
from exudyn_model.system import ModelState
from scenarios.schema import Scenario


def mechanism_loads(scenario: Scenario, state: ModelState, dep: Deployment, h: float) -> tuple[NDArray, NDArray]:
    """Force and torque (about the hub CM O_0) of every deployment mechanism on the hub over the step of length
    ``h`` ending at ``state.t``, ``dep`` the deployment on that step's profile piece; the run has a deploying rigid
    boom."""
    C_NB = state.hub.C_NB
    F = np.zeros(3)
    T = np.zeros(3)
    for b_i, (b, U) in enumerate(zip(scenario.booms, dep.rates_mps, strict=True)):
        if b.rigid or U == 0.0:
            continue
        f = -float(exit_density(b, dep.lengths_m[b_i])) * U * U * (C_NB @ np.array(b.direction))
        F += f
        T += cross(C_NB @ np.array(b.attach_m), f)
    rigid = tuple(b.rigid for b in scenario.booms)
    da, db = dep.shifted(-0.5 * h, only=rigid), dep.shifted(0.5 * h, only=rigid)
    _, _, P0, H0 = momentum(scenario, state, hub_mass_properties(scenario, da), da)
    _, _, P1, H1 = momentum(scenario, state, hub_mass_properties(scenario, db), db)
    dP, dH = P1 - P0, H1 - H0
    F = F - dP / h
    T = T + (-dH + cross(state.hub.r_BN_N, dP)) / h  # about O_0: the moment about the origin is -dH/dt
    # the sliding material's momentum P_f = C_NB p_f (and H_f) also turns with the body: its rate at fixed
    # parameters, omega x P_f (Coriolis), is no force of the body's equations either
    Pf_B, Hf_B = rigid_flow_momentum_B(scenario, dep)
    P_f = C_NB @ Pf_B
    w = state.hub.omega_BN_N
    F = F - cross(w, P_f)
    T = T - cross(state.hub.v_BN_N, P_f) - cross(w, C_NB @ Hf_B)
    return F, T
