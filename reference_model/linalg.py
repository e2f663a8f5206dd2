"""Dense linear solves in plain compiled loops: LU with partial pivoting (real or complex) and Cholesky for
symmetric positive definite matrices.

Plain loops instead of LAPACK: numba cannot cache a function that calls LAPACK (its function pointer is a dynamic
global), and no BLAS threads run inside the integrators' step loops. ``spd_solve`` is the mass-matrix solve of the
model's right-hand side (``kernel.model_rhs``); ``radau5`` factors its Newton matrices with ``lu_factor``.
"""

from __future__ import annotations

import math

import numpy as np

from reference_model.jit_cache import njit


@njit(cache=True)
def lu_factor(A):
    """LU factorisation with partial pivoting in place (plain loops: no BLAS threads, real or complex)."""
    n = A.shape[0]
    piv = np.empty(n, dtype=np.int64)
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        if A[k, k] == 0.0:
            continue
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= inv
            lik = A[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= lik * A[k, j]
    return A, piv


@njit(cache=True)
def lu_solve(LU, piv, b):
    """Solve ``A x = b`` from :func:`lu_factor`'s output."""
    n = LU.shape[0]
    x = b.copy()
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= LU[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * x[j]
        x[i] = s / LU[i, i]
    return x


@njit(cache=True)
def spd_solve(A, b):
    """Solve ``A x = b`` for a symmetric positive definite ``A`` (a mass matrix) by Cholesky, A overwritten: half
    the work of LU and backward stable without pivoting, also when the hub's inertia is 1e12 times a modal mass
    (the clamped-root test cases), where unscaled partial pivoting loses digits. A pivot that is not positive
    (rounding on a singular matrix) falls back to :func:`lu_factor` on A restored from its untouched upper triangle
    and diagonal."""
    n = A.shape[0]
    diag = np.empty(n)
    for j in range(n):
        diag[j] = A[j, j]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        if not s > 0.0:
            for i in range(n):
                A[i, i] = diag[i]
                for k in range(i + 1, n):
                    A[k, i] = A[i, k]
            LU, piv = lu_factor(A)
            return lu_solve(LU, piv, b)
        d = math.sqrt(s)
        A[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s * inv
    x = b.copy()
    for i in range(n):  # L z = b
        s = x[i]
        for k in range(i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):  # L^T x = z
        s = x[i]
        for k in range(i + 1, n):
            s -= A[k, i] * x[k]
        x[i] = s / A[i, i]
    return x
