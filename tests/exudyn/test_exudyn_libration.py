"""Rigid limit in a circular orbit: small pitch libration at omega_p^2 = 3 n^2 (I_y - I_x) / I_z (total inertias)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("exudyn")

import scenarios  # noqa: E402
from exudyn_model import simulate  # noqa: E402

pytestmark = pytest.mark.exudyn


def _period_from_zero_crossings(t: np.ndarray, x: np.ndarray) -> float:
    idx = np.nonzero(x[:-1] * x[1:] < 0)[0]
    z = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    assert len(z) >= 2, "need at least two zero crossings"
    return 2.0 * float(np.mean(np.diff(z)))


def _closed_form_period(sc: scenarios.Scenario) -> float:
    n = sc.orbit.kepler.mean_motion_radps
    J = sc.hub.inertia.copy()
    for b in sc.booms:  # booms along +-x from the hub CM: rho L^3 / 3 about y and z
        m2 = b.density_kgpm * b.length_start_m**3 / 3
        J += m2 * (np.eye(3) - np.outer(b.direction, b.direction))
    wp = n * np.sqrt(3.0 * (J[1, 1] - J[0, 0]) / J[2, 2])
    return 2.0 * np.pi / wp


@pytest.mark.parametrize(
    "case, overrides",
    [
        ("rigid booms (part of the hub body)", ["output.duration_orbits=2.0"]),
        (
            "stiff ANCF booms (EI = 1e4 N m^2, 4 elements)",
            [
                "output.duration_orbits=1.0",
                "booms.*.rigid=false",
                "booms.*.bending_stiffness_Nm2=1.0e4",
                "exudyn.elements_per_boom=4",
                "exudyn.step_s=4.0",
            ],
        ),
    ],
)
def test_pitch_libration_frequency(case, overrides):
    """Pitch period of analytic_pitch_libration (1 deg, circular orbit) vs the linear rigid-body formula.

    Error budget: amplitude (finite 1 deg: the sin(2 phi) restoring term lowers the frequency by A^2 / 4 = 8e-5),
    generalized-alpha period error (omega h)^2 / 12 < 1e-6, zero-crossing interpolation on the 20 s grid < 1e-5,
    quasi-static boom bending (first boom frequency 0.23 rad/s vs 7e-4 rad/s) ~1e-5. Tolerance 5e-4 relative;
    a lagging (start-of-step) tidal load would shift it by ~n h = 1e-3, an error in the inertias by more.
    """
    sc = scenarios.load("analytic_pitch_libration", overrides=overrides)
    df = simulate(sc)
    T = _period_from_zero_crossings(df.t_s.to_numpy(), df.pitch_rad.to_numpy())
    assert T == pytest.approx(_closed_form_period(sc), rel=5e-4), case
    # planar motion: roll and yaw stay zero, amplitude is kept (no secular growth)
    assert np.abs(df[["roll_rad", "yaw_rad"]].to_numpy()).max() < 1e-9
    assert np.abs(df.pitch_rad).max() == pytest.approx(np.radians(1.0), rel=2e-2)
