"""Driver: initial state, solver segments, per-step loads and the emerging-material momentum correction.

See docs/exudyn-model.md for the model; the public entry point is :func:`simulate`.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import asdict
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from exudyn_model.deployment import needs_split, split_time_s, step_for_interval
from exudyn_model.drive import HubDriveJoint, drive_torque_columns, max_drive_rate_radps, restore_linear_momentum
from exudyn_model.gravity import tip_body_loads
from exudyn_model.hub import Deployment, MassProperties, deployment_at, hub_mass_properties, rigid_flow_momentum_B
from exudyn_model.kinematics import cross
from exudyn_model.loads import BoomConstants, SegmentSchedule, StateLoads
from exudyn_model.material import exit_density, period_properties, root_update
from exudyn_model.mesh import BoomMesh, arc_positions, initial_layout, initial_shape_B
from exudyn_model.options import options_of
from exudyn_model.outputs import state_row
from exudyn_model.system import ExudynSystem, HubState, ModelState, hub_takes_momentum, momentum, restore_momentum
from exudyn_model.torque import CommandedTorque, commanded_rate_estimate_radps, torque_breakpoints
from scenarios import trajectory
from scenarios.frames import dcm_body_from_orbital, euler_rate_matrix
from scenarios.model_interface import ModelFailure, interrupt_cause
from scenarios.schema import Scenario

#: a tip deflection beyond this fraction of the boom's deployed length is taken as a diverged solution
DEFLECTION_LIMIT_FRACTION = 0.5
#: Newton's absolute tolerance per unit of the largest generalised force in its residual, the hub's gyroscopic
#: J_max |omega|^2 or the cable's EA (about 60 round-off floors of the hub terms, measured 1.6e-16 J omega^2, and 3
#: of the axial ones, ~3e-15 EA; newton_absolute_tolerance)
NEWTON_TOLERANCE_PER_FORCE = 1.0e-14
#: elements per boom up to which the axial round-off floor is the one measured at the default 8 (above it the floor
#: grows like elements^1.5: newton_absolute_tolerance)
NEWTON_FLOOR_ELEMENTS = 8

#: the prefix of this model's extra trajectory columns (``exudyn_model/outputs.py``, ``ModelSpec.column_prefix``)
EXTRA_PREFIX = "exu_"


class ExudynModelError(ModelFailure):
    """The Exudyn model refused the scenario or failed while running it (docs/trajectory.md, "Model failures").

    ``t_s``: model time of the failure [s] (named in the message as ``at t = ... s``), None for a refused input
    (nothing was run). ``partial``: the trajectory of the output times computed before the failure (schema columns,
    pitch unwrapped, ``attrs`` as a full run), None when no output row exists.
    """


def _stiffness(scenario: Scenario) -> tuple[dict[int, float], dict[int, float]]:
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
        # uniform EI; for a boom with a distribution the largest EI along the material (the step rule's estimate;
        # the elements get their own material's mean, exudyn_model/material.py)
        EI[i] = period_properties(b, b.bending_stiffness_v_Nm2)[0]
        EA[i] = options_of(scenario).axial_stiffness_N or b.axial_stiffness_N
    return EA, EI


def initial_omega_B(scenario: Scenario) -> NDArray:
    """Inertial angular velocity of the hub at t = 0, hub axes, from the angle rates of the scenario's attitude
    convention (docs/conventions.md); a driven hub's is the drive's, theta'(0) axis (exudyn_model/drive.py)."""
    if scenario.hub_drive is not None:
        return scenario.hub_drive.angle_rate_accel(0.0)[1] * scenario.hub_drive.axis_B
    ini = scenario.initial
    conv = scenario.attitude.convention
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv)
    rates = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    w_B = euler_rate_matrix(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv) @ rates
    return w_B + C_BO @ np.array([0.0, 0.0, float(scenario.orbit.kepler.true_anomaly_rate_radps(0.0))])


def initial_state(scenario: Scenario) -> ModelState:
    """Attitude and rates from scenario.initial, booms in their initial shape, system CM at rest at the origin."""
    kep = scenario.orbit.kepler
    ini = scenario.initial
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, scenario.attitude.convention)
    A = (C_BO @ kep.dcm_orbital_from_inertial(0.0)).T
    omega_N = A @ initial_omega_B(scenario)
    hub = HubState(np.zeros(3), A, np.zeros(3), omega_N)
    meshes = []
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        le, lengths = initial_layout(b, options_of(scenario).elements_per_boom)
        s = arc_positions(lengths)
        pos_B, slope_B, _ = initial_shape_B(b, s)
        a = np.array(b.attach_m)
        U = b.profile.rate_at(0.0)
        rN = (a + pos_B) @ A.T
        slN = slope_B @ A.T
        q = np.hstack((rN, slN))
        # docs/conventions.md: the material moves at U along the undeformed boom axis relative to the hub (no y_i,
        # z_i component; uniform, hence inextensible); the root node is the clamp and moves with the hub
        v = cross(omega_N, rN) + U * (A @ b.axes_B[0])
        vs = cross(omega_N, slN)
        v[0] = cross(omega_N, rN[0])
        meshes.append(BoomMesh(i, b, le, q, np.hstack((v, vs)), lengths))
    state = ModelState(0.0, hub, meshes)
    M, S, P, _ = momentum(scenario, state, hub_mass_properties(scenario, 0.0), 0.0)
    dr, dv = S / M, P / M
    hub.r = hub.r - dr
    hub.v = hub.v - dv
    for m in meshes:
        m.q[:, :3] -= dr
        m.qd[:, :3] -= dv
    return state


