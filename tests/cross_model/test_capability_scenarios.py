"""The library scenarios that make the certification suites exercise the rigid-boom capabilities and anisotropic
bending, each against its closed form, in the reference model and (where it represents the case) the Exudyn model.

* ``analytic_libration_offset_skew_booms``: four rigid booms in a symmetric X, skewed and attached off the hub CM
  (``attachment_offsets``, ``skew_booms``): pitch and roll-yaw libration frequencies;
* ``analytic_libration_asymmetric_tip_bodies``: rigid booms with tip panels of J_y != J_z (``tip_masses``,
  ``asymmetric_tip_inertia``): pitch and roll-yaw libration frequencies;
* ``analytic_torque_free_tip_bodies``: rigid booms with axisymmetric tip bodies, gravity off (``tip_masses``,
  ``gravity_off``): the exact (elliptic-function) wobble period of a torque-free asymmetric body, H and T;
* ``analytic_cantilever_anisotropic``: a clamped cantilever with EI_w = 4 EI_v (``anisotropic_bending``).

The truth is computed here from the scenario data alone (uniform rods r(s) = a + s e and tip bodies, in closed form),
never from model code; each closed-form test also shows that the feature the scenario exercises moves the closed-form
answer by far more than the test's tolerance, so the case cannot pass with the feature ignored.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipk

import scenarios
from reference_model import simulate as reference_simulate
from scenarios.model_interface import required_capabilities
from scenarios.schema import Scenario

OFFSET_SKEW = "analytic_libration_offset_skew_booms"
ASYM_TIPS = "analytic_libration_asymmetric_tip_bodies"
TORQUE_FREE = "analytic_torque_free_tip_bodies"
ANISOTROPIC = "analytic_cantilever_anisotropic"

BETA1 = 1.8751040687119611  # first root of cos(b) cosh(b) = -1


def _exudyn_simulate(sc: Scenario):
    pytest.importorskip("exudyn")
    from exudyn_model import simulate

    return simulate(sc)


SIMULATORS = {
    "reference": reference_simulate,
    "exudyn": pytest.param(_exudyn_simulate, marks=pytest.mark.exudyn),
}


def _boom_axes(e: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Columns e_x, e_y, e_z of a boom in hub axes (docs/conventions.md: z orthogonalised, y = z x x)."""
    ex = e / np.linalg.norm(e)
    ez = normal - (normal @ ex) * ex
    ez = ez / np.linalg.norm(ez)
    return np.column_stack((ex, np.cross(ez, ex), ez))


def system_inertia(
    sc: Scenario,
    *,
    attach: bool = True,
    tip_moments: tuple[float, float, float] | None = None,
    tip_mass: float | None = None,
    directions: list[np.ndarray] | None = None,
) -> np.ndarray:
    """Inertia about the system CM (hub axes) of the hub, the booms as uniform rods from their attachment points
    and the tip bodies (a point mass at the material tip plus C diag(J) C^T), all rigid at fixed lengths. The
    keywords replace a feature of the scenario (offsets off, other tip moments, other directions), for the negative
    controls."""
    M = sc.hub.mass_kg
    first = np.zeros(3)
    J = np.array(sc.hub.inertia, dtype=float)
    for i, b in enumerate(sc.booms):
        assert b.rigid and b.profile.is_fixed and b.distribution is None
        a = np.array(b.attach_m, dtype=float) if attach else np.zeros(3)
        C = _boom_axes(np.array(directions[i] if directions else b.direction, float), np.array(b.normal, float))
        e, L, rho = C[:, 0], b.length_start_m, b.density_kgpm
        S = rho * (L * np.outer(a, a) + L**2 / 2 * (np.outer(a, e) + np.outer(e, a)) + L**3 / 3 * np.outer(e, e))
        J += np.trace(S) * np.eye(3) - S
        M += rho * L
        first += rho * L * (a + 0.5 * L * e)
        m_t = b.tip_mass_kg if tip_mass is None else tip_mass
        p = a + L * e
        J += m_t * ((p @ p) * np.eye(3) - np.outer(p, p)) + C @ np.diag(tip_moments or b.tip_inertia_kgm2) @ C.T
        M += m_t
        first += m_t * p
    c = first / M
    return J - M * ((c @ c) * np.eye(3) - np.outer(c, c))


