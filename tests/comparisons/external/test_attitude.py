"""Another tool's attitude in any representation, converted to the schema's angles and rates
(``comparisons.external.attitude``, ``docs/external/attitude.md``).

The independent truth: a known C_BO built with ``scenarios.frames`` (scalar, sample by sample) from chosen schema
angles, C_BN = C_BO C_ON(t) with the scalar ``KeplerOrbit.dcm_orbital_from_inertial``, and each representation of
C_BR generated from it by scipy's ``Rotation`` (an implementation that shares no code with the module). The module
must give back the chosen angles to round-off.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import scenarios
from comparisons.core.errors import InputError
from comparisons.external.attitude import (
    EULER_SEQUENCES,
    NORM_TOL,
    ORTHO_TOL,
    AttitudeError,
    AttitudeSpec,
    RatesSpec,
    dcm_from_euler,
    dcm_from_quaternions,
    dcm_from_schema_angles,
    euler_rate_matrices,
    parse_attitude,
    parse_rates,
    rotation_stack,
    to_schema,
)
from scenarios.frames import (
    CONVENTIONS,
    angles_from_dcm,
    dcm_body_from_orbital,
    dcm_from_quaternion,
    euler_rate_matrix,
    rot1,
    rot2,
    rot3,
)

RNG = np.random.default_rng(20260423)
CIRCULAR = "gg_pitch_impulse_fixed_flexible"  # e = 0, convention roll_y0_yaw_x_pitch_z
ECCENTRIC = "analytic_pitch_eccentric"  # e = 0.1, the default convention
ROUND_OFF = 1e-12  # rad: a few conversions of O(1) numbers, the middle angle kept 0.17 rad from its singularity
DOC = Path(__file__).resolve().parents[3] / "docs" / "external" / "attitude.md"


def scenario(name: str, convention: str | None = None):
    return scenarios.load(name, [f"attitude.convention={convention}"] if convention else [])


def scenario_cases():
    """Both orbits, and every convention on the eccentric one."""
    yield scenario(CIRCULAR)
    for conv in CONVENTIONS:
        yield scenario(ECCENTRIC, conv)


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def random_angles(n: int) -> np.ndarray:
    """(roll, yaw, pitch) anywhere in (-pi, pi) (limit the middle one with :func:`middle_limited`)."""
    return RNG.uniform(-np.pi, np.pi, (n, 3))


def middle_limited(sc, angles: np.ndarray, limit: float = 1.4) -> np.ndarray:
    middle = CONVENTIONS[sc.attitude.convention][1][0]
    col = ("roll", "yaw", "pitch").index(middle)
    angles = angles.copy()
    angles[:, col] *= limit / np.pi  # uniform in (-limit, limit)
    return angles


def truth(sc, angles: np.ndarray, t: np.ndarray, frame: str) -> np.ndarray:
    """C_BR of every sample, the independent way: scenarios.frames sample by sample, the scalar C_ON(t)."""
    conv = sc.attitude.convention
    C_BO = np.array([dcm_body_from_orbital(*a, conv) for a in angles])
    if frame == "orbital":
        return C_BO
    return np.array([C @ sc.orbit.kepler.dcm_orbital_from_inertial(float(tk)) for C, tk in zip(C_BO, t)])


def assert_angles(out, angles: np.ndarray, atol: float = ROUND_OFF) -> None:
    got = np.column_stack((out.roll_rad, out.yaw_rad, out.pitch_rad))
    np.testing.assert_allclose(wrap(got - angles), 0.0, atol=atol)


def spec(**table) -> AttitudeSpec:
    return parse_attitude(table)


# --------------------------------------------------------------------------------- vectorised = scalar


def test_vectorised_helpers_equal_the_scalar_frames():
    """rotation_stack, dcm_from_quaternions, dcm_from_schema_angles and euler_rate_matrices are the scalar
    scenarios.frames functions (rot1/2/3, dcm_from_quaternion, dcm_body_from_orbital, euler_rate_matrix) for arrays:
    equal to round-off (1e-15 on O(1) entries) at random arguments, in every convention."""
    a = RNG.uniform(-4, 4, 20)
    for axis, rot in enumerate((rot1, rot2, rot3)):
        np.testing.assert_allclose(rotation_stack(axis, a), [rot(x) for x in a], atol=1e-15)
    q = RNG.normal(size=(20, 4)) * 3.0  # not normalised: both normalise
    np.testing.assert_allclose(dcm_from_quaternions(q), [dcm_from_quaternion(x) for x in q], atol=1e-15)
    ang = RNG.uniform(-3, 3, (20, 3))
    for conv in CONVENTIONS:
        np.testing.assert_allclose(
            dcm_from_schema_angles(*ang.T, conv), [dcm_body_from_orbital(*x, conv) for x in ang], atol=1e-15
        )
        np.testing.assert_allclose(
            euler_rate_matrices(*ang.T, conv), [euler_rate_matrix(*x, conv) for x in ang], atol=1e-15
        )


@pytest.mark.parametrize("sequence", EULER_SEQUENCES)
def test_euler_convention_against_scipy(sequence):
    """The stated Euler convention, against scipy's: ``C_BR = R_c(a3) R_b(a2) R_a(a1)`` for ``sequence = "abc"``
    (successive frame rotations about the turning frame's axes, first first) is the transpose of scipy's
    *intrinsic* (upper-case) ``from_euler("ABC", [a1, a2, a3]).as_matrix()``: scipy's intrinsic sequence is the
    active rotation ``M = Ra(a1) Rb(a2) Rc(a3)`` taking R's axes onto B's (v_R = M v_B, so M = C_RB), and a frame
    rotation is the transpose of the active one (rot_k(a) = R_k(a)^T), so C_BR = M^T. Round-off (1e-14)."""
    letters = "".join("XYZ"[int(c) - 1] for c in sequence)
    a = RNG.uniform(-np.pi, np.pi, (50, 3))
    expected = np.swapaxes(Rotation.from_euler(letters, a).as_matrix(), 1, 2)
    np.testing.assert_allclose(dcm_from_euler(a, sequence), expected, atol=1e-14)
    assert len(set(EULER_SEQUENCES)) == 12 and sum(s[0] == s[2] for s in EULER_SEQUENCES) == 6


# ------------------------------------------------------------------------------ round trips, every repr


def representations(C_BR: np.ndarray, rng: np.random.Generator):
    """(table, values) for every representation and option of the same C_BR, each made by scipy."""
    body_to_ref = Rotation.from_matrix(np.swapaxes(C_BR, 1, 2))  # r.apply(v_B) = v_R: r.as_matrix() = C_RB
    ref_to_body = Rotation.from_matrix(C_BR)
    cols4, cols3, cols9 = ["a", "b", "c", "d"], ["a", "b", "c"], [f"c{i}" for i in range(9)]
    # scipy's as_quat() of the body-to-reference rotation is, read by Shuster's formula, the quaternion of C_BR
    xyzw = body_to_ref.as_quat()
    yield {"representation": "quaternion", "scalar": "last", "matrix": "C_BR"}, cols4, xyzw
    yield {"representation": "quaternion", "scalar": "first", "matrix": "C_BR"}, cols4, xyzw[:, [3, 0, 1, 2]]
    yield {"representation": "quaternion", "scalar": "last", "matrix": "C_RB"}, cols4, ref_to_body.as_quat()
    yield {"representation": "mrp", "matrix": "C_BR"}, cols3, body_to_ref.as_mrp()
    yield {"representation": "mrp", "matrix": "C_RB"}, cols3, ref_to_body.as_mrp()
    M = body_to_ref.as_matrix()  # C_RB, scipy's orthonormalised copy
    C = np.swapaxes(M, 1, 2)
    yield {"representation": "dcm", "order": "row", "matrix": "C_BR"}, cols9, C.reshape(-1, 9)
    yield {"representation": "dcm", "order": "column", "matrix": "C_BR"}, cols9, M.reshape(-1, 9)
    yield {"representation": "dcm", "order": "row", "matrix": "C_RB"}, cols9, M.reshape(-1, 9)
    for sequence in EULER_SEQUENCES:
        letters = "".join("XYZ"[int(c) - 1] for c in sequence)
        unit = ("rad", "deg")[int(rng.integers(2))]
        angles = body_to_ref.as_euler(letters, degrees=unit == "deg")
        yield {"representation": "euler", "sequence": sequence, "unit": unit}, cols3, angles


@pytest.mark.parametrize("frame", ["orbital", "inertial"])
def test_round_trip_every_representation_random_attitudes(frame):
    """200 random attitudes (the convention's middle angle within 1.4 rad), both orbits and every convention, both
    reference frames: every representation and option, generated by scipy from the known C_BR, gives back the
    schema angles to round-off (1e-12 rad) and C_BO to 1e-13."""
    for sc in scenario_cases():
        t = np.sort(RNG.uniform(0, sc.orbit.kepler.period_s, 200))
        angles = middle_limited(sc, random_angles(t.size))
        C_BR = truth(sc, angles, t, frame)
        C_BO = truth(sc, angles, t, "orbital")
        for table, cols, values in representations(C_BR, RNG):
            s = spec(**table, columns=cols, frame=frame)
            out = to_schema(s, values, t, sc, where="theirs.csv")
            assert_angles(out, angles)
            np.testing.assert_allclose(out.C_BO, C_BO, atol=1e-13, err_msg=str(table))
            assert out.omega_BN_B is None and out.angle_rates_radps is None


def test_schema_angles_in_another_convention():
    """The legacy path as a representation: the schema's angles in another named convention (or the scenario's
    own when none is named), in rad or deg, come back in the scenario's convention to round-off."""
    for sc in scenario_cases():
        t = np.linspace(0, 1000, 50)
        angles = middle_limited(sc, random_angles(t.size))
        C_BO = truth(sc, angles, t, "orbital")
        for conv in CONVENTIONS:
            r, y, p = angles_from_dcm(C_BO, conv)
            s = spec(representation="schema_angles", columns=["r", "y", "p"], convention=conv, unit="deg")
            out = to_schema(s, np.degrees(np.column_stack((r, y, p))), t, sc)
            assert_angles(out, angles)
        own = spec(representation="schema_angles", columns=["r", "y", "p"])
        assert_angles(to_schema(own, angles, t, sc), angles)


# ------------------------------------------------------------------------------------------ branch cases


def test_quaternion_sign_flips_mid_series():
    """q and -q are the same attitude: a series whose quaternions change sign at random rows (as an integrator
    keeping q0 >= 0, or a sign-continuous one, writes them) gives the same angles as the unflipped series (1e-15)
    and the truth (round-off); pitch stays continuous through the flips."""
    sc = scenario(ECCENTRIC)
    t = np.linspace(0, 3000, 300)
    angles = np.column_stack((0.3 * np.sin(t / 400), 0.2 * np.cos(t / 300), 0.5 + 2e-3 * t))
    C_BR = truth(sc, angles, t, "inertial")
    q = Rotation.from_matrix(np.swapaxes(C_BR, 1, 2)).as_quat()
    s = spec(representation="quaternion", columns=list("xyzw"), scalar="last", matrix="C_BR", frame="inertial")
    plain = to_schema(s, q, t, sc)
    signs = np.where(RNG.random(t.size) < 0.5, -1.0, 1.0)
    signs[100:] *= -1.0
    flipped = to_schema(s, q * signs[:, None], t, sc)
    for a, b in zip(
        (plain.roll_rad, plain.yaw_rad, plain.pitch_rad), (flipped.roll_rad, flipped.yaw_rad, flipped.pitch_rad)
    ):
        np.testing.assert_allclose(a, b, atol=1e-15)
    np.testing.assert_allclose(flipped.pitch_rad, angles[:, 2], atol=ROUND_OFF)


def test_pitch_unwrapped_through_180_deg():
    """A spinning hub: pitch grows through +-180 deg many times (steps of 0.5 rad); the schema's pitch is the
    continuous angle, starting in (-pi, pi] (round-off); roll and yaw stay in (-pi, pi]. Without rates the unwrap
    is numpy's (steps taken below pi); with rates a step of 4 rad (> pi, aliased for numpy.unwrap) is resolved by
    the step the pitch rate predicts (trapezoid, here exact for a constant spin)."""
    sc = scenario(CIRCULAR)
    t = np.arange(200) * 10.0
    spin = 0.05  # rad/s: 0.5 rad per step
    angles = np.column_stack((0.1 * np.ones_like(t), -0.2 * np.ones_like(t), 3.0 + spin * t))
    C_BR = truth(sc, angles, t, "orbital")
    s = spec(representation="dcm", columns=[f"c{i}" for i in range(9)], order="row", matrix="C_BR", frame="orbital")
    out = to_schema(s, C_BR.reshape(-1, 9), t, sc)
    np.testing.assert_allclose(out.pitch_rad, angles[:, 2], atol=ROUND_OFF)
    assert np.all(np.abs(out.roll_rad) <= np.pi) and np.all(np.abs(out.yaw_rad) <= np.pi)
    # a 4 rad step per sample: only the rate tells the turns
    fast = np.column_stack((angles[:, 0], angles[:, 1], 0.5 + 0.4 * t))
    C_BR = truth(sc, fast, t, "orbital")
    E = np.array([euler_rate_matrix(*a, sc.attitude.convention) for a in fast])
    nu_dot = sc.orbit.kepler.true_anomaly_rate_radps(t)
    w_BN_B = np.einsum("nij,j->ni", E, [0.0, 0.0, 0.4]) + C_BR[:, :, 2] * nu_dot[:, None]
    rates = parse_rates({"columns": ["wx", "wy", "wz"]})
    with_rates = to_schema(s, C_BR.reshape(-1, 9), t, sc, rates, w_BN_B)
    np.testing.assert_allclose(with_rates.pitch_rad, fast[:, 2], atol=1e-11)
    without = to_schema(s, C_BR.reshape(-1, 9), t, sc)
    assert np.abs(without.pitch_rad - fast[:, 2]).max() > 1.0  # numpy's unwrap aliases it, as documented


def test_mrp_shadow_set_switching():
    """Rotations of 150-210 deg (|sigma| about 1): sigma and its shadow set -sigma/|sigma|^2 alternate from row to
    row (Basilisk switches at |sigma| = 1), and rows at exactly 180 deg (|sigma| = 1, where sigma and -sigma are the
    same attitude) in both signs: every row gives the truth to round-off, in both matrix directions. Also huge
    |sigma| (1e200, the identity's limit) is the identity."""
    sc = scenario(CIRCULAR)
    n = 120
    axis = RNG.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    phi = RNG.uniform(np.radians(150), np.radians(210), n)
    phi[:10] = np.pi
    rot = Rotation.from_rotvec(axis * phi[:, None])  # body-to-reference
    C_BR = np.swapaxes(rot.as_matrix(), 1, 2)
    sigma = np.tan(phi / 4)[:, None] * axis  # scipy's as_mrp would pick the |sigma| <= 1 set; this is raw
    shadow = -sigma / np.sum(sigma**2, axis=1, keepdims=True)
    mixed = np.where((np.arange(n) % 2 == 0)[:, None], sigma, shadow)
    mixed[:10:3] *= -1.0  # |sigma| = 1: -sigma is the shadow of sigma
    assert (np.linalg.norm(mixed, axis=1) > 1).any() and (np.linalg.norm(mixed, axis=1) < 1).any()
    t = np.linspace(0, 100, n)
    angles = np.column_stack(angles_from_dcm(C_BR, sc.attitude.convention))
    for matrix, values in (("C_BR", mixed), ("C_RB", -mixed)):  # -sigma is the inverse rotation
        s = spec(representation="mrp", columns=["s1", "s2", "s3"], matrix=matrix, frame="orbital")
        out = to_schema(s, values, t, sc)
        np.testing.assert_allclose(out.C_BO, C_BR, atol=1e-14)
        assert_angles(out, angles)
    s = spec(representation="mrp", columns=["s1", "s2", "s3"], matrix="C_BR", frame="orbital")
    far = to_schema(s, np.array([[1e200, 0.0, 0.0], [0.0, -3e155, 3e155]]), np.zeros(2), sc)
    np.testing.assert_allclose(far.C_BO, np.broadcast_to(np.eye(3), (2, 3, 3)), atol=1e-15)


@pytest.mark.parametrize("sequence", EULER_SEQUENCES)
def test_euler_at_its_own_singularity(sequence):
    """At and near the singularity of *their* sequence (second angle 0 or pi for proper Euler, +-90 deg for
    Tait-Bryan, where their first and third angles are not separately defined), the conversion is still exact: it
    never inverts their representation (angles -> C is smooth everywhere), so C_BO equals scipy's from_euler
    matrix to round-off (1e-14) and the schema angles rebuild that C_BO to round-off, whichever (a1, a3) split the
    tool wrote. (The scenario's convention is chosen away from its own singularity: a Tait-Bryan "123" export at
    a2 = 90 deg is also at the singularity of the default convention, R3 R2 R1, so that case uses another.)"""
    sc = scenario(ECCENTRIC, "roll_y0_yaw_x_pitch_z" if sequence == "123" else None)
    letters = "".join("XYZ"[int(c) - 1] for c in sequence)
    proper = sequence[0] == sequence[2]
    singular = [0.0, np.pi] if proper else [np.pi / 2, -np.pi / 2]
    rows = []
    for a2 in singular:
        for eps in (0.0, 1e-12, -1e-9, 1e-6):
            a1, a3 = RNG.uniform(-np.pi, np.pi, 2)
            rows.append([a1, a2 + eps, a3])
    a = np.array(rows)
    C_BR = np.swapaxes(Rotation.from_euler(letters, a).as_matrix(), 1, 2)
    s = spec(representation="euler", columns=["a1", "a2", "a3"], sequence=sequence, frame="orbital")
    t = np.zeros(len(a))
    out = to_schema(s, a, t, sc)
    np.testing.assert_allclose(out.C_BO, C_BR, atol=1e-14)
    rebuilt = dcm_from_schema_angles(out.roll_rad, out.yaw_rad, out.pitch_rad, sc.attitude.convention)
    np.testing.assert_allclose(rebuilt, C_BR, atol=1e-14)


def test_float32_export_within_tolerance():
    """A float32 export (quaternion, dcm) is within NORM_TOL / ORTHO_TOL (its norm off ~1e-7), normalised (the nearest
    rotation for a matrix), and its angles are those of the float64 truth to float32 precision (1e-6 rad); a
    quaternion 0.9 NORM_TOL off is accepted and normalised."""
    sc = scenario(ECCENTRIC)
    t = np.linspace(0, 5000, 100)
    angles = middle_limited(sc, random_angles(t.size))
    C_BR = truth(sc, angles, t, "inertial")
    q = Rotation.from_matrix(np.swapaxes(C_BR, 1, 2)).as_quat().astype(np.float32)
    s = spec(representation="quaternion", columns=list("xyzw"), scalar="last", matrix="C_BR", frame="inertial")
    assert_angles(to_schema(s, q, t, sc), angles, atol=1e-6)
    assert_angles(to_schema(s, np.asarray(q, float) * (1 + 0.9 * NORM_TOL), t, sc), angles, atol=1e-6)
    d = spec(representation="dcm", columns=[f"c{i}" for i in range(9)], order="row", matrix="C_BR", frame="inertial")
    out = to_schema(d, C_BR.reshape(-1, 9).astype(np.float32), t, sc)
    assert_angles(out, angles, atol=1e-6)
    np.testing.assert_allclose(
        out.C_BO @ np.swapaxes(out.C_BO, 1, 2), np.broadcast_to(np.eye(3), (100, 3, 3)), atol=1e-14
    )


def test_non_finite_rows_are_nan_and_skipped_by_the_unwrap():
    """A row with a non-finite value (their tool's NaN) is NaN in every output, as the schema's reader leaves a NaN
    (a diverged row is the comparison's to judge, not an input error); the other rows are unchanged and pitch is
    unwrapped across it."""
    sc = scenario(CIRCULAR)
    t = np.arange(50) * 20.0
    angles = np.column_stack((0.1 * np.ones(50), 0.2 * np.ones(50), 3.0 + 0.1 * np.arange(50)))
    C_BR = truth(sc, angles, t, "orbital")
    q = Rotation.from_matrix(np.swapaxes(C_BR, 1, 2)).as_quat()
    q[7, 2] = np.nan
    q[8] = np.inf
    s = spec(representation="quaternion", columns=list("xyzw"), scalar="last", matrix="C_BR", frame="orbital")
    w = np.zeros((50, 3))
    out = to_schema(s, q, t, sc, parse_rates({"columns": ["a", "b", "c"], "relative_to": "orbital"}), w)
    bad = np.zeros(50, bool)
    bad[[7, 8]] = True
    for a in (out.roll_rad, out.yaw_rad, out.pitch_rad, *out.omega_BN_B.T, *out.angle_rates_radps.T):
        assert np.isnan(a[bad]).all() and np.isfinite(a[~bad]).all()
    np.testing.assert_allclose(out.pitch_rad[~bad], angles[~bad, 2], atol=ROUND_OFF)


# ---------------------------------------------------------------------------------------------------- rates


def smooth_motion(t: np.ndarray):
    """Schema angles as smooth functions of time with their exact derivatives (pitch spinning through +-180 deg)."""
    angles = np.column_stack((0.3 * np.sin(2e-3 * t + 0.2), 0.4 * np.cos(1.5e-3 * t), 0.1 + 4e-3 * t))
    rates = np.column_stack(
        (0.3 * 2e-3 * np.cos(2e-3 * t + 0.2), -0.4 * 1.5e-3 * np.sin(1.5e-3 * t), np.full_like(t, 4e-3))
    )
    return angles, rates


def omega_by_differences(C: np.ndarray, h: float) -> np.ndarray:
    """omega_XY_X from [omega x] = -dC/dt C^T, central differences of C(t - h), C(t), C(t + h) (stacked by 3)."""
    Cm, C0, Cp = C[0::3], C[1::3], C[2::3]
    W = -(Cp - Cm) / (2 * h) @ np.swapaxes(C0, 1, 2)
    return np.column_stack((W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1])) / 2


