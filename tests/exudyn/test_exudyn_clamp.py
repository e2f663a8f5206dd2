"""Clamp of the Exudyn model: static tip load and clamped-free frequencies on a rotated, fixed hub."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("exudyn")

from oracles.exudyn_held_hub import held_hub_system  # noqa: E402

import scenarios  # noqa: E402

pytestmark = pytest.mark.exudyn

RHO, EI, L = 0.023024, 7.85, 10.0


def _fixed_hub_system(elements: int):
    """analytic_cantilever_modes with a rotated hub (roll 20, yaw 30, pitch 40 deg), hub fixed to ground."""
    sc = scenarios.load(
        "analytic_cantilever_modes",
        overrides=[
            "initial.roll_deg=20.0",
            "initial.yaw_deg=30.0",
            "initial.pitch_deg=40.0",
            "booms.*.tip_v_initial_fraction=0.0",
            "booms.*.tip_w_initial_fraction=0.0",
            f"exudyn.elements_per_boom={elements}",
        ],
    )
    state, system = held_hub_system(sc)
    return sc, state, system


def test_static_tip_load_matches_cantilever_formula():
    """Static tip force normal to the boom on a rotated hub: tip deflection F L^3 / (3 EI).

    Validates that position and slope are clamped to the hub in a general orientation. Cubic Hermite elements are
    exact for a tip load, so only geometric nonlinearity (delta / L = 1e-3 -> relative ~1e-6) and axial strain
    remain: tolerance 1e-4 relative. A pinned (slope-free) root would give a rigid-body rotation instead.
    """
    import exudyn as exu
    import exudyn.itemInterface as ii

    sc, state, system = _fixed_hub_system(elements=4)
    mbs = system.mbs
    b = sc.booms[0]
    axes_N = state.hub.C_NB @ b.axes_B.T  # columns e_x, e_y, e_z in inertial components
    delta = 1e-3 * L
    F = 3 * EI * delta / L**3
    tip = system.boom_nodes[0][-1]
    mT = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=tip))
    mbs.AddLoad(ii.LoadForceVector(markerNumber=mT, loadVector=list(F * axes_N[:, 1])))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.staticSolver.newton.relativeTolerance = 1e-10
    s.staticSolver.newton.absoluteTolerance = 1e-9  # residual floor ~3e-15 EA
    s.linearSolver.solverType = exu.LinearSolverType.EXUdense
    mbs.SolveStatic(s)
    r_tip = np.array(mbs.GetNodeOutput(tip, exu.OutputVariableType.Position))
    rel = axes_N.T @ (r_tip - (state.hub.r_BN_N + state.hub.C_NB @ np.array(b.attach_m)))
    assert rel[1] == pytest.approx(delta, rel=1e-4)
    assert abs(rel[2]) < 1e-9 * L


def test_clamped_frequencies_beta_l():
    """First two clamped-free bending frequencies, omega_n = (beta_n L)^2 sqrt(EI / rho) / L^2, beta L = 1.8751, 4.6941.

    Eigenvalues of the constrained system (Exudyn's null-space projection of the constraint Jacobian) with 8 cubic
    elements: the Hermite discretisation error is below 1e-4 for mode 1 and ~1e-4 for mode 2; tolerances 1e-4 and
    5e-4 relative. Each frequency appears twice (bending in y_i and z_i).
    """
    _, _, system = _fixed_hub_system(elements=8)
    omega2, _ = system.mbs.ComputeODE2Eigenvalues(useAbsoluteValues=True)
    omega = np.sqrt(np.sort(np.abs(np.asarray(omega2))))
    omega = omega[omega > 1e-3]  # drop the null modes of the projection (if any)
    c = np.sqrt(EI / RHO) / L**2
    assert omega[0] == pytest.approx(1.8751040687**2 * c, rel=1e-4)
    assert omega[1] == pytest.approx(1.8751040687**2 * c, rel=1e-4)
    assert omega[2] == pytest.approx(4.6940911330**2 * c, rel=5e-4)
    assert omega[3] == pytest.approx(4.6940911330**2 * c, rel=5e-4)
