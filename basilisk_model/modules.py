r"""The two Python Basilisk modules of the model, run once per dynamics step after the spacecraft: the per-link tidal
loads (``make_load_module``) and the commanded hub torque (``make_torque_module``, with its exact step mean).

Basilisk has no Python dynamic effectors (no SWIG directors on ``DynamicEffector``), so these ``SysModel``\ s set
``extForceTorque`` effectors that hold their loads over the step (docs/basilisk-model.md, "Held over a step"). An
exception raised in them would reach Python as a bare "SWIG director method error"; each keeps it and
``BasiliskSimulation.run_to`` raises it unchanged once ``ExecuteSimulation`` returns.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from basilisk_model.attitude import mrp_to_dcm
from basilisk_model.chain import tidal_loads
from scenarios.hub_torque import HubTorqueSpec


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


def make_torque_module(model: Any) -> Any:
    """A Python Basilisk module that holds the commanded hub torque (``[hub_torque]``, hub axes: body-fixed) over
    each dynamics step at the table's exact mean over that step, so the hub-axis impulse of every step is exact and
    an entry inside a step is integrated, not sampled (``extForceTorque`` holds its torque over the step). ``model``:
    the ``build.BasiliskSimulation`` it drives."""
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
            except BaseException as exc:  # noqa: BLE001 - re-raised by BasiliskSimulation.run_to (see TidalLinkLoads)
                self.error = exc

    return HubTorqueCommand()


def make_load_module(model: Any) -> Any:
    """A Python Basilisk module that sets the per-link tidal loads once per dynamics step (Basilisk's extForceTorque
    holds them over the step), and the opposite resultant on the hub, so the hub's generalised force stays the
    GravityGradientEffector's couple, evaluated at every integrator stage.

    ``load_hold = "step_start"``: the loads of the state at the step start (first order in the step);
    ``"extrapolated"``: 1.5 L(t_n) - 0.5 L(t_n-1), the loads extrapolated to the step's midpoint (second order;
    the first step uses L(0)). ``model``: the ``build.BasiliskSimulation`` it drives."""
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
            except BaseException as exc:  # noqa: BLE001 - re-raised by BasiliskSimulation.run_to once ExecuteSimulation returns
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
