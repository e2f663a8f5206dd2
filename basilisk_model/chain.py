"""A flexible boom as a chain of rigid links with rotational springs (pure numpy; no Basilisk here).

Boom i of deployed length L is cut into N equal links of length l = L / N. Link k (k = 0..N-1) hangs from
joint k at arc length k l; each joint is two revolute axes of Basilisk's N-DOF spinning-body effector: first
about the link's z axis (in-plane bending, +angle moves the link towards +y_i: deflection v), then about the
displaced -y axis (out-of-plane bending, +angle towards +z_i: deflection w). The first body of a joint is
massless, the second carries the link: mass rho l at the link midpoint, inertia m l^2 / 12 about the transverse
axes (and a negligible positive axial inertia so the tensor is positive definite).

Springs: joint k >= 1 stands for the curvature of the beam over one link length around it, k = EI / l; the root
joint stands for the half link next to the clamp, k = 2 EI / l (``root_spring = "half_segment"``; with EI / l the
first clamped frequency converges only as 1 / N).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from scenarios.schema import BoomSpec
from scenarios.shapes import first_mode_shape

#: axial inertia of a link relative to its transverse inertia (the continuum boom is a line: zero; Basilisk
#: bodies need a positive-definite inertia)
AXIAL_INERTIA_FRACTION = 1e-9


@dataclass(frozen=True)
class LinkChain:
    """The discretisation of one flexible boom (boom axes: rows of ``C_iB`` = e_x, e_y, e_z in hub axes)."""

    index: int  # 0-based boom index in the scenario
    spec: BoomSpec
    n_links: int
    length_m: float
    link_m: float  # link length l
    link_mass_kg: float
    link_inertia_S: NDArray[np.float64]  # about the link CM, link axes
    k_v: NDArray[np.float64]  # spring constants of the v joints [N m / rad], root first
    k_w: NDArray[np.float64]
    theta_v0: NDArray[np.float64]  # initial joint angles
    theta_w0: NDArray[np.float64]
    C_iB: NDArray[np.float64]  # boom axes (rows e_x, e_y, e_z in hub components), spec.axes_B
    attach_B: NDArray[np.float64]  # attachment point O_i from the hub CM O_0, hub axes


def build_chain(index: int, spec: BoomSpec, n_links: int, root_spring: str = "half_segment") -> LinkChain:
    """The link chain of a flexible boom with fixed length ``spec.length_start_m``."""
    L = float(spec.length_start_m)
    l = L / n_links
    m = spec.density_kgpm * l
    It = m * l * l / 12.0
    inertia = np.diag([AXIAL_INERTIA_FRACTION * It, It, It])
    root = 2.0 if root_spring == "half_segment" else 1.0
    scale = np.ones(n_links)
    scale[0] = root
    k_v = scale * spec.bending_stiffness_v_Nm2 / l
    k_w = scale * spec.bending_stiffness_w_Nm2 / l
    tv, tw = initial_joint_angles(spec.tip_v_initial_fraction, spec.tip_w_initial_fraction, L, n_links)
    C_iB = spec.axes_B
    attach = np.asarray(spec.attach_m, dtype=float)
    return LinkChain(index, spec, n_links, L, l, m, inertia, k_v, k_w, tv, tw, C_iB, attach)


def rot_v(a: float) -> NDArray[np.float64]:
    """Active rotation by ``a`` about z (the v joint)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_w(b: float) -> NDArray[np.float64]:
    """Active rotation by ``b`` about -y (the w joint): x -> (cos b, 0, sin b)."""
    c, s = np.cos(b), np.sin(b)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def initial_joint_angles(
    fv: float, fw: float, L: float, n_links: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Joint angles that put the link ends (joints and tip) on the deflected line v(s) = fv L F(s / L),
    w(s) = fw L F(s / L) at arc lengths s_k = k l (docs/conventions.md: F the first clamped eigenfunction,
    F(1) = 1; the links keep their length, so the material is inextensible and the tip deflection is exact)."""
    l = L / n_links
    s = l * np.arange(n_links + 1)
    F, _ = first_mode_shape(s / L)
    v, w = fv * L * F, fw * L * F
    tv = np.zeros(n_links)
    tw = np.zeros(n_links)
    R = np.eye(3)
    for k in range(n_links):
        dv, dw = (v[k + 1] - v[k]) / l, (w[k + 1] - w[k]) / l
        d = np.array([np.sqrt(max(0.0, 1.0 - dv * dv - dw * dw)), dv, dw])  # link direction, boom axes
        d_loc = R.T @ d
        tv[k] = np.arctan2(d_loc[1], d_loc[0])
        tw[k] = np.arcsin(np.clip(d_loc[2], -1.0, 1.0))
        R = R @ rot_v(tv[k]) @ rot_w(tw[k])
    return tv, tw


def link_frames(
    chain: LinkChain, theta: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Link attitudes and points in hub axes from the 2 N joint angles (v, w interleaved as in Basilisk).

    Returns ``C_BS`` (N, 3, 3) (columns: link axes in hub components), the link CMs (N, 3) and the tip (3,),
    positions relative to the hub CM O_0 (the Basilisk point B)."""
    n, l = chain.n_links, chain.link_m
    a, b = theta[0::2], theta[1::2]
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    J = np.empty((n, 3, 3))  # rot_v(a_k) @ rot_w(b_k), all joints at once
    J[:, 0, 0], J[:, 0, 1], J[:, 0, 2] = ca * cb, -sa, -ca * sb
    J[:, 1, 0], J[:, 1, 1], J[:, 1, 2] = sa * cb, ca, -sa * sb
    J[:, 2, 0], J[:, 2, 1], J[:, 2, 2] = sb, 0.0, cb
    C_BS = np.empty((n, 3, 3))
    R = chain.C_iB.T  # boom axes -> hub axes
    for k in range(n):
        R = R @ J[k]
        C_BS[k] = R
    x = C_BS[:, :, 0]  # link axes in hub components
    ends = chain.attach_B + l * np.cumsum(x, axis=0)
    cms = ends - 0.5 * l * x
    return C_BS, cms, ends[-1].copy()


def tip_deflection(chain: LinkChain, tip_B: NDArray[np.float64]) -> tuple[float, float]:
    """Tip deflections v, w: components along y_i, z_i of the tip relative to O_i (docs/conventions.md)."""
    rel = chain.C_iB @ (tip_B - chain.attach_B)
    return float(rel[1]), float(rel[2])


def planar_chain_frequencies(n_links: int, L: float, rho: float, EI: float, root_spring: str) -> NDArray[np.float64]:
    """Natural frequencies [rad/s] of the linearised planar chain on a fixed clamp (ascending).

    Joint angles theta, link angles phi = T theta (T lower triangular ones), link-CM deflections
    y = l (S + I / 2) phi (S strictly lower ones); M = T^T (m l^2 (S + I/2)^T (S + I/2) + I_l) T, K = diag(k)."""
    l = L / n_links
    m = rho * l
    T = np.tril(np.ones((n_links, n_links)))
    S = np.tril(np.ones((n_links, n_links)), -1) + 0.5 * np.eye(n_links)
    M = T.T @ (m * l * l * (S.T @ S) + (m * l * l / 12.0) * np.eye(n_links)) @ T
    k = np.full(n_links, EI / l)
    if root_spring == "half_segment":
        k[0] *= 2.0
    w2 = np.linalg.eigvals(np.linalg.solve(M, np.diag(k))).real
    return np.sqrt(np.sort(w2))


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross product of (N, 3) arrays (numpy.cross is ~30x slower on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def tidal_loads(
    chain: LinkChain,
    C_BS: NDArray[np.float64],
    cms_B: NDArray[np.float64],
    c_B: NDArray[np.float64],
    C_NB: NDArray[np.float64],
    rhat_N: NDArray[np.float64],
    gm: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Gravity-gradient (tidal) loads on each link, linear in the distance from the system CM.

    With gm = mu / R^3 and R-hat the unit vector from the planet to the system CM C: the force on a link of mass m at
    rho from C is gm m (3 R-hat (R-hat . rho) - rho), the couple about its own CM 3 gm R-hat x (I R-hat). Returns
    (force in link axes, torque about the joint (link frame origin) in link axes), each (N, 3), for Basilisk's
    effectors attached to the links, and (force, torque about B) in hub axes of all links together (3,), (3,)."""
    r_B = C_NB.T @ rhat_N
    rho = cms_B - c_B  # hub axes
    m = chain.link_mass_kg
    F_B = gm * m * (3.0 * np.outer(rho @ r_B, r_B) - rho)  # (N, 3)
    r_S = np.einsum("kji,j->ki", C_BS, r_B)  # R-hat in link axes
    T_S = 3.0 * gm * _cross(r_S, r_S @ chain.link_inertia_S.T)
    F_S = np.einsum("kji,kj->ki", C_BS, F_B)
    arm = np.array([0.5 * chain.link_m, 0.0, 0.0])
    T_joint_S = T_S + _cross(arm, F_S)
    T_B = np.einsum("kij,kj->ki", C_BS, T_S)
    F_tot = F_B.sum(axis=0)
    T_tot = (_cross(cms_B, F_B) + T_B).sum(axis=0)
    return F_S, T_joint_S, F_tot, T_tot