@pytest.mark.parametrize("frame", ["orbital", "inertial"])
@pytest.mark.parametrize("axes", ["body", "orbital", "reference"])
@pytest.mark.parametrize("relative_to", ["inertial", "orbital"])
def test_rates_every_axes_and_relative_to(frame, axes, relative_to):
    """Rates in every axes x relative_to, attitude in both frames, both orbits: the truth is omega_BN_B and
    omega_BO_B from central differences of C_BN(t) = C_BO(t) C_ON(t) and C_BO(t) built by scenarios.frames (step
    0.01 s: truncation h^2 omega^3 / 6 ~ 1e-15, round-off ~1e-16 / h; measured against the closed form 2e-12 rad/s
    on rates of ~5e-3), written in the declared axes and unit; the module must give omega_BN_B back and the angles'
    derivatives equal to the exact derivatives of the chosen angle functions (measured 2e-12 rad/s; tolerance
    1e-10 rad/s for both)."""
    for sc in (scenario(CIRCULAR), scenario(ECCENTRIC)):
        kep = sc.orbit.kepler
        t = np.linspace(0, 0.9 * kep.period_s, 60)
        angles, angle_rates = smooth_motion(t)
        h = 0.01
        tt = np.stack((t - h, t, t + h), axis=1).reshape(-1)
        big = smooth_motion(tt)[0]
        C_BO3 = truth(sc, big, tt, "orbital")
        C_BN3 = truth(sc, big, tt, "inertial")
        w_BO_B = omega_by_differences(C_BO3, h)
        w_BN_B = omega_by_differences(C_BN3, h)
        C_BO, C_BN = C_BO3[1::3], C_BN3[1::3]
        C_BR = C_BN if frame == "inertial" else C_BO
        w = w_BN_B if relative_to == "inertial" else w_BO_B
        if axes == "orbital":
            w = np.einsum("nji,nj->ni", C_BO, w)  # C_OB w_B
        elif axes == "reference":
            w = np.einsum("nji,nj->ni", C_BR, w)
        values = np.swapaxes(C_BR, 1, 2).reshape(-1, 9)  # column-major C_BR
        s = spec(representation="dcm", columns=[f"c{i}" for i in range(9)], order="column", matrix="C_BR", frame=frame)
        r = parse_rates({"columns": ["p", "q", "r"], "unit": "deg/s", "axes": axes, "relative_to": relative_to})
        out = to_schema(s, values, t, sc, r, np.degrees(w))
        np.testing.assert_allclose(out.omega_BN_B, w_BN_B, rtol=0, atol=1e-10)
        np.testing.assert_allclose(out.angle_rates_radps, angle_rates, rtol=0, atol=1e-10)
        np.testing.assert_allclose(out.pitch_rad, angles[:, 2], atol=ROUND_OFF)


