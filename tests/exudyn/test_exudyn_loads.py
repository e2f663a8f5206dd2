"""The vectorised per-step loads (exudyn_model/loads.py, numpy only) equal the scalar formulas they replace.

The pre-step function computes the loads of every step on stacked arrays (all booms, elements and Gauss points at
once) and takes time-only quantities from a table built at the segment start; the scalar functions of gravity.py and
hub.py and the oracles of tests/oracles/exudyn_loads.py (the element loads and the root material's inertia written
out in numpy) stay the definitions. Agreement to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles.exudyn_loads import element_loads, gauss_shapes, root_inertia_force

import scenarios
from exudyn_model.gravity import inertia_torque, point_loads, rigid_line_loads
from exudyn_model.hub import deployment_at, hub_mass_properties
from exudyn_model.kinematics import cross, matrix_to_ep
from exudyn_model.loads import BoomConstants, SegmentSchedule, StateLoads, profile_rates
from exudyn_model.mesh import BoomMesh

RNG = np.random.default_rng(14)


def _close(a: np.ndarray, b: np.ndarray, rtol: float = 1e-13) -> None:
    scale = float(np.abs(b).max())  # exact zeros must come out exactly zero
    assert np.abs(np.asarray(a) - np.asarray(b)).max() <= rtol * scale


TIP_BODIES = ["booms.*.tip_mass_kg=0.5", "booms.*.tip_inertia_kgm2=[0.003, 0.002, 0.002]"]


@pytest.mark.parametrize(
    ("name", "overrides"),
    [
        ("spin_deploy_rigid", []),
        ("gg_pitch_impulse_deploying_rigid", []),
        ("spin_deploy_flexible", []),
        ("spin_deploy_rigid", TIP_BODIES),  # rigid booms carry their whole tip body on the hub
        ("spin_deploy_flexible", TIP_BODIES),  # flexible ones only the tip body's axial moment
    ],
)
def test_schedule_equals_scalar_deployment_and_mass_properties(name, overrides):
    """The per-segment table of the hub body's mass properties (loads.SegmentSchedule) is hub.hub_mass_properties
    at every time, also with tip bodies (to round-off: the same sums)."""
    sc = scenarios.load(name, overrides)
    t0, h, n = 13.0, 0.37, 40
    tab = SegmentSchedule(sc, BoomConstants.of(sc), t0, h, n)
    for k in (0, 1, 17, n):
        t = t0 + k * h
        piece = t0 + 0.5 * h if k == 0 else t - 0.5 * h  # as the pre-step function and the initial loads pass it
        dep = deployment_at(sc, t, piece)
        np.testing.assert_array_equal(tab.lengths[k], dep.lengths_m)
        np.testing.assert_array_equal(tab.rates[k], dep.rates_mps)
        mp = hub_mass_properties(sc, dep)
        _close(tab.mass[k], mp.mass)
        _close(tab.com[k], mp.com_B)
        _close(tab.inertia6[k], mp.exudyn_inertia())
        _close(tab.R[k], sc.orbit.kepler.state_N(t)[0])
        tab_k, row = tab.lookup(t, piece)
        assert tab_k is tab and row == k
    other, row = tab.lookup(t0 + 0.5 * h, t0 + 0.25 * h)  # off the table: evaluated on the spot
    assert other is not tab and row == 0
    np.testing.assert_array_equal(other.rates[0], deployment_at(sc, t0 + 0.5 * h, t0 + 0.25 * h).rates_mps)


def test_profile_rates_equal_rate_at_including_breakpoints():
    prof = scenarios.load("spin_deploy_flexible").booms[1].profile
    times = np.concatenate((np.array(prof.t_s), np.linspace(-10.0, prof.t_s[-1] + 10.0, 97)))
    np.testing.assert_array_equal(profile_rates(prof, times), [prof.rate_at(float(t)) for t in times])


@pytest.mark.parametrize("name", ["spin_deploy_flexible", "gg_pitch_impulse_deploying_rigid"])
def test_state_loads_equal_scalar_formulas(name):
    """Gravity (hub point masses, hub inertia torque, rigid booms, consistent element loads), the mechanism's thrust
    and the root material's inertia, on a perturbed state, against gravity.py and the oracles."""
    sc = scenarios.load(name)
    t = 37.0
    dep = deployment_at(sc, t)
    rates = np.array(dep.rates_mps)
    meshes = []
    for i, b in enumerate(sc.booms):
        if b.rigid:
            continue
        n_el = 4
        lengths = [dep.lengths_m[i] - 3 * 1.5] + [1.5] * 3
        s = np.concatenate(([0.0], np.cumsum(lengths)))
        q = np.hstack((np.outer(s, b.direction), np.tile(b.direction, (n_el + 1, 1)))) + 1e-3 * RNG.normal(
            size=(n_el + 1, 6)
        )
        meshes.append(BoomMesh(i, b, 1.5, q, 1e-2 * RNG.normal(size=(n_el + 1, 6)), lengths))
    ang = 0.3
    A = np.array([[np.cos(ang), -np.sin(ang), 0.0], [np.sin(ang), np.cos(ang), 0.0], [0.0, 0.0, 1.0]])
    r_h = np.array([0.2, -0.1, 0.05])
    hub_ref = np.concatenate((r_h - 0.01, matrix_to_ep(A) - 0.001))
    hub_idx = np.arange(3, 10)  # not at the start of the vector, as in a system with other nodes first
    idx = []
    off = 10
    for m in meshes:
        idx.append(off + np.arange(6 * len(m.q)).reshape(-1, 6))
        off += 6 * len(m.q)
    qref = [m.q - 0.01 for m in meshes]
    u = np.zeros(off)
    ud = np.zeros(off)
    u[hub_idx] = np.concatenate((r_h, matrix_to_ep(A))) - hub_ref
    for m, ix, qr in zip(meshes, idx, qref, strict=True):
        u[ix] = m.q - qr
        ud[ix] = m.qd
    consts = BoomConstants.of(sc)
    loads = StateLoads(sc, consts, meshes, hub_ref, hub_idx, idx, qref)
    loads.set_root_lengths(np.array([m.lengths[0] for m in meshes]))
    R = sc.orbit.kepler.state_N(t)[0]
    mu = sc.orbit.mu_m3ps2
    L = np.array(dep.lengths_m)
    stowed = consts.rho * (consts.length_final - L)
    F, T, nf, A_k, r_k = loads.compute(u, ud, R, L, stowed, rates, mechanism=False, root_inertia=False, gravity=True)
    _close(A_k, A)
    _close(r_k, r_h)
    A, r_h = A_k, r_k
    # the scalar formulas (the former per-step code)
    F0, T0 = point_loads(sc.hub.mass_kg, r_h, r_h, R, mu)
    T0 = T0 + inertia_torque(A @ sc.hub.inertia @ A.T, r_h, R, mu)
    for i, b in enumerate(sc.booms):
        a_N = r_h + A @ np.array(b.attach_m)
        if stowed[i] > 0.0:
            dF, dT = point_loads(stowed[i], a_N, r_h, R, mu)
            F0, T0 = F0 + dF, T0 + dT
        if b.rigid and dep.lengths_m[i] > 0.0:
            dF, dT = rigid_line_loads(a_N, A @ np.array(b.direction), dep.lengths_m[i], b.density_kgpm, r_h, R, mu)
            F0, T0 = F0 + dF, T0 + dT
    # the tidal field is a difference of terms ~1e5 times larger (gravity.tidal_acceleration), ~1e-11 relative
    # round-off: any other order of the same sums agrees to ~1e-10, not 1e-15
    _close(F, F0, 1e-9)
    _close(T, T0, 1e-9)
    if meshes:
        nf0 = np.concatenate(
            [element_loads(m.element_coords(), np.asarray(m.lengths), m.spec.density_kgpm, R, mu) for m in meshes]
        )
        _close(nf, nf0, 1e-9)
    Fm, Tm, nr, _, _ = loads.compute(u, ud, R, L, stowed, rates, mechanism=True, root_inertia=True, gravity=False)
    Fm0, Tm0 = np.zeros(3), np.zeros(3)
    for b, U in zip(sc.booms, rates, strict=True):
        if b.rigid or U == 0.0:
            continue
        f = -b.density_kgpm * U * U * (A @ np.array(b.direction))
        Fm0, Tm0 = Fm0 + f, Tm0 + cross(A @ np.array(b.attach_m), f)
    _close(Fm, Fm0)
    _close(Tm, Tm0)
    off = 0
    for m in meshes:
        U = rates[m.index]
        expect = np.zeros((len(m.q), 6))
        if U != 0.0:
            expect[:2] = root_inertia_force(m.q[:2], m.qd[:2], m.lengths[0], m.spec.density_kgpm, U)
        _close(nr[off : off + len(m.q)], expect, 1e-12)
        off += len(m.q)


