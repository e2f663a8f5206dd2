"""The cable path's run (``exudyn.element = "cable"``): one time line of solver segments from the plan.

The Exudyn system is rebuilt from the exact numpy state at each element split, step change or rate breakpoint: one
``SolveDynamic`` per segment (docs/exudyn-model.md, "Deployment"). Between segments :func:`events.split_and_change_rates
<exudyn_model.events.split_and_change_rates>` splits root elements and applies rate jumps; within one the pre-step
function of :class:`~exudyn_model.segment.Segment` sets the loads and records the output rows. Failures and
interrupts follow docs/exudyn-model.md, "Failures and interrupts".
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict
from typing import Any

import pandas as pd

from exudyn_model.drive import HubDriveJoint
from exudyn_model.events import split_and_change_rates
from exudyn_model.failures import ExudynModelError, interrupt_in_message, solver_failure
from exudyn_model.hub import deployment_at
from exudyn_model.initial import initial_state
from exudyn_model.mesh import split_time_s
from exudyn_model.outputs import OutputRows, trajectory_frame, validate
from exudyn_model.plan import ExudynPlan
from exudyn_model.segment import Segment
from exudyn_model.system import ExudynSystem, ModelState
from exudyn_model.torque import CommandedTorque
from scenarios.model_interface import interrupt_cause


def _solver_settings(exu: Any, plan: ExudynPlan, t0: float, t1: float, n: int, deploying: bool) -> Any:
    """Exudyn's simulation settings of the segment [t0, t1] in n steps."""
    opt = plan.options
    sims = exu.SimulationSettings()
    ti = sims.timeIntegration
    ti.startTime = t0
    ti.endTime = t1
    ti.numberOfSteps = n
    ti.verboseMode = 0
    ti.adaptiveStep = False  # a reduced step would leave the output grid; fail loudly instead
    ti.generalizedAlpha.spectralRadius = opt.spectral_radius
    # one Jacobian per step, its iterations reusing it (docs/performance.md, "Modified Newton at a tighter
    # tolerance"); kept across steps it needs ~8 iterations, slower than full Newton
    ti.newton.useModifiedNewton = opt.modified_newton
    ti.newton.modifiedNewtonJacUpdatePerStep = opt.modified_newton
    # 0.5 (the default): 1.3 Jacobians per step; 0.7: one (options.py)
    ti.newton.modifiedNewtonContractivity = opt.newton_contractivity
    ti.newton.relativeTolerance = opt.newton_relative_tolerance
    ti.newton.absoluteTolerance = plan.newton_absolute_tolerance_N
    ti.reuseConstantMassMatrix = not deploying  # else a changed element length is silently ignored
    sims.solution.file.write = False
    sims.linearSolver.solverType = getattr(exu.LinearSolverType, opt.linear_solver)
    sims.linearSolver.reuseAnalyzedPattern = True  # same sparsity pattern every step of a segment
    return sims


