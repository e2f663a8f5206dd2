"""The hub attitude in Basilisk's terms: MRP conversions, and the initial attitude and rates from the scenario."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from scenarios.frames import quaternion_from_dcm, skew
from scenarios.schema import Scenario


def mrp_to_dcm(sigma: NDArray[np.float64]) -> NDArray[np.float64]:
    """[BN] from the MRP sigma_BN: I + (8 S^2 - 4 (1 - s^2) S) / (1 + s^2)^2, S = skew(sigma)."""
    s = np.asarray(sigma, dtype=float).ravel()
    S = skew(s)
    s2 = float(s @ s)
    return np.eye(3) + (8.0 * S @ S - 4.0 * (1.0 - s2) * S) / (1.0 + s2) ** 2


def dcm_to_mrp(C_BN: NDArray[np.float64]) -> NDArray[np.float64]:
    """The short MRP set sigma_BN of [BN]."""
    q = quaternion_from_dcm(C_BN)  # q0 >= 0: the short MRP set
    return q[1:] / (1.0 + q[0])


def initial_hub_rates(scenario: Scenario) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """C_BN(0) and omega_BN_B(0) as the problem statement composes them from the scenario's attitude and angle rates
    (``Scenario.initial_C_BN``, ``InitialSpec.omega_BN_B``; docs/conventions.md). The model runs no driven hub."""
    return scenario.initial_C_BN(), scenario.initial.omega_BN_B(scenario.orbit, scenario.attitude)
