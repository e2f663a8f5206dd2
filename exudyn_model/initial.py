"""The initial state of the Exudyn model: hub attitude and rates, booms in their initial shape, system CM at rest at
the origin (docs/exudyn-model.md, "Initial conditions")."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hub import deployment_at, hub_mass_properties
from exudyn_model.kinematics import cross
from exudyn_model.mesh import BoomMesh, arc_positions, initial_layout, initial_shape_B
from exudyn_model.momentum import momentum
from exudyn_model.system import HubState, ModelState
from scenarios.schema import Scenario


def initial_omega_B(scenario: Scenario) -> NDArray:
    """Inertial angular velocity of the hub at t = 0, hub axes, as the problem statement composes it
    (``Scenario.initial_omega_BN_B``: from the angle rates of the scenario's attitude convention, docs/conventions.md;
    a driven hub's is the drive's)."""
    return scenario.initial_omega_BN_B()


def initial_state(scenario: Scenario, elements_per_boom: int) -> ModelState:
    """Attitude and rates from scenario.initial, booms in their initial shape on meshes of ``elements_per_boom``
    elements when fully deployed, system CM at rest at the origin."""
    C_NB = scenario.initial_C_BN().T
    omega_BN_N = C_NB @ initial_omega_B(scenario)
    hub = HubState(np.zeros(3), C_NB, np.zeros(3), omega_BN_N)
    meshes = []
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        le, lengths = initial_layout(b, elements_per_boom)
        s = arc_positions(lengths)
        pos_B, slope_B, _ = initial_shape_B(b, s)
        a = np.array(b.attach_m)
        U = b.profile.rate_at(0.0)
        rN = (a + pos_B) @ C_NB.T
        slN = slope_B @ C_NB.T
        q = np.hstack((rN, slN))
        # docs/conventions.md: the material moves at U along the undeformed boom axis relative to the hub (no y_i,
        # z_i component; uniform, hence inextensible); the root node is the clamp and moves with the hub
        v = cross(omega_BN_N, rN) + U * (C_NB @ b.axes_B[0])
        vs = cross(omega_BN_N, slN)
        v[0] = cross(omega_BN_N, rN[0])
        meshes.append(BoomMesh(i, b, le, q, np.hstack((v, vs)), lengths))
    state = ModelState(0.0, hub, meshes)
    dep = deployment_at(scenario, 0.0)
    M, S, P, _ = momentum(scenario, state, hub_mass_properties(scenario, dep), dep)
    dr, dv = S / M, P / M
    hub.r_BN_N = hub.r_BN_N - dr
    hub.v_BN_N = hub.v_BN_N - dv
    for m in meshes:
        m.q[:, :3] -= dr
        m.qd[:, :3] -= dv
    return state