def libration_frequencies(J: np.ndarray, n: float) -> tuple[float, np.ndarray]:
    """Pitch and the two roll-yaw frequencies (rad/s) of a rigid body with principal axes along the hub axes in a
    circular orbit of mean motion n: omega_p = n sqrt(3 (I_yy - I_xx) / I_zz) (x the local vertical, z the orbit
    normal at zero attitude, docs/conventions.md) and the roots of W^4 - W^2 (1 + 3 k1 + k1 k3) + 4 k1 k3 = 0,
    k1 = (I2 - I3) / I1, k3 = (I2 - I1) / I3 in Hughes' axes (1 along track = our y, 2 = -orbit normal = our -z,
    3 = nadir = our -x; Spacecraft Attitude Dynamics, ch. 9)."""
    off_diagonal = np.abs(J - np.diag(np.diag(J))).max()
    assert off_diagonal < 1e-9 * np.abs(J).max(), "the closed forms need principal axes along the hub axes"
    Ix, Iy, Iz = np.diag(J)
    pitch = n * math.sqrt(3.0 * (Iy - Ix) / Iz)
    k1, k3 = (Iz - Ix) / Iy, (Iz - Iy) / Ix
    b, c = 1 + 3 * k1 + k1 * k3, 4 * k1 * k3
    roots = np.array([(b - math.sqrt(b * b - 4 * c)) / 2, (b + math.sqrt(b * b - 4 * c)) / 2])
    return pitch, n * np.sqrt(roots)


# --------------------------------------------------------------------------- the scenarios and what they require
@pytest.mark.parametrize(
    ("name", "needs"),
    [
        (OFFSET_SKEW, {"rigid_booms", "attachment_offsets", "skew_booms"}),
        (ASYM_TIPS, {"rigid_booms", "tip_masses", "asymmetric_tip_inertia"}),
        (TORQUE_FREE, {"rigid_booms", "tip_masses", "gravity_off"}),
        (ANISOTROPIC, {"flexible_booms", "gravity_off", "initial_deflection", "anisotropic_bending"}),
    ],
)
def test_scenarios_require_exactly_what_they_exercise(name, needs):
    """Each scenario needs exactly the capabilities it is there to exercise, so a model lacking only another one
    can still be certified on it (the rigid ones on a rigid-body model), and it is in the analytic suite."""
    from scenarios.suites import suite

    sc = scenarios.load(name)
    assert required_capabilities(sc) == needs
    assert name in {e.name for e in suite("analytic")}


@pytest.mark.parametrize(
    ("name", "inertias"),
    [(OFFSET_SKEW, (1843.33, 4932.82, 6676.15)), (ASYM_TIPS, (150.0, 2835.33, 2935.33)),
     (TORQUE_FREE, (402.0, 1034.33, 1334.33))],
)  # fmt: skip
def test_documented_system_inertias(name, inertias):
    """The system inertias each scenario's text states are the closed form's (to the two decimals written), and
    the X of booms keeps the principal axes on the hub axes (products of inertia zero, CM at the hub CM)."""
    sc = scenarios.load(name)
    J = system_inertia(sc)
    np.testing.assert_allclose(np.diag(J), inertias, atol=0.006)
    assert np.abs(J - np.diag(np.diag(J))).max() < 1e-9 * np.abs(J).max()
    text = sc.raw["assumptions"]
    assert all(f"{x:g}" in text for x in inertias), "the scenario's text states the inertias"


