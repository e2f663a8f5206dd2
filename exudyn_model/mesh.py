"""Boom mesh geometry: Hermite shape functions of the ANCF cable, initial shapes, exact element split.

Node coordinates follow Exudyn's ``NodePointSlope1``: ``[r, r']`` with the slope taken per unit arc
length of the undeformed element, so an element of length ``l`` interpolates

    r(xi) = S1 r0 + l S2 r0' + S3 r1 + l S4 r1',   xi in [0, 1]

(the cubic Hermite form of ``ObjectANCFCable``). Everything here is plain numpy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from scenarios.schema import BoomSpec
from scenarios.shapes import first_mode_shape

GAUSS_POINTS = 5  # exact for the mass (degree 6) and angular-momentum integrands of a cubic element
_XG, _WG = np.polynomial.legendre.leggauss(GAUSS_POINTS)
XI_GAUSS = 0.5 * (_XG + 1.0)
W_GAUSS = 0.5 * _WG


def hermite(xi: NDArray[np.float64] | float, length: float) -> NDArray[np.float64]:
    """Shape-function values ``[S1, l S2, S3, l S4]`` at ``xi`` (shape (..., 4))."""
    x = np.asarray(xi, dtype=float)
    one = np.ones_like(np.asarray(length, dtype=float))  # broadcasts xi (n_g,) against lengths (n_el, 1)
    return np.stack(
        (
            one * (1 - 3 * x**2 + 2 * x**3),
            length * (x - 2 * x**2 + x**3),
            one * (3 * x**2 - 2 * x**3),
            length * (-(x**2) + x**3),
        ),
        axis=-1,
    )


_SHAPE_CACHE: dict[tuple[float, ...], NDArray[np.float64]] = {}


def gauss_shapes(lengths: NDArray[np.float64] | list[float]) -> NDArray[np.float64]:
    """Shape values (n_el, n_g, 4) at the Gauss points of elements of the given lengths (cached)."""
    key = tuple(float(v) for v in lengths)
    S = _SHAPE_CACHE.get(key)
    if S is None:
        S = hermite(XI_GAUSS[None, :], np.asarray(key)[:, None])
        if len(_SHAPE_CACHE) > 256:  # deployment changes the root length every step
            _SHAPE_CACHE.clear()
        _SHAPE_CACHE[key] = S
    return S


def hermite_dxi(xi: NDArray[np.float64] | float, length: float) -> NDArray[np.float64]:
    """d/dxi of :func:`hermite`."""
    x = np.asarray(xi, dtype=float)
    return np.stack(
        (-6 * x + 6 * x**2, length * (1 - 4 * x + 3 * x**2), 6 * x - 6 * x**2, length * (-2 * x + 3 * x**2)), axis=-1
    )


def hermite_dxi2(xi: NDArray[np.float64] | float, length: float) -> NDArray[np.float64]:
    x = np.asarray(xi, dtype=float)
    return np.stack((-6 + 12 * x, length * (-4 + 6 * x), 6 - 12 * x, length * (-2 + 6 * x)), axis=-1)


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

    def gauss_points(self, q: NDArray[np.float64] | None = None, xi: NDArray[np.float64] = XI_GAUSS):
        """Positions (n_el, n_g, 3) at ``xi`` of every element and the shape values (n_el, n_g, 4)."""
        S = hermite(xi[None, :], np.asarray(self.lengths)[:, None])  # (n_el, n_g, 4)
        return np.einsum("egk,ekc->egc", S, self.element_coords(q)), S

    def split_root(self) -> None:
        """Split the root element exactly at ``element_length`` from its outer node.

        A cubic over [0, l] restricted to two sub-intervals is two cubics, so the new node's position and
        slope (and their rates) are evaluated from the old element: shape and velocity field are unchanged.
        """
        l_root = self.lengths[0]
        la = l_root - self.element_length
        xi = la / l_root
        S = hermite(xi, l_root)
        dS = hermite_dxi(xi, l_root) / l_root
        out = []
        for arr in (self.q, self.qd):
            e = np.stack((arr[0, :3], arr[0, 3:], arr[1, :3], arr[1, 3:]))
            out.append(np.concatenate((S @ e, dS @ e)))
        self.q = np.vstack((self.q[:1], out[0], self.q[1:]))
        self.qd = np.vstack((self.qd[:1], out[1], self.qd[1:]))
        self.lengths = [la, self.element_length] + self.lengths[1:]


def initial_layout(spec: BoomSpec, elements_per_boom: int) -> tuple[float, list[float]]:
    """Material element length and initial element lengths (root first) of a boom.

    A fixed-length boom gets ``elements_per_boom`` equal elements; a deploying boom gets material elements of
    ``length_final / elements_per_boom`` and a root element of length in [l_e, 2 l_e) (or the whole boom when it
    starts shorter than l_e).
    """
    le = spec.length_final_m / elements_per_boom
    L0 = spec.length_start_m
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
