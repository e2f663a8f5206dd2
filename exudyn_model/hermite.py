"""The cubic Hermite basis of Exudyn's ANCF cable, the single source of its shape functions and derivatives.

Node coordinates follow Exudyn's ``NodePointSlope1``: ``[r, r']`` with the slope taken per unit arc length of the
undeformed element, so an element of length ``l`` interpolates

    r(xi) = S1 r0 + l S2 r0' + S3 r1 + l S4 r1',   xi in [0, 1]

(the cubic Hermite form of ``ObjectANCFCable``). :func:`hermite` gives ``[S1, l S2, S3, l S4]``, its derivatives
those with respect to xi; with ``length = 1`` they are the plain polynomials ``N``.
``tests/exudyn/test_exudyn_hermite.py``
checks nodality, partition of unity and the derivatives.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exudyn_model.quadrature import XI_GAUSS


def hermite(xi: NDArray[np.float64] | float, length: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """Shape-function values ``[S1, l S2, S3, l S4]`` at ``xi`` (shape (..., 4); ``length`` broadcasts, e.g.
    xi (n_g,) against lengths (n_el, 1))."""
    x = np.asarray(xi, dtype=float)
    one = np.ones_like(np.asarray(length, dtype=float))
    return np.stack(
        (
            one * (1 - 3 * x**2 + 2 * x**3),
            length * (x - 2 * x**2 + x**3),
            one * (3 * x**2 - 2 * x**3),
            length * (-(x**2) + x**3),
        ),
        axis=-1,
    )


def hermite_dxi(xi: NDArray[np.float64] | float, length: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """d/dxi of :func:`hermite`."""
    x = np.asarray(xi, dtype=float)
    one = np.ones_like(np.asarray(length, dtype=float))
    return np.stack(
        (
            one * (-6 * x + 6 * x**2),
            length * (1 - 4 * x + 3 * x**2),
            one * (6 * x - 6 * x**2),
            length * (-2 * x + 3 * x**2),
        ),
        axis=-1,
    )


def hermite_dxi2(xi: NDArray[np.float64] | float, length: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """d^2/dxi^2 of :func:`hermite`."""
    x = np.asarray(xi, dtype=float)
    one = np.ones_like(np.asarray(length, dtype=float))
    return np.stack((one * (-6 + 12 * x), length * (-4 + 6 * x), one * (6 - 12 * x), length * (-2 + 6 * x)), axis=-1)


def hermite_dxi3(length: NDArray[np.float64]) -> NDArray[np.float64]:
    """d^3/dxi^3 of :func:`hermite` (constant in xi), shape (..., 4) for the element lengths given."""
    ls = np.asarray(length, dtype=float)
    return np.stack((np.full_like(ls, 12.0), 6.0 * ls, np.full_like(ls, -12.0), 6.0 * ls), axis=-1)


def plain_hermite(xi: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """N, N', N'' (the plain polynomials, l = 1) at xi, shape (n, 4) each; at the element's Gauss points (every
    step) the precomputed ones."""
    if xi is XI_GAUSS:
        return N_GAUSS, DN_GAUSS, DDN_GAUSS
    return hermite(xi, 1.0), hermite_dxi(xi, 1.0), hermite_dxi2(xi, 1.0)


#: the plain polynomials and their xi-derivatives at the element's Gauss points, (n_g, 4) each
N_GAUSS = hermite(XI_GAUSS, 1.0)
DN_GAUSS = hermite_dxi(XI_GAUSS, 1.0)
DDN_GAUSS = hermite_dxi2(XI_GAUSS, 1.0)
