"""Compiled explicit integrator of the reference model: Dormand-Prince 5(4) (``[reference] method = "dopri5"``).

Method (Dormand & Prince 1980; Hairer, Norsett & Wanner, *Solving ODEs I*, section II.5, code DOPRI5; the step logic
follows scipy's ``scipy.integrate.RK45``, the same algorithm in Python, whose tableau is read from it here):

* seven stages with the last one at the new point (first same as last: six right-hand-side calls per step), order 5
  propagated (local extrapolation), the embedded order-4 solution giving the error estimate;
* error control as scipy's ``solve_ivp``: RMS norm of ``err_i / (atol_i + rtol max(|y_i|, |y_new,i|))``, step factor
  ``0.9 err^(-1/5)`` within [0.2, 10], no growth right after a rejected step;
* output: the quartic dense output of the step (scipy's ``P`` coefficients), evaluated at the requested output
  times inside each step; the end of the interval is always a step point.

It suits the runs whose bending vibration is excited above the tolerances anyway (the spinning deployments): every
step then resolves it, so the stability region of an explicit method costs nothing and the fewer right-hand-side
calls per unit of accuracy win over Radau IIA's (docs/reference-model.md 5.3). Like
:mod:`reference_model.integrators.radau5` it integrates the reference model's right-hand side
:func:`reference_model.kernel.model_rhs` only, one interval without discontinuities per call.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import RK45

from reference_model import kernel, linalg
from reference_model.integrators import common
from reference_model.integrators.common import (
    EPS,
    NFEV,
    NON_FINITE,
    NREJECT,
    NSTEP,
    OK,
    STEP_TOO_SMALL,
    all_finite,
    initial_step,
    start,
)
from reference_model.jit_cache import flush_if_changed, njit
from reference_model.kernel import model_rhs

#: the Dormand-Prince tableau (nodes, stage coefficients, weights, error weights, dense-output coefficients)
DP_C = np.ascontiguousarray(RK45.C, dtype=float)
DP_A = np.ascontiguousarray(RK45.A, dtype=float)
DP_B = np.ascontiguousarray(RK45.B, dtype=float)
DP_E = np.ascontiguousarray(RK45.E, dtype=float)
DP_P = np.ascontiguousarray(RK45.P, dtype=float)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 5.0  # the embedded estimate is of order 4


@njit(cache=True)
def _step(args, t, y, f, h, K):
    """One Dormand-Prince step of size h from (t, y) with ``f = f(t, y)``: fills the stages K (7, n) and returns
    ``y_new`` and ``f_new = K[6]``."""
    n = y.size
    K[0] = f
    yt = np.empty(n)
    for s in range(1, 6):
        for m in range(n):
            acc = 0.0
            for j in range(s):
                acc += DP_A[s, j] * K[j, m]
            yt[m] = y[m] + h * acc
        K[s] = model_rhs(t + DP_C[s] * h, yt, args)
    y_new = np.empty(n)
    for m in range(n):
        acc = 0.0
        for j in range(6):
            acc += DP_B[j] * K[j, m]
        y_new[m] = y[m] + h * acc
    K[6] = model_rhs(t + h, y_new, args)
    return y_new, K[6].copy()


@njit(cache=True)
def _error_norm(K, h, y, y_new, rtol, atol):
    n = y.size
    s = 0.0
    for m in range(n):
        e = 0.0
        for j in range(7):
            e += DP_E[j] * K[j, m]
        sc = atol[m] + max(abs(y[m]), abs(y_new[m])) * rtol
        s += (h * e / sc) ** 2
    return math.sqrt(s / max(n, 1))


@njit(cache=True)
def dormand_prince(args, t0, y0, t_bound, t_out, rtol, atol, h_abs, max_step, fixed):
    """Integrate ``y' = model_rhs(t, y, args)`` from ``(t0, y0)`` to ``t_bound`` (> t0) with Dormand-Prince 5(4).

    ``t_out``: increasing output times in ``[t0, t_bound]``; ``h_abs``: first step to try (<= 0: Hairer's starting
    rule); ``max_step``: largest step (``fixed``: every step is ``max_step``, accepted without error test).
    Returns ``(status, n_out, Y, t, y, h_next, counters)`` as :func:`reference_model.integrators.radau5.radau_iia`
    (no Jacobian; counters NFEV, NJEV = 0, NLU = 0, NSTEP, NREJECT).
    """
    n = y0.size
    counters, Y, t, y, f, k_out = start(args, t0, y0, t_out)
    if not all_finite(f):
        return NON_FINITE, k_out, Y, t, y, h_abs, counters
    if h_abs <= 0.0:
        h_abs = initial_step(args, t, y, f, t_bound, rtol, atol, 4.0)
        counters[NFEV] += 1
    K = np.empty((7, n))
    Q = np.empty((n, 4))
    while t < t_bound:
        min_step = 10.0 * max(EPS * abs(t), 1e-300)  # ten spacings of t
        if fixed or h_abs > max_step:
            h_abs = max_step
        rejected = False
        while True:
            if h_abs < min_step:
                return STEP_TOO_SMALL, k_out, Y, t, y, h_abs, counters
            t_new = t + h_abs
            if t_new >= t_bound or t_bound - t_new < 1e-12 * abs(t_bound):
                t_new = t_bound
            h = t_new - t
            h_abs = h
            y_new, f_new = _step(args, t, y, f, h, K)
            counters[NFEV] += 6
            err = _error_norm(K, h, y, y_new, rtol, atol)
            if fixed:
                factor = 1.0
                break
            if math.isfinite(err) and err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                break
            # rejected (also a non-finite stage: the step is cut until it is finite, or below min_step)
            shrink = max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT) if math.isfinite(err) else MIN_FACTOR
            h_abs *= shrink
            rejected = True
            counters[NREJECT] += 1
        counters[NSTEP] += 1
        # dense output of this step: y(t + x h) = y + h Q [x, x^2, x^3, x^4]
        for m in range(n):
            for j in range(4):
                acc = 0.0
                for s in range(7):
                    acc += K[s, m] * DP_P[s, j]
                Q[m, j] = acc
        while k_out < t_out.size and t_out[k_out] <= t_new:
            if t_out[k_out] == t_new:
                Y[k_out] = y_new
            else:
                x = (t_out[k_out] - t) / h
                for m in range(n):
                    Y[k_out, m] = y[m] + h * x * (Q[m, 0] + x * (Q[m, 1] + x * (Q[m, 2] + x * Q[m, 3])))
            k_out += 1
        t = t_new
        y = y_new
        f = f_new
        h_abs = h_abs * factor
    return OK, k_out, Y, t, y, h_abs, counters


#: the other modules compiled into this module's cached functions, which numba's cache does not track (jit_cache.py)
COMPILED_IN = (kernel, linalg, common)
flush_if_changed(globals(), "dopri5", COMPILED_IN)
