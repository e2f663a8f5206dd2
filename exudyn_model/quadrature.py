"""Gauss-Legendre rules of the Exudyn model, the single source of its quadrature tables.

A cable element's momentum, tidal loads and sliding-material inertia are integrated with the 5-point rule on
[0, 1] (:data:`XI_GAUSS`, :data:`W_GAUSS`): exact for the degree-6 mass integrands of a cubic element, and for a
linear density times them (properties along the material). The growing root element of a boom whose properties
vary along the material takes a composite rule of two such rules (:func:`composite_rule`); rigid booms' tidal loads
take an n-point rule on [-1, 1] (:func:`gauss_legendre`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

#: points of an element's rule: exact for the mass (degree 6) and angular-momentum integrands of a cubic element
GAUSS_POINTS = 5


@lru_cache(maxsize=8)
def gauss_legendre(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The n-point Gauss-Legendre points and weights on [-1, 1]."""
    return np.polynomial.legendre.leggauss(n)


_XG, _WG = gauss_legendre(GAUSS_POINTS)
#: the element rule on xi in [0, 1]: points and weights (sum 1)
XI_GAUSS = 0.5 * (_XG + 1.0)
W_GAUSS = 0.5 * _WG
#: points of the root element's composite rule: two element rules, split at a step (or kink) inside it
ROOT_POINTS = 2 * GAUSS_POINTS


def composite_rule(cut: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Points and weights on [0, 1] of two element rules, on [0, cut] and [cut, 1]."""
    xi = np.concatenate((cut * XI_GAUSS, cut + (1.0 - cut) * XI_GAUSS))
    w = np.concatenate((cut * W_GAUSS, (1.0 - cut) * W_GAUSS))
    return xi, w
