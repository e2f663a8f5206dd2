"""Anisotropic booms: Exudyn's 3D geometrically exact beam (``ObjectBeamGeometricallyExact``) on the rigid hub.

``ObjectANCFCable`` (the model's default element, ``exudyn.element = "cable"``) has one isotropic bending stiffness
and a node without twist. ``ObjectBeamGeometricallyExact`` (two ``NodeRigidBodyEP`` nodes, SE(3) interpolation,
shear deformable) takes a full ``exudyn.BeamSection``: the diagonal stiffness ``[EA, GA_y, GA_z, GJ, EI_y, EI_z]``
(local x along the boom), so ``EI_v != EI_w`` is represented (docs/exudyn-model.md, "Anisotropic bending").

Scope (``exudyn.element = "beam3d"``): **fixed-length** uniform flexible booms, gravity off, no tip bodies, no hub
drive or hub torque;
anything else is refused by :func:`unsupported` with an error naming the field. The element's nodes are rigid-body
nodes (position and rotation), so the cable's deployment scheme (root element stretched every step, exact Hermite
splits, the sliding material's convective terms, all on ``[r, r']``) does not carry over. What this path represents
is ``exudyn_model.capabilities(options)`` with ``element = "beam3d"``, which ``SPEC`` declares for those options
(docs/exudyn-model.md, "Anisotropic bending").

Outputs reuse the cable model's rows (``outputs.state_row``): each node is presented as ``[r, t]`` with ``t`` the
first axis of its cross-section frame (the tangent up to the shear angle, ~F / GA) and its rate ``omega x t``.
"""

from __future__ import annotations

import time
from dataclasses import asdict
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from exudyn_model.failures import ExudynModelError, divergence
from exudyn_model.hub import deployment_at, hub_mass_properties
from exudyn_model.initial import initial_omega_B, initial_state
from exudyn_model.kinematics import cross, ep_rates, matrix_to_ep
from exudyn_model.mesh import BoomMesh
from exudyn_model.options import ExudynOptions
from exudyn_model.outputs import state_row, trajectory_frame, validate
from exudyn_model.step_rule import beam3d_step_s
from exudyn_model.system import HubState, ModelState
from scenarios.schema import BoomSpec, Scenario


def beam_section(
    density_kgpm: float,
    axial_N: float,
    shear_N: float,
    torsion_Nm2: float,
    ei_v_Nm2: float,
    ei_w_Nm2: float,
    rotary_inertia_kgm: float,
) -> Any:
    """The ``exudyn.BeamSection`` of a boom in its own axes (local x = e_x, y = e_y, z = e_z of the boom).

    Deflection v (along y) bends about z, so ``EI_z = EI_v``; w (along z) bends about y, ``EI_y = EI_w``.
    ``rotary_inertia_kgm``: rho I about each transverse axis (the polar one is twice that, a tube); it must be
    positive, the element's mass matrix has the rotation coordinates.
    """
    import exudyn as exu

    sec = exu.BeamSection()
    sec.stiffnessMatrix = np.diag([axial_N, shear_N, shear_N, torsion_Nm2, ei_w_Nm2, ei_v_Nm2])
    sec.inertia = np.diag([2.0 * rotary_inertia_kgm, rotary_inertia_kgm, rotary_inertia_kgm])
    sec.massPerLength = density_kgpm
    return sec


def boom_section(b: BoomSpec, opt: ExudynOptions) -> Any:
    """The section of flexible boom ``b`` with the options' EA, GA, GJ and radius of gyration."""
    EA = opt.axial_stiffness_N or b.axial_stiffness_N
    GA = opt.beam3d_shear_stiffness_N or EA
    GJ = opt.beam3d_torsional_stiffness_Nm2 or max(b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2)
    rho_I = b.density_kgpm * opt.beam3d_radius_of_gyration_m**2
    return beam_section(b.density_kgpm, EA, GA, GJ, b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2, rho_I)


