"""Kinematics of the growing root element (exudyn_model.mesh, numpy only): material velocity and acceleration.

The independent truth is a manufactured deployment: a boom whose centre line is a known cubic field F(s, t) in the
arc coordinate s from the exit (rotating, with a time-varying bend), material sliding outward at U. The root element
spans s in [0, l(t)], l = l0 + U t, with the clamp node at the exit (velocity dF/dt at s = 0) and a material node at
its outer end. Hermite interpolation of a cubic is exact, so the element's field is F itself, and the material
velocity and acceleration are

    v_mat = F_t + U F_s,    a_mat = F_tt + 2 U F_st + U^2 F_ss

(s-derivatives analytic, t-derivatives by central differences).
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles.exudyn_loads import root_inertia_force

import scenarios
from exudyn_model.hermite import hermite
from exudyn_model.mesh import BoomMesh, material_rates, root_convective_terms
from exudyn_model.quadrature import XI_GAUSS

U = 0.1  # m/s
L0 = 7.0  # m
OMEGA = 0.3  # rad/s
_A = np.array([[0.0, 0.0, 0.0], [1.0, 0.02, -0.01], [0.0, 0.004, 0.002], [0.0, -0.0002, 0.0001]])  # p(s) coeffs


def _rot(t: float) -> np.ndarray:
    c, s = np.cos(OMEGA * t), np.sin(OMEGA * t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _coeffs(t: float) -> np.ndarray:
    a = _A.copy()
    a[2] = a[2] * (1.0 + 0.3 * np.sin(0.7 * t))  # a bend that changes in time
    return a


def F(s: np.ndarray | float, t: float, ds: int = 0) -> np.ndarray:
    """ds-th s-derivative of the field at (s, t), shape (..., 3)."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    a = _coeffs(t)
    powers = np.zeros((s.size, 4))
    for k in range(ds, 4):
        fact = np.prod(np.arange(k - ds + 1, k + 1)) if ds else 1.0
        powers[:, k] = fact * s ** (k - ds)
    return (powers @ a) @ _rot(t).T


def ddt(f, t: float, order: int = 1, dt: float = 1e-3):
    if order == 1:
        return (f(t + dt) - f(t - dt)) / (2 * dt)
    return (f(t + dt) - 2 * f(t) + f(t - dt)) / dt**2


def element_data(t: float):
    """Nodal coordinates, rates and accelerations of the root element at t (node 0 at the exit, node 1 material)."""
    l = L0 + U * t

    def q_exit(t_):  # the clamp node stays at s = 0
        return np.concatenate((F(0.0, t_)[0], F(0.0, t_, 1)[0]))

    def q_mat(t_):  # the outer node rides with the material at s = l(t)
        l_ = L0 + U * t_
        return np.concatenate((F(l_, t_)[0], F(l_, t_, 1)[0]))

    qd = np.array([ddt(q_exit, t), ddt(q_mat, t)])
    qdd = np.array([ddt(q_exit, t, 2), ddt(q_mat, t, 2)])
    return l, np.array([q_exit(t), q_mat(t)]), qd, qdd


def material_fields(t: float, s: np.ndarray):
    v = ddt(lambda t_: F(s, t_), t) + U * F(s, t, 1)
    a = ddt(lambda t_: F(s, t_), t, 2) + 2 * U * ddt(lambda t_: F(s, t_, 1), t) + U**2 * F(s, t, 2)
    return v, a


@pytest.mark.parametrize("t", [0.0, 3.7, 12.0])
def test_root_material_velocity_and_acceleration(t):
    """S q' + dv and S q'' + da equal the sliding material's velocity and acceleration along the root element.

    Tolerance 1e-6 relative to the field's rates: the t-derivatives of the truth are central differences with
    dt = 1e-3 (error ~dt^2 * third derivative ~1e-7); everything else is exact polynomial algebra.
    """
    l, q, qd, qdd = element_data(t)
    xi = np.linspace(0.0, 1.0, 9)
    v_true, a_true = material_fields(t, xi * l)
    dv, da = root_convective_terms(q, qd, l, U, xi)
    S = hermite(xi, l)  # (n, 4)
    ed = np.stack((qd[0, :3], qd[0, 3:], qd[1, :3], qd[1, 3:]))
    edd = np.stack((qdd[0, :3], qdd[0, 3:], qdd[1, :3], qdd[1, 3:]))
    np.testing.assert_allclose(S @ ed + dv, v_true, atol=1e-6 * np.abs(v_true).max())
    np.testing.assert_allclose(S @ edd + da, a_true, atol=1e-6 * np.abs(a_true).max())


