"""Frames, the angle convention and the Kepler orbit, each against an independent construction."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from scenarios.frames import (
    angles_from_dcm,
    dcm_body_from_orbital,
    dcm_from_quaternion,
    euler_rate_matrix,
    orbital_frame_axes,
    quaternion_from_dcm,
)
from scenarios.orbit import KeplerOrbit

RNG = np.random.default_rng(20261213)


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    """Active rotation of vectors about a unit axis (an independent construction)."""
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_dcm_matches_successive_axis_rotations():
    """C_BO rows are the body axes obtained by rotating the orbital triad: roll about x0, yaw about the
    displaced y, pitch about the body z (Lips & Modi Fig. 1b). Exact up to round-off (1e-14)."""
    for _ in range(20):
        roll, pitch = RNG.uniform(-np.pi, np.pi, 2)
        yaw = RNG.uniform(-1.5, 1.5)
        axes = np.eye(3)  # columns: x, y, z in orbital components
        axes = rodrigues(axes[:, 0], roll) @ axes
        axes = rodrigues(axes[:, 1], yaw) @ axes
        axes = rodrigues(axes[:, 2], pitch) @ axes
        np.testing.assert_allclose(dcm_body_from_orbital(roll, yaw, pitch), axes.T, atol=1e-14)


def test_angle_extraction_round_trip():
    """angles_from_dcm inverts dcm_body_from_orbital away from the yaw singularity (round-off, 1e-12)."""
    for _ in range(50):
        ang = np.array([RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5), RNG.uniform(-np.pi, np.pi)])
        back = np.array(angles_from_dcm(dcm_body_from_orbital(*ang)))
        np.testing.assert_allclose(back, ang, atol=1e-12)


def test_euler_rate_matrix_against_finite_differences():
    """omega_BO_B = E(angles) angle-rates, checked against skew(omega) = -dC/dt C^T by central differences
    (step 1e-6, truncation ~1e-12, so tolerance 1e-8)."""
    for _ in range(10):
        ang0 = np.array([RNG.uniform(-3, 3), RNG.uniform(-1.4, 1.4), RNG.uniform(-3, 3)])
        rates = RNG.normal(size=3)
        h = 1e-6
        Cp = dcm_body_from_orbital(*(ang0 + h * rates))
        Cm = dcm_body_from_orbital(*(ang0 - h * rates))
        C = dcm_body_from_orbital(*ang0)
        W = -(Cp - Cm) / (2 * h) @ C.T
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(euler_rate_matrix(*ang0) @ rates, omega, atol=1e-8)


def test_quaternion_round_trip():
    """quaternion_from_dcm and dcm_from_quaternion are inverse for random rotations, all Shepperd branches."""
    for _ in range(50):
        C = dcm_body_from_orbital(RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5), RNG.uniform(-np.pi, np.pi))
        q = quaternion_from_dcm(C)
        assert q[0] >= 0 and abs(np.linalg.norm(q) - 1) < 1e-14
        np.testing.assert_allclose(dcm_from_quaternion(q), C, atol=1e-13)


@pytest.mark.parametrize("e", [0.0, 0.1, 0.6])
def test_kepler_orbit_against_two_body_integration(e):
    """R(t) from Kepler's equation against a direct integration of the two-body problem
    (DOP853 at rtol 1e-12 over 1.5 orbits: tolerance 1e-8 of the radius)."""
    kep = KeplerOrbit(3.986004418e14, 6378137.0 + 6.0e6, e, np.radians(30.0))
    r0, v0 = kep.state_N(0.0)
    mu = kep.mu_m3ps2

    def f(t, y):
        r = y[:3]
        return np.concatenate((y[3:], -mu * r / np.linalg.norm(r) ** 3))

    t = np.linspace(0, 1.5 * kep.period_s, 301)
    sol = solve_ivp(f, (0, t[-1]), np.concatenate((r0, v0)), t_eval=t, rtol=1e-12, atol=1e-6, method="DOP853")
    r_kep, v_kep = kep.state_N(t)
    scale = kep.semi_major_axis_m
    np.testing.assert_allclose(r_kep, sol.y[:3].T, atol=1e-8 * scale)
    np.testing.assert_allclose(v_kep, sol.y[3:].T, atol=1e-8 * np.linalg.norm(v0))
    # theta' = h / r^2 and theta'' against differences of the continuous true anomaly
    nu = kep.true_anomaly_rad(t)
    assert np.all(np.diff(nu) > 0), "true anomaly must be continuous and increasing"
    h = 1e-2
    np.testing.assert_allclose(
        kep.true_anomaly_rate_radps(t), (kep.true_anomaly_rad(t + h) - kep.true_anomaly_rad(t - h)) / (2 * h), rtol=1e-7
    )
    np.testing.assert_allclose(
        kep.true_anomaly_accel_radps2(t),
        (kep.true_anomaly_rate_radps(t + h) - kep.true_anomaly_rate_radps(t - h)) / (2 * h),
        atol=1e-7 * kep.mean_motion_radps**2 * (1 + e) ** 4 / (1 - e) ** 3 + 1e-20,
    )


def test_orbital_frame_from_state_matches_true_anomaly_rotation():
    """C_ON built from (R, V) equals the rotation by the true anomaly about the orbit normal (round-off)."""
    kep = KeplerOrbit(3.986004418e14, 1.2378e7, 0.3)
    for t in np.linspace(0, kep.period_s, 7):
        r, v = kep.state_N(t)
        np.testing.assert_allclose(orbital_frame_axes(r, v), kep.dcm_orbital_from_inertial(t), atol=1e-14)


def test_paper_orbit_period():
    """6000 km altitude circular orbit: period 13 705 s (the paper's 0.05 orbit = 685 s)."""
    kep = KeplerOrbit(3.986004418e14, 6378137.0 + 6.0e6, 0.0)
    assert kep.period_s == pytest.approx(13705, abs=1.0)
