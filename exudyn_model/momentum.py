"""Momentum of a model state and the velocity changes that restore it (docs/exudyn-model.md, "Exact split", "Rate
jumps"): the quantity the model conserves, the rigid velocity field of the split projection, and the hub's reaction
to a deployment-rate jump."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hermite import N_GAUSS, hermite
from exudyn_model.hub import Deployment, MassProperties, rigid_flow_momentum_B
from exudyn_model.kernel import uniform_boom_momentum
from exudyn_model.kinematics import cross
from exudyn_model.material import element_quadrature, node_sigma
from exudyn_model.mesh import BoomMesh, root_convective_terms
from exudyn_model.quadrature import W_GAUSS, XI_GAUSS
from exudyn_model.system import ModelState
from scenarios.schema import Scenario

_NO_ROOT_FLOW = np.zeros((XI_GAUSS.size, 3))  # a root element at rest in its canister adds no material velocity
_NO_ROOT_FLOW.flags.writeable = False


def momentum(
    scenario: Scenario, state: ModelState, mp: MassProperties, dep: Deployment
) -> tuple[float, NDArray, NDArray, NDArray]:
    """Total mass, first moment, momentum and angular momentum about the frame origin of the model.

    ``dep`` gives the deployment rates: the sliding material of rigid booms and of the flexible booms' growing root
    elements moves faster than the rigid or element velocity field (``mesh.root_convective_terms``); this is the
    physical momentum, the quantity the model conserves.
    """
    hub = state.hub
    A = hub.C_NB
    c_N = A @ mp.com_B
    r_c = hub.r_BN_N + c_N
    v_c = hub.v_BN_N + cross(hub.omega_BN_N, c_N)
    Jc = mp.inertia_cm_B
    M = mp.mass
    S = mp.mass * r_c
    P = mp.mass * v_c
    H = mp.mass * cross(r_c, v_c) + A @ Jc @ A.T @ hub.omega_BN_N
    Pf_B, Hf_B = rigid_flow_momentum_B(scenario, dep)
    P = P + A @ Pf_B
    H = H + cross(hub.r_BN_N, A @ Pf_B) + A @ Hf_B
    for mesh in state.meshes:
        if mesh.spec.distribution is not None:
            dM, dS, dP, dH = material_momentum(mesh, dep.rates_mps[mesh.index])
            M, S, P, H = M + dM, S + dS, P + dP, H + dH
            if mesh.spec.has_tip_body:
                dM, dS, dP, dH = tip_node_momentum(mesh)
                M, S, P, H = M + dM, S + dS, P + dP, H + dH
            continue
        ls = np.ascontiguousarray(mesh.lengths, dtype=float)
        U = dep.rates_mps[mesh.index]
        dv = root_convective_terms(mesh.q[:2], mesh.qd[:2], ls[0], U, XI_GAUSS)[0] if U != 0.0 else _NO_ROOT_FLOW
        dM, dS, dP, dH = uniform_boom_momentum(
            np.ascontiguousarray(mesh.q, dtype=float), np.ascontiguousarray(mesh.qd, dtype=float), ls,
            float(mesh.spec.density_kgpm), N_GAUSS, W_GAUSS, np.ascontiguousarray(dv, dtype=float),
        )  # fmt: skip
        M, S, P, H = M + dM, S + dS, P + dP, H + dH
        if mesh.spec.has_tip_body:
            dM, dS, dP, dH = tip_node_momentum(mesh)
            M, S, P, H = M + dM, S + dS, P + dP, H + dH
    return M, S, P, H


def material_momentum(mesh: BoomMesh, rate_mps: float) -> tuple[float, NDArray, NDArray, NDArray]:
    """Mass, first moment, momentum and angular momentum about the frame origin of a boom whose properties vary
    along the material: the material's density at each element's quadrature points (``material.element_quadrature``,
    the root element's composite rule), the same density as the elements' mass matrices (cable + ObjectGenericODE2)
    and loads."""
    sg = node_sigma(mesh.lengths)
    ec = mesh.element_coords()
    ev = mesh.element_coords(mesh.qd)
    M, S, P, H = 0.0, np.zeros(3), np.zeros(3), np.zeros(3)
    for k, lk in enumerate(mesh.lengths):
        xi, _, m = element_quadrature(mesh.spec, float(sg[k + 1]), float(lk), composite=k == 0)
        Sh = hermite(xi, float(lk))  # (n, 4)
        r = Sh @ ec[k]
        v = Sh @ ev[k]
        if k == 0 and rate_mps != 0.0:
            v = v + root_convective_terms(mesh.q[:2], mesh.qd[:2], float(lk), rate_mps, xi)[0]
        M += float(m.sum())
        S = S + m @ r
        P = P + m @ v
        H = H + m @ cross(r, v)
    return M, S, P, H


def tip_node_momentum(mesh: BoomMesh) -> tuple[float, NDArray, NDArray, NDArray]:
    """Mass, first moment, momentum and angular momentum about the frame origin of the tip body on the tip node:
    m_t r x r_dot for its mass and J_t r' x r'_dot for its transverse moment (the angular momentum of the
    Lagrangian 1/2 J_t |r'_dot|^2, invariant under rotations of the slope vector)."""
    b = mesh.spec
    m_t, J_t = b.tip_mass_kg, b.tip_inertia_kgm2[1]
    r, sl = mesh.q[-1, :3], mesh.q[-1, 3:]
    v, sld = mesh.qd[-1, :3], mesh.qd[-1, 3:]
    return m_t, m_t * r, m_t * v, m_t * cross(r, v) + J_t * cross(sl, sld)


def add_rigid_velocity(state: ModelState, dv: NDArray, dw: NDArray) -> None:
    """Superpose the rigid velocity field dv + dw x r (about the frame origin) on the whole model, in place.

    Every constraint (clamp, spherical joints) is satisfied by a rigid velocity field, so they stay consistent.
    """
    hub = state.hub
    hub.v_BN_N = hub.v_BN_N + dv + cross(dw, hub.r_BN_N)
    hub.omega_BN_N = hub.omega_BN_N + dw
    for mesh in state.meshes:
        qd = mesh.qd.copy()
        qd[:, :3] += dv + cross(dw, mesh.q[:, :3])
        qd[:, 3:] += cross(dw, mesh.q[:, 3:])
        mesh.qd = qd


def restore_momentum(
    scenario: Scenario,
    state: ModelState,
    mp: MassProperties,
    dep: Deployment,
    P_target: NDArray,
    H_target: NDArray,
) -> tuple[NDArray, NDArray]:
    """Give the whole model the rigid velocity change that brings its momentum back to (P_target, H_target).

    Used after an element split, whose new material node takes the material velocity (``mesh.material_rates``):
    the momentum that the stretching root element lacked is handed to the boom at once (measured to round-off:
    docs/exudyn-model.md, "What the momentum projection hides"). A deployment-rate jump is the hub's reaction
    instead (``hub_takes_momentum``). Returns (dv, dw).
    """
    return _momentum_solve(add_rigid_velocity, scenario, state, mp, dep, P_target, H_target)


def _momentum_solve(
    apply: Any,
    scenario: Scenario,
    state: ModelState,
    mp: MassProperties,
    dep: Deployment,
    P_target: NDArray,
    H_target: NDArray,
) -> tuple[NDArray, NDArray]:
    """The velocity change ``apply(state, dv, dw)`` that brings the momentum to (P_target, H_target): momentum is
    linear in (dv, dw), so the 6 x 6 map is built from six evaluations. Returns (dv, dw)."""
    _, _, P0, H0 = momentum(scenario, state, mp, dep)
    G = np.zeros((6, 6))
    for k in range(6):
        unit = np.zeros(6)
        unit[k] = 1.0
        apply(state, unit[:3], unit[3:])
        _, _, Pk, Hk = momentum(scenario, state, mp, dep)
        apply(state, -unit[:3], -unit[3:])
        G[:, k] = np.concatenate((Pk - P0, Hk - H0))
    x = np.linalg.solve(G, np.concatenate((P_target - P0, H_target - H0)))
    apply(state, x[:3], x[3:])
    return x[:3], x[3:]


def add_hub_velocity(state: ModelState, dv: NDArray, dw: NDArray) -> None:
    """Superpose on the hub body the velocity change dv (of O_0) + dw x (r - r_hub), in place: what a mechanism
    impulse on the hub does to the model (docs/exudyn-model.md, "Rate jumps").

    The clamp makes each flexible boom's root node (position and slope) follow the hub; the inextensible boom
    takes the axial component of its root's velocity change along its whole length; the boom's transverse material
    velocities are left as they are (an impulse at the root does not reach the distributed mass of the boom).
    """
    hub = state.hub
    hub.v_BN_N = hub.v_BN_N + dv
    hub.omega_BN_N = hub.omega_BN_N + dw
    for mesh in state.meshes:
        qd = mesh.qd.copy()
        d_root = dv + cross(dw, mesh.q[0, :3] - hub.r_BN_N)
        e = hub.C_NB @ np.asarray(mesh.spec.direction)
        qd[0, :3] += d_root
        qd[0, 3:] += cross(dw, mesh.q[0, 3:])
        qd[1:, :3] += (e @ d_root) * e
        mesh.qd = qd


def hub_takes_momentum(
    scenario: Scenario,
    state: ModelState,
    mp: MassProperties,
    dep: Deployment,
    P_target: NDArray,
    H_target: NDArray,
) -> tuple[NDArray, NDArray]:
    """The deployment mechanism's reaction to a rate jump: the hub velocity change (``add_hub_velocity``) that
    brings the model's momentum back to (P_target, H_target). Linear in (dv, dw): a 6 x 6 map from six
    evaluations, as ``restore_momentum``. Returns (dv, dw)."""
    return _momentum_solve(add_hub_velocity, scenario, state, mp, dep, P_target, H_target)