@pytest.mark.parametrize("name", [CIRCULAR, ECCENTRIC])
def test_hub_at_rest_in_the_orbital_frame(name):
    """Closed form: a hub at rest in O has omega_BO = 0 and omega_BN_B = C_BO (0, 0, nu'), nu' = h / r^2 (O turns
    about z0 at the true-anomaly rate, docs/conventions.md). Given as omega_BN in body, orbital and reference axes
    (z0 = Z, so (0, 0, nu') in O and N alike), or as omega_BO = 0 in any axes, in rpm: omega_BN_B is C_BO (0, 0,
    nu') and the angle rates are zero (round-off)."""
    sc = scenario(name)
    kep = sc.orbit.kepler
    t = np.linspace(0, kep.period_s, 40)
    angles = np.tile([0.3, -0.5, 1.0], (t.size, 1))
    C_BN = truth(sc, angles, t, "inertial")
    C_BO = truth(sc, angles, t, "orbital")
    r_N, v_N = kep.state_N(t)
    nu_dot = np.linalg.norm(np.cross(r_N, v_N), axis=1) / np.sum(r_N**2, axis=1)  # h / r^2
    expected = C_BO[:, :, 2] * nu_dot[:, None]
    z = np.column_stack((0 * t, 0 * t, nu_dot))
    to_rpm = 60 / (2 * np.pi)
    cases = [("body", "inertial", expected), ("orbital", "inertial", z), ("reference", "inertial", z)]
    cases += [(axes, "orbital", 0 * z) for axes in ("body", "orbital", "reference")]
    for frame, C_BR in (("inertial", C_BN), ("orbital", C_BO)):
        q = Rotation.from_matrix(np.swapaxes(C_BR, 1, 2)).as_quat()
        s = spec(representation="quaternion", columns=list("xyzw"), scalar="last", matrix="C_BR", frame=frame)
        for axes, rel, w in cases:
            r = parse_rates({"columns": ["a", "b", "c"], "unit": "rpm", "axes": axes, "relative_to": rel})
            out = to_schema(s, q, t, sc, r, w * to_rpm)
            np.testing.assert_allclose(out.omega_BN_B, expected, rtol=1e-12, atol=1e-18)
            np.testing.assert_allclose(out.angle_rates_radps, 0.0, atol=1e-17)


