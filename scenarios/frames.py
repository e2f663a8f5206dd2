"""Frames and the attitude angle conventions shared by every model.

The single written statement of these conventions is ``docs/conventions.md``;
this module is its executable form.

* Orbital frame O: origin at the system centre of mass, ``x0`` along the local
  vertical (outward, away from the Earth), ``z0`` along the orbit normal
  (direction of the orbital angular momentum), ``y0 = z0 x x0`` (along track).
* Hub frame B: the hub's principal-axis frame given by the scenario.
* Direction cosine matrices map components: ``v_B = C_BO @ v_O``.
* Attitude angles: three successive frame rotations of the orbital triad, the last one (pitch) about the body z
  axis (the "modified Eulerian rotations" of Lips & Modi, Fig. 1b, chosen so that a hub spinning about z is not
  near the singularity). Which axis the paper's roll and yaw turn about, and in which order, the paper's text does
  not fix; a scenario names its convention (``[attitude] convention``, :data:`CONVENTIONS`):

  ``roll_x0_yaw_y_pitch_z`` (the library's reading): roll ``psi`` about ``x0``, then yaw ``lambda`` about the
  displaced y axis, then pitch ``phi`` about the body z axis::

      C_BO = R3(phi) @ R2(lam) @ R1(psi)

  ``roll_y0_yaw_x_pitch_z`` (the aerospace naming, roll about the along-track axis, first): roll about ``y0``,
  yaw about the displaced x axis (the local vertical), pitch about body z: ``C_BO = R3(phi) R1(lam) R2(psi)``.

  ``yaw_x0_roll_y_pitch_z`` (the library's sequence with the aerospace names): yaw about ``x0``, roll about the
  displaced y axis, pitch about body z: ``C_BO = R3(phi) R2(psi) R1(lam)``.

  with the frame (passive) rotations ``R1, R2, R3`` below. The middle angle is restricted to (-pi/2, pi/2); the
  extraction is singular at |middle| = pi/2.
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


#: the library's reading of the paper's angles (docs/conventions.md)
DEFAULT_CONVENTION = "roll_x0_yaw_y_pitch_z"

#: convention -> the rotations in order, each (angle name, axis index 0/1/2 of the frame being turned)
CONVENTIONS: dict[str, tuple[tuple[str, int], tuple[str, int], tuple[str, int]]] = {
    "roll_x0_yaw_y_pitch_z": (("roll", 0), ("yaw", 1), ("pitch", 2)),
    "roll_y0_yaw_x_pitch_z": (("roll", 1), ("yaw", 0), ("pitch", 2)),
    "yaw_x0_roll_y_pitch_z": (("yaw", 0), ("roll", 1), ("pitch", 2)),
}

_ROT = (rot1, rot2, rot3)


def _sequence(convention: str) -> tuple[tuple[str, int], tuple[str, int], tuple[str, int]]:
    try:
        return CONVENTIONS[convention]
    except KeyError:
        raise ValueError(f"unknown attitude convention {convention!r} (known: {sorted(CONVENTIONS)})") from None


def dcm_body_from_orbital(
    roll_rad: float, yaw_rad: float, pitch_rad: float, convention: str = DEFAULT_CONVENTION
) -> NDArray[np.float64]:
    """``C_BO`` from the three angles of the convention: ``R_c(third) R_b(second) R_a(first)``
    (the library's: ``R3(pitch) R2(yaw) R1(roll)``)."""
    value = {"roll": roll_rad, "yaw": yaw_rad, "pitch": pitch_rad}
    C = np.eye(3)
    for name, axis in _sequence(convention):
        C = _ROT[axis](value[name]) @ C
    return C


def angles_from_dcm(
    C_BO: ArrayLike, convention: str = DEFAULT_CONVENTION
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Inverse of :func:`dcm_body_from_orbital` for one (3, 3) or many (..., 3, 3) matrices.

    Returns (roll, yaw, pitch) in radians; the first and third angle of the sequence in (-pi, pi], the middle one
    in [-pi/2, pi/2]. Use :func:`numpy.unwrap` on a time series of pitch.

    For ``C = R_k(c) R_j(b) R_i(a)`` (i, j, k distinct, e = +1 for a cyclic i, j, k, else -1):
    ``b = asin(e C[k, i])``, ``a = atan2(-e C[k, j], C[k, k])``, ``c = atan2(-e C[j, i], C[i, i])``.
    """
    C = np.asarray(C_BO, dtype=float)
    (n1, i), (n2, j), (n3, k) = _sequence(convention)
    e = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    out = {
        n2: np.arcsin(np.clip(e * C[..., k, i], -1.0, 1.0)),
        n1: np.arctan2(-e * C[..., k, j], C[..., k, k]),
        n3: np.arctan2(-e * C[..., j, i], C[..., i, i]),
    }
    return out["roll"], out["yaw"], out["pitch"]


def euler_rate_matrix(
    roll_rad: float, yaw_rad: float, pitch_rad: float, convention: str = DEFAULT_CONVENTION
) -> NDArray[np.float64]:
    """Matrix ``E`` with ``omega_BO_B = E @ [roll_rate, yaw_rate, pitch_rate]`` (columns in that order whatever
    the sequence).

    ``omega_BO_B = R_c R_b e_a a' + R_c e_b b' + e_c c'`` for the rotations a, b, c in order.
    """
    value = {"roll": roll_rad, "yaw": yaw_rad, "pitch": pitch_rad}
    (n1, i), (n2, j), (n3, k) = _sequence(convention)
    Rc = _ROT[k](value[n3])
    Rcb = Rc @ _ROT[j](value[n2])
    col = {n1: Rcb[:, i], n2: Rc[:, j], n3: np.eye(3)[:, k]}
    return np.column_stack((col["roll"], col["yaw"], col["pitch"]))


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
