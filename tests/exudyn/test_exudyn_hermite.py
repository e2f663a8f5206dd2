"""The Exudyn model's cubic Hermite basis and Gauss tables on their own (exudyn_model/hermite.py, quadrature.py),
checked the way finite-element libraries check an element: nodality of values and slopes, partition of unity,
exact reproduction of cubics, derivatives against finite differences, and the quadrature's degree of exactness."""

from __future__ import annotations

import numpy as np
import pytest

from exudyn_model.hermite import (
    DDN_GAUSS,
    DN_GAUSS,
    N_GAUSS,
    hermite,
    hermite_dxi,
    hermite_dxi2,
    hermite_dxi3,
    plain_hermite,
)
from exudyn_model.quadrature import W_GAUSS, XI_GAUSS, composite_rule, gauss_legendre

LENGTHS = [1.0, 0.37, 12.5]
XI = np.linspace(0.0, 1.0, 23)


@pytest.mark.parametrize("l", LENGTHS)
def test_nodality_of_values_and_slopes(l):
    """At xi = 0 and 1 the basis picks the nodal position, and its arc-length derivative (d/dxi / l) the nodal
    slope: [S1, l S2, S3, l S4] = e_1, e_3 and their slopes e_2, e_4 (to round-off)."""
    np.testing.assert_allclose(hermite(0.0, l), [1.0, 0.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(hermite(1.0, l), [0.0, 0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(hermite_dxi(0.0, l) / l, [0.0, 1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(hermite_dxi(1.0, l) / l, [0.0, 0.0, 0.0, 1.0], atol=1e-15)


@pytest.mark.parametrize("l", LENGTHS)
def test_partition_of_unity_on_the_position_functions(l):
    """A rigid translation (both positions a, both slopes 0) is interpolated exactly: S1 + S3 = 1 at every xi, and
    the position functions' derivatives sum to zero. (The slope functions carry no unit: the partition applies to
    the position coordinates only.)"""
    S = hermite(XI, l)
    np.testing.assert_allclose(S[:, 0] + S[:, 2], 1.0, atol=1e-15)
    for d in (hermite_dxi, hermite_dxi2):
        D = d(XI, l)
        np.testing.assert_allclose(D[:, 0] + D[:, 2], 0.0, atol=1e-13)


@pytest.mark.parametrize("l", LENGTHS)
def test_cubics_are_reproduced(l):
    """Any cubic centre line r(s) = c0 + c1 s + c2 s^2 + c3 s^3 is the interpolation of its nodal values and
    slopes, and so are its first two arc-length derivatives (the element is exact for a cubic field)."""
    rng = np.random.default_rng(7)
    c = rng.normal(size=(4, 3))
    s = XI * l
    r = c[0] + np.outer(s, c[1]) + np.outer(s**2, c[2]) + np.outer(s**3, c[3])
    dr = c[1] + np.outer(2 * s, c[2]) + np.outer(3 * s**2, c[3])
    ddr = 2 * c[2] + np.outer(6 * s, c[3])
    e = np.stack((r[0], dr[0], r[-1], dr[-1]))  # [r0, r0', r1, r1']
    scale = np.abs(r).max()
    np.testing.assert_allclose(hermite(XI, l) @ e, r, atol=1e-13 * scale)
    np.testing.assert_allclose(hermite_dxi(XI, l) @ e / l, dr, atol=1e-12 * scale / l)
    np.testing.assert_allclose(hermite_dxi2(XI, l) @ e / l**2, ddr, atol=1e-11 * scale / l**2)
    np.testing.assert_allclose(hermite_dxi3(np.array([l]))[0] @ e / l**3, 6 * c[3], atol=1e-10 * scale / l**3)


@pytest.mark.parametrize("l", LENGTHS)
def test_derivatives_equal_finite_differences(l):
    """Each derivative equals the central difference of the function below it (step 1e-5: truncation ~1e-10 of
    the cubic's third derivative, round-off ~1e-11)."""
    d = 1e-5
    x = XI[1:-1]
    pairs = [(hermite, hermite_dxi), (hermite_dxi, hermite_dxi2)]
    for f, df in pairs:
        fd = (f(x + d, l) - f(x - d, l)) / (2 * d)
        np.testing.assert_allclose(df(x, l), fd, atol=1e-8 * max(1.0, l))
    fd3 = (hermite_dxi2(x + d, l) - hermite_dxi2(x - d, l)) / (2 * d)
    np.testing.assert_allclose(np.broadcast_to(hermite_dxi3(np.array(l)), fd3.shape), fd3, atol=1e-7 * max(1.0, l))


def test_lengths_broadcast_and_plain_polynomials():
    """xi (n_g,) against lengths (n_el, 1) gives (n_el, n_g, 4), each element's own basis; the plain polynomials
    (l = 1) at the Gauss points are the precomputed tables, elsewhere computed."""
    ls = np.array(LENGTHS)[:, None]
    S = hermite(XI_GAUSS[None, :], ls)
    assert S.shape == (len(LENGTHS), XI_GAUSS.size, 4)
    for k, l in enumerate(LENGTHS):
        np.testing.assert_array_equal(S[k], hermite(XI_GAUSS, l))
    N, dN, ddN = plain_hermite(XI_GAUSS)
    assert N is N_GAUSS and dN is DN_GAUSS and ddN is DDN_GAUSS
    for got, want in zip(plain_hermite(XI_GAUSS.copy()), (N_GAUSS, DN_GAUSS, DDN_GAUSS), strict=True):
        np.testing.assert_array_equal(got, want)


def test_gauss_tables_integrate_to_their_degree():
    """The element rule (5 points on [0, 1]) integrates x^k exactly up to k = 9 and not k = 10; its weights sum to
    1. The composite rule is two such rules, exact for a polynomial of degree 9 on each side of its cut (a step
    inside the root element); the n-point rule on [-1, 1] to degree 2n - 1."""
    assert W_GAUSS.sum() == pytest.approx(1.0, abs=1e-15)
    for k in range(10):
        assert W_GAUSS @ XI_GAUSS**k == pytest.approx(1.0 / (k + 1), rel=1e-14), k
    assert abs(W_GAUSS @ XI_GAUSS**10 - 1.0 / 11) > 1e-8
    cut = 0.3
    xi, w = composite_rule(cut)
    step = np.where(xi < cut, xi**9, 2.0 + xi**3)  # a jump at the cut
    exact = cut**10 / 10 + 2.0 * (1 - cut) + (1 - cut**4) / 4
    assert w @ step == pytest.approx(exact, rel=1e-14)
    for n in (1, 4, 8):
        x, wn = gauss_legendre(n)
        assert wn @ x ** (2 * n - 2) == pytest.approx(2.0 / (2 * n - 1), rel=1e-13)