def newton_absolute_tolerance(scenario: Scenario, EA: dict[int, float]) -> tuple[float, float]:
    """Newton's absolute tolerance for this model [N] and the generalised force it is scaled by [N].

    Exudyn's Newton iteration stops when ``|r| <= relativeTolerance |r_0|`` or ``|r| <= absoluteTolerance``, ``r``
    the whole residual vector (the ODE2 residual ``M a - f + C_q^T lambda`` in generalised forces and the constraint
    equations, one L2 norm) and ``r_0`` its value at the predicted start of the step (Exudyn's
    ``CSolverBase::Newton`` and ``CSolverImplicitSecondOrderTimeInt::ComputeNewtonResidual``). The norm cannot fall
    below round-off, ~1e-16 times the largest terms in it. Two such terms are known:

    * for a spinning hub, the gyroscopic terms of its Euler-parameter equations, ``F = J_max |omega_BN(0)|^2``
      (J_max the largest principal inertia of the hub body about O_0; the initial rate is the estimate, as for the
      spin rule): the residual stalled at 1.5e-7 to 2e-7 N, 1.6e-16 F, for J = 1e9 kg m^2 at 1.1 rad/s;
    * the cable's axial force ``EA eps r'``, whose strain ``eps`` is a difference of O(1) numbers: ``F = EA`` (the
      largest EA used): at EA = 1e7 N (the literature cases) the residual stalled between 3e-8 and 5e-8 N.

    The axial floor grows with the elements per boom ``n`` above the default 8: the slope of an element is a
    difference of nodal positions of the boom's reach over its length (a relative round-off of ~n 1e-16 per
    coordinate), summed into one L2 norm over ~sqrt(n) more coordinates, so the axial force counts
    ``EA (n / 8)^1.5`` (measured on ``gg_pitch_impulse_fixed_flexible``, EA = 1e5 N: the residual stalled in
    (1e-8, 2e-8] N at 64 elements, in (2e-8, 4e-8] N at 96 and 128, so the configured 1e-8 N failed the first
    step from 64 elements on; the factor gives 2.3e-8 and 6.4e-8 N, and is 1 up to 8 elements).

    The tolerance is ``max(newton_absolute_tolerance, 1e-14 F)`` over both (``EA``: the axial stiffness used per
    flexible boom, :func:`_stiffness`): about 60 floors of the hub terms and 3 of the axial ones, never tighter than
    configured; the configured 1e-8 N for every library scenario but the EA = 1e7 N literature cases (1e-7 N).
    """
    J = float(np.linalg.eigvalsh(hub_mass_properties(scenario, 0.0).inertia_ref_B).max())
    w = float(np.linalg.norm(initial_omega_B(scenario)))
    n = options_of(scenario).elements_per_boom
    axial = max(EA.values(), default=0.0) * max(1.0, n / NEWTON_FLOOR_ELEMENTS) ** 1.5
    F = max(J * w * w, axial)
    return max(options_of(scenario).newton_absolute_tolerance, NEWTON_TOLERANCE_PER_FORCE * F), F


def divergence(scenario: Scenario, row: dict[str, float]) -> str | None:
    """Why the output row is a diverged solution (a non-finite value, a tip deflection beyond
    DEFLECTION_LIMIT_FRACTION of the deployed length), or None."""
    bad = [k for k, v in row.items() if not math.isfinite(v) and not k.startswith("exu_boom")]
    if bad:
        return f"non-finite state ({', '.join(bad[:3])})"
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        n = i + 1
        d = math.hypot(row[f"boom{n}_tip_v_m"], row[f"boom{n}_tip_w_m"])
        L = row[f"boom{n}_length_m"]
        if d > DEFLECTION_LIMIT_FRACTION * L:
            return (
                f"boom {n} ({b.name}) tip deflection {d:.4g} m exceeds {DEFLECTION_LIMIT_FRACTION:.0%} of its"
                f" length {L:.4g} m (the solution diverged)"
            )
    return None


