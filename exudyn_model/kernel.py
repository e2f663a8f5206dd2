"""Compiled per-step loads of the Exudyn model (numba): one call per time step for all booms.

The consistent tidal element loads, the hub's point-mass and inertia loads (``gravity.point_loads``,
``gravity.inertia_torque``), the growing root element's sliding-material inertia and the flexible booms' mechanism
thrust (``mechanism.py``), written as plain loops over booms, elements and Gauss points, so the pre-step function
costs a few microseconds of arithmetic instead of ~100 numpy calls (docs/performance.md).
tests/exudyn/test_exudyn_loads.py
checks it against ``gravity.py`` and the plain numpy definitions of tests/oracles/exudyn_loads.py.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True)
def euler_parameter_dcm(e0: float, e1: float, e2: float, e3: float, A: NDArray) -> None:
    """``A`` (3, 3) = the rotation matrix of the unit Euler parameters (Exudyn's node rotation: body components to
    the simulation frame's, C_NB)."""
    A[0, 0] = 1 - 2 * (e2 * e2 + e3 * e3)
    A[0, 1] = 2 * (e1 * e2 - e0 * e3)
    A[0, 2] = 2 * (e1 * e3 + e0 * e2)
    A[1, 0] = 2 * (e1 * e2 + e0 * e3)
    A[1, 1] = 1 - 2 * (e1 * e1 + e3 * e3)
    A[1, 2] = 2 * (e2 * e3 - e0 * e1)
    A[2, 0] = 2 * (e1 * e3 - e0 * e2)
    A[2, 1] = 2 * (e2 * e3 + e0 * e1)
    A[2, 2] = 1 - 2 * (e1 * e1 + e2 * e2)


@njit(cache=True)
def _tidal(x: float, y: float, z: float, R: NDArray, muR3: NDArray, mu: float, out: NDArray) -> None:
    """Tidal acceleration at r = (x, y, z) relative to the orbit point R (gravity.tidal_acceleration)."""
    px, py, pz = R[0] + x, R[1] + y, R[2] + z
    d = math.sqrt(px * px + py * py + pz * pz)
    d3 = d * d * d
    out[0] = -mu * px / d3 + muR3[0]
    out[1] = -mu * py / d3 + muR3[1]
    out[2] = -mu * pz / d3 + muR3[2]


@njit(cache=True)
def checked_prediction(u: NDArray, ud: NDArray, udd: NDArray, h: float, up: NDArray, udp: NDArray) -> bool:
    """True if the ODE2 coordinates u and rates ud are all finite; then, if ``udd`` is given (the same length, else
    empty), the predicted end-of-step state up = u + h ud + h^2/2 udd, udp = ud + h udd (``Segment.on_step``), in the
    order of the numpy expressions it replaces (bit-identical)."""
    n = u.shape[0]
    for i in range(n):
        if not (math.isfinite(u[i]) and math.isfinite(ud[i])):
            return False
    if udd.shape[0] != n:
        return True
    c = 0.5 * h * h
    for i in range(n):
        up[i] = (u[i] + h * ud[i]) + c * udd[i]
        udp[i] = ud[i] + h * udd[i]
    return True


@njit(cache=True)
def step_loads(
    u: NDArray,
    ud: NDArray,
    hub_ref: NDArray,
    hub_idx: NDArray,
    idx: NDArray,
    qref: NDArray,
    n0: NDArray,
    elem_len: NDArray,
    elem_rho: NDArray,
    elem_varying: NDArray,
    gauss_mass: NDArray,
    elem_root: NDArray,
    rq_on: NDArray,
    rq_xi: NDArray,
    rq_N: NDArray,
    rq_dN: NDArray,
    rq_ddN: NDArray,
    rq_m: NDArray,
    N: NDArray,
    dN: NDArray,
    ddN: NDArray,
    xi: NDArray,
    w: NDArray,
    R: NDArray,
    mu: float,
    hub_mass: float,
    hub_inertia: NDArray,
    attach: NDArray,
    direction: NDArray,
    rho: NDArray,
    rigid: NDArray,
    stowed: NDArray,
    rates: NDArray,
    root_node: NDArray,
    root_elem: NDArray,
    mesh_boom: NDArray,
    do_mechanism: bool,
    do_root_inertia: bool,
    do_gravity: bool,
    F: NDArray,
    T: NDArray,
    nf: NDArray,
    A: NDArray,
    r_h: NDArray,
) -> None:
    """Loads on the state (u, ud) of one segment's ODE2 vector; results in F, T (hub force, torque about O_0), nf
    (n_nodes, 6) node forces (stacked over the flexible booms), A and r_h (the hub's rotation and position).

    ``idx`` (n_nodes, 6) ODE2 indices of the nodes, ``qref`` their reference coordinates; ``n0`` the first node of
    every element (the second is n0 + 1); N, dN, ddN (n_g, 4) the plain Hermite polynomials and derivatives at the
    Gauss points ``xi`` with weights ``w``; per boom ``attach``, ``direction``, ``rho``, ``rigid``, ``stowed`` (mass
    at O_i), ``rates``; per mesh its root node and element and its boom.

    Booms with properties along the material (``exudyn_model/material.py``): ``elem_varying`` marks their elements,
    whose tidal loads use the material's masses ``gauss_mass`` (n_el, n_g) at the Gauss points; ``rq_on`` marks
    their root elements, whose sliding-material inertia and tidal loads use the root's own rule: points ``rq_xi``
    (n_roots, n_r), the plain Hermite polynomials and derivatives there (n_roots, n_r, 4) and the masses ``rq_m``;
    ``elem_root`` maps an element to its root's row (-1: none).
    """
    n_nodes = idx.shape[0]
    n_g = xi.shape[0]
    # hub pose (system.read_state: Euler parameters normalised, then kinematics.ep_to_matrix)
    for c in range(3):
        r_h[c] = hub_ref[c] + u[hub_idx[c]]
    p = np.empty(4)
    nrm = 0.0
    for c in range(4):
        p[c] = hub_ref[3 + c] + u[hub_idx[3 + c]]
        nrm += p[c] * p[c]
    nrm = math.sqrt(nrm)
    nrm2 = 0.0
    for c in range(4):
        p[c] /= nrm
        nrm2 += p[c] * p[c]
    nrm2 = math.sqrt(nrm2)
    for c in range(4):
        p[c] /= nrm2
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    euler_parameter_dcm(e0, e1, e2, e3, A)
    q = np.empty((n_nodes, 6))
    qd = np.empty((n_nodes, 6))
    for i in range(n_nodes):
        for c in range(6):
            q[i, c] = qref[i, c] + u[idx[i, c]]
            qd[i, c] = ud[idx[i, c]]
    for c in range(3):
        F[c] = 0.0
        T[c] = 0.0
    nf[:, :] = 0.0
    n_b = rho.shape[0]
    aN = np.empty(3)
    dv = np.empty(3)
    # deployment mechanism of the flexible booms: thrust -rho U^2 A e_i at O_i
    if do_mechanism:
        for b in range(n_b):
            U = rates[b]
            if rigid[b] or U == 0.0:
                continue
            for c in range(3):
                dv[c] = A[c, 0] * direction[b, 0] + A[c, 1] * direction[b, 1] + A[c, 2] * direction[b, 2]
                aN[c] = A[c, 0] * attach[b, 0] + A[c, 1] * attach[b, 1] + A[c, 2] * attach[b, 2]
            f0, f1, f2 = -rho[b] * U * U * dv[0], -rho[b] * U * U * dv[1], -rho[b] * U * U * dv[2]
            F[0] += f0
            F[1] += f1
            F[2] += f2
            T[0] += aN[1] * f2 - aN[2] * f1
            T[1] += aN[2] * f0 - aN[0] * f2
            T[2] += aN[0] * f1 - aN[1] * f0
    # inertia of the root element's sliding material (mesh.root_convective_terms / root_inertia_force)
    if do_root_inertia:
        cc = np.empty((4, 3))
        cr = np.empty((4, 3))
        da = np.empty(3)
        fe = np.empty((4, 3))
        for j in range(root_node.shape[0]):
            U = rates[mesh_boom[j]]
            if U == 0.0:
                continue
            rn = root_node[j]
            ln = elem_len[root_elem[j]]
            rj = elem_rho[root_elem[j]]
            for c in range(3):
                cc[0, c] = q[rn, c]
                cc[1, c] = ln * q[rn, 3 + c]
                cc[2, c] = q[rn + 1, c]
                cc[3, c] = ln * q[rn + 1, 3 + c]
                cr[0, c] = qd[rn, c]
                cr[1, c] = ln * qd[rn, 3 + c]
                cr[2, c] = qd[rn + 1, c]
                cr[3, c] = ln * qd[rn + 1, 3 + c]
            fe[:, :] = 0.0
            # the root element's quadrature: the 5 Gauss points with its uniform mass per length, or, for a boom with
            # properties along the material, its own composite rule with the material's masses at the points
            own = rq_on[j]
            n_q = rq_xi.shape[1] if own else n_g
            for g in range(n_q):
                if own:
                    xg, Ng, dNg, ddNg = rq_xi[j, g], rq_N[j, g], rq_dN[j, g], rq_ddN[j, g]
                else:
                    xg, Ng, dNg, ddNg = xi[g], N[g], dN[g], ddN[g]
                gg = (1.0 - xg) * U / ln
                dg = -2.0 * (1.0 - xg) * U**2 / ln**2
                for c in range(3):
                    r_xi = 0.0
                    r_xixi = 0.0
                    c_rate_xi = 0.0
                    for k in range(4):
                        r_xi += dNg[k] * cc[k, c]
                        r_xixi += ddNg[k] * cc[k, c]
                        c_rate_xi += dNg[k] * cr[k, c]
                    c_rate_xi += U * (dNg[1] * q[rn, 3 + c] + dNg[3] * q[rn + 1, 3 + c])
                    sl_rate = Ng[1] * qd[rn, 3 + c] + Ng[3] * qd[rn + 1, 3 + c]
                    da[c] = 2.0 * U * sl_rate + 2.0 * gg * c_rate_xi + gg * gg * r_xixi + dg * r_xi
                for k in range(4):
                    s = -rq_m[j, g] * Ng[k] if own else -rj * ln * Ng[k] * w[g]
                    for c in range(3):
                        fe[k, c] += s * da[c]
            for c in range(3):
                nf[rn, c] += fe[0, c]
                nf[rn, 3 + c] += ln * fe[1, c]
                nf[rn + 1, c] += fe[2, c]
                nf[rn + 1, 3 + c] += ln * fe[3, c]
    if not do_gravity:
        return
    Rn = math.sqrt(R[0] * R[0] + R[1] * R[1] + R[2] * R[2])
    muR3 = np.empty(3)
    for c in range(3):
        muR3[c] = mu * R[c] / Rn**3
    a = np.empty(3)
    # hub: point load at O_0 (no moment about it) and the gravity-gradient torque of its inertia
    _tidal(r_h[0], r_h[1], r_h[2], R, muR3, mu, a)
    for c in range(3):
        F[c] += hub_mass * a[c]
    pp = np.empty(3)
    for c in range(3):
        pp[c] = R[c] + r_h[c]
    d = math.sqrt(pp[0] * pp[0] + pp[1] * pp[1] + pp[2] * pp[2])
    JN = A @ hub_inertia @ A.T
    Jp = JN @ pp
    k5 = 3.0 * mu / d**5
    T[0] += k5 * (pp[1] * Jp[2] - pp[2] * Jp[1])
    T[1] += k5 * (pp[2] * Jp[0] - pp[0] * Jp[2])
    T[2] += k5 * (pp[0] * Jp[1] - pp[1] * Jp[0])
    # stowed boom material, a point mass at O_i
    for b in range(n_b):
        ms = stowed[b]
        if ms <= 0.0:
            continue
        for c in range(3):
            dv[c] = A[c, 0] * attach[b, 0] + A[c, 1] * attach[b, 1] + A[c, 2] * attach[b, 2]
            aN[c] = r_h[c] + dv[c]
        _tidal(aN[0], aN[1], aN[2], R, muR3, mu, a)
        f0, f1, f2 = ms * a[0], ms * a[1], ms * a[2]
        x0, x1, x2 = aN[0] - r_h[0], aN[1] - r_h[1], aN[2] - r_h[2]
        F[0] += f0
        F[1] += f1
        F[2] += f2
        T[0] += x1 * f2 - x2 * f1
        T[1] += x2 * f0 - x0 * f2
        T[2] += x0 * f1 - x1 * f0
    # flexible booms: consistent nodal forces rho l sum_g w_g S_g^T a(r_g), S = N [1, l, 1, l]
    # (an element of a boom with properties along the material: the material's masses at its quadrature points,
    # gauss_mass, or the root's own rule rq_*)
    sk = np.empty(4)
    for e in range(n0.shape[0]):
        i0 = n0[e]
        le = elem_len[e]
        wl = elem_rho[e] * le
        jr = elem_root[e]
        n_q = rq_xi.shape[1] if jr >= 0 else n_g
        for g in range(n_q):
            Ng = rq_N[jr, g] if jr >= 0 else N[g]
            sk[0] = Ng[0]
            sk[1] = Ng[1] * le
            sk[2] = Ng[2]
            sk[3] = Ng[3] * le
            x = sk[0] * q[i0, 0] + sk[1] * q[i0, 3] + sk[2] * q[i0 + 1, 0] + sk[3] * q[i0 + 1, 3]
            y = sk[0] * q[i0, 1] + sk[1] * q[i0, 4] + sk[2] * q[i0 + 1, 1] + sk[3] * q[i0 + 1, 4]
            z = sk[0] * q[i0, 2] + sk[1] * q[i0, 5] + sk[2] * q[i0 + 1, 2] + sk[3] * q[i0 + 1, 5]
            _tidal(x, y, z, R, muR3, mu, a)
            mg = rq_m[jr, g] if jr >= 0 else (gauss_mass[e, g] if elem_varying[e] else wl * w[g])
            for c in range(3):
                s = mg * a[c]
                nf[i0, c] += s * sk[0]
                nf[i0, 3 + c] += s * sk[1]
                nf[i0 + 1, c] += s * sk[2]
                nf[i0 + 1, 3 + c] += s * sk[3]


@njit(cache=True)
def uniform_boom_momentum(
    q: NDArray, qd: NDArray, lengths: NDArray, rho: float, N: NDArray, w: NDArray, dv_root: NDArray
) -> tuple[float, NDArray, NDArray, NDArray]:
    """Mass, first moment, momentum and angular momentum about the frame origin of a uniform boom's elements
    (``momentum.momentum``'s sums for a boom without a property distribution, in loops instead of ~10 numpy calls
    per boom and output row).

    ``q``, ``qd`` (n_nodes, 6): node positions and slopes ``[r, r']`` and their rates; ``lengths`` (n_el,);
    ``N`` (n_g, 4), ``w`` (n_g,): the plain Hermite polynomials and weights at the Gauss points
    (``S = N [1, l, 1, l]``);
    ``dv_root`` (n_g, 3): what the growing root element's material velocity adds at its Gauss points
    (``mesh.root_convective_terms``; zeros for a boom at rest in its canister)."""
    M = 0.0
    S = np.zeros(3)
    P = np.zeros(3)
    H = np.zeros(3)
    r = np.empty(3)
    v = np.empty(3)
    for e in range(lengths.shape[0]):
        le = lengths[e]
        for g in range(w.shape[0]):
            s0 = N[g, 0]
            s1 = N[g, 1] * le
            s2 = N[g, 2]
            s3 = N[g, 3] * le
            for c in range(3):
                r[c] = s0 * q[e, c] + s1 * q[e, 3 + c] + s2 * q[e + 1, c] + s3 * q[e + 1, 3 + c]
                v[c] = s0 * qd[e, c] + s1 * qd[e, 3 + c] + s2 * qd[e + 1, c] + s3 * qd[e + 1, 3 + c]
                if e == 0:
                    v[c] += dv_root[g, c]
            m = rho * le * w[g]
            M += m
            for c in range(3):
                S[c] += m * r[c]
                P[c] += m * v[c]
            H[0] += m * (r[1] * v[2] - r[2] * v[1])
            H[1] += m * (r[2] * v[0] - r[0] * v[2])
            H[2] += m * (r[0] * v[1] - r[1] * v[0])
    return M, S, P, H


@njit(cache=True)
def output_rows(
    U: NDArray,
    UD: NDArray,
    hub_ref: NDArray,
    hub_idx: NDArray,
    idx: NDArray,
    qref: NDArray,
    mesh_start: NDArray,
    mesh_boom: NDArray,
    mesh_rho: NDArray,
    mesh_uniform: NDArray,
    mesh_tip: NDArray,
    tip_mass: NDArray,
    tip_J: NDArray,
    elem_len: NDArray,
    root_len: NDArray,
    mass: NDArray,
    com_B: NDArray,
    J_cm_B: NDArray,
    Pf_B: NDArray,
    Hf_B: NDArray,
    rates: NDArray,
    attach: NDArray,
    axes: NDArray,
    N: NDArray,
    dN: NDArray,
    xi: NDArray,
    w: NDArray,
    C_NB: NDArray,
    w_B: NDArray,
    MSPH: NDArray,
    nodes_B: NDArray,
    tip_vw: NDArray,
) -> None:
    """The state-dependent part of the output rows of n states (``outputs.state_row`` on each), in one pass.

    Per row r: ``U[r]``, ``UD[r]`` the raw ODE2 coordinates and rates; ``root_len[r]`` (n_meshes,) the root
    elements' lengths; the hub body's mass properties at that time, ``mass``, ``com_B`` and ``J_cm_B`` (about its CM,
    hub axes); ``Pf_B``, ``Hf_B`` the rigid booms' sliding material (``hub.rigid_flow_momentum_B``); ``rates``
    (n_b,) the deployment rates. Stacked over the flexible meshes: ``idx``/``qref`` (n_nodes, 6) the nodes' ODE2
    indices and reference coordinates, mesh j's nodes ``mesh_start[j]:mesh_start[j + 1]`` and elements
    ``mesh_start[j] - j`` on (``elem_len``, the root's taken from ``root_len``); ``mesh_uniform`` marks the meshes
    whose momentum is summed here (the others: ``momentum.material_momentum``, by the caller); ``mesh_tip``,
    ``tip_mass``, ``tip_J`` their tip bodies (``momentum.tip_node_momentum``). ``attach``, ``axes`` (n_b, 3, 3)
    per boom (rows e_x, e_y, e_z in hub axes).

    Out per row: ``C_NB`` (3, 3), ``w_B`` (3,) the hub's angular velocity in hub axes, ``MSPH`` (10,) mass, first
    moment, momentum and angular momentum about the frame origin of the hub and the summed meshes (the
    ``momentum.momentum`` formulas), ``nodes_B`` (n_nodes, 3) node positions relative to O_0 in hub axes and
    ``tip_vw`` (n_meshes, 2) each mesh's tip deflection along e_y, e_z.
    """
    n_rows = U.shape[0]
    n_nodes = idx.shape[0]
    n_meshes = mesh_boom.shape[0]
    n_g = w.shape[0]
    q = np.empty((n_nodes, 6))
    qd = np.empty((n_nodes, 6))
    p = np.empty(4)
    pd = np.empty(4)
    A = np.empty((3, 3))
    om = np.empty(3)
    AJ = np.empty((3, 3))
    AJA = np.empty((3, 3))
    dv = np.empty((n_g, 3))
    for r in range(n_rows):
        u = U[r]
        ud = UD[r]
        # hub pose and rates (system.read_state: Euler parameters normalised, kinematics.ep_to_matrix normalises
        # again, omega_N = A G_local(p) p')
        rh0 = hub_ref[0] + u[hub_idx[0]]
        rh1 = hub_ref[1] + u[hub_idx[1]]
        rh2 = hub_ref[2] + u[hub_idx[2]]
        vh0, vh1, vh2 = ud[hub_idx[0]], ud[hub_idx[1]], ud[hub_idx[2]]
        nrm = 0.0
        for c in range(4):
            p[c] = hub_ref[3 + c] + u[hub_idx[3 + c]]
            pd[c] = ud[hub_idx[3 + c]]
            nrm += p[c] * p[c]
        nrm = math.sqrt(nrm)
        for c in range(4):
            p[c] /= nrm
        e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
        # omega_local = G_local(p) p' with the once-normalised p
        wl0 = 2.0 * (-e1 * pd[0] + e0 * pd[1] + e3 * pd[2] - e2 * pd[3])
        wl1 = 2.0 * (-e2 * pd[0] - e3 * pd[1] + e0 * pd[2] + e1 * pd[3])
        wl2 = 2.0 * (-e3 * pd[0] + e2 * pd[1] - e1 * pd[2] + e0 * pd[3])
        nrm2 = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3)
        e0, e1, e2, e3 = e0 / nrm2, e1 / nrm2, e2 / nrm2, e3 / nrm2
        euler_parameter_dcm(e0, e1, e2, e3, A)
        for i in range(3):
            om[i] = A[i, 0] * wl0 + A[i, 1] * wl1 + A[i, 2] * wl2
            for j in range(3):
                C_NB[r, i, j] = A[i, j]
        for i in range(3):
            w_B[r, i] = A[0, i] * om[0] + A[1, i] * om[1] + A[2, i] * om[2]
        # hub body (momentum.momentum): its CM c_N = A com_B, inertia A J_cm A^T about it
        c0 = A[0, 0] * com_B[r, 0] + A[0, 1] * com_B[r, 1] + A[0, 2] * com_B[r, 2]
        c1 = A[1, 0] * com_B[r, 0] + A[1, 1] * com_B[r, 1] + A[1, 2] * com_B[r, 2]
        c2 = A[2, 0] * com_B[r, 0] + A[2, 1] * com_B[r, 1] + A[2, 2] * com_B[r, 2]
        x0, x1, x2 = rh0 + c0, rh1 + c1, rh2 + c2
        y0 = vh0 + (om[1] * c2 - om[2] * c1)
        y1 = vh1 + (om[2] * c0 - om[0] * c2)
        y2 = vh2 + (om[0] * c1 - om[1] * c0)
        m = mass[r]
        M = m
        S0, S1, S2 = m * x0, m * x1, m * x2
        P0, P1, P2 = m * y0, m * y1, m * y2
        for i in range(3):
            for j in range(3):
                AJ[i, j] = A[i, 0] * J_cm_B[r, 0, j] + A[i, 1] * J_cm_B[r, 1, j] + A[i, 2] * J_cm_B[r, 2, j]
        for i in range(3):
            for j in range(3):
                AJA[i, j] = AJ[i, 0] * A[j, 0] + AJ[i, 1] * A[j, 1] + AJ[i, 2] * A[j, 2]
        H0 = m * (x1 * y2 - x2 * y1) + (AJA[0, 0] * om[0] + AJA[0, 1] * om[1] + AJA[0, 2] * om[2])
        H1 = m * (x2 * y0 - x0 * y2) + (AJA[1, 0] * om[0] + AJA[1, 1] * om[1] + AJA[1, 2] * om[2])
        H2 = m * (x0 * y1 - x1 * y0) + (AJA[2, 0] * om[0] + AJA[2, 1] * om[1] + AJA[2, 2] * om[2])
        # the rigid booms' sliding material
        f0 = A[0, 0] * Pf_B[r, 0] + A[0, 1] * Pf_B[r, 1] + A[0, 2] * Pf_B[r, 2]
        f1 = A[1, 0] * Pf_B[r, 0] + A[1, 1] * Pf_B[r, 1] + A[1, 2] * Pf_B[r, 2]
        f2 = A[2, 0] * Pf_B[r, 0] + A[2, 1] * Pf_B[r, 1] + A[2, 2] * Pf_B[r, 2]
        g0 = A[0, 0] * Hf_B[r, 0] + A[0, 1] * Hf_B[r, 1] + A[0, 2] * Hf_B[r, 2]
        g1 = A[1, 0] * Hf_B[r, 0] + A[1, 1] * Hf_B[r, 1] + A[1, 2] * Hf_B[r, 2]
        g2 = A[2, 0] * Hf_B[r, 0] + A[2, 1] * Hf_B[r, 1] + A[2, 2] * Hf_B[r, 2]
        P0, P1, P2 = P0 + f0, P1 + f1, P2 + f2
        H0 = H0 + (rh1 * f2 - rh2 * f1) + g0
        H1 = H1 + (rh2 * f0 - rh0 * f2) + g1
        H2 = H2 + (rh0 * f1 - rh1 * f0) + g2
        for i in range(n_nodes):
            for c in range(6):
                q[i, c] = qref[i, c] + u[idx[i, c]]
                qd[i, c] = ud[idx[i, c]]
            d0, d1, d2 = q[i, 0] - rh0, q[i, 1] - rh1, q[i, 2] - rh2
            for c in range(3):
                nodes_B[r, i, c] = d0 * A[0, c] + d1 * A[1, c] + d2 * A[2, c]
        for j in range(n_meshes):
            i0 = mesh_start[j]
            i1 = mesh_start[j + 1]
            b = mesh_boom[j]
            for k in range(2):
                tip_vw[r, j, k] = (
                    (nodes_B[r, i1 - 1, 0] - attach[b, 0]) * axes[b, k + 1, 0]
                    + (nodes_B[r, i1 - 1, 1] - attach[b, 1]) * axes[b, k + 1, 1]
                    + (nodes_B[r, i1 - 1, 2] - attach[b, 2]) * axes[b, k + 1, 2]
                )
            if not mesh_uniform[j]:
                continue
            e0_ = i0 - j  # the mesh's first element in the stacked element lengths
            n_el = i1 - i0 - 1
            ls = elem_len[e0_ : e0_ + n_el].copy()
            ls[0] = root_len[r, j]
            Ub = rates[r, b]
            # the growing root element's material velocity beyond S q' (mesh.root_convective_terms)
            for g in range(n_g):
                gg = (1.0 - xi[g]) * Ub / ls[0]
                for c in range(3):
                    if Ub == 0.0:
                        dv[g, c] = 0.0
                        continue
                    r_xi = (
                        dN[g, 0] * q[i0, c]
                        + dN[g, 1] * (ls[0] * q[i0, 3 + c])
                        + dN[g, 2] * q[i0 + 1, c]
                        + dN[g, 3] * (ls[0] * q[i0 + 1, 3 + c])
                    )
                    dv[g, c] = Ub * (N[g, 1] * q[i0, 3 + c] + N[g, 3] * q[i0 + 1, 3 + c]) + gg * r_xi
            dM, dS, dP, dH = uniform_boom_momentum(q[i0:i1], qd[i0:i1], ls, mesh_rho[j], N, w, dv)
            M += dM
            S0, S1, S2 = S0 + dS[0], S1 + dS[1], S2 + dS[2]
            P0, P1, P2 = P0 + dP[0], P1 + dP[1], P2 + dP[2]
            H0, H1, H2 = H0 + dH[0], H1 + dH[1], H2 + dH[2]
            if mesh_tip[j]:
                mt, Jt, it = tip_mass[j], tip_J[j], i1 - 1
                rx, ry, rz = q[it, 0], q[it, 1], q[it, 2]
                vx, vy, vz = qd[it, 0], qd[it, 1], qd[it, 2]
                sx, sy, sz = q[it, 3], q[it, 4], q[it, 5]
                tx, ty, tz = qd[it, 3], qd[it, 4], qd[it, 5]
                M += mt
                S0, S1, S2 = S0 + mt * rx, S1 + mt * ry, S2 + mt * rz
                P0, P1, P2 = P0 + mt * vx, P1 + mt * vy, P2 + mt * vz
                H0 += mt * (ry * vz - rz * vy) + Jt * (sy * tz - sz * ty)
                H1 += mt * (rz * vx - rx * vz) + Jt * (sz * tx - sx * tz)
                H2 += mt * (rx * vy - ry * vx) + Jt * (sx * ty - sy * tx)
        MSPH[r, 0] = M
        MSPH[r, 1], MSPH[r, 2], MSPH[r, 3] = S0, S1, S2
        MSPH[r, 4], MSPH[r, 5], MSPH[r, 6] = P0, P1, P2
        MSPH[r, 7], MSPH[r, 8], MSPH[r, 9] = H0, H1, H2
