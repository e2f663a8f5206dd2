"""Exact tidal (gravity-gradient) field in the frame translating with the Keplerian orbit point.

The simulation frame has inertial axes and its origin on the Keplerian orbit of the system CM, so every mass
element feels ``a(r) = -mu (R + r) / |R + r|^3 + mu R / |R|^3`` (the second term is the frame's own
acceleration). The booms' consistent element loads of that field are computed per step by the compiled kernel
(``kernel.step_loads``); here are the field itself and the loads on rigid lines, point masses, inertias and tip
bodies.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exudyn_model.kinematics import cross
from exudyn_model.mesh import BoomMesh
from exudyn_model.quadrature import gauss_legendre
from scenarios.schema import BoomSpec, Scenario


def tidal_acceleration(r: NDArray[np.float64], R: NDArray[np.float64], mu: float) -> NDArray[np.float64]:
    """Tidal acceleration at positions ``r`` (..., 3) relative to the orbit point ``R``."""
    p = R + r
    d = np.linalg.norm(p, axis=-1, keepdims=True)
    # written as a difference of two nearly equal terms; |a| / |mu/R^2| ~ 1e-5, so ~1e-11 relative accuracy
    return -mu * p / d**3 + mu * R / np.linalg.norm(R) ** 3


def rigid_line_loads(
    start: NDArray[np.float64],
    direction: NDArray[np.float64],
    length: float,
    rho: float,
    ref: NDArray[np.float64],
    R: NDArray[np.float64],
    mu: float,
    n_points: int = 8,
    spec: BoomSpec | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Force and torque about ``ref`` of the tidal field on a straight uniform rod (Gauss quadrature).

    ``spec``: a boom with properties along the material (``BoomSpec.distribution``): the rod is its deployed
    material, density rho(sigma = length - s) at arc length s from ``start``, integrated piece by piece between the
    distribution's stations (exact for its piecewise-linear density up to the field's curvature)."""
    xg, wg = gauss_legendre(n_points)
    if spec is None or spec.distribution is None:
        s = 0.5 * length * (xg + 1.0)
        r = start + np.outer(s, direction)
        dF = (0.5 * length * rho * wg)[:, None] * tidal_acceleration(r, R, mu)
        return dF.sum(axis=0), cross(r - ref, dF).sum(axis=0)
    cuts = sorted({0.0, length} | {length - x for x in spec.distribution.breakpoints_m if 0.0 < x < length})
    F, T = np.zeros(3), np.zeros(3)
    for s0, s1 in zip(cuts[:-1], cuts[1:], strict=True):
        s = s0 + 0.5 * (s1 - s0) * (xg + 1.0)
        r = start + np.outer(s, direction)
        rho_s = spec.property_at(np.clip(length - s, 0.0, None), "density_kgpm")
        dF = (0.5 * (s1 - s0) * rho_s * wg)[:, None] * tidal_acceleration(r, R, mu)
        F, T = F + dF.sum(axis=0), T + cross(r - ref, dF).sum(axis=0)
    return F, T


def point_loads(
    mass: float, r: NDArray[np.float64], ref: NDArray[np.float64], R: NDArray[np.float64], mu: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    F = mass * tidal_acceleration(r, R, mu)
    return F, cross(r - ref, F)


def tip_body_loads(
    scenario: Scenario,
    r_h: NDArray[np.float64],
    A: NDArray[np.float64],
    meshes: list[BoomMesh],
    node_forces: list[NDArray[np.float64]],
    t: float,
    R: NDArray[np.float64],
    mu: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Tidal loads of the tip bodies: force and torque about the hub point ``r_h`` on the hub body, and the
    generalised forces on flexible booms' tip nodes (added to ``node_forces``, one (n_nodes, 6) array per mesh).

    Flexible boom: on the position coordinates m_t a(r); on the slope coordinates the force of the 'mass' J_t
    carried by the slope, J_t (grad a) r' (the dumbbell of second moment J_t along r'; the field is linear over a
    metre to 1e-13, so the central difference over r' = +-1 m is its gradient). The axial moment J_x, carried by
    the hub, gets the gravity-gradient torque of J_x e_x e_x^T. Rigid boom: the whole body on the hub, its CM at
    the material tip."""
    F = np.zeros(3)
    T = np.zeros(3)
    by_index = {m.index: (m, f) for m, f in zip(meshes, node_forces, strict=True)}
    for i, b in enumerate(scenario.booms):
        if not b.has_tip_body:
            continue
        axes_N = A @ b.axes_B.T  # columns e_x, e_y, e_z
        if b.rigid:
            p = r_h + A @ np.array(b.attach_m) + float(b.length_m_at(t)) * axes_N[:, 0]
            J_N = axes_N @ np.diag(b.tip_inertia_kgm2) @ axes_N.T
            dF, dT = point_loads(b.tip_mass_kg, p, r_h, R, mu)
            F, T = F + dF, T + dT + inertia_torque(J_N, p, R, mu)
            continue
        mesh, f = by_index[i]
        r, sl = mesh.q[-1, :3], mesh.q[-1, 3:]
        f[-1, :3] += b.tip_mass_kg * tidal_acceleration(r, R, mu)
        J_t = b.tip_inertia_kgm2[1]
        if J_t > 0.0:
            f[-1, 3:] += 0.5 * J_t * (tidal_acceleration(r + sl, R, mu) - tidal_acceleration(r - sl, R, mu))
        Jx = b.tip_inertia_kgm2[0]
        if Jx > 0.0:
            T = T + inertia_torque(Jx * np.outer(axes_N[:, 0], axes_N[:, 0]), r, R, mu)
    return F, T


def inertia_torque(J_N: NDArray[np.float64], r: NDArray[np.float64], R: NDArray[np.float64], mu: float):
    """Gravity-gradient torque on a body of inertia ``J_N`` (about its CM at ``r``, inertial components)."""
    p = R + r
    d = np.linalg.norm(p)
    return 3.0 * mu / d**5 * cross(p, J_N @ p)
