"""Model state between solver segments and the Exudyn system built from it (momentum of a state: ``momentum.py``).

A segment is one ``SolveDynamic`` call with a constant step and a constant mesh. Between segments the state
(hub pose and velocity, boom node coordinates and rates) is held here in numpy; a split or a step change
rebuilds the Exudyn system from that state. All positions are in the simulation frame: inertial axes, origin on
the Keplerian orbit point (docs/exudyn-model.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hub import deployment_at, hub_mass_properties
from exudyn_model.kinematics import cross, ep_rates, ep_to_matrix, g_local, matrix_to_ep
from exudyn_model.material import (
    delta_mass_matrix,
    delta_stiffness_matrix,
    element_bending_stiffness,
    element_mass_per_length,
    element_quadrature,
    node_sigma,
)
from exudyn_model.mesh import BoomMesh
from scenarios.schema import Scenario

CLAMP_LEVER_M = 1.0  # distance of the slope point along the boom axis; the clamp is exact for any value


@dataclass
class HubState:
    """The hub body's pose and velocity in the simulation frame N (inertial axes, origin on the Keplerian orbit
    point); B is the hub CM O_0 with the hub axes."""

    r_BN_N: NDArray[np.float64]  # position of O_0 from the frame origin, inertial components
    C_NB: NDArray[np.float64]  # hub attitude: hub components -> inertial components (C_NB = C_BN^T)
    v_BN_N: NDArray[np.float64]  # velocity of O_0, inertial components
    omega_BN_N: NDArray[np.float64]  # the hub's inertial angular velocity, inertial components


@dataclass
class ModelState:
    t: float
    hub: HubState
    meshes: list[BoomMesh]  # flexible booms only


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


def no_jacobian(exu: Any, n: int) -> Any:
    """An ObjectGenericODE2 ``jacobianUserFunction`` for an object of ``n`` coordinates whose equations do not depend
    on the coordinates or their rates beyond its stiffness and damping matrices (Exudyn adds those): an n x n
    sparse matrix without entries, the same for every call. Without it Exudyn differentiates the object numerically
    at every Jacobian; the entries it would find are exact zeros, so the solution is bit-identical (measured)."""
    empty = exu.MatrixContainer()
    empty.SetWithSparseMatrix(np.zeros((0, 3)), n, n)

    def jacobian(mbs: Any, t: float, item: int, q: Any, q_t: Any, factor_ODE2: float, factor_ODE2_t: float) -> Any:
        return empty

    return jacobian


class ExudynSystem:
    """One Exudyn system for one segment, with index maps between its ODE2 vector and the model state.

    ``EA``, ``EI``: per flexible boom (scenario index), the run's (``plan.stiffness``); ``lobatto_axial_integration``:
    the option of that name."""

    def __init__(
        self,
        scenario: Scenario,
        state: ModelState,
        EA: dict[int, float],
        EI: dict[int, float],
        lobatto_axial_integration: bool,
    ):
        import exudyn as exu
        import exudyn.itemInterface as ii

        # 2: axial strain by 3-point Lobatto (nodes and midpoint), bending Gauss order 3; avoids the spurious axial
        # strain (locking) of coarse cubic elements bent to the initial mode shape; 0: full Gauss integration
        integration = 2 if lobatto_axial_integration else 0
        self.exu = exu
        self.scenario = scenario
        self.SC = exu.SystemContainer()
        mbs = self.SC.AddSystem()
        self.mbs = mbs
        hub = state.hub
        mp = hub_mass_properties(scenario, deployment_at(scenario, state.t))
        self.mp = mp
        ep = matrix_to_ep(hub.C_NB)
        self.hub_ref = np.concatenate((hub.r_BN_N, ep))
        self.nH = mbs.AddNode(
            ii.NodeRigidBodyEP(
                referenceCoordinates=list(self.hub_ref),
                initialVelocities=list(hub.v_BN_N) + list(ep_rates(hub.omega_BN_N, ep)),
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
                        useReducedOrderIntegration=integration,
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
        # one generic object over all flexible nodes, only to apply the consistent tidal and root-inertia generalised
        # forces to their six coordinates (one force vector set per step, Segment.set_loads). Its Jacobian is zero
        # (the loads are held over a step); Exudyn differentiates an ObjectGenericODE2 without a jacobianUserFunction
        # numerically, a dense block of zeros (a single object over all nodes: 0.9 ms per step; one object per node:
        # ~13 us per Jacobian), so it gets one that returns no entries (docs/performance.md, "Issue 24, part 2")
        self.node_loads: Any = None
        if all_nodes:
            self.node_loads = mbs.AddObject(
                ii.ObjectGenericODE2(
                    nodeNumbers=all_nodes,
                    forceVector=np.zeros(6 * len(all_nodes)),
                    jacobianUserFunction=no_jacobian(exu, 6 * len(all_nodes)),
                )
            )
        # tip bodies: a constant mass matrix on the tip node's [r, r'] (tip_mass_matrix; no stiffness, so no
        # Jacobian either); their loads are added to that node's part of the force vector above
        self.tip_objects = [
            mbs.AddObject(
                ii.ObjectGenericODE2(nodeNumbers=[nodes[-1]], massMatrix=Mt, jacobianUserFunction=no_jacobian(exu, 6))
            )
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
        pP = hub.r_BN_N + hub.C_NB @ (a + h * e)
        v_P = hub.v_BN_N + cross(hub.omega_BN_N, pP - hub.r_BN_N)
        nP = mbs.AddNode(ii.NodePoint(referenceCoordinates=list(pP), initialVelocities=list(v_P)))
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
        C_NB = ep_to_matrix(p)
        omega_BN_N = C_NB @ (g_local(p) @ xd[3:])
        hub = HubState(x[:3].copy(), C_NB, xd[:3].copy(), omega_BN_N)
        for mesh, idx, qref in zip(meshes, self.boom_idx, self.boom_qref, strict=True):
            mesh.q = qref + u[idx]
            mesh.qd = ud[idx].copy()
        return ModelState(t, hub, meshes)