# --------------------------------------------------------------------------- offsets and skew
def test_offsets_and_skew_each_move_the_closed_form_far_beyond_the_tolerance():
    """analytic_libration_offset_skew_booms: the attachment offsets change the pitch frequency by 1.6 % and the
    roll-yaw ones by 0.2-0.4 %, the skew (booms along +-x instead) the pitch by 41 % and the lower roll-yaw one by
    15 %: each at least 100 x the 1e-5 tolerance of the frequency tests below."""
    sc = scenarios.load(OFFSET_SKEW)
    n = sc.orbit.kepler.mean_motion_radps
    p, ry = libration_frequencies(system_inertia(sc), n)
    along_x = [np.array([math.copysign(1.0, b.direction[0]), 0.0, 0.0]) for b in sc.booms]
    for variant in (system_inertia(sc, attach=False), system_inertia(sc, directions=along_x)):
        p2, ry2 = libration_frequencies(variant, n)
        assert abs(p2 / p - 1) > 1e-2
        assert np.abs(ry2 / ry - 1).max() > 1.5e-3
    assert libration_frequencies(system_inertia(sc, directions=along_x), n)[0] / p > 1.4


@pytest.mark.parametrize("simulate", SIMULATORS.values(), ids=SIMULATORS.keys())
@pytest.mark.parametrize("name", [OFFSET_SKEW, ASYM_TIPS])
def test_pitch_libration_frequency(name, simulate, sinusoid_fit):
    """Pitch of the scenario with its roll and yaw set to zero (planar motion: the pitch equation of a rigid body,
    phi'' + omega_p^2 sin(2 phi) / 2 = 0, decouples exactly) against omega_p of the closed-form inertias, corrected
    for the 0.5 deg amplitude (Duffing: omega_p (1 - A^2 / 4), 1.9e-5). Tolerance 5e-6: the fit over three orbits
    resolves ~1e-6 (measured 9e-7 reference, 1.0e-6 and 1.5e-6 Exudyn, whose generalized-alpha period error
    (omega h)^2 / 12 is below 1e-6 at its steps); the features under test move it by 100 x that and more."""
    sc = scenarios.load(name, ["initial.roll_deg=0.0", "initial.yaw_deg=0.0"])
    df = simulate(sc)
    A = sc.initial.pitch_rad
    expected = libration_frequencies(system_inertia(sc), sc.orbit.kepler.mean_motion_radps)[0] * (1 - A**2 / 4)
    measured = sinusoid_fit(df.t_s.to_numpy(), df.pitch_rad.to_numpy(), 1)[0]
    assert measured == pytest.approx(expected, rel=5e-6)
    assert np.abs(df[["roll_rad", "yaw_rad"]].to_numpy()).max() < 1e-9, "planar motion must stay planar"


@pytest.mark.parametrize("simulate", SIMULATORS.values(), ids=SIMULATORS.keys())
@pytest.mark.parametrize("name", [OFFSET_SKEW, ASYM_TIPS])
def test_roll_yaw_libration_frequencies(name, simulate, sinusoid_fit):
    """Roll-yaw of the scenario with its pitch set to zero and 0.02 deg roll and yaw (the linearised out-of-plane
    motion decouples from pitch only about zero pitch: with the scenario's 0.5 deg pitch the roll angle carries
    sidebands at the pitch frequency that a two-line fit cannot separate) against the two closed-form roots.
    Tolerance 1e-5: the amplitude effects at 0.02 deg are ~5e-7 (1.1e-5 measured at 0.1 deg, quadratic), the fit
    over three orbits resolves ~1e-6 (measured: reference 6e-7 and 2e-7, Exudyn 1.2e-6 and 1.5e-6); the features
    under test move the roots by 1.5e-3 to 0.3."""
    sc = scenarios.load(name, ["initial.pitch_deg=0.0", "initial.roll_deg=0.02", "initial.yaw_deg=0.02"])
    df = simulate(sc)
    expected = libration_frequencies(system_inertia(sc), sc.orbit.kepler.mean_motion_radps)[1]
    measured = sinusoid_fit(df.t_s.to_numpy(), df.roll_rad.to_numpy(), 2)
    np.testing.assert_allclose(measured, expected, rtol=1e-5)