def unsupported(scenario: Scenario) -> str | None:
    """Why the beam3d element cannot run ``scenario`` (the field named first), or None."""
    for i, b in enumerate(scenario.booms):
        if not b.rigid and not b.profile.is_fixed:
            return (
                f"booms[{i + 1}].deploy_rate_mps: exudyn.element = 'beam3d' takes fixed-length booms only (the"
                " deployment scheme is built on the cable's [r, r'] nodes; docs/exudyn-model.md)"
            )
        if b.has_tip_body:
            return f"booms[{i + 1}].tip_mass_kg: exudyn.element = 'beam3d' has no tip bodies yet"
        if b.distribution is not None:
            return f"booms[{i + 1}].distribution: exudyn.element = 'beam3d' takes uniform booms only"
    if scenario.orbit.gravity:
        return "orbit.gravity: exudyn.element = 'beam3d' has no gravity-gradient loads on the boom material yet"
    if scenario.hub_drive is not None:
        return "hub_drive: exudyn.element = 'beam3d' has no driven hub"
    if scenario.hub_torque is not None:
        return "hub_torque: exudyn.element = 'beam3d' has no commanded hub torque"
    return None


def _rotation(phi: NDArray) -> NDArray:
    """Rotation matrix of rotation vector phi (Rodrigues)."""
    a = float(np.linalg.norm(phi))
    K = np.array([[0.0, -phi[2], phi[1]], [phi[2], 0.0, -phi[0]], [-phi[1], phi[0], 0.0]])
    if a < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(a) / a * K + (1.0 - np.cos(a)) / a**2 * K @ K


def equilibrium_rotations(x: NDArray, d: NDArray, EI: float, GA: float) -> NDArray:
    """Node rotations theta (small, one bending plane; theta_0 = 0 clamped) that minimise the element's elastic
    energy for given node positions: axial x and transverse d.

    The element (linear interpolation, one-point integration) has curvature (theta_1 - theta_0) / l and shear
    (d_1 - d_0) / l - (theta_0 + theta_1) / 2 per element. The tangent of a cubic field at the nodes is not this
    minimiser: started from it, the shear mismatch (~1e-5) drove the shear-rotation mode (~2e5 rad/s with the
    default rotary inertia) and Newton diverged in the first step. With the minimiser the rotation equations
    start in equilibrium and the positions carry the discrete beam's elastic forces.
    """
    n = len(x) - 1
    l = np.diff(x)
    chord = np.diff(d) / l
    K = np.zeros((n + 1, n + 1))
    f = np.zeros(n + 1)
    for e in range(n):
        i = [e, e + 1]
        kb = EI / l[e] * np.array([[1.0, -1.0], [-1.0, 1.0]])
        ks = GA * l[e] * np.array([[0.25, 0.25], [0.25, 0.25]])
        K[np.ix_(i, i)] += kb + ks
        f[i] += GA * l[e] * chord[e] * 0.5
    theta = np.zeros(n + 1)
    theta[1:] = np.linalg.solve(K[1:, 1:], f[1:])
    return theta


