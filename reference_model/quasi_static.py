"""Quasi-static booms (``[reference] quasi_static_booms = true``, docs/reference-model.md 5.4): a reduction of the
reference model for booms far stiffer than every forcing, offered as an option whose error against the full model is
measured (``benchmarks/bench_quasi_static.py``, ``tests/reference/test_reference_quasi_static.py``), never a default.

The modal coordinates are not integrated. Only the rigid state ``[q_BN, omega]`` is, by a scipy method; at every
right-hand side the booms' deflection ``a`` is the static balance of their elastic rows (4.6) at the current rigid
state, the singular perturbation at leading order in ``(omega_forcing / omega_1)^2``: the modal accelerations and
rates are dropped (``adot = addot = 0``), and

    omega' = M_ww^-1 f_w(a),     EI_d K a_d / L^3 = g_a(a) - M_aw omega'(a)

with ``g_a = f_a + EI K a / L^3`` the elastic rows' loads (centrifugal, Coriolis of deployment, Euler, tidal,
foreshortening stiffening). The balance is solved by the fixed-point iteration on the bending stiffness
``a <- a + (EI K / L^3)^-1 (f_a(a) - M_aw omega'(a))``, which contracts as the loads' stiffness over the bending
stiffness, ~ (omega / omega_1)^2; it stops when every step is below 1e-3 of the deflection's error scale
(``atol_deflection_m + rtol |a|``) and fails with :class:`QuasiStaticFailure` (the run's ``ReferenceModelError``)
when it does not contract (a step larger than :data:`MAX_CONTRACTION` of the one before, or
:data:`MAX_ITERATIONS` iterations): the booms are then not stiff enough for the reduction.

A deployment-rate jump (5.2) moves the static deflection (the Coriolis load ``2 rho omega U`` jumps with ``U``); the
full model's jump ``M du = f_U dU`` conserves ``H`` (the impulse is internal), so here ``omega`` after the jump is
the one whose ``H`` with the new static deflection equals ``H`` before it (an outer solution: the vibration the jump
excites in the full model is what the reduction leaves out).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import integrate as scipy_integrate

from reference_model import integrators
from reference_model.failures import Stop
from reference_model.method import QUASI_STATIC_METHOD
from reference_model.model import ReferenceModel
from reference_model.options import ReferenceOptions
from reference_model.steppers import FullState, Samples, atol_vector, quat_multiply
from reference_model.timeline import rate_jumps
from scenarios.schema import Scenario
from scenarios.shapes import CANTILEVER_BETAS
from scenarios.tables import ScenarioError

#: the fixed point fails when a step is larger than this fraction of the one before (its contraction factor, ~
#: (omega / omega_1)^2 for the spin's loads; at 0.5 the reduction's own error, of that order, is no reference)
MAX_CONTRACTION = 0.5
#: ... or when it has not converged after this many iterations
MAX_ITERATIONS = 40
#: the reduction's validity, checked at every balance: ``(omega_f / omega_1)^2`` at most this for every flexible boom,
#: with ``omega_1 = beta_1^2 sqrt(EI_min / rho) / L^2`` its first cantilever frequency at its length and ``omega_f =
#: 2 max(|omega|, theta')`` the fastest forcing the booms see (the spin's loads turn with the hub at |omega|, the
#: tidal field at twice the hub's rate relative to the local vertical); the reduction's leading-order error is of
#: that order. The fixed point alone does not test it: the in-plane loads of a spin stiffen the booms by only 0.19
#: Omega^2 net (doc 5a), so it contracts even for booms spun near their first frequency
MAX_FREQUENCY_RATIO2 = 1.0e-2
#: converged: every step below this fraction of the deflection's error scale atol_deflection_m + rtol |a|
CONVERGED = 1e-3
KEY = "reference.quasi_static_booms"


class QuasiStaticFailure(Stop):
    """The static balance of the booms did not converge: they are not stiff enough for ``quasi_static_booms``."""


def refuse_quasi_static(scenario: Scenario, options: ReferenceOptions) -> None:
    """Refuse, naming the key, what the reduction does not handle (ScenarioError, the CLI's exit 2): a driven hub,
    the compiled integrators (they integrate the full state), initial deflections (a free vibration is not
    quasi-static), tip bodies and properties along the material (not validated here)."""
    if not options.quasi_static_booms:
        return
    if scenario.hub_drive is not None:
        raise ScenarioError(f"{KEY}: a driven hub ([hub_drive]) is not supported by the quasi-static booms")
    if options.method in integrators.METHODS:
        raise ScenarioError(
            f"reference.method: {options.method} integrates the full state; {KEY} = true integrates the rigid state "
            f"with a scipy method (auto: {QUASI_STATIC_METHOD}, LSODA, Radau, BDF, DOP853, RK45)"
        )
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        where = f"booms[{i + 1}]"
        if b.tip_v_initial_fraction != 0.0 or b.tip_w_initial_fraction != 0.0:
            raise ScenarioError(
                f"{where}.tip_v/w_initial_fraction: an initial deflection starts a free vibration, which {KEY} = true "
                "does not represent (its deflection is the static balance at every instant)"
            )
        if b.tip_mass_kg != 0.0 or any(j != 0.0 for j in b.tip_inertia_kgm2):
            raise ScenarioError(f"{where}.tip_mass_kg / tip_inertia_kgm2: tip bodies are not supported by {KEY} = true")
        if b.distribution is not None:
            raise ScenarioError(
                f"{where}.distribution: properties along the material are not supported by {KEY} = true"
            )


class QuasiStaticBooms(FullState):
    """The stepper of ``quasi_static_booms = true`` (``steppers.Stepper``): the run's state is the full state
    ``[q, omega, a, adot]`` with ``a`` slaved to the static balance and ``adot = 0``; only ``[q, omega]`` is
    integrated (scipy ``solve_ivp``), and ``a`` is re-solved at every right-hand side and every sample, warm-started
    from the last balance."""

    def __init__(self, model: ReferenceModel, method: str, y0: NDArray[np.float64]):
        self.model = model
        self.method = QUASI_STATIC_METHOD if method == "auto" else method
        self.n_q = model.n_q
        self.atol = atol_vector(model)[:7]
        self.z0 = y0.copy()
        self.a_rows = slice(7, 7 + model.n_q)
        t_end = float(model.scenario.times_s()[-1])
        self.piece_s = max(t_end / 40.0, model.scenario.output.step_s)
        self.settings: dict[str, Any] = {}
        self._a = y0[7 : 7 + model.n_q].copy()  # the last balance: the next one's start
        K_inv = np.linalg.inv(model.basis.stiffness)
        self._K_inv = K_inv
        self.iterations = 0  # balance iterations over the run (diagnostics)
        self.balances = 0
        self.contraction_max = 0.0  # the largest measured contraction factor of the fixed point
        self.ratio2_max = 0.0  # the largest (omega_f / omega_1)^2 met (MAX_FREQUENCY_RATIO2)
        # beta_1^2 sqrt(EI_min / rho) per boom (0: rigid), omega_1 = this / L^2
        self._wave = [
            CANTILEVER_BETAS[0] ** 2
            * math.sqrt(min(b.spec.bending_stiffness_v_Nm2, b.spec.bending_stiffness_w_Nm2) / b.spec.density_kgpm)
            if b.flexible
            else 0.0
            for b in model.booms
        ]
        kep = model.scenario.orbit.kepler  # the orbital rate at perigee, its largest
        r_p = kep.semi_latus_rectum_m / (1.0 + kep.eccentricity)
        self._orbit_rate = math.sqrt(kep.mu_m3ps2 * kep.semi_latus_rectum_m) / r_p**2

    def _full(self, q, w, a) -> NDArray[np.float64]:
        return np.concatenate((q, w, a, np.zeros(self.n_q)))

    def _stiffness_step(self, t: float, r: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(EI K / L^3)^-1 r`` per boom and direction (uniform booms: ``refuse_quasi_static``)."""
        out = np.zeros_like(r)
        Ls = self.model.lengths(t)
        for b in self.model.booms:
            if not b.flexible:
                continue
            n, o, L = b.n, b.q_slice.start, Ls[b.index]
            for d, EI in enumerate((b.spec.bending_stiffness_v_Nm2, b.spec.bending_stiffness_w_Nm2)):
                sl = slice(o + d * n, o + (d + 1) * n)
                out[sl] = (L**3 / EI) * (self._K_inv @ r[sl])
        return out

    def _check_separation(self, t: float, q: NDArray[np.float64], w: NDArray[np.float64]) -> None:
        """:class:`QuasiStaticFailure` when a flexible boom's first frequency is not far above the forcing
        (:data:`MAX_FREQUENCY_RATIO2`); the largest ratio of the run in :attr:`ratio2_max`."""
        w_f = 2.0 * max(float(np.linalg.norm(w)), self._orbit_rate)
        Ls = self.model.lengths(t)
        for b, c in zip(self.model.booms, self._wave, strict=True):
            if c == 0.0:
                continue
            ratio2 = (w_f * Ls[b.index] ** 2 / c) ** 2
            self.ratio2_max = max(self.ratio2_max, ratio2)
            if ratio2 > MAX_FREQUENCY_RATIO2:
                raise QuasiStaticFailure(
                    f"{KEY}: boom {b.index + 1} ({b.spec.name}) is not stiff enough for the quasi-static reduction: "
                    f"(omega_f / omega_1)^2 = {ratio2:.3g} > {MAX_FREQUENCY_RATIO2:g} (forcing omega_f = 2 |omega| = "
                    f"{w_f:.3g} rad/s, first bending frequency omega_1 = {c / Ls[b.index] ** 2:.3g} rad/s at L = "
                    f"{Ls[b.index]:.4g} m); run the full model ({KEY} = false)",
                    t,
                    self._full(q, w, self._a),
                )

    def balance(self, t: float, q: NDArray[np.float64], w: NDArray[np.float64]):
        """The static deflection ``a`` at (t, q, omega) and the hub's ``omega'`` there; :class:`QuasiStaticFailure`
        when the fixed point does not contract."""
        model, opts, nq = self.model, self.model.opts, self.n_q
        self._check_separation(t, q, w)
        a = self._a.copy()
        step_before = np.inf
        for k in range(MAX_ITERATIONS):
            y = self._full(q, w, a)
            M, f, _, _, _ = model.assemble(t, y)
            wdot = np.linalg.solve(M[:3, :3], f[:3])
            if nq == 0:
                return a, wdot
            step = self._stiffness_step(t, f[3:] - M[3:, :3] @ wdot)
            a_new = a + step
            size = float(np.max(np.abs(step)))
            if not np.all(np.isfinite(a_new)):
                break
            self.iterations += 1
            if np.all(np.abs(step) <= CONVERGED * (opts.atol_deflection_m + opts.rtol * np.abs(a_new))):
                self._a = a_new
                self.balances += 1
                return a_new, wdot
            if k >= 1 and step_before > 0.0:
                ratio = size / step_before
                self.contraction_max = max(self.contraction_max, ratio)
                if ratio > MAX_CONTRACTION:
                    raise QuasiStaticFailure(
                        f"{KEY}: the booms' static balance does not contract (a fixed-point step {ratio:.3g} times "
                        f"the one before, above {MAX_CONTRACTION}): the booms are not stiff enough for the "
                        "quasi-static reduction (their first bending frequency is not far above the forcing); "
                        f"run the full model ({KEY} = false)",
                        t,
                        self._full(q, w, a),
                    )
            step_before = size
            a = a_new
        raise QuasiStaticFailure(
            f"{KEY}: the booms' static balance did not converge in {MAX_ITERATIONS} iterations (the booms are not "
            f"stiff enough for the quasi-static reduction); run the full model ({KEY} = false)",
            t,
            self._full(q, w, a),
        )

    def rhs(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """``[q', omega']`` of the rigid state ``x = [q, omega]`` with the booms in static balance."""
        q, w = x[0:4], x[4:7]
        _, wdot = self.balance(t, q, w)
        qdot = 0.5 * quat_multiply(q, np.concatenate(([0.0], w)))
        return np.concatenate((qdot, wdot))

    def slaved(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The full state of the rigid state ``x`` at t: the static deflection, zero modal rates."""
        a, _ = self.balance(t, x[0:4], x[4:7])
        return self._full(x[0:4], x[4:7], a)

    def rate_jump(self, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        """The rates jump at the cut t: ``omega`` after it is the one whose ``H`` with the static deflection of the
        new rates equals ``H`` before it (the full model's jump conserves ``H``, doc 5.2; its modal-rate jump is the
        vibration the reduction leaves out)."""
        model, opts = self.model, self.model.opts
        if not np.any(rate_jumps(model.scenario.booms, t)):
            return y
        _, _, _, H_before, _ = model.assemble(t, y)  # the interval before the cut: the rates before it
        eps = 1e-9 * max(1.0, abs(t))
        model.set_interval(t, t + 2.0 * eps)  # the rates after the cut (begin_interval sets the next interval)
        q, w = y[0:4].copy(), y[4:7].copy()
        for _ in range(MAX_ITERATIONS):
            a, _ = self.balance(t, q, w)
            M, _, _, H, _ = model.assemble(t, self._full(q, w, a))
            dw = np.linalg.solve(M[:3, :3], H_before - H)
            w = w + dw
            if np.all(np.abs(dw) <= CONVERGED * (opts.atol_rate_radps + opts.rtol * np.abs(w))):
                a, _ = self.balance(t, q, w)
                return self._full(q, w, a)
        raise QuasiStaticFailure(
            f"{KEY}: the hub rate after the deployment-rate jump did not converge", t, self._full(q, w, a)
        )

    def begin_interval(self, t0: float, t1: float) -> None:
        self.model.set_interval(t0, t1)

    def advance(self, t0: float, y: NDArray[np.float64], t1: float, t_eval: NDArray[np.float64]) -> Samples:
        """The full states (deflection slaved) at the output times and at ``t1``; a balance that fails raises
        :class:`QuasiStaticFailure` (a ``Stop``: the run's ``ReferenceModelError`` with the rows before it)."""
        self._a = y[7 : 7 + self.n_q].copy()
        end = not t_eval.size or t_eval[-1] < t1 - 1e-9
        t_ask = np.append(t_eval, t1) if end else t_eval
        sol = scipy_integrate.solve_ivp(
            self.rhs, (t0, t1), y[:7], method=self.method, t_eval=t_ask, rtol=self.model.opts.rtol, atol=self.atol
        )
        t = np.asarray(sol.t, dtype=float)
        X = np.asarray(sol.y, dtype=float).reshape(7, t.size)
        Z = np.zeros((self.model.n_y, t.size))
        for k in range(t.size):
            Z[:, k] = self.slaved(float(t[k]), X[:, k])
        is_output = np.arange(t.size) < t_eval.size
        failure = "" if sol.status == 0 else sol.message
        t_stop, z_stop = (float(t[-1]), Z[:, -1]) if t.size else (t0, y)
        return Samples(t, Z, is_output, failure, t_stop, z_stop)

    def end_state(self, samples: Samples, t0: float, y: NDArray[np.float64], t1: float) -> NDArray[np.float64]:
        return samples.Z[:, -1].copy()