@pytest.mark.parametrize("rate_mps", [0.0, 0.05])
def test_compiled_boom_momentum_equals_the_numpy_sums(rate_mps):
    """``kernel.uniform_boom_momentum`` (the output rows' momentum of a uniform boom, in loops) against the numpy
    definition it replaced: Gauss sums of m r, m v, m r x v over the elements, S = N [1, l, 1, l], the growing root
    element's material velocity added at its points when the boom deploys. Perturbed nodes and rates (no symmetry
    to hide a wrong index); round-off tolerance (the same sums in another order)."""
    from exudyn_model.hermite import N_GAUSS
    from exudyn_model.kernel import uniform_boom_momentum
    from exudyn_model.mesh import root_convective_terms
    from exudyn_model.quadrature import W_GAUSS, XI_GAUSS

    b = scenarios.load("spin_deploy_flexible").booms[1]
    lengths = np.array([0.7, 1.5, 1.5, 1.5, 1.5])
    s = np.concatenate(([0.0], np.cumsum(lengths)))
    q = np.hstack((np.outer(s, b.direction), np.tile(b.direction, (s.size, 1)))) + 1e-2 * RNG.normal(size=(s.size, 6))
    qd = 1e-2 * RNG.normal(size=(s.size, 6))
    mesh = BoomMesh(1, b, 1.5, q, qd, list(lengths))
    Sh = gauss_shapes(lengths)
    r = np.einsum("egk,ekc->egc", Sh, mesh.element_coords())
    v = np.einsum("egk,ekc->egc", Sh, mesh.element_coords(qd))
    dv = np.zeros((XI_GAUSS.size, 3))
    if rate_mps:
        dv = root_convective_terms(q[:2], qd[:2], lengths[0], rate_mps, XI_GAUSS)[0]
        v[0] = v[0] + dv
    w = b.density_kgpm * np.outer(lengths, W_GAUSS)
    expected = (w.sum(), np.einsum("eg,egc->c", w, r), np.einsum("eg,egc->c", w, v),
                np.einsum("eg,egc->c", w, cross(r, v)))  # fmt: skip
    got = uniform_boom_momentum(q, qd, lengths, b.density_kgpm, N_GAUSS, W_GAUSS, dv)
    for g, e in zip(got, expected, strict=True):
        _close(g, e)


