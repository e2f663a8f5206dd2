"""The Basilisk model's convergence parameters (``StudyHooks.refinements``, used by ``xval converge``)."""

from __future__ import annotations

from basilisk_model.options import OPTION_RANGES, TABLE, BasiliskOptions, parse_options
from scenarios.model_interface import Refinement
from scenarios.schema import Scenario


def refinements(scenario: Scenario, options: BasiliskOptions | None = None) -> list[Refinement]:
    """Links per boom (half, the scenario's, double; at most 64) and the time step (the step limits x 2, 1, 1/2).

    The step study scales both step limits, ``step_s`` and ``max_step_fastest_mode`` (the latter capped at 2.5, RK4's
    stable range), so the step actually taken changes whichever limit is active. ``options``: the scenario's parsed
    options (None: parsed here)."""
    opts = parse_options(scenario.model_table(TABLE)) if options is None else options
    n = opts.links_per_boom
    n_max = int(OPTION_RANGES["links_per_boom"][1])
    points = [
        Refinement("basilisk links", float(k), (f"basilisk.links_per_boom={k}",))
        for k in sorted({max(1, n // 2), n, min(n_max, 2 * n)})
    ]
    s_lo, s_hi = OPTION_RANGES["step_s"][:2]
    m_lo, m_hi = OPTION_RANGES["max_step_fastest_mode"][:2]
    for f in (2.0, 1.0, 0.5):
        points.append(
            Refinement(
                "basilisk time step",
                1.0 / f,
                (
                    f"basilisk.links_per_boom={n}",
                    f"basilisk.step_s={min(s_hi, max(s_lo, opts.step_s * f))!r}",
                    f"basilisk.max_step_fastest_mode={min(m_hi, max(m_lo, opts.max_step_fastest_mode * f))!r}",
                ),
            )
        )
    return points
