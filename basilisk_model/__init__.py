"""Basilisk model of the deploying-boom spacecraft: Basilisk's spacecraft hub with each flexible boom a chain of
rigid links and rotational springs (``SpinningBodyNDOFStateEffector``), docs/basilisk-model.md.

Independent of ``reference_model`` and ``exudyn_model``: it reads only the problem statement in ``scenarios``.
Basilisk itself is imported inside the run (heavy optional dependency, ``pip install bsk==2.12.1``).

Modules: ``options`` (the ``[basilisk]`` table), ``chain`` (a boom as a link chain), ``attitude`` (MRPs, initial
attitude and rates), ``plan`` (the run's plan), ``build`` (the Basilisk simulation), ``modules`` (its two Python
modules), ``outputs`` (rows and frame), ``run`` (the output-time loop).
"""

from __future__ import annotations

import pandas as pd

from basilisk_model.options import CAPABILITIES, TABLE, BasiliskOptions, parse_options
from basilisk_model.outputs import COLUMN_PREFIX
from basilisk_model.plan import make_plan
from basilisk_model.refinements import refinements
from basilisk_model.run import BasiliskModelError, run
from scenarios.model_interface import ModelSpec, RunHints, StudyHooks, package_version
from scenarios.schema import Scenario

__all__ = ["SPEC", "BasiliskModelError", "BasiliskOptions", "parse_options", "simulate"]


def simulate(scenario: Scenario, options: BasiliskOptions | None = None, *, progress: bool = False) -> pd.DataFrame:
    """Run the Basilisk model on the scenario's output grid and return a schema trajectory.

    ``options``: the scenario's parsed ``[basilisk]`` table (None: ``scenario.model_table("basilisk")`` parsed here,
    once). A failure raises :class:`BasiliskModelError` (``t_s``, ``partial``); a scenario the model cannot represent
    (deployment, a hub drive, tip bodies, properties along the material: what ``SPEC.missing`` reports, so the suite
    never runs it) raises ``ValueError`` naming the key; KeyboardInterrupt and SystemExit propagate unchanged.
    """
    opts = parse_options(scenario.model_table(TABLE)) if options is None else options
    return run(make_plan(scenario, opts), progress=progress)


SPEC = ModelSpec(
    name=TABLE,
    version=package_version(),
    description=(
        "Basilisk 2.12 spacecraft hub with lumped booms: chains of rigid links with rotational springs "
        "(SpinningBodyNDOFStateEffector), point-mass gravity, GravityGradientEffector plus per-link tidal loads"
    ),
    parse_options=parse_options,
    simulate=simulate,
    capabilities=CAPABILITIES,
    column_prefix=COLUMN_PREFIX,
    hints=RunHints(source_packages=("basilisk_model",)),
    studies=StudyHooks(refinements=refinements),
)
