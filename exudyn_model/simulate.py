"""Driver: initial state, solver segments, per-step loads and the emerging-material momentum correction.

See docs/exudyn-model.md for the model; the public entry point is :func:`simulate`.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from exudyn_model.deployment import needs_split, root_length, split_time_s, step_for_interval
from exudyn_model.gravity import element_loads, inertia_torque, point_loads, rigid_line_loads
from exudyn_model.hub import hub_mass_properties
from exudyn_model.kinematics import cross, ep_to_matrix
from exudyn_model.mesh import BoomMesh, arc_positions, initial_layout, initial_shape_B
from exudyn_model.outputs import state_row
from exudyn_model.system import ExudynSystem, HubState, ModelState, momentum
from scenarios import trajectory
from scenarios.frames import dcm_body_from_orbital, euler_rate_matrix
from scenarios.schema import Scenario


class ExudynModelError(RuntimeError):
    """The Exudyn model cannot run this scenario or its solver failed; the message names the time."""


def _stiffness(scenario: Scenario) -> tuple[dict[int, float], dict[int, float]]:
    EA: dict[int, float] = {}
    EI: dict[int, float] = {}
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        if not math.isclose(b.bending_stiffness_v_Nm2, b.bending_stiffness_w_Nm2, rel_tol=1e-12):
            raise ExudynModelError(
                f"booms[{i + 1}].bending_stiffness_v_Nm2: Exudyn's ObjectANCFCable has one isotropic bending stiffness;"
                f" v ({b.bending_stiffness_v_Nm2}) and w ({b.bending_stiffness_w_Nm2}) differ"
            )
        EI[i] = b.bending_stiffness_v_Nm2
        EA[i] = scenario.exudyn.axial_stiffness_N if scenario.exudyn.axial_stiffness_N else b.axial_stiffness_N
    return EA, EI


def initial_omega_B(scenario: Scenario) -> NDArray:
    """Inertial angular velocity of the hub at t = 0, hub axes, from the angle rates (docs/conventions.md)."""
    ini = scenario.initial
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad)
    rates = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    w_B = euler_rate_matrix(ini.roll_rad, ini.yaw_rad, ini.pitch_rad) @ rates
    return w_B + C_BO @ np.array([0.0, 0.0, float(scenario.orbit.kepler.true_anomaly_rate_radps(0.0))])


def initial_state(scenario: Scenario) -> ModelState:
    """Attitude and rates from scenario.initial, booms in their initial shape, system CM at rest at the origin."""
    kep = scenario.orbit.kepler
    ini = scenario.initial
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad)
    A = (C_BO @ kep.dcm_orbital_from_inertial(0.0)).T
    omega_N = A @ initial_omega_B(scenario)
    hub = HubState(np.zeros(3), A, np.zeros(3), omega_N)
    meshes = []
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        le, lengths = initial_layout(b, scenario.exudyn.elements_per_boom)
        s = arc_positions(lengths)
        pos_B, slope_B, curv_B = initial_shape_B(b, s)
        a = np.array(b.attach_m)
        U = b.profile.rate_at(0.0)
        rN = (a + pos_B) @ A.T
        slN = slope_B @ A.T
        q = np.hstack((rN, slN))
        # material moves along its own tangent at U relative to the hub: zero transverse relative velocity
        v = cross(omega_N, rN) + U * slN
        vs = cross(omega_N, slN) + U * (curv_B @ A.T)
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


class _Segment:
    """Per-step work of one solver segment: deployment parameters, loads, output sampling."""

    def __init__(
        self,
        scenario: Scenario,
        system: ExudynSystem,
        meshes: list[BoomMesh],
        h: float,
        out_times: NDArray,
        rows: list,
        deploying: bool,
    ):
        self.sc = scenario
        self.sys = system
        self.meshes = meshes
        self.h = h
        self.out_times = out_times
        self.rows = rows
        self.deploying = deploying
        self.kep = scenario.orbit.kepler
        self.mu = scenario.orbit.mu_m3ps2
        self.gravity = scenario.orbit.gravity
        self.last_t = float("nan")
        self.F_corr = np.zeros(3)
        self.T_corr = np.zeros(3)

    def record_if_output(self, state: ModelState) -> None:
        k = len(self.rows)
        if k < len(self.out_times) and abs(state.t - self.out_times[k]) <= 1e-7 * max(1.0, self.h):
            state.t = float(self.out_times[k])
            self.rows.append(state_row(self.sc, state))

    def prestep(self, mbs: Any, t: float) -> bool:
        # Exudyn passes the END time of the coming step; the system holds the state at its start
        self.last_t = t
        h = self.h
        t0 = t - h
        sd = mbs.systemData
        u = np.asarray(sd.GetODE2Coordinates())
        ud = np.asarray(sd.GetODE2Coordinates_t())
        k = len(self.rows)
        at_output = k < len(self.out_times) and abs(t0 - self.out_times[k]) <= 1e-7 * max(1.0, h)
        if at_output:
            self.record_if_output(self.sys.read_state(t0, self.meshes, u, ud))
        udd = np.asarray(sd.GetODE2Coordinates_tt()) if (self.gravity or self.deploying) else None
        if self.deploying:
            self._deploy(mbs, u, ud, udd, t0, t)
        if self.gravity:
            self._gravity(mbs, u + h * ud + 0.5 * h * h * udd, t)
        elif self.deploying:
            mbs.SetLoadParameter(self.sys.lForce, "loadVector", list(self.F_corr))
            mbs.SetLoadParameter(self.sys.lTorque, "loadVector", list(self.T_corr))
        return True

    def apply_initial_loads(self, mbs: Any, t: float) -> None:
        """Loads at the segment start, set before the solver computes its initial accelerations.

        Without them a fresh system starts with zero loads, and generalized-alpha's first velocity update
        (v1 = v0 + h ((1 - gamma) a0 + gamma a1)) loses half a step of every load impulse at each restart: this was
        the whole first-order angular-momentum drift through a deployment (one lost h T / 2 per segment).
        """
        import exudyn as exu

        sd = mbs.systemData
        u = np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
        ud = np.asarray(sd.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Initial))
        if self.deploying:
            self._deploy(mbs, u, ud, np.zeros_like(u), t - self.h, t, predict=False)
        if self.gravity:
            self._gravity(mbs, u, t)
        elif self.deploying:
            mbs.SetLoadParameter(self.sys.lForce, "loadVector", list(self.F_corr))
            mbs.SetLoadParameter(self.sys.lTorque, "loadVector", list(self.T_corr))

    def _deploy(
        self, mbs: Any, u: NDArray, ud: NDArray, udd: NDArray, t0: float, t: float, predict: bool = True
    ) -> None:
        """Set L(t) on the root elements and the hub's stowed mass; cancel the momentum the parameter change creates.

        Changing the root element length and the hub mass at fixed nodal velocities changes the model's momentum
        and angular momentum; the transfer of material from stowed to deployed is internal (the deployment
        mechanism), so the rate of that change, -(dP/dt, dH/dt)_params, is applied back on the hub as a force and
        torque (docs/exudyn-model.md).
        """
        for m, els in zip(self.meshes, self.sys.boom_elements, strict=True):
            if m.spec.profile.is_fixed:
                continue
            lr = root_length(m, t)
            if lr != m.lengths[0]:
                m.lengths[0] = lr
                mbs.SetObjectParameter(els[0], "length", lr)
        mp_new = hub_mass_properties(self.sc, t)
        self.sys.mp = mp_new
        oH = self.sys.oH
        mbs.SetObjectParameter(oH, "mass", mp_new.mass)
        mbs.SetObjectParameter(oH, "inertia", mp_new.exudyn_inertia())
        mbs.SetObjectParameter(oH, "centerOfMass", list(mp_new.com_B))
        h = self.h
        # central difference of the parameter change about the end of the step, at the predicted end state:
        # Exudyn holds the parameters of time t over the whole step (t - h, t]; a one-sided difference at the
        # start of the step leaves an O(h) error in H (measured 0.7 % through the rigid deployment at h = 2 s).
        ta, tb = t - 0.5 * h, t + 0.5 * h
        uu, uv = (u + h * ud + 0.5 * h * h * udd, ud + h * udd) if predict else (u, ud)
        saved = [(m.q, m.qd, list(m.lengths)) for m in self.meshes]
        state = self.sys.read_state(t, self.meshes, uu, uv)
        la = [self._lengths_at(m, ta) for m in self.meshes]
        lb = [self._lengths_at(m, tb) for m in self.meshes]
        _, _, P0, H0 = momentum(self.sc, state, hub_mass_properties(self.sc, ta), ta, la)
        _, _, P1, H1 = momentum(self.sc, state, hub_mass_properties(self.sc, tb), tb, lb)
        for m, (q, qd, ls) in zip(self.meshes, saved, strict=True):
            m.q, m.qd, m.lengths = q, qd, ls
        dP, dH = P1 - P0, H1 - H0
        dt = tb - ta
        self.F_corr = -dP / dt
        self.T_corr = (-dH + cross(state.hub.r, dP)) / dt  # moment about the origin is -dH/dt

    @staticmethod
    def _lengths_at(m: BoomMesh, t: float) -> list[float]:
        return [root_length(m, t)] + list(m.lengths[1:])

    def _gravity(self, mbs: Any, u_pred: NDArray, t: float) -> None:
        """Tidal loads evaluated at the predicted END-of-step configuration (a start-of-step evaluation lags)."""
        R = self.kep.state_N(t)[0]
        mu = self.mu
        x = self.sys.hub_ref + u_pred[self.sys.hub_idx]
        r_h = x[:3]
        A = ep_to_matrix(x[3:])
        hub = self.sc.hub
        F, T = point_loads(hub.mass_kg, r_h, r_h, R, mu)
        T = T + inertia_torque(A @ hub.inertia @ A.T, r_h, R, mu)
        for b in self.sc.booms:
            a_N = r_h + A @ np.array(b.attach_m)
            L = float(b.length_m_at(t))
            ms = b.density_kgpm * (b.length_final_m - L)
            if ms > 0.0:
                dF, dT = point_loads(ms, a_N, r_h, R, mu)
                F, T = F + dF, T + dT
            if b.rigid and L > 0.0:
                dF, dT = rigid_line_loads(a_N, A @ np.array(b.direction), L, b.density_kgpm, r_h, R, mu)
                F, T = F + dF, T + dT
        mbs.SetLoadParameter(self.sys.lForce, "loadVector", list(F + self.F_corr))
        mbs.SetLoadParameter(self.sys.lTorque, "loadVector", list(T + self.T_corr))
        if self.sys.gen_objects:
            f = []
            for m, idx, qref in zip(self.meshes, self.sys.boom_idx, self.sys.boom_qref, strict=True):
                qp = qref + u_pred[idx]
                ec = np.stack((qp[:-1, :3], qp[:-1, 3:], qp[1:, :3], qp[1:, 3:]), axis=1)
                f.append(element_loads(ec, np.asarray(m.lengths), m.spec.density_kgpm, R, mu))
            for obj, fn in zip(self.sys.gen_objects, np.concatenate(f), strict=True):
                mbs.SetObjectParameter(obj, "forceVector", fn)


def _plan(scenario: Scenario, EI: dict[int, float]) -> NDArray:
    """Step size of every output interval."""
    out = scenario.times_s()
    spin = float(np.linalg.norm(initial_omega_B(scenario)))  # once, not per interval
    return np.array([step_for_interval(scenario, float(t), EI, spin) for t in out[:-1]])


def simulate(scenario: Scenario) -> pd.DataFrame:
    """Run the Exudyn model of ``scenario`` and return its trajectory (schema of scenarios.trajectory)."""
    import exudyn as exu

    wall0 = time.perf_counter()
    opt = scenario.exudyn
    EA, EI = _stiffness(scenario)
    out_times = scenario.times_s()
    if len(out_times) < 2:
        raise ExudynModelError("output grid needs at least two times")
    h_plan = _plan(scenario, EI)
    dt_out = scenario.output.step_s
    state = initial_state(scenario)
    meshes = state.meshes
    deploying_any = any(not b.profile.is_fixed for b in scenario.booms)
    rows: list[dict[str, float]] = []
    n_segments = 0
    n_steps = 0
    t = 0.0
    T_end = float(out_times[-1])
    while t < T_end - 1e-9 * T_end:
        for m in meshes:
            while needs_split(m, t):
                m.split_root()  # exact: shape and velocity field unchanged (tests/test_exudyn_deployment.py)
        k = min(int(math.floor(t / dt_out + 1e-9)), len(h_plan) - 1)
        h = float(h_plan[k])
        # segment: same step over the following output intervals, up to the next split
        k_end = k + 1
        while k_end < len(h_plan) and h_plan[k_end] == h:
            k_end += 1
        t_seg = min(float(out_times[k_end]), T_end)
        for m in meshes:
            ts = split_time_s(m)
            if ts < t_seg:
                t_grid = t + math.ceil((ts - t) / h - 1e-9) * h
                t_seg = min(t_seg, max(t_grid, t + h))
        n = int(round((t_seg - t) / h))
        t_seg = t + n * h
        deploying = deploying_any and any(
            not b.profile.is_fixed and b.profile.t_s[0] < t_seg and t < b.profile.t_s[-1] for b in scenario.booms
        )
        system = ExudynSystem(scenario, ModelState(t, state.hub, meshes), EA, EI)
        seg = _Segment(scenario, system, meshes, h, out_times, rows, deploying)
        system.mbs.SetPreStepUserFunction(seg.prestep)
        seg.apply_initial_loads(system.mbs, t)
        sims = exu.SimulationSettings()
        ti = sims.timeIntegration
        ti.startTime = t
        ti.endTime = t_seg
        ti.numberOfSteps = n
        ti.verboseMode = 0
        ti.adaptiveStep = False  # a reduced step would leave the output grid; fail loudly instead
        ti.generalizedAlpha.spectralRadius = opt.spectral_radius
        ti.newton.useModifiedNewton = False  # modified Newton needs ~7 iterations per step here, full Newton 2
        ti.newton.relativeTolerance = opt.newton_relative_tolerance
        ti.newton.absoluteTolerance = opt.newton_absolute_tolerance
        ti.reuseConstantMassMatrix = not deploying  # else a changed element length is silently ignored
        sims.solution.file.write = False
        sims.linearSolver.solverType = getattr(exu.LinearSolverType, opt.linear_solver)
        sims.linearSolver.reuseAnalyzedPattern = True  # same sparsity pattern every step of a segment
        try:
            ok = system.mbs.SolveDynamic(sims, showHints=False)
        except Exception as exc:  # noqa: BLE001 - Exudyn raises its own SolverError / RuntimeError
            raise ExudynModelError(
                f"Exudyn Newton failure at t = {seg.last_t:.6g} s (segment {t:.6g}-{t_seg:.6g} s, h = {h:.4g} s)"
            ) from exc
        if ok is False:
            raise ExudynModelError(f"Exudyn Newton failure at t = {seg.last_t:.6g} s")
        state = system.read_state(t_seg, meshes)
        n_segments += 1
        n_steps += n
        t = t_seg
    seg_final = _Segment(scenario, system, meshes, h, out_times, rows, False)
    seg_final.record_if_output(state)
    if len(rows) != len(out_times):
        raise ExudynModelError(f"internal: {len(rows)} output rows for {len(out_times)} output times")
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
        }
    )
    df.attrs.update(trajectory.metadata(scenario, "exudyn", settings, time.perf_counter() - wall0))
    trajectory.validate(df, scenario)
    return df
