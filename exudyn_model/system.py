"""Model state between solver segments and the Exudyn system built from it.

A segment is one ``SolveDynamic`` call with a constant step and a constant mesh. Between segments the state
(hub pose and velocity, boom node coordinates and rates) is held here in numpy; a split or a step change
rebuilds the Exudyn system from that state. All positions are in the simulation frame: inertial axes, origin on
the Keplerian orbit point (docs/exudyn-model.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hermite import N_GAUSS, hermite
from exudyn_model.hub import Deployment, MassProperties, deployment_at, hub_mass_properties, rigid_flow_momentum_B
from exudyn_model.kernel import uniform_boom_momentum
from exudyn_model.kinematics import cross, ep_rates, ep_to_matrix, g_local, matrix_to_ep
from exudyn_model.material import (
    delta_mass_matrix,
    delta_stiffness_matrix,
    element_bending_stiffness,
    element_mass_per_length,
    element_quadrature,
    node_sigma,
)
from exudyn_model.mesh import BoomMesh, root_convective_terms
from exudyn_model.options import options_of
from exudyn_model.quadrature import W_GAUSS, XI_GAUSS
from scenarios.schema import Scenario

_NO_ROOT_FLOW = np.zeros((XI_GAUSS.size, 3))  # a root element at rest in its canister adds no material velocity
_NO_ROOT_FLOW.flags.writeable = False
CLAMP_LEVER_M = 1.0  # distance of the slope point along the boom axis; the clamp is exact for any value


@dataclass
class HubState:
    r: NDArray[np.float64]  # position of O_0
    A: NDArray[np.float64]  # hub -> inertial
    v: NDArray[np.float64]
    omega_N: NDArray[np.float64]


@dataclass
class ModelState:
    t: float
    hub: HubState
    meshes: list[BoomMesh]  # flexible booms only
    rigid_booms: list[int] = field(default_factory=list)


def momentum(
    scenario: Scenario, state: ModelState, mp: MassProperties, flow: float | Deployment
) -> tuple[float, NDArray, NDArray, NDArray]:
    """Total mass, first moment, momentum and angular momentum about the frame origin of the model.

    ``flow`` (a time [s] or a :class:`Deployment`) gives the deployment rates: the sliding material of rigid
    booms and of the flexible booms' growing root elements moves faster than the rigid or element velocity field
    (``mesh.root_convective_terms``); this is the physical momentum, the quantity the model conserves.
    """
    dep = flow if isinstance(flow, Deployment) else deployment_at(scenario, float(flow))
    hub = state.hub
    A = hub.A
    c_N = A @ mp.com_B
    r_c = hub.r + c_N
    v_c = hub.v + cross(hub.omega_N, c_N)
    Jc = mp.inertia_cm_B
    M = mp.mass
    S = mp.mass * r_c
    P = mp.mass * v_c
    H = mp.mass * cross(r_c, v_c) + A @ Jc @ A.T @ hub.omega_N
    Pf_B, Hf_B = rigid_flow_momentum_B(scenario, dep)
    P = P + A @ Pf_B
    H = H + cross(hub.r, A @ Pf_B) + A @ Hf_B
    for mesh in state.meshes:
        if mesh.spec.distribution is not None:
            dM, dS, dP, dH = _material_momentum(mesh, dep.rates_mps[mesh.index])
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


def _material_momentum(mesh: BoomMesh, rate_mps: float) -> tuple[float, NDArray, NDArray, NDArray]:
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


def material_corrections(mesh: BoomMesh, bending_stiffness_Nm2: float) -> list[tuple[NDArray, NDArray]]:
    """Per element of a boom whose properties vary along the material, the mass and stiffness matrices (12, 12)
    that add to its cable's uniform mass per length and bending stiffness (the material's means) the rest of its
    material's inertia and stiffness (``material.delta_mass_matrix``, ``material.delta_stiffness_matrix``)."""
    sg = node_sigma(mesh.lengths)
    mpl = element_mass_per_length(mesh.spec, mesh.lengths)
    EI = element_bending_stiffness(mesh.spec, mesh.lengths, bending_stiffness_Nm2)
    out = []
    for k, lk in enumerate(mesh.lengths):
        xi, w, m = element_quadrature(mesh.spec, float(sg[k + 1]), float(lk), composite=k == 0)
        dM = delta_mass_matrix(xi, w, m, float(mpl[k]), float(lk))
        dK = delta_stiffness_matrix(mesh.spec, float(sg[k + 1]), float(lk), xi, w, float(EI[k]))
        out.append((dM, dK))
    return out


