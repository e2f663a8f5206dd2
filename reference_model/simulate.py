"""``simulate(scenario) -> Trajectory`` for the reference model.

Integration: scipy's ``solve_ivp`` with error control, asked for the scenario's
output grid; the time line is cut at every deployment start/stop (the rate
jumps there) and the impulsive change of the generalised speeds is applied at
each cut (``docs/reference-model.md`` section 5).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from reference_model import integrators
from reference_model.model import ReferenceModel, material_step_times
from reference_model.options import options_of, wave_constant
from reference_model.shapes import drawing_basis
from scenarios import trajectory as traj_schema
from scenarios.frames import (
    angles_from_dcm,
    dcm_body_from_orbital,
    dcm_from_quaternion,
    euler_rate_matrix,
    quaternion_from_dcm,
)
from scenarios.model_interface import ModelFailure, interrupt_cause
from scenarios.schema import Scenario
from scenarios.shapes import CANTILEVER_BETAS, first_mode_shape

#: a modal deflection beyond this fraction of the boom length leaves the model's validity
DEFLECTION_LIMIT_FRACTION = 0.5
#: the prefix of this model's extra trajectory columns (``ModelSpec.column_prefix``)
EXTRA_PREFIX = "ref_"
#: number of points drawn along each boom in the ``ref_boom{i}_shape{j}_*`` extras
SHAPE_POINTS = 9


class ReferenceModelError(ModelFailure):
    """The integration failed or diverged (docs/trajectory.md, "Model failures").

    ``t_s``: model time of the failure [s] (named in the message as ``at t = ... s``). ``partial``: the trajectory
    of the output times computed before the failure (schema columns and extras, pitch unwrapped, ``attrs`` as a full
    run), None when no output row exists. ``state``: the model's state vector at ``t_s`` (for diagnosis).
    """

    def __init__(self, message: str, t_s: float, state: NDArray[np.float64], partial: pd.DataFrame | None):
        super().__init__(message, t_s, partial)
        self.state = state


def initial_omega_B(sc: Scenario) -> NDArray[np.float64]:
    """The hub's inertial angular velocity at t = 0, hub axes: the scenario's rates of its attitude angles (their
    convention) plus the orbital frame's rate theta'(0) about the orbit normal."""
    ini = sc.initial
    conv = sc.attitude.convention
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv)
    thetadot = float(sc.orbit.kepler.true_anomaly_rate_radps(0.0))
    rates = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    E = euler_rate_matrix(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv)
    return E @ rates + C_BO @ np.array([0.0, 0.0, thetadot])


def initial_state(model: ReferenceModel) -> NDArray[np.float64]:
    """State at t = 0 from the scenario's attitude and rates (angles of its attitude convention) and initial boom
    deflections (the tip fraction, also when given as a first-mode coordinate; docs/conventions.md)."""
    sc = model.scenario
    ini = sc.initial
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, sc.attitude.convention)
    C_ON = model.orbit.dcm_orbital_from_inertial(0.0)
    y = np.zeros(model.n_y)
    y[0:4] = quaternion_from_dcm(C_BO @ C_ON)
    y[4:7] = initial_omega_B(sc)
    for b in model.booms:
        if not b.flexible:
            continue
        B = model.basis
        L0 = float(b.spec.profile.length_at(0.0))
        U0 = b.spec.profile.rate_at(0.0)
        shape, _ = first_mode_shape(B.xi)
        a = np.concatenate(
            (
                B.project(b.spec.tip_v_initial_fraction * L0 * shape),
                B.project(b.spec.tip_w_initial_fraction * L0 * shape),
            )
        )
        # zero transverse material velocity relative to the hub: phi.adot = -xi_dot phi'.a
        xid = U0 * (1.0 - B.xi) / L0
        n = b.n
        adot = np.concatenate((B.project(-xid * (B.dphi @ a[:n])), B.project(-xid * (B.dphi @ a[n:]))))
        y[7 + b.q_slice.start : 7 + b.q_slice.stop] = a
        y[7 + model.n_q + b.q_slice.start : 7 + model.n_q + b.q_slice.stop] = adot
    return y


def _extras_columns(model: ReferenceModel) -> list[str]:
    cols = []
    for b in model.booms:
        i = b.index + 1
        for d in ("v", "w"):
            cols += [f"ref_boom{i}_a{d}{k + 1}_m" for k in range(b.n)]
        for j in range(SHAPE_POINTS):
            cols += [f"ref_boom{i}_shape{j}_{c}_m" for c in "xyz"]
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
        extras += list(_shape_points(model, b, L, a[b.q_slice]).ravel())
    H = model.angular_momentum_N(t, y)
    return row + list(H), extras


def _shape_points(model: ReferenceModel, b: Any, L: float, a: NDArray[np.float64]) -> NDArray[np.float64]:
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


COMPILED_METHODS = integrators.METHODS
#: ``auto`` (docs/reference-model.md, section 5.3, measured over the library on the 2-core machine): radau5 when the
#: stiffness ratio (radians turned by the stiffest modelled bending mode over the run) exceeds this (stiff booms)
AUTO_STIFFNESS_RATIO = 1.0e5
#: ... else dopri5 when the hub spins: its initial inertial rate is this many orbital rates theta'(0) or more (the
#: spinning deployments: 0.05-0.1 rad/s, > 100 theta'; the gravity-gradient cases stay at 2 theta' or below). The
#: deployment then excites the bending above the tolerances and every accurate step resolves it: dopri5 was 1.7-2.9x
#: faster than the better of radau5 and LSODA on all 7 such library scenarios
AUTO_SPIN_RATE_THETADOT = 10.0
#: ... else radau5 when the modelled frequency spread (beta_n / beta_1)^2 reaches this: 6.3 with 2 modes per
#: direction, 17.5 with 3, 34.4 with 4 (the gravity-gradient cases with 4 modes: radau5 steps over their quiet high
#: modes, 2.3-4.3x faster than LSODA and 1.3-8.6x faster than dopri5). No library scenario has 3 modes; 20 puts them
#: with the 2-mode cases. Otherwise (and for all-rigid scenarios) LSODA.
AUTO_FREQUENCY_SPREAD = 20.0


def _highest_beta(scenario: Scenario) -> float:
    """beta_n L of the highest modelled clamped-free mode (n = ``modes_per_direction``), (2n - 1) pi / 2 beyond the
    tabulated roots."""
    n = options_of(scenario).modes_per_direction
    return CANTILEVER_BETAS[n - 1] if n <= len(CANTILEVER_BETAS) else (2 * n - 1) * np.pi / 2.0


def stiffness_ratio(scenario: Scenario) -> float:
    """Radians turned by the highest modelled bending mode over the run, ``max_booms int omega_n(L(t)) dt`` with the
    cantilever frequency ``omega_n = (beta_n / L)^2 sqrt(EI / rho)`` of the highest mode at the deployed length:
    the number of steps an explicit method would need, against the slow motion sampled on the output grid; 0 for
    all-rigid scenarios (docs/reference-model.md, section 5.3)."""
    beta = _highest_beta(scenario)
    times = scenario.times_s()
    t = np.unique(np.concatenate([times, *[np.asarray(b.profile.t_s, dtype=float) for b in scenario.booms]]))
    t = t[(t >= 0.0) & (t <= times[-1])]
    ratio = 0.0
    for b in scenario.booms:
        if b.rigid:
            continue
        L = np.array([b.profile.length_at(tk) for tk in t], dtype=float)
        omega = (beta / L) ** 2 * wave_constant(b)  # conservative along a varying material (options.wave_constant)
        # exact for piecewise-linear L(t): int (beta/L)^2 dt = beta^2 dt / (L0 L1) per piece
        dt = np.diff(t)
        ratio = max(ratio, float(np.sum(omega[:-1] * L[:-1] / L[1:] * dt)))
    return ratio


def frequency_spread(scenario: Scenario) -> float:
    """``(beta_n / beta_1)^2``: the highest modelled cantilever frequency of a boom over its first, the same at every
    length (n = ``modes_per_direction``; docs/reference-model.md, section 5.3)."""
    return (_highest_beta(scenario) / CANTILEVER_BETAS[0]) ** 2


def spin_rate_ratio(scenario: Scenario) -> float:
    """The hub's initial inertial rate over the orbital rate theta'(0) (docs/reference-model.md, section 5.3)."""
    return float(np.linalg.norm(initial_omega_B(scenario)) / scenario.orbit.kepler.true_anomaly_rate_radps(0.0))


def resolve_method(scenario: Scenario) -> str:
    """The integrator a run uses: ``[reference] method``, with ``auto`` resolved by :func:`stiffness_ratio`,
    :func:`spin_rate_ratio` and :func:`frequency_spread` (the constants above; LSODA for all-rigid scenarios)."""
    method = options_of(scenario).method
    if method != "auto":
        return method
    ratio = stiffness_ratio(scenario)
    if ratio == 0.0:
        return "LSODA"
    if ratio > AUTO_STIFFNESS_RATIO:
        return "radau5"
    if spin_rate_ratio(scenario) >= AUTO_SPIN_RATE_THETADOT:
        return "dopri5"
    return "radau5" if frequency_spread(scenario) >= AUTO_FREQUENCY_SPREAD else "LSODA"


class _Chunk:
    """A compiled integration's result in the shape the caller reads from ``solve_ivp``."""

    def __init__(self, status: int, t: NDArray[np.float64], Y: NDArray[np.float64], t_stop: float, y_stop):
        self.status = status
        self.message = integrators.STATUS_TEXT[status]  # the caller names the method
        self.t = t
        self.y = Y.T
        self.t_stop = t_stop
        self.y_stop = y_stop