def test_rate_units():
    """rad/s, deg/s and rpm: 1 rpm = 2 pi / 60 rad/s, 1 deg/s = pi / 180 rad/s (exact factors)."""
    sc = scenario(CIRCULAR)
    s = spec(representation="schema_angles", columns=["r", "y", "p"])
    w = np.array([[1.0, -2.0, 3.0]])
    for unit, factor in (("rad/s", 1.0), ("deg/s", np.pi / 180), ("rpm", 2 * np.pi / 60)):
        out = to_schema(
            s, np.zeros((1, 3)), np.zeros(1), sc, parse_rates({"columns": ["a", "b", "c"], "unit": unit}), w
        )
        np.testing.assert_allclose(out.omega_BN_B, w * factor, rtol=1e-15)


# -------------------------------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "table, message",
    [
        ("not a table", "attitude: a table"),
        ({"columns": ["a", "b", "c"]}, "attitude.representation: required, one of"),
        (
            {"representation": ["quaternion", "mrp"], "columns": ["a"]},
            "attitude.representation: one representation per table, got 2",
        ),
        ({"representation": "rodrigues", "columns": ["a"]}, "attitude.representation: one of ['quaternion'"),
        (
            {"representation": "mrp", "columns": ["a", "b", "c"], "matrix": "C_BR", "frame": "orbital", "colour": 1},
            "attitude.colour: unknown key ('mrp' takes",
        ),
        (
            {
                "representation": "quaternion",
                "columns": list("abcd"),
                "scalar": "first",
                "matrix": "C_BR",
                "frame": "orbital",
                "sequence": "321",
            },
            "attitude.sequence: not a key of representation 'quaternion' (it belongs to ['euler']",
        ),
        (
            {
                "representation": "euler",
                "columns": list("abc"),
                "sequence": "321",
                "frame": "orbital",
                "matrix": "C_BR",
            },
            "attitude.matrix: not a key of representation 'euler'",
        ),
        (
            {"representation": "schema_angles", "columns": list("abc"), "frame": "orbital"},
            "attitude.frame: not a key of representation 'schema_angles'",
        ),
        (
            {"representation": "dcm", "order": "row", "matrix": "C_BR", "frame": "orbital"},
            "attitude.columns: required, 9 column names",
        ),
        (
            {
                "representation": "quaternion",
                "columns": list("abc"),
                "scalar": "first",
                "matrix": "C_BR",
                "frame": "orbital",
            },
            "attitude.columns: 4 column names (the quaternion's components in their file's "
            "order, scalar first or last as 'scalar' says), got 3",
        ),
        (
            {"representation": "mrp", "columns": "s1,s2,s3", "matrix": "C_BR", "frame": "orbital"},
            "attitude.columns: a list of 3 column names",
        ),
        (
            {"representation": "mrp", "columns": ["s1", "", "s3"], "matrix": "C_BR", "frame": "orbital"},
            "attitude.columns: a list of 3 column names",
        ),
        (
            {"representation": "mrp", "columns": ["s1", "s1", "s3"], "matrix": "C_BR", "frame": "orbital"},
            "attitude.columns: the column 's1' is named twice",
        ),
        (
            {"representation": "quaternion", "columns": list("abcd"), "matrix": "C_BR", "frame": "orbital"},
            "attitude.scalar: required for representation 'quaternion'",
        ),
        (
            {"representation": "mrp", "columns": list("abc"), "frame": "orbital"},
            "attitude.matrix: required for representation 'mrp'",
        ),
        (
            {"representation": "mrp", "columns": list("abc"), "matrix": "C_BR"},
            "attitude.frame: required for representation 'mrp'",
        ),
        (
            {"representation": "dcm", "columns": list("abcdefghi"), "matrix": "C_BR", "frame": "orbital"},
            "attitude.order: required for representation 'dcm'",
        ),
        (
            {"representation": "euler", "columns": list("abc"), "frame": "orbital"},
            "attitude.sequence: required for representation 'euler'",
        ),
        (
            {"representation": "mrp", "columns": list("abc"), "matrix": "C_BR", "frame": "ecef"},
            "attitude.frame: their reference frame R (the scenario's N or O), one of ['inertial', 'orbital'], "
            "got 'ecef'",
        ),
        (
            {"representation": "mrp", "columns": list("abc"), "matrix": "BN", "frame": "orbital"},
            "attitude.matrix: the direction cosine matrix the numbers are of, one of ['C_BR', 'C_RB'], got 'BN'",
        ),
        (
            {
                "representation": "quaternion",
                "columns": list("abcd"),
                "scalar": 0,
                "matrix": "C_BR",
                "frame": "orbital",
            },
            "attitude.scalar: where the quaternion's scalar part is, one of ['first', 'last'], got 0",
        ),
        (
            {"representation": "dcm", "columns": list("abcdefghi"), "order": "C", "matrix": "C_BR", "frame": "orbital"},
            "attitude.order: the order of the 9 entries (-major), one of ['row', 'column'], got 'C'",
        ),
        (
            {"representation": "euler", "columns": list("abc"), "sequence": "zyx", "frame": "orbital"},
            "attitude.sequence: the axes of the rotations, in order, one of ['123'",
        ),
        ({"representation": "euler", "columns": list("abc"), "sequence": "322", "frame": "orbital"}, "got '322'"),
        (
            {"representation": "euler", "columns": list("abc"), "sequence": 321, "frame": "orbital"},
            'attitude.sequence: a string such as "321" (quoted), got the number 321',
        ),
        (
            {"representation": "euler", "columns": list("abc"), "sequence": "321", "frame": "orbital", "unit": "grad"},
            "attitude.unit: the angles' unit, one of ['rad', 'deg'], got 'grad'",
        ),
        (
            {"representation": "schema_angles", "columns": list("abc"), "convention": "lips_modi"},
            "attitude.convention: their angles' convention, one of ['roll_x0_yaw_y_pitch_z'",
        ),
    ],
)
def test_attitude_table_errors(table, message):
    """Every malformed [attitude] table is an AttitudeError (an InputError: exit 2) whose message names the key."""
    with pytest.raises(AttitudeError) as info:
        parse_attitude(table)
    assert message in str(info.value)
    assert isinstance(info.value, InputError)


