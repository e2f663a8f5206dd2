"""Frames and the attitude angle convention shared by every model.

The single written statement of these conventions is ``docs/conventions.md``;
this module is its executable form.

* Orbital frame O: origin at the system centre of mass, ``x0`` along the local
  vertical (outward, away from the Earth), ``z0`` along the orbit normal
  (direction of the orbital angular momentum), ``y0 = z0 x x0`` (along track).
* Hub frame B: the hub's principal-axis frame given by the scenario.
* Direction cosine matrices map components: ``v_B = C_BO @ v_O``.
* Attitude angles (Lips & Modi, Fig. 1b "modified Eulerian rotations"): roll
  ``psi`` about ``x0``, then yaw ``lambda`` about the displaced y axis, then
  pitch ``phi`` about the body z axis::

      C_BO = R3(phi) @ R2(lam) @ R1(psi)

  with the frame (passive) rotations ``R1, R2, R3`` below. Yaw is restricted to
  (-pi/2, pi/2); the extraction is singular at |yaw| = pi/2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def rot1(angle_rad: float) -> NDArray[np.float64]:
    """Frame rotation about axis 1: components in the rotated frame."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def rot2(angle_rad: float) -> NDArray[np.float64]:
    """Frame rotation about axis 2: components in the rotated frame."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rot3(angle_rad: float) -> NDArray[np.float64]:
    """Frame rotation about axis 3: components in the rotated frame."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def dcm_body_from_orbital(roll_rad: float, yaw_rad: float, pitch_rad: float) -> NDArray[np.float64]:
    """``C_BO = R3(pitch) R2(yaw) R1(roll)``."""
    return rot3(pitch_rad) @ rot2(yaw_rad) @ rot1(roll_rad)


def angles_from_dcm(C_BO: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Inverse of :func:`dcm_body_from_orbital` for one (3, 3) or many (..., 3, 3) matrices.

    Returns (roll, yaw, pitch) in radians; roll and pitch in (-pi, pi], yaw in
    [-pi/2, pi/2]. Use :func:`numpy.unwrap` on a time series of pitch.
    """
    C = np.asarray(C_BO, dtype=float)
    yaw = np.arcsin(np.clip(C[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(-C[..., 2, 1], C[..., 2, 2])
    pitch = np.arctan2(-C[..., 1, 0], C[..., 0, 0])
    return roll, yaw, pitch


def euler_rate_matrix(roll_rad: float, yaw_rad: float, pitch_rad: float) -> NDArray[np.float64]:
    """Matrix ``E`` with ``omega_BO_B = E @ [roll_rate, yaw_rate, pitch_rate]``.

    ``omega_BO_B = R3 R2 [psi', 0, 0] + R3 [0, lam', 0] + [0, 0, phi']``.
    """
    del roll_rad  # the first rotation's angle does not enter
    R3 = rot3(pitch_rad)
    R32 = R3 @ rot2(yaw_rad)
    return np.column_stack((R32[:, 0], R3[:, 1], np.array([0.0, 0.0, 1.0])))


def orbital_frame_axes(r_N: ArrayLike, v_N: ArrayLike) -> NDArray[np.float64]:
    """``C_ON`` (rows are x0, y0, z0 in inertial components) from position and velocity."""
    r = np.asarray(r_N, dtype=float)
    v = np.asarray(v_N, dtype=float)
    x0 = r / np.linalg.norm(r)
    h = np.cross(r, v)
    z0 = h / np.linalg.norm(h)
    y0 = np.cross(z0, x0)
    return np.vstack((x0, y0, z0))


def skew(v: ArrayLike) -> NDArray[np.float64]:
    """Cross-product matrix: ``skew(a) @ b == cross(a, b)``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def quaternion_from_dcm(C_BN: ArrayLike) -> NDArray[np.float64]:
    """Scalar-first unit quaternion ``[q0, q1, q2, q3]`` of a frame DCM ``C_BN``.

    Convention: ``C_BN = (q0^2 - q.q) I + 2 q q^T - 2 q0 [q x]`` (Shepperd's
    method for the numerically best branch); ``q0 >= 0``.
    """
    C = np.asarray(C_BN, dtype=float)
    tr = np.trace(C)
    b2 = np.array([1 + tr, 1 + 2 * C[0, 0] - tr, 1 + 2 * C[1, 1] - tr, 1 + 2 * C[2, 2] - tr]) / 4
    i = int(np.argmax(b2))
    q = np.empty(4)
    if i == 0:
        q[0] = np.sqrt(b2[0])
        q[1] = (C[1, 2] - C[2, 1]) / (4 * q[0])
        q[2] = (C[2, 0] - C[0, 2]) / (4 * q[0])
        q[3] = (C[0, 1] - C[1, 0]) / (4 * q[0])
    elif i == 1:
        q[1] = np.sqrt(b2[1])
        q[0] = (C[1, 2] - C[2, 1]) / (4 * q[1])
        q[2] = (C[0, 1] + C[1, 0]) / (4 * q[1])
        q[3] = (C[2, 0] + C[0, 2]) / (4 * q[1])
    elif i == 2:
        q[2] = np.sqrt(b2[2])
        q[0] = (C[2, 0] - C[0, 2]) / (4 * q[2])
        q[1] = (C[0, 1] + C[1, 0]) / (4 * q[2])
        q[3] = (C[1, 2] + C[2, 1]) / (4 * q[2])
    else:
        q[3] = np.sqrt(b2[3])
        q[0] = (C[0, 1] - C[1, 0]) / (4 * q[3])
        q[1] = (C[2, 0] + C[0, 2]) / (4 * q[3])
        q[2] = (C[1, 2] + C[2, 1]) / (4 * q[3])
    if q[0] < 0:
        q = -q
    return q / np.linalg.norm(q)


def dcm_from_quaternion(q: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`quaternion_from_dcm` (the quaternion need not be normalised)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q)
    q0, qv = q[0], q[1:]
    return (q0 * q0 - qv @ qv) * np.eye(3) + 2.0 * np.outer(qv, qv) - 2.0 * q0 * skew(qv)