def tip_mass_matrix(mesh: BoomMesh) -> NDArray[np.float64] | None:
    """Mass matrix of boom ``mesh``'s tip body on the six coordinates [r, r'] of its tip node (the outermost node;
    splits happen at the root), or None without a tip body.

    The tip mass m_t moves with the tip position r; the transverse moment J_t = J_y = J_z with the unit slope
    r' (|r'| = 1 to the axial strain), whose rate is the body's angular velocity normal to the boom: kinetic
    energy 1/2 m_t |r_dot|^2 + 1/2 J_t |r'_dot|^2, so the matrix is constant, diag(m_t, m_t, m_t, J_t, J_t, J_t).
    The axial moment J_x is carried by the hub (``hub.tip_body_on_hub``)."""
    b = mesh.spec
    if not b.has_tip_body:
        return None
    J_t = b.tip_inertia_kgm2[1]  # = J_z (the model's capabilities exclude J_y != J_z)
    return np.diag([b.tip_mass_kg] * 3 + [J_t] * 3)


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
    hub.v = hub.v + dv + cross(dw, hub.r)
    hub.omega_N = hub.omega_N + dw
    for mesh in state.meshes:
        qd = mesh.qd.copy()
        qd[:, :3] += dv + cross(dw, mesh.q[:, :3])
        qd[:, 3:] += cross(dw, mesh.q[:, 3:])
        mesh.qd = qd


def restore_momentum(
    scenario: Scenario,
    state: ModelState,
    mp: MassProperties,
    t: float | Deployment,
    P_target: NDArray,
    H_target: NDArray,
) -> tuple[NDArray, NDArray]:
    """Give the whole model the rigid velocity change that brings its momentum back to (P_target, H_target).

    Used after an element split, whose new material node takes the material velocity (``mesh.material_rates``):
    the momentum that the stretching root element lacked is handed to the boom at once (measured to round-off:
    docs/exudyn-model.md, "What the momentum projection hides"). A deployment-rate jump is the hub's reaction
    instead (``hub_takes_momentum``). Returns (dv, dw).
    """
    return _momentum_solve(add_rigid_velocity, scenario, state, mp, t, P_target, H_target)


def _momentum_solve(
    apply: Any,
    scenario: Scenario,
    state: ModelState,
    mp: MassProperties,
    t: float | Deployment,
    P_target: NDArray,
    H_target: NDArray,
) -> tuple[NDArray, NDArray]:
    """The velocity change ``apply(state, dv, dw)`` that brings the momentum to (P_target, H_target): momentum is
    linear in (dv, dw), so the 6 x 6 map is built from six evaluations. Returns (dv, dw)."""
    _, _, P0, H0 = momentum(scenario, state, mp, t)
    G = np.zeros((6, 6))
    for k in range(6):
        unit = np.zeros(6)
        unit[k] = 1.0
        apply(state, unit[:3], unit[3:])
        _, _, Pk, Hk = momentum(scenario, state, mp, t)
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
    hub.v = hub.v + dv
    hub.omega_N = hub.omega_N + dw
    for mesh in state.meshes:
        qd = mesh.qd.copy()
        d_root = dv + cross(dw, mesh.q[0, :3] - hub.r)
        e = hub.A @ np.asarray(mesh.spec.direction)
        qd[0, :3] += d_root
        qd[0, 3:] += cross(dw, mesh.q[0, 3:])
        qd[1:, :3] += (e @ d_root) * e
        mesh.qd = qd


