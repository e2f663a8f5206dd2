"""Mass properties of the hub body: hub + stowed boom mass + rigid booms (all rigidly carried by the hub).

The Exudyn rigid body's ``mass``, ``centerOfMass`` and ``inertia`` (about the hub CM O_0, the body's reference
point) are updated every step from these functions, since stowed mass leaves the hub during deployment and a
rigid boom's deployed part is part of the hub body.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from exudyn_model.kinematics import cross
from exudyn_model.material import rod_moments, stowed_mass
from scenarios.schema import BoomSpec, Scenario


def _read_only(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class MassProperties:
    mass: float
    first_moment_B: NDArray[np.float64]  # sum m r about O_0, hub axes
    inertia_ref_B: NDArray[np.float64]  # about O_0, hub axes

    @cached_property
    def com_B(self) -> NDArray[np.float64]:
        """Centre of mass, hub axes (computed once; read-only, as it is shared by every caller)."""
        return _read_only(self.first_moment_B / self.mass)

    @cached_property
    def inertia_cm_B(self) -> NDArray[np.float64]:
        """Inertia about the body's CM, hub axes (parallel axes from ``inertia_ref_B``; computed once, read-only)."""
        c = self.com_B
        return _read_only(self.inertia_ref_B - self.mass * ((c @ c) * np.eye(3) - np.outer(c, c)))

    def exudyn_inertia(self) -> list[float]:
        J = self.inertia_ref_B
        return [J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]]


@dataclass(frozen=True)
class Deployment:
    """Deployed length and deployment rate of every boom (scenario order) at one instant."""

    lengths_m: tuple[float, ...]
    rates_mps: tuple[float, ...]

    def shifted(self, dt_s: float, only: tuple[bool, ...] | None = None) -> Deployment:
        """Lengths extrapolated along the current rates (exact within one linear piece of the profiles).

        ``only``: per boom, whether to shift it (the others keep their lengths).
        """
        mask = only if only is not None else (True,) * len(self.lengths_m)
        return Deployment(
            tuple(L + U * dt_s if k else L for L, U, k in zip(self.lengths_m, self.rates_mps, mask, strict=True)),
            self.rates_mps,
        )


def deployment_at(scenario: Scenario, t_s: float, piece_t_s: float | None = None) -> Deployment:
    """Lengths L_i(t) and rates taken on the profile piece containing ``piece_t_s`` (default t, right-continuous).

    At a rate breakpoint the step before it and the step after it want different one-sided rates.
    """
    tp = t_s if piece_t_s is None else piece_t_s
    return Deployment(
        tuple(float(b.length_m_at(t_s)) for b in scenario.booms),
        tuple(b.profile.rate_at(tp) for b in scenario.booms),
    )


def _point_inertia(m: float, a: NDArray[np.float64]) -> NDArray[np.float64]:
    return m * ((a @ a) * np.eye(3) - np.outer(a, a))


def _rod_inertia(b: BoomSpec, a: NDArray[np.float64], e: NDArray[np.float64], L: float) -> NDArray[np.float64]:
    """Inertia about the origin of the rod r(s) = a + s e, s in [0, L], of boom b's deployed material."""
    m0, m1, m2 = rod_moments(b, L)  # int rho s^k ds
    aa = a @ a
    ae = a @ e
    J = (m0 * aa + 2 * m1 * ae + m2) * np.eye(3)
    J -= m0 * np.outer(a, a) + m1 * (np.outer(a, e) + np.outer(e, a)) + m2 * np.outer(e, e)
    return J


def hub_mass_properties(scenario: Scenario, dep: Deployment) -> MassProperties:
    """Mass properties of the hub body for the boom lengths of ``dep``."""
    m = scenario.hub.mass_kg
    S = np.zeros(3)
    J = scenario.hub.inertia.copy()
    for b, L in zip(scenario.booms, dep.lengths_m, strict=True):
        a = np.array(b.attach_m)
        ms = float(stowed_mass(b, L))  # stowed, a point mass at O_i
        m += ms
        S += ms * a
        J += _point_inertia(ms, a)
        if b.rigid:
            e = np.array(b.direction)
            m0, m1, _ = rod_moments(b, L)
            m += m0
            S += m0 * (a + 0.5 * L * e) if b.distribution is None else m0 * a + m1 * e
            J += _rod_inertia(b, a, e, L)
        dm, dS, dJ = tip_body_on_hub(b, L)
        m, S, J = m + dm, S + dS, J + dJ
    return MassProperties(m, S, J)


def tip_body_on_hub(b: BoomSpec, L: float) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Mass, first moment and inertia (about O_0, hub axes) of boom b's tip body carried by the hub body.

    Rigid boom: the whole tip body, its CM at the material tip a + L e_x. Flexible boom: only the axial moment
    J_x e_x e_x^T: a cable without torsion turns the tip body about the boom axis with the hub (to first order in
    the slopes), while its mass and transverse moment ride on the tip node (``system.tip_mass_matrix``).
    """
    e = np.array(b.direction)
    Jx, Jy, Jz = b.tip_inertia_kgm2
    if not b.rigid:
        return 0.0, np.zeros(3), Jx * np.outer(e, e)
    axes = b.axes_B  # rows e_x, e_y, e_z
    p = np.array(b.attach_m) + L * e
    J_tip = axes.T @ np.diag([Jx, Jy, Jz]) @ axes
    return b.tip_mass_kg, b.tip_mass_kg * p, J_tip + _point_inertia(b.tip_mass_kg, p)


def rigid_flow_momentum_B(scenario: Scenario, dep: Deployment) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Momentum and angular momentum (about O_0, hub axes) of rigid-boom material sliding out at U relative to hub.

    The hub body carries a rigid boom's mass as if fixed to it; the material actually moves outward at U_i, which
    adds m U e_x and, about O_0, U int rho (a + s e) x e ds = m U (a x e), m = int rho ds its deployed mass.
    """
    P = np.zeros(3)
    H = np.zeros(3)
    for b, L, U in zip(scenario.booms, dep.lengths_m, dep.rates_mps, strict=True):
        if not b.rigid or U == 0.0:
            continue
        e = np.array(b.direction)
        m = rod_moments(b, L)[0]
        P += m * U * e
        H += m * U * cross(np.array(b.attach_m), e)
        # the tip body slides out with the material's outer end: m_t U e at a + L e, about O_0 m_t U (a x e)
        P += b.tip_mass_kg * U * e
        H += b.tip_mass_kg * U * cross(np.array(b.attach_m), e)
    return P, H
