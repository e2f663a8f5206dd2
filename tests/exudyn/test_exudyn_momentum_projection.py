"""The Exudyn deployment without its momentum projection (``exudyn.momentum_projection = false``, issue 13 item 7).

With the projection on (the default), every element split and deployment-rate jump is followed by the rigid
velocity change that restores the system's momentum P and angular momentum H, so conservation across those events
is imposed. These tests switch it off, so that conservation is measured, and keep one conservation test and one
cross-model test that run without it. The per-event jumps are recorded either way (``momentum_events``)."""

from __future__ import annotations

import numpy as np
import pytest

import scenarios

pytestmark = pytest.mark.exudyn

OFF = "exudyn.momentum_projection=false"


@pytest.fixture(scope="module")
def spin_no_projection():
    from exudyn_model import simulate

    sc = scenarios.load(
        "spin_deploy_flexible", ["orbit.gravity=false", "output.duration_s=150.0", "output.step_s=2.0", OFF]
    )
    return simulate(sc)


def test_angular_momentum_conserved_without_the_projection(spin_no_projection):
    """Gravity off, the spinning four-boom deployment over 150 s (splits, and the stop of booms 2 and 4 at 50 s):
    without the projection H is conserved to 5e-5 of |H| (measured 8.6e-6 over 300 s; the projected run's gate on
    the same case is 1.3e-5 over 300 s, tests/exudyn/test_exudyn_deployment.py), and each recorded event changes H by
    less
    than 1e-5 of |H| (measured at most 1.9e-6, at the 50 s stop; a split measured 0 to round-off): the projection
    hides no more than that per event."""
    df = spin_no_projection
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    drift = np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])
    assert drift < 5e-5, drift
    events = df.attrs["model_settings"]["momentum_events"]
    assert df.attrs["model_settings"]["momentum_projection"] is False
    assert sum(e["splits"] for e in events) > 0 and any(e["rate_jump"] for e in events)
    assert max(e["dH_rel"] for e in events) < 1e-5


def test_both_models_agree_without_the_projection():
    """The spinning deployment with gravity over 300 s, Exudyn without the projection against the reference model:
    the boom-1 tip peak within 3 % and the spin-rate history (0.1 rad/s de-spun to 0.003 rad/s) within 2e-3 of its
    peak (measured about 5e-4; the projected run in the quick suite: tip history within 0.05 of its peak over 400 s,
    the peaks to about 1 %)."""
    from exudyn_model import simulate as exudyn_simulate
    from reference_model import simulate as reference_simulate

    base = ["output.duration_s=300.0", "output.step_s=2.0"]
    ref = reference_simulate(scenarios.load("spin_deploy_flexible", base))
    exu = exudyn_simulate(scenarios.load("spin_deploy_flexible", [*base, OFF]))
    tip_ref, tip_exu = np.abs(ref.boom1_tip_v_m).max(), np.abs(exu.boom1_tip_v_m).max()
    assert abs(tip_exu - tip_ref) / tip_ref < 0.03, (tip_ref, tip_exu)
    w_ref, w_exu = ref.omega_z_radps.to_numpy(), exu.omega_z_radps.to_numpy()
    spin = np.max(np.abs(w_exu - w_ref)) / np.max(np.abs(w_ref))
    assert spin < 2e-3, spin
