"""Frames, the angle convention and the Kepler orbit, each against an independent construction."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from scenarios.frames import (
    CONVENTIONS,
    DEFAULT_CONVENTION,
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


#: each convention written out by hand: the axes turned about, in order, by name (x0 / y0 of the orbital triad first,
#: then the displaced axes), independently of scenarios.frames.CONVENTIONS
BY_HAND = {
    "roll_x0_yaw_y_pitch_z": (("roll", 0), ("yaw", 1), ("pitch", 2)),
    "roll_y0_yaw_x_pitch_z": (("roll", 1), ("yaw", 0), ("pitch", 2)),
    "yaw_x0_roll_y_pitch_z": (("yaw", 0), ("roll", 1), ("pitch", 2)),
}


def _random_angles(convention: str) -> np.ndarray:
    """(roll, yaw, pitch) with the convention's middle angle away from its +-90 deg singularity."""
    middle = BY_HAND[convention][1][0]
    ang = {"roll": RNG.uniform(-np.pi, np.pi), "yaw": RNG.uniform(-np.pi, np.pi), "pitch": RNG.uniform(-np.pi, np.pi)}
    ang[middle] = RNG.uniform(-1.5, 1.5)
    return np.array([ang["roll"], ang["yaw"], ang["pitch"]])


def test_every_convention_is_listed_by_hand():
    """The test's hand-written table covers exactly the conventions the scenarios accept, the library's first."""
    assert set(BY_HAND) == set(CONVENTIONS) and DEFAULT_CONVENTION == "roll_x0_yaw_y_pitch_z"


@pytest.mark.parametrize("convention", sorted(BY_HAND))
def test_convention_dcm_matches_successive_axis_rotations(convention):
    """For each attitude convention, C_BO rows are the body axes obtained by turning the orbital triad about the
    named axes in the named order (Rodrigues' formula about the current, displaced axis). Round-off (1e-14)."""
    for _ in range(20):
        ang = _random_angles(convention)
        value = dict(zip(("roll", "yaw", "pitch"), ang))
        axes = np.eye(3)
        for name, axis in BY_HAND[convention]:
            axes = rodrigues(axes[:, axis], value[name]) @ axes
        np.testing.assert_allclose(dcm_body_from_orbital(*ang, convention), axes.T, atol=1e-14)


@pytest.mark.parametrize("convention", sorted(BY_HAND))
def test_convention_angle_extraction_round_trip(convention):
    """angles_from_dcm inverts dcm_body_from_orbital in every convention, one matrix and a stack of them, away
    from the middle angle's singularity (round-off, 1e-12)."""
    angs = np.array([_random_angles(convention) for _ in range(50)])
    Cs = np.stack([dcm_body_from_orbital(*a, convention) for a in angs])
    back = np.array(angles_from_dcm(Cs, convention)).T
    np.testing.assert_allclose(back, angs, atol=1e-12)
    np.testing.assert_allclose(np.array(angles_from_dcm(Cs[0], convention)), angs[0], atol=1e-12)


@pytest.mark.parametrize("convention", sorted(BY_HAND))
def test_convention_rate_matrix_against_finite_differences(convention):
    """omega_BO_B = E [roll', yaw', pitch'] in every convention, against skew(omega) = -dC/dt C^T by central
    differences (step 1e-6, truncation ~1e-12: tolerance 1e-8)."""
    for _ in range(10):
        ang0 = _random_angles(convention)
        rates = RNG.normal(size=3)
        h = 1e-6
        Cp = dcm_body_from_orbital(*(ang0 + h * rates), convention)
        Cm = dcm_body_from_orbital(*(ang0 - h * rates), convention)
        C = dcm_body_from_orbital(*ang0, convention)
        W = -(Cp - Cm) / (2 * h) @ C.T
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(euler_rate_matrix(*ang0, convention) @ rates, omega, atol=1e-8)


def test_roll_axis_at_zero_attitude():
    """At zero attitude a roll rate turns the hub about the local vertical x0 in the library convention and about
    the along-track axis y0 in the two aerospace-named ones (exact)."""
    E = {c: euler_rate_matrix(0.0, 0.0, 0.0, c) for c in BY_HAND}
    np.testing.assert_array_equal(E["roll_x0_yaw_y_pitch_z"][:, 0], [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(E["roll_y0_yaw_x_pitch_z"][:, 0], [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(E["yaw_x0_roll_y_pitch_z"][:, 0], [0.0, 1.0, 0.0])
    for c in BY_HAND:
        np.testing.assert_array_equal(E[c][:, 2], [0.0, 0.0, 1.0])


def test_unknown_convention_is_refused():
    with pytest.raises(ValueError, match="unknown attitude convention"):
        dcm_body_from_orbital(0.0, 0.0, 0.0, "roll_z0")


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


@pytest.mark.parametrize("eccentricity", [0.0, 0.05, 0.5, 0.9])
def test_kepler_scalar_path_equals_the_array_path(eccentricity):
    """``KeplerOrbit.eccentric_anomaly_rad`` solves a plain float in scalar arithmetic (the Exudyn model's output
    rows): the same Newton iteration as the array path, so the same root to a few ulp (measured <= 2 ulp up to
    e = 0.5 and 16 ulp, 3.2e-15 relative, at 0.9: the tolerance 1e-14), and a root of Kepler's equation."""
    import scenarios

    kep = scenarios.load("analytic_pitch_eccentric", [f"orbit.eccentricity={eccentricity}"]).orbit.kepler
    t = np.linspace(-1.0e4, 5.0e4, 601)
    E_array = kep.eccentric_anomaly_rad(t)
    E_scalar = np.array([kep.eccentric_anomaly_rad(float(x)) for x in t])
    np.testing.assert_allclose(E_scalar, E_array, rtol=1e-14, atol=1e-14)
    M = kep.mean_anomaly0_rad + kep.mean_motion_radps * t
    np.testing.assert_allclose(E_scalar - eccentricity * np.sin(E_scalar), M, rtol=1e-14, atol=1e-13)


@pytest.mark.parametrize("eccentricity", [0.0, 0.1, 0.5])
def test_orbital_frame_stack_equals_the_scalar_one(eccentricity):
    """``KeplerOrbit.dcm_orbital_from_inertial_stack`` (the vectorised C_ON of every time) equals the scalar
    ``dcm_orbital_from_inertial`` at each time (the two differ only by the true anomaly's scalar and array paths, a
    few ulp of an angle of at most ~20 rad: tolerance 1e-13), and C_ON built from the orbit's (R, V) (round-off)."""
    import scenarios

    kep = scenarios.load("analytic_pitch_eccentric", [f"orbit.eccentricity={eccentricity}"]).orbit.kepler
    t = np.linspace(-0.5, 3.0, 97) * kep.period_s
    stack = kep.dcm_orbital_from_inertial_stack(t)
    assert stack.shape == (t.size, 3, 3)
    scalar = np.array([kep.dcm_orbital_from_inertial(float(x)) for x in t])
    np.testing.assert_allclose(stack, scalar, rtol=0, atol=1e-13)
    r, v = kep.state_N(t)
    np.testing.assert_allclose(stack, [orbital_frame_axes(ri, vi) for ri, vi in zip(r, v)], rtol=0, atol=1e-13)
    assert kep.dcm_orbital_from_inertial_stack(t[3]).shape == (3, 3)  # one time: one matrix
