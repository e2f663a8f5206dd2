"""The plan of one Basilisk run, computed from the scenario and its parsed options (no Basilisk): the hub with the
rigid booms folded in, the link chains, and the dynamics step."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from basilisk_model.attitude import initial_hub_rates
from basilisk_model.chain import LinkChain, build_chain, planar_chain_frequencies
from basilisk_model.options import BasiliskOptions
from scenarios.schema import Scenario


@dataclass
class HubProperties:
    """Hub plus rigid booms (and stowed material) as one rigid body, about point B = the hub CM O_0."""

    mass_kg: float
    r_BcB_B: NDArray[np.float64]
    I_Bc_B: NDArray[np.float64]


def rigid_hub(scenario: Scenario) -> HubProperties:
    """Fold the rigid booms into the hub: uniform rods from O_i along x_i (zero axial inertia)."""
    m = scenario.hub.mass_kg
    first = np.zeros(3)
    I_B = scenario.hub.inertia.copy()  # about O_0
    for b in scenario.booms:
        if not b.rigid:
            continue
        L = float(b.length_start_m)
        mb = b.density_kgpm * L
        e = np.asarray(b.direction, dtype=float)
        c = np.asarray(b.attach_m, dtype=float) + 0.5 * L * e
        I_B += mb * L * L / 12.0 * (np.eye(3) - np.outer(e, e)) + mb * ((c @ c) * np.eye(3) - np.outer(c, c))
        m += mb
        first += mb * c
    r = first / m
    I_Bc = I_B - m * ((r @ r) * np.eye(3) - np.outer(r, r))
    return HubProperties(m, r, I_Bc)


@dataclass
class Plan:
    """Everything the Basilisk build needs, computed from the scenario and the options (no Basilisk)."""

    scenario: Scenario
    options: BasiliskOptions
    hub: HubProperties
    chains: list[LinkChain]
    step_ns: int
    substeps: int
    omega_max_radps: float
    settings: dict[str, Any] = field(default_factory=dict)


def choose_step(
    scenario: Scenario, opts: BasiliskOptions, chains: list[LinkChain], omega0: float
) -> tuple[int, int, float]:
    """The dynamics step: at most step_s, h * omega_max <= max_step_fastest_mode, h |omega(0)| <= 2 pi /
    steps_per_revolution, and a whole number of nanoseconds dividing the output step. Returns (step [ns], steps
    per output step, omega_max)."""
    h = opts.step_s
    w_max = 0.0
    for c in chains:
        for EI in {c.spec.bending_stiffness_v_Nm2, c.spec.bending_stiffness_w_Nm2}:
            w = planar_chain_frequencies(c.n_links, c.length_m, c.spec.density_kgpm, EI, opts.root_spring)
            w_max = max(w_max, float(w[-1]))
    if w_max > 0.0:
        h = min(h, opts.max_step_fastest_mode / w_max)
    if omega0 > 0.0:
        h = min(h, 2.0 * math.pi / (opts.steps_per_revolution * omega0))
    out_ns = int(round(scenario.output.step_s * 1e9))
    n = max(1, math.ceil(scenario.output.step_s / h - 1e-9))
    for k in range(n, 4 * n + 16):
        if out_ns % k == 0:
            return out_ns // k, k, w_max
    return out_ns // n, n, w_max  # no exact divisor: truncated (the output times are still on whole steps)


def system_inertia(scenario: Scenario) -> NDArray[np.float64]:
    """The undeformed spacecraft's inertia about its CM (hub, booms as uniform rods at their fixed lengths, tip
    bodies as points), hub axes: the scale of the rate a commanded torque can add."""
    eye = np.eye(3)
    m, first, J = scenario.hub.mass_kg, np.zeros(3), np.array(scenario.hub.inertia, dtype=float)
    for b in scenario.booms:
        a, d, L, rho = np.array(b.attach_m), np.array(b.direction), b.length_start_m, b.density_kgpm
        second = rho * (np.outer(a, a) * L + (np.outer(a, d) + np.outer(d, a)) * L**2 / 2 + np.outer(d, d) * L**3 / 3)
        J += np.trace(second) * eye - second
        m += rho * L
        first += rho * (a * L + d * L**2 / 2)
    c = first / m
    return J - m * (c @ c * eye - np.outer(c, c))


def unsupported(scenario: Scenario) -> str | None:
    """What the model cannot represent in ``scenario``, naming the key (None: nothing). The suite reports such a
    scenario not applicable before running (the capabilities ``SPEC`` declares); a direct call is refused."""
    for i, b in enumerate(scenario.booms):
        if not b.profile.is_fixed:
            return (
                f"booms[{i + 1}].deploy_rate_mps: the Basilisk model has no deployment (fixed-length link chains; "
                "docs/basilisk-model.md, 'Capabilities')"
            )
        if b.has_tip_body:
            return f"booms[{i + 1}].tip_mass_kg: the Basilisk model has no tip bodies"
        if b.distribution is not None:
            return f"booms[{i + 1}].distribution: the Basilisk model takes uniform booms only"
    if scenario.hub_drive is not None:
        return "hub_drive: the Basilisk model has no driven hub"
    return None


def make_plan(scenario: Scenario, options: BasiliskOptions) -> Plan:
    """The plan of ``scenario`` with its parsed ``options``; ValueError naming the key for what the model cannot
    represent (:func:`unsupported`)."""
    reason = unsupported(scenario)
    if reason is not None:
        raise ValueError(f"basilisk model, scenario {scenario.name!r}: {reason}")
    chains = [
        build_chain(i, b, options.links_per_boom, options.root_spring)
        for i, b in enumerate(scenario.booms)
        if not b.rigid
    ]
    _, omega0 = initial_hub_rates(scenario)
    spin = float(np.linalg.norm(omega0))
    if scenario.hub_torque is not None:  # the rate a torque can add: about int |tau| / (smallest system moment)
        spin += scenario.hub_torque.abs_integral_bound_Nms() / float(np.linalg.eigvalsh(system_inertia(scenario))[0])
    step_ns, substeps, w_max = choose_step(scenario, options, chains, spin)
    settings = options.settings() | {"dynamics_step_s": step_ns * 1e-9, "omega_max_radps": w_max}
    return Plan(scenario, options, rigid_hub(scenario), chains, step_ns, substeps, w_max, settings)