class _Segment:
    """Per-step work of one solver segment: deployment parameters, loads, output sampling, divergence checks.

    The pre-step function is called by Exudyn, which turns any Python exception raised in it into its own ModelError
    (message text only, the original exception is lost). So it catches everything: a KeyboardInterrupt,
    SystemExit or other non-Exception (``interrupt``), an Exudyn error (``exudyn_error``), any other exception
    (``error``, a programming error) and a divergence (``failure``), and then returns False, which ends
    SolveDynamic after the current step as a success; :func:`simulate` raises what was recorded.
    """

    def __init__(
        self,
        scenario: Scenario,
        system: ExudynSystem,
        meshes: list[BoomMesh],
        h: float,
        out_times: NDArray,
        rows: list,
        deploying: bool,
        on_output: Callable[[float], None] | None = None,
        t_start: float | None = None,
        n_steps: int = 0,
    ):
        self.sc = scenario
        self.sys = system
        self.meshes = meshes
        self.h = h
        self.out_times = out_times
        self.rows = rows
        self.deploying = deploying
        self.gravity = scenario.orbit.gravity
        self.last_t = float("nan")
        self.rigid_deploying = deploying and any(b.rigid and not b.profile.is_fixed for b in scenario.booms)
        self.on_output = on_output
        self.interrupt: BaseException | None = None
        self.exudyn_error: Exception | None = None
        self.error: Exception | None = None
        self.failure: tuple[float, str] | None = None  # (time, reason) of a diverged solution
        # per-step arithmetic (exudyn_model/loads.py): time-only quantities tabulated for the n_steps steps from
        # t_start, state-dependent loads on stacked arrays of all booms
        consts = BoomConstants.of(scenario)
        self.schedule = SegmentSchedule(scenario, consts, t_start, h, n_steps) if t_start is not None else None
        self.loads = StateLoads(
            scenario, consts, meshes, system.hub_ref, system.hub_idx, system.boom_idx, system.boom_qref
        )
        self.deploying_meshes = [
            (m, els[0], m.material_length)
            for m, els in zip(meshes, system.boom_elements, strict=True)
            if not m.spec.profile.is_fixed
        ]
        self._mp_lengths: tuple[float, ...] = ()
        self._mp: MassProperties | None = None
        self.drive_joint: HubDriveJoint | None = None  # a driven hub's joint: its torque joins the output rows
        self.tip_bodies = any(b.has_tip_body for b in scenario.booms)
        self.mesh_row = {m.index: j for j, m in enumerate(meshes)}
        # root elements' masses per length of booms with a distribution (set every step; the others keep theirs)
        self.root_mpl = (
            {m.index: float(self.loads.elem_rho[j]) for m, j in zip(meshes, self.loads.root_elem, strict=True)}
            if any(m.spec.distribution is not None for m in meshes)
            else {}
        )

    def _mass_properties(self, t: float) -> MassProperties:
        """The hub body's mass properties at t, computed again only when a boom length changed (never within a
        segment without deployment)."""
        lengths = tuple(float(b.length_m_at(t)) for b in self.sc.booms)
        if lengths != self._mp_lengths:
            self._mp = hub_mass_properties(self.sc, t)
            self._mp_lengths = lengths
        return self._mp

    def record_if_output(self, state: ModelState) -> bool:
        """Append the output row if ``state`` is at the next output time; False (and ``failure`` set, the row not
        kept) if the row is a diverged solution."""
        k = len(self.rows)
        if k < len(self.out_times) and abs(state.t - self.out_times[k]) <= 1e-7 * max(1.0, self.h):
            state.t = float(self.out_times[k])
            row = state_row(self.sc, state, self._mass_properties(state.t))
            reason = divergence(self.sc, row)
            if reason is not None:
                self.failure = (state.t, reason)
                return False
            row.update(drive_torque_columns(self.drive_joint, state.hub.A))
            self.rows.append(row)
            if self.on_output is not None:
                self.on_output(state.t)
        return True

    def prestep(self, mbs: Any, t: float) -> bool:
        """Exudyn's pre-step function: never raises (see the class); False stops the solver."""
        try:
            return self._prestep(mbs, t)
        except Exception as exc:  # noqa: BLE001 - recorded, re-raised by simulate() after SolveDynamic returns
            import exudyn as exu

            interrupt = interrupt_cause(exc)
            if interrupt is not None:
                self.interrupt = interrupt
            elif isinstance(exc, exu.ExudynError):
                self.exudyn_error = exc
            else:
                self.error = exc
            return False
        except BaseException as exc:  # KeyboardInterrupt, SystemExit, a signal handler's exception: not a failure
            self.interrupt = exc
            return False

    def _prestep(self, mbs: Any, t: float) -> bool:
        # Exudyn passes the END time of the coming step; the system holds the state at its start
        self.last_t = t
        h = self.h
        t0 = t - h
        sd = mbs.systemData
        u = np.asarray(sd.GetODE2Coordinates())
        ud = np.asarray(sd.GetODE2Coordinates_t())
        if not (np.isfinite(u).all() and np.isfinite(ud).all()):
            self.failure = (t0, "non-finite state (the solution diverged)")
            return False
        k = len(self.rows)
        at_output = k < len(self.out_times) and abs(t0 - self.out_times[k]) <= 1e-7 * max(1.0, h)
        if at_output and not self.record_if_output(self.sys.read_state(t0, self.meshes, u, ud)):
            return False
        if self.gravity or self.deploying:
            udd = np.asarray(sd.GetODE2Coordinates_tt())
            # loads at the predicted END-of-step state (a start-of-step evaluation lags by a step)
            self._set_loads(mbs, u + h * ud + 0.5 * h * h * udd, ud + h * udd, t, t - 0.5 * h)
        return True

    def apply_initial_loads(self, mbs: Any, t: float) -> None:
        """Loads at the segment start, set before the solver computes its initial accelerations.

        Without them a fresh system starts with zero loads, and generalized-alpha's first velocity update
        (v1 = v0 + h ((1 - gamma) a0 + gamma a1)) loses half a step of every load impulse at each restart: this was
        the whole first-order angular-momentum drift through a deployment (one lost h T / 2 per segment).
        """
        import exudyn as exu

        if not (self.gravity or self.deploying):
            return
        sd = mbs.systemData
        u = np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
        ud = np.asarray(sd.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Initial))
        # these loads belong to the step that follows t (its profile piece)
        self._set_loads(mbs, u, ud, t, t + 0.5 * self.h)

    def _set_loads(self, mbs: Any, u: NDArray, ud: NDArray, t: float, piece_t: float) -> None:
        """All loads of the step ending at t, from the state (u, ud): deployment parameters, inertia of the sliding
        root material, the mechanism's reaction on the hub, and gravity. ``piece_t`` selects the profile piece
        (segments end at rate breakpoints, so a step never straddles one)."""
        tab, k = self.schedule.lookup(t, piece_t)
        sys_ = self.sys
        if self.deploying:
            self._set_deployment_parameters(mbs, tab, k)
        F, T, node_forces, A, r_h = self.loads.compute(
            u,
            ud,
            tab.R[k],
            tab.lengths[k],
            tab.stowed[k],
            tab.rates[k],
            exit_rho=tab.exit_rho[k],
            mechanism=self.deploying and not self.rigid_deploying,
            root_inertia=self.deploying,
            gravity=self.gravity,
        )
        if self.gravity and self.tip_bodies:  # tidal loads of the tip bodies (gravity.tip_body_loads), in Python
            state = self._read_state(t, u, ud)
            views, start = [], 0
            for m in state.meshes:  # node_forces is stacked over the meshes in order: per-mesh views, in place
                views.append(node_forces[start : start + m.q.shape[0]])
                start += m.q.shape[0]
            dF, dT = tip_body_loads(self.sc, r_h, A, state.meshes, views, t, tab.R[k], self.loads.mu)
            F, T = F + dF, T + dT
        if self.rigid_deploying:  # the momentum-based correction of rigid booms needs the whole model state
            dF, dT = self._mechanism_loads(self._read_state(t, u, ud), deployment_at(self.sc, t, piece_t))
            F, T = F + dF, T + dT
        mbs.SetLoadParameter(sys_.lForce, "loadVector", list(F))
        mbs.SetLoadParameter(sys_.lTorque, "loadVector", list(T))
        for obj, fn in zip(sys_.gen_objects, node_forces, strict=True):
            mbs.SetObjectParameter(obj, "forceVector", fn)

    def _read_state(self, t: float, u: NDArray, ud: NDArray) -> ModelState:
        """The model state of (u, ud), on copies of the meshes (the segment's own meshes stay the solver's)."""
        meshes = [BoomMesh(m.index, m.spec, m.element_length, m.q, m.qd, list(m.lengths)) for m in self.meshes]
        return self.sys.read_state(t, meshes, u, ud)

    def _set_deployment_parameters(self, mbs: Any, tab: SegmentSchedule, k: int) -> None:
        """L(t) on the root elements, stowed mass and rigid booms on the hub body (row k of the schedule)."""
        lengths = tab.lengths[k]
        changed = False
        for m, el, material in self.deploying_meshes:
            lr = float(lengths[m.index]) - material
            if lr != m.lengths[0]:
                m.lengths[0] = lr
                mbs.SetObjectParameter(el, "length", lr)
                if m.spec.distribution is not None:  # the root element's material changes as it grows
                    ru = root_update(m.spec, material, lr)
                    self.root_mpl[m.index] = ru.mass_per_length
                    mbs.SetObjectParameter(el, "massPerLength", ru.mass_per_length)
                    mbs.SetObjectParameter(el, "bendingStiffness", ru.bending_stiffness)
                    obj = self.sys.material_mass_objects[m.index][0]
                    row = self.mesh_row[m.index]
                    mbs.SetObjectParameter(obj, "massMatrix", ru.dM)
                    mbs.SetObjectParameter(obj, "stiffnessMatrix", ru.dK)
                    mbs.SetObjectParameter(obj, "forceVector", -ru.dK @ self.sys.boom_qref[row][:2].reshape(12))
                    self.loads.set_root_quadrature(row, material, lr, ru)
                changed = True
        if changed:
            self.loads.set_root_lengths(
                np.array([m.lengths[0] for m in self.meshes]),
                np.array([self.root_mpl[m.index] for m in self.meshes]) if self.root_mpl else None,
            )
        oH = self.sys.oH
        mbs.SetObjectParameter(oH, "mass", float(tab.mass[k]))
        mbs.SetObjectParameter(oH, "inertia", list(tab.inertia6[k]))
        mbs.SetObjectParameter(oH, "centerOfMass", list(tab.com[k]))

    def _mechanism_loads(self, state: ModelState, dep: Deployment) -> tuple[NDArray, NDArray]:
        """Force and torque (about O_0) of the deployment mechanisms on the hub (docs/exudyn-model.md).

        Flexible boom: the material leaves the hub body (as a point mass at O_i, with the hub's velocity) and enters
        the boom moving at U relative to it; the mechanism that pushes it out reacts on the hub with the thrust
        -rho U^2 e_i at O_i. Rigid boom: part of the hub body, its growth redistributes mass within the body at
        fixed body velocity and its sliding material carries momentum, so the correction is -(dP/dp) p' of the hub
        body with the rigid lengths changed (central difference about the end of the step, exact on a linear piece
        of the profile), plus the Coriolis reaction of the sliding material (its momentum turns with the body).
        """
        A = state.hub.A
        F = np.zeros(3)
        T = np.zeros(3)
        for b_i, (b, U) in enumerate(zip(self.sc.booms, dep.rates_mps, strict=True)):
            if b.rigid or U == 0.0:
                continue
            f = -float(exit_density(b, dep.lengths_m[b_i])) * U * U * (A @ np.array(b.direction))
            F += f
            T += cross(A @ np.array(b.attach_m), f)
        if self.rigid_deploying:
            h = self.h
            rigid = tuple(b.rigid for b in self.sc.booms)
            da, db = dep.shifted(-0.5 * h, only=rigid), dep.shifted(0.5 * h, only=rigid)
            _, _, P0, H0 = momentum(self.sc, state, hub_mass_properties(self.sc, da), da)
            _, _, P1, H1 = momentum(self.sc, state, hub_mass_properties(self.sc, db), db)
            dP, dH = P1 - P0, H1 - H0
            F = F - dP / h
            T = T + (-dH + cross(state.hub.r, dP)) / h  # moment about the origin is -dH/dt
            # the sliding material's momentum P_f = A p_f (and H_f) also turns with the body: its rate at fixed
            # parameters, omega x P_f (Coriolis), is no force of the body's equations either
            Pf_B, Hf_B = rigid_flow_momentum_B(self.sc, dep)
            P_f = A @ Pf_B
            w = state.hub.omega_N
            F = F - cross(w, P_f)
            T = T - cross(state.hub.v, P_f) - cross(w, A @ Hf_B)
        return F, T


