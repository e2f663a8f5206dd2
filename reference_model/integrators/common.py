"""What both compiled integrators share: status codes and counters, the start of an interval, Hairer's starting
step and the RMS norm.

They integrate the reference model's right-hand side :func:`reference_model.kernel.model_rhs`, called directly in
compiled code: numba caches a compiled integrator only with a fixed right-hand side (a function passed as an
argument would make it uncacheable).
"""

from __future__ import annotations

import math

import numpy as np

from reference_model import kernel, linalg
from reference_model.jit_cache import flush_if_changed, njit
from reference_model.kernel import model_rhs

EPS = float(np.finfo(float).eps)

#: status codes of the compiled integrators
OK = 0
STEP_TOO_SMALL = 1
NON_FINITE = 2
STATUS_TEXT = {
    OK: "",
    STEP_TOO_SMALL: "step size became too small",
    NON_FINITE: "non-finite right-hand side at the initial state",
}
#: indices of the counters the compiled integrators return
NFEV, NJEV, NLU, NSTEP, NREJECT = 0, 1, 2, 3, 4


@njit(cache=True)
def rms(x):
    s = 0.0
    for v in x.ravel():
        s += v * v
    return math.sqrt(s / max(x.size, 1))


@njit(cache=True)
def all_finite(x):
    for v in x.ravel():
        if not math.isfinite(v):
            return False
    return True


@njit(cache=True)
def initial_step(args, t0, y0, f0, t_bound, rtol, atol, order):
    """Hairer's starting-step rule (as scipy's ``select_initial_step``) for an error estimate of ``order``."""
    interval = abs(t_bound - t0)
    scale = atol + np.abs(y0) * rtol
    d0 = rms(y0 / scale)
    d1 = rms(f0 / scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = model_rhs(t0 + h0, y0 + h0 * f0, args)
    d2 = rms((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
    return min(100.0 * h0, h1, interval)


@njit(cache=True)
def start(args, t0, y0, t_out):
    """The start both compiled integrators share: a copy of the state, ``f(t0, y0)`` (one call counted), the output
    rows at times ``<= t0``. Returns ``(counters, Y, t, y, f, k_out)``, ``Y`` the output array (len(t_out), n)."""
    counters = np.zeros(5, dtype=np.int64)
    Y = np.empty((t_out.size, y0.size))
    y = y0.copy()
    f = model_rhs(t0, y, args)
    counters[NFEV] += 1
    k_out = 0
    while k_out < t_out.size and t_out[k_out] <= t0:
        Y[k_out] = y
        k_out += 1
    return counters, Y, t0, y, f, k_out


#: the other modules compiled into this module's cached functions, which numba's cache does not track (jit_cache.py)
COMPILED_IN = (kernel, linalg)
flush_if_changed(globals(), "common", COMPILED_IN)
