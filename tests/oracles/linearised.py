"""The reference model linearised about its initial state: its natural frequencies, from a central-difference
Jacobian of its right-hand side. The analytic tests compare them with closed forms (the cantilever's clamped-free
frequencies, the tip bodies' shifts), so the linearisation is written once, here, for all of them."""

from __future__ import annotations

import numpy as np

import scenarios
from reference_model.initial import initial_state
from reference_model.model import ReferenceModel
from reference_model.options import options_of


def linear_frequencies(sc: scenarios.Scenario) -> np.ndarray:
    """Natural frequencies (rad/s) of the model linearised about its initial state (central differences)."""
    model = ReferenceModel(sc, options_of(sc))
    y0 = initial_state(model)
    n = model.n_y
    jac = np.empty((n, n))
    for k in range(n):
        h = 1e-7 * max(1.0, abs(y0[k]))
        dy = np.zeros(n)
        dy[k] = h
        jac[:, k] = (model.rhs(0.0, y0 + dy) - model.rhs(0.0, y0 - dy)) / (2 * h)
    lam = np.linalg.eigvals(jac)
    w = np.sort(np.abs(lam.imag[lam.imag > 1e-6]))
    # the v and w directions share each frequency: take each once, as the mean of its copies. The copies differ by
    # the central-difference Jacobian's noise (measured up to 1.7e-6 relative with the 8-term monomial basis, and
    # changing with h), so they are grouped within 1e-5 relative (the frequencies are a factor > 9 apart), not by
    # rounding, which splits a pair that straddles a rounding step
    groups = np.split(w, np.nonzero(np.diff(w) > 1e-5 * w[1:])[0] + 1)
    return np.array([g.mean() for g in groups])
