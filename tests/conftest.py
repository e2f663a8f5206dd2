"""Shared test helpers (signal analysis only: no model code lives here)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import least_squares


def fit_sinusoids(t: np.ndarray, y: np.ndarray, n: int) -> np.ndarray:
    """Frequencies (rad/s, ascending) of the ``n`` strongest sinusoids in ``y(t)``.

    FFT peaks give the start; a least-squares fit of ``c + sum A_k cos(w_k t) + B_k sin(w_k t)``
    refines them far below the FFT bin width.
    """
    y = np.asarray(y, float) - np.mean(y)
    dt = t[1] - t[0]
    pad = 16 * len(y)
    spec = np.abs(np.fft.rfft(y * np.hanning(len(y)), pad))
    freqs = 2 * np.pi * np.fft.rfftfreq(pad, dt)
    guesses = []
    work = spec.copy()
    width = max(3, int(pad / len(y)) * 3)
    for _ in range(n):
        k = int(np.argmax(work[1:])) + 1
        guesses.append(freqs[k])
        work[max(0, k - width) : k + width] = 0.0

    def residual(p: np.ndarray) -> np.ndarray:
        w = p[:n]
        basis = [np.ones_like(t)]
        for wk in w:
            basis += [np.cos(wk * t), np.sin(wk * t)]
        X = np.column_stack(basis)
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        return X @ coef - y

    sol = least_squares(residual, np.array(guesses), x_scale=np.array(guesses) * 1e-3 + 1e-12, xtol=1e-14, ftol=1e-14)
    return np.sort(sol.x)


@pytest.fixture
def sinusoid_fit():
    return fit_sinusoids
