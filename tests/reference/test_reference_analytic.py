"""Reference model against closed-form results and conservation laws.

The inertias used as truth are computed here from the scenario data (uniform
rods: I = rho L^3 / 3 about the root), independently of the model code.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles.despin_law import spin_law_deviation  # tests/ is on sys.path (conftest)
from oracles.linearised import linear_frequencies  # noqa: E402 - tests/ is on sys.path (conftest)
from scipy.integrate import solve_ivp

import scenarios
from reference_model import ReferenceModelError, simulate
from reference_model.initial import initial_state
from reference_model.model import ReferenceModel
from reference_model.options import options_of
from reference_model.shapes import cantilever_beta
from scenarios.frames import dcm_body_from_orbital


def rigid_total_inertia(sc: scenarios.Scenario) -> np.ndarray:
    """Inertia about the system CM of hub + booms at their initial length, booms as uniform rods."""
    m_tot = sc.total_mass_kg
    first = np.zeros(3)
    J = sc.hub.inertia.copy()
    for b in sc.booms:
        L, ex, s = b.length_start_m, np.array(b.direction), np.array(b.attach_m)
        m = b.density_kgpm * L
        first += m * (s + 0.5 * L * ex) + b.density_kgpm * (b.total_length_m - L) * s
        # rod about O_0: int (s + x ex)(...)  -> second moment tensor S, J = tr(S) I - S
        S = m * (np.outer(s, s) + 0.5 * L * (np.outer(s, ex) + np.outer(ex, s)) + L**2 / 3 * np.outer(ex, ex))
        S += b.density_kgpm * (b.total_length_m - L) * np.outer(s, s)
        J += np.trace(S) * np.eye(3) - S
    c = first / m_tot
    return J - m_tot * (np.dot(c, c) * np.eye(3) - np.outer(c, c))


def H_columns(df):
    return df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()


def test_torque_free_axisymmetric_body(sinusoid_fit):
    """Booms locked, gravity off: H (inertial) and kinetic energy constant; the transverse rate rotates in the body at
    the nutation rate (I_z - I_t) omega_z / I_t. Tolerances: the body-frame invariant T to 1e-9 (rtol 1e-8); H in
    inertial axes also carries the attitude error, rtol times the 60 rad turned, so 1e-7; the frequency fit over
    ~10 periods resolves 1e-7."""
    sc = scenarios.load("analytic_torque_free_axisymmetric")
    df = simulate(sc)
    J = rigid_total_inertia(sc)
    H = H_columns(df)
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < 1e-7
    w = df[["omega_x_radps", "omega_y_radps", "omega_z_radps"]].to_numpy()
    T = 0.5 * np.einsum("ti,ij,tj->t", w, J, w)
    assert np.abs(T / T[0] - 1).max() < 1e-9
    It, Iz = J[0, 0], J[2, 2]
    assert J[1, 1] == pytest.approx(It)
    nutation = abs((Iz - It) / It * w[0, 2])
    measured = sinusoid_fit(df.t_s.to_numpy(), w[:, 0], 1)[0]
    assert measured == pytest.approx(nutation, rel=1e-6)


def test_small_pitch_libration_frequency(sinusoid_fit):
    """Rigid booms, circular orbit: omega_p = n sqrt(3 (I_y - I_x) / I_z) with the total inertias, corrected for
    the 1 deg amplitude (phi'' + w^2 sin(2 phi)/2 = 0 is a Duffing oscillator: w_eff = w (1 - A^2/4), a 7.6e-5 shift).
    Tolerance 2e-6: fit resolution and O(A^4)."""
    sc = scenarios.load("analytic_pitch_libration")
    df = simulate(sc)
    J = rigid_total_inertia(sc)
    n = sc.orbit.kepler.mean_motion_radps
    A = sc.initial.pitch_rad
    expected = n * np.sqrt(3 * (J[1, 1] - J[0, 0]) / J[2, 2]) * (1 - A**2 / 4)
    measured = sinusoid_fit(df.t_s.to_numpy(), df.pitch_rad.to_numpy(), 1)[0]
    assert measured == pytest.approx(expected, rel=2e-6)
    assert df.roll_rad.abs().max() < 1e-12 and df.yaw_rad.abs().max() < 1e-12, "planar motion must stay planar"


def test_roll_yaw_libration_frequencies(sinusoid_fit):
    """Out-of-plane libration: the two roots of W^4 - W^2 (1 + 3 k1 + k1 k3) + 4 k1 k3 = 0 (Hughes, Spacecraft
    Attitude Dynamics, ch. 9) with k1 = (I2 - I3)/I1, k3 = (I2 - I1)/I3 in Hughes' axes (1 along track = our y,
    2 = -orbit normal = our -z, 3 = nadir = our -x). Tolerance 1e-5: 0.05 deg amplitudes shift ~1e-6."""
    sc = scenarios.load("analytic_roll_yaw_libration")
    df = simulate(sc)
    J = rigid_total_inertia(sc)
    I1, I2, I3 = J[1, 1], J[2, 2], J[0, 0]
    k1, k3 = (I2 - I3) / I1, (I2 - I1) / I3
    b, c = 1 + 3 * k1 + k1 * k3, 4 * k1 * k3
    n = sc.orbit.kepler.mean_motion_radps
    expected = n * np.sqrt([(b - np.sqrt(b * b - 4 * c)) / 2, (b + np.sqrt(b * b - 4 * c)) / 2])
    measured = sinusoid_fit(df.t_s.to_numpy(), df.roll_rad.to_numpy(), 2)
    np.testing.assert_allclose(measured, expected, rtol=1e-5)


def test_jacobi_integral_large_rigid_libration():
    """Circular orbit, rigid body: the Jacobi integral 1/2 w_r.I.w_r + 3/2 n^2 o.I.o - 1/2 n^2 z.I.z is constant
    (w_r rate relative to the orbital frame, o local vertical, z orbit normal, body axes) for large 3-axis motion.
    Tolerance 1e-7 of the kinetic-energy scale n^2 tr(I): integration error at rtol 1e-8 over one orbit."""
    sc = scenarios.load(
        "analytic_roll_yaw_libration",
        ["initial.roll_deg=20.0", "initial.yaw_deg=10.0", "initial.pitch_deg=15.0", "initial.pitch_rate_thetadot=0.3",
         "output.duration_orbits=1.0"],
    )  # fmt: skip
    df = simulate(sc)
    J = rigid_total_inertia(sc)
    n = sc.orbit.kepler.mean_motion_radps
    vals = []
    for row in df.itertuples():
        C = dcm_body_from_orbital(row.roll_rad, row.yaw_rad, row.pitch_rad)
        z, o = C[:, 2], C[:, 0]
        wr = np.array([row.omega_x_radps, row.omega_y_radps, row.omega_z_radps]) - n * z
        vals.append(0.5 * wr @ J @ wr + 1.5 * n**2 * o @ J @ o - 0.5 * n**2 * z @ J @ z)
    vals = np.array(vals)
    assert np.ptp(df.roll_rad) > 0.3, "the check needs large three-axis motion"
    assert np.ptp(vals) < 1e-7 * n**2 * np.trace(J)


def test_eccentric_orbit_planar_pitch():
    """e = 0.1, rigid booms: pitch against the classical equation in true anomaly
    (1 + e cos v) phi'' - 2 e sin v (1 + phi') + 3 k sin phi cos phi = 0, k = (I_y - I_x)/I_z, integrated here
    independently (DOP853, rtol 1e-12). Tolerance 1e-6 rad: both integrations are far tighter."""
    sc = scenarios.load("analytic_pitch_eccentric")
    df = simulate(sc)
    J = rigid_total_inertia(sc)
    k = (J[1, 1] - J[0, 0]) / J[2, 2]
    e = sc.orbit.eccentricity
    kep = sc.orbit.kepler

    def f(v, y):
        phi, dphi = y
        return [dphi, (2 * e * np.sin(v) * (1 + dphi) - 3 * k * np.sin(phi) * np.cos(phi)) / (1 + e * np.cos(v))]

    nu = kep.true_anomaly_rad(df.t_s.to_numpy())
    sol = solve_ivp(f, (nu[0], nu[-1]), [0.0, 0.0], t_eval=nu, rtol=1e-12, atol=1e-14, method="DOP853")
    assert np.abs(sol.y[0]).max() > 0.05, "eccentricity must drive a visible pitch motion"
    np.testing.assert_allclose(df.pitch_rad.to_numpy(), sol.y[0], atol=1e-6)


@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
def test_spin_deployment_rigid_booms_follows_momentum_law(rtol):
    """Gravity off, four rigid booms deploying (two stop at 50 s, two at 300 s, impulsive stops): I_z(t) w_z(t) = H_0
    exactly, so the deviation is integration error and must shrink with rtol (global error ~50 rtol seen)."""
    sc = scenarios.load(
        "analytic_spin_deploy_stiff",
        ["output.duration_s=400.0", "output.step_s=2.0", "booms.*.rigid=true", f"reference.rtol={rtol}"],
    )
    df = simulate(sc)
    assert spin_law_deviation(df, sc) < 100 * rtol
    assert df.omega_z_radps.iloc[-1] < 0.05 * df.omega_z_radps.iloc[0], "de-spin must be substantial"
    H = H_columns(df)
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < 100 * rtol


def test_spin_deployment_stiff_flexible_booms():
    """Gravity off, four stiff flexible booms (EI = 1e4 N m^2) deploying: total angular momentum conserved to
    integration accuracy (1e-7 at rtol 1e-8), and the hub follows the rigid-boom law up to the angular momentum the
    bending vibration carries. That vibration is started by the deployment stop at 50 s (the Coriolis lag,
    tip ~3e-5 m at 10 m, is released) and holds ~rho L^2 w_1 tip ~ 1e-3 of H_0: tolerance 2e-3."""
    sc = scenarios.load(
        "analytic_spin_deploy_stiff",
        ["output.duration_s=120.0", "output.step_s=1.0", "reference.modes_per_direction=1"],
    )
    df = simulate(sc)
    assert spin_law_deviation(df, sc) < 2e-3
    H = H_columns(df)
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < 1e-7
    assert df.boom2_tip_v_m.abs().max() > 1e-5, "the booms must actually bend"


def test_cantilever_frequency_time_domain(sinusoid_fit):
    """Hub of huge inertia, gravity off, first-mode initial deflection: the tip oscillates at
    omega_1 = 1.8751^2 sqrt(EI / (rho L^4)). Tip 1e-4 L: the foreshortening inertia lowers the frequency by
    O((tip/L)^2) (5e-5 at the library's 1 %). Absolute tolerances 1e-12 m keep the phase error below 1e-7 of a
    1 mm vibration. Tolerance 1e-6: the hub's finite inertia shifts it by ~1e-11, the fit over ~10 periods
    resolves 1e-7."""
    sc = scenarios.load(
        "analytic_cantilever_modes",
        ["booms.1.tip_v_initial_fraction=1e-4", "booms.1.tip_w_initial_fraction=5e-5",
         "reference.atol_deflection_m=1e-12", "reference.atol_deflection_rate_mps=1e-12"],
    )  # fmt: skip
    df = simulate(sc)
    b = sc.booms[0]
    w1 = 1.8751040687119611**2 * np.sqrt(b.bending_stiffness_v_Nm2 / (b.density_kgpm * b.length_start_m**4))
    t = df.t_s.to_numpy()
    for col in ("boom1_tip_v_m", "boom1_tip_w_m"):
        assert sinusoid_fit(t, df[col].to_numpy(), 1)[0] == pytest.approx(w1, rel=1e-6)
    assert df.boom1_tip_v_m.iloc[0] == pytest.approx(1e-4 * b.length_start_m, rel=1e-12)


def test_cantilever_frequencies_converge_with_modes():
    """Rayleigh-Ritz with polynomial admissible functions xi^2..xi^(n+1): the first two clamped-free frequencies
    (beta L = 1.8751, 4.6941) are approached from above, the error falls monotonically with n, and the eigenfunction
    basis reproduces them to 1e-6 (difference-Jacobian accuracy)."""
    base = scenarios.load("analytic_cantilever_modes", ["booms.1.tip_v_initial_fraction=0.0",
                                                        "booms.1.tip_w_initial_fraction=0.0"])  # fmt: skip
    b = base.booms[0]
    scale = np.sqrt(b.bending_stiffness_v_Nm2 / (b.density_kgpm * b.length_start_m**4))
    exact = np.array([cantilever_beta(1) ** 2, cantilever_beta(2) ** 2]) * scale
    assert cantilever_beta(1) == pytest.approx(1.8751040687, abs=1e-9)
    assert cantilever_beta(2) == pytest.approx(4.6940911330, abs=1e-9)
    errors = []
    for n in (2, 3, 4, 5):
        sc = scenarios.load(
            base.name,
            ["reference.shape_functions='polynomial'", f"reference.modes_per_direction={n}",
             "booms.1.tip_v_initial_fraction=0.0", "booms.1.tip_w_initial_fraction=0.0"],
        )  # fmt: skip
        w = linear_frequencies(sc)[:2]
        assert np.all(w >= exact * (1 - 1e-9)), "Rayleigh-Ritz frequencies are upper bounds"
        errors.append(w / exact - 1)
    errors = np.array(errors)
    assert np.all(np.diff(errors[:, 0]) < 0) and np.all(np.diff(errors[:, 1]) < 0)
    assert errors[-1, 0] < 1e-6 and errors[-1, 1] < 1e-3
    w_eig = linear_frequencies(base)[:2]
    np.testing.assert_allclose(w_eig, exact, rtol=1e-6)


def test_momentum_conserved_general_configuration(general_configuration):
    """Gravity off, the full formulation exercised at once: offsets, three booms in skew directions, one boom
    deploying from 4 to 12 m and one stopping at 8 m, initial deflections in both planes, a tumbling hub, CM shift,
    and here also anisotropic bending of boom 2. The angular momentum about the system CM is constant: at rtol
    1e-10 to 1e-8 relative (the attitude error, rtol times the ~20 rad turned, also enters H in inertial axes);
    energy is not (deployment does work)."""
    sc = scenarios.load(
        "spin_deploy_flexible",
        [
            *general_configuration,
            "booms.2.bending_stiffness_w_Nm2=20.0",
            "reference.rtol=1e-10",
            "reference.modes_per_direction=2",  # the tolerance was measured with 2 modes (the library has 4)
        ],
    )
    df = simulate(sc)
    H = H_columns(df)
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < 1e-8
    assert df.yaw_rad.abs().max() > 0.1, "the check needs three-axis motion"
    assert df.boom1_tip_w_m.abs().max() > 0.01


def test_energy_conserved_fixed_flexible_booms():
    """Gravity off, fixed-length flexible booms with offsets and initial deflections, spinning and nutating hub:
    T + V is constant (T = u.M.u / 2 is exact for fixed lengths, V the strain energy). Tolerance 1e-7 relative:
    integration error at rtol 1e-8; a missing or wrong gyroscopic or foreshortening term would drift at O(1e-3)."""
    sc = scenarios.load(
        "spin_deploy_flexible",
        ["orbit.gravity=false", "booms.*.length_start_m=20.0", "booms.*.length_final_m=20.0",
         "booms.1.attach_m=[0.3, 0.1, -0.2]", "booms.1.tip_v_initial_fraction=0.05",
         "booms.2.tip_w_initial_fraction=0.04", "initial.roll_rate_radps=0.01", "output.duration_s=200.0",
         "output.step_s=2.0", "reference.modes_per_direction=2"],
    )  # fmt: skip
    model = ReferenceModel(sc, options_of(sc))
    y = initial_state(model)
    energies = []
    sol = solve_ivp(model.rhs, (0, 200.0), y, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=np.linspace(0, 200, 41))
    for k in range(sol.t.size):
        yk = sol.y[:, k]
        M, *_ = model.assemble(sol.t[k], yk)
        u = np.concatenate((yk[4:7], yk[7 + model.n_q :]))
        V = 0.0
        a = yk[7 : 7 + model.n_q]
        for b in model.booms:
            if b.n:
                ai = a[b.q_slice]
                Kb = model.basis.stiffness
                L = b.spec.length_start_m
                V += (
                    0.5
                    / L**3
                    * (
                        b.spec.bending_stiffness_v_Nm2 * ai[: b.n] @ Kb @ ai[: b.n]
                        + b.spec.bending_stiffness_w_Nm2 * ai[b.n :] @ Kb @ ai[b.n :]
                    )
                )
        energies.append(0.5 * u @ M @ u + V)
    energies = np.array(energies)
    assert np.ptp(energies) / energies[0] < 1e-7
    assert V > 1e-4 * energies[0], "elastic energy must take part in the exchange"


def test_diverging_solution_raises_with_time_and_partial_trajectory():
    """Without foreshortening a boom spun faster than its bending frequency loses its centrifugal stiffening and
    diverges (the 'spinning beam' softening): the model must stop with an error that names the time and keep
    the trajectory computed so far."""
    sc = scenarios.load(
        "spin_deploy_flexible",
        ["reference.foreshortening=false", "booms.*.length_start_m=35.0", "booms.*.length_final_m=35.0",
         "booms.1.tip_v_initial_fraction=0.01", "output.duration_s=2000.0", "reference.modes_per_direction=2"],
    )  # fmt: skip
    with pytest.raises(ReferenceModelError) as err:
        simulate(sc)
    exc = err.value
    assert "t = " in str(exc) and 0 < exc.t_s < 2000
    assert exc.partial is not None and len(exc.partial) > 10
    assert exc.partial.t_s.iloc[-1] <= exc.t_s


def test_anisotropic_cantilever_has_two_frequency_families(sinusoid_fit):
    """Anisotropic bending (EI_v = 4 EI_w: an open-section boom), the clamped cantilever of huge hub inertia,
    gravity off, first-mode deflections in both planes: each plane vibrates at its own family,
    omega_1 = 1.8751^2 sqrt(EI / (rho L^4)) with its own EI, so the v and w frequencies differ by the factor
    sqrt(4) = 2. The Exudyn cable has one EI (its capabilities lack
    anisotropic_bending), so this case is the reference model's alone. Tolerance as the isotropic test above
    (the fit over ~10 periods resolves 1e-7; the hub's finite inertia shifts ~1e-11)."""
    sc = scenarios.load(
        "analytic_cantilever_modes",
        ["booms.1.tip_v_initial_fraction=1e-4", "booms.1.tip_w_initial_fraction=5e-5",
         "booms.1.bending_stiffness_v_Nm2=4.0", "booms.1.bending_stiffness_w_Nm2=1.0",
         "reference.atol_deflection_m=1e-12", "reference.atol_deflection_rate_mps=1e-12"],
    )  # fmt: skip
    df = simulate(sc)
    b = sc.booms[0]
    t = df.t_s.to_numpy()
    for col, EI in (("boom1_tip_v_m", 4.0), ("boom1_tip_w_m", 1.0)):
        w1 = 1.8751040687119611**2 * np.sqrt(EI / (b.density_kgpm * b.length_start_m**4))
        assert sinusoid_fit(t, df[col].to_numpy(), 1)[0] == pytest.approx(w1, rel=1e-6)