def hub_takes_momentum(
    scenario: Scenario,
    state: ModelState,
    mp: MassProperties,
    t: float | Deployment,
    P_target: NDArray,
    H_target: NDArray,
) -> tuple[NDArray, NDArray]:
    """The deployment mechanism's reaction to a rate jump: the hub velocity change (``add_hub_velocity``) that
    brings the model's momentum back to (P_target, H_target). Linear in (dv, dw): a 6 x 6 map from six
    evaluations, as ``restore_momentum``. Returns (dv, dw)."""
    return _momentum_solve(add_hub_velocity, scenario, state, mp, t, P_target, H_target)


class ExudynSystem:
    """One Exudyn system for one segment, with index maps between its ODE2 vector and the model state."""

    def __init__(self, scenario: Scenario, state: ModelState, EA: dict[int, float], EI: dict[int, float]):
        import exudyn as exu
        import exudyn.itemInterface as ii

        self.exu = exu
        self.scenario = scenario
        self.SC = exu.SystemContainer()
        mbs = self.SC.AddSystem()
        self.mbs = mbs
        hub = state.hub
        mp = hub_mass_properties(scenario, state.t)
        self.mp = mp
        ep = matrix_to_ep(hub.A)
        self.hub_ref = np.concatenate((hub.r, ep))
        self.nH = mbs.AddNode(
            ii.NodeRigidBodyEP(
                referenceCoordinates=list(self.hub_ref),
                initialVelocities=list(hub.v) + list(ep_rates(hub.omega_N, ep)),
            )
        )
        self.oH = mbs.AddObject(
            ii.ObjectRigidBody(
                mass=mp.mass, inertia=mp.exudyn_inertia(), centerOfMass=list(mp.com_B), nodeNumber=self.nH
            )
        )
        mHub = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=self.oH, localPosition=[0.0, 0.0, 0.0]))
        self.lForce = mbs.AddLoad(ii.LoadForceVector(markerNumber=mHub, loadVector=[0.0, 0.0, 0.0]))
        self.lTorque = mbs.AddLoad(ii.LoadTorqueVector(markerNumber=mHub, loadVector=[0.0, 0.0, 0.0]))

        self.boom_nodes: list[list[Any]] = []
        self.point_nodes: list[Any] = []
        self.boom_elements: list[list[Any]] = []
        self.boom_qref: list[NDArray[np.float64]] = []
        #: per boom with properties along the material, its elements' ObjectGenericODE2 (mass and stiffness matrices,
        #: root first)
        self.material_mass_objects: dict[int, list[Any]] = {}
        all_nodes = []
        for mesh in state.meshes:
            b = mesh.spec
            i = mesh.index
            nodes = [
                mbs.AddNode(
                    ii.NodePointSlope1(referenceCoordinates=list(mesh.q[k]), initialVelocities=list(mesh.qd[k]))
                )
                for k in range(len(mesh.q))
            ]
            # properties of each element's own material (exudyn_model/material.py; uniform: the boom's values)
            mpl = element_mass_per_length(b, mesh.lengths)
            EI_el = element_bending_stiffness(b, mesh.lengths, EI[i])
            els = [
                mbs.AddObject(
                    ii.ObjectANCFCable(
                        length=mesh.lengths[k],
                        massPerLength=float(mpl[k]),
                        bendingStiffness=float(EI_el[k]),
                        axialStiffness=EA[i],
                        nodeNumbers=[nodes[k], nodes[k + 1]],
                        # 2: axial strain by 3-point Lobatto (nodes and midpoint), bending Gauss order 3; avoids the
                        # spurious axial strain (locking) of coarse cubic elements bent to the initial mode shape
                        useReducedOrderIntegration=2 if options_of(scenario).lobatto_axial_integration else 0,
                    )
                )
                for k in range(mesh.n_elements)
            ]
            if b.distribution is not None:  # the rest of each element's material inertia and stiffness (material.py)
                # Exudyn's coordinates are displacements from the reference (this segment's start), so the force of the
                # stiffness on the reference coordinates is the constant part: -dK (q_ref + u)
                self.material_mass_objects[i] = [
                    mbs.AddObject(
                        ii.ObjectGenericODE2(
                            nodeNumbers=[nodes[k], nodes[k + 1]],
                            massMatrix=dM,
                            stiffnessMatrix=dK,
                            forceVector=-dK @ mesh.q[k : k + 2].reshape(12),
                        )
                    )
                    for k, (dM, dK) in enumerate(material_corrections(mesh, EI[i]))
                ]
            self.point_nodes.append(self._add_clamp(ii, mesh, nodes[0], hub))
            self.boom_nodes.append(nodes)
            self.boom_elements.append(els)
            self.boom_qref.append(mesh.q.copy())
            all_nodes += nodes
        # one generic object per node, only to apply the consistent tidal generalised forces to all six node
        # coordinates; a single object over all nodes assembles a dense Jacobian block (measured 0.9 ms per step)
        self.gen_objects: list[Any] = []
        self.gen_objects = [
            mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[n], forceVector=np.zeros(6))) for n in all_nodes
        ]
        # tip bodies: a constant mass matrix on the tip node's [r, r'] (tip_mass_matrix); their loads are added to
        # that node's generic force vector above
        self.tip_objects = [
            mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[nodes[-1]], massMatrix=Mt))
            for mesh, nodes in zip(state.meshes, self.boom_nodes, strict=True)
            if (Mt := tip_mass_matrix(mesh)) is not None
        ]
        mbs.Assemble()
        self.hub_idx = mbs.GetNodeODE2Index(self.nH) + np.arange(7)
        self.boom_idx = [np.array([mbs.GetNodeODE2Index(n) + np.arange(6) for n in nodes]) for nodes in self.boom_nodes]

    def _add_clamp(self, ii: Any, mesh: BoomMesh, root_node: Any, hub: HubState) -> Any:
        """Cantilever clamp: root position on the hub (spherical joint) and root slope along the hub-fixed axis.

        A massless point P, held at hub point O_i + h e_x by a second spherical joint, is tied to the root node by
        the linear constraint r0 + h r0' - r_P = 0, i.e. r0' = (r_P - r0) / h = A e_x exactly.
        """
        mbs = self.mbs
        b = mesh.spec
        a = np.array(b.attach_m)
        e = np.array(b.direction)
        h = CLAMP_LEVER_M
        mA = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=self.oH, localPosition=list(a)))
        mR = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=root_node))
        mbs.AddObject(ii.ObjectJointSpherical(markerNumbers=[mA, mR]))
        pP = hub.r + hub.A @ (a + h * e)
        nP = mbs.AddNode(
            ii.NodePoint(referenceCoordinates=list(pP), initialVelocities=list(hub.v + cross(hub.omega_N, pP - hub.r)))
        )
        mHP = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=self.oH, localPosition=list(a + h * e)))
        mP = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=nP))
        mbs.AddObject(ii.ObjectJointSpherical(markerNumbers=[mHP, mP]))
        mC0 = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=root_node))
        mCP = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nP))
        # Exudyn's equation is X0 q0 - X1 q1 = offset (checked: X1 = -I gives r0' = -e_x)
        mbs.AddObject(
            ii.ObjectConnectorCoordinateVector(
                markerNumbers=[mC0, mCP],
                scalingMarker0=np.hstack((np.eye(3), h * np.eye(3))),
                scalingMarker1=np.eye(3),
            )
        )
        return nP

    # ------------------------------------------------------------------ state access
    def read_state(
        self, t: float, meshes: list[BoomMesh], u: NDArray | None = None, ud: NDArray | None = None
    ) -> ModelState:
        """Model state from an ODE2 vector (default: the system's current coordinates); updates ``meshes``."""
        sd = self.mbs.systemData
        if u is None:
            u = np.asarray(sd.GetODE2Coordinates())
            ud = np.asarray(sd.GetODE2Coordinates_t())
        x = self.hub_ref + u[self.hub_idx]
        xd = ud[self.hub_idx]
        p = x[3:] / np.linalg.norm(x[3:])
        A = ep_to_matrix(p)
        omega_N = A @ (g_local(p) @ xd[3:])
        hub = HubState(x[:3].copy(), A, xd[:3].copy(), omega_N)
        for mesh, idx, qref in zip(meshes, self.boom_idx, self.boom_qref, strict=True):
            mesh.q = qref + u[idx]
            mesh.qd = ud[idx].copy()
        return ModelState(t, hub, meshes)
