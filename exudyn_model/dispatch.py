"""The model's entry point: the boom element chosen by ``exudyn.element`` (docs/exudyn-model.md).

``"cable"`` (default): ``exudyn_model.simulate.simulate``, ANCF cables with deployment; ``"beam3d"``:
``exudyn_model.beam3d.simulate_beam3d``, ObjectBeamGeometricallyExact for anisotropic fixed-length booms.
"""

from __future__ import annotations

import pandas as pd

from exudyn_model import beam3d
from exudyn_model import simulate as cable
from exudyn_model.options import options_of
from scenarios.schema import Scenario


def simulate(scenario: Scenario, *, progress: bool = False) -> pd.DataFrame:
    """Run the Exudyn model of ``scenario`` with the element its ``[exudyn]`` table selects (see
    :func:`exudyn_model.simulate.simulate` for the contract)."""
    if options_of(scenario).element == "beam3d":
        return beam3d.simulate_beam3d(scenario, progress=progress)
    return cable.simulate(scenario, progress=progress)
