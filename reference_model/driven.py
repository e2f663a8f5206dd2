"""The reference model with a driven hub (``[hub_drive]``, ``scenarios/hub_drive.py``; docs/reference-model.md,
section "A driven hub").

The hub's attitude is a given function of time, ``q_BN(t) = q_BN(0) (x) (cos theta/2, axis sin theta/2)``, so its
generalised speeds ``omega = theta' axis`` and their rates ``theta'' axis`` are known. The partial velocities of
the boom material with respect to the modal rates do not depend on which speeds are prescribed, so Kane's
equations of the modal rates are the modal rows of the free-hub equations with the prescribed ``omega``,
``omega'`` in them: ``M_aa a'' = f_a + f_U,a U' - M_aw omega'``. Only the modal coordinates are integrated. The
hub rows then give the torque the drive exerts on the hub, ``tau = M_ww omega' + M_wa a'' - f_w - f_U,w U'``
(hub axes), reported as the extra columns ``ref_hub_torque_{x,y,z}_Nm``.
"""

from __future__ import annotations

import importlib
import math
import time

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from reference_model.model import ReferenceModel, material_step_times
from scenarios import trajectory as traj_schema
from scenarios.hub_drive import HubDriveSpec
from scenarios.schema import Scenario

#: extra columns of a driven hub: the drive's torque on the hub, hub axes
TORQUE_COLUMNS = ("ref_hub_torque_x_Nm", "ref_hub_torque_y_Nm", "ref_hub_torque_z_Nm")