class Beam3DSystem:
    """Hub body and booms of ``ObjectBeamGeometricallyExact`` elements, clamped to the hub by a GenericJoint; the
    sections from the options (:func:`boom_section`)."""

    def __init__(self, scenario: Scenario, state: ModelState, opt: ExudynOptions):
        import exudyn as exu
        import exudyn.itemInterface as ii

        self.exu = exu
        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        hub = state.hub
        mp = hub_mass_properties(scenario, deployment_at(scenario, state.t))
        ep = matrix_to_ep(hub.C_NB)
        self.nH = mbs.AddNode(
            ii.NodeRigidBodyEP(
                referenceCoordinates=list(hub.r_BN_N) + list(ep),
                initialVelocities=list(hub.v_BN_N) + list(ep_rates(hub.omega_BN_N, ep)),
            )
        )
        self.oH = mbs.AddObject(
            ii.ObjectRigidBody(
                mass=mp.mass, inertia=mp.exudyn_inertia(), centerOfMass=list(mp.com_B), nodeNumber=self.nH
            )
        )
        self.meshes = state.meshes
        self.boom_nodes: list[list[Any]] = []
        for mesh in state.meshes:
            b = mesh.spec
            axes = b.axes_B  # rows e_x, e_y, e_z (hub components)
            R_root = hub.C_NB @ axes.T  # boom frame -> inertial
            e_x = R_root[:, 0]
            sec = boom_section(b, opt)
            # the element's stress-free state is its nodes' reference configuration: the straight boom; the
            # initial shape enters as initial displacements (Euler parameters: differences of unit quaternions)
            p_ref = matrix_to_ep(R_root)
            s = np.concatenate(([0.0], np.cumsum(mesh.lengths)))
            rel = (mesh.q[:, :3] - mesh.q[0, :3]) @ R_root  # boom components x, v, w
            GA = float(np.diag(sec.stiffnessMatrix)[1])
            th_v = equilibrium_rotations(rel[:, 0], rel[:, 1], b.bending_stiffness_v_Nm2, GA)  # about z
            th_w = equilibrium_rotations(rel[:, 0], rel[:, 2], b.bending_stiffness_w_Nm2, GA)  # w' = -theta_y
            nodes = []
            for k in range(len(mesh.q)):
                r_ref = mesh.q[0, :3] + s[k] * e_x
                R_k = R_root @ _rotation(np.array([0.0, -th_w[k], th_v[k]]))
                p = matrix_to_ep(R_k)
                if p @ p_ref < 0.0:
                    p = -p
                node = ii.NodeRigidBodyEP(
                    referenceCoordinates=list(r_ref) + list(p_ref),
                    initialCoordinates=list(mesh.q[k, :3] - r_ref) + list(p - p_ref),
                    initialVelocities=list(mesh.qd[k, :3]) + list(ep_rates(hub.omega_BN_N, p)),
                )
                nodes.append(mbs.AddNode(node))
            for k in range(mesh.n_elements):
                mbs.AddObject(
                    ii.ObjectBeamGeometricallyExact(
                        nodeNumbers=[nodes[k], nodes[k + 1]], length=mesh.lengths[k], sectionData=sec
                    )
                )
            # clamp: the root node's frame is the boom frame at the attachment point, fixed on the hub
            mA = mbs.AddMarker(
                ii.MarkerBodyRigid(bodyNumber=self.oH, localHT=exu.HT(rotation=axes.T, translation=list(b.attach_m)))
            )
            mR = mbs.AddMarker(ii.MarkerNodeRigid(nodeNumber=nodes[0]))
            mbs.AddObject(ii.GenericJoint(markerNumbers=[mA, mR]))
            self.boom_nodes.append(nodes)
        mbs.Assemble()

    def read_state(self, t: float) -> ModelState:
        """The model state in the cable's representation: nodes ``[r, t]`` with t the cross-section's first axis."""
        exu = self.exu
        mbs = self.mbs
        ov = exu.OutputVariableType

        def pose(n: Any) -> tuple[NDArray, NDArray, NDArray, NDArray]:
            r = np.asarray(mbs.GetNodeOutput(n, ov.Position))
            R = np.asarray(mbs.GetNodeOutput(n, ov.RotationMatrix)).reshape(3, 3)
            v = np.asarray(mbs.GetNodeOutput(n, ov.Velocity))
            w = np.asarray(mbs.GetNodeOutput(n, ov.AngularVelocity))
            return r, R, v, w

        r, C_NB, v, w = pose(self.nH)
        hub = HubState(r, C_NB, v, w)
        meshes = []
        for mesh, nodes in zip(self.meshes, self.boom_nodes, strict=True):
            q = np.zeros((len(nodes), 6))
            qd = np.zeros((len(nodes), 6))
            for k, n in enumerate(nodes):
                rk, Rk, vk, wk = pose(n)
                q[k] = np.concatenate((rk, Rk[:, 0]))
                qd[k] = np.concatenate((vk, cross(wk, Rk[:, 0])))
            meshes.append(BoomMesh(mesh.index, mesh.spec, mesh.element_length, q, qd, list(mesh.lengths)))
        return ModelState(t, hub, meshes)


