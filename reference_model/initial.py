"""The reference model's state at t = 0 (docs/reference-model.md, section 5.1, "Initial state"): attitude and rates
from the scenario (angles of its attitude convention), modal amplitudes from the L2 projection of the prescribed
first-mode shape, and modal rates that leave the material at rest relative to the hub."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from reference_model.model import ReferenceModel
from scenarios.frames import quaternion_from_dcm
from scenarios.schema import Scenario
from scenarios.shapes import first_mode_shape


def initial_omega_B(sc: Scenario) -> NDArray[np.float64]:
    """The hub's inertial angular velocity at t = 0, hub axes, as the problem statement composes it from the scenario's
    angle rates (``InitialSpec.omega_BN_B``: the free hub's; a driven hub's run takes the drive's rate instead, and the
    ``auto`` method rule reads this one)."""
    return sc.initial.omega_BN_B(sc.orbit, sc.attitude)


def initial_state(model: ReferenceModel) -> NDArray[np.float64]:
    """State at t = 0 from the scenario's attitude and rates (angles of its attitude convention) and initial boom
    deflections (the tip fraction, also when given as a first-mode coordinate; docs/conventions.md)."""
    sc = model.scenario
    y = np.zeros(model.n_y)
    y[0:4] = quaternion_from_dcm(sc.initial_C_BN())
    y[4:7] = initial_omega_B(sc)
    for b in model.booms:
        if not b.flexible:
            continue
        B = model.basis
        L0 = float(b.spec.profile.length_at(0.0))
        U0 = b.spec.profile.rate_at(0.0)
        shape, _ = first_mode_shape(B.xi)
        a = np.concatenate(
            (
                B.project(b.spec.tip_v_initial_fraction * L0 * shape),
                B.project(b.spec.tip_w_initial_fraction * L0 * shape),
            )
        )
        # zero transverse material velocity relative to the hub: phi.adot = -xi_dot phi'.a
        xid = U0 * (1.0 - B.xi) / L0
        n = b.n
        adot = np.concatenate((B.project(-xid * (B.dphi @ a[:n])), B.project(-xid * (B.dphi @ a[n:]))))
        y[7 + b.q_slice.start : 7 + b.q_slice.stop] = a
        y[7 + model.n_q + b.q_slice.start : 7 + model.n_q + b.q_slice.stop] = adot
    return y