def test_huge_numbers_in_a_table_are_quoted_short():
    """A 5000-digit integer where a string belongs is refused with a short message (not Python's int-to-str
    ValueError)."""
    with pytest.raises(AttitudeError, match=r"attitude.sequence: .*got the number <integer of about"):
        parse_attitude({"representation": "euler", "columns": list("abc"), "frame": "orbital", "sequence": 10**5000})


def test_attitude_error_uses_the_key_given():
    """The key prefix is the caller's (a map's table may sit under another name)."""
    with pytest.raises(AttitudeError, match=r"^export\.attitude\.representation: required"):
        parse_attitude({}, key="export.attitude")


@pytest.mark.parametrize(
    "table, message",
    [
        (["a", "b", "c"], "rates: a table"),
        ({"unit": "rad/s"}, "rates.columns: required, 3 column names"),
        ({"columns": ["a", "b"]}, "rates.columns: 3 column names (the x, y, z components), got 2"),
        ({"columns": ["a", "b", "c"], "frame": "body"}, "rates.frame: unknown key (known: ['columns', 'unit', "),
        (
            {"columns": ["a", "b", "c"], "unit": "rad"},
            "rates.unit: the rates' unit, one of ['rad/s', 'deg/s', 'rpm'], got 'rad'",
        ),
        (
            {"columns": ["a", "b", "c"], "axes": "inertial"},
            "rates.axes: the axes the components are in, one of ['body', 'orbital', 'reference'], got 'inertial'",
        ),
        (
            {"columns": ["a", "b", "c"], "relative_to": "reference"},
            "rates.relative_to: the frame the angular velocity "
            "is relative to, one of ['inertial', 'orbital'], got 'reference'",
        ),
    ],
)
def test_rates_table_errors(table, message):
    """Every malformed [rates] table is an AttitudeError naming the key."""
    with pytest.raises(AttitudeError) as info:
        parse_rates(table)
    assert message in str(info.value)


