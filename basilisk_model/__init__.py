"""Basilisk model of the deploying-boom spacecraft: Basilisk's spacecraft hub with each flexible boom a chain of
rigid links and rotational springs (``SpinningBodyNDOFStateEffector``), docs/basilisk-model.md.

Independent of ``reference_model`` and ``exudyn_model``: it reads only the problem statement in ``scenarios``.
Basilisk itself is imported inside :func:`simulate` (heavy optional dependency, ``pip install bsk==2.12.1``).
"""

from __future__ import annotations

from basilisk_model.options import CAPABILITIES, BasiliskOptions, parse_options
from basilisk_model.refinements import refinements
from basilisk_model.simulate import BasiliskModelError, NotApplicableError, simulate
from scenarios.model_interface import ModelSpec

__version__ = "0.1.0"

SPEC = ModelSpec(
    name="basilisk",
    version=__version__,
    description=(
        "Basilisk 2.12 spacecraft hub with lumped booms: chains of rigid links with rotational springs "
        "(SpinningBodyNDOFStateEffector), point-mass gravity, GravityGradientEffector plus per-link tidal loads"
    ),
    simulate=simulate,
    capabilities=CAPABILITIES,
    max_booms=None,
    parse_options=parse_options,
    column_prefix="bsk_",
    source_packages=("basilisk_model",),
    refinements=refinements,
)

__all__ = ["SPEC", "BasiliskModelError", "BasiliskOptions", "NotApplicableError", "parse_options", "simulate"]