def run(plan: ExudynPlan, *, progress: bool = False) -> pd.DataFrame:
    """Run the cable model of ``plan`` and return its trajectory (schema of scenarios.trajectory).

    ``progress``: show a progress bar over simulated time (tqdm, removed when done). A failure raises
    :class:`~exudyn_model.failures.ExudynModelError` with ``t_s`` and ``partial`` (docs/trajectory.md, "Model
    failures"); a KeyboardInterrupt or SystemExit, also one raised while Exudyn is solving, propagates unchanged.
    """
    import exudyn as exu
    import exudyn.solver as exu_solver

    wall0 = time.perf_counter()
    scenario, opt = plan.scenario, plan.options
    alloc_warning = exu_solver.solverCheckMemoryAllocationsThreshold
    h_plan = plan.steps_s
    out_times = plan.out_times
    dt_out = scenario.output.step_s
    state = initial_state(scenario, opt.elements_per_boom)
    C_NB0 = state.hub.C_NB.copy()  # a driven hub turns from its attitude at t = 0
    drive_joint: HubDriveJoint | None = None
    meshes = state.meshes
    rows = OutputRows()
    n_segments = 0
    n_steps = 0
    t = 0.0
    T_end = plan.t_end_s
    breakpoints = plan.breakpoints_s
    rates = deployment_at(scenario, 0.0).rates_mps  # the rates the model state moves with
    momentum_events: list[dict[str, float]] = []  # each split / rate jump's momentum change before any projection

    def frame() -> pd.DataFrame:
        """The rows so far as a schema frame with its metadata (the whole run, or the partial one of a failure)."""
        settings: dict[str, Any] = asdict(opt)
        settings.update(
            {
                "exudyn_version": exu.__version__,
                "segments": n_segments,
                "steps": n_steps,
                "step_min_s": float(h_plan.min()),
                "step_max_s": float(h_plan.max()),
                "axial_stiffness_used_N": {f"boom{i + 1}": v for i, v in plan.EA.items()},
                "newton_absolute_tolerance_used": plan.newton_absolute_tolerance_N,
                "newton_residual_force_scale_N": plan.newton_force_scale_N,
                "momentum_events": list(momentum_events),
            }
        )
        return trajectory_frame(scenario, rows, settings, time.perf_counter() - wall0)

    def failure(reason: str, t_fail: float, cause: BaseException | None = None, detail: str = "") -> ExudynModelError:
        err = ExudynModelError(
            f"Exudyn model, scenario {scenario.name!r}: {reason} at t = {t_fail:.6g} s{detail}",
            float(t_fail),
            frame() if rows else None,
        )
        err.__cause__ = cause
        return err

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=T_end, unit="s", desc=f"exudyn {scenario.name}", leave=False)

    def on_output(t_out: float) -> None:
        if bar is not None:
            bar.update(t_out - bar.n)

    system = None
    h = float(h_plan[0])
    try:
        while t < T_end - 1e-9 * T_end:
            rates = split_and_change_rates(scenario, state, t, rates, momentum_events, opt.momentum_projection)
            k = min(int(math.floor(t / dt_out + 1e-9)), len(h_plan) - 1)
            h = float(h_plan[k])
            # segment: same step over the following output intervals, up to the next split or rate breakpoint; a
            # segment that starts off the output grid (at a breakpoint) ends at the next output time
            steps_from_output = (t - float(out_times[k])) / h
            on_grid = abs(steps_from_output - round(steps_from_output)) < 1e-6
            k_end = k + 1
            while on_grid and k_end < len(h_plan) and h_plan[k_end] == h:
                k_end += 1
            t_seg = min(float(out_times[k_end]), T_end)
            for m in meshes:
                ts = split_time_s(m)
                if ts < t_seg:
                    t_grid = t + math.ceil((ts - t) / h - 1e-9) * h
                    t_seg = min(t_seg, max(t_grid, t + h))
            next_break = next((tb for tb in breakpoints if tb > t + 1e-9 * max(1.0, t)), math.inf)
            if next_break < t_seg:
                # up to the last output time before the breakpoint on the planned grid, then one short segment to it
                before = out_times[(out_times > t + 1e-9 * max(1.0, t)) & (out_times <= next_break)]
                t_seg = float(before[-1]) if before.size else next_break
            n = max(int(math.ceil((t_seg - t) / h - 1e-6)), 1)
            h = (t_seg - t) / n  # = the planned step unless the segment ends off its grid (a breakpoint)
            deploying = plan.deploying and any(
                not b.profile.is_fixed and b.profile.t_s[0] < t_seg and t < b.profile.t_s[-1] for b in scenario.booms
            )
            try:
                system = ExudynSystem(
                    scenario, ModelState(t, state.hub, meshes), plan.EA, plan.EI, opt.lobatto_axial_integration
                )
                seg = Segment(plan, system, meshes, h, rows, deploying, on_output, t, n)
                if scenario.hub_drive is not None:
                    drive_joint = seg.drive_joint = HubDriveJoint(system, scenario.hub_drive, C_NB0)
                if scenario.hub_torque is not None:
                    CommandedTorque(system, scenario.hub_torque, t, t_seg)
                system.mbs.SetPreStepUserFunction(seg.prestep)
                seg.apply_initial_loads(system.mbs, t)
            except exu.ExudynError as exc:
                raise failure("Exudyn refused the system", t, exc, f": {type(exc).__name__}: {exc}") from exc
            sims = _solver_settings(exu, plan, t, t_seg, n, deploying)
            solver_exc: Exception | None = None
            try:
                # Exudyn warns of "memory allocations in every time step" when they outnumber its Newton iterations,
                # as they do with one Jacobian per step: the loads the pre-step function sets every step, known and
                # harmless (docs/exudyn-model.md, "Time stepping"). Its public threshold
                # (exudyn.solver.solverCheckMemoryAllocationsThreshold) is raised for the call only
                exu_solver.solverCheckMemoryAllocationsThreshold = math.inf if opt.modified_newton else alloc_warning
                system.mbs.SolveDynamic(sims, showHints=False)
            except Exception as exc:  # noqa: BLE001 - Exudyn raises its own SolverError / ModelError / RuntimeError
                solver_exc = exc
            finally:
                exu_solver.solverCheckMemoryAllocationsThreshold = alloc_warning
            # what the pre-step function recorded comes first: it is why the solver stopped
            if seg.interrupt is not None:
                raise seg.interrupt
            if solver_exc is not None:
                interrupt = interrupt_in_message(solver_exc)
                if interrupt is not None:
                    raise interrupt from solver_exc
            seg.finish()  # the rows of the output times still kept; a diverged one is the segment's failure
            if seg.error is not None:
                raise seg.error  # a programming error in the model's per-step code, not a model failure
            t_fail = seg.last_t if math.isfinite(seg.last_t) else t
            if seg.failure is not None:
                raise failure(seg.failure[1], seg.failure[0])
            if seg.exudyn_error is not None:
                exc = seg.exudyn_error
                raise failure("Exudyn error in the pre-step function", t_fail, exc, f": {type(exc).__name__}: {exc}")
            if solver_exc is not None:
                raise failure(
                    f"Exudyn {solver_failure(system.mbs)}",
                    t_fail,
                    solver_exc,
                    f" (segment {t:.6g}-{t_seg:.6g} s, h = {h:.4g} s)",
                )
            t_reached = float(system.mbs.systemData.GetTime())
            if abs(t_reached - t_seg) > 1e-9 * max(1.0, t_seg):
                raise failure("Exudyn stopped early", t_reached, None, f" (segment end {t_seg:.6g} s)")
            state = system.read_state(t_seg, meshes)
            n_segments += 1
            n_steps += n
            t = t_seg
        seg_final = Segment(plan, system, meshes, h, rows, False, on_output)
        seg_final.drive_joint = drive_joint
        if not seg_final.record_final(t) and seg_final.failure is not None:
            raise failure(seg_final.failure[1], seg_final.failure[0])
    except Exception as exc:
        interrupt = interrupt_cause(exc)
        if interrupt is not None:  # an interrupt that some C++ call turned into another exception
            raise interrupt from None
        raise
    finally:
        if bar is not None:
            bar.close()
    if len(rows) != len(out_times):
        raise failure(f"internal: {len(rows)} output rows for {len(out_times)} output times", t)
    df = frame()
    validate(df, scenario)
    return df
