"""The reference model's admissible functions on their own (reference_model/shapes.py), checked as a basis:
clamped-free boundary conditions, the eigenfunction ODE, unit mean square and orthogonality, derivatives against
finite differences, the foreshortening integral against its definition, and the Chebyshev fit against the basis.
Truths are closed forms (Blevins' beta_k L, the boundary conditions, phi'''' = beta^4 phi) and numerical
definitions evaluated independently here; tolerances are round-off scaled by the size of the terms (beta^4 grows to
3e5 by mode 8)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev, legendre

from reference_model.shapes import basis, cantilever_beta, chebyshev_basis, evaluate, foreshortening_integrals

N = 8  # modes: the library uses up to 8 per direction
XI = np.linspace(0.0, 1.0, 41)


def test_cantilever_betas_are_blevins():
    """beta_k L of the clamped-free beam (Blevins, table 8-1): 1.87510407, 4.69409113, 7.85475744, 10.99554073,
    then (2k - 1) pi / 2 to 1e-8."""
    known = [1.87510407, 4.69409113, 7.85475744, 10.99554073, 14.13716839]
    np.testing.assert_allclose([cantilever_beta(k) for k in range(1, 6)], known, atol=1e-8)
    for k in range(6, N + 1):
        assert abs(cantilever_beta(k) - (2 * k - 1) * np.pi / 2) < 1e-6


@pytest.mark.parametrize("kind", ["eigen", "polynomial"])
def test_clamped_free_boundary_conditions(kind):
    """Every function is clamped at the root (phi = phi' = 0); the eigenfunctions are also free at the tip
    (phi'' = phi''' = 0, to round-off relative to beta^3). The polynomial basis is admissible only: its tip is not
    free (that is why it converges from above)."""
    root = np.array([0.0])
    assert np.abs(evaluate(kind, N, root, 0)).max() < 1e-12
    assert np.abs(evaluate(kind, N, root, 1)).max() < 1e-12
    if kind == "eigen":
        tip = np.array([1.0])
        beta = np.array([cantilever_beta(k) for k in range(1, N + 1)])
        assert (np.abs(evaluate(kind, N, tip, 2)[0]) / beta**2).max() < 1e-10
        assert (np.abs(evaluate(kind, N, tip, 3)[0]) / beta**3).max() < 1e-10


def test_eigenfunctions_solve_the_beam_equation():
    """phi'''' = beta^4 phi: the fourth derivative by finite differences of the returned second derivative
    (central, h = 1e-3, error ~ h^2 beta^6 / 12 relative to beta^4: the tolerance 2e-4 holds to mode 8)."""
    h, xi = 1e-3, np.linspace(0.05, 0.95, 19)
    d2 = [evaluate("eigen", N, xi + s * h, 2) for s in (-1, 0, 1)]
    d4 = (d2[0] - 2 * d2[1] + d2[2]) / h**2
    beta = np.array([cantilever_beta(k) for k in range(1, N + 1)])
    rel = np.abs(d4 - beta**4 * evaluate("eigen", N, xi, 0)) / beta**4
    assert rel.max() < 2e-4 * (beta.max() / beta.min()) ** 2


def test_eigenfunctions_are_orthonormal_in_mean_square():
    """int_0^1 phi_j phi_k dxi = delta_jk (the paper's normalisation) and int phi_j'' phi_k'' = beta_k^4 delta_jk,
    on a 96-point Gauss rule (exact to round-off for these smooth functions), as `basis()` stores them."""
    x, w = legendre.leggauss(96)
    xi, wt = 0.5 * (x + 1.0), 0.5 * w
    phi, dd = evaluate("eigen", N, xi, 0), evaluate("eigen", N, xi, 2)
    beta4 = np.array([cantilever_beta(k) for k in range(1, N + 1)]) ** 4
    np.testing.assert_allclose((wt[:, None] * phi).T @ phi, np.eye(N), atol=1e-12)
    np.testing.assert_allclose((wt[:, None] * dd).T @ dd / np.sqrt(np.outer(beta4, beta4)), np.eye(N), atol=1e-10)
    b = basis("eigen", N, 24)
    np.testing.assert_allclose(b.mass, np.eye(N), atol=1e-12)
    np.testing.assert_allclose(np.diag(b.stiffness) / beta4, 1.0, rtol=1e-10)


@pytest.mark.parametrize("kind", ["eigen", "polynomial"])
@pytest.mark.parametrize("order", [0, 1])
def test_derivatives_equal_finite_differences(kind, order):
    """Each derivative order is the central difference of the one below (h = 1e-5; error ~ h^2 beta^3 / 6 plus
    round-off 1e-16 / h relative to the function's size beta^order)."""
    h, xi = 1e-5, np.linspace(0.01, 0.99, 25)
    fd = (evaluate(kind, N, xi + h, order) - evaluate(kind, N, xi - h, order)) / (2 * h)
    exact = evaluate(kind, N, xi, order + 1)
    scale = np.abs(exact).max(axis=0)
    assert (np.abs(fd - exact).max(axis=0) / scale).max() < 1e-7


@pytest.mark.parametrize("kind", ["eigen", "polynomial"])
def test_foreshortening_integral_is_its_definition(kind):
    """G(xi) = int_0^xi phi' phi'^T: symmetric, zero at the root, and equal to an independent composite Simpson
    integral on 4001 points (error ~ h^4 beta^6 / 180 relative: < 1e-9 of G's size)."""
    xi = np.array([0.0, 0.3, 0.77, 1.0])
    G = foreshortening_integrals(kind, N, xi)
    np.testing.assert_allclose(G, np.swapaxes(G, 1, 2), atol=1e-14)
    assert np.abs(G[0]).max() == 0.0
    for g, x1 in enumerate(xi[1:], start=1):
        s = np.linspace(0.0, x1, 4001)
        d = evaluate(kind, N, s, 1)
        w = np.full(s.size, 2.0)
        w[1::2], w[0], w[-1] = 4.0, 1.0, 1.0
        simpson = (w[:, None] * d).T @ d * (s[1] - s[0]) / 3.0
        assert np.abs(G[g] - simpson).max() < 1e-9 * np.abs(simpson).max()


def test_chebyshev_fit_reproduces_the_basis():
    """The Chebyshev coefficients the kernel evaluates at moving points reproduce phi, phi', phi'' to 1.5e-14 and G
    to 2.3e-13 (relative to each function's maximum; measured at 57 points off the fit's nodes, the ends included,
    where the fit is worst): asserted with a margin of 2."""
    c0, c1, c2, cG = chebyshev_basis("eigen", N)
    t = np.linspace(-1.0, 1.0, 57)
    xi = 0.5 * (t + 1.0)
    for order, coef in enumerate((c0, c1, c2)):
        exact = evaluate("eigen", N, xi, order)
        fit = np.stack([chebyshev.chebval(t, coef[k]) for k in range(N)], axis=1)
        assert (np.abs(fit - exact).max(axis=0) / np.abs(exact).max(axis=0)).max() < 3e-14
    G = foreshortening_integrals("eigen", N, xi)
    fitG = np.array([[chebyshev.chebval(t, cG[j, k]) for k in range(N)] for j in range(N)])  # (N, N, t)
    assert np.abs(np.moveaxis(fitG, -1, 0) - G).max() < 5e-13 * np.abs(G).max()
