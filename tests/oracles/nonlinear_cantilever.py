"""Oracle: the large-amplitude frequency of a cantilever's first mode by the third-order theory of the
inextensible Euler-Bernoulli beam (Crespo da Silva & Glynn 1978; the planar form and its single-mode Galerkin
reduction as in Nayfeh & Pai, *Linear and Nonlinear Structural Mechanics*, 2004, ch. 5).

In units of the length L and of the time sqrt(rho L^4 / EI), the planar equation of a clamped-free beam is

    v_tt + v'''' + [v' (v' v'')']' + 1/2 [v' int_1^s (d^2/dt^2 int_0^s1 v'^2 ds2) ds1]' = 0,

the third term the **curvature** (stiffness) nonlinearity, the fourth the **inertia** of the axial motion that
inextensibility imposes (foreshortening, u = -1/2 int v'^2). With v = q(t) phi(s), phi the first eigenfunction
normalised to int phi^2 = 1 (the problem statement's mode coordinate: tip = 2 q),

    q_tt + beta^4 q + alpha_c q^3 + alpha_i (q^2 q_tt + q q_t^2) = 0,
    alpha_c = 2 int phi'^2 phi''^2,     alpha_i = int phi'(s)^2 int_s^1 int_0^s1 phi'^2 ds2 ds1 ds

(both by parts from the Galerkin integrals, with phi(0) = phi'(0) = phi''(1) = phi'''(1) = 0), and the
Lindstedt-Poincare frequency at amplitude a is

    omega / omega_0 = 1 + (3/8) (alpha_c / beta^4) a^2 - (1/4) alpha_i a^2 + O(a^4).

Written here from the closed-form eigenfunction with its own quadrature: it shares nothing with the models."""

from __future__ import annotations

import functools
import math

import numpy as np

BETA1 = 1.8751040687119611  # first root of cos(b) cosh(b) = -1 (Blevins, table 8-1)
_POINTS = 64  # Gauss-Legendre points on [0, 1]: the integrands are entire, oscillating below 4 beta1 = 7.5 rad


def _mode(s: np.ndarray, derivative: int) -> np.ndarray:
    """The first clamped-free eigenfunction's derivative of order ``derivative`` (unnormalised)."""
    b = BETA1
    c = (math.cosh(b) + math.cos(b)) / (math.sinh(b) + math.sin(b))
    ch, sh, co, si = np.cosh(b * s), np.sinh(b * s), np.cos(b * s), np.sin(b * s)
    forms = {
        0: ch - co - c * (sh - si),
        1: sh + si - c * (ch - co),
        2: ch + co - c * (sh + si),
    }
    return b**derivative * forms[derivative]


@functools.cache
def _nodes() -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1], computed once (the nested integral of alpha_i maps them to 4160
    intervals: recomputing them each time took 20 s)."""
    return np.polynomial.legendre.leggauss(_POINTS)


def _gauss(a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    x, w = _nodes()
    return a + (b - a) * (x + 1) / 2, w * (b - a) / 2


@functools.cache
def coefficients() -> tuple[float, float]:
    """(alpha_c, alpha_i) of the first mode normalised to int_0^1 phi^2 = 1."""
    s, w = _gauss(0.0, 1.0)
    scale = 1.0 / math.sqrt(float(w @ _mode(s, 0) ** 2))
    d1 = lambda x: scale * _mode(x, 1)  # noqa: E731
    d2 = lambda x: scale * _mode(x, 2)  # noqa: E731
    alpha_c = 2.0 * float(w @ (d1(s) ** 2 * d2(s) ** 2))

    def g(x: float) -> float:  # int_0^x phi'^2
        t, v = _gauss(0.0, x)
        return float(v @ d1(t) ** 2)

    def outer(x: float) -> float:  # int_x^1 g
        t, v = _gauss(x, 1.0)
        return float(v @ np.array([g(ti) for ti in t]))

    alpha_i = float(w @ (d1(s) ** 2 * np.array([outer(si) for si in s])))
    return alpha_c, alpha_i


def frequency_shift(a: float) -> tuple[float, float]:
    """(curvature, inertia) parts of omega / omega_0 - 1 at mode coordinate ``a`` (tip 2 a of the length)."""
    alpha_c, alpha_i = coefficients()
    return 3.0 / 8.0 * alpha_c / BETA1**4 * a**2, -alpha_i / 4.0 * a**2
