"""Compiled implicit integrator of the reference model: Radau IIA of order 5 (``[reference] method = "radau5"``).

Method (Hairer & Wanner, *Solving ODEs II*, section IV.8, code RADAU5; the step logic follows scipy's
``scipy.integrate.Radau``, which is the same algorithm in Python):

* three-stage Radau IIA collocation, order 5 at the step points, stage order 3, L-stable and stiffly accurate: an
  undamped bending mode that the step does not resolve is damped, not amplified, and the step is limited by the
  accuracy of the motion that *is* there, not by the stiffest modelled mode;
* the stage equations are solved by simplified Newton iterations in the transformed (one real, one complex)
  form, with the matrices ``(mu_r / h) I - J`` and ``(mu_c / h) I - J`` inverted once per step size. The Jacobian
  ``J = df/dy`` is computed by forward finite differences inside compiled code (``n_y`` right-hand-side calls)
  and *reused* across steps: it is recomputed only when the Newton iteration converges slowly (more than two
  iterations with a contraction rate above 1e-3) or fails. Convergence after the first iteration is accepted with
  the previous step's contraction rate (Hairer's ``faccon`` test);
* the Newton matrices are reduced by the model's modal coordinates, whose rows ``a' = adot`` are exact
  (:func:`newton_matrices`): the state layout of :data:`reference_model.kernel.N_RIGID`;
* error control as scipy's ``solve_ivp``: the embedded order-3 estimate ``(mu_r/h I - J)^-1 (f0 + sum e_i z_i/h)``
  (filtered through the Newton matrix, so stiff components do not inflate it) in the RMS norm of
  ``err_i / (atol_i + rtol max(|y_i|, |y_new,i|))``, per-component ``atol``; step-size prediction of Gustafsson
  (exponent 1/4, safety factor depending on the Newton iterations, factor limits 0.2 and 10);
* output: the collocation polynomial of the step (cubic, the same dense output as scipy's Radau; error of the
  order of the embedded estimate, i.e. of the tolerance) evaluated at the requested output times inside each step;
  the end of the interval is always a step point.

It integrates the reference model's right-hand side :func:`reference_model.kernel.model_rhs` only (called directly
in compiled code, so that numba caches the integrator). One call integrates one interval without discontinuities
(the caller cuts the time line and applies the rate jumps); the Jacobian and the step size are handed back for the
next interval (``reference_model.integrators.IntegratorState``).
"""

from __future__ import annotations

import math

import numpy as np

from reference_model import kernel, linalg
from reference_model.integrators import common
from reference_model.integrators.common import (
    EPS,
    NFEV,
    NJEV,
    NLU,
    NON_FINITE,
    NREJECT,
    NSTEP,
    OK,
    STEP_TOO_SMALL,
    all_finite,
    initial_step,
    rms,
    start,
)
from reference_model.jit_cache import flush_if_changed, njit
from reference_model.kernel import N_RIGID, model_rhs
from reference_model.linalg import lu_factor, lu_solve

