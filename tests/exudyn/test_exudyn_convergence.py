"""Convergence of the Exudyn model with the number of elements and the time step (fitted log-log slopes)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("exudyn")

import scenarios  # noqa: E402
from exudyn_model import simulate  # noqa: E402

pytestmark = pytest.mark.exudyn


def _slope(x: list[float], err: list[float]) -> float:
    return float(np.polyfit(np.log(x), np.log(err), 1)[0])


def _tip(name: str, overrides: list[str]) -> np.ndarray:
    return simulate(scenarios.load(name, overrides=overrides))["boom1_tip_v_m"].to_numpy()


def test_element_convergence_cantilever():
    """Tip history of the 10 m cantilever (1 % first-mode deflection, 20 s) vs elements: error ~ l_e^4.

    Cubic Hermite elements converge with the fourth power of the element length in the frequency, hence in the
    phase of the tip motion; errors against 16 elements for 2, 4, 8. Measured slope 3.9-4.0; asserted 3.3-4.7.
    """
    ref = _tip("analytic_cantilever_modes", ["output.duration_s=20.0", "exudyn.elements_per_boom=16"])
    ns = [2, 4, 8]
    err = [
        np.abs(
            _tip("analytic_cantilever_modes", ["output.duration_s=20.0", f"exudyn.elements_per_boom={n}"]) - ref
        ).max()
        for n in ns
    ]
    assert 3.3 < -_slope(ns, err) < 4.7
    assert err[-1] < 1e-4 * 0.1  # 8 elements: better than 1e-4 of the 0.1 m tip amplitude


@pytest.mark.parametrize("elements", [2, 4])
def test_lobatto_axial_integration_avoids_membrane_locking(sinusoid_fit, elements: int):
    """``exudyn.lobatto_axial_integration`` (default true: the cable's axial strain by 3-point Lobatto, Exudyn's
    useReducedOrderIntegration = 2) against full Gauss integration (false, 0) on the 10 m cantilever bent to a 5 %
    first-mode tip deflection, 30 s: a coarse cubic element bent to the mode shape carries a spurious axial strain
    under full integration (membrane locking), which stiffens the first bending frequency. Measured against Euler-
    Bernoulli's beta1: 4.5e-2 (full) / 4.6e-4 (Lobatto) with 2 elements, 2.6e-3 / 2.7e-5 with 4; asserted: full
    Gauss off by more than 2e-3 and more than 30x Lobatto's error, Lobatto within 1e-3."""
    from scenarios.shapes import BETA1

    errors = {}
    for lobatto in ("true", "false"):
        sc = scenarios.load(
            "analytic_cantilever_modes",
            [
                "output.duration_s=30.0",
                "booms.*.tip_v_initial_fraction=0.05",
                f"exudyn.elements_per_boom={elements}",
                f"exudyn.lobatto_axial_integration={lobatto}",
            ],
        )
        b = sc.booms[0]
        w_eb = BETA1**2 / b.length_start_m**2 * np.sqrt(b.bending_stiffness_v_Nm2 / b.density_kgpm)
        df = simulate(sc)
        errors[lobatto] = abs(sinusoid_fit(df.t_s.to_numpy(), df.boom1_tip_v_m.to_numpy(), 1)[0] / w_eb - 1.0)
    assert errors["true"] < 1e-3, errors
    assert errors["false"] > 2e-3 and errors["false"] > 30.0 * errors["true"], errors


def test_time_step_convergence_cantilever():
    """Same cantilever, 4 elements, fixed steps 0.4, 0.2, 0.1 s vs 0.05 s: generalized-alpha is second order.

    Measured slope 2.1-2.3 (the finite reference inflates the last pair); asserted 1.8-2.8.
    """
    base = ["output.duration_s=20.0", "output.step_s=0.4", "exudyn.elements_per_boom=4"]

    def run(h: float) -> np.ndarray:
        return _tip("analytic_cantilever_modes", base + [f"exudyn.step_s={h}", f"exudyn.min_step_s={h}"])

    ref = run(0.05)
    hs = [0.4, 0.2, 0.1]
    err = [np.abs(run(h) - ref).max() for h in hs]
    assert 1.8 < _slope(hs, err) < 2.8


#: gg_tip_planar_one_boom as measured below: the literal readings' hub (I22 = 18 along track) and a 5 % physical tip
LITERAL_ONE_BOOM = [
    "hub.inertia_kgm2=[1535.0, 18.0, 1535.0]",
    "booms.1.mode1_v_initial_fraction=0.0",
    "booms.1.tip_v_initial_fraction=0.05",
]


