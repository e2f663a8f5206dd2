"""A driven hub in the Exudyn model (``[hub_drive]``, ``scenarios/hub_drive.py``; docs/exudyn-model.md, "A driven
hub").

The hub body is tied to ground by an ``ObjectJointGeneric`` that locks its three rotations and leaves its
translation free. The joint frame is the hub axis frame ``R_a`` (third column the drive axis, hub axes) on the hub
and the same frame at t = 0, ``A_0 R_a``, on ground (the simulation frame's inertial axes); the joint's
``offsetUserFunction`` adds the rotation theta(t) about the frame's z axis (a single Tait-Bryan angle), so the
constraint is ``A(t) = A_0 exp(theta(t) [axis x])``: the hub rotates by theta about the axis from its initial
attitude. Exudyn's generalized-alpha is index 3, the position-level offset is the whole prescription.

The joint's Lagrange multipliers are the drive's reaction; the torque the drive exerts on the hub (hub axes) is
reported as ``exu_hub_torque_{x,y,z}_Nm`` (:func:`drive_torque_columns`).

After an element split or a deployment-rate jump the free-hub model restores the system's momentum and angular
momentum with a rigid velocity field (``momentum.restore_momentum``). A driven hub's rotation is prescribed: the
drive takes the angular reaction, so only the linear momentum is restored (a rigid translation velocity,
:func:`restore_linear_momentum`); the angular momentum is not conserved by a driven system.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hub import Deployment, MassProperties
from exudyn_model.momentum import add_rigid_velocity, momentum
from exudyn_model.outputs import COLUMN_PREFIX
from exudyn_model.system import ModelState
from scenarios.hub_drive import HubDriveSpec
from scenarios.schema import Scenario

TORQUE_COLUMNS = tuple(f"{COLUMN_PREFIX}hub_torque_{c}_Nm" for c in "xyz")


def axis_frame(axis_B: NDArray[np.float64]) -> NDArray[np.float64]:
    """A rotation matrix (hub axes) whose third column is the unit drive axis."""
    z = np.asarray(axis_B, dtype=float) / np.linalg.norm(axis_B)
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack((x, np.cross(z, x), z))


class HubDriveJoint:
    """The generic joint that prescribes the hub's rotation in one Exudyn system (see the module docstring)."""

    def __init__(self, system: Any, drive: HubDriveSpec, C_NB0: NDArray[np.float64]):
        import exudyn as exu
        import exudyn.itemInterface as ii

        mbs = system.mbs
        self.drive = drive
        Ra = axis_frame(drive.axis_B)
        self.Ra = Ra
        origin = [0.0, 0.0, 0.0]
        ground = mbs.AddObject(ii.ObjectGround(referencePosition=origin))
        # the joint frames are the markers' frames (localHT): C_NB0 Ra on ground, Ra on the hub (C_NB0: the hub
        # attitude at t = 0)
        m0 = mbs.AddMarker(
            ii.MarkerBodyRigid(
                bodyNumber=ground, localHT=exu.HT(rotation=(np.asarray(C_NB0) @ Ra).tolist(), translation=origin)
            )
        )
        m1 = mbs.AddMarker(
            ii.MarkerBodyRigid(bodyNumber=system.oH, localHT=exu.HT(rotation=Ra.tolist(), translation=origin))
        )

        def offset(mbs: Any, t: float, item: int, par: Any) -> list[float]:
            return [0.0, 0.0, 0.0, 0.0, 0.0, drive.angle_rate_accel(t)[0]]

        def offset_t(mbs: Any, t: float, item: int, par: Any) -> list[float]:
            return [0.0, 0.0, 0.0, 0.0, 0.0, drive.angle_rate_accel(t)[1]]

        self.joint = mbs.AddObject(
            ii.ObjectJointGeneric(
                markerNumbers=[m0, m1],
                constrainedAxes=[0, 0, 0, 1, 1, 1],
                offsetUserFunction=offset,
                offsetUserFunction_t=offset_t,
            )
        )
        self.mbs = mbs
        mbs.Assemble()

    def torque_B(self) -> NDArray[np.float64]:
        """The drive's torque on the hub, hub axes, from the joint's reaction (``TorqueLocal``: joint frame J0,
        i.e. the ground frame turned by theta; on the hub body, marker 1)."""
        import exudyn as exu

        m_J = np.asarray(self.mbs.GetObjectOutput(self.joint, exu.OutputVariableType.TorqueLocal), dtype=float)
        # J0 = C_NB0 Ra Rz(theta) = C_NB Ra (the constraint holds): J0 components -> hub axes is Ra
        return self.Ra @ m_J


def drive_torque_columns(joint: HubDriveJoint | None) -> dict[str, float]:
    """The extra torque columns of one output row (empty without a drive)."""
    if joint is None:
        return {}
    tq = joint.torque_B()
    return {c: float(v) for c, v in zip(TORQUE_COLUMNS, tq, strict=True)}


def restore_linear_momentum(
    scenario: Scenario, state: ModelState, mp: MassProperties, dep: Deployment, P_target: NDArray
) -> NDArray:
    """Give the whole model the rigid translation velocity that brings its momentum back to ``P_target``
    (the driven hub's counterpart of ``momentum.restore_momentum``: no rigid rotation, the drive takes the angular
    reaction). Returns dv."""
    M, _, P0, _ = momentum(scenario, state, mp, dep)
    dv = (np.asarray(P_target) - P0) / M  # a rigid translation changes P by M dv exactly
    add_rigid_velocity(state, dv, np.zeros(3))
    return dv
