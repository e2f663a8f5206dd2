"""Euler-parameter helpers (Exudyn's convention: A maps hub components to inertial, omega_local = G_local p')."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def ep_to_matrix(p: NDArray[np.float64]) -> NDArray[np.float64]:
    p = np.asarray(p, dtype=float)
    p = p / np.linalg.norm(p)
    e0, e1, e2, e3 = p
    return np.array(
        [
            [1 - 2 * (e2 * e2 + e3 * e3), 2 * (e1 * e2 - e0 * e3), 2 * (e1 * e3 + e0 * e2)],
            [2 * (e1 * e2 + e0 * e3), 1 - 2 * (e1 * e1 + e3 * e3), 2 * (e2 * e3 - e0 * e1)],
            [2 * (e1 * e3 - e0 * e2), 2 * (e2 * e3 + e0 * e1), 1 - 2 * (e1 * e1 + e2 * e2)],
        ]
    )


def matrix_to_ep(A: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit Euler parameters of rotation matrix A (body -> inertial); scenarios.frames uses C = A^T."""
    from scenarios.frames import quaternion_from_dcm

    q = quaternion_from_dcm(np.asarray(A).T)  # its C_BN = (q0^2 - q.q) I + 2 q q^T - 2 q0 [q x] is A^T
    return q


def g_local(p: NDArray[np.float64]) -> NDArray[np.float64]:
    e0, e1, e2, e3 = p
    return 2.0 * np.array([[-e1, e0, e3, -e2], [-e2, -e3, e0, e1], [-e3, e2, -e1, e0]])


def g_global(p: NDArray[np.float64]) -> NDArray[np.float64]:
    e0, e1, e2, e3 = p
    return 2.0 * np.array([[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]])


def ep_rates(omega_N: NDArray[np.float64], p: NDArray[np.float64]) -> NDArray[np.float64]:
    """p' from the inertial angular velocity (G^T G = 4 I on unit p)."""
    return 0.25 * g_global(p).T @ omega_N


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """a x b over the last axis (broadcasting); several times faster than numpy.cross for small arrays."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape == (3,) and b.shape == (3,):  # the common case of two vectors: scalar arithmetic, no stacking
        a0, a1, a2 = a.tolist()
        b0, b1, b2 = b.tolist()
        return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))
    return np.stack(
        (
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ),
        axis=-1,
    )
