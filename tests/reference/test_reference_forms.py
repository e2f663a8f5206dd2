"""Reference model: convergence (modes, tolerances), simple forms against the full one, rotating-beam stiffening."""

from __future__ import annotations

import numpy as np
import pytest

import scenarios
from reference_model import simulate


def fitted_slope(x, y) -> float:
    """Least-squares slope of log(y) against log(x)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


#: the hub's I22 = 18 along track (the paper's literal reading): its pitch libration bends the booms ~250 times more
#: than the library's boom-axis hub, so the boom's convergence is measured well above the integration tolerance
LITERAL_HUB = "hub.inertia_kgm2=[1535.0, 18.0, 1535.0]"


def test_modal_convergence_gravity_gradient_boom():
    """Flexible 100 m booms under a pitch libration (LITERAL_HUB): pitch converges with the number of assumed modes
    per direction at a high algebraic rate (the quasi-static load's modal participation falls like beta_k^-4).
    Reference: 5 modes. Asserted: monotone decrease and a fitted slope below -3 over n = 1..4 (seen: about -5)."""
    runs = {}
    for n in (1, 2, 3, 4, 5):
        sc = scenarios.load(
            "gg_pitch_impulse_fixed_flexible",
            [LITERAL_HUB, f"reference.modes_per_direction={n}", "output.duration_orbits=0.3"],
        )
        runs[n] = simulate(sc)
    ref = runs[5]
    errors = [np.abs(runs[n].pitch_rad - ref.pitch_rad).max() for n in (1, 2, 3, 4)]
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert fitted_slope([1, 2, 3, 4], errors) < -3.0
    assert errors[1] < 1e-5 * ref.pitch_rad.abs().max() * 10, (
        "2 modes (the paper's choice) are within 1e-4 of converged"
    )


def test_tolerance_convergence_deploying_case():
    """The deploying gravity-gradient case converges as the integration tolerances tighten: the distance of pitch and
    tip histories to a run at rtol 1e-11 falls monotonically with a fitted order above 0.5 in rtol (LSODA's global
    error is not strictly proportional to its local tolerance; seen: 0.65), reaching 1e-6 at rtol 1e-9."""

    def run(rtol: float):
        atol = rtol * 10
        return simulate(
            scenarios.load(
                "gg_pitch_impulse_deploying_flexible",
                [
                    f"reference.rtol={rtol}",
                    f"reference.atol_deflection_m={atol}",
                    f"reference.atol_deflection_rate_mps={atol}",
                    f"reference.atol_attitude={rtol * 1e-2}",
                    "output.duration_orbits=0.25",
                ],
            )  # fmt: skip
        )

    ref = run(1e-11)
    errs = []
    tolerances = (1e-5, 1e-7, 1e-9)
    for rtol in tolerances:
        df = run(rtol)
        errs.append(np.abs(df.pitch_rad - ref.pitch_rad).max() + np.abs(df.boom1_tip_v_m - ref.boom1_tip_v_m).max())
    assert errs[0] > errs[1] > errs[2], errs
    assert fitted_slope(tolerances, errs) > 0.5, errs
    assert errs[2] < 1e-6


def test_flexible_tends_to_rigid_as_stiffness_grows():
    """PyBaMM-style check of a simple model against the full one: flexible booms of growing EI approach the rigid
    booms' pitch response; the quasi-static deflection, hence the difference, scales like 1/EI (fitted slope
    -1 +- 0.15). LITERAL_HUB: a deflection well above the integration tolerance."""
    rigid = simulate(scenarios.load("gg_pitch_impulse_fixed_rigid", [LITERAL_HUB, "output.duration_orbits=0.5"]))
    diffs = []
    stiffness = (1e2, 1e3, 1e4)
    for EI in stiffness:
        flex = simulate(
            scenarios.load(
                "gg_pitch_impulse_fixed_flexible",
                [LITERAL_HUB, f"booms.*.bending_stiffness_Nm2={EI}", "output.duration_orbits=0.5"],
            )
        )
        diffs.append(np.abs(flex.pitch_rad - rigid.pitch_rad).max())
    assert fitted_slope(stiffness, diffs) == pytest.approx(-1.0, abs=0.15)


def test_foreshortening_is_second_order_without_axial_load():
    """Gravity off, no spin: foreshortening only adds O((tip/L)^2) axial inertia, so with a 1e-4 L tip deflection the
    tip histories with and without it agree to 1e-6 of the amplitude (phase drift ~ (tip/L)^2 w t ~ 1e-8)."""
    runs = []
    for fs in ("true", "false"):
        sc = scenarios.load(
            "analytic_cantilever_modes",
            [f"reference.foreshortening={fs}", "booms.1.tip_v_initial_fraction=1e-4",
             "booms.1.tip_w_initial_fraction=0.0", "reference.atol_deflection_m=1e-12",
             "reference.atol_deflection_rate_mps=1e-12"],
        )  # fmt: skip
        runs.append(simulate(sc).boom1_tip_v_m.to_numpy())
    amp = np.abs(runs[0]).max()
    assert np.abs(runs[0] - runs[1]).max() < 1e-6 * amp


def rayleigh_southwell_coefficient() -> float:
    """K1 of the first clamped-free eigenfunction f: int (1 - xi^2)/2 f'^2 / int f^2 (Rayleigh quotient of the
    centrifugal tension rho Omega^2 (L^2 - x^2) / 2), by 200-point Gauss quadrature."""
    from scenarios.shapes import first_mode_shape

    x, w = np.polynomial.legendre.leggauss(200)
    xi, w = 0.5 * (x + 1), 0.5 * w
    f, df = first_mode_shape(xi)
    return float(np.sum(w * (1 - xi**2) / 2 * df**2) / np.sum(w * f**2))


def spinning_boom_stiffening(direction: str, spin: float, modes: int, sinusoid_fit) -> float:
    """K = (w^2 - w_b^2) / Omega^2 measured on a boom on a huge spinning hub, gravity off."""
    other = "v" if direction == "w" else "w"
    sc = scenarios.load(
        "analytic_cantilever_modes",
        [f"initial.pitch_rate_radps={spin}", f"reference.modes_per_direction={modes}",
         f"booms.1.tip_{direction}_initial_fraction=1e-4", f"booms.1.tip_{other}_initial_fraction=0.0",
         "reference.atol_deflection_m=1e-12", "reference.atol_deflection_rate_mps=1e-12", "output.duration_s=60.0"],
    )  # fmt: skip
    df = simulate(sc)
    b = sc.booms[0]
    wb2 = 1.8751040687119611**4 * b.bending_stiffness_v_Nm2 / (b.density_kgpm * b.length_start_m**4)
    Omega = df.omega_z_radps.mean()
    measured = sinusoid_fit(df.t_s.to_numpy(), df[f"boom1_tip_{direction}_m"].to_numpy(), 1)[0]
    return (measured**2 - wb2) / Omega**2


@pytest.mark.parametrize(("direction", "offset"), [("w", 0.0), ("v", -1.0)])
def test_rotating_cantilever_one_mode_equals_rayleigh_quotient(direction, offset, sinusoid_fit):
    """One assumed mode on a hub spinning at Omega = 1 rad/s (gravity off): the centrifugal stiffening that
    foreshortening brings in must equal the Rayleigh quotient of the centrifugal tension, K = K1 out of the spin
    plane (flapping, w) and K1 - 1 in it (lead-lag, v: the transverse centripetal term softens by Omega^2), with
    K1 computed here independently. Tolerance 1e-5: fit resolution and 1e-4 L amplitude effects."""
    K = spinning_boom_stiffening(direction, 1.0, 1, sinusoid_fit)
    assert K == pytest.approx(rayleigh_southwell_coefficient() + offset, abs=1e-5)


@pytest.mark.parametrize(("direction", "southwell"), [("w", 1.1933), ("v", 0.1933)])
def test_rotating_cantilever_southwell_coefficient(direction, southwell, sinusoid_fit):
    """Four modes, slow spin (Omega = 0.1 rad/s, 0.15 of the bending frequency): the stiffening coefficient tends to
    Southwell's K1 = 1.1933 (flap) / K1 - 1 (lead-lag) of a uniform cantilever with zero hub radius (Wright, Smith,
    Thompson & Thomas, J. Appl. Mech. 49, 1982). Tolerance 2e-3: K1 is the Omega -> 0 limit; at Omega = 0.1 the
    mode-shape change lowers it by ~3e-4 (it is 0.027 lower at Omega = 1 rad/s)."""
    K = spinning_boom_stiffening(direction, 0.1, 4, sinusoid_fit)
    assert K == pytest.approx(southwell, abs=2e-3)
