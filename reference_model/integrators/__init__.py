"""The reference model's compiled integrators: Radau IIA (``radau5``) and Dormand-Prince 5(4) (``dopri5``).

:func:`integrate` runs one of them, by its ``[reference] method`` name, over one interval of the time line without
discontinuities; :class:`IntegratorState` carries the step size (and radau5's Jacobian) from one interval to the
next. Both integrate the model's compiled right-hand side :func:`reference_model.kernel.model_rhs` and nothing
else (numba caches them only with a fixed right-hand side).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from reference_model.integrators import dopri5, radau5
from reference_model.integrators.common import OK, STATUS_TEXT
from reference_model.kernel import ModelArrays

__all__ = ["METHODS", "OK", "STATUS_TEXT", "IntegratorState", "integrate"]

#: the ``[reference] method`` names of the compiled integrators
METHODS = ("radau5", "dopri5")


@dataclass
class IntegratorState:
    """What one :func:`integrate` call hands to the next interval of the same run: the proposed step size (0: choose
    one), radau5's last Jacobian, and the counters summed over the run (NFEV, NJEV, NLU, NSTEP, NREJECT of
    ``integrators.common``)."""

    h_abs: float = 0.0
    jacobian: NDArray[np.float64] | None = None
    counters: NDArray[np.int64] | None = None

    def add(self, counters: NDArray[np.int64]) -> None:
        self.counters = counters.copy() if self.counters is None else self.counters + counters


def integrate(
    method: str,
    args: ModelArrays,
    t0: float,
    y0: NDArray[np.float64],
    t_bound: float,
    t_out: NDArray[np.float64],
    rtol: float,
    atol: NDArray[np.float64],
    state: IntegratorState,
    max_step: float = np.inf,
    fixed: bool = False,
) -> tuple[int, NDArray[np.float64], float, NDArray[np.float64]]:
    """One interval of the reference model (``args``: ``ReferenceModel.arrays``) with the compiled ``method``
    (:data:`METHODS`), carrying the step size and radau5's Jacobian in ``state``. ``fixed``: constant steps
    ``max_step`` without error control (for convergence-order studies).

    Returns ``(status, Y, t, y)``: the states at the first ``len(Y)`` output times and where the integration
    stopped (``t_bound`` when ``status == OK``; :data:`STATUS_TEXT` says why otherwise)."""
    common = (float(t0), np.ascontiguousarray(y0, dtype=float), float(t_bound),
              np.ascontiguousarray(t_out, dtype=float), float(rtol), np.ascontiguousarray(atol, dtype=float),
              float(state.h_abs))  # fmt: skip
    if method == "radau5":
        n = y0.size
        have = state.jacobian is not None and state.jacobian.shape == (n, n)
        J = state.jacobian if have else np.zeros((n, n))
        status, n_out, Y, t, y, h_next, J, counters = radau5.radau_iia(
            args, *common, J, have, float(max_step), bool(fixed)
        )
        state.jacobian = J
    elif method == "dopri5":
        status, n_out, Y, t, y, h_next, counters = dopri5.dormand_prince(args, *common, float(max_step), bool(fixed))
    else:
        raise ValueError(f"{method!r} is not a compiled integrator ({', '.join(METHODS)})")
    state.h_abs = float(h_next)
    state.add(counters)
    return int(status), Y[:n_out], float(t), y
