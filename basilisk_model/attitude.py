"""The hub attitude in Basilisk's terms: MRP conversions, and the initial attitude and rates from the scenario."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from scenarios.frames import dcm_body_from_orbital, euler_rate_matrix, quaternion_from_dcm, skew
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
    """C_BN(0) and omega_BN_B(0) from the scenario's attitude and angle rates, angles of its attitude convention
    (``[attitude] convention``, docs/conventions.md)."""
    ini = scenario.initial
    orbit = scenario.orbit.kepler
    conv = scenario.attitude.convention
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv)
    C_ON = orbit.dcm_orbital_from_inertial(0.0)
    thetadot = float(orbit.true_anomaly_rate_radps(0.0))
    rates = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    E = euler_rate_matrix(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv)
    omega = E @ rates + C_BO @ np.array([0.0, 0.0, thetadot])
    return C_BO @ C_ON, omega