# --------------------------------------------------------------------------- tip bodies, J_y != J_z
def test_tip_panels_move_the_closed_form_far_beyond_the_tolerance():
    """analytic_libration_asymmetric_tip_bodies: an axisymmetric panel (J_z for J_y, or J_y for J_z) moves the pitch
    frequency by 0.9 % and the lower roll-yaw one by 29 %; dropping the panels' own moments moves them by 1.8 % and
    13 %, dropping the tip bodies by 13 % and 6 %: each at least 100 x the frequency tests' tolerances (5e-6,
    1e-5)."""
    sc = scenarios.load(ASYM_TIPS)
    n = sc.orbit.kepler.mean_motion_radps
    Jx, Jy, Jz = sc.booms[0].tip_inertia_kgm2
    assert Jy != Jz
    p, ry = libration_frequencies(system_inertia(sc), n)
    variants = {
        "J_z for J_y": system_inertia(sc, tip_moments=(Jx, Jz, Jz)),
        "J_y for J_z": system_inertia(sc, tip_moments=(Jx, Jy, Jy)),
        "no moments": system_inertia(sc, tip_moments=(0.0, 0.0, 0.0)),
        "no tip bodies": system_inertia(sc, tip_moments=(0.0, 0.0, 0.0), tip_mass=0.0),
    }
    for what, J in variants.items():
        p2, ry2 = libration_frequencies(J, n)
        assert abs(p2 / p - 1) > 5e-3, what
        assert abs(ry2[0] / ry[0] - 1) > 5e-2, what


@pytest.mark.parametrize("simulate", SIMULATORS.values(), ids=SIMULATORS.keys())
def test_torque_free_wobble_with_tip_bodies(simulate, sinusoid_fit):
    """analytic_torque_free_tip_bodies: gravity off, the rigid body of hub, rods and tip bodies spins about its major
    axis z with a small rate about x. Its body rates are Jacobi elliptic functions (Landau & Lifshitz, Mechanics,
    section 37): omega_x, omega_y of period 4 K(k) / lambda with lambda = sqrt((I_z - I_y)(H^2 - 2 T I_x) /
    (I_x I_y I_z)) and k^2 = (I_y - I_x)(2 T I_z - H^2) / ((I_z - I_y)(H^2 - 2 T I_x)), exactly at any amplitude
    (the linearised frequency is 4e-4 higher here). The wobble frequency from the closed-form inertias: reference
    to 1e-6 (measured 1.1e-7: the fit over eight periods and rtol 1e-8), Exudyn to 1e-4 (measured 3.1e-5: the
    generalized-alpha period error at its 0.1 s steps). H and T = omega.I.omega / 2 are invariants: 1e-8 and 1e-9
    (reference), 1e-5 (Exudyn, measured 3.1e-6 and 1.7e-6). The tip bodies move the frequency by 3.2 %, the discs'
    own moments by 0.35 %: 35 x the looser tolerance."""
    sc = scenarios.load(TORQUE_FREE)
    J = system_inertia(sc)
    Ix, Iy, Iz = np.diag(J)
    assert Iz > Iy > Ix
    ini = sc.initial  # zero attitude: body rates = rates relative to the orbital frame + theta'(0) about z
    w0 = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    w0[2] += sc.orbit.kepler.true_anomaly_rate_radps(0.0)

    def wobble(I: np.ndarray) -> float:
        Ix, Iy, Iz = np.diag(I)
        H2, T2 = float(np.sum((np.diag(I) * w0) ** 2)), float(np.sum(np.diag(I) * w0**2))
        lam = math.sqrt((Iz - Iy) * (H2 - T2 * Ix) / (Ix * Iy * Iz))
        m = (Iy - Ix) * (T2 * Iz - H2) / ((Iz - Iy) * (H2 - T2 * Ix))
        return 2 * math.pi * lam / (4 * ellipk(m))

    expected = wobble(J)
    assert abs(wobble(system_inertia(sc, tip_moments=(0.0, 0.0, 0.0))) / expected - 1) > 3e-3
    assert abs(wobble(system_inertia(sc, tip_moments=(0.0, 0.0, 0.0), tip_mass=0.0)) / expected - 1) > 3e-2
    df = simulate(sc)
    w = df[["omega_x_radps", "omega_y_radps", "omega_z_radps"]].to_numpy()
    np.testing.assert_allclose(w[0], w0, rtol=1e-12, atol=1e-15)
    exact = simulate is reference_simulate
    t = df.t_s.to_numpy()
    for k in (0, 1):
        assert sinusoid_fit(t, w[:, k], 1)[0] == pytest.approx(expected, rel=1e-6 if exact else 1e-4)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.linalg.norm(H[0]) == pytest.approx(np.linalg.norm(J @ w0), rel=1e-12)
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < (1e-8 if exact else 1e-5)
    T = 0.5 * np.einsum("ti,ij,tj->t", w, J, w)
    assert np.abs(T / T[0] - 1).max() < (1e-9 if exact else 1e-5)


