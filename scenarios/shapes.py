"""Shape of a prescribed initial boom deflection (part of the problem statement).

The initial deflection of a boom has the shape of the first clamped-free Euler-Bernoulli eigenfunction and zero
transverse velocity of the boom material relative to the hub (``docs/conventions.md``). Its size is given in one
of two ways (a scenario gives one per direction):

* ``tip_v_initial_fraction`` / ``tip_w_initial_fraction`` = f: the physical tip deflection as a fraction of the
  deployed length, v(L) = f L (the shape scaled to F(1) = 1, :func:`first_mode_shape`);
* ``mode1_v_initial_fraction`` / ``mode1_w_initial_fraction`` = q: the generalized coordinate of the first
  admissible function normalised to unit mean square, ``int_0^1 phi_1^2 dxi = 1``
  (:func:`first_mode_shape_unit_l2`), per unit length: v(s) = q L phi_1(s / L). That function's tip value is
  :data:`FIRST_MODE_TIP_UNIT_L2` = 2 (to round-off; every clamped-free eigenfunction so normalised has
  |phi(1)| = 2), so the tip deflection is 2 q L (:func:`tip_fraction_from_mode1`). An assumed-mode basis whose first
  function is this one has a_1 = q L.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: first root of cos(b) cosh(b) = -1
BETA1 = 1.8751040687119611
#: the first 8 roots beta_n of cos(b) cosh(b) = -1 (clamped-free modes: omega_n = beta_n^2 sqrt(EI / rho) / L^2)
CANTILEVER_BETAS = (
    BETA1,
    4.694091132974175,
    7.854757438237613,
    10.995540734875467,
    14.13716839104647,
    17.278759532088237,
    20.42035225104125,
    23.561944901806445,
)


def _mode_coefficient(beta: float) -> float:
    """The coefficient c of the clamped-free mode of root ``beta``:
    f(xi) = cosh(beta xi) - cos(beta xi) - c (sinh(beta xi) - sin(beta xi))."""
    return (np.cosh(beta) + np.cos(beta)) / (np.sinh(beta) + np.sin(beta))


def first_mode_shape(xi: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Shape ``f(xi)`` and slope ``df/dxi`` of the first cantilever mode, scaled to ``f(1) = 1``.

    ``xi = s / L`` is the arc-length coordinate from the root (0) to the tip (1).
    """
    x = BETA1 * np.asarray(xi, dtype=float)
    c = _mode_coefficient(BETA1)
    f = np.cosh(x) - np.cos(x) - c * (np.sinh(x) - np.sin(x))
    df = BETA1 * (np.sinh(x) + np.sin(x) - c * (np.cosh(x) - np.cos(x)))
    tip = np.cosh(BETA1) - np.cos(BETA1) - c * (np.sinh(BETA1) - np.sin(BETA1))
    return f / tip, df / tip


def _unit_l2_scale() -> float:
    """int_0^1 F^2 dxi of the tip-normalised shape, by a 64-point Gauss rule (exact to round-off for it)."""
    x, w = np.polynomial.legendre.leggauss(64)
    f, _ = first_mode_shape(0.5 * (x + 1.0))
    return float(np.sqrt(0.5 * np.sum(w * f * f)))


#: the tip value phi_1(1) of the first cantilever eigenfunction normalised to int_0^1 phi_1^2 dxi = 1 (= 2)
FIRST_MODE_TIP_UNIT_L2 = 1.0 / _unit_l2_scale()


def first_mode_shape_unit_l2(xi: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Shape ``phi_1(xi)`` and slope of the first cantilever mode normalised to ``int_0^1 phi_1^2 dxi = 1``
    (positive tip: ``phi_1(1) = FIRST_MODE_TIP_UNIT_L2``)."""
    f, df = first_mode_shape(xi)
    return FIRST_MODE_TIP_UNIT_L2 * f, FIRST_MODE_TIP_UNIT_L2 * df


def tip_fraction_from_mode1(q: float) -> float:
    """Tip deflection / length of the deflection v(s) = q L phi_1(s / L), phi_1 of unit mean square: 2 q."""
    return float(q) * FIRST_MODE_TIP_UNIT_L2
