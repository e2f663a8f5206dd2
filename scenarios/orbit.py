"""Keplerian orbit of the system centre of mass (orbit-attitude coupling neglected).

The orbit is in the inertial X-Y plane, perigee on +X, motion counter-clockwise
about +Z, so the orbit normal z0 is +Z. Time origin t = 0 is the start of the
simulation, where the true anomaly is ``true_anomaly0_rad``
(``docs/conventions.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class KeplerOrbit:
    """Two-body orbit given by perigee radius, eccentricity and true anomaly at t = 0."""

    mu_m3ps2: float
    perigee_radius_m: float
    eccentricity: float
    true_anomaly0_rad: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.eccentricity < 1.0:
            raise ValueError(f"eccentricity must be in [0, 1), got {self.eccentricity}")
        if self.perigee_radius_m <= 0.0 or self.mu_m3ps2 <= 0.0:
            raise ValueError("perigee radius and mu must be positive")

    @cached_property
    def semi_major_axis_m(self) -> float:
        return self.perigee_radius_m / (1.0 - self.eccentricity)

    @cached_property
    def semi_latus_rectum_m(self) -> float:
        return self.perigee_radius_m * (1.0 + self.eccentricity)

    @cached_property
    def mean_motion_radps(self) -> float:
        return float(np.sqrt(self.mu_m3ps2 / self.semi_major_axis_m**3))

    @cached_property
    def period_s(self) -> float:
        return 2.0 * np.pi / self.mean_motion_radps

    @cached_property
    def mean_anomaly0_rad(self) -> float:
        e, nu = self.eccentricity, self.true_anomaly0_rad
        E = 2.0 * np.arctan2(np.sqrt(1 - e) * np.sin(nu / 2), np.sqrt(1 + e) * np.cos(nu / 2))
        return float(E - e * np.sin(E))

    def eccentric_anomaly_rad(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Solve Kepler's equation ``M = E - e sin E`` by Newton iteration (vectorised; a plain float is solved in
        scalar arithmetic, ~30x cheaper for the one time an output row asks for, equal to the array path to a few
        ulp)."""
        e = self.eccentricity
        if type(t_s) is float:
            Ms = self.mean_anomaly0_rad + self.mean_motion_radps * t_s
            Es = Ms + e * math.sin(Ms)
            for _ in range(50):
                dEs = (Es - e * math.sin(Es) - Ms) / (1.0 - e * math.cos(Es))
                Es = Es - dEs
                if abs(dEs) < 1e-15 * (1.0 + abs(Es)):
                    break
            return np.float64(Es)
        M = self.mean_anomaly0_rad + self.mean_motion_radps * np.asarray(t_s, dtype=float)
        E = M + e * np.sin(M)
        for _ in range(50):
            dE = (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
            E = E - dE
            if np.all(np.abs(dE) < 1e-15 * (1.0 + np.abs(E))):
                break
        return E

    def true_anomaly_rad(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """True anomaly, continuous (not wrapped) in time."""
        # nu - E is small and periodic, so nu stays continuous with E
        E = self.eccentric_anomaly_rad(t_s)
        if type(t_s) is float:  # one time: scalar arithmetic (as eccentric_anomaly_rad)
            e = self.eccentricity
            beta = e / (1.0 + math.sqrt(1.0 - e * e))
            Es = float(E)
            return np.float64(Es + 2.0 * math.atan2(beta * math.sin(Es), 1.0 - beta * math.cos(Es)))
        return E + self._nu_minus_E(E)

    def _nu_minus_E(self, E: NDArray[np.float64]) -> NDArray[np.float64]:
        e = self.eccentricity
        beta = e / (1.0 + np.sqrt(1.0 - e * e))
        return 2.0 * np.arctan2(beta * np.sin(E), 1.0 - beta * np.cos(E))

    def radius_m(self, t_s: ArrayLike) -> NDArray[np.float64]:
        nu = self.true_anomaly_rad(t_s)
        return self.semi_latus_rectum_m / (1.0 + self.eccentricity * np.cos(nu))

    def true_anomaly_rate_radps(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """``theta' = h / r^2``."""
        r = self.radius_m(t_s)
        h = np.sqrt(self.mu_m3ps2 * self.semi_latus_rectum_m)
        return h / r**2

    def true_anomaly_accel_radps2(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """``theta'' = -2 theta' r' / r``, with ``r' = sqrt(mu / p) e sin(theta)``."""
        nu = self.true_anomaly_rad(t_s)
        r = self.semi_latus_rectum_m / (1.0 + self.eccentricity * np.cos(nu))
        rdot = np.sqrt(self.mu_m3ps2 / self.semi_latus_rectum_m) * self.eccentricity * np.sin(nu)
        h = np.sqrt(self.mu_m3ps2 * self.semi_latus_rectum_m)
        return -2.0 * (h / r**2) * rdot / r

    def state_N(self, t_s: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Inertial position and velocity of the system CM, shape (..., 3) each."""
        nu = self.true_anomaly_rad(t_s)
        p, e, mu = self.semi_latus_rectum_m, self.eccentricity, self.mu_m3ps2
        r = p / (1.0 + e * np.cos(nu))
        zero = np.zeros_like(nu)
        r_N = np.stack((r * np.cos(nu), r * np.sin(nu), zero), axis=-1)
        k = np.sqrt(mu / p)
        v_N = np.stack((-k * np.sin(nu), k * (e + np.cos(nu)), zero), axis=-1)
        return r_N, v_N

    def dcm_orbital_from_inertial(self, t_s: float) -> NDArray[np.float64]:
        """``C_ON`` at one time: rotation by the true anomaly about the orbit normal."""
        nu = float(self.true_anomaly_rad(float(t_s)))
        c, s = math.cos(nu), math.sin(nu)
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])

    def dcm_orbital_from_inertial_stack(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """``C_ON`` at every time of ``t_s``, shape ``(*t.shape, 3, 3)``: :meth:`dcm_orbital_from_inertial` (the
        rotation by the true anomaly about the orbit normal) for an array of times, in one vectorised pass."""
        nu = np.asarray(self.true_anomaly_rad(np.asarray(t_s, dtype=float)), dtype=float)
        c, s = np.cos(nu), np.sin(nu)
        C = np.zeros((*nu.shape, 3, 3))
        C[..., 0, 0] = c
        C[..., 0, 1] = s
        C[..., 1, 0] = -s
        C[..., 1, 1] = c
        C[..., 2, 2] = 1.0
        return C
