"""The failure contract of both models (docs/trajectory.md, "Model failures").

* An interrupt (KeyboardInterrupt, SystemExit, a signal handler's exception) is never a model failure: it propagates
  unchanged and quickly, also when it arrives while Exudyn's C++ solver runs (where Exudyn would turn it into its own
  ModelError) or inside the reference model's LSODA callback.
* A failure (a diverged solution, an integrator or Newton failure) raises the model's error with ``t_s`` (the time,
  also named in the message) and ``partial`` (the output rows before the failure, schema columns, pitch unwrapped,
  ``attrs`` as a full run).
* Exudyn's Newton absolute tolerance scales with the hub's gyroscopic force J omega^2 (docs/exudyn-model.md,
  Tolerances), so a heavy spinning hub runs and agrees with the reference model.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import threading
import time
import tomllib

import numpy as np
import pytest

import reference_model
import scenarios
from reference_model import ReferenceModelError
from reference_model.model import ReferenceModel
from scenarios import model_interface, trajectory
from scenarios.library import library_paths
from scenarios.schema import Scenario

#: the method whose right-hand side is called from Python (``ReferenceModel.rhs``) and integrated by scipy
LSODA = ["reference.method=LSODA"]
#: the roll-impulse case spun at 1000 theta' about the boom axis: the booms whip out within ~300 s (the literal
#: readings of the paper: roll about the local vertical, the boom axis, and the hub's I22 = 18 along track)
DIVERGING = [
    'attitude.convention="roll_x0_yaw_y_pitch_z"',
    "hub.inertia_kgm2=[1535.0, 18.0, 1535.0]",
    "initial.roll_rate_thetadot=1000",
    "output.step_s=10",
    "exudyn.steps_per_revolution=50",  # a coarse spin step: this only has to diverge, fast
]


class _TerminateRequest(KeyboardInterrupt):
    """Stands in for what a CLI's SIGTERM handler raises (a KeyboardInterrupt subclass)."""