def _split_and_change_rates(
    scenario: Scenario,
    state: ModelState,
    t: float,
    rates: tuple[float, ...],
    events: list[dict[str, float]] | None = None,
) -> tuple[float, ...]:
    """Between segments: split root elements that reached 2 l_e, then apply deployment-rate jumps at t.

    A split gives the new node the material velocity (``BoomMesh.split_root``), a rate jump dU the inextensible
    boom's impulsive velocity change (``BoomMesh.change_deployment_rate``). The momentum and angular momentum the new
    state differs by are appended to ``events`` (|dP| in N s; |dH| / |H|), and with the option
    ``momentum_projection`` (the default) returned to the whole model (``restore_momentum``), so that they are kept
    exactly. Returns the rates the state moves with from t on.
    """
    meshes = state.meshes
    now = deployment_at(scenario, t)
    splitting = any(needs_split(m, t) for m in meshes)
    jumps = [u1 - u0 for u0, u1 in zip(rates, now.rates_mps, strict=True)]
    if not splitting and not any(jumps):
        return rates
    before = Deployment(now.lengths_m, rates)
    mp_t = hub_mass_properties(scenario, before)
    _, _, P_before, H_before = momentum(scenario, state, mp_t, before)
    splits = 0
    for m in meshes:
        while needs_split(m, t):
            m.split_root(rates[m.index])
            splits += 1
        if jumps[m.index]:
            m.change_deployment_rate(jumps[m.index])
    _, _, P_after, H_after = momentum(scenario, state, mp_t, now)
    h_scale = float(np.linalg.norm(H_before))
    (events if events is not None else []).append(
        {
            "t_s": float(t),
            "splits": float(splits),
            "rate_jump": float(any(jumps)),
            "dP_Ns": float(np.linalg.norm(P_after - P_before)),
            "dH_rel": float(np.linalg.norm(H_after - H_before) / h_scale) if h_scale > 0.0 else 0.0,
        }
    )
    if scenario.hub_drive is None and any(jumps):
        # a rate jump is the mechanism's impulse, reacting on the hub at O_i (not on the whole model): the hub, with
        # the booms' root nodes and their axial motion, takes what the booms' jump changed (hub_takes_momentum);
        # this is the physics (the reference model's M du = f_U dU), not a projection
        hub_takes_momentum(scenario, state, mp_t, now, P_before, H_before)
    elif options_of(scenario).momentum_projection:
        if scenario.hub_drive is None:
            restore_momentum(scenario, state, mp_t, now, P_before, H_before)
        else:  # the drive takes the angular reaction: restore P only (exudyn_model/drive.py)
            restore_linear_momentum(scenario, state, mp_t, now, P_before)
    return now.rates_mps