def test_convective_terms_vanish_without_growth():
    """At U = 0 the root element is an ordinary material element: no extra velocity, acceleration or force."""
    _, q, qd, _ = element_data(2.0)
    dv, da = root_convective_terms(q, qd, 9.0, 0.0, XI_GAUSS)
    assert np.abs(dv).max() == 0.0 and np.abs(da).max() == 0.0
    assert np.abs(root_inertia_force(q, qd, 9.0, 0.05, 0.0)).max() == 0.0


def test_root_inertia_force_is_consistent_galerkin_projection():
    """The generalised force equals -rho int S^T (a_mat - S q'') ds, checked by a fine independent quadrature.

    Its net force component (sum of the two nodes' position parts) is -rho int (a_mat - S q'') ds, the part of the
    material's inertia the cable element does not carry. Tolerance 1e-9 relative: 5-point Gauss is exact for the
    degree-6 integrand; the check uses 2001-point Simpson's rule (error ~1e-13).
    """
    t = 4.2
    l, q, qd, qdd = element_data(t)
    rho = 0.023
    f = root_inertia_force(q, qd, l, rho, U)
    xi = np.linspace(0.0, 1.0, 2001)
    _, da = root_convective_terms(q, qd, l, U, xi)
    S = hermite(xi, l)
    w = np.ones_like(xi)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    w *= (xi[1] - xi[0]) / 3.0
    ref = -rho * l * np.einsum("g,gk,gc->kc", w, S, da)
    expected = np.array([np.concatenate((ref[0], ref[1])), np.concatenate((ref[2], ref[3]))])
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_split_node_takes_material_rates():
    """The node created by a split moves with the material at that point, position and slope rates both.

    Truth: v_mat = F_t + U F_s and the slope's material rate F_st + U F_ss at s = l - l_e. The element field is
    otherwise unchanged (positions exact). Tolerance as in the velocity test (central differences, 1e-6).
    """
    t = 5.0
    l, q, qd, _ = element_data(t)
    le = 3.0
    spec = scenarios.load("spin_deploy_flexible").booms[0]
    mesh = BoomMesh(0, spec, le, q.copy(), qd.copy(), [l])
    mesh.split_root(U)
    s_new = l - le
    v_true = ddt(lambda t_: F(s_new, t_), t)[0] + U * F(s_new, t, 1)[0]
    vs_true = ddt(lambda t_: F(s_new, t_, 1), t)[0] + U * F(s_new, t, 2)[0]
    np.testing.assert_allclose(mesh.q[1], np.concatenate((F(s_new, t)[0], F(s_new, t, 1)[0])), atol=1e-12)
    np.testing.assert_allclose(mesh.qd[1, :3], v_true, atol=1e-6 * np.abs(v_true).max())
    np.testing.assert_allclose(mesh.qd[1, 3:], vs_true, atol=1e-6 * np.abs(vs_true).max())
    # the standalone helper agrees with the split
    np.testing.assert_allclose(material_rates(q, qd, l, s_new / l, U), mesh.qd[1], atol=1e-14)


def _chain_stop_impulse(points: np.ndarray, masses: np.ndarray, dU: float) -> np.ndarray:
    """Velocity jumps of a chain of point masses on rigid links when its root point's axial speed jumps by dU.

    The exact impulsive problem of the discrete inextensible mechanism: link impulses lambda_j along the links,
    m_i dv_i = lambda_i d_i - lambda_(i+1) d_(i+1) (no impulse beyond the tip), d_i . (dv_i - dv_(i-1)) = 0, and
    the root moves on by dU along the first link.
    """
    n = len(points) - 1
    d = np.diff(points, axis=0)
    d /= np.linalg.norm(d, axis=1)[:, None]
    dv0 = dU * d[0]
    # unknowns: dv_1..dv_n (3n), lambda_1..lambda_n (n)
    A = np.zeros((4 * n, 4 * n))
    b = np.zeros(4 * n)
    for i in range(1, n + 1):
        r = 3 * (i - 1)
        A[r : r + 3, r : r + 3] = masses[i] * np.eye(3)
        A[r : r + 3, 3 * n + i - 1] = -d[i - 1]
        if i < n:
            A[r : r + 3, 3 * n + i] = d[i]
        row = 3 * n + i - 1
        A[row, r : r + 3] = d[i - 1]
        if i > 1:
            A[row, r - 3 : r] = -d[i - 1]
        else:
            b[row] = d[0] @ dv0
    x = np.linalg.solve(A, b)
    return x[: 3 * n].reshape(n, 3)