def test_element_convergence_gravity_gradient():
    """gg_tip_planar_one_boom (5 % in-plane tip deflection of boom 1 at 100 m, LITERAL_ONE_BOOM), 1000 s, vs 32
    elements.

    Pitch and tip deflection errors for 4, 8, 16 elements fall with slope ~4 (measured 4.1 and 3.9); asserted > 3.
    8 elements (the default, called converged) are within 1.3e-5 rad of a 0.038 rad pitch (3.5e-4) and 7.7e-4 m
    of the 5 m tip deflection (1.5e-4): asserted 3e-5 rad and 2e-3 m.
    """
    runs = {}
    for n in (4, 8, 16, 32):
        sc = scenarios.load(
            "gg_tip_planar_one_boom",
            overrides=[*LITERAL_ONE_BOOM, "output.duration_s=1000.0", f"exudyn.elements_per_boom={n}"],
        )
        runs[n] = simulate(sc)
    ns = [4, 8, 16]
    e_pitch = [np.abs(runs[n].pitch_rad - runs[32].pitch_rad).max() for n in ns]
    e_tip = [np.abs(runs[n].boom1_tip_v_m - runs[32].boom1_tip_v_m).max() for n in ns]
    assert -_slope(ns, e_pitch) > 3.0
    assert -_slope(ns, e_tip) > 3.0
    assert e_pitch[1] < 3e-5
    assert e_tip[1] < 2e-3


def test_element_convergence_spinning_deployment():
    """Spinning four-boom deployment (first 150 s: booms 5 -> 20 m and 5 -> 10 m, the Coriolis-driven lag and
    its vibration): the tip histories converge with the mesh, measured against 16 elements per boom.

    This is what the sliding-material inertia of the root element and the material-rate split are for: before
    them the coarse mesh's root element (the whole boom at first) carried about half the Coriolis force, every
    split kicked the boom axially, and the distance to the reference model grew with refinement. Measured
    (normalized by the 16-element peak): boom 1 0.092 / 0.023 and boom 2 0.128 / 0.057 for 4 / 8 elements.
    Asserted: 8 elements within 4 % (boom 1) and 8 % (boom 2), and boom 1's error falls by more than 2.5x.
    """
    tips = {}
    for n in (4, 8, 16):
        sc = scenarios.load("spin_deploy_flexible", ["output.duration_s=150.0", f"exudyn.elements_per_boom={n}"])
        df = simulate(sc)
        tips[n] = df[["boom1_tip_v_m", "boom2_tip_v_m"]].to_numpy()
    scale = np.abs(tips[16]).max(axis=0)
    err = {n: np.abs(tips[n] - tips[16]).max(axis=0) / scale for n in (4, 8)}
    assert err[8][0] < 0.04 and err[8][1] < 0.08
    assert err[4][0] / err[8][0] > 2.5


def test_step_rule_convergence_spinning_deployment():
    """Spinning deployment, first 100 s (short booms: the bending-period rule sets the step): the tip histories
    converge as steps per first bending period grow, measured against 320.

    Generalized-alpha's phase error accumulates over the fast early vibration of the 5-10 m booms, and the
    vibration started then persists; that is why the default is 80 (docs/exudyn-model.md, "Step rule").
    Measured (normalized by the peak): boom 1 0.115 / 0.039 / 0.013 and boom 2 0.248 / 0.096 / 0.044 at 20 / 40 /
    80 steps per period, orders 1.6 and 1.1 from 40 to 80: below the integrator's 2, since the spin and
    minimum-step rules, not this one, set the step over part of the window. Asserted: the default within 2 %
    (boom 1) and 6 % (boom 2), and a fitted order above 0.9 for both booms.
    """
    tips = {}
    for spb in (40, 80, 320):
        sc = scenarios.load(
            "spin_deploy_flexible", ["output.duration_s=100.0", f"exudyn.steps_per_bending_period={spb}"]
        )
        tips[spb] = simulate(sc)[["boom1_tip_v_m", "boom2_tip_v_m"]].to_numpy()
    scale = np.abs(tips[320]).max(axis=0)
    err = {spb: np.abs(tips[spb] - tips[320]).max(axis=0) / scale for spb in (40, 80)}
    assert err[80][0] < 0.02 and err[80][1] < 0.06
    assert np.all(np.log(err[40] / err[80]) / np.log(2.0) > 0.9)
