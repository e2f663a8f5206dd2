"""Parametric sweeps on Dask: independent cases, results streamed into a Parquet dataset, resumable.

A sweep spec (TOML, ``docs/sweeps.md``)::

    base = "gg_roll_impulse_fixed_rigid"          # library name or path
    models = ["reference"]                        # or ["reference", "exudyn"]
    set = ["output.duration_orbits=1.0"]          # overrides applied to every case
    [grid]                                        # full factorial over dotted scenario keys
    "initial.roll_rate_thetadot" = [0.25, 0.5, 1.0]
    [sample]                                      # or a seeded Latin-hypercube design
    n = 16
    seed = 1
    ranges = { "booms.*.deploy_rate_mps" = [0.02, 0.5] }
    [outcome]
    large_excursion_deg = 60.0                    # large excursion: |roll| or |yaw| above it (time recorded)
    boundary = "tumbling"                         # the flag refined and contoured: "tumbling" or "large_excursion"
    map = "max_angle_deg"                         # outcome drawn on stability maps
    [refine]                                      # optional: bisect the boundary along one parameter
    parameter = "initial.roll_rate_thetadot"
    tolerance = 0.02
    [check]                                       # optional: run these models at the points that bracket
    models = ["exudyn"]                           # the refined boundary

Every case is one task: load the base scenario with the case's overrides, run one model, extract the
outcomes: the motion class of ``comparisons.core.motion`` (bounded libration or tumbling, with the tumbling time and
the deciding test) and the large-excursion time, plus peaks. A case is identified by a content hash of (scenario
inputs, model, code, outcome definition), and its row is written as ``DIR/results/case-HASH.parquet`` the moment
it finishes: a killed sweep resumes where it stopped and never repeats a finished case;
``pandas.read_parquet(DIR / "results")`` reads the table.
A failing case is a row with ``status = "failed"`` and its reason.

Refinement (:func:`refine_boundary`): adjacent grid points whose boundary flag differs bracket the boundary; each
iteration bisects all brackets at once. The maps are drawn by ``comparisons.studies.stability_map`` (which imports this
package, never the reverse).

The package, one job per module: ``spec`` (the spec and its points), ``cases`` (a case, its run and outcomes),
``store`` (the results folder), ``run`` (running the cases on an executor), ``boundary`` (bisecting the boundary).
"""

from comparisons.studies.sweep.boundary import bisect_boundary, brackets, refine_boundary
from comparisons.studies.sweep.cases import Case, case_overrides, make_case, outcomes, run_case
from comparisons.studies.sweep.run import results_table, run_sweep
from comparisons.studies.sweep.spec import (
    BOUNDARY_FLAGS,
    MAP_OUTCOMES,
    OUTCOMES,
    SweepSpec,
    latin_hypercube,
    load_spec,
    parse_spec,
)
from comparisons.studies.sweep.store import read_results, results_dir

__all__ = [
    "BOUNDARY_FLAGS",
    "MAP_OUTCOMES",
    "OUTCOMES",
    "Case",
    "SweepSpec",
    "bisect_boundary",
    "brackets",
    "case_overrides",
    "latin_hypercube",
    "load_spec",
    "make_case",
    "outcomes",
    "parse_spec",
    "read_results",
    "refine_boundary",
    "results_dir",
    "results_table",
    "run_case",
    "run_sweep",
]