def test_rates_defaults():
    """Left out: rad/s, body axes, relative to the inertial frame (omega_BN_B, Basilisk's omega_BN_B)."""
    assert parse_rates({"columns": ["a", "b", "c"]}) == RatesSpec(("a", "b", "c"), "rad/s", "body", "inertial")


def test_quaternion_off_unit_norm_is_refused_naming_columns_and_row():
    """A quaternion whose norm is off 1 by more than NORM_TOL (here 2 NORM_TOL, and a column of something else) is
    refused, naming the file, the columns, the row (1-based) and its time."""
    sc = scenario(CIRCULAR)
    s = spec(
        representation="quaternion", columns=["q0", "q1", "q2", "q3"], scalar="first", matrix="C_BR", frame="orbital"
    )
    q = np.tile([1.0, 0.0, 0.0, 0.0], (5, 1))
    q[3, 0] = 1 + 2 * NORM_TOL
    t = np.arange(5) * 20.0
    with pytest.raises(AttitudeError) as info:
        to_schema(s, q, t, sc, where="theirs.csv")
    assert str(info.value) == (
        "theirs.csv: attitude (columns 'q0', 'q1', 'q2', 'q3'), row 4 (t = 60 s): the quaternion's norm is "
        "1.00002, not 1 within 1e-05 (are these the columns of a unit quaternion?)"
    )
    q[3, 0] = 1.0
    q[1] = [0.0, 0.0, 0.0, 0.0]
    with pytest.raises(AttitudeError, match=r"row 2 \(t = 20 s\): the quaternion's norm is 0, not 1"):
        to_schema(s, q, t, sc)


