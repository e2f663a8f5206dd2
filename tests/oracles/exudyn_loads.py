"""The Exudyn model's per-step loads written out as plain numpy definitions: the oracles its compiled kernel
(``exudyn_model.kernel.step_loads``) and its vectorised momentum sums are checked against
(tests/exudyn/test_exudyn_loads.py, tests/exudyn/test_exudyn_distribution.py,
tests/exudyn/test_exudyn_root_kinematics.py)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exudyn_model.gravity import tidal_acceleration
from exudyn_model.hermite import N_GAUSS, hermite
from exudyn_model.mesh import root_convective_terms
from exudyn_model.quadrature import W_GAUSS, XI_GAUSS


def gauss_shapes(lengths: NDArray[np.float64] | list[float]) -> NDArray[np.float64]:
    """Shape values (n_el, n_g, 4) at the Gauss points of elements of the given lengths, ``S = N [1, l, 1, l]``."""
    ls = np.asarray(lengths, dtype=float)
    scale = np.ones((ls.size, 1, 4))
    scale[:, 0, 1] = ls
    scale[:, 0, 3] = ls
    return N_GAUSS[None, :, :] * scale


def element_loads(
    coords: NDArray[np.float64], lengths: NDArray[np.float64], rho: float, R: NDArray[np.float64], mu: float
) -> NDArray[np.float64]:
    """Consistent nodal forces (n_nodes, 6) of the tidal field on a chain of cable elements.

    ``coords``: (n_el, 4, 3) element coordinates ``[r0, r0', r1, r1']``; f_e = rho l sum_g w_g S_g^T a(r_g).
    """
    S = gauss_shapes(lengths)  # (n_el, n_g, 4)
    r = np.einsum("egk,ekc->egc", S, coords)
    a = tidal_acceleration(r, R, mu)
    fe = np.einsum("e,g,egk,egc->ekc", rho * lengths, W_GAUSS, S, a)  # (n_el, 4, 3)
    n_el = len(lengths)
    f = np.zeros((n_el + 1, 6))
    f[:-1, :3] += fe[:, 0]
    f[:-1, 3:] += fe[:, 1]
    f[1:, :3] += fe[:, 2]
    f[1:, 3:] += fe[:, 3]
    return f


def root_inertia_force(
    q2: NDArray[np.float64],
    qd2: NDArray[np.float64],
    length: float,
    rho: float,
    growth_rate_mps: float,
    quadrature: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> NDArray[np.float64]:
    """Generalised force (2, 6) on the root element's nodes that makes its inertia that of the sliding material.

    f = -rho l sum_g w_g S_g^T (a_mat - S q'')_g (Gauss, exact: the integrand is a polynomial of degree <= 6).
    ``quadrature`` = (xi, m): a boom with properties along the material, the root element's own points and the
    material's masses there (``material.element_quadrature``, composite), f = -sum_g m_g S_g^T (a_mat - S q'')_g.
    """
    if quadrature is None:
        _, da = root_convective_terms(q2, qd2, length, growth_rate_mps, XI_GAUSS)
        fe = (-rho * length) * (N_GAUSS * W_GAUSS[:, None]).T @ da  # (4, 3) for [r0, l r0', r1, l r1'] ...
    else:
        xi, m = quadrature
        _, da = root_convective_terms(q2, qd2, length, growth_rate_mps, xi)
        fe = -(hermite(xi, 1.0) * m[:, None]).T @ da
    fe[1::2] *= length  # ... and S = N [1, l, 1, l]: the slope rows carry l
    return fe.reshape(2, 6)
