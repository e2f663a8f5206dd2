"""Deployment kinematics of the Lagrangian mesh and the time-step rule.

The root element (attachment node to the first material node) has length L(t) - sum(material elements); its
reference length is set every step, so the tip follows L(t) up to the (tiny) axial strain. When it reaches twice
the material element length it is split exactly (``BoomMesh.split_root``). The first clamped-free bending
frequency of a boom of length L is omega_1 = 1.8751^2 sqrt(EI / rho) / L^2, so the step must shrink like L^2
while booms are short.
"""

from __future__ import annotations

import math

import numpy as np

from exudyn_model.material import period_properties
from exudyn_model.mesh import BoomMesh
from exudyn_model.options import ExudynOptions, options_of
from scenarios.schema import Scenario
from scenarios.shapes import BETA1


def first_bending_period_s(EI: float, rho: float, L: float) -> float:
    return 2.0 * math.pi * L**2 / (BETA1**2 * math.sqrt(EI / rho))


def nice_ceil(m: int) -> int:
    """Smallest n >= m of the form k 2^j with k in 4..7 (so step changes are few and at most 25 %)."""
    if m <= 4:
        return max(m, 1)
    j = 0
    while True:
        for k in (4, 5, 6, 7):
            if k << j >= m:
                return k << j
        j += 1


def step_for_interval(
    scenario: Scenario,
    t_s: float,
    bending_stiffness: dict[int, float],
    spin_radps: float = 0.0,
    options: ExudynOptions | None = None,
) -> float:
    """Time step used on the output interval starting at ``t_s``; it divides the output step exactly.

    h = min(step_s, max(min_step_s, T1(L_min) / steps_per_bending_period)) with L_min the shortest deployed flexible
    boom at ``t_s`` (lengths only grow, so the rule is conservative over the interval), and
    h <= 2 pi / (steps_per_revolution |omega(0)|): the generalized-alpha phase error is second order in omega h,
    so a spinning hub needs its revolution resolved (``spin_radps``, the initial inertial rate, is the estimate:
    deployment only de-spins). ``options``: the scenario's options when the caller holds them (a plan over every
    output interval parses them once).
    """
    opt = options_of(scenario) if options is None else options
    h = opt.step_s
    if spin_radps > 0.0:
        h = min(h, max(opt.min_step_s, 2.0 * math.pi / (opt.steps_per_revolution * spin_radps)))
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        EI, rho = period_properties(b, bending_stiffness[i])  # uniform, or the shortest period along the material
        T1 = first_bending_period_s(EI, rho, float(b.length_m_at(t_s)))
        h = min(h, max(opt.min_step_s, T1 / opt.steps_per_bending_period))
    dt_out = scenario.output.step_s
    m = nice_ceil(int(math.ceil(dt_out / h - 1e-9)))
    return dt_out / m


def root_length(mesh: BoomMesh, t_s: float) -> float:
    return float(mesh.spec.length_m_at(t_s)) - mesh.material_length


def _split_root_length(mesh: BoomMesh) -> float:
    """Root length at which the root element splits: 2 l_e (the split leaves a root element of l_e), or for a boom
    whose properties have steps the next material element's length plus l_e (``BoomMesh.next_element_length``)."""
    if mesh.spec.distribution is None:
        return 2.0 * mesh.element_length
    return mesh.next_element_length() + mesh.element_length


def needs_split(mesh: BoomMesh, t_s: float) -> bool:
    return mesh.spec.length_final_m > mesh.spec.length_start_m and root_length(mesh, t_s) >= _split_root_length(
        mesh
    ) * (1.0 - 1e-12)


def split_time_s(mesh: BoomMesh) -> float:
    """Time at which the root element reaches its split length (2 l_e for a uniform boom; inf if never)."""
    target = mesh.material_length + _split_root_length(mesh)
    prof = mesh.spec.profile
    if target > prof.length_m[-1] + 1e-9:
        return math.inf
    return float(np.interp(target, prof.length_m, prof.t_s))
