"""Shape of a prescribed initial boom deflection (part of the problem statement).

The scenario keys ``tip_v_initial_fraction`` / ``tip_w_initial_fraction`` give
the tip deflection as a fraction of the deployed length, with the shape of the
first clamped-free Euler-Bernoulli eigenfunction, and zero transverse velocity
of the boom material relative to the hub (``docs/conventions.md``).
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


def _sigma(beta: float) -> float:
    return (np.cosh(beta) + np.cos(beta)) / (np.sinh(beta) + np.sin(beta))


def first_mode_shape(xi: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Shape ``f(xi)`` and slope ``df/dxi`` of the first cantilever mode, scaled to ``f(1) = 1``.

    ``xi = s / L`` is the arc-length coordinate from the root (0) to the tip (1).
    """
    x = BETA1 * np.asarray(xi, dtype=float)
    s = _sigma(BETA1)
    f = np.cosh(x) - np.cos(x) - s * (np.sinh(x) - np.sin(x))
    df = BETA1 * (np.sinh(x) + np.sin(x) - s * (np.cosh(x) - np.cos(x)))
    tip = np.cosh(BETA1) - np.cos(BETA1) - s * (np.sinh(BETA1) - np.sin(BETA1))
    return f / tip, df / tip
