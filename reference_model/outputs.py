"""What the reference model writes: a state's output row (the schema's columns and the ``ref_`` extras) and the
trajectory frame with its attrs (docs/trajectory.md)."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from reference_model.model import BoomModel, ReferenceModel
from reference_model.options import ReferenceOptions
from reference_model.shapes import drawing_basis
from scenarios import trajectory as traj_schema
from scenarios.frames import angles_from_dcm, dcm_from_quaternion

#: the prefix of this model's extra trajectory columns (``ModelSpec.column_prefix``)
EXTRA_PREFIX = "ref_"
#: number of points drawn along each boom in the ``ref_boom{i}_shape{j}_*`` extras
SHAPE_POINTS = 9


def extras_columns(model: ReferenceModel) -> list[str]:
    """The extra columns of every run (``EXTRA_PREFIX``): each boom's modal amplitudes and its deformed line."""
    cols = []
    for b in model.booms:
        i = b.index + 1
        for d in ("v", "w"):
            cols += [f"{EXTRA_PREFIX}boom{i}_a{d}{k + 1}_m" for k in range(b.n)]
        for j in range(SHAPE_POINTS):
            cols += [f"{EXTRA_PREFIX}boom{i}_shape{j}_{c}_m" for c in "xyz"]
    return cols


def output_row(model: ReferenceModel, t: float, y: NDArray[np.float64]) -> tuple[list[float], list[float]]:
    """Schema columns (pitch still wrapped) and extras of one state."""
    q, w, a, adot = model.unpack(y)
    C_BN = dcm_from_quaternion(q)
    C_BO = C_BN @ model.orbit.dcm_orbital_from_inertial(t).T
    roll, yaw, pitch = angles_from_dcm(C_BO, model.scenario.attitude.convention)
    row = [t, t / model.orbit.period_s, float(roll), float(yaw), float(pitch), *w]
    extras: list[float] = []
    Ls = model.lengths(t)
    for b in model.booms:
        L = Ls[b.index]
        if b.flexible:
            n = b.n
            ai = a[b.q_slice]
            tip_v, tip_w = float(model.basis.tip @ ai[:n]), float(model.basis.tip @ ai[n:])
            extras += list(ai)
        else:
            tip_v = tip_w = 0.0
        row += [L, tip_v, tip_w]
        extras += list(shape_points(model, b, L, a[b.q_slice]).ravel())
    H = model.angular_momentum_N(t, y)
    return row + list(H), extras


def shape_points(model: ReferenceModel, b: BoomModel, L: float, a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Deformed boom line at xi = j / (SHAPE_POINTS - 1) (hub axes, from O_0), foreshortening included."""
    xi = np.linspace(0.0, 1.0, SHAPE_POINTS)
    pts_b = np.zeros((SHAPE_POINTS, 3))
    pts_b[:, 0] = L * xi
    if b.flexible:
        n = b.n
        phi, G = drawing_basis(model.opts.shape_functions, n, SHAPE_POINTS)
        pts_b[:, 1] = phi @ a[:n]
        pts_b[:, 2] = phi @ a[n:]
        if model.opts.foreshortening:  # u_f = (1/2L) sum_d a_d^T G(xi) a_d, doc eq. 2.5
            pts_b[:, 0] -= (G @ a[:n] @ a[:n] + G @ a[n:] @ a[n:]) / (2.0 * L)
    return b.attach_B + pts_b @ b.C_Bb.T


def settings(options: ReferenceOptions, method_used: str) -> dict[str, Any]:
    """The trajectory's ``model_settings``: the options in their order, with the integrator the run used after the
    ``method`` asked for."""
    out: dict[str, Any] = {}
    for key, value in asdict(options).items():
        out[key] = value
        if key == "method":
            out["method_used"] = method_used
    return out


def to_frame(
    model: ReferenceModel,
    rows: list[list[float]],
    extras: list[list[float]],
    extra_columns: list[str],
    model_settings: dict[str, Any],
    wall_s: float,
) -> pd.DataFrame:
    """The trajectory of the rows written so far: the schema's columns (pitch unwrapped), then ``extra_columns``
    (:func:`extras_columns` and a stepper's own), ``attrs`` from ``scenarios.trajectory.metadata``."""
    scenario = model.scenario
    cols = traj_schema.row_columns(len(model.booms))  # the order output_row builds
    df = pd.DataFrame(np.array(rows, dtype=float).reshape(len(rows), len(cols)), columns=cols)
    if len(df):
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    ex = pd.DataFrame(np.array(extras, dtype=float).reshape(len(extras), len(extra_columns)), columns=extra_columns)
    df = pd.concat([df, ex], axis=1)
    df.attrs.update(traj_schema.metadata(scenario, "reference", model_settings, wall_s))
    return df
