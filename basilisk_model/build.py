"""The Basilisk simulation of one plan: the spacecraft (hub, one ``SpinningBodyNDOFStateEffector`` per flexible boom),
gravity and the gravity-gradient effector, the effectors the Python modules drive, and the readers of its state.

The spacecraft is Basilisk's ``Spacecraft`` hub (point B = the hub CM O_0, axes = the scenario's hub axes) with the
rigid booms folded into its mass and inertia, a chain of rigid links with rotational springs per flexible boom
(``basilisk_model.chain``), Basilisk's point-mass gravity of the scenario's mu (the system CM starts on the Kepler
orbit of ``scenarios.orbit``), Basilisk's ``GravityGradientEffector`` (the couple of the whole spacecraft's
instantaneous inertia, applied to the hub) and, for the booms, per-link tidal loads through ``extForceTorque``
effectors attached to the links, set once per step by a Python module (``basilisk_model/modules.py``). Basilisk is
imported inside the class (heavy optional dependency).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from basilisk_model.attitude import dcm_to_mrp, initial_hub_rates
from basilisk_model.chain import link_frames
from basilisk_model.modules import make_load_module, make_torque_module
from basilisk_model.plan import Plan


class BasiliskSimulation:
    """The Basilisk simulation of one plan, and the readers of its state (``run_to`` advances it)."""

    def __init__(self, plan: Plan):
        from Basilisk.simulation import GravityGradientEffector, extForceTorque, gravityEffector, spacecraft
        from Basilisk.simulation import spinningBodyNDOFStateEffector as sbn
        from Basilisk.utilities import SimulationBaseClass

        self.plan = plan
        sc_spec = plan.scenario
        opts = plan.options
        self.orbit = sc_spec.orbit.kepler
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
            self.loads = make_load_module(self)
            self.sim.AddModelToTask(task, self.loads, 10)  # after the spacecraft: state at the step start
        self.torque = None
        if sc_spec.hub_torque is not None:  # the commanded couple on the hub, one more effector
            self.torque_ext = extForceTorque.ExtForceTorque()
            self.torque_ext.ModelTag = "hubTorqueCommand"
            sc.addDynamicEffector(self.torque_ext)
            self.torque = make_torque_module(self)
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