# --------------------------------------------------------------------------- anisotropic bending
def test_anisotropic_cantilever_frequencies(sinusoid_fit):
    """analytic_cantilever_anisotropic (reference model): the tip oscillates in each plane at its own
    omega_1 = 1.8751^2 sqrt(EI / (rho L^4)), EI_v in v and EI_w = 4 EI_v in w (twice the frequency; one stiffness
    for both planes would be 50 % off). Tips of 1e-4 L and 5e-5 L (the foreshortening inertia lowers a frequency by
    O((tip / L)^2)) with 1e-12 m absolute tolerances, as in test_reference_analytic's isotropic case: tolerance
    1e-6, the fit over 6 and 12 periods resolves 1e-7."""
    sc = scenarios.load(
        ANISOTROPIC,
        ["booms.1.tip_v_initial_fraction=1e-4", "booms.1.tip_w_initial_fraction=5e-5",
         "reference.atol_deflection_m=1e-12", "reference.atol_deflection_rate_mps=1e-12"],
    )  # fmt: skip
    b = sc.booms[0]
    assert b.bending_stiffness_w_Nm2 == pytest.approx(4 * b.bending_stiffness_v_Nm2)
    df = reference_simulate(sc)
    t = df.t_s.to_numpy()
    for col, EI in (("boom1_tip_v_m", b.bending_stiffness_v_Nm2), ("boom1_tip_w_m", b.bending_stiffness_w_Nm2)):
        expected = BETA1**2 * math.sqrt(EI / (b.density_kgpm * b.length_start_m**4))
        assert sinusoid_fit(t, df[col].to_numpy(), 1)[0] == pytest.approx(expected, rel=1e-6), col


def test_basilisk_anisotropic_cantilever_frequency_ratio(sinusoid_fit):
    """The Basilisk chain on analytic_cantilever_anisotropic: its springs are proportional to each plane's EI and its
    link inertias are the same in both planes, so the w / v frequency ratio is sqrt(EI_w / EI_v) = 2 exactly for
    the lumped model, whatever its 0.7 % discretisation error of each frequency (the scenario's criterion allows
    1 %). Tolerance 1e-4 on the ratio: the fit over 30 s; an isotropic chain would give 1, or 0.5."""
    pytest.importorskip("Basilisk")
    from basilisk_model import simulate

    sc = scenarios.load(ANISOTROPIC, ["output.duration_s=30.0"])
    df = simulate(sc)
    t = df.t_s.to_numpy()
    fv = sinusoid_fit(t, df.boom1_tip_v_m.to_numpy(), 1)[0]
    fw = sinusoid_fit(t, df.boom1_tip_w_m.to_numpy(), 1)[0]
    assert fw / fv == pytest.approx(2.0, rel=1e-4)
    b = sc.booms[0]
    assert fv == pytest.approx(BETA1**2 * math.sqrt(b.bending_stiffness_v_Nm2 / (b.density_kgpm * 1e4)), rel=0.01)
