"""Per-step loads of one solver segment: a table of the time-only quantities, one compiled call for the rest.

The pre-step function runs once per time step (about 10 000 times an orbit), so its cost was mostly Python and numpy
call overhead, not arithmetic. It computes the same loads as the scalar formulas of ``gravity.py``, ``mesh.py`` (the
root element's sliding material) and ``hub.py``:

* what depends on time only (orbit point R(t), deployed lengths L_i(t), rates U_i on the step's profile piece, the
  hub body's mass properties) is tabulated for all steps of the segment at its start (:class:`SegmentSchedule`);
* what depends on the state (hub pose, node coordinates) is one call of the numba kernel ``kernel.step_loads`` for
  all booms, elements and Gauss points (:class:`StateLoads`); rigid booms' tidal loads are added in Python.

docs/performance.md has the profile that motivated it; tests/exudyn/test_exudyn_loads.py checks it against the scalar
formulas of ``gravity.py`` and the oracles of tests/oracles/exudyn_loads.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exudyn_model.gravity import rigid_line_loads
from exudyn_model.hermite import DDN_GAUSS, DN_GAUSS, N_GAUSS
from exudyn_model.material import (
    RootUpdate,
    element_mass_per_length,
    element_quadrature,
    exit_density,
    node_sigma,
    rod_moments,
    root_update,
    stowed_mass,
)
from exudyn_model.mesh import BoomMesh
from exudyn_model.quadrature import ROOT_POINTS, W_GAUSS, XI_GAUSS
from scenarios.schema import DeploymentProfile, Scenario


def profile_rates(profile: DeploymentProfile, times: NDArray[np.float64]) -> NDArray[np.float64]:
    """``DeploymentProfile.rate_at`` at many times (the same formula: right-continuous, 0 outside the profile)."""
    t = np.asarray(profile.t_s, dtype=float)
    L = np.asarray(profile.length_m, dtype=float)
    times = np.asarray(times, dtype=float)
    out = np.zeros(times.shape)
    inside = (times >= t[0]) & (times < t[-1])
    if inside.any():
        k = np.searchsorted(t, times[inside], side="right") - 1
        out[inside] = (L[k + 1] - L[k]) / (t[k + 1] - t[k])
    return out


@dataclass(frozen=True)
class BoomConstants:
    """Per-boom constants of a scenario as arrays (scenario order)."""

    attach: NDArray[np.float64]  # (n_b, 3) O_i in hub axes
    direction: NDArray[np.float64]  # (n_b, 3) e_x,i in hub axes
    rho: NDArray[np.float64]  # (n_b,) the uniform density (the length-average for a boom with a distribution)
    length_final: NDArray[np.float64]  # (n_b,)
    rigid: NDArray[np.bool_]  # (n_b,)

    @classmethod
    def of(cls, scenario: Scenario) -> BoomConstants:
        b = scenario.booms
        return cls(
            np.array([x.attach_m for x in b], dtype=float).reshape(-1, 3),
            np.array([x.direction for x in b], dtype=float).reshape(-1, 3),
            np.array([x.density_kgpm for x in b], dtype=float),
            np.array([x.length_final_m for x in b], dtype=float),
            np.array([x.rigid for x in b], dtype=bool),
        )


class SegmentSchedule:
    """Time-only quantities at the load times of one segment, tabulated at its start.

    Entry 0 is the segment start ``t0`` (the initial loads, on the profile piece of the first step, ``t0 + h/2``);
    entry k >= 1 is the end of step k, ``t0 + k h`` (on the piece of that step, ``t0 + (k - 1/2) h``), the time
    Exudyn passes to the pre-step function. ``lookup`` falls back to a one-off evaluation for any other time.
    """

    def __init__(self, scenario: Scenario, consts: BoomConstants, t0: float, h: float, n_steps: int):
        self.sc = scenario
        self.c = consts
        self.t0 = t0
        self.h = h
        k = np.arange(n_steps + 1, dtype=float)
        times = t0 + k * h
        pieces = times - 0.5 * h
        pieces[0] = t0 + 0.5 * h
        self.times = times
        self.pieces = pieces
        self._fill(times, pieces)

    def _fill(self, times: NDArray[np.float64], pieces: NDArray[np.float64]) -> None:
        sc, c = self.sc, self.c
        self.R = np.atleast_2d(sc.orbit.kepler.state_N(times)[0])  # (n, 3) orbit point
        self.lengths = np.stack([np.asarray(b.length_m_at(times), dtype=float) for b in sc.booms], axis=-1)
        self.rates = np.stack([profile_rates(b.profile, pieces) for b in sc.booms], axis=-1)
        # hub body mass properties (hub.hub_mass_properties, the same sums in the same order, for every time)
        n = times.shape[0]
        m = np.full(n, sc.hub.mass_kg)
        S = np.zeros((n, 3))
        J = np.broadcast_to(sc.hub.inertia, (n, 3, 3)).copy()
        eye = np.eye(3)
        for i, b in enumerate(sc.booms):
            a = c.attach[i]
            L = self.lengths[:, i]
            ms = stowed_mass(b, L)
            m = m + ms
            S = S + ms[:, None] * a
            J = J + ms[:, None, None] * ((a @ a) * eye - np.outer(a, a))
            if b.rigid:
                e = c.direction[i]
                if b.distribution is None:
                    rho = b.density_kgpm
                    m = m + rho * L
                    S = S + (rho * L)[:, None] * (a + (0.5 * L)[:, None] * e)
                    m0, m1, m2 = rho * L, rho * L**2 / 2, rho * L**3 / 3
                else:  # hub.rod_moments of the deployed material at every time
                    m0, m1, m2 = np.array([rod_moments(b, x) for x in L]).T
                    m = m + m0
                    S = S + m0[:, None] * a + m1[:, None] * e
                Jr = (m0 * (a @ a) + 2 * m1 * (a @ e) + m2)[:, None, None] * eye
                Jr = Jr - (
                    m0[:, None, None] * np.outer(a, a)
                    + m1[:, None, None] * (np.outer(a, e) + np.outer(e, a))
                    + m2[:, None, None] * np.outer(e, e)
                )
                J = J + Jr
            if b.has_tip_body:  # hub.tip_body_on_hub, vectorised over the times
                Jx, Jy, Jz = b.tip_inertia_kgm2
                e = c.direction[i]
                if not b.rigid:
                    J = J + Jx * np.outer(e, e)
                else:
                    axes = b.axes_B
                    p = a + L[:, None] * e  # (n, 3) the tip body's CM at the material tip
                    mt = b.tip_mass_kg
                    m = m + mt
                    S = S + mt * p
                    pp = np.einsum("nk,nk->n", p, p)
                    J = J + axes.T @ np.diag([Jx, Jy, Jz]) @ axes
                    J = J + mt * (pp[:, None, None] * eye - np.einsum("ni,nj->nij", p, p))
        self.mass = m
        self.com = S / m[:, None]
        # Exudyn's inertia order [J00, J11, J22, J12, J02, J01]
        self.inertia6 = np.stack((J[:, 0, 0], J[:, 1, 1], J[:, 2, 2], J[:, 1, 2], J[:, 0, 2], J[:, 0, 1]), axis=-1)
        self.stowed = c.rho * (c.length_final - self.lengths)  # (n, n_b) stowed mass at O_i
        # density of the material at the exit (the mechanism's mass flux rho(L) U), uniform: the boom's density
        self.exit_rho = np.broadcast_to(c.rho, self.lengths.shape).copy()
        for i, b in enumerate(sc.booms):
            if b.distribution is not None:
                self.stowed[:, i] = stowed_mass(b, self.lengths[:, i])
                self.exit_rho[:, i] = exit_density(b, self.lengths[:, i])

    def lookup(self, t: float, piece_t: float) -> tuple[SegmentSchedule, int]:
        """(table, row) holding the quantities at load time t on the profile piece of ``piece_t``."""
        k = int(round((t - self.t0) / self.h))
        if 0 <= k < self.times.shape[0] and self.times[k] == t and self.pieces[k] == piece_t:
            return self, k
        return SegmentSchedule.at_times(self.sc, self.c, np.array([t]), np.array([piece_t]), self.h), 0

    @classmethod
    def at_times(
        cls,
        scenario: Scenario,
        consts: BoomConstants,
        times: NDArray[np.float64],
        pieces: NDArray[np.float64],
        h: float = float("nan"),
    ) -> SegmentSchedule:
        """The table at any times, each on the profile piece of its entry of ``pieces`` (``pieces = times``: the
        right-continuous rates of ``hub.deployment_at(scenario, t)``); entry 0 is ``t0``, ``h`` the step, if any."""
        one = cls.__new__(cls)
        one.sc, one.c, one.t0, one.h = scenario, consts, float(times[0]), h
        one.times = np.asarray(times, dtype=float)
        one.pieces = np.asarray(pieces, dtype=float)
        one._fill(one.times, one.pieces)
        return one


class StateLoads:
    """Loads on a state of one segment's system, all booms at once (the pre-step function's arithmetic).

    ``meshes``, ``hub_ref``/``hub_idx``, ``boom_idx``/``boom_qref``: the segment's flexible meshes, the hub node's
    reference coordinates and ODE2 indices, the booms' ODE2 index and reference arrays (``ExudynSystem``). Node
    forces come out stacked over all flexible booms' nodes in mesh order, the order of ``ExudynSystem.node_loads``.
    """

    def __init__(
        self,
        scenario: Scenario,
        consts: BoomConstants,
        meshes: list[BoomMesh],
        hub_ref: NDArray[np.float64],
        hub_idx: NDArray[np.int64],
        boom_idx: list[NDArray[np.int64]],
        boom_qref: list[NDArray[np.float64]],
    ):
        self.sc = scenario
        self.c = consts
        self.mu = scenario.orbit.mu_m3ps2
        self.meshes = meshes
        self.hub_ref = np.ascontiguousarray(hub_ref, dtype=float)
        self.hub_idx = np.ascontiguousarray(hub_idx, dtype=np.int64)
        self.hub_mass = scenario.hub.mass_kg
        self.hub_inertia = np.ascontiguousarray(scenario.hub.inertia, dtype=float)
        n_nodes = [len(m.q) for m in meshes]
        offsets = np.concatenate(([0], np.cumsum(n_nodes))).astype(int)
        self.n_nodes = int(offsets[-1])
        empty_i = np.zeros(0, dtype=int)
        # stacked ODE2 indices and reference coordinates of all nodes; element end nodes in that stacking
        self.idx = np.concatenate([*boom_idx, np.zeros((0, 6), dtype=int)]).astype(np.int64)
        self.qref = np.concatenate([*boom_qref, np.zeros((0, 6))])
        self.n0 = np.concatenate([empty_i] + [offsets[j] + np.arange(n - 1) for j, n in enumerate(n_nodes)])
        self.root_node = offsets[:-1]  # stacked index of each mesh's root node
        self.root_elem = np.concatenate(([0], np.cumsum([n - 1 for n in n_nodes])))[:-1].astype(int)
        self.mesh_boom = np.array([m.index for m in meshes], dtype=int)
        # every element's mass per length (exudyn_model/material.py); the root elements' follow the deployment
        self.elem_rho = np.concatenate([np.zeros(0)] + [element_mass_per_length(m.spec, m.lengths) for m in meshes])
        lengths = np.concatenate([np.zeros(0)] + [np.asarray(m.lengths, dtype=float) for m in meshes])
        self.elem_len = lengths
        # booms with properties along the material: the material's masses at every element's Gauss points, and the
        # root elements' own composite rule (set with their length, set_root_quadrature)
        n_el = lengths.shape[0]
        self.elem_varying = np.zeros(n_el, dtype=np.bool_)
        self.gauss_mass = np.zeros((n_el, XI_GAUSS.shape[0]))
        self.elem_root = np.full(n_el, -1, dtype=np.int64)
        n_r = len(meshes)
        self.rq_on = np.zeros(n_r, dtype=np.bool_)
        self.rq_xi = np.zeros((n_r, ROOT_POINTS))
        self.rq_N = np.zeros((n_r, ROOT_POINTS, 4))
        self.rq_dN = np.zeros((n_r, ROOT_POINTS, 4))
        self.rq_ddN = np.zeros((n_r, ROOT_POINTS, 4))
        self.rq_m = np.zeros((n_r, ROOT_POINTS))
        for j, m in enumerate(meshes):
            if m.spec.distribution is None:
                continue
            e0 = int(self.root_elem[j])
            sg = node_sigma(m.lengths)
            for k, lk in enumerate(m.lengths):
                self.elem_varying[e0 + k] = True
                self.gauss_mass[e0 + k] = element_quadrature(m.spec, float(sg[k + 1]), float(lk))[2]
            self.rq_on[j] = True
            self.elem_root[e0] = j
            self.set_root_quadrature(j, m.material_length, float(m.lengths[0]))
        self.rigid_booms = [i for i, b in enumerate(scenario.booms) if b.rigid]
        from exudyn_model.kernel import step_loads  # numba: imported with the first run, not with the package

        self._kernel = step_loads

    def set_root_quadrature(
        self, j: int, material_length_m: float, root_length_m: float, update: RootUpdate | None = None
    ) -> None:
        """Mesh j's root element (a boom with properties along the material) holds [sigma_1, sigma_1 + l]: its
        composite rule and the material's masses at its points (``material.root_update``, or ``update``)."""
        ru = update if update is not None else root_update(self.meshes[j].spec, material_length_m, root_length_m)
        self.rq_xi[j] = ru.xi
        self.rq_N[j] = ru.N
        self.rq_dN[j] = ru.dN
        self.rq_ddN[j] = ru.ddN
        self.rq_m[j] = ru.masses

    def set_root_lengths(
        self, lengths: NDArray[np.float64], mass_per_length: NDArray[np.float64] | None = None
    ) -> None:
        """The root elements' current lengths (one per mesh) and, for booms with a distribution, their mass per
        length (the material in them changes as they grow)."""
        self.elem_len[self.root_elem] = lengths
        if mass_per_length is not None:
            self.elem_rho[self.root_elem] = mass_per_length

    def compute(
        self,
        u: NDArray[np.float64],
        ud: NDArray[np.float64],
        R: NDArray[np.float64],
        lengths: NDArray[np.float64],
        stowed: NDArray[np.float64],
        rates: NDArray[np.float64],
        *,
        exit_rho: NDArray[np.float64] | None = None,
        mechanism: bool,
        root_inertia: bool,
        gravity: bool,
    ) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
        """Loads on the state (u, ud): hub force F and torque T about O_0, node forces (n_nodes, 6) stacked over the
        flexible booms, and the hub's rotation A and position r_h they were computed with.

        ``mechanism``: the flexible booms' thrust -rho U^2 e_i at O_i; ``root_inertia``: the sliding root material's
        generalised inertia force; ``gravity``: the tidal loads (hub CM, hub inertia, stowed masses, rigid booms,
        consistent element loads). R, lengths, stowed, rates, exit_rho (the density at the exits, default the booms'
        uniform densities): the schedule's row of the load time.
        """
        c = self.c
        F, T, A, r_h = np.empty(3), np.empty(3), np.empty((3, 3)), np.empty(3)
        nf = np.empty((self.n_nodes, 6))
        self._kernel(
            u, ud, self.hub_ref, self.hub_idx, self.idx, self.qref, self.n0, self.elem_len, self.elem_rho,
            self.elem_varying, self.gauss_mass, self.elem_root, self.rq_on, self.rq_xi, self.rq_N, self.rq_dN,
            self.rq_ddN, self.rq_m,
            N_GAUSS, DN_GAUSS, DDN_GAUSS, XI_GAUSS, W_GAUSS, R, self.mu, self.hub_mass, self.hub_inertia,
            c.attach, c.direction, c.rho if exit_rho is None else exit_rho, c.rigid, stowed, rates, self.root_node,
            self.root_elem, self.mesh_boom,
            mechanism, root_inertia, gravity, F, T, nf, A, r_h,
        )  # fmt: skip
        if gravity:
            for i in self.rigid_booms:
                L = float(lengths[i])
                if L > 0.0:
                    dF, dT = rigid_line_loads(
                        r_h + A @ c.attach[i],
                        A @ c.direction[i],
                        L,
                        float(c.rho[i]),
                        r_h,
                        R,
                        self.mu,
                        spec=self.sc.booms[i],
                    )
                    F, T = F + dF, T + dT
        return F, T, nf, A, r_h