def _plan(scenario: Scenario, EI: dict[int, float]) -> NDArray:
    """Step size of every output interval."""
    step = _interval_step(scenario, EI)
    return np.array([step(float(t)) for t in scenario.times_s()[:-1]])


def _interval_step(scenario: Scenario, EI: dict[int, float]) -> Callable[[float], float]:
    """The step of the output interval starting at t (``deployment.step_for_interval`` with the run's spin rate)."""
    spin = float(np.linalg.norm(initial_omega_B(scenario)))  # once, not per interval
    spin = max(spin, max_drive_rate_radps(scenario))  # a driven hub spins at the drive's rates
    if scenario.hub_torque is not None:  # a commanded torque may spin the hub up: the rate it adds (an estimate)
        spin += commanded_rate_estimate_radps(scenario, hub_mass_properties(scenario, 0.0).inertia_cm_B)
    opt = options_of(scenario)
    return lambda t: step_for_interval(scenario, t, EI, spin, opt)


#: the cost estimate's constants (seconds, the 2-core machine; fitted to the paper suite's runs, within ~40 %): per
#: time step (solver, hub, pre-step callback) and per time step and ANCF element
COST_PER_STEP_S = 3.0e-4
COST_PER_STEP_ELEMENT_S = 3.0e-5


def estimate_cost_s(scenario: Scenario) -> float:
    """Rough wall time of a run (``ModelSpec.cost_estimate_s``, scheduling only), from the step plan, which is known
    before the run, and the fully deployed mesh. The plan is evaluated by bisection of the output intervals, only
    where the step changes (the deployment phases): the whole plan of a 1371-row run takes ~0.1 s, in the client,
    before any run starts."""
    _, EI = _stiffness(scenario)
    step = _interval_step(scenario, EI)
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
    elements = sum(0 if b.rigid else options_of(scenario).elements_per_boom for b in scenario.booms)
    return total * (COST_PER_STEP_S + COST_PER_STEP_ELEMENT_S * elements)