def test_matrix_not_a_rotation_is_refused_naming_columns_and_row():
    """A matrix off orthonormal by more than ORTHO_TOL, or a reflection (det < 0: a column's sign flipped), is
    refused naming the columns and the row."""
    sc = scenario(CIRCULAR)
    cols = [f"C{i}{j}" for i in range(1, 4) for j in range(1, 4)]
    s = spec(representation="dcm", columns=cols, order="row", matrix="C_BR", frame="orbital")
    C = np.tile(np.eye(3).reshape(9), (4, 1))
    C[2, 1] = 2 * ORTHO_TOL
    with pytest.raises(AttitudeError) as info:
        to_schema(s, C, np.arange(4.0), sc, where="f.csv")
    assert str(info.value).startswith("f.csv: attitude (columns 'C11', 'C12', 'C13', 'C21', ")
    assert "row 3 (t = 2 s): not a rotation matrix: max |C C^T - I| = 2e-05, more than 1e-05" in str(info.value)
    assert "in row-major order?" in str(info.value)
    C[2, 1] = 0.0
    C[1, 8] = -1.0
    with pytest.raises(AttitudeError, match=r"row 2 \(t = 1 s\): the matrix's determinant is -1 < 0: a reflection"):
        to_schema(s, C, np.arange(4.0), sc)


def test_angle_rates_at_the_scenarios_singularity_are_refused():
    """With rates, a row whose attitude is at the singularity of the scenario's convention (middle angle 90 deg,
    where E is singular and the angles' rates undefined) is refused naming the row; without rates it is converted
    (its angles rebuild C_BO)."""
    sc = scenario(ECCENTRIC)  # roll_x0_yaw_y_pitch_z: yaw is the middle angle
    angles = np.array([[0.1, 0.2, 0.3], [0.1, np.pi / 2, 0.3]])
    s = spec(representation="schema_angles", columns=["r", "y", "p"])
    r = parse_rates({"columns": ["a", "b", "c"]})
    with pytest.raises(
        AttitudeError,
        match=r"row 2 \(t = 10 s\): the attitude is at the singularity of the "
        r"scenario's convention 'roll_x0_yaw_y_pitch_z' \(\|cos yaw\| = .* < 1e-06\)",
    ):
        to_schema(s, angles, np.array([0.0, 10.0]), sc, r, np.zeros((2, 3)))
    out = to_schema(s, angles, np.array([0.0, 10.0]), sc)
    rebuilt = dcm_from_schema_angles(out.roll_rad, out.yaw_rad, out.pitch_rad, sc.attitude.convention)
    np.testing.assert_allclose(rebuilt, dcm_from_schema_angles(*angles.T, sc.attitude.convention), atol=1e-15)


