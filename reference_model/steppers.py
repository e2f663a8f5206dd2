"""The two ways the reference model advances over a piece of its time line, behind one interface
(:class:`Stepper`) that the run loop (``reference_model.run``) drives:

* :class:`FreeHub`: every generalised speed is integrated, ``y = [q_BN, omega, a, adot]``, by a compiled
  integrator (``radau5``, ``dopri5``) or one of scipy's ``solve_ivp`` methods;
* :class:`DrivenHub` (``[hub_drive]``, docs/reference-model.md section 5a): the hub's rotation is prescribed,
  ``q_BN(t) = q_BN(0) (x) (cos theta/2, axis sin theta/2)``, so only the modal state ``z = [a, adot]`` is
  integrated, by a scipy method. The partial velocities of the boom material with respect to the modal rates do not
  depend on which speeds are prescribed, so its equations are the modal rows of the free hub's with the prescribed
  ``omega``, ``omega'`` in them, ``M_aa a'' = f_a + f_U,a U' - M_aw omega'``; the hub rows then give the torque the
  drive exerts on the hub, ``tau = M_ww omega' + M_wa a'' - f_w`` (hub axes), the extra columns
  ``ref_hub_torque_{x,y,z}_Nm``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy import integrate as scipy_integrate

from reference_model import integrators
from reference_model.failures import DEFLECTION_LIMIT_FRACTION, ReferenceModelError, Stop, divergence_reason
from reference_model.model import ReferenceModel
from reference_model.outputs import EXTRA_PREFIX
from reference_model.timeline import rate_jumps
from scenarios.hub_drive import HubDriveSpec

#: extra columns of a driven hub: the drive's torque on the hub, hub axes
TORQUE_COLUMNS = tuple(f"{EXTRA_PREFIX}hub_torque_{c}_Nm" for c in "xyz")


@dataclass
class Samples:
    """What a stepper computed over one piece ``[t0, t1]``: its states ``Z`` (one column each) at the times ``t``, of
    which ``is_output`` are output rows; ``failure``, when not empty, why the integrator stopped early, and where
    (``t_stop``, the state ``z_stop`` there)."""

    t: NDArray[np.float64]
    Z: NDArray[np.float64]
    is_output: NDArray[np.bool_]
    failure: str
    t_stop: float
    z_stop: NDArray[np.float64]


class Stepper(Protocol):
    """One way of advancing the state ``z`` of a run over the pieces of its time line."""

    #: its state at t = 0
    z0: NDArray[np.float64]
    #: where the modal amplitudes sit in ``z`` (for the divergence test)
    a_rows: slice
    #: the longest piece of an interval between two cuts to integrate in one call (None: the whole interval)
    piece_s: float | None
    #: the stepper's own extra columns, after the model's extras
    extra_columns: tuple[str, ...]
    #: what it adds to the trajectory's ``model_settings``
    settings: dict[str, Any]

    def rate_jump(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """The state after the deployment rates jump at the cut ``t`` (doc 5.2)."""
        ...

    def begin_interval(self, t0: float, t1: float) -> None:
        """Start the interval ``[t0, t1]`` between two cuts."""
        ...

    def advance(self, t0: float, z: NDArray[np.float64], t1: float, t_eval: NDArray[np.float64]) -> Samples:
        """Integrate from ``(t0, z)`` to ``t1``, sampling at the output times ``t_eval``."""
        ...

    def end_state(self, samples: Samples, t0: float, z: NDArray[np.float64], t1: float) -> NDArray[np.float64]:
        """The state at ``t1`` after :meth:`advance` (raises :class:`Stop` when it cannot be had)."""
        ...

    def full_state(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """The model's state vector ``[q, omega, a, adot]`` of ``z`` at t."""
        ...

    def divergence_reason(self, y: NDArray[np.float64], limits: NDArray[np.float64]) -> str:
        """Why the full state ``y`` counts as diverged (``limits``: ``failures.deflection_limits``)."""
        ...

    def extra_values(self, t: float, z: NDArray[np.float64]) -> list[float]:
        """The values of :attr:`extra_columns` at (t, z)."""
        ...


def atol_vector(model: ReferenceModel) -> NDArray[np.float64]:
    """The per-component absolute tolerances of the full state ``[q, omega, a, adot]`` (``[reference] atol_*``)."""
    opts = model.opts
    return np.concatenate(
        (
            np.full(4, opts.atol_attitude),
            np.full(3, opts.atol_rate_radps),
            np.full(model.n_q, opts.atol_deflection_m),
            np.full(model.n_q, opts.atol_deflection_rate_mps),
        )
    )