_USER_FUNCTION_EXCEPTION = re.compile(r"USER FUNCTION[^\n]*\n(\w+):")


def _interrupt_in_message(exc: Exception) -> BaseException | None:
    """A KeyboardInterrupt or SystemExit that Exudyn turned into its ModelError, from the message text.

    Only for a signal that reached Python in the pre-step function before its ``try`` took over; Exudyn keeps the
    exception's type name and message as text (``Error in Python USER FUNCTION '...':\nKeyboardInterrupt: ...``)."""
    m = _USER_FUNCTION_EXCEPTION.search(str(exc))
    if m is None:
        return None
    return {"KeyboardInterrupt": KeyboardInterrupt, "SystemExit": SystemExit}.get(m.group(1), lambda: None)()


def _solver_failure(system: ExudynSystem) -> str:
    """What went wrong in a SolveDynamic that raised: the linear solve or the Newton iteration."""
    solver = system.mbs.sys.get("dynamicSolver") if hasattr(system.mbs, "sys") else None
    try:
        if solver is not None and solver.conv.linearSolverFailed:
            return "linear solver failure (singular system Jacobian)"
    except AttributeError:  # pragma: no cover - older Exudyn
        pass
    return "Newton failure"


def simulate(scenario: Scenario, *, progress: bool = False) -> pd.DataFrame:
    """Run the Exudyn model of ``scenario`` and return its trajectory (schema of scenarios.trajectory).

    ``progress``: show a progress bar over simulated time (tqdm, removed when done). A failure raises
    :class:`ExudynModelError` with ``t_s`` and ``partial`` (docs/trajectory.md, "Model failures"); a
    KeyboardInterrupt or SystemExit, also one raised while Exudyn is solving, propagates unchanged.
    """
    import exudyn as exu
    import exudyn.solver as exu_solver

    wall0 = time.perf_counter()
    opt = options_of(scenario)
    alloc_warning = exu_solver.solverCheckMemoryAllocationsThreshold
    EA, EI = _stiffness(scenario)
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
    h_plan = _plan(scenario, EI)
    abs_tol, F_char = newton_absolute_tolerance(scenario, EA)
    dt_out = scenario.output.step_s
    state = initial_state(scenario)
    A0_drive = state.hub.A.copy()  # a driven hub turns from its attitude at t = 0
    drive_joint: HubDriveJoint | None = None
    meshes = state.meshes
    deploying_any = any(not b.profile.is_fixed for b in scenario.booms)
    rows: list[dict[str, float]] = []
    n_segments = 0
    n_steps = 0
    t = 0.0
    T_end = float(out_times[-1])
    breakpoints = sorted(
        {tb for b in scenario.booms for tb in b.profile.breakpoints_s if 0.0 < tb < T_end}
        | torque_breakpoints(scenario, T_end)  # a commanded torque's entries: each segment has one piece of it
    )
    rates = deployment_at(scenario, 0.0).rates_mps  # the rates the model state moves with
    momentum_events: list[dict[str, float]] = []  # each split / rate jump's momentum change before any projection

    def frame() -> pd.DataFrame:
        """The rows so far as a schema frame with its metadata (the whole run, or the partial one of a failure)."""
        df = pd.DataFrame(rows)
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
        settings: dict[str, Any] = asdict(opt)
        settings.update(
            {
                "exudyn_version": exu.__version__,
                "segments": n_segments,
                "steps": n_steps,
                "step_min_s": float(h_plan.min()),
                "step_max_s": float(h_plan.max()),
                "axial_stiffness_used_N": {f"boom{i + 1}": v for i, v in EA.items()},
                "newton_absolute_tolerance_used": abs_tol,
                "newton_residual_force_scale_N": F_char,
                "momentum_events": list(momentum_events),
            }
        )
        df.attrs.update(trajectory.metadata(scenario, "exudyn", settings, time.perf_counter() - wall0))
        return df

    def failure(reason: str, t_fail: float, cause: BaseException | None = None, detail: str = "") -> ExudynModelError:
        err = ExudynModelError(
            f"Exudyn model, scenario {scenario.name!r}: {reason} at t = {t_fail:.6g} s{detail}",
            float(t_fail),
            frame() if rows else None,
        )
        err.__cause__ = cause
        return err

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=T_end, unit="s", desc=f"exudyn {scenario.name}", leave=False)

    def on_output(t_out: float) -> None:
        if bar is not None:
            bar.update(t_out - bar.n)

    system = None
    h = float(h_plan[0])
    try:
        while t < T_end - 1e-9 * T_end:
            rates = _split_and_change_rates(scenario, state, t, rates, momentum_events)
            k = min(int(math.floor(t / dt_out + 1e-9)), len(h_plan) - 1)
            h = float(h_plan[k])
            # segment: same step over the following output intervals, up to the next split or rate breakpoint; a
            # segment that starts off the output grid (at a breakpoint) ends at the next output time
            steps_from_output = (t - float(out_times[k])) / h
            on_grid = abs(steps_from_output - round(steps_from_output)) < 1e-6
            k_end = k + 1
            while on_grid and k_end < len(h_plan) and h_plan[k_end] == h:
                k_end += 1
            t_seg = min(float(out_times[k_end]), T_end)
            for m in meshes:
                ts = split_time_s(m)
                if ts < t_seg:
                    t_grid = t + math.ceil((ts - t) / h - 1e-9) * h
                    t_seg = min(t_seg, max(t_grid, t + h))
            next_break = next((tb for tb in breakpoints if tb > t + 1e-9 * max(1.0, t)), math.inf)
            if next_break < t_seg:
                # up to the last output time before the breakpoint on the planned grid, then one short segment to it
                before = out_times[(out_times > t + 1e-9 * max(1.0, t)) & (out_times <= next_break)]
                t_seg = float(before[-1]) if before.size else next_break
            n = max(int(math.ceil((t_seg - t) / h - 1e-6)), 1)
            h = (t_seg - t) / n  # = the planned step unless the segment ends off its grid (a breakpoint)
            deploying = deploying_any and any(
                not b.profile.is_fixed and b.profile.t_s[0] < t_seg and t < b.profile.t_s[-1] for b in scenario.booms
            )
            try:
                system = ExudynSystem(scenario, ModelState(t, state.hub, meshes), EA, EI)
                seg = _Segment(scenario, system, meshes, h, out_times, rows, deploying, on_output, t, n)
                if scenario.hub_drive is not None:
                    drive_joint = seg.drive_joint = HubDriveJoint(system, scenario.hub_drive, A0_drive)
                if scenario.hub_torque is not None:
                    CommandedTorque(system, scenario.hub_torque, t, t_seg)
                system.mbs.SetPreStepUserFunction(seg.prestep)
                seg.apply_initial_loads(system.mbs, t)
            except exu.ExudynError as exc:
                raise failure("Exudyn refused the system", t, exc, f": {type(exc).__name__}: {exc}") from exc
            sims = exu.SimulationSettings()
            ti = sims.timeIntegration
            ti.startTime = t
            ti.endTime = t_seg
            ti.numberOfSteps = n
            ti.verboseMode = 0
            ti.adaptiveStep = False  # a reduced step would leave the output grid; fail loudly instead
            ti.generalizedAlpha.spectralRadius = opt.spectral_radius
            # one Jacobian per step, its iterations reusing it (docs/exudyn-model.md, "Modified Newton at a tighter
            # tolerance"); kept across steps it needs ~8 iterations, slower than full Newton
            ti.newton.useModifiedNewton = opt.modified_newton
            ti.newton.modifiedNewtonJacUpdatePerStep = opt.modified_newton
            ti.newton.relativeTolerance = opt.newton_relative_tolerance
            ti.newton.absoluteTolerance = abs_tol
            ti.reuseConstantMassMatrix = not deploying  # else a changed element length is silently ignored
            sims.solution.file.write = False
            sims.linearSolver.solverType = getattr(exu.LinearSolverType, opt.linear_solver)
            sims.linearSolver.reuseAnalyzedPattern = True  # same sparsity pattern every step of a segment
            solver_exc: Exception | None = None
            try:
                # Exudyn warns of "memory allocations in every time step" when they outnumber its Newton iterations,
                # as they do with one Jacobian per step: the loads the pre-step function sets every step, known and
                # harmless (docs/exudyn-model.md, "Modified Newton at a tighter tolerance"). Its public threshold
                # (exudyn.solver.solverCheckMemoryAllocationsThreshold) is raised for the call only
                exu_solver.solverCheckMemoryAllocationsThreshold = math.inf if opt.modified_newton else alloc_warning
                system.mbs.SolveDynamic(sims, showHints=False)
            except Exception as exc:  # noqa: BLE001 - Exudyn raises its own SolverError / ModelError / RuntimeError
                solver_exc = exc
            finally:
                exu_solver.solverCheckMemoryAllocationsThreshold = alloc_warning
            # what the pre-step function recorded comes first: it is why the solver stopped
            if seg.interrupt is not None:
                raise seg.interrupt
            if solver_exc is not None:
                interrupt = _interrupt_in_message(solver_exc)
                if interrupt is not None:
                    raise interrupt from solver_exc
            if seg.error is not None:
                raise seg.error  # a programming error in the model's per-step code, not a model failure
            t_fail = seg.last_t if math.isfinite(seg.last_t) else t
            if seg.failure is not None:
                raise failure(seg.failure[1], seg.failure[0])
            if seg.exudyn_error is not None:
                exc = seg.exudyn_error
                raise failure("Exudyn error in the pre-step function", t_fail, exc, f": {type(exc).__name__}: {exc}")
            if solver_exc is not None:
                raise failure(
                    f"Exudyn {_solver_failure(system)}",
                    t_fail,
                    solver_exc,
                    f" (segment {t:.6g}-{t_seg:.6g} s, h = {h:.4g} s)",
                )
            t_reached = float(system.mbs.systemData.GetTime())
            if abs(t_reached - t_seg) > 1e-9 * max(1.0, t_seg):
                raise failure("Exudyn stopped early", t_reached, None, f" (segment end {t_seg:.6g} s)")
            state = system.read_state(t_seg, meshes)
            n_segments += 1
            n_steps += n
            t = t_seg
        seg_final = _Segment(scenario, system, meshes, h, out_times, rows, False, on_output)
        seg_final.drive_joint = drive_joint
        if not seg_final.record_if_output(state) and seg_final.failure is not None:
            raise failure(seg_final.failure[1], seg_final.failure[0])
    except Exception as exc:
        interrupt = interrupt_cause(exc)
        if interrupt is not None:  # an interrupt that some C++ call turned into another exception
            raise interrupt from None
        raise
    finally:
        if bar is not None:
            bar.close()
    if len(rows) != len(out_times):
        raise failure(f"internal: {len(rows)} output rows for {len(out_times)} output times", t)
    df = frame()
    trajectory.validate(df, scenario, extra_prefix=EXTRA_PREFIX)
    return df
