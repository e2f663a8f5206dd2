"""Admissible functions of xi = s / L(t) for the assumed-mode booms, and their modal integrals.

Two bases (``docs/reference-model.md`` section 3):

* ``"eigen"``: clamped-free Euler-Bernoulli eigenfunctions, normalised to
  ``int_0^1 phi_k^2 dxi = 1`` (the paper's choice);
* ``"polynomial"``: ``phi_k = xi^(k+1)``, admissible but not eigenfunctions, so
  Rayleigh-Ritz frequencies converge from above as modes are added.

Everything here is dimensionless; the boom length enters in the kernel (``kernel.boom_points``, the stiffness
terms), which scales these by L(t).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq


@cache
def cantilever_beta(k: int) -> float:
    """k-th root (1-based) of ``cos(b) cosh(b) = -1``: 1.8751, 4.6941, 7.8548, ..."""
    guess = (2 * k - 1) * np.pi / 2
    return float(brentq(lambda b: np.cos(b) + 1.0 / np.cosh(b), guess - 0.6, guess + 0.6, xtol=1e-15))


def _eigen(beta: float, xi: NDArray[np.float64], order: int) -> NDArray[np.float64]:
    """d^order/dxi^order of cosh(bx) - cos(bx) - sigma (sinh(bx) - sin(bx)), overflow-safe.

    ``cosh - sigma sinh = ((1 - sigma) e^x + (1 + sigma) e^-x) / 2`` with
    ``1 - sigma`` computed without cancellation. (``sigma`` here is the clamped-free mode's coefficient,
    Blevins' sigma_i, local to this function; elsewhere sigma is the material coordinate, docs/conventions.md.)
    """
    x = beta * xi
    denom = np.sinh(beta) + np.sin(beta)
    one_minus_sigma = (np.sin(beta) - np.cos(beta) - np.exp(-beta)) / denom
    one_plus_sigma = 2.0 - one_minus_sigma
    sigma = 1.0 - one_minus_sigma
    ep, em = np.exp(x - 0.0), np.exp(-x)
    # hyperbolic part H(x) = cosh x - sigma sinh x; its derivatives alternate cosh/sinh combos
    if order % 2 == 0:
        hyp = 0.5 * (one_minus_sigma * ep + one_plus_sigma * em)
    else:
        hyp = 0.5 * (one_minus_sigma * ep - one_plus_sigma * em)
    # trigonometric part T(x) = -cos x + sigma sin x
    trig_derivs = (-np.cos(x) + sigma * np.sin(x), np.sin(x) + sigma * np.cos(x))
    trig = trig_derivs[order % 2] * (1.0 if order % 4 < 2 else -1.0)
    return beta**order * (hyp + trig)


@dataclass(frozen=True)
class ShapeBasis:
    """Shape functions and derivatives sampled at Gauss points, with the modal integrals."""

    kind: str
    n: int
    xi: NDArray[np.float64]  # (G,) Gauss points on [0, 1]
    weight: NDArray[np.float64]  # (G,) weights, sum 1
    phi: NDArray[np.float64]  # (G, n)
    dphi: NDArray[np.float64]  # (G, n) d phi / d xi
    ddphi: NDArray[np.float64]  # (G, n)
    foreshortening: NDArray[np.float64]  # (G, n, n)  G_jk(xi) = int_0^xi phi_j' phi_k' dxi'
    tip: NDArray[np.float64]  # (n,) phi(1)
    mass: NDArray[np.float64]  # (n, n) int phi phi^T
    stiffness: NDArray[np.float64]  # (n, n) int phi'' phi''^T

    def project(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """Least-squares (L2 on [0, 1]) coefficients of a function sampled at the Gauss points."""
        rhs = (self.weight[:, None] * self.phi).T @ values
        return np.linalg.solve(self.mass, rhs)


def evaluate(kind: str, n: int, xi: NDArray[np.float64], order: int) -> NDArray[np.float64]:
    """``d^order phi_k / dxi^order`` at ``xi`` for k = 1..n, shape (len(xi), n)."""
    xi = np.asarray(xi, dtype=float)
    out = np.empty((xi.size, n))
    for k in range(1, n + 1):
        if kind == "eigen":
            beta = cantilever_beta(k)
            out[:, k - 1] = _eigen(beta, xi, order) / _eigen_norm(k)
        elif kind == "polynomial":
            p = k + 1
            coef = float(np.prod(np.arange(p, p - order, -1))) if order else 1.0
            out[:, k - 1] = coef * xi ** (p - order) if p >= order else 0.0
        else:
            raise ValueError(f"unknown shape basis {kind!r}")
    return out


@cache
def _eigen_norm(k: int) -> float:
    x, w = np.polynomial.legendre.leggauss(64)
    xi = 0.5 * (x + 1.0)
    f = _eigen(cantilever_beta(k), xi, 0)
    return float(np.sqrt(0.5 * np.sum(w * f * f)))


def foreshortening_integrals(kind: str, n: int, xi: NDArray[np.float64]) -> NDArray[np.float64]:
    """G(xi) = int_0^xi phi' phi'^T at each xi, shape (len(xi), n, n), by a 32-point rule on [0, xi]."""
    xs, ws = np.polynomial.legendre.leggauss(32)
    out = np.empty((len(xi), n, n))
    for g, xg in enumerate(xi):
        d = evaluate(kind, n, 0.5 * xg * (xs + 1.0), 1)
        out[g] = (0.5 * xg * ws[:, None] * d).T @ d
    return out


@cache
def drawing_basis(kind: str, n: int, points: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """phi and G at ``points`` equally spaced xi from root to tip, for drawing the deformed boom line."""
    xi = np.linspace(0.0, 1.0, points)
    return evaluate(kind, n, xi, 0), foreshortening_integrals(kind, n, xi)


@cache
def basis(kind: str, n: int, points: int) -> ShapeBasis:
    """Basis sampled at ``points`` Gauss-Legendre points, with precomputed modal integrals."""
    x, w = np.polynomial.legendre.leggauss(points)
    xi, weight = 0.5 * (x + 1.0), 0.5 * w
    phi, dphi, ddphi = (evaluate(kind, n, xi, k) for k in (0, 1, 2))
    fs = foreshortening_integrals(kind, n, xi)
    # modal integrals on a finer rule so they do not depend on `points`
    xf, wf = np.polynomial.legendre.leggauss(64)
    xif, wtf = 0.5 * (xf + 1.0), 0.5 * wf
    pf, ddf = evaluate(kind, n, xif, 0), evaluate(kind, n, xif, 2)
    return ShapeBasis(
        kind=kind,
        n=n,
        xi=xi,
        weight=weight,
        phi=phi,
        dphi=dphi,
        ddphi=ddphi,
        foreshortening=fs,
        tip=evaluate(kind, n, np.array([1.0]), 0)[0],
        mass=(wtf[:, None] * pf).T @ pf,
        stiffness=(wtf[:, None] * ddf).T @ ddf,
    )


#: Chebyshev coefficients per function on xi in [0, 1]: the eigen basis up to mode 8 (beta = 23.6) is resolved to
#: round-off by 48 (measured: max error / max value <= 1.5e-14 for phi, phi', phi'' and 2.3e-13 for G, worst at the
#: ends of [0, 1]; tests/reference/test_reference_shapes.py)
CHEBYSHEV_DEGREE = 48


@cache
def chebyshev_basis(kind: str, n: int, degree: int = CHEBYSHEV_DEGREE) -> tuple[NDArray[np.float64], ...]:
    """Chebyshev coefficients (in ``t = 2 xi - 1``) of phi, phi', phi'' (each (n, degree)) and of the
    foreshortening integrals G (n, n, degree), for evaluating the basis at quadrature points that move with the
    deployment (the composite rule split at the material's stations, docs/reference-model.md section 10)."""
    t = np.cos(np.pi * (np.arange(degree) + 0.5) / degree)
    xi = 0.5 * (t + 1.0)
    fits = []
    for order in (0, 1, 2):
        vals = evaluate(kind, n, xi, order)  # (degree, n)
        fits.append(np.ascontiguousarray(np.polynomial.chebyshev.chebfit(t, vals, degree - 1).T))
    G = foreshortening_integrals(kind, n, xi).reshape(degree, n * n)
    cG = np.polynomial.chebyshev.chebfit(t, G, degree - 1).T.reshape(n, n, degree)
    return fits[0], fits[1], fits[2], np.ascontiguousarray(cG)
