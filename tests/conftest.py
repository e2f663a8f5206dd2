"""Shared test helpers (signal analysis and shared problem statements only: no model code lives here)."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

# The CLI's --workers defaults to one Dask worker per core; under pytest-xdist that would start a cluster per test
# on cores the test workers already use, so commands under test run serially unless a test passes --workers (the
# default itself is tested in tests/comparisons/test_prefetch.py with the variable removed).
os.environ.setdefault("XVAL_WORKERS", "0")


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


#: The general-configuration problem both models' conservation tests run (overrides of ``spin_deploy_flexible``):
#: offset attachments, skew booms, a deploying boom deflected in both planes, one stopping at 8 m, a rigid boom,
#: a tumbling hub, gravity off, 150 s.
GENERAL_CONFIGURATION = (
    "orbit.gravity=false",
    "booms.1.attach_m=[0.3, 0.1, -0.2]",
    "booms.1.direction=[1.0, 0.2, 0.1]",
    "booms.1.length_start_m=4.0",
    "booms.1.length_final_m=12.0",
    "booms.1.tip_v_initial_fraction=0.03",
    "booms.1.tip_w_initial_fraction=-0.02",
    "booms.2.attach_m=[-0.2, 0.4, 0.1]",
    "booms.2.length_final_m=8.0",
    "booms.3.rigid=true",
    "booms.4.attach_m=[0.0, -0.3, 0.25]",
    "booms.4.normal=[1.0, 0.0, 1.0]",
    "booms.4.deploy_rate_mps=0.05",
    "initial.roll_rate_radps=0.02",
    "initial.yaw_rate_radps=-0.01",
    "output.duration_s=150.0",
    "output.step_s=1.0",
)


@pytest.fixture
def general_configuration() -> tuple[str, ...]:
    """Overrides of ``spin_deploy_flexible`` for the general configuration (see ``GENERAL_CONFIGURATION``)."""
    return GENERAL_CONFIGURATION


def tool(name: str) -> str | None:
    """The console script ``name`` of the environment running the tests (beside ``sys.executable``, so a
    virtual environment that is not activated is used), else the one on PATH."""
    sibling = Path(sys.executable).with_name(name)
    return str(sibling) if sibling.exists() else shutil.which(name)
