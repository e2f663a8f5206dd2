"""A commanded hub torque in the Exudyn model (``[hub_torque]``, ``scenarios/hub_torque.py``; docs/exudyn-model.md,
"A commanded hub torque").

One ``LoadTorqueVector`` on a rigid marker of the hub body with ``bodyFixed=True`` (a follower torque: its
components are in the body's local frame, the hub axes B, as the table's) and a ``loadVectorUserFunction`` that
returns the table's torque at the solver's time. The solver segments of the cable path (``exudyn_model/cable.py``)
end at the table's entries (its ``breakpoints_s``), and each segment's load evaluates the **piece of that segment**
(``HubTorqueSpec.piece_at`` at the segment's midpoint), ends included: generalized-alpha enforces the equations
at the end of each step, so the last step before an entry sees the left limit of the torque there, not the next
piece's value, and the first step after it the right limit (exact for the step and linear interpolations).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from scenarios.hub_torque import HubTorqueSpec
from scenarios.schema import Scenario


class CommandedTorque:
    """The body-fixed torque load of one solver segment ``[t0, t1]`` (no torque entry inside it)."""

    def __init__(self, system: Any, spec: HubTorqueSpec, t0: float, t1: float):
        import exudyn.itemInterface as ii

        mbs = system.mbs
        t_ref, tau, slope = spec.piece_at(0.5 * (t0 + t1))
        self.t_ref = float(t_ref)
        self.tau = np.asarray(tau, dtype=float)
        self.slope = np.asarray(slope, dtype=float)

        def load(mbs: Any, t: float, load_vector: Any) -> list[float]:
            return list(self.tau + self.slope * (t - self.t_ref))

        marker = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=system.oH, localPosition=[0.0, 0.0, 0.0]))
        self.load = mbs.AddLoad(
            ii.LoadTorqueVector(
                markerNumber=marker, loadVector=[0.0, 0.0, 0.0], bodyFixed=True, loadVectorUserFunction=load
            )
        )
        mbs.Assemble()


def torque_breakpoints(scenario: Scenario, t_end: float) -> set[float]:
    """The commanded torque's entries inside (0, t_end), where solver segments end (empty without a torque)."""
    spec = scenario.hub_torque
    if spec is None:
        return set()
    return {t for t in spec.breakpoints_s if 0.0 < t < t_end}


def commanded_rate_estimate_radps(scenario: Scenario, J_kgm2: NDArray[np.float64]) -> float:
    """The rate the command adds, estimated as ``int |J^-1 tau| dt`` with J the inertia of the rigid hub body
    about its CM (hub, stowed material, rigid booms, tip bodies; the flexible booms only add inertia): exact for a
    rigid body turned about a principal axis, an estimate otherwise. The step rule's spin estimate (as the initial
    rate is one: ``exudyn_model/step_rule.py``); 0 without a torque."""
    spec = scenario.hub_torque
    if spec is None:
        return 0.0
    return spec.abs_integral_bound_Nms(np.linalg.inv(np.asarray(J_kgm2, dtype=float)))