#: Radau IIA nodes, error-estimate weights, transformation matrices and dense-output coefficients
_S6 = 6.0**0.5
C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
MU_COMPLEX = 3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0)) - 0.5j * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0))
T = np.array(
    [
        [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
        [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
        [1.0, 1.0, 0.0],
    ]
)
TI = np.array(
    [
        [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
        [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
        [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
    ]
)
P = np.array(
    [
        [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
        [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
        [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0],
    ]
)
NEWTON_MAXITER = 6
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0


@njit(cache=True)
def fd_jacobian(args, t, y, f, atol, rtol):
    """Forward-difference Jacobian ``df/dy`` (n right-hand-side calls); increments ``sqrt(eps) max(|y_j|, atol_j /
    rtol)``, i.e. relative to the size below which the error control no longer distinguishes the component."""
    n = y.size
    J = np.empty((n, n))
    yp = y.copy()
    sq = math.sqrt(EPS)
    for j in range(n):
        d = sq * max(abs(y[j]), atol[j] / rtol)
        yp[j] = y[j] + d
        d = yp[j] - y[j]  # the increment actually represented
        fj = model_rhs(t, yp, args)
        for i in range(n):
            J[i, j] = (fj[i] - f[i]) / d
        yp[j] = y[j]
    return J


@njit(cache=True)
def _newton(args, t, y, h, Z0, scale, tol, Lr, pr, Lc, pc, Ja, faccon):
    """Simplified Newton iterations for the collocation system (stage increments ``Z``, shape (3, n)).

    Returns (converged, iterations, Z, last contraction rate or -1, right-hand-side calls, new faccon)."""
    n = y.size
    W = np.zeros((3, n))
    for i in range(3):
        for j in range(3):
            W[i] += TI[i, j] * Z0[j]
    Z = Z0.copy()
    F = np.empty((3, n))
    dW = np.empty((3, n))
    fr = np.empty(n)
    fc = np.empty(n, dtype=np.complex128)
    mr = MU_REAL / h
    mc = MU_COMPLEX / h
    dW_norm_old = -1.0
    rate = -1.0
    converged = False
    nfev = 0
    k = 0
    fac = max(faccon, EPS) ** 0.8
    for k in range(NEWTON_MAXITER):
        for i in range(3):
            F[i] = model_rhs(t + C[i] * h, y + Z[i], args)
        nfev += 3
        if not all_finite(F):
            break
        for m in range(n):
            fr[m] = TI[0, 0] * F[0, m] + TI[0, 1] * F[1, m] + TI[0, 2] * F[2, m] - mr * W[0, m]
            fc[m] = (
                (TI[1, 0] + 1j * TI[2, 0]) * F[0, m]
                + (TI[1, 1] + 1j * TI[2, 1]) * F[1, m]
                + (TI[1, 2] + 1j * TI[2, 2]) * F[2, m]
                - mc * (W[1, m] + 1j * W[2, m])
            )
        dr = newton_solve(Lr, pr, Ja, mr, fr)
        dc = newton_solve(Lc, pc, Ja, mc, fc)
        s = 0.0
        for m in range(n):
            dW[0, m] = dr[m]
            dW[1, m] = dc[m].real
            dW[2, m] = dc[m].imag
            s += (dr[m] / scale[m]) ** 2 + (dc[m].real / scale[m]) ** 2 + (dc[m].imag / scale[m]) ** 2
        dW_norm = math.sqrt(s / (3 * n))
        if dW_norm_old > 0.0:
            rate = dW_norm / dW_norm_old
            if rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dW_norm > tol:
                break
        W += dW
        for i in range(3):
            Z[i] = T[i, 0] * W[0] + T[i, 1] * W[1] + T[i, 2] * W[2]
        if dW_norm == 0.0:
            converged = True
            break
        if rate > 0.0:
            fac = rate / (1.0 - rate)
        if fac * dW_norm < tol:
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, Z, rate, nfev, fac


@njit(cache=True)
def newton_matrices(J, h):
    """LU factors of ``(mu_r / h) I - J`` and ``(mu_c / h) I - J``, reduced by the modal coordinates.

    The rows of ``a' = adot`` are exact (``kernel.state_derivative``; their difference quotients are exactly 0 and 1),
    so in ``(gamma I - J) x = b`` the modal-coordinate part is ``x_a = (b_a + x_adot) / gamma`` and the rest solves
    the reduced matrix of ``N_RIGID + n_q`` rows (Hairer & Wanner II, IV.8, the second-order structure RADAU5
    offers with M1 = M2 = n_q; :func:`newton_solve`)::

        [gamma I - J_rr    -(J_rv + J_ra / gamma)         ]   rows of q, omega
        [-J_vr              gamma I - J_vv - J_va / gamma ]   rows of adot

    about a sixth of the full LU's work at 4 booms x 4 modes (n = 71 -> 39). Returns the two factorisations and the
    columns ``J[:, a]`` that the solves need (the Jacobian the factors were made from)."""
    n = J.shape[0]
    nq = (n - N_RIGID) // 2
    Ja = J[:, N_RIGID : N_RIGID + nq].copy()
    Lr, pr = _reduced_factor(J, MU_REAL / h, nq)
    Lc, pc = _reduced_factor(J, MU_COMPLEX / h, nq)
    return Lr, pr, Lc, pc, Ja


@njit(cache=True)
def _reduced_factor(J, gamma, nq):
    """LU factors of the reduced Newton matrix of :func:`newton_matrices` (real or complex ``gamma``)."""
    r = N_RIGID
    v = r + nq  # first row / column of adot in J
    m = r + nq
    S = np.zeros((m, m)) + 0.0 * gamma  # real or complex, as gamma
    inv = 1.0 / gamma
    for i in range(m):
        ii = i if i < r else i + nq  # the row of J
        for j in range(r):
            S[i, j] = -J[ii, j]
        for k in range(nq):
            S[i, r + k] = -J[ii, v + k] - J[ii, r + k] * inv
        S[i, i] += gamma
    return lu_factor(S)


@njit(cache=True)
def newton_solve(LU, piv, Ja, gamma, b):
    """Solve ``(gamma I - J) x = b`` from the reduced factors of :func:`newton_matrices` (``Ja = J[:, a]``)."""
    n = b.size
    r = N_RIGID
    nq = (n - r) // 2
    v = r + nq
    rhs = np.empty(r + nq, dtype=b.dtype)
    ba = b[r : r + nq] / gamma
    for i in range(r + nq):
        ii = i if i < r else i + nq
        s = b[ii]
        for k in range(nq):
            s += Ja[ii, k] * ba[k]
        rhs[i] = s
    xs = lu_solve(LU, piv, rhs)
    x = np.empty(n, dtype=xs.dtype)
    for i in range(r):
        x[i] = xs[i]
    for k in range(nq):
        x[v + k] = xs[r + k]
        x[r + k] = (b[r + k] + xs[r + k]) / gamma
    return x


@njit(cache=True)
def _predict_factor(h_abs, h_abs_old, err, err_old):
    if err_old < 0.0 or h_abs_old < 0.0 or err == 0.0:
        mult = 1.0
    else:
        mult = h_abs / h_abs_old * (err_old / err) ** 0.25
    if err == 0.0:
        return MAX_FACTOR
    return min(1.0, mult) * err**-0.25


@njit(cache=True)
def radau_iia(args, t0, y0, t_bound, t_out, rtol, atol, h_abs, J, have_jac, max_step, fixed):
    """Integrate ``y' = model_rhs(t, y, args)`` from ``(t0, y0)`` to ``t_bound`` (> t0) with Radau IIA (order 5).

    ``t_out``: increasing output times in ``[t0, t_bound]``; ``h_abs``: first step to try (<= 0: Hairer's starting
    rule); ``J``: a Jacobian to start from when ``have_jac`` (e.g. the previous interval's), else it is computed.
    ``max_step``: largest step (``fixed``: every step is ``max_step``, accepted without error test; the interval
    end is still a step point).
    Returns ``(status, n_out, Y, t, y, h_next, J, counters)``: ``Y[:n_out]`` the states at ``t_out[:n_out]``
    (all of them when status is OK), ``(t, y)`` where the integration stopped (``t_bound`` when OK), ``h_next`` the
    proposed next step, ``J`` the last Jacobian, ``counters`` (NFEV, NJEV, NLU, NSTEP, NREJECT).
    """
    n = y0.size
    counters, Y, t, y, f, k_out = start(args, t0, y0, t_out)
    if not all_finite(f):
        return NON_FINITE, k_out, Y, t, y, h_abs, J, counters
    if h_abs <= 0.0:
        h_abs = initial_step(args, t, y, f, t_bound, rtol, atol, 3.0)
        counters[NFEV] += 1
    newton_tol = max(10.0 * EPS / rtol, min(0.03, rtol**0.5))
    if not have_jac:
        J = fd_jacobian(args, t, y, f, atol, rtol)
        counters[NFEV] += n
        counters[NJEV] += 1
        current_jac = True
    else:
        current_jac = False
    lu_valid = False
    h_lu = -1.0
    Lr, pr, Lc, pc, Ja = newton_matrices(np.zeros((n, n)), 1.0)
    h_abs_old = -1.0
    err_old = -1.0
    have_sol = False
    Q = np.zeros((n, 3))
    t_old = t
    h_prev = 1.0
    y_old = y.copy()
    faccon = 1.0
    Z0 = np.zeros((3, n))
    while t < t_bound:
        min_step = 10.0 * max(EPS * abs(t), 1e-300)  # ten spacings of t (np.nextafter is not cacheable)
        if fixed or h_abs > max_step:
            h_abs = max_step
            h_abs_old = -1.0
            err_old = -1.0
        elif h_abs < min_step:
            h_abs = min_step
            h_abs_old = -1.0
            err_old = -1.0
        rejected = False
        accepted = False
        while not accepted:
            if h_abs < min_step:
                return STEP_TOO_SMALL, k_out, Y, t, y, h_abs, J, counters
            t_new = t + h_abs
            if t_new >= t_bound or t_bound - t_new < 1e-12 * abs(t_bound):
                t_new = t_bound
            h = t_new - t
            h_abs = h
            if have_sol:  # extrapolate the previous step's collocation polynomial
                for i in range(3):
                    x = (t + C[i] * h - t_old) / h_prev
                    Z0[i] = y_old + Q[:, 0] * x + Q[:, 1] * x * x + Q[:, 2] * x * x * x - y
            else:
                Z0[:] = 0.0
            scale = atol + np.abs(y) * rtol
            converged = False
            n_iter = 0
            rate = -1.0
            Z = Z0
            while not converged:
                if not lu_valid or h_lu != h:
                    Lr, pr, Lc, pc, Ja = newton_matrices(J, h)
                    counters[NLU] += 1
                    lu_valid = True
                    h_lu = h
                converged, n_iter, Z, rate, nf, fac = _newton(
                    args, t, y, h, Z0, scale, newton_tol, Lr, pr, Lc, pc, Ja, faccon
                )
                counters[NFEV] += nf
                if converged:
                    faccon = fac
                else:
                    if current_jac:
                        break
                    J = fd_jacobian(args, t, y, f, atol, rtol)
                    counters[NFEV] += n
                    counters[NJEV] += 1
                    current_jac = True
                    lu_valid = False
            if not converged:
                h_abs *= 0.5
                lu_valid = False
                faccon = 1.0
                counters[NREJECT] += 1
                continue
            y_new = y + Z[2]
            ZE = (E[0] * Z[0] + E[1] * Z[1] + E[2] * Z[2]) / h
            error = newton_solve(Lr, pr, Ja, MU_REAL / h, f + ZE)
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            err = rms(error / scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and err > 1.0:
                error = newton_solve(Lr, pr, Ja, MU_REAL / h, model_rhs(t, y + error, args) + ZE)
                counters[NFEV] += 1
                err = rms(error / scale)
            if fixed:
                accepted = True
            elif not math.isfinite(err) or err > 1.0:
                if math.isfinite(err):
                    fct = _predict_factor(h_abs, h_abs_old, err, err_old)
                    h_abs *= max(MIN_FACTOR, safety * fct)
                else:
                    h_abs *= MIN_FACTOR
                lu_valid = False
                rejected = True
                counters[NREJECT] += 1
            else:
                accepted = True
        recompute_jac = n_iter > 2 and rate > 1e-3
        fct = min(MAX_FACTOR, safety * _predict_factor(h_abs, h_abs_old, err, err_old))
        if not recompute_jac and fct < 1.2:
            fct = 1.0
        f_new = model_rhs(t_new, y_new, args)
        counters[NFEV] += 1
        if recompute_jac:
            J = fd_jacobian(args, t_new, y_new, f_new, atol, rtol)
            counters[NFEV] += n
            counters[NJEV] += 1
            current_jac = True
            lu_valid = False
        else:
            current_jac = False
        counters[NSTEP] += 1
        # dense output of this step: y(t + x h) = y + Q [x, x^2, x^3]
        for m in range(n):
            for j in range(3):
                Q[m, j] = Z[0, m] * P[0, j] + Z[1, m] * P[1, j] + Z[2, m] * P[2, j]
        while k_out < t_out.size and t_out[k_out] <= t_new:
            if t_out[k_out] == t_new:
                Y[k_out] = y_new
            else:
                x = (t_out[k_out] - t) / h
                Y[k_out] = y + Q[:, 0] * x + Q[:, 1] * x * x + Q[:, 2] * x * x * x
            k_out += 1
        have_sol = True
        t_old = t
        h_prev = h
        y_old = y
        h_abs_old = h_abs
        err_old = err
        h_abs = h_abs * fct
        t = t_new
        y = y_new
        f = f_new
    return OK, k_out, Y, t, y, h_abs, J, counters


#: the other modules compiled into this module's cached functions, which numba's cache does not track (jit_cache.py)
COMPILED_IN = (kernel, linalg, common)
flush_if_changed(globals(), "radau5", COMPILED_IN)
