"""``simulate(scenario) -> DataFrame`` for the Basilisk model (docs/basilisk-model.md).

The spacecraft is Basilisk's ``Spacecraft`` hub (point B = the hub CM O_0, axes = the scenario's hub axes) with the
rigid booms folded into its mass and inertia, one ``SpinningBodyNDOFStateEffector`` per flexible boom (a chain of
rigid links with rotational springs, ``basilisk_model.chain``), Basilisk's point-mass gravity of the scenario's mu
(the system CM starts on the Kepler orbit of ``scenarios.orbit``), Basilisk's ``GravityGradientEffector`` (the
couple of the whole spacecraft's instantaneous inertia, applied to the hub) and, for the booms, per-link tidal
loads through ``extForceTorque`` effectors attached to the links, updated once per step by a Python module.
Basilisk is imported inside the functions (heavy optional dependency).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from basilisk_model.chain import (
    LinkChain,
    build_chain,
    link_frames,
    planar_chain_frequencies,
    tidal_loads,
    tip_deflection,
)
from basilisk_model.options import CAPABILITIES, BasiliskOptions, parse_options
from scenarios import trajectory as traj_schema
from scenarios.frames import angles_from_dcm, dcm_body_from_orbital, euler_rate_matrix, quaternion_from_dcm, skew
from scenarios.hub_torque import HubTorqueSpec
from scenarios.model_interface import CAPABILITIES as ALL_CAPABILITIES
from scenarios.model_interface import ModelFailure, interrupt_cause, required_capabilities
from scenarios.schema import Scenario

MODEL_NAME = "basilisk"
#: a tip deflection beyond this fraction of the boom length counts as divergence
DEFLECTION_LIMIT_FRACTION = 0.5
EXTRA_COLUMNS = ("bsk_cm_orbit_error_m", "bsk_step_s")


class BasiliskModelError(ModelFailure):
    """The Basilisk model failed or diverged; ``t_s`` (named in the message as ``at t = ... s``) and ``partial``
    (the trajectory of the output times before the failure, None when there is none) as in ModelFailure."""


class NotApplicableError(ValueError):
    """The scenario needs a capability the Basilisk model does not represent (``SPEC.missing``)."""


def mrp_to_dcm(sigma: NDArray[np.float64]) -> NDArray[np.float64]:
    """[BN] from the MRP sigma_BN: I + (8 S^2 - 4 (1 - s^2) S) / (1 + s^2)^2, S = skew(sigma)."""
    s = np.asarray(sigma, dtype=float).ravel()
    S = skew(s)
    s2 = float(s @ s)
    return np.eye(3) + (8.0 * S @ S - 4.0 * (1.0 - s2) * S) / (1.0 + s2) ** 2


def dcm_to_mrp(C_BN: NDArray[np.float64]) -> NDArray[np.float64]:
    q = quaternion_from_dcm(C_BN)  # q0 >= 0: the short MRP set
    return q[1:] / (1.0 + q[0])


@dataclass
class HubProperties:
    """Hub plus rigid booms (and stowed material) as one rigid body, about point B = the hub CM O_0."""

    mass_kg: float
    r_BcB_B: NDArray[np.float64]
    I_Bc_B: NDArray[np.float64]


def rigid_hub(scenario: Scenario) -> HubProperties:
    """Fold the rigid booms into the hub: uniform rods from O_i along x_i (zero axial inertia)."""
    m = scenario.hub.mass_kg
    first = np.zeros(3)
    I_B = scenario.hub.inertia.copy()  # about O_0
    for b in scenario.booms:
        if not b.rigid:
            continue
        L = float(b.length_start_m)
        mb = b.density_kgpm * L
        e = np.asarray(b.direction, dtype=float)
        c = np.asarray(b.attach_m, dtype=float) + 0.5 * L * e
        I_B += mb * L * L / 12.0 * (np.eye(3) - np.outer(e, e)) + mb * ((c @ c) * np.eye(3) - np.outer(c, c))
        m += mb
        first += mb * c
    r = first / m
    I_Bc = I_B - m * ((r @ r) * np.eye(3) - np.outer(r, r))
    return HubProperties(m, r, I_Bc)


@dataclass
class Plan:
    """Everything the Basilisk build needs, computed from the scenario and the options (no Basilisk)."""

    scenario: Scenario
    options: BasiliskOptions
    hub: HubProperties
    chains: list[LinkChain]
    step_ns: int
    substeps: int
    omega_max_radps: float
    settings: dict[str, Any] = field(default_factory=dict)


def _choose_step(
    scenario: Scenario, opts: BasiliskOptions, chains: list[LinkChain], omega0: float
) -> tuple[int, int, float]:
    """The dynamics step: at most step_s, h * omega_max <= max_step_fastest_mode, h |omega(0)| <= 2 pi /
    steps_per_revolution, and a whole number of nanoseconds dividing the output step."""
    h = opts.step_s
    w_max = 0.0
    for c in chains:
        for EI in {c.spec.bending_stiffness_v_Nm2, c.spec.bending_stiffness_w_Nm2}:
            w = planar_chain_frequencies(c.n_links, c.length_m, c.spec.density_kgpm, EI, opts.root_spring)
            w_max = max(w_max, float(w[-1]))
    if w_max > 0.0:
        h = min(h, opts.max_step_fastest_mode / w_max)
    if omega0 > 0.0:
        h = min(h, 2.0 * math.pi / (opts.steps_per_revolution * omega0))
    out_ns = int(round(scenario.output.step_s * 1e9))
    n = max(1, math.ceil(scenario.output.step_s / h - 1e-9))
    for k in range(n, 4 * n + 16):
        if out_ns % k == 0:
            return out_ns // k, k, w_max
    return out_ns // n, n, w_max  # no exact divisor: truncated (the output times are still on whole steps)


def convention_args(scenario: Scenario) -> tuple[str, ...]:
    """The scenario's attitude convention as the extra argument of the ``scenarios.frames`` angle functions
    (``[attitude] convention``, docs/conventions.md); none for a problem statement without conventions."""
    conv = getattr(getattr(scenario, "attitude", None), "convention", None)
    return () if conv is None else (conv,)


def initial_hub_rates(scenario: Scenario) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """C_BN(0) and omega_BN_B(0) from the scenario's attitude and angle rates, angles of its attitude convention
    (docs/conventions.md)."""
    ini = scenario.initial
    orbit = scenario.orbit.kepler
    conv = convention_args(scenario)
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, *conv)
    C_ON = orbit.dcm_orbital_from_inertial(0.0)
    thetadot = float(orbit.true_anomaly_rate_radps(0.0))
    rates = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    E = euler_rate_matrix(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, *conv)
    omega = E @ rates + C_BO @ np.array([0.0, 0.0, thetadot])
    return C_BO @ C_ON, omega


def make_plan(scenario: Scenario, options: BasiliskOptions) -> Plan:
    missing = [
        f"{c}: {ALL_CAPABILITIES[c]}" for c in sorted(required_capabilities(scenario) - CAPABILITIES)
    ]  # what SPEC.missing reports (the package's SPEC is built on this module: no import of it here)
    if missing:
        raise NotApplicableError(f"basilisk model: scenario {scenario.name!r} is not applicable: " + "; ".join(missing))
    chains = [
        build_chain(i, b, options.links_per_boom, options.root_spring)
        for i, b in enumerate(scenario.booms)
        if not b.rigid
    ]
    _, omega0 = initial_hub_rates(scenario)
    spin = float(np.linalg.norm(omega0))
    if scenario.hub_torque is not None:  # the rate a torque can add: about int |tau| / (smallest system moment)
        spin += scenario.hub_torque.abs_integral_bound_Nms() / float(np.linalg.eigvalsh(_system_inertia(scenario))[0])
    step_ns, substeps, w_max = _choose_step(scenario, options, chains, spin)
    settings = options.settings() | {"dynamics_step_s": step_ns * 1e-9, "omega_max_radps": w_max}
    return Plan(scenario, options, rigid_hub(scenario), chains, step_ns, substeps, w_max, settings)


def _system_inertia(scenario: Scenario) -> NDArray[np.float64]:
    """The undeformed spacecraft's inertia about its CM (hub, booms as uniform rods at their fixed lengths, tip
    bodies as points), hub axes: the scale of the rate a commanded torque can add."""
    eye = np.eye(3)
    m, first, J = scenario.hub.mass_kg, np.zeros(3), np.array(scenario.hub.inertia, dtype=float)
    for b in scenario.booms:
        a, d, L, rho = np.array(b.attach_m), np.array(b.direction), b.length_start_m, b.density_kgpm
        second = rho * (np.outer(a, a) * L + (np.outer(a, d) + np.outer(d, a)) * L**2 / 2 + np.outer(d, d) * L**3 / 3)
        J += np.trace(second) * eye - second
        m += rho * L
        first += rho * (a * L + d * L**2 / 2)
    c = first / m
    return J - m * (c @ c * eye - np.outer(c, c))


class _Model:
    """The Basilisk simulation of one scenario, and the readers of its state."""

    def __init__(self, plan: Plan):
        from Basilisk.simulation import GravityGradientEffector, extForceTorque, gravityEffector, spacecraft
        from Basilisk.simulation import spinningBodyNDOFStateEffector as sbn
        from Basilisk.utilities import SimulationBaseClass

        self.plan = plan
        sc_spec = plan.scenario
        opts = plan.options
        self.orbit = sc_spec.orbit.kepler
        self.convention = convention_args(sc_spec)
        self.sim = SimulationBaseClass.SimBaseClass()
        proc = self.sim.CreateNewProcess("dynamics")
        task = "dynamicsTask"
        proc.addTask(self.sim.CreateNewTask(task, plan.step_ns))
        sc = spacecraft.Spacecraft()
        sc.ModelTag = "xvalSpacecraft"
        self.sc = sc
        hub = plan.hub
        sc.hub.mHub = hub.mass_kg
        sc.hub.r_BcB_B = hub.r_BcB_B.reshape(3, 1).tolist()
        sc.hub.IHubPntBc_B = hub.I_Bc_B.tolist()
        if opts.integrator != "rk4":
            from Basilisk.simulation import svIntegrators

            cls = {"rkf45": svIntegrators.svIntegratorRKF45, "rkf78": svIntegrators.svIntegratorRKF78}[opts.integrator]
            self._integrator = cls(sc)
            sc.setIntegrator(self._integrator)

        self.effectors = []
        self.link_ext: list[list[Any]] = []
        self._keep: list[Any] = []  # Python references to every Basilisk object the C++ side points to
        per_link = sc_spec.orbit.gravity and opts.tidal_loads == "per_link"
        for chain in plan.chains:
            eff = sbn.SpinningBodyNDOFStateEffector()
            eff.ModelTag = f"boom{chain.index + 1}"
            for k in range(chain.n_links):
                a = sbn.SpinningBody()
                a.setMass(0.0)
                a.setISPntSc_S(np.zeros((3, 3)).tolist())
                a.setR_SP_P((chain.attach_B if k == 0 else np.array([chain.link_m, 0.0, 0.0])).reshape(3, 1).tolist())
                if k == 0:
                    a.setDCM_S0P(chain.C_iB.tolist())
                a.setSHat_S([[0.0], [0.0], [1.0]])
                a.setK(float(chain.k_v[k]))
                a.setThetaInit(float(chain.theta_v0[k]))
                eff.addSpinningBody(a)
                b = sbn.SpinningBody()
                b.setMass(chain.link_mass_kg)
                b.setISPntSc_S(chain.link_inertia_S.tolist())
                b.setR_ScS_S([[0.5 * chain.link_m], [0.0], [0.0]])
                b.setSHat_S([[0.0], [-1.0], [0.0]])
                b.setK(float(chain.k_w[k]))
                b.setThetaInit(float(chain.theta_w0[k]))
                eff.addSpinningBody(b)
                self._keep += [a, b]
            exts = []
            if per_link:
                for k in range(chain.n_links):
                    ext = extForceTorque.ExtForceTorque()
                    ext.ModelTag = f"boom{chain.index + 1}_link{k + 1}_tidal"
                    eff.addDynamicEffector(ext, 2 * k + 2)
                    exts.append(ext)
            sc.addStateEffector(eff)
            self.sim.AddModelToTask(task, eff)
            self.effectors.append(eff)
            self.link_ext.append(exts)

        self.mu = sc_spec.orbit.mu_m3ps2
        if sc_spec.orbit.gravity:
            body = gravityEffector.GravBodyData()
            body.planetName = "central_body"
            body.mu = self.mu
            body.isCentralBody = True
            sc.gravField.gravBodies = spacecraft.GravBodyVector([body])
            gg = GravityGradientEffector.GravityGradientEffector()
            gg.ModelTag = "gravityGradient"
            gg.addPlanetName(body.planetName)
            sc.addDynamicEffector(gg)
            self.sim.AddModelToTask(task, gg)
            self._keep += [body, gg]
        self.hub_ext = None
        if per_link and plan.chains:
            self.hub_ext = extForceTorque.ExtForceTorque()
            self.hub_ext.ModelTag = "hubTidalCorrection"
            sc.addDynamicEffector(self.hub_ext)

        C_BN, omega = initial_hub_rates(sc_spec)
        r0, v0 = self.orbit.state_N(0.0)
        sc.hub.r_CN_NInit = np.asarray(r0).reshape(3, 1).tolist()  # Basilisk shifts these to point B (c_B, cDot_B)
        sc.hub.v_CN_NInit = np.asarray(v0).reshape(3, 1).tolist()
        sc.hub.sigma_BNInit = dcm_to_mrp(C_BN).reshape(3, 1).tolist()
        sc.hub.omega_BN_BInit = omega.reshape(3, 1).tolist()
        self.sim.AddModelToTask(task, sc, 100)
        self.loads = None
        if per_link and plan.chains:
            self.loads = _make_load_module(self)
            self.sim.AddModelToTask(task, self.loads, 10)  # after the spacecraft: state at the step start
        self.torque = None
        if sc_spec.hub_torque is not None:  # the commanded couple on the hub, one more effector
            self.torque_ext = extForceTorque.ExtForceTorque()
            self.torque_ext.ModelTag = "hubTorqueCommand"
            sc.addDynamicEffector(self.torque_ext)
            self.torque = _make_torque_module(self)
            self.sim.AddModelToTask(task, self.torque, 9)  # after the spacecraft: sets the coming step's torque
        self.sim.InitializeSimulation()
        sc.computeEnergyMomentum(0.0)  # Basilisk computes H after each step; the t = 0 value needs this call
        dm = sc.dynManager
        self._r = dm.getStateObject(sc.hub.nameOfHubPosition)
        self._sigma = dm.getStateObject(sc.hub.nameOfHubSigma)
        self._omega = dm.getStateObject(sc.hub.nameOfHubOmega)
        self._theta = [dm.getStateObject(e.getNameOfThetaState()) for e in self.effectors]
        self.masses = np.array([hub.mass_kg] + [c.link_mass_kg for c in plan.chains for _ in range(c.n_links)])
        self.total_mass = float(self.masses.sum())

    # ------------------------------------------------------------------ state readers
    def hub_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        r = np.array(self._r.getState(), dtype=float).ravel()
        sigma = np.array(self._sigma.getState(), dtype=float).ravel()
        omega = np.array(self._omega.getState(), dtype=float).ravel()
        return r, sigma, omega

    def thetas(self) -> list[NDArray[np.float64]]:
        return [np.array(s.getState(), dtype=float).ravel() for s in self._theta]

    def configuration(self) -> tuple[list[tuple[Any, ...]], NDArray[np.float64]]:
        """Per chain (C_BS, link CMs, tip) in hub axes from B, and the system CM c_B."""
        frames = [link_frames(c, th) for c, th in zip(self.plan.chains, self.thetas())]
        first = self.plan.hub.mass_kg * self.plan.hub.r_BcB_B
        for c, (_, cms, _) in zip(self.plan.chains, frames):
            first = first + c.link_mass_kg * cms.sum(axis=0)
        return frames, first / self.total_mass

    def angular_momentum_N(self) -> NDArray[np.float64]:
        return np.array(self.sc.totRotAngMomPntC_N, dtype=float).ravel()

    def run_to(self, t_ns: int) -> None:
        self.sim.ConfigureStopTime(t_ns)
        self.sim.ExecuteSimulation()
        for module in (self.loads, self.torque):
            if module is not None and module.error is not None:
                raise module.error


def step_mean_torque_B(spec: HubTorqueSpec, t0: float, t1: float) -> NDArray[np.float64]:
    """The mean of the commanded torque's hub-axis components over [t0, t1] (exact for the piecewise-linear or
    piecewise-constant table: the midpoint rule on each piece between the entries inside the interval)."""
    cuts = [t0, *(b for b in spec.breakpoints_s if t0 < b < t1), t1]
    total = np.zeros(3)
    for a, b in zip(cuts, cuts[1:]):
        mid = 0.5 * (a + b)
        t_ref, tau, slope = spec.piece_at(mid)
        total += (tau + slope * (mid - t_ref)) * (b - a)
    return total / (t1 - t0)


def _make_torque_module(model: _Model) -> Any:
    """A Python Basilisk module that holds the commanded hub torque (``[hub_torque]``, hub axes: body-fixed) over
    each dynamics step at the table's exact mean over that step, so the hub-axis impulse of every step is exact and
    an entry inside a step is integrated, not sampled (``extForceTorque`` holds its torque over the step)."""
    from Basilisk.architecture import sysModel

    spec = model.plan.scenario.hub_torque
    h = model.plan.step_ns * 1e-9

    class HubTorqueCommand(sysModel.SysModel):
        def __init__(self) -> None:
            super().__init__()
            self.ModelTag = "hubTorqueCommandTable"
            self.error: BaseException | None = None

        def Reset(self, CurrentSimNanos: int) -> None:  # noqa: N802 (Basilisk's name)
            pass

        def UpdateState(self, CurrentSimNanos: int) -> None:  # noqa: N802
            if self.error is not None:
                return
            try:  # the spacecraft has integrated up to CurrentSimNanos: this sets [t, t + h]
                t = CurrentSimNanos * 1e-9
                model.torque_ext.extTorquePntB_B = step_mean_torque_B(spec, t, t + h).tolist()
            except BaseException as exc:  # noqa: BLE001 - re-raised by _Model.run_to (see TidalLinkLoads)
                self.error = exc

    return HubTorqueCommand()


def _make_load_module(model: _Model) -> Any:
    """A Python Basilisk module that sets the per-link tidal loads once per dynamics step (Basilisk's extForceTorque
    holds them over the step), and the opposite resultant on the hub, so the hub's generalised force stays the
    GravityGradientEffector's couple, evaluated at every integrator stage.

    ``load_hold = "step_start"``: the loads of the state at the step start (first order in the step);
    ``"extrapolated"``: 1.5 L(t_n) - 0.5 L(t_n-1), the loads extrapolated to the step's midpoint (second order;
    the first step uses L(0))."""
    from Basilisk.architecture import sysModel

    class TidalLinkLoads(sysModel.SysModel):
        def __init__(self) -> None:
            super().__init__()
            self.ModelTag = "tidalLinkLoads"
            self.updates = 0
            self.extrapolate = model.plan.options.load_hold == "extrapolated"
            self.previous: list[NDArray[np.float64]] | None = None
            self.error: BaseException | None = None

        def Reset(self, CurrentSimNanos: int) -> None:  # noqa: N802 (Basilisk's name)
            pass  # the states are linked after Reset; the first UpdateState (t = 0) sets the loads

        def UpdateState(self, CurrentSimNanos: int) -> None:  # noqa: N802
            if self.error is not None:
                return
            try:
                self._update()
            except BaseException as exc:  # noqa: BLE001 - re-raised by _Model.run_to once ExecuteSimulation returns
                # raising here would reach Python as a bare "SWIG director method error" RuntimeError (a
                # KeyboardInterrupt included); keep it and let run_to raise it unchanged
                self.error = exc

        def _update(self) -> None:
            r_B, sigma, _ = model.hub_state()
            C_NB = mrp_to_dcm(sigma).T
            frames, c_B = model.configuration()
            r_C = r_B + C_NB @ c_B
            R = float(np.linalg.norm(r_C))
            gm = model.mu / R**3
            rhat = r_C / R
            loads = []
            F_hub = np.zeros(3)
            T_hub = np.zeros(3)
            for chain, (C_BS, cms, _) in zip(model.plan.chains, frames):
                F_S, T_S, F_tot, T_tot = tidal_loads(chain, C_BS, cms, c_B, C_NB, rhat, gm)
                loads += [F_S, T_S]
                F_hub -= F_tot
                T_hub -= T_tot
            loads += [F_hub, T_hub]
            held = loads
            if self.extrapolate and self.previous is not None:  # the loads at the step's midpoint, to O(h^2)
                held = [1.5 * cur - 0.5 * prev for cur, prev in zip(loads, self.previous)]
            self.previous = loads
            for j, exts in enumerate(model.link_ext):
                F_S, T_S = held[2 * j], held[2 * j + 1]
                for k, ext in enumerate(exts):
                    ext.extForce_B = F_S[k].tolist()
                    ext.extTorquePntB_B = T_S[k].tolist()
            model.hub_ext.extForce_B = held[-2].tolist()
            model.hub_ext.extTorquePntB_B = held[-1].tolist()
            self.updates += 1

    return TidalLinkLoads()


# ---------------------------------------------------------------------- outputs
def _row(model: _Model, t: float) -> tuple[list[float], list[float], str]:
    """Schema columns (pitch wrapped), extras, and a divergence reason ("" when fine) of the current state."""
    sc_spec = model.plan.scenario
    r_B, sigma, omega = model.hub_state()
    C_BN = mrp_to_dcm(sigma)
    C_BO = C_BN @ model.orbit.dcm_orbital_from_inertial(t).T
    roll, yaw, pitch = angles_from_dcm(C_BO, *model.convention)
    row = [t, t / model.orbit.period_s, float(roll), float(yaw), float(pitch), *omega]
    frames, c_B = model.configuration()
    tips = {c.index: tip_deflection(c, f[2]) for c, f in zip(model.plan.chains, frames)}
    reason = ""
    thetas = model.thetas()
    if not (np.all(np.isfinite(r_B)) and np.all(np.isfinite(sigma)) and np.all(np.isfinite(omega))) or not all(
        np.all(np.isfinite(th)) for th in thetas
    ):
        reason = "non-finite state (the solution diverged)"
    for i, b in enumerate(sc_spec.booms):
        v, w = tips.get(i, (0.0, 0.0))
        row += [float(b.length_start_m), v, w]
        if not reason and max(abs(v), abs(w)) > DEFLECTION_LIMIT_FRACTION * b.length_start_m:
            reason = (
                f"boom {i + 1} ({b.name}) tip deflection {max(abs(v), abs(w)):.4g} m exceeds "
                f"{DEFLECTION_LIMIT_FRACTION:.0%} of its length {b.length_start_m:.4g} m (the solution diverged)"
            )
    row += list(model.angular_momentum_N())
    r_C = r_B + C_BN.T @ c_B
    r_K, _ = model.orbit.state_N(t)
    extras = [float(np.linalg.norm(r_C - np.asarray(r_K))), model.plan.step_ns * 1e-9]
    return row, extras, reason


def _frame(plan: Plan, rows: list[list[float]], extras: list[list[float]], wall_s: float) -> pd.DataFrame:
    cols = [
        "t_s",
        "orbit_fraction",
        "roll_rad",
        "yaw_rad",
        "pitch_rad",
        "omega_x_radps",
        "omega_y_radps",
        "omega_z_radps",
    ]
    for i in range(1, len(plan.scenario.booms) + 1):
        cols += traj_schema.boom_columns(i)
    cols += ["H_x_Nms", "H_y_Nms", "H_z_Nms"]
    df = pd.DataFrame(np.array(rows, dtype=float).reshape(len(rows), len(cols)), columns=cols)
    if len(df):
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    ex = pd.DataFrame(
        np.array(extras, dtype=float).reshape(len(extras), len(EXTRA_COLUMNS)), columns=list(EXTRA_COLUMNS)
    )
    df = pd.concat([df, ex], axis=1)
    df.attrs.update(traj_schema.metadata(plan.scenario, MODEL_NAME, plan.settings, wall_s))
    return df


def _validate(df: pd.DataFrame, scenario: Scenario) -> None:
    """The schema check, the extras prefixed ``bsk_``."""
    traj_schema.validate(df, scenario, extra_prefix="bsk_")


def _simulate(scenario: Scenario, progress: bool, options: BasiliskOptions) -> pd.DataFrame:
    t_wall = time.perf_counter()
    plan = make_plan(scenario, options)
    model = _Model(plan)
    times = scenario.times_s()
    out_ns = int(round(scenario.output.step_s * 1e9))
    rows: list[list[float]] = []
    extras: list[list[float]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(times), unit="out", desc=f"basilisk {scenario.name}", leave=False)
    try:
        for k, t in enumerate(times):
            if k:
                exact = plan.step_ns * plan.substeps == out_ns
                try:
                    model.run_to(k * plan.substeps * plan.step_ns if exact else k * out_ns)
                except Exception as exc:
                    if interrupt_cause(exc) is not None:
                        raise
                    t_fail = float(times[k - 1])
                    partial = _frame(plan, rows, extras, time.perf_counter() - t_wall) if rows else None
                    raise BasiliskModelError(
                        f"basilisk model, scenario {scenario.name!r}: Basilisk failed ({exc}) after t = {t_fail:.3f} s",
                        t_fail,
                        partial,
                    ) from exc
            row, ex, reason = _row(model, float(t))
            if reason:
                partial = _frame(plan, rows, extras, time.perf_counter() - t_wall) if rows else None
                raise BasiliskModelError(
                    f"basilisk model, scenario {scenario.name!r}: {reason} at t = {float(t):.3f} s", float(t), partial
                )
            rows.append(row)
            extras.append(ex)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    df = _frame(plan, rows, extras, time.perf_counter() - t_wall)
    _validate(df, scenario)
    return df


def simulate(
    scenario: Scenario, *, progress: bool = False, options: BasiliskOptions | Mapping[str, Any] | None = None
) -> pd.DataFrame:
    """Run the Basilisk model on the scenario's output grid and return a schema trajectory.

    ``options``: a :class:`BasiliskOptions`, a ``[basilisk]`` table (validated by ``parse_options``) or None (the
    scenario's own ``[basilisk]`` table, ``scenario.raw["basilisk"]``, else the defaults). A failure raises
    :class:`BasiliskModelError` (``t_s``, ``partial``); a scenario needing a missing capability raises
    :class:`NotApplicableError`; KeyboardInterrupt and SystemExit propagate unchanged.
    """
    if options is None:
        options = parse_options(scenario.model_table("basilisk"))
    elif not isinstance(options, BasiliskOptions):
        options = parse_options(options)
    try:
        return _simulate(scenario, progress, options)
    except (BasiliskModelError, NotApplicableError):
        raise
    except Exception as exc:
        interrupt = interrupt_cause(exc)
        if interrupt is not None:  # an interrupt that Basilisk's C++ layer reported as another exception
            raise interrupt from None
        raise