def test_spec_columns_and_settings():
    """AttitudeSpec.columns are their column names in the representation's order; settings() records the keys."""
    s = spec(representation="euler", columns=["phi", "theta", "psi"], sequence="321", frame="orbital")
    assert s.columns == ("phi", "theta", "psi")
    assert s.settings() == {
        "representation": "euler",
        "columns": ["phi", "theta", "psi"],
        "sequence": "321",
        "frame": "orbital",
        "unit": "rad",
    }


# --------------------------------------------------------------------------------------------- the doc's maps


def doc_tables():
    import tomllib

    blocks = re.findall(r"```toml\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) >= 3
    return [tomllib.loads(b) for b in blocks]


def test_doc_examples_parse_and_mean_what_they_say():
    """The doc's example tables parse; its Basilisk example (sigma_BN, omega_BN_B), its scipy scalar-last
    quaternion and its Euler-321 export relative to O each read a trajectory generated the way the tool writes it
    back to the truth (round-off)."""
    tables = doc_tables()
    specs = [(parse_attitude(t["attitude"]), parse_rates(t["rates"]) if "rates" in t else None) for t in tables]
    by = {s.representation: (s, r) for s, r in specs}
    sc = scenario(ECCENTRIC)
    kep = sc.orbit.kepler
    t = np.linspace(0, 2000, 50)
    angles, angle_rates = smooth_motion(t)
    C_BO = truth(sc, angles, t, "orbital")
    C_BN = truth(sc, angles, t, "inertial")
    E = np.array([euler_rate_matrix(*a, sc.attitude.convention) for a in angles])
    w_BN_B = np.einsum("nij,nj->ni", E, angle_rates) + C_BO[:, :, 2] * kep.true_anomaly_rate_radps(t)[:, None]
    # Basilisk: sigma_BN (Shuster's MRP of C_BN; scipy's as_mrp of the body-to-inertial rotation), omega_BN_B
    s, r = by["mrp"]
    sigma_BN = Rotation.from_matrix(np.swapaxes(C_BN, 1, 2)).as_mrp()
    out = to_schema(s, sigma_BN, t, sc, r, w_BN_B)
    assert_angles(out, angles)
    np.testing.assert_allclose(out.angle_rates_radps, angle_rates, atol=1e-15)
    # scipy: Rotation r with r.apply(v_B) = v_R, as_quat() scalar last
    s, r = by["quaternion"]
    R = C_BN if s.frame == "inertial" else C_BO
    assert_angles(to_schema(s, Rotation.from_matrix(np.swapaxes(R, 1, 2)).as_quat(), t, sc), angles)
    # Euler 321 relative to O, in degrees
    s, r = by["euler"]
    assert (s.sequence, s.frame, s.unit) == ("321", "orbital", "deg")
    a = Rotation.from_matrix(np.swapaxes(C_BO, 1, 2)).as_euler("ZYX", degrees=True)
    assert_angles(to_schema(s, a, t, sc), angles)


def test_basilisk_reading_of_matrix_by_basilisk_itself():
    """The doc's reading of ``matrix`` against Basilisk's own kinematics (``RigidBodyKinematics``, an independent
    implementation): its ``C2MRP(C_BN)`` (sigma_BN) and ``C2EP(C_BN)`` (beta_BN, scalar first) read with
    ``matrix = "C_BR"``, ``frame = "inertial"`` give the truth's angles to round-off, its shadow set
    (``MRPswitch(sigma, 0)``, |sigma| >= 1) too; and scipy's ``as_quat()`` of the body-to-inertial rotation is
    Basilisk's beta_BN reordered, up to sign (so both are ``matrix = "C_BR"``)."""
    rbk = pytest.importorskip("Basilisk.utilities.RigidBodyKinematics")
    sc = scenario(ECCENTRIC)
    t = np.linspace(0, 4000, 40)
    angles = middle_limited(sc, random_angles(t.size))
    C_BN = truth(sc, angles, t, "inertial")
    sigma = np.array([np.ravel(rbk.C2MRP(C)) for C in C_BN])
    shadow = np.array([np.ravel(rbk.MRPswitch(s, 0.0)) for s in sigma])
    beta = np.array([np.ravel(rbk.C2EP(C)) for C in C_BN])
    assert (np.linalg.norm(shadow, axis=1) >= 1 - 1e-12).all()
    m = spec(representation="mrp", columns=["s1", "s2", "s3"], matrix="C_BR", frame="inertial")
    assert_angles(to_schema(m, sigma, t, sc), angles)
    assert_angles(to_schema(m, shadow, t, sc), angles)
    q = spec(representation="quaternion", columns=list("abcd"), scalar="first", matrix="C_BR", frame="inertial")
    assert_angles(to_schema(q, beta, t, sc), angles)
    xyzw = Rotation.from_matrix(np.swapaxes(C_BN, 1, 2)).as_quat()
    sign = np.sign(np.sum(xyzw[:, [3, 0, 1, 2]] * beta, axis=1))
    np.testing.assert_allclose(xyzw[:, [3, 0, 1, 2]] * sign[:, None], beta, atol=1e-14)
