"""One run of the reference model: the time line's loop (docs/reference-model.md, section 5).

From the scenario and its parsed options the run builds the model's data once (``model.ReferenceModel``), resolves
the integrator (``method.resolve_method``) and takes the stepper of its hub (``steppers``: free or driven; with
``quasi_static_booms`` the rigid state's, ``quasi_static``, 5.4). It then walks the time line (``timeline``): at
every cut the deployment-rate jump, on every interval between cuts the pieces the stepper integrates, and on every
piece the output rows, the divergence test and the failures (``failures``), until the trajectory (``outputs``) is
complete.
"""

from __future__ import annotations

import time
from itertools import pairwise

import pandas as pd

from reference_model.failures import ReferenceModelError, Stop, deflection_limits, first_divergence
from reference_model.initial import initial_state
from reference_model.method import resolve_method
from reference_model.model import ReferenceModel
from reference_model.options import ReferenceOptions
from reference_model.outputs import EXTRA_PREFIX, extras_columns, output_row, settings, to_frame
from reference_model.quasi_static import QuasiStaticBooms, refuse_quasi_static
from reference_model.steppers import stepper_for
from reference_model.timeline import cuts, output_times, pieces
from scenarios import trajectory as traj_schema
from scenarios.schema import Scenario


def trajectory(scenario: Scenario, options: ReferenceOptions, progress: bool = False) -> pd.DataFrame:
    """The trajectory of ``scenario`` on its output grid (``progress``: a tqdm bar over simulated time, removed when
    done); a failure raises :class:`ReferenceModelError` with ``t_s``, ``state`` and ``partial``."""
    t_wall = time.perf_counter()
    refuse_quasi_static(scenario, options)
    model = ReferenceModel(scenario, options)
    method = resolve_method(scenario, options)
    y0 = initial_state(model)
    stepper = QuasiStaticBooms(model, method, y0) if options.quasi_static_booms else stepper_for(model, method, y0)
    limits = deflection_limits(model)
    times = scenario.times_s()
    t_end = float(times[-1])
    columns = [*extras_columns(model), *stepper.extra_columns]
    model_settings = {**settings(options, method), **stepper.settings}
    rows: list[list[float]] = []
    extras: list[list[float]] = []

    def frame() -> pd.DataFrame:
        return to_frame(model, rows, extras, columns, model_settings, time.perf_counter() - t_wall)

    def failure(reason: str, t_s: float, state) -> ReferenceModelError:
        message = f"reference model, scenario {scenario.name!r}: {reason} at t = {t_s:.3f} s"
        return ReferenceModelError(message, t_s, state, frame() if rows else None)

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=t_end, unit="s", desc=f"reference {scenario.name}", leave=False)
    z = stepper.z0
    try:
        t_done = 0.0
        for seg_start, seg_end in pairwise(cuts(scenario, t_end)):
            if seg_start > 0.0:
                try:
                    z = stepper.rate_jump(seg_start, z)
                except Stop as stop:
                    raise failure(stop.reason, stop.t_s, stop.state) from None
            stepper.begin_interval(seg_start, seg_end)
            for t0, t1 in pieces(seg_start, seg_end, stepper.piece_s):
                after = rows[-1][0] if rows else None
                try:
                    samples = stepper.advance(t0, z, t1, output_times(times, t0, t1, last=t1 >= t_end, after=after))
                except Stop as stop:  # a stepper that cannot go on (quasi_static: the booms' balance failed)
                    raise failure(stop.reason, stop.t_s, stop.state) from None
                n_ok = first_divergence(samples.Z, stepper.a_rows, limits)
                reason = ""
                if n_ok is not None:
                    t_fail = float(samples.t[n_ok])
                    state = stepper.full_state(t_fail, samples.Z[:, n_ok])
                    reason = stepper.divergence_reason(state, limits)
                elif samples.failure:
                    t_fail = samples.t_stop
                    state = stepper.full_state(t_fail, samples.z_stop)
                    reason = f"the integrator failed ({samples.failure})"
                for k in range(samples.t.size if n_ok is None else n_ok):
                    if samples.is_output[k]:
                        t, zk = float(samples.t[k]), samples.Z[:, k]
                        row, extra = output_row(model, t, stepper.full_state(t, zk))
                        rows.append(row)
                        extras.append(extra + stepper.extra_values(t, zk))
                if reason:
                    raise failure(reason, t_fail, state)
                try:
                    z = stepper.end_state(samples, t0, z, t1)
                except Stop as stop:
                    raise failure(stop.reason, stop.t_s, stop.state) from None
                if bar is not None:
                    bar.update(t1 - t_done)
                t_done = t1
    finally:
        if bar is not None:
            bar.close()
    df = frame()
    traj_schema.validate(df, scenario, extra_prefix=EXTRA_PREFIX)
    return df
