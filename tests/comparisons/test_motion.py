"""The motion classifier (comparisons/core/motion.py, docs/motion.md): bounded libration or tumbling, and large
excursions, against closed forms.

Closed forms used (circular orbit, rate n, total inertias I_x, I_y, I_z in hub axes, docs/motion.md):

* pitch (in-plane, an exact one-axis motion): phi'' + (3/2) n^2 ((I_y - I_x)/I_z) sin 2 phi = 0; separatrix
  rate phi'_c = n sqrt(3 (I_y - I_x)/I_z); below it the peak is asin(phi'(0)/phi'_c), above it pitch reaches
  90 deg at K(m)/(k phi'_c), k = phi'(0)/phi'_c, m = 1/k^2.
* roll about the local vertical: I_x psi'' + n^2 (I_z - I_y) sin psi cos psi = 0 (one-axis up to a coupling into
  pitch of relative size 2 I_x / I_z); separatrix rate psi'_c = n sqrt((I_z - I_y)/I_x), same peak and time
  formulae.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.special import ellipk, ellipkinc

import scenarios
from comparisons.core.motion import (
    BOUNDED,
    TEST_JACOBI,
    TEST_NO_ESCAPE,
    TEST_NO_FINITE,
    TEST_NON_FINITE,
    TEST_PITCH,
    TEST_ROLL,
    TEST_SPIN_AXIS,
    TUMBLING,
    UNDETERMINED,
    classify,
    classify_angles,
    excursion_time,
    jacobi_applicability,
    separatrix,
    system_inertia,
)
from reference_model import simulate

DEG = math.pi / 180.0


def _rates(sc):
    I = system_inertia(sc)
    n = sc.orbit.kepler.mean_motion_radps
    return I, n


# --------------------------------------------------------------------------- the pure function
def test_a_history_without_finite_samples_is_undetermined_never_bounded():
    """All-NaN angles (a model that blew up, a file of NaNs) are no bounded libration: undetermined, no tumbling,
    no large excursion. A bounded history whose last samples turn NaN is undetermined too (the run past the NaN
    shows nothing); one that tumbled before its NaN samples stays tumbling, with the time the NaN start."""
    t = np.arange(0.0, 1000.0, 1.0)
    w = 2 * math.pi / 400.0
    zero = np.zeros_like(t)
    nan = np.full_like(t, np.nan)
    m = classify_angles(t, nan, nan, nan)
    assert m.kind == UNDETERMINED and m.test == TEST_NO_FINITE and not m.tumbling and not m.large_excursion
    assert m.evidence["finite_samples"] == 0
    lib = 30 * DEG * np.sin(w * t)
    lib[900:] = np.nan
    m = classify_angles(t, lib, zero, zero)
    assert m.kind == UNDETERMINED and m.test == TEST_NON_FINITE and m.evidence["non_finite_from_s"] == 900.0
    roll = np.pi - np.mod(np.pi - w * t, 2 * np.pi)  # circulating: out of the well at 101 s
    roll[900:] = np.nan
    m = classify_angles(t, roll, zero, zero)
    assert m.kind == TUMBLING and m.test == TEST_ROLL and m.tumbling_time_s == t[np.argmax(w * t > np.pi / 2)]
    assert m.evidence["non_finite_from_s"] == 900.0


def test_analytic_histories_are_classified_by_the_angle_tests():
    """Histories in closed form, no model: a 75 deg roll libration is bounded and a large excursion at the first
    sample past 60 deg; a circulating roll tumbles at the first sample past 90 deg; a uniformly spinning pitch is
    a spin (bounded) when declared spinning and a pitch tumble (first sample past 90 deg) when not. Times are
    output-grid times, so they are exact sample times."""
    t = np.arange(0.0, 1000.0, 1.0)
    w = 2 * math.pi / 400.0
    zero = np.zeros_like(t)
    lib = classify_angles(t, 75 * DEG * np.sin(w * t), zero, zero)
    assert lib.kind == BOUNDED and lib.test == TEST_NO_ESCAPE and not lib.tumbling
    assert lib.large_excursion and lib.large_excursion_time_s == t[np.argmax(75 * np.sin(w * t) > 60)]
    roll = np.pi - np.mod(np.pi - w * t, 2 * np.pi)  # circulating, wrapped as in trajectories
    tum = classify_angles(t, roll, zero, zero, large_excursion_deg=45.0)
    assert tum.kind == TUMBLING and tum.test == TEST_ROLL
    assert tum.tumbling_time_s == t[np.argmax(w * t > np.pi / 2)] and tum.large_excursion_time_s == 51.0
    pitch = 0.1 * t
    spin = classify_angles(t, 0.01 * np.sin(t), zero, pitch, spinning=True)
    assert spin.kind == BOUNDED and spin.spinning and spin.evidence["max_normal_tilt_deg"] < 0.6
    gg = classify_angles(t, zero, zero, pitch)
    assert gg.kind == TUMBLING and gg.test == TEST_PITCH and gg.tumbling_time_s == t[np.argmax(pitch > np.pi / 2)]
    assert excursion_time(t, {"pitch_rad": pitch}, 170.0) == t[np.argmax(pitch > 170 * DEG)]
    assert excursion_time(t, {"roll_rad": zero}) == math.inf
    assert json.loads(json.dumps(tum.as_dict()))["tumbling_time_s"] == tum.tumbling_time_s  # evidence is plain


def test_separatrix_of_the_paper_configuration():
    """Lips & Modi's gravity-gradient satellite (I_x < I_y < I_z): the well's lowest saddle is roll 90 deg,
    U_sep - U_eq = n^2 (I_z - I_y)/2, far below the pitch saddle 3/2 n^2 (I_y - I_x); in the orbit plane only the
    pitch saddle counts. Exact arithmetic (rel 1e-12). (The literal readings' hub, LITERAL below.)"""
    sc = scenarios.load("gg_roll_impulse_fixed_rigid", LITERAL)
    I, n = _rates(sc)
    Ix, Iy, Iz = np.diag(I)
    s = separatrix(I, n)
    assert s["minimum"] and s["saddle"].startswith("roll 90")
    assert s["U_sep_J"] - s["U_eq_J"] == pytest.approx(0.5 * n * n * (Iz - Iy), rel=1e-12)
    p = separatrix(I, n, planar=True)
    assert p["saddle"].startswith("pitch 90")
    assert p["U_sep_J"] - p["U_eq_J"] == pytest.approx(1.5 * n * n * (Iy - Ix), rel=1e-12)
    # hub x along the largest inertia: the zero attitude is no energy minimum, the Jacobi test cannot apply
    assert not separatrix(np.diag([Iz, Iy, Ix]), n)["minimum"]


def test_jacobi_applicability_names_the_reason():
    """The Jacobi integral is conserved only for rigid booms of fixed length in a circular orbit with gravity."""
    assert jacobi_applicability(scenarios.load("gg_roll_impulse_fixed_rigid")) == ""
    assert "flexible" in jacobi_applicability(scenarios.load("gg_roll_impulse_fixed_flexible"))
    assert "deploying" in jacobi_applicability(scenarios.load("gg_roll_impulse_deploying_rigid"))
    assert "eccentric" in jacobi_applicability(scenarios.load("analytic_pitch_eccentric"))


# --------------------------------------------------------------------------- the reference model, closed forms
#: the literal readings of Lips & Modi (roll about the local vertical, the hub's I22 = 18 along track), which the
#: closed forms below are written for; the library's readings differ (docs/paper-reproduction.md)
LITERAL = ['attitude.convention="roll_x0_yaw_y_pitch_z"', "hub.inertia_kgm2=[1535.0, 18.0, 1535.0]"]
#: a flat hub (I_z = I_x + I_y of the hub) with small I_x: the roll about the local vertical is one-axis up to a
#: pitch coupling 2 I_x/I_z = 0.2 %, and I_z - I_y = I_x for the whole spacecraft, so psi'_c = theta' exactly
FLAT_ROLL = [*LITERAL, "hub.inertia_kgm2=[18.0, 18.0, 36.0]", "output.duration_orbits=1.0", "output.step_s=20.0"]


@pytest.mark.parametrize("factor", [0.98, 1.02])
def test_rigid_roll_libration_below_and_above_its_separatrix(factor):
    """Roll about the local vertical with psi'(0) 2 % below / above the closed-form separatrix rate
    psi'_c = n sqrt((I_z - I_y)/I_x): below, the Jacobi integral (0.96 of the separatrix, exact: (0.98)^2) proves
    it bounded and the peak roll is asin(0.98) = 78.5 deg (within 0.3 deg: the 0.2 % pitch coupling); above, roll
    passes 90 deg at the one-axis time K(1/k^2)/(k psi'_c) (within 1 % plus a 20 s output step: the coupling)."""
    probe = scenarios.load("gg_roll_impulse_fixed_rigid", FLAT_ROLL)
    I, n = _rates(probe)
    critical = n * math.sqrt((I[2, 2] - I[1, 1]) / I[0, 0])
    sc = scenarios.load("gg_roll_impulse_fixed_rigid", [*FLAT_ROLL, f"initial.roll_rate_radps={factor * critical}"])
    m = classify(simulate(sc), sc)
    assert m.evidence["energy_over_separatrix"] == pytest.approx(factor**2, rel=1e-9)
    assert m.evidence["separatrix_saddle"].startswith("roll 90")
    if factor < 1:
        assert m.kind == BOUNDED and m.test == TEST_JACOBI
        assert m.evidence["max_roll_deg"] == pytest.approx(math.degrees(math.asin(factor)), abs=0.3)
        assert m.large_excursion  # 78.5 deg: a bounded libration that is a large excursion
    else:
        t90 = ellipk(1 / factor**2) / (factor * critical)
        assert m.kind == TUMBLING and m.test == TEST_ROLL
        assert abs(m.tumbling_time_s - t90) <= 0.01 * t90 + 20.0
        assert m.evidence["escape_roll_deg"] == pytest.approx(90.0, abs=2.0)


@pytest.mark.parametrize("factor", [0.98, 1.02])
def test_rigid_pitch_libration_below_and_above_its_separatrix(factor):
    """Planar pitch with phi'(0) 2 % below / above phi'_c = n sqrt(3 (I_y - I_x)/I_z) (the pendulum separatrix):
    below, the planar Jacobi test (pitch saddle) proves it bounded, peak asin(0.98) = 78.52 deg (0.01 deg: the
    motion is exactly one-axis); above, pitch passes 90 deg at K(1/k^2)/(k phi'_c) within one 20 s output step
    plus 0.2 % (integration tolerance)."""
    probe = scenarios.load("analytic_pitch_libration")
    I, n = _rates(probe)
    critical = n * math.sqrt(3 * (I[1, 1] - I[0, 0]) / I[2, 2])
    sc = scenarios.load("analytic_pitch_libration", ["initial.pitch_deg=0.0", "output.duration_orbits=1.0",
                                                     f"initial.pitch_rate_radps={factor * critical}"])  # fmt: skip
    m = classify(simulate(sc), sc)
    assert not m.spinning and not m.large_excursion  # roll and yaw stay zero
    if factor < 1:
        assert m.kind == BOUNDED and m.test == TEST_JACOBI and m.evidence["planar"]
        assert m.evidence["energy_over_separatrix"] == pytest.approx(factor**2, rel=1e-9)
        assert m.evidence["max_pitch_deg"] == pytest.approx(math.degrees(math.asin(factor)), abs=0.01)
    else:
        t90 = ellipk(1 / factor**2) / (factor * critical)
        assert m.kind == TUMBLING and m.test == TEST_PITCH
        assert abs(m.tumbling_time_s - t90) <= 0.002 * t90 + 20.0


SPIN = ["initial.roll_deg=0.0", "initial.yaw_deg=0.0", "initial.pitch_rate_radps=0.1", "initial.roll_rate_radps=0.001",
        "output.duration_s=600.0", "output.step_s=1.0"]  # fmt: skip


def test_spin_about_the_intermediate_axis_tumbles():
    """A rigid spacecraft spinning at 0.1 rad/s about hub z, its intermediate axis (I_x = 600 < I_z = 9500 <
    I_y = 10000 kg m^2), with a 1 % transverse rate. Certain to tumble: with gravity-gradient torques ~1e-5 of the
    gyroscopic ones the motion is Euler's torque-free one, H^2 < 2 T I_z, so the polhode circles the minimum axis
    and omega_z must change sign: hub z turns past 90 deg from H (0.03 deg from the orbit normal). The flip comes
    once the transverse rate, growing at sigma = w sqrt((I_y - I_z)(I_z - I_x)/(I_x I_y)), reaches the spin:
    about ln(100)/sigma = 53 s (the test allows 0.5-2x). The same spin about the maximum axis (I_y and I_z
    swapped) stays within the closed-form nutation cone: sin(theta) <= sqrt(D I_y/(I_z - I_y))/H with
    D = (I_z - I_x)/I_x h_x^2, plus H's 0.034 deg tilt and 0.1 deg for the gravity-gradient torque."""
    sc = scenarios.load("analytic_roll_yaw_libration", ["hub.inertia_kgm2=[600.0, 1000.0, 500.0]", *SPIN])
    I, _ = _rates(sc)
    Ix, Iy, Iz = np.diag(I)
    assert Ix < Iz < Iy
    m = classify(simulate(sc), sc)
    sigma = 0.1 * math.sqrt((Iy - Iz) * (Iz - Ix) / (Ix * Iy))
    assert m.spinning and m.kind == TUMBLING and m.test == TEST_SPIN_AXIS
    assert 0.5 * math.log(100) / sigma <= m.tumbling_time_s <= 2 * math.log(100) / sigma
    stable = scenarios.load("analytic_roll_yaw_libration", ["hub.inertia_kgm2=[600.0, 500.0, 1000.0]", *SPIN])
    I, n = _rates(stable)
    Ix, Iy, Iz = np.diag(I)
    hx, H = Ix * 0.001, Iz * (0.1 + n)
    cone = math.degrees(math.asin(math.sqrt((Iz - Ix) / Ix * hx**2 * Iy / (Iz - Iy)) / H))
    s = classify(simulate(stable), stable)
    assert s.spinning and s.kind == BOUNDED and not s.large_excursion
    assert s.evidence["max_normal_tilt_deg"] <= cone + math.degrees(hx / H) + 0.1


def test_fig4_two_orbits_is_a_bounded_large_excursion():
    """Lips & Modi's Fig. 4 (rigid twin of gg_roll_impulse_fixed_flexible, psi'(0) = theta') for two orbits: roll
    peaks near 75 deg and swings back, so it is a bounded libration and a large excursion. Its Jacobi integral is
    1.2 % above the roll separatrix (escape is energetically possible, the angle test decides: no escape). The
    60 deg time is the trajectory's first sample past 60 deg, 0.215 orbit, within 5 % of the one-axis estimate
    F(60 deg | m)/psi'(0), m = (I_z - I_y)/I_x (the pitch coupling 2 I_x/I_z = 0.18 it neglects shifts it 3 %)."""
    sc = scenarios.load("gg_roll_impulse_fixed_rigid", [*LITERAL, "output.duration_orbits=2.0"])
    df = simulate(sc)
    m = classify(df, sc)
    assert m.kind == BOUNDED and m.test == TEST_NO_ESCAPE and not m.tumbling
    assert 70.0 < m.evidence["max_roll_deg"] < 80.0 and m.evidence["jacobi_applies"]
    assert 1.0 < m.evidence["energy_over_separatrix"] < 1.02 and m.evidence["jacobi_drift_over_depth"] < 1e-4
    over = np.abs(df.roll_rad.to_numpy()) > math.radians(60)
    assert m.large_excursion and m.large_excursion_time_s == df.t_s.to_numpy()[np.argmax(over)]
    assert m.large_excursion_time_s / sc.orbit.kepler.period_s == pytest.approx(0.215, abs=0.005)
    I, n = _rates(sc)
    estimate = ellipkinc(math.pi / 3, (I[2, 2] - I[1, 1]) / I[0, 0]) / n
    assert m.large_excursion_time_s == pytest.approx(estimate, rel=0.05)


def test_booms_below_the_critical_length_leave_no_well():
    """Lips & Modi's hub with rigid booms deployed to 25 m: the booms' 2 rho L^3/3 stays below the hub's
    I_x - I_y = 1517 kg m^2 (critical length (3 (I_x - I_y) / (2 rho))^(1/3) = 46.2 m), so I_y < I_x and the zero
    attitude is a pitch maximum, not a well: the hub falls over in pitch within the orbit (reported as tumbling,
    with evidence['nominal_minimum'] False). The same deployment to 50 m keeps its well and its libration."""
    hub = scenarios.load("gg_roll_impulse_deploying_rigid", LITERAL).hub.inertia
    rho = scenarios.load("gg_roll_impulse_deploying_rigid", LITERAL).booms[0].density_kgpm
    critical = (3 * (hub[0, 0] - hub[1, 1]) / (2 * rho)) ** (1 / 3)
    assert critical == pytest.approx(46.2, abs=0.1)
    common = [*LITERAL, "initial.roll_rate_thetadot=0.5", "output.duration_orbits=1.0", "output.step_s=20.0"]
    short = scenarios.load("gg_roll_impulse_deploying_rigid", [*common, "booms.*.length_final_m=25.0"])
    m = classify(simulate(short), short)
    assert m.kind == TUMBLING and m.test == TEST_PITCH and not m.evidence["nominal_minimum"]
    long = scenarios.load("gg_roll_impulse_deploying_rigid", [*common, "booms.*.length_final_m=50.0"])
    m = classify(simulate(long), long)
    assert m.kind == BOUNDED and m.evidence["nominal_minimum"]


def test_system_inertia_of_tapered_stepped_booms_with_tip_bodies_against_a_point_cloud():
    """``system_inertia`` (exact material moments, docs/conventions.md "Material coordinate") against a brute-force
    sum over 20 000 material points per piece of each boom's deployed material (midpoint rule between the
    stations, each point's density from ``property_at``; exact for the mass of a linear density) plus the
    stowed point masses at O_i and the tip bodies (point mass at the material tip plus its principal moments in
    boom axes). Booms (all with tip bodies): a taper, a step at sigma = 7 m that is deployed at t, an offset boom,
    a skewed boom. The midpoint rule's error in the moments is O(h^2) ~ (L / 2e4)^2 / 24 relative, 1e-9 here, so
    rtol 1e-8."""
    sc = scenarios.load(
        "spin_deploy_flexible_tip_masses",
        ["booms.1.taper.density_tip_kgpm=0.4", "booms.1.taper.density_root_kgpm=0.1",
         "booms.3.distribution.material_coordinate_m=[0.0, 7.0, 7.0, 35.0]",
         "booms.3.distribution.density_kgpm=[0.3, 0.3, 0.05, 0.2]",
         "booms.2.attach_m=[0.5, 0.2, -0.1]", "booms.4.direction=[0.2, -1.0, 0.3]"],
    )  # fmt: skip
    t = float(np.mean([b.profile.t_s[-1] for b in sc.booms])) * 0.4
    eye = np.eye(3)
    mass, first, J = sc.hub.mass_kg, np.zeros(3), sc.hub.inertia.copy()
    n = 20_000
    for b in sc.booms:
        a, d, L = np.array(b.attach_m), np.array(b.direction), float(b.length_m_at(t))
        edges = sorted({0.0, L, *(x for x in (b.distribution.sigma_m if b.distribution else ()) if x < L)})
        sig = np.concatenate([lo + (np.arange(n) + 0.5) * (hi - lo) / n for lo, hi in zip(edges, edges[1:])])
        m = np.concatenate([b.property_at(lo + (np.arange(n) + 0.5) * (hi - lo) / n, "density_kgpm") * (hi - lo) / n
                            for lo, hi in zip(edges, edges[1:])])  # fmt: skip
        s = L - sig
        r = a + s[:, None] * d
        pts = [(m, r), (np.array([b.material_mass_kg(L, b.length_final_m)]), a[None, :])]
        pts.append((np.array([b.tip_mass_kg]), (a + L * d)[None, :]))
        for mm, rr in pts:
            mass += mm.sum()
            first += mm @ rr
            J += np.einsum("k,kij->ij", mm, np.einsum("ki,ki->k", rr, rr)[:, None, None] * eye
                           - np.einsum("ki,kj->kij", rr, rr))  # fmt: skip
        C = b.axes_B.T
        J += C @ np.diag(b.tip_inertia_kgm2) @ C.T
    c = first / mass
    expected = J - mass * (c @ c * eye - np.outer(c, c))
    assert mass == pytest.approx(sc.total_mass_kg, rel=1e-12)
    np.testing.assert_allclose(system_inertia(sc, t), expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())