def quat_multiply(p: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hamilton product ``p (x) q`` of scalar-first quaternions (the kernel's ``q' = q (x) (0, omega_B) / 2``)."""
    p0, pv = p[0], p[1:]
    q0, qv = q[0], q[1:]
    return np.concatenate(([p0 * q0 - pv @ qv], p0 * qv + q0 * pv + np.cross(pv, qv)))


def prescribed_hub(
    drive: HubDriveSpec, q0: NDArray[np.float64], t: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The driven hub's quaternion ``q_BN``, angular velocity and its rate (hub axes) at time t."""
    theta, rate, acc = drive.angle_rate_accel(t)
    e = drive.axis_B
    dq = np.concatenate(([math.cos(0.5 * theta)], math.sin(0.5 * theta) * e))
    return quat_multiply(q0, dq), rate * e, acc * e


class DrivenHub:
    """Right-hand side, rate jumps and drive torque of the modal coordinates under a prescribed hub rotation."""

    def __init__(self, model: ReferenceModel, drive: HubDriveSpec, y0: NDArray[np.float64]):
        self.model = model
        self.drive = drive
        self.q0 = np.array(y0[0:4], dtype=float)
        self.n_q = model.n_q

    def full_state(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """The free-hub state vector ``[q, omega, a, adot]`` of the modal state ``z = [a, adot]`` at t."""
        q, w, _ = prescribed_hub(self.drive, self.q0, t)
        return np.concatenate((q, w, z))

    def _solve(self, t: float, z: NDArray[np.float64]):
        y = self.full_state(t, z)
        M, f, fU, _, _ = self.model.assemble(t, y)
        _, _, wdot = prescribed_hub(self.drive, self.q0, t)
        add = np.linalg.solve(M[3:, 3:], f[3:] - M[3:, :3] @ wdot) if self.n_q else np.zeros(0)
        return y, M, f, fU, wdot, add

    def rhs(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """``[adot, addot]`` (deployment rates constant between the cuts of the time line)."""
        _, _, _, _, _, add = self._solve(t, z)
        return np.concatenate((z[self.n_q :], add))

    def torque_B(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """The drive's torque on the hub (hub axes) at (t, z)."""
        _, M, f, _, wdot, add = self._solve(t, z)
        return M[:3, :3] @ wdot + M[:3, 3:] @ add - f[:3]

    def rate_jump(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Modal rates after a jump dU of the deployment rates at t: ``M_aa d(adot) = f_U,a dU`` (omega is
        prescribed: the drive takes the impulsive reaction)."""
        m = self.model
        eps = 1e-9 * max(1.0, abs(t))
        dU = np.array([b.spec.profile.rate_at(t + eps) - b.spec.profile.rate_at(t - eps) for b in m.booms])
        if not np.any(dU) or not self.n_q:
            return z
        M, _, fU, _, _ = m.assemble(t, self.full_state(t, z))
        z = z.copy()
        z[self.n_q :] += np.linalg.solve(M[3:, 3:], fU[3:] @ dU)
        return z


def _cuts(scenario: Scenario, drive: HubDriveSpec, t_end: float) -> list[float]:
    cuts = {0.0, t_end}
    for boom in scenario.booms:
        cuts.update(t for t in boom.profile.breakpoints_s if 0.0 < t < t_end)
        cuts.update(t for t in material_step_times(boom) if 0.0 < t < t_end)  # a material step at the exit
    cuts.update(t for t in drive.breakpoints_s if 0.0 < t < t_end)
    return sorted(cuts)


def simulate_driven(scenario: Scenario, progress: bool = False) -> pd.DataFrame:
    """The reference model's trajectory of a scenario with a ``[hub_drive]`` (schema columns, the usual extras and
    the drive torque). A divergence (a modal deflection beyond half the boom length) raises
    ``ReferenceModelError`` with the partial trajectory, as the free-hub model does."""
    # the free-hub driver module (its outputs, frame and failure); the package exports its simulate() under that name
    sim = importlib.import_module("reference_model.simulate")

    t_wall = time.perf_counter()
    drive = scenario.hub_drive
    assert drive is not None
    model = ReferenceModel(scenario)
    opts = model.opts
    dh = DrivenHub(model, drive, sim.initial_state(model))
    times = scenario.times_s()
    t_end = float(times[-1])
    n_q = model.n_q
    z = sim.initial_state(model)[7:].copy()
    atol = np.concatenate((np.full(n_q, opts.atol_deflection_m), np.full(n_q, opts.atol_deflection_rate_mps)))
    defl_limit = np.zeros(n_q)
    for b in model.booms:
        defl_limit[b.q_slice] = sim.DEFLECTION_LIMIT_FRACTION * b.spec.total_length_m
    rows: list[list[float]] = []
    extras: list[list[float]] = []
    torques: list[NDArray[np.float64]] = []

    def frame() -> pd.DataFrame:
        df = sim.to_frame(model, scenario, rows, extras, time.perf_counter() - t_wall)
        tq = np.array(torques, dtype=float).reshape(len(torques), 3)
        for k, c in enumerate(TORQUE_COLUMNS):
            df[c] = tq[:, k]
        df.attrs["model_settings"] = {**df.attrs.get("model_settings", {}), "hub_drive": drive.profile}
        return df

    def record(t: float, zk: NDArray[np.float64]) -> None:
        r, e = sim.output_row(model, t, dh.full_state(t, zk))
        rows.append(r)
        extras.append(e)
        torques.append(dh.torque_B(t, zk))

    # the compiled integrators take the free hub's full state only: a driven hub's modal system uses scipy's LSODA
    # for "auto" (its few coordinates are not the stiff free-hub case auto exists for), and refuses radau5 / dopri5
    if opts.method in sim.COMPILED_METHODS:
        raise sim.ReferenceModelError(
            f"reference.method: {opts.method} integrates the free hub only; a driven hub ([hub_drive]) takes a scipy "
            "method (auto, LSODA, Radau, BDF, DOP853, RK45)",
            0.0,
            np.zeros(0),
            None,
        )
    scipy_method = "LSODA" if opts.method == "auto" else opts.method
    cuts = _cuts(scenario, drive, t_end)
    for seg_start, seg_end in zip(cuts[:-1], cuts[1:]):
        if seg_start > 0.0:
            z = dh.rate_jump(seg_start, z)
        dh.model.set_interval(seg_start, seg_end)  # the deployment's pieces on this interval, ends included
        last = seg_end >= t_end
        mask = (times >= seg_start - 1e-9) & ((times < seg_end - 1e-9) | (last & (times <= seg_end + 1e-9)))
        mask &= times >= (rows[-1][0] + 1e-9 if rows else -1.0)
        t_eval = times[mask]
        if n_q == 0:
            for tk in t_eval:
                record(float(tk), z)
            continue
        sol = solve_ivp(
            dh.rhs,
            (seg_start, seg_end),
            z,
            method=scipy_method,
            t_eval=np.append(t_eval, seg_end) if not t_eval.size or t_eval[-1] < seg_end - 1e-9 else t_eval,
            rtol=opts.rtol,
            atol=atol,
        )
        ys = np.asarray(sol.y, dtype=float).reshape(2 * n_q, -1)
        ts = np.asarray(sol.t, dtype=float)
        reason = "" if sol.status == 0 else f"the integrator failed ({sol.message})"
        bad = ~np.all(np.isfinite(ys), axis=0) | np.any(np.abs(ys[:n_q]) > defl_limit[:, None], axis=0)
        n_ok = int(np.argmax(bad)) if np.any(bad) else ts.size
        if np.any(bad):
            reason = "a modal deflection exceeded 50% of its boom's length (the solution diverged)"
        for k in range(n_ok):
            if np.any(np.abs(ts[k] - t_eval) <= 1e-9 * max(1.0, ts[k])):
                record(float(ts[k]), ys[:, k])
        if reason:
            t_fail = float(ts[n_ok]) if n_ok < ts.size else (float(ts[-1]) if ts.size else seg_start)
            raise sim.ReferenceModelError(
                f"reference model, scenario {scenario.name!r}: {reason} at t = {t_fail:.3f} s",
                t_fail,
                dh.full_state(t_fail, ys[:, min(n_ok, ts.size - 1)]) if ts.size else dh.full_state(t_fail, z),
                frame() if rows else None,
            )
        z = ys[:, -1].copy()
    df = frame()
    traj_schema.validate(df, scenario, extra_prefix=sim.EXTRA_PREFIX)
    return df