def _compiled_chunk(
    model: ReferenceModel, t0: float, y0, t1: float, t_eval, rtol: float, atol, state, method: str
) -> _Chunk:
    status, Y, t_stop, y_stop = integrators.integrate(method, model.arrays, t0, y0, t1, t_eval, rtol, atol, state)
    return _Chunk(status, np.asarray(t_eval[: len(Y)], dtype=float), Y, t_stop, y_stop)


def _breakpoints(scenario: Scenario, t_end: float) -> list[float]:
    """Where the right-hand side jumps: the deployment breakpoints (the rate jumps), and the times at which a step
    of a boom's material reaches the exit (the momentum flux rho(L) U^2 of the emerging material jumps there,
    docs/reference-model.md 10.3)."""
    cuts = {0.0, t_end}
    for boom in scenario.booms:
        cuts.update(t for t in boom.profile.breakpoints_s if 0.0 < t < t_end)
        cuts.update(t for t in material_step_times(boom) if 0.0 < t < t_end)
    if scenario.hub_torque is not None:  # the torque jumps or kinks at its entries (doc 4.8)
        cuts.update(t for t in scenario.hub_torque.breakpoints_s if 0.0 < t < t_end)
    return sorted(cuts)


def _apply_rate_jump(model: ReferenceModel, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Impulsive change of the generalised speeds where dL/dt jumps: M du = f_Udot dU (doc 5.2)."""
    eps = 1e-9 * max(1.0, abs(t))
    dU = np.array([b.spec.profile.rate_at(t + eps) - b.spec.profile.rate_at(t - eps) for b in model.booms])
    if not np.any(dU):
        return y
    M, _, fU, _, _ = model.assemble(t, y)
    du = np.linalg.solve(M, fU @ dU)
    y = y.copy()
    y[4:7] += du[:3]
    y[7 + model.n_q :] += du[3:]
    return y


def _simulate(scenario: Scenario, progress: bool) -> pd.DataFrame:
    t_wall = time.perf_counter()
    model = ReferenceModel(scenario)
    opts = model.opts
    times = scenario.times_s()
    t_end = float(times[-1])
    cuts = _breakpoints(scenario, t_end)
    y = initial_state(model)
    rows: list[list[float]] = []
    extras: list[list[float]] = []
    atol = np.concatenate(
        (
            np.full(4, opts.atol_attitude),
            np.full(3, opts.atol_rate_radps),
            np.full(model.n_q, opts.atol_deflection_m),
            np.full(model.n_q, opts.atol_deflection_rate_mps),
        )
    )
    defl_limit = np.zeros(model.n_q)
    for b in model.booms:
        defl_limit[b.q_slice] = DEFLECTION_LIMIT_FRACTION * b.spec.total_length_m

    # chunks of about 1/40 of the run let a long run show progress and keep its finished part on failure
    chunk = max(t_end / 40.0, scenario.output.step_s)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=t_end, unit="s", desc=f"reference {scenario.name}", leave=False)

    def frame(k_rows: int) -> pd.DataFrame:
        return to_frame(model, scenario, rows[:k_rows], extras[:k_rows], time.perf_counter() - t_wall)

    method = resolve_method(scenario)
    compiled = method in COMPILED_METHODS
    state = integrators.IntegratorState()
    try:
        t_done = 0.0
        for seg_start, seg_end in zip(cuts[:-1], cuts[1:]):
            if seg_start > 0.0:
                y = _apply_rate_jump(model, seg_start, y)
            state.h_abs = 0.0  # a new starting step after a rate jump (the Jacobian is kept)
            model.set_interval(seg_start, seg_end)
            t0 = seg_start
            while t0 < seg_end - 1e-12 * max(1.0, seg_end):
                t1 = min(seg_end, t0 + chunk)
                last = t1 >= t_end
                mask = (times >= t0 - 1e-9) & ((times < t1 - 1e-9) | (last & (times <= t1 + 1e-9)))
                mask &= times >= (rows[-1][0] + 1e-9 if rows else -1.0)
                # an output time a few ulp before a chunk start (a breakpoint's float sum) is the chunk start itself:
                # scipy refuses t_eval outside t_span
                t_eval = np.clip(times[mask], t0, t1)
                if compiled:
                    sol = _compiled_chunk(model, t0, y, t1, t_eval, opts.rtol, atol, state, method)
                else:
                    sol = solve_ivp(model.rhs, (t0, t1), y, method=method, t_eval=t_eval, rtol=opts.rtol, atol=atol)
                # with no output time in a chunk scipy returns plain lists: normalise the shapes
                sol.t = np.asarray(sol.t, dtype=float)
                sol.y = np.asarray(sol.y, dtype=float).reshape(model.n_y, sol.t.size)
                n_ok = sol.t.size
                reason = ""
                if sol.status != 0:
                    reason = f"the integrator failed ({sol.message}{f', {method}' if compiled else ''})"
                    t_fail = float(sol.t_stop) if compiled else (float(sol.t[-1]) if n_ok else t0)
                bad = ~np.all(np.isfinite(sol.y), axis=0)
                if model.n_q:
                    bad |= np.any(np.abs(sol.y[7 : 7 + model.n_q]) > defl_limit[:, None], axis=0)
                if np.any(bad):
                    n_ok = int(np.argmax(bad))
                    t_fail = float(sol.t[n_ok])
                    reason = _divergence_reason(model, sol.y[:, n_ok], defl_limit)
                for k in range(n_ok):
                    r, e = output_row(model, float(sol.t[k]), sol.y[:, k])
                    rows.append(r)
                    extras.append(e)
                if reason:
                    raise ReferenceModelError(
                        f"reference model, scenario {scenario.name!r}: {reason} at t = {t_fail:.3f} s",
                        t_fail,
                        sol.y[:, n_ok] if sol.t.size > n_ok else (sol.y_stop if compiled else y),
                        frame(len(rows)) if rows else None,
                    )
                if compiled:
                    y = sol.y_stop.copy()
                else:
                    try:
                        y = _final_state(model, sol, t0, t1, y, opts, atol, scenario.name)
                    except ReferenceModelError as exc:
                        exc.partial = frame(len(rows)) if rows else None
                        raise
                if bar is not None:
                    bar.update(t1 - t_done)
                t_done = t1
                t0 = t1
    finally:
        if bar is not None:
            bar.close()
    df = frame(len(rows))
    traj_schema.validate(df, scenario, extra_prefix=EXTRA_PREFIX)
    return df


def simulate(scenario: Scenario, *, progress: bool = False) -> pd.DataFrame:
    """Run the reference model on the scenario's output grid and return a schema trajectory.

    ``progress``: show a progress bar over simulated time (tqdm, removed when done). A failure raises
    :class:`ReferenceModelError` with ``t_s`` and ``partial`` (docs/trajectory.md, "Model failures"); a
    KeyboardInterrupt or SystemExit propagates unchanged.
    """
    try:
        _refuse_unmodelled(scenario)
        if scenario.hub_drive is not None:  # a prescribed hub rotation: only the modal coordinates are integrated
            from reference_model.driven import simulate_driven

            return simulate_driven(scenario, progress)
        return _simulate(scenario, progress)
    except Exception as exc:
        interrupt = interrupt_cause(exc)
        if interrupt is not None:  # an interrupt that a compiled callee reported as another exception
            raise interrupt from None
        raise


def _refuse_unmodelled(scenario: Scenario) -> None:
    """Refuse what the model does not represent rather than run it wrong: a tip body with J_y != J_z on a flexible
    boom (capability ``asymmetric_tip_inertia_on_flexible_booms``, not declared; docs/reference-model.md, section
    9.4). The comparisons never run such a scenario (not applicable); this guards a direct call."""
    for i, b in enumerate(scenario.booms):
        if not b.rigid and b.tip_inertia_kgm2[1] != b.tip_inertia_kgm2[2]:
            raise ReferenceModelError(
                f"booms[{i + 1}].tip_inertia_kgm2: a tip body with J_y != J_z ({b.tip_inertia_kgm2[1]:g}, "
                f"{b.tip_inertia_kgm2[2]:g}) on a flexible boom is not modelled (the body turns with the tip slope, "
                "which carries J_y = J_z only: docs/reference-model.md, section 9.4); rigid = true, or J_y = J_z",
                0.0,
                np.zeros(0),
                None,
            )


def _divergence_reason(model: ReferenceModel, y: NDArray[np.float64], defl_limit: NDArray[np.float64]) -> str:
    """Why the state ``y`` counts as diverged, naming the boom."""
    if not np.all(np.isfinite(y)):
        return "non-finite state (the solution diverged)"
    a = np.abs(y[7 : 7 + model.n_q])
    for b in model.booms:
        sl = b.q_slice
        if sl.stop > sl.start and np.any(a[sl] > defl_limit[sl]):
            return (
                f"boom {b.index + 1} ({b.spec.name}) modal deflection {a[sl].max():.4g} m exceeds"
                f" {DEFLECTION_LIMIT_FRACTION:.0%} of its length {b.spec.total_length_m:.4g} m (the solution diverged)"
            )
    return f"a boom deflection exceeded {DEFLECTION_LIMIT_FRACTION:.0%} of its length (the solution diverged)"


def _final_state(model, sol, t0, t1, y0, opts, atol, name: str) -> NDArray[np.float64]:
    """State at the chunk end; t_eval may not include it, so integrate from the last output if needed.

    A failure raises ReferenceModelError without ``partial``; the caller adds it."""
    if sol.t.size and abs(sol.t[-1] - t1) < 1e-12 * max(1.0, t1):
        return sol.y[:, -1].copy()
    start_t = float(sol.t[-1]) if sol.t.size else t0
    start_y = sol.y[:, -1] if sol.t.size else y0
    if t1 - start_t <= 0.0:
        return np.asarray(start_y).copy()
    method = resolve_method(model.scenario)
    tail = solve_ivp(model.rhs, (start_t, t1), start_y, method=method, rtol=opts.rtol, atol=atol)
    if tail.status != 0:
        raise ReferenceModelError(
            f"reference model, scenario {name!r}: the integrator failed ({tail.message}) at t = {tail.t[-1]:.3f} s",
            float(tail.t[-1]),
            tail.y[:, -1],
            None,
        )
    return tail.y[:, -1].copy()


def to_frame(model: ReferenceModel, scenario: Scenario, rows, extras, wall_s: float) -> pd.DataFrame:
    n_b = len(model.booms)
    cols = [
        "t_s",
        "orbit_fraction",
        "roll_rad",
        "yaw_rad",
        "pitch_rad",
        "omega_x_radps",
        "omega_y_radps",
        "omega_z_radps",
    ]
    for i in range(1, n_b + 1):
        cols += traj_schema.boom_columns(i)
    cols += ["H_x_Nms", "H_y_Nms", "H_z_Nms"]
    df = pd.DataFrame(np.array(rows, dtype=float).reshape(len(rows), len(cols)), columns=cols)
    if len(df):
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    ex_cols = _extras_columns(model)
    ex = pd.DataFrame(np.array(extras, dtype=float).reshape(len(extras), len(ex_cols)), columns=ex_cols)
    df = pd.concat([df, ex], axis=1)
    settings = {
        "modes_per_direction": model.opts.modes_per_direction,
        "shape_functions": model.opts.shape_functions,
        "foreshortening": model.opts.foreshortening,
        "cm_shift": model.opts.cm_shift,
        "offsets": model.opts.offsets,
        "rtol": model.opts.rtol,
        "atol_attitude": model.opts.atol_attitude,
        "atol_rate_radps": model.opts.atol_rate_radps,
        "atol_deflection_m": model.opts.atol_deflection_m,
        "atol_deflection_rate_mps": model.opts.atol_deflection_rate_mps,
        "method": model.opts.method,
        "method_used": resolve_method(scenario),
        "quadrature_points": model.opts.quadrature_points,
    }
    df.attrs.update(traj_schema.metadata(scenario, "reference", settings, wall_s))
    return df