class FullState:
    """What a stepper whose state is the model's full state ``[q, omega, a, adot]`` shares (:class:`FreeHub`,
    ``quasi_static.QuasiStaticBooms``): the state is the full state, its divergence is the model's test, and it
    writes no extra columns. Needs ``self.model``."""

    model: ReferenceModel
    extra_columns: tuple[str, ...] = ()

    def full_state(self, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        return y

    def divergence_reason(self, y: NDArray[np.float64], limits: NDArray[np.float64]) -> str:
        return divergence_reason(self.model, y, limits)

    def extra_values(self, t: float, y: NDArray[np.float64]) -> list[float]:
        return []


class FreeHub(FullState):
    """The free hub: the full state, in pieces of about 1/40 of the run (a long run shows progress and keeps its
    finished part on failure)."""

    def __init__(self, model: ReferenceModel, method: str, y0: NDArray[np.float64]):
        self.model = model
        self.method = method
        self.compiled = method in integrators.METHODS
        self.atol = atol_vector(model)
        self.z0 = y0
        self.a_rows = slice(7, 7 + model.n_q)
        t_end = float(model.scenario.times_s()[-1])
        self.piece_s = max(t_end / 40.0, model.scenario.output.step_s)
        self.settings: dict[str, Any] = {}
        self.state = integrators.IntegratorState()  # the compiled integrators' step size and Jacobian

    def rate_jump(self, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        """Impulsive change of the generalised speeds where dL/dt jumps: M du = f_Udot dU (doc 5.2)."""
        model = self.model
        dU = rate_jumps(model.scenario.booms, t)
        if not np.any(dU):
            return y
        M, _, fU, _, _ = model.assemble(t, y)
        du = np.linalg.solve(M, fU @ dU)
        y = y.copy()
        y[4:7] += du[:3]
        y[7 + model.n_q :] += du[3:]
        return y

    def begin_interval(self, t0: float, t1: float) -> None:
        self.state.h_abs = 0.0  # a new starting step after a rate jump (the Jacobian is kept)
        self.model.set_interval(t0, t1)

    def advance(self, t0: float, y: NDArray[np.float64], t1: float, t_eval: NDArray[np.float64]) -> Samples:
        """The states at the output times, by the compiled integrator (which also hands back the state where it
        stopped) or by scipy's ``solve_ivp``; a failure names the compiled method."""
        model, rtol = self.model, self.model.opts.rtol
        if self.compiled:
            status, Y, t_stop, y_stop = integrators.integrate(
                self.method, model.arrays, t0, y, t1, t_eval, rtol, self.atol, self.state
            )
            t = np.asarray(t_eval[: len(Y)], dtype=float)
            failure = "" if status == integrators.OK else f"{integrators.STATUS_TEXT[status]}, {self.method}"
            return Samples(t, Y.T.reshape(model.n_y, t.size), np.ones(t.size, bool), failure, t_stop, y_stop)
        sol = scipy_integrate.solve_ivp(
            model.rhs, (t0, t1), y, method=self.method, t_eval=t_eval, rtol=rtol, atol=self.atol
        )
        # with no output time in a piece scipy returns plain lists: normalise the shapes
        t = np.asarray(sol.t, dtype=float)
        Z = np.asarray(sol.y, dtype=float).reshape(model.n_y, t.size)
        failure = "" if sol.status == 0 else sol.message
        t_stop, z_stop = (float(t[-1]), Z[:, -1]) if t.size else (t0, y)
        return Samples(t, Z, np.ones(t.size, bool), failure, t_stop, z_stop)

    def end_state(self, samples: Samples, t0: float, y: NDArray[np.float64], t1: float) -> NDArray[np.float64]:
        """The compiled integrators return the state at ``t1``; scipy's ``solve_ivp`` returns the states at the output
        times only, so the rest of the piece is integrated again from the last of them when that is not ``t1``."""
        if self.compiled:
            return samples.z_stop.copy()
        t, Z = samples.t, samples.Z
        if t.size and abs(t[-1] - t1) < 1e-12 * max(1.0, t1):
            return Z[:, -1].copy()
        start_t = float(t[-1]) if t.size else t0
        start_y = Z[:, -1] if t.size else y
        if t1 - start_t <= 0.0:
            return np.asarray(start_y).copy()
        opts = self.model.opts
        tail = scipy_integrate.solve_ivp(
            self.model.rhs, (start_t, t1), start_y, method=self.method, rtol=opts.rtol, atol=self.atol
        )
        if tail.status != 0:
            raise Stop(f"the integrator failed ({tail.message})", float(tail.t[-1]), tail.y[:, -1])
        return tail.y[:, -1].copy()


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
    """The driven hub: the modal state ``z = [a, adot]``, each interval between two cuts in one ``solve_ivp`` call."""

    extra_columns = TORQUE_COLUMNS
    piece_s = None

    def __init__(self, model: ReferenceModel, method: str, y0: NDArray[np.float64]):
        drive = model.scenario.hub_drive
        assert drive is not None
        if method in integrators.METHODS:
            raise ReferenceModelError(
                f"reference.method: {method} integrates the free hub only; a driven hub ([hub_drive]) takes a scipy "
                "method (auto, LSODA, Radau, BDF, DOP853, RK45)",
                0.0,
                np.zeros(0),
                None,
            )
        self.model = model
        self.method = method
        self.drive = drive
        self.n_q = model.n_q
        self.a_rows = slice(0, self.n_q)
        self.atol = atol_vector(model)[7:]
        self.settings: dict[str, Any] = {"hub_drive": drive.profile}
        self.q0 = np.array(y0[0:4], dtype=float)
        self.z0 = y0[7:].copy()

    def full_state(self, t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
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
        dU = rate_jumps(self.model.scenario.booms, t)
        if not np.any(dU) or not self.n_q:
            return z
        M, _, fU, _, _ = self.model.assemble(t, self.full_state(t, z))
        z = z.copy()
        z[self.n_q :] += np.linalg.solve(M[3:, 3:], fU[3:] @ dU)
        return z

    def begin_interval(self, t0: float, t1: float) -> None:
        self.model.set_interval(t0, t1)  # the deployment's pieces on this interval, ends included

    def advance(self, t0: float, z: NDArray[np.float64], t1: float, t_eval: NDArray[np.float64]) -> Samples:
        """The output times and ``t1`` itself (its state starts the next interval); with no modal coordinate the
        state is the empty ``z`` throughout."""
        if self.n_q == 0:
            k = t_eval.size
            return Samples(t_eval, np.zeros((0, k)), np.ones(k, bool), "", t0, z)
        end = not t_eval.size or t_eval[-1] < t1 - 1e-9
        t_ask = np.append(t_eval, t1) if end else t_eval
        sol = scipy_integrate.solve_ivp(
            self.rhs, (t0, t1), z, method=self.method, t_eval=t_ask, rtol=self.model.opts.rtol, atol=self.atol
        )
        t = np.asarray(sol.t, dtype=float)
        Z = np.asarray(sol.y, dtype=float).reshape(2 * self.n_q, -1)
        is_output = np.arange(t.size) < t_eval.size
        failure = "" if sol.status == 0 else sol.message
        t_stop, z_stop = (float(t[-1]), Z[:, -1]) if t.size else (t0, z)
        return Samples(t, Z, is_output, failure, t_stop, z_stop)

    def end_state(self, samples: Samples, t0: float, z: NDArray[np.float64], t1: float) -> NDArray[np.float64]:
        return samples.Z[:, -1].copy() if self.n_q else z

    def divergence_reason(self, y: NDArray[np.float64], limits: NDArray[np.float64]) -> str:
        """A modal deflection beyond the limit, naming no boom: the driven hub's failure message as users know it
        (tests/cross_model/test_driven_hub.py matches it); the free hub's names the boom
        (``failures.divergence_reason``)."""
        limit = f"{DEFLECTION_LIMIT_FRACTION:.0%}"
        return f"a modal deflection exceeded {limit} of its boom's length (the solution diverged)"

    def extra_values(self, t: float, z: NDArray[np.float64]) -> list[float]:
        return list(self.torque_B(t, z))


def stepper_for(model: ReferenceModel, method: str, y0: NDArray[np.float64]) -> Stepper:
    """The stepper of the model's scenario from the initial state ``y0``: :class:`DrivenHub` with a
    ``[hub_drive]``, else :class:`FreeHub`."""
    hub = DrivenHub if model.scenario.hub_drive is not None else FreeHub
    return hub(model, method, y0)