def test_cross_equals_numpy_for_vectors_and_stacks():
    """``kinematics.cross``: the scalar path for two 3-vectors and the stacked path (broadcasting) both equal
    ``numpy.cross`` to round-off, including a vector against a stack."""
    a, b = RNG.normal(size=3), RNG.normal(size=3)
    A, B = RNG.normal(size=(4, 5, 3)), RNG.normal(size=(4, 5, 3))
    _close(cross(a, b), np.cross(a, b))
    _close(cross(A, B), np.cross(A, B))
    _close(cross(a, B), np.cross(a, B))
    assert cross(list(a), tuple(b)).shape == (3,)


def test_checked_prediction_is_the_numpy_expression_bit_for_bit():
    """kernel.checked_prediction (the pre-step function's finite check and predicted end-of-step state in one
    compiled call) returns the numpy expressions it replaced, u + h ud + 0.5 h h udd and ud + h udd, bit for bit
    (the same operations in the same order), False for any NaN or inf in u or ud (not udd: the former check did
    not read it), and with an empty udd only the check."""
    from exudyn_model.kernel import checked_prediction

    u, ud, udd = RNG.normal(size=(3, 131)) * np.array([[1e2], [1e-3], [1e-6]])
    h = 0.37
    up, udp = np.empty_like(u), np.empty_like(ud)
    assert checked_prediction(u, ud, udd, h, up, udp)
    np.testing.assert_array_equal(up, u + h * ud + 0.5 * h * h * udd)
    np.testing.assert_array_equal(udp, ud + h * udd)
    assert checked_prediction(u, ud, np.zeros(0), h, up, udp)
    for bad in (np.nan, np.inf, -np.inf):
        for arr in (u, ud):
            keep = arr[57]
            arr[57] = bad
            assert not checked_prediction(u, ud, udd, h, up, udp)
            arr[57] = keep
    udd[3] = np.nan
    assert checked_prediction(u, ud, udd, h, up, udp)
