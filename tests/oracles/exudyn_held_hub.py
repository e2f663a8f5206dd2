"""Test harness: the Exudyn model of a scenario at rest with its hub held to ground (position and Euler parameters
1..3 fixed; p0 follows from |p| = 1), for static and eigenvalue checks of the booms alone against closed forms
(tests/exudyn/test_exudyn_clamp.py, test_exudyn_distribution.py, tests/cross_model/test_tip_masses.py)."""

from __future__ import annotations

from typing import Any


def held_hub_system(sc: Any) -> tuple[Any, Any]:
    """(state, system) of ``sc`` at rest (the orbital rate of the initial condition is irrelevant to a held hub),
    its hub held, not yet assembled."""
    import exudyn.itemInterface as ii

    from exudyn_model.initial import initial_state
    from exudyn_model.options import options_of
    from exudyn_model.plan import ExudynPlan
    from exudyn_model.system import ExudynSystem

    plan = ExudynPlan.of(sc, options_of(sc))
    state = initial_state(sc, plan.options.elements_per_boom)
    state.hub.omega_BN_N[:] = 0.0
    state.hub.v_BN_N[:] = 0.0
    for m in state.meshes:
        m.qd[:] = 0.0
    system = ExudynSystem(sc, state, plan.EA, plan.EI, plan.options.lobatto_axial_integration)
    mbs = system.mbs
    ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=mbs.AddNode(ii.NodePointGround()), coordinate=0))
    for c in (0, 1, 2, 4, 5, 6):  # hub position and Euler parameters 1..3
        mc = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=system.nH, coordinate=c))
        mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[ground, mc]))
    return state, system
