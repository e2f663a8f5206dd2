"""What happens between two solver segments: element splits and deployment-rate jumps, with their momentum
bookkeeping (docs/exudyn-model.md, "Exact split", "Rate jumps", "What the momentum projection hides")."""

from __future__ import annotations

import numpy as np

from exudyn_model.drive import restore_linear_momentum
from exudyn_model.hub import Deployment, deployment_at, hub_mass_properties
from exudyn_model.mesh import needs_split
from exudyn_model.momentum import hub_takes_momentum, momentum, restore_momentum
from exudyn_model.system import ModelState
from scenarios.schema import Scenario


def split_and_change_rates(
    scenario: Scenario,
    state: ModelState,
    t: float,
    rates: tuple[float, ...],
    events: list[dict[str, float]],
    momentum_projection: bool,
) -> tuple[float, ...]:
    """Split root elements that reached their split length, then apply deployment-rate jumps at t.

    A split gives the new node the material velocity (``BoomMesh.split_root``), a rate jump dU the inextensible
    boom's impulsive velocity change (``BoomMesh.change_deployment_rate``). The momentum and angular momentum the new
    state differs by are appended to ``events`` (|dP| in N s; |dH| / |H|), and with ``momentum_projection`` (the
    option, default on) returned to the whole model (``restore_momentum``), so that they are kept exactly. Returns
    the rates the state moves with from t on (``rates``: those it moved with before).
    """
    meshes = state.meshes
    now = deployment_at(scenario, t)
    splitting = any(needs_split(m, t) for m in meshes)
    jumps = [u1 - u0 for u0, u1 in zip(rates, now.rates_mps, strict=True)]
    if not splitting and not any(jumps):
        return rates
    before = Deployment(now.lengths_m, rates)
    mp_t = hub_mass_properties(scenario, before)
    _, _, P_before, H_before = momentum(scenario, state, mp_t, before)
    splits = 0
    for m in meshes:
        while needs_split(m, t):
            m.split_root(rates[m.index])
            splits += 1
        if jumps[m.index]:
            m.change_deployment_rate(jumps[m.index])
    _, _, P_after, H_after = momentum(scenario, state, mp_t, now)
    h_scale = float(np.linalg.norm(H_before))
    events.append(
        {
            "t_s": float(t),
            "splits": float(splits),
            "rate_jump": float(any(jumps)),
            "dP_Ns": float(np.linalg.norm(P_after - P_before)),
            "dH_rel": float(np.linalg.norm(H_after - H_before) / h_scale) if h_scale > 0.0 else 0.0,
        }
    )
    if scenario.hub_drive is None and any(jumps):
        # a rate jump is the mechanism's impulse, reacting on the hub at O_i (not on the whole model): the hub, with
        # the booms' root nodes and their axial motion, takes what the booms' jump changed (hub_takes_momentum);
        # this is the physics (the reference model's M du = f_U dU), not a projection
        hub_takes_momentum(scenario, state, mp_t, now, P_before, H_before)
    elif momentum_projection:
        if scenario.hub_drive is None:
            restore_momentum(scenario, state, mp_t, now, P_before, H_before)
        else:  # the drive takes the angular reaction: restore P only (exudyn_model/drive.py)
            restore_linear_momentum(scenario, state, mp_t, now, P_before)
    return now.rates_mps
