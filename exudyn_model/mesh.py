"""The boom mesh: Lagrangian node coordinates, initial layout and shape, the exact split of the growing root
element, its sliding material's kinematics and the impulsive change of a deployment rate.

Node coordinates follow Exudyn's ``NodePointSlope1``, ``[r, r']`` (the cable's Hermite interpolation:
``exudyn_model/hermite.py``). Everything here is plain numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hermite import hermite, hermite_dxi, hermite_dxi2, hermite_dxi3, plain_hermite
from exudyn_model.material import element_mass_per_length, material_nodes, next_material_node, node_sigma
from scenarios.schema import BoomSpec
from scenarios.shapes import first_mode_shape


@dataclass
class BoomMesh:
    """Lagrangian mesh of one flexible boom, node 0 at the attachment point (the root node).

    ``q`` / ``qd``: (n_nodes, 6) node coordinates ``[r, r']`` and their rates in the simulation frame;
    ``lengths``: element lengths from the root outwards (element 0 is the growing root element).
    """

    index: int
    spec: BoomSpec
    element_length: float  # length of a material element (fully deployed boom / elements_per_boom)
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    lengths: list[float] = field(default_factory=list)

    @property
    def n_elements(self) -> int:
        return len(self.lengths)

    @property
    def material_length(self) -> float:
        """Deployed length carried by the material elements (all but the root element)."""
        return float(sum(self.lengths[1:]))

    def element_coords(self, q: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """(n_el, 4, 3): ``[r0, r0', r1, r1']`` per element."""
        q = self.q if q is None else q
        return np.stack((q[:-1, :3], q[:-1, 3:], q[1:, :3], q[1:, 3:]), axis=1)

    def split_root(self, growth_rate_mps: float = 0.0) -> None:
        """Split the root element exactly at ``element_length`` from its outer node.

        A cubic over [0, l] restricted to two sub-intervals is two cubics, so the new node's position and slope are
        evaluated from the old element: the shape is unchanged. Its rates are the **material** rates at that point
        (``material_rates``), not the element's interpolated ones: until the split the root element stretches (its
        interpolated field at fixed xi is not material), from the split on the new node is material. Taking the
        interpolated rates would give the new node about half the deployment rate along the boom, an axial kick that
        rings the stiff axial mode at every split (docs/exudyn-model.md, "Split"). With ``growth_rate_mps = 0`` the
        velocity field is unchanged as well.
        """
        l_root = self.lengths[0]
        l_new = self.next_element_length()
        la = l_root - l_new
        xi = la / l_root
        S = hermite(xi, l_root)
        dS = hermite_dxi(xi, l_root) / l_root
        e = np.stack((self.q[0, :3], self.q[0, 3:], self.q[1, :3], self.q[1, 3:]))
        q_new = np.concatenate((S @ e, dS @ e))
        qd_new = material_rates(self.q[:2], self.qd[:2], l_root, xi, growth_rate_mps)
        self.q = np.vstack((self.q[:1], q_new, self.q[1:]))
        self.qd = np.vstack((self.qd[:1], qd_new, self.qd[1:]))
        self.lengths = [la, l_new] + self.lengths[1:]

    def next_element_length(self) -> float:
        """Length of the material element the next split gives off: l_e, or, for a boom whose properties have
        steps, up to the next material node (a step or a multiple of l_e, ``material.material_nodes``)."""
        if self.spec.distribution is None:
            return self.element_length
        return next_material_node(self.spec, self.element_length, self.material_length)

    def _nodal_mean(self, values_start: NDArray[np.float64], values_end: NDArray[np.float64]) -> NDArray[np.float64]:
        """Per-node mean of an element quantity given at each element's start and end (ends: the one element)."""
        out = np.zeros((self.n_elements + 1, 3))
        out[:-1] += 0.5 * values_start
        out[1:] += 0.5 * values_end
        out[0] = values_start[0]
        out[-1] = values_end[-1]
        return out

    def nodal_curvatures(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Second and third arc-length derivatives of r at every node (means of the adjacent elements' values)."""
        ec = self.element_coords()
        ls = np.asarray(self.lengths)
        k0 = np.einsum("ek,ekc->ec", hermite_dxi2(0.0, ls), ec) / ls[:, None] ** 2
        k1 = np.einsum("ek,ekc->ec", hermite_dxi2(1.0, ls), ec) / ls[:, None] ** 2
        k3 = np.einsum("ek,ekc->ec", hermite_dxi3(ls), ec) / ls[:, None] ** 3
        return self._nodal_mean(k0, k1), self._nodal_mean(k3, k3)

    def change_deployment_rate(self, delta_rate_mps: float) -> None:
        """The deployment rate jumps by dU (the mechanism starts or stops): the impulsive velocity change.

        For an inextensible line with a free tip the mechanism's impulse is an axial force impulse
        N(s) = -rho dU (L - s) (linear, zero at the tip), so rho dv = d/ds (N r_s) gives, to first order in the
        curvature r_ss,

            dv(s) = dU [r_s - (L - s) r_ss],   the slope rate jumps by d/ds dv = dU [2 r_ss - (L - s) r_sss]

        (the normal part is the tension acting on the curved boom; the clamp takes the concentrated normal impulse
        at the root). The root node is the clamp on the hub and keeps the hub's velocity.
        """
        dU = delta_rate_mps
        s = np.concatenate(([0.0], np.cumsum(self.lengths)))
        remaining = (s[-1] - s)[:, None]
        if self.spec.distribution is not None:
            # N(s) = -dU m_out(s), m_out the mass outboard of s, so rho dv = d/ds (N r_s) gives
            # dv = dU [r_s - (m_out / rho) r_ss] (the d/ds (m_out / rho) part of the slope rate is dropped: first
            # order in the density's gradient); rho at a node: the mean of its elements' masses per length
            mpl = element_mass_per_length(self.spec, self.lengths)
            rho_node = np.concatenate(([mpl[0]], 0.5 * (mpl[:-1] + mpl[1:]), [mpl[-1]]))
            m_out = np.array([self.spec.material_mass_kg(0.0, x) for x in node_sigma(self.lengths)])
            remaining = (m_out / rho_node)[:, None]
        kappa, dkappa = self.nodal_curvatures()
        qd = self.qd.copy()
        qd[1:, :3] += dU * (self.q[1:, 3:] - remaining[1:] * kappa[1:])
        qd[1:, 3:] += dU * (2.0 * kappa[1:] - remaining[1:] * dkappa[1:])
        self.qd = qd


def root_length(mesh: BoomMesh, t_s: float) -> float:
    """Length of the root element at t: the deployed length less the material elements'."""
    return float(mesh.spec.length_m_at(t_s)) - mesh.material_length


def _split_root_length(mesh: BoomMesh) -> float:
    """Root length at which the root element splits: 2 l_e (the split leaves a root element of l_e), or for a boom
    whose properties have steps the next material element's length plus l_e (``BoomMesh.next_element_length``)."""
    if mesh.spec.distribution is None:
        return 2.0 * mesh.element_length
    return mesh.next_element_length() + mesh.element_length


def needs_split(mesh: BoomMesh, t_s: float) -> bool:
    """Whether the root element has reached its split length at t."""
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


def root_convective_terms(
    q2: NDArray[np.float64], qd2: NDArray[np.float64], length: float, growth_rate_mps: float, xi: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Material velocity and acceleration of the growing root element minus the element's own fields S q', S q''.

    The root element interpolates ``r(xi, t) = N(xi) c(t)`` with ``c = [r0, l r0', r1, l r1']`` (N the plain
    Hermite polynomials, l = l(t) growing at U) while its material slides outward: the material point at xi moves
    with ``xi' = g = (1 - xi) U / l``, ``Dg/Dt = -2 (1 - xi) U^2 / l^2`` (U constant on a profile piece). Then

        v_mat = S q' + [U N_s q_s + g r_xi]
        a_mat = S q'' + [2 U N_s q'_s + 2 g (N' c') + g^2 r_xixi + (Dg/Dt) r_xi],  N' c' = S_xi q' + U N'_s q_s

    (``N_s``: the slope columns). Exudyn's cable knows only ``S q'`` and ``S q''``; the brackets are returned
    (shapes (n, 3)) and enter the model as the momentum of the root element and a generalised inertia force
    (docs/exudyn-model.md, "Material of the root element"). Both vanish for U = 0.
    """
    U = growth_rate_mps
    xi = np.asarray(xi, dtype=float)
    N, dN, ddN = plain_hermite(xi)
    sc = np.array([1.0, length, 1.0, length])[:, None]
    # rows [r0, r0', r1, r1'] of the two nodes; c = [r0, l r0', r1, l r1'] and its rate at fixed l
    e = q2.reshape(4, 3)
    ed = qd2.reshape(4, 3)
    c, c_rate = sc * e, sc * ed
    slopes, slope_rates = e.copy(), ed.copy()
    slopes[0::2] = 0.0
    slope_rates[0::2] = 0.0
    g = ((1.0 - xi) * U / length)[:, None]
    dg = (-2.0 * (1.0 - xi) * U**2 / length**2)[:, None]
    r_xi = dN @ c
    r_xixi = ddN @ c
    c_rate_xi = dN @ c_rate + U * (dN @ slopes)
    dv = U * (N @ slopes) + g * r_xi
    da = 2.0 * U * (N @ slope_rates) + 2.0 * g * c_rate_xi + g**2 * r_xixi + dg * r_xi
    return dv, da


def material_rates(
    q2: NDArray[np.float64], qd2: NDArray[np.float64], length: float, xi: float, growth_rate_mps: float
) -> NDArray[np.float64]:
    """Velocity and slope rate ``[v, v']`` of the material point at ``xi`` of a root element growing at U = l'.

    The velocity is ``S q' + dv`` of :func:`root_convective_terms`. The slope's material rate, with
    ``r' = r_xi / l`` and ``xi' = (1 - xi) U / l``, is

        v'_mat = [d/dxi (S q' + U N_s q_s)] / l - U r' / l + (1 - xi) U r_xixi / l^2

    ``q2``/``qd2``: (2, 6) coordinates and rates of the element's two nodes.
    """
    U = growth_rate_mps
    x = np.array([xi], dtype=float)
    dv, _ = root_convective_terms(q2, qd2, length, U, x)
    e = q2.reshape(4, 3)
    ed = qd2.reshape(4, 3)
    slopes = e.copy()
    slopes[0::2] = 0.0
    v = hermite(x, length) @ ed + dv
    slope = hermite_dxi(xi, length) @ e / length
    v_xi_dxi = hermite_dxi(xi, length) @ ed + U * (hermite_dxi(xi, 1.0) @ slopes)
    vs = v_xi_dxi / length - U * slope / length + (1.0 - xi) * U * (hermite_dxi2(xi, length) @ e) / length**2
    return np.concatenate((v[0], vs))


def initial_layout(spec: BoomSpec, elements_per_boom: int) -> tuple[float, list[float]]:
    """Material element length and initial element lengths (root first) of a boom.

    A fixed-length boom gets ``elements_per_boom`` equal elements; a deploying boom gets material elements of
    ``length_final / elements_per_boom`` and a root element of length in [l_e, 2 l_e) (or the whole boom when it
    starts shorter than l_e).
    """
    le = spec.length_final_m / elements_per_boom
    L0 = spec.length_start_m
    nodes = material_nodes(spec, le)
    if nodes is not None:  # steps of the properties are nodes (material.material_nodes); the root is >= l_e
        inner = nodes[nodes <= L0 - le + 1e-9 * le]
        if inner.size == 0:
            return le, [L0]
        return le, [L0 - float(inner[-1])] + [float(x) for x in np.diff(inner)[::-1]]
    n_mat = max(int(np.floor(L0 / le + 1e-9)) - 1, 0)
    root = L0 - n_mat * le
    return le, [root] + [le] * n_mat


def arc_positions(lengths: list[float]) -> NDArray[np.float64]:
    """Arc length of every node from the root."""
    return np.concatenate(([0.0], np.cumsum(lengths)))


def initial_shape_B(spec: BoomSpec, s: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
    """Position (rel. attachment point), unit slope and curvature vector r'' of the initial shape, hub axes.

    Transverse deflections ``v = f_v L0 F(s/L0)`` (and w likewise), the axial coordinate from arc-length
    preservation ``x' = sqrt(1 - v'^2 - w'^2)`` (docs/conventions.md).
    """
    L0 = spec.length_start_m
    axes = spec.axes_B  # rows e_x, e_y, e_z
    fv, fw = spec.tip_v_initial_fraction, spec.tip_w_initial_fraction

    def local(sv: NDArray[np.float64]):
        F, dF = first_mode_shape(sv / L0)
        return fv * L0 * F, fv * dF, fw * L0 * F, fw * dF

    # fine grid for the axial coordinate x(s) = int sqrt(1 - v'^2 - w'^2)
    grid = np.linspace(0.0, L0, 4001)
    _, dv, _, dw = local(grid)
    xp = np.sqrt(1.0 - dv**2 - dw**2)
    xg = np.concatenate(([0.0], np.cumsum(0.5 * (xp[1:] + xp[:-1]) * np.diff(grid))))
    x = np.interp(s, grid, xg)
    v, dvs, w, dws = local(s)
    xps = np.sqrt(1.0 - dvs**2 - dws**2)
    pos = np.outer(x, axes[0]) + np.outer(v, axes[1]) + np.outer(w, axes[2])
    slope = np.outer(xps, axes[0]) + np.outer(dvs, axes[1]) + np.outer(dws, axes[2])
    # curvature by central differences of the slope (only enters the initial slope rates U r'')
    eps = 1e-5 * L0
    sp, sm = np.minimum(s + eps, L0), np.maximum(s - eps, 0.0)
    _, dvp, _, dwp = local(sp)
    _, dvm, _, dwm = local(sm)
    sl_p = np.outer(np.sqrt(1 - dvp**2 - dwp**2), axes[0]) + np.outer(dvp, axes[1]) + np.outer(dwp, axes[2])
    sl_m = np.outer(np.sqrt(1 - dvm**2 - dwm**2), axes[0]) + np.outer(dvm, axes[1]) + np.outer(dwm, axes[2])
    curv = (sl_p - sl_m) / (sp - sm)[:, None]
    return pos, slope, curv