def run(scenario: Scenario, options: ExudynOptions, *, progress: bool = False) -> pd.DataFrame:
    """The model with ``exudyn.element = "beam3d"``: one generalized-alpha run at a fixed step
    (``step_rule.beam3d_step_s``: the rule with the stiffer plane's EI, the shorter bending period). Failures raise
    ``ExudynModelError`` as the cable path does; ``progress`` is accepted for the common signature (one segment, no
    bar)."""
    import exudyn as exu

    reason = unsupported(scenario)
    if reason is not None:
        raise ExudynModelError(reason)
    wall0 = time.perf_counter()
    opt = options
    out_times = scenario.times_s()
    if len(out_times) < 2:
        raise ExudynModelError("output grid needs at least two times")
    spin = float(np.linalg.norm(initial_omega_B(scenario)))
    h = beam3d_step_s(scenario, opt, spin)
    per_out = int(round(scenario.output.step_s / h))
    state = initial_state(scenario, opt.elements_per_boom)
    system = Beam3DSystem(scenario, state, opt)
    rows: list[dict[str, float]] = []
    failure: list[tuple[float, str]] = []
    errors: list[BaseException] = []

    def record(t: float) -> bool:
        row = state_row(scenario, system.read_state(t))
        why = divergence(scenario, row)
        if why is not None:
            failure.append((t, why))
            return False
        rows.append(row)
        return True

    def prestep(mbs: Any, t: float) -> bool:  # Exudyn passes the end time of the coming step
        try:
            k = len(rows)
            t0 = t - h
            if k < len(out_times) and abs(t0 - out_times[k]) <= 1e-7 * max(1.0, h):
                return record(float(out_times[k]))
            return True
        except BaseException as exc:  # noqa: BLE001 - Exudyn would swallow it; re-raised below
            errors.append(exc)
            return False

    system.mbs.SetPreStepUserFunction(prestep)
    sims = exu.SimulationSettings()
    ti = sims.timeIntegration
    ti.startTime = 0.0
    ti.endTime = float(out_times[-1])
    ti.numberOfSteps = per_out * (len(out_times) - 1)
    ti.verboseMode = 0
    ti.adaptiveStep = False
    ti.generalizedAlpha.spectralRadius = opt.spectral_radius
    ti.newton.useModifiedNewton = False
    ti.newton.relativeTolerance = opt.newton_relative_tolerance
    ti.newton.absoluteTolerance = opt.newton_absolute_tolerance
    sims.solution.file.write = False
    sims.linearSolver.solverType = getattr(exu.LinearSolverType, opt.linear_solver)
    sims.linearSolver.reuseAnalyzedPattern = True
    try:
        system.mbs.SolveDynamic(sims, showHints=False)
    except Exception as exc:  # noqa: BLE001 - Exudyn raises its own SolverError / RuntimeError
        if errors:
            raise errors[0] from exc
        t_fail = float(system.mbs.systemData.GetTime())
        raise ExudynModelError(
            f"Exudyn model (beam3d), scenario {scenario.name!r}: Exudyn Newton failure at t = {t_fail:.6g} s",
            t_fail,
        ) from exc
    if errors:
        raise errors[0]
    if failure:
        t_f, why = failure[0]
        raise ExudynModelError(f"Exudyn model (beam3d), scenario {scenario.name!r}: {why} at t = {t_f:.6g} s", t_f)
    if len(rows) == len(out_times) - 1 and not record(float(out_times[-1])):
        t_f, why = failure[0]
        raise ExudynModelError(f"Exudyn model (beam3d), scenario {scenario.name!r}: {why} at t = {t_f:.6g} s", t_f)
    if len(rows) != len(out_times):
        raise ExudynModelError(f"internal: {len(rows)} output rows for {len(out_times)} output times", 0.0)
    settings: dict[str, Any] = asdict(opt)
    settings.update({"exudyn_version": exu.__version__, "segments": 1, "steps": ti.numberOfSteps, "step_s_used": h})
    df = trajectory_frame(scenario, rows, settings, time.perf_counter() - wall0)
    validate(df, scenario)
    return df
