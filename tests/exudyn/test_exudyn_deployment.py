"""Deployment of the Exudyn model: exact element split, tip kinematics and angular momentum with gravity off."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("exudyn")

import scenarios  # noqa: E402
from exudyn_model import simulate  # noqa: E402
from exudyn_model.hermite import hermite, hermite_dxi  # noqa: E402
from exudyn_model.mesh import BoomMesh  # noqa: E402

pytestmark = pytest.mark.exudyn


def _scaled_step_rules(
    k: int, step_s: float, min_step_s: float, per_period: float, per_rev: float | None = None
) -> list[str]:
    """Overrides that divide every Exudyn step rule by k (for fitted convergence orders in the step)."""
    rules = [
        f"exudyn.step_s={step_s / k}",
        f"exudyn.min_step_s={min_step_s / k}",
        f"exudyn.steps_per_bending_period={per_period * k}",
    ]
    return rules + ([f"exudyn.steps_per_revolution={per_rev * k}"] if per_rev else [])


def _field(mesh: BoomMesh, s: np.ndarray, coords: np.ndarray) -> np.ndarray:
    """Interpolated position (or velocity) and slope at arc lengths s from the root."""
    edges = np.concatenate(([0.0], np.cumsum(mesh.lengths)))
    out = []
    for sv in s:
        k = min(int(np.searchsorted(edges, sv, side="right")) - 1, mesh.n_elements - 1)
        lk = mesh.lengths[k]
        xi = (sv - edges[k]) / lk
        e = np.stack((coords[k, :3], coords[k, 3:], coords[k + 1, :3], coords[k + 1, 3:]))
        out.append(np.concatenate((hermite(xi, lk) @ e, hermite_dxi(xi, lk) @ e / lk)))
    return np.array(out)


def test_split_preserves_shape_and_velocity_field():
    """Splitting the root element leaves position, slope and their rates unchanged everywhere along the boom.

    A cubic over [0, l] is two cubics over [0, l - l_e] and [l - l_e, l], so the split is exact: tolerance 1e-12
    (round-off) on random, strongly curved nodal data. Without growth (U = 0) the new node's rates are the
    interpolated ones; with growth they are the material rates (tests/exudyn/test_exudyn_root_kinematics.py).
    """
    rng = np.random.default_rng(1)
    spec = scenarios.load("gg_pitch_impulse_deploying_flexible").booms[0]
    lengths = [17.3, 6.25, 6.25]
    q = rng.normal(size=(4, 6))
    qd = rng.normal(size=(4, 6))
    mesh = BoomMesh(0, spec, 6.25, q.copy(), qd.copy(), list(lengths))
    s = np.linspace(0.0, sum(lengths), 97)
    before = (_field(mesh, s, mesh.q), _field(mesh, s, mesh.qd))
    mesh.split_root()
    assert mesh.lengths == pytest.approx([17.3 - 6.25, 6.25, 6.25, 6.25])
    after = (_field(mesh, s, mesh.q), _field(mesh, s, mesh.qd))
    np.testing.assert_allclose(after[0], before[0], atol=1e-12, rtol=0)
    np.testing.assert_allclose(after[1], before[1], atol=1e-12, rtol=0)


@pytest.fixture(scope="module")
def deploy_no_gravity():
    """Two-boom deployment 0.5 -> 30.5 m in 300 s, gravity off, 8 elements per 100 m (one split per boom, at 25 m)."""
    sc = scenarios.load(
        "gg_pitch_impulse_deploying_flexible",
        overrides=["orbit.gravity=false", "output.duration_s=300.0", "exudyn.elements_per_boom=8"],
    )
    return sc, simulate(sc)


def test_tip_follows_prescribed_length(deploy_no_gravity):
    """The tip's distance from the attachment point equals L(t) and the mesh grows by splits.

    The boom is nearly inextensible (EA = 1e5 N; axial strain ~1e-7) and its transverse tip deflection is small
    (< 1e-3 L, foreshortening ~(v/L)^2 L < 1e-6 L): tolerance 1e-5 L.
    """
    sc, df = deploy_no_gravity
    for i in (1, 2):
        L = df[f"boom{i}_length_m"].to_numpy()
        np.testing.assert_allclose(L, sc.booms[i - 1].length_m_at(df.t_s.to_numpy()), rtol=0, atol=1e-12)
        n = df[f"exu_boom{i}_n_elements"].to_numpy().astype(int)
        tip = np.array([[df[f"exu_boom{i}_node{n[j]}_{c}_m"].iloc[j] for c in "xyz"] for j in range(len(df))])
        dist = np.linalg.norm(tip - np.array(sc.booms[i - 1].attach_m), axis=1)
        np.testing.assert_allclose(dist, L, rtol=1e-5)
        assert n[0] == 1 and n[-1] == 2  # one split at L = 25 m; the next at 37.5 m is beyond 30.5 m


def test_angular_momentum_conserved_through_deployment(deploy_no_gravity):
    """Gravity off: system angular momentum about the CM is constant through the deployment and the first split.

    Without the sliding root material's inertia and the mechanism's thrust H changes by the booms' whole share
    (~10 % here). Measured: 1.0e-6 relative before the first split (t < 246 s), 1.3e-5 over the 300 s including
    it (the split is exact; the restart after it costs a second-order integrator error, see the order test).
    Tolerances 5e-6 and 5e-5. The CM stays on the orbit point (no spurious linear momentum).
    """
    _, df = deploy_no_gravity
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    H0 = np.linalg.norm(H[0])
    before = df.t_s.to_numpy() <= 240.0
    assert np.abs(H[before] - H[0]).max() < 5e-6 * H0
    assert np.abs(H - H[0]).max() < 5e-5 * H0
    assert df["exu_cm_offset_m"].max() < 1e-6


def test_angular_momentum_through_splits_converges_second_order():
    """Gravity off, 0.5 -> 40.5 m (two splits per boom): the H error is the integrator's, second order in h.

    Every step rule is scaled together (step_s, min_step_s and steps per bending period) by 2. Measured
    4.9e-4 -> 1.3e-4 (order 1.9); before the split node took the material velocity the first split alone
    shifted H by 7.5e-4 at any step. Asserted: fitted order > 1.7 and 2.5e-4 at the finer step.
    """
    err = []
    for k in (1, 2):
        sc = scenarios.load(
            "gg_pitch_impulse_deploying_flexible",
            overrides=[
                "orbit.gravity=false",
                "output.duration_s=400.0",
                "exudyn.elements_per_boom=8",
                *_scaled_step_rules(k, step_s=4.0, min_step_s=0.02, per_period=20),
            ],
        )
        df = simulate(sc)
        assert df["exu_boom1_n_elements"].iloc[-1] == 3
        H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
        err.append(np.abs(H - H[0]).max() / np.linalg.norm(H[0]))
    assert err[1] < 2.5e-4
    assert np.log(err[0] / err[1]) / np.log(2.0) > 1.7


def test_angular_momentum_whole_deployment_with_splits_and_stop():
    """Gravity off, the whole 0.5 -> 100 m deployment with default options: 7 splits per boom and the abrupt stop.

    The stop at 995 s (U: 0.1 -> 0 m/s) is the mechanism's impulse: every material node's velocity drops by
    U r' and the opposite impulse goes to the system, so H is continuous (before, the stop rang the axial mode,
    1.5e-3). Measured: 2.5e-4 relative over 1200 s, the same after the stop; tolerance 6e-4. The hub keeps 9 %
    of its spin.
    """
    sc = scenarios.load(
        "gg_pitch_impulse_deploying_flexible", overrides=["orbit.gravity=false", "output.duration_s=1200.0"]
    )
    df = simulate(sc)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert df["exu_boom1_n_elements"].iloc[-1] == 8
    assert np.abs(H - H[0]).max() < 6e-4 * np.linalg.norm(H[0])
    assert df.omega_z_radps.iloc[-1] < 0.12 * df.omega_z_radps.iloc[0]


def test_angular_momentum_conserved_whole_deployment_without_splits():
    """Gravity off, the whole 0.5 -> 100 m two-boom deployment and the stop, with one (growing) element per boom.

    Isolates the root element's sliding-material inertia and the mechanism's thrust from the splits: the whole
    boom is one stretching element, whose material moves faster than its interpolated field. H about the CM is
    constant to 1.7e-5 relative (measured) over 1200 s, through the stop at 995 s, while the booms take 91 % of
    H from the hub. Tolerance 5e-5.
    """
    sc = scenarios.load(
        "gg_pitch_impulse_deploying_flexible",
        overrides=["orbit.gravity=false", "output.duration_s=1200.0", "exudyn.elements_per_boom=1"],
    )
    df = simulate(sc)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert (df["exu_boom1_n_elements"] == 1).all()
    assert np.abs(H - H[0]).max() < 5e-5 * np.linalg.norm(H[0])
    assert df.omega_z_radps.iloc[-1] < 0.12 * df.omega_z_radps.iloc[0]  # the hub has really given up its spin


def test_rigid_deployment_conserves_momentum_second_order():
    """Rigid booms deploying 0.5 -> 100 m (hub body with growing inertia), gravity off: I(t) omega = H0.

    The correction is the variable-inertia torque -J' omega (central difference about the end of the step). The
    residual is the integrator's: measured 1.6e-4 at h = 4 s and 7e-6 at h = 1 s (slope 2.2); asserted < 5e-4 at
    4 s and a fitted order > 1.7 (a one-sided difference gave first order and 0.7 % at 2 s).
    """
    err = []
    for h in (4.0, 2.0):
        sc = scenarios.load(
            "gg_pitch_impulse_deploying_rigid",
            overrides=["orbit.gravity=false", "output.duration_s=1200.0", f"exudyn.step_s={h}"],
        )
        df = simulate(sc)
        H = df["H_z_Nms"].to_numpy()
        err.append(np.abs(H - H[0]).max() / abs(H[0]))
        t = df.t_s.to_numpy()
        Iz = sc.hub.inertia[2, 2] + sum(b.density_kgpm * b.length_m_at(t) ** 3 / 3 for b in sc.booms)
        np.testing.assert_allclose(df.omega_z_radps.to_numpy(), H[0] / Iz, rtol=2 * err[-1] + 1e-9)
    assert err[0] < 5e-4
    assert np.log(err[0] / err[1]) / np.log(2.0) > 1.7


def test_spin_deploy_stiff_follows_rigid_law():
    """Spinning four-boom case, gravity off, stiff booms (1e4 N m^2): I_z(t) omega_z(t) = H_0.

    I_z(t) = hub + sum rho L_i^3 / 3 (booms from the hub CM; stowed mass at the CM adds none). The booms are
    quasi-static (first frequency >= 1.9 rad/s vs spin <= 0.1 rad/s); the step rule is relaxed to one step per
    bending period (those vibrations are numerically damped, not of interest), so steps are 0.05-0.25 s.
    Measured: H constant to 1.2e-5 (1.4e-4 before the split took material rates) and omega_z on the law to 3.5e-4
    over 400 s (boom 1 from 5 to 35 m, the spin drops by a factor ~30); tolerances 1e-4 and 2e-3.
    """
    sc = scenarios.load(
        "analytic_spin_deploy_stiff",
        overrides=[
            "output.duration_s=400.0",
            "output.step_s=5.0",
            "exudyn.steps_per_bending_period=1.0",
            "exudyn.min_step_s=0.05",
        ],
    )
    df = simulate(sc)
    t = df.t_s.to_numpy()
    Iz = sc.hub.inertia[2, 2] + sum(b.density_kgpm * b.length_m_at(t) ** 3 / 3 for b in sc.booms)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.abs(H - H[0]).max() < 1e-4 * abs(H[0, 2])
    np.testing.assert_allclose(df.omega_z_radps.to_numpy(), H[0, 2] / Iz, rtol=2e-3)
    assert df.omega_z_radps.iloc[-1] < 0.05 * df.omega_z_radps.iloc[0]


def test_spinning_rigid_deployment_despin_second_order():
    """Spinning four-boom case, rigid booms, gravity off: I_z(t) omega_z = H_0 through two deployment stops.

    Booms 2/4 stop at 50 s and 1/3 at 300 s; segments end at those rate breakpoints, so the central difference of
    the variable-inertia correction never straddles one (when it did, H was first order in the step: 1.6 % at
    4 s). Measured with 125 and 250 steps per initial revolution (0.5 and 0.25 s): H to 1.8e-4 and 4.5e-5, the
    spin on the law to 5.4e-5 and 1.4e-5 of its initial value. Asserted: order > 1.7, 1e-4 at the finer step.
    """
    err = []
    for spr in (125, 250):
        sc = scenarios.load(
            "spin_deploy_rigid",
            overrides=["orbit.gravity=false", "output.duration_s=400.0", f"exudyn.steps_per_revolution={spr}"],
        )
        df = simulate(sc)
        H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
        t = df.t_s.to_numpy()
        Iz = sc.hub.inertia[2, 2] + sum(b.density_kgpm * b.length_m_at(t) ** 3 / 3 for b in sc.booms)
        err.append(np.abs(H - H[0]).max() / abs(H[0, 2]))
        np.testing.assert_allclose(
            df.omega_z_radps.to_numpy(), H[0, 2] / Iz, rtol=0, atol=2 * err[-1] * H[0, 2] / Iz[0]
        )
    assert err[1] < 1e-4
    assert np.log(err[0] / err[1]) / np.log(2.0) > 1.7


def test_momentum_conserved_general_configuration_second_order(general_configuration):
    """Gravity off, the formulation exercised at once: offset attachments, skew booms, a deploying boom that starts
    deflected in both planes, one that stops at 8 m, a rigid boom sliding out of a tumbling hub.

    Linear and angular momentum are both invariants here (the booms are not symmetric, so a missing thrust or
    Coriolis reaction shows in either): the CM must stay at the orbit point and H constant. Every step rule is
    halved once. Measured: H 6.0e-5 -> 1.7e-5 (relative), CM 6.3e-5 -> 1.6e-5 m over 150 s (order 1.9-2.0).
    Before the rigid boom's sliding material got its Coriolis reaction (omega x P_f), H was off by 2.9e-3 and the
    CM drifted 5.7 cm with all booms rigid. Asserted: the finer run to 4e-5 and 4e-5 m, orders > 1.6.
    """
    H_err, cm = [], []
    for k in (1, 2):
        sc = scenarios.load(
            "spin_deploy_flexible",
            [*general_configuration, *_scaled_step_rules(k, step_s=4.0, min_step_s=0.01, per_period=80, per_rev=250)],
        )
        df = simulate(sc)
        H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
        H_err.append(np.abs(H - H[0]).max() / np.linalg.norm(H[0]))
        cm.append(df["exu_cm_offset_m"].max())
    assert df.yaw_rad.abs().max() > 0.3, "the check needs three-axis motion"
    assert H_err[1] < 4e-5 and cm[1] < 4e-5
    assert np.log(H_err[0] / H_err[1]) / np.log(2.0) > 1.6
    assert np.log(cm[0] / cm[1]) / np.log(2.0) > 1.6