def test_rate_jump_matches_inextensible_chain():
    """The impulsive velocity change at a deployment stop equals that of an inextensible chain (independent truth).

    A gently curved 20 m boom (planar cubic centre line, tip slope 0.03) stops (dU = -0.1 m/s). The truth is the
    exact impulse problem of a 400-link chain of point masses on the same curve. The velocity jump's part normal to
    the tangent is the tension impulse acting on the curved boom, dU (L - s) r'' (a stop that only removed the
    axial speed, dv = dU r', would miss it: 100 % error). Tolerance: 5 % of the largest normal jump, from the
    first-order-in-curvature derivation (kappa L ~ 0.03) and the chain's and the 8-element mesh's discretisation.
    """
    L, c, k3 = 20.0, 2e-3, -5e-5  # r(s) = (s, c s^2 / 2 + k3 s^3 / 6): r'' = c + k3 s

    def curve(s, ds=0):
        s = np.asarray(s, dtype=float)
        y = [c * s**2 / 2 + k3 * s**3 / 6, c * s + k3 * s**2 / 2, c + k3 * s, k3 + 0 * s][ds]
        x = [s, 1.0 + 0 * s, 0 * s, 0 * s][ds]
        return np.stack((x, y, 0 * s), axis=-1)

    rho, dU = 0.023, -0.1
    s_chain = np.linspace(0.0, L, 401)
    m = np.full(s_chain.size, rho * (s_chain[1] - s_chain[0]))
    m[-1] *= 0.5
    dv_chain = _chain_stop_impulse(curve(s_chain), m, dU)
    s_nodes = np.linspace(0.0, L, 9)
    spec = scenarios.load("spin_deploy_flexible").booms[0]
    q = np.hstack((curve(s_nodes), curve(s_nodes, 1)))
    mesh = BoomMesh(0, spec, L / 8, q, np.zeros_like(q), [L / 8] * 8)
    mesh.change_deployment_rate(dU)
    idx = np.searchsorted(s_chain, s_nodes[1:])
    tangent = curve(s_nodes[1:], 1)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    normal_chain = dv_chain[idx - 1] - dU * tangent
    normal_mesh = mesh.qd[1:, :3] - dU * tangent
    scale = np.abs(normal_chain).max()
    assert scale > 0.5 * abs(dU) * L * c  # the effect is there: ~|dU| L r''(0)
    np.testing.assert_allclose(normal_mesh, normal_chain, atol=0.05 * scale)
    np.testing.assert_allclose(mesh.qd[0], 0.0)  # the clamp node keeps the hub's velocity


def test_split_keeps_material_velocity_field():
    """After a split of the growing root element the material velocity field along the boom is unchanged.

    The new root element (with its sliding-material terms) and the new material element (plain S q') must both
    reproduce the truth F_t + U F_s of the manufactured boom: this is why P and H are continuous at a split
    (docs/exudyn-model.md, "Exact split"). Tolerance as in the velocity test (central differences, 1e-6).
    """
    t, le = 6.0, 4.0
    l, q, qd, _ = element_data(t)
    spec = scenarios.load("spin_deploy_flexible").booms[0]
    mesh = BoomMesh(0, spec, le, q.copy(), qd.copy(), [l])
    mesh.split_root(U)
    la = mesh.lengths[0]
    xi = np.linspace(0.0, 1.0, 7)
    dv, _ = root_convective_terms(mesh.q[:2], mesh.qd[:2], la, U, xi)
    ed_root = np.stack((mesh.qd[0, :3], mesh.qd[0, 3:], mesh.qd[1, :3], mesh.qd[1, 3:]))
    v_root = hermite(xi, la) @ ed_root + dv
    ed_mat = np.stack((mesh.qd[1, :3], mesh.qd[1, 3:], mesh.qd[2, :3], mesh.qd[2, 3:]))
    v_mat = hermite(xi, le) @ ed_mat
    v_true_root, _ = material_fields(t, xi * la)
    v_true_mat, _ = material_fields(t, la + xi * le)
    scale = max(np.abs(v_true_root).max(), np.abs(v_true_mat).max())
    np.testing.assert_allclose(v_root, v_true_root, atol=1e-6 * scale)
    np.testing.assert_allclose(v_mat, v_true_mat, atol=1e-6 * scale)