@contextlib.contextmanager
def _sigint_after(delay_s: float):
    """Deliver a real SIGINT to this process after ``delay_s``; the handler raises only while the block runs, so a
    late signal cannot hit the rest of the test session."""
    armed = [True]

    def handler(signum, frame):
        if armed[0]:
            raise KeyboardInterrupt

    old = signal.signal(signal.SIGINT, handler)
    timer = threading.Timer(delay_s, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        yield
    finally:
        armed[0] = False
        timer.cancel()
        timer.join()
        time.sleep(0.01)  # a pending handler runs here, disarmed
        signal.signal(signal.SIGINT, old)


def _assert_partial(partial, scenario: Scenario, t_fail: float, full_attrs: dict) -> None:
    """``partial`` follows the contract: schema columns, rows on the output grid strictly before the failure,
    pitch unwrapped, the attrs keys of a full run."""
    assert partial is not None and len(partial) > 0
    from comparisons.core import registry

    prefix = registry.get(partial.attrs["model"]).column_prefix
    trajectory.validate(partial, extra_prefix=prefix)  # columns and attrs (not the full grid)
    grid = scenario.times_s()
    t = partial.t_s.to_numpy()
    np.testing.assert_allclose(t, grid[: len(t)], rtol=0, atol=1e-9)
    assert t[-1] < t_fail <= t[-1] + scenario.output.step_s + 1e-9
    assert set(partial.attrs) == set(full_attrs)
    assert partial.attrs["model"] == full_attrs["model"]
    assert np.abs(np.diff(partial.pitch_rad.to_numpy())).max() < np.pi  # unwrapped


# ----------------------------------------------------------------------------------------------- reference model


def test_reference_interrupt_in_rhs_propagates(monkeypatch):
    """A KeyboardInterrupt (or SystemExit, or a KeyboardInterrupt subclass such as a SIGTERM handler's) raised in the
    right-hand side that scipy's LSODA calls (``ReferenceModel.rhs``; the method pinned, the compiled integrators call
    the kernel directly) comes out of simulate() unchanged, not as ReferenceModelError."""
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=2000", *LSODA])
    orig = ReferenceModel.rhs
    for exc in (KeyboardInterrupt("test"), SystemExit(3), _TerminateRequest()):
        calls = [0]

        def rhs(self, t, y, exc=exc, calls=calls):
            calls[0] += 1
            if calls[0] == 200:
                raise exc
            return orig(self, t, y)

        monkeypatch.setattr(ReferenceModel, "rhs", rhs)
        with pytest.raises(type(exc)) as info:
            reference_model.simulate(sc)
        assert info.value is exc


def test_reference_interrupt_reported_as_systemerror_is_unwrapped(monkeypatch):
    """A signal handler that raises inside C code can surface as SystemError with the interrupt as its cause: the
    model re-raises the interrupt itself (LSODA pinned: its right-hand side is ``ReferenceModel.rhs``)."""
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=2000", *LSODA])
    orig = ReferenceModel.rhs
    interrupt = KeyboardInterrupt()
    calls = [0]

    def rhs(self, t, y):
        calls[0] += 1
        if calls[0] == 200:
            raise SystemError("<built-in method> returned a result with an exception set") from interrupt
        return orig(self, t, y)

    monkeypatch.setattr(ReferenceModel, "rhs", rhs)
    with pytest.raises(KeyboardInterrupt) as info:
        reference_model.simulate(sc)
    assert info.value is interrupt


def test_reference_sigint_stops_the_run_before_its_end(monkeypatch):
    """A real SIGINT 0.5 s into a run of several seconds (spin_deploy_flexible, 4 modes, 1370 s of model time; auto
    takes the compiled dopri5) stops it with KeyboardInterrupt before its end: the handler runs when the loop is back
    in Python, at the end of the piece of the time line being integrated (1/40 of the run), so the last piece
    started ends before the run's end time. Checked on the model's time line (the pieces handed to the compiled
    integrator, ``reference_model.integrators.integrate``), not on the wall clock of a shared machine."""
    from reference_model import integrators

    reference_model.simulate(scenarios.load("spin_deploy_flexible", overrides=["output.duration_s=5"]))  # numba warm
    sc = scenarios.load("spin_deploy_flexible")
    ends = []
    integrate = integrators.integrate

    def recording(method, args, t0, y0, t_bound, *rest, **kw):
        ends.append(t_bound)
        return integrate(method, args, t0, y0, t_bound, *rest, **kw)

    monkeypatch.setattr(integrators, "integrate", recording)
    with _sigint_after(0.5), pytest.raises(KeyboardInterrupt):
        reference_model.simulate(sc)
    assert ends and max(ends) < sc.times_s()[-1]


def test_reference_divergence_names_boom_and_time_with_partial():
    """The diverging roll case stops where a modal amplitude passes 50 % of the boom length (reference_model.
    DEFLECTION_LIMIT_FRACTION), naming boom and time, with the rows before it as ``partial``."""
    sc = scenarios.load("gg_roll_impulse_fixed_flexible", overrides=[*DIVERGING, "output.duration_s=600"])
    with pytest.raises(ReferenceModelError, match=r"boom 1 \(boom1\) .*diverged\) at t = \d+\.\d+ s") as info:
        reference_model.simulate(sc)
    err = info.value
    assert isinstance(err.t_s, float) and 0.0 < err.t_s <= 600.0
    full = reference_model.simulate(scenarios.load(sc.name, overrides=[*DIVERGING, "output.duration_s=20"]))
    _assert_partial(err.partial, sc, err.t_s, full.attrs)


def test_reference_tail_integration_failure_keeps_partial(monkeypatch):
    """The integration from a piece's last output time to its end (scipy's solve_ivp returns the states at the
    output times only; used when the piece ends between output times) failing also carries the rows computed so
    far. The failure is scipy's (``scipy.integrate.solve_ivp`` reporting one for that call), LSODA pinned."""
    import scipy.integrate

    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=2000", *LSODA])
    real = scipy.integrate.solve_ivp  # 50 s pieces

    def solve_ivp(fun, t_span, y0, **kw):
        sol = real(fun, t_span, y0, **kw)
        if kw.get("t_eval") is None and t_span[0] >= 500.0:  # the tail of the chunk ending at 550 s
            sol.status, sol.message = -1, "forced failure"
        return sol

    monkeypatch.setattr(scipy.integrate, "solve_ivp", solve_ivp)
    with pytest.raises(ReferenceModelError, match=r"forced failure\) at t = 550\.000 s") as info:
        reference_model.simulate(sc)
    err = info.value
    assert err.t_s == pytest.approx(550.0)
    assert err.partial is not None and err.partial.t_s.iloc[-1] == pytest.approx(540.0)
    assert err.partial.attrs["model"] == "reference"


# ----------------------------------------------------------------------------------------------------- Exudyn model

exudyn_only = pytest.mark.exudyn


def _exudyn():
    pytest.importorskip("exudyn")
    return importlib.import_module("exudyn_model")


def _exudyn_segment():
    """The class whose public seams (``Segment.on_step``, the per-step work of Exudyn's pre-step function, and
    ``Segment.set_loads``, the loads of one step) the tests wrap."""
    return importlib.import_module("exudyn_model.segment").Segment


@exudyn_only
@pytest.mark.parametrize("exc_type", [KeyboardInterrupt, SystemExit, _TerminateRequest])
def test_exudyn_interrupt_in_prestep_propagates(monkeypatch, exc_type):
    """An interrupt raised in the pre-step function (where Exudyn would turn it into 'Newton failure') comes out of
    simulate() as the same object, the solver stopped at once (no step after it)."""
    S = _exudyn()
    Segment = _exudyn_segment()
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=2000"])
    orig = Segment.set_loads
    exc = exc_type()
    calls = [0]

    def set_loads(self, *a, **k):
        calls[0] += 1
        if calls[0] == 100:
            raise exc
        return orig(self, *a, **k)

    monkeypatch.setattr(Segment, "set_loads", set_loads)
    with pytest.raises(exc_type) as info:
        S.simulate(sc)
    assert info.value is exc
    assert calls[0] == 100  # the pre-step function was not called again


@exudyn_only
def test_exudyn_interrupt_reported_as_systemerror_is_unwrapped(monkeypatch):
    """A SIGINT handled inside a pybind11 call shows up as 'SystemError: ... returned a result with an exception
    set' with the KeyboardInterrupt as cause (seen with a real SIGINT): the model re-raises the interrupt."""
    S = _exudyn()
    Segment = _exudyn_segment()
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=2000"])
    orig = Segment.set_loads
    interrupt = KeyboardInterrupt()
    calls = [0]

    def set_loads(self, *a, **k):
        calls[0] += 1
        if calls[0] == 100:
            raise SystemError("<built-in method> returned a result with an exception set") from interrupt
        return orig(self, *a, **k)

    monkeypatch.setattr(Segment, "set_loads", set_loads)
    with pytest.raises(KeyboardInterrupt) as info:
        S.simulate(sc)
    assert info.value is interrupt


@exudyn_only
def test_exudyn_interrupt_text_in_model_error_is_an_interrupt():
    """The last resort: Exudyn's ModelError text for a user function that raised KeyboardInterrupt or SystemExit
    (the signal reached Python before the pre-step function's try) is read back as that interrupt."""
    failures = importlib.import_module("exudyn_model.failures")
    text = (
        "Error in Python USER FUNCTION 'CSolverBase::InitializeStep: MainSystem::PreStepUserFunction failed (check "
        "code; check return value)':\nKeyboardInterrupt: <EMPTY MESSAGE>\n\nAt:\n  simulate.py(1): prestep\n"
    )
    assert isinstance(failures.interrupt_in_message(RuntimeError(text)), KeyboardInterrupt)
    exit_text = text.replace("KeyboardInterrupt", "SystemExit")
    assert isinstance(failures.interrupt_in_message(RuntimeError(exit_text)), SystemExit)
    assert failures.interrupt_in_message(RuntimeError(text.replace("KeyboardInterrupt", "ValueError"))) is None
    assert failures.interrupt_in_message(RuntimeError("SolveDynamic terminated")) is None


@exudyn_only
def test_exudyn_sigint_during_solve_stops_quickly(monkeypatch):
    """A real SIGINT sent 0.05 s after the 20th step of a ~3 s Exudyn run (one orbit of the deploying case), while
    Exudyn's solver runs, raises KeyboardInterrupt, not ExudynModelError, and the run stops there: the last step the
    pre-step function saw ends long before the run's end time (measured: the next pre-step call, milliseconds after
    the signal)."""
    S = _exudyn()
    Segment = _exudyn_segment()
    S.simulate(scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=40"]))  # imports
    sc = scenarios.load("gg_pitch_impulse_deploying_flexible")
    seen: list[float] = []
    orig = Segment.on_step

    def on_step(self, mbs, t):
        seen.append(t)
        if len(seen) == 20:  # the solver is running: the signal arrives in its C++ loop or the next pre-step call
            threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
        return orig(self, mbs, t)

    monkeypatch.setattr(Segment, "on_step", on_step)
    with _sigint_after(600.0), pytest.raises(KeyboardInterrupt):  # its handler; the signal comes from the run
        S.simulate(sc)
    assert len(seen) >= 20 and seen[-1] < 0.5 * sc.output.duration_s


@exudyn_only
def test_exudyn_divergence_names_boom_and_time_with_partial():
    """The diverging roll case (run to 51-87 m tip deflections on the 100 m booms before) stops at the first output
    time whose tip deflection passes 50 % of the deployed length (exudyn_model.failures.DEFLECTION_LIMIT_FRACTION),
    naming boom and time, with the rows before it as ``partial``. About 3 s."""
    S = _exudyn()
    sc = scenarios.load("gg_roll_impulse_fixed_flexible", overrides=[*DIVERGING, "output.duration_s=400"])
    expected = r"boom \d \(boom\d\) tip deflection .*diverged\) at t = \d+ s"
    with pytest.raises(S.ExudynModelError, match=expected) as info:
        S.simulate(sc)
    err = info.value
    assert isinstance(err.t_s, float) and 100.0 < err.t_s < 400.0
    p = err.partial
    full = S.simulate(scenarios.load(sc.name, overrides=[*DIVERGING, "output.duration_s=20"]))
    _assert_partial(p, sc, err.t_s, full.attrs)
    defl = np.hypot(p[["boom1_tip_v_m", "boom2_tip_v_m"]].to_numpy(), p[["boom1_tip_w_m", "boom2_tip_w_m"]].to_numpy())
    assert defl.max() <= importlib.import_module("exudyn_model.failures").DEFLECTION_LIMIT_FRACTION * 100.0


@exudyn_only
def test_exudyn_nonfinite_state_is_a_failure(monkeypatch):
    """A non-finite coordinate (checked every step in the pre-step function) stops the run as ExudynModelError at
    that step's start time, with the rows before it."""
    S = _exudyn()
    Segment = _exudyn_segment()
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=400"])
    orig = Segment.on_step

    def prestep(self, mbs, t):
        if t > 200.0:
            u = mbs.systemData.GetODE2Coordinates()
            u[-1] = float("nan")
            mbs.systemData.SetODE2Coordinates(u)
        return orig(self, mbs, t)

    monkeypatch.setattr(Segment, "on_step", prestep)
    with pytest.raises(S.ExudynModelError, match=r"non-finite state .* at t = 2\d\d(\.\d+)? s") as info:
        S.simulate(sc)
    err = info.value
    assert 196.0 <= err.t_s <= 204.0
    assert err.partial is not None and err.partial.t_s.iloc[-1] <= err.t_s


def _big_hub(inertia_kgm2: float, spin_radps: float, duration_s: float) -> Scenario:
    """A 10 m fixed flexible boom (spin_deploy_flexible's boom 1) on a hub of the given inertia spun about z."""
    raw = tomllib.loads(library_paths()["spin_deploy_flexible"].read_text())
    raw["name"] = "big_hub_spin"
    raw["hub"]["inertia_kgm2"] = [inertia_kgm2] * 3
    boom = raw["booms"][0]
    boom.update(length_start_m=10.0, length_final_m=10.0, deploy_rate_mps=0.0, tip_v_initial_fraction=0.0)
    raw["booms"] = [boom]
    raw["initial"] = {"pitch_rate_radps": spin_radps}
    raw["output"] = {"duration_s": duration_s, "step_s": 1.0}
    return Scenario.from_dict(raw)


@exudyn_only
def test_exudyn_heavy_spinning_hub_runs_and_agrees_with_reference():
    """J = 1e9 kg m^2 at 1.1 rad/s failed Newton at t = 1.7 s (residual floor 1.5e-7 to 2e-7 N above the fixed
    1e-7 N tolerance); with the tolerance 1e-14 J omega^2 it runs, and agrees with the reference model:

    * spin rate to 1e-5 relative: measured 4.4e-6, generalized-alpha's error on the hub rotation at 250 steps per
      revolution (the same for a 1e6 kg m^2 hub, whose tolerance is 1.2e-8 N, just above the configured 1e-8 N);
    * tip deflection to 5e-3 m (5e-4 L): measured 3.6e-3 m, the whip the spin step leaves on the boom (9.4e-4 m at
      1000 steps per revolution; the reference model's is 4e-6 m);
    * against the 1e6 kg m^2 hub (both hubs practically infinite for this boom) to 2e-5 m in tip deflection
      (measured 1.7e-6 m): the larger tolerance costs nothing visible.
    """
    S = _exudyn()
    sc = _big_hub(1e9, 1.1, 20.0)
    exu = S.simulate(sc)
    ref = reference_model.simulate(sc)
    settings = exu.attrs["model_settings"]
    F = settings["newton_residual_force_scale_N"]
    assert F == pytest.approx(1e9 * 1.1**2, rel=1e-3)  # J omega_BN^2, omega_BN = 1.1 rad/s + theta'
    assert settings["newton_absolute_tolerance_used"] == pytest.approx(1e-14 * F)
    np.testing.assert_allclose(exu.omega_z_radps, ref.omega_z_radps, rtol=1e-5, atol=0)
    np.testing.assert_allclose(exu.boom1_tip_v_m, ref.boom1_tip_v_m, rtol=0, atol=5e-3)
    light = S.simulate(_big_hub(1e6, 1.1, 20.0))
    light_settings = light.attrs["model_settings"]
    assert light_settings["newton_residual_force_scale_N"] == pytest.approx(1e6 * 1.1**2, rel=1e-3)  # > EA = 1e5 N
    assert light_settings["newton_absolute_tolerance_used"] == pytest.approx(1e-14 * 1e6 * 1.1**2, rel=1e-3)
    np.testing.assert_allclose(exu.boom1_tip_v_m, light.boom1_tip_v_m, rtol=0, atol=2e-5)


@exudyn_only
def test_exudyn_heavy_fast_hub_runs():
    """J = 1e9 kg m^2 at 1.85 rad/s (Newton failure at t = 0.39 s before) runs 5 s; spin rate on the reference to
    1e-5 relative (the spin step's error, as above)."""
    S = _exudyn()
    sc = _big_hub(1e9, 1.85, 5.0)
    np.testing.assert_allclose(S.simulate(sc).omega_z_radps, reference_model.simulate(sc).omega_z_radps, rtol=1e-5)


def test_both_models_have_one_signature():
    """Both models are called the same way: simulate(scenario, *, progress: bool = False) (docs/trajectory.md); each
    also takes its parsed options as a second, optional parameter (``options=None``: its table parsed when none is
    given), which a caller of that form never gives."""
    import inspect

    pytest.importorskip("exudyn")
    import exudyn_model

    sigs = [inspect.signature(m.simulate) for m in (reference_model, exudyn_model)]
    for sig in sigs:
        scenario, *optional, progress = sig.parameters.values()
        assert scenario.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD
        assert progress.name == "progress" and progress.kind is inspect.Parameter.KEYWORD_ONLY
        assert progress.default is False
        assert all(p.name == "options" and p.default is None for p in optional)
    assert issubclass(exudyn_model.ExudynModelError, model_interface.ModelFailure)
    assert issubclass(ReferenceModelError, model_interface.ModelFailure)
