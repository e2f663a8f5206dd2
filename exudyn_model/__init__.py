"""Exudyn model of the deploying-boom spacecraft: ANCF cable booms on a rigid hub (docs/exudyn-model.md).

Independent of ``reference_model``: it reads only the problem statement in ``scenarios``. Exudyn itself is
imported inside :func:`simulate` (heavy optional dependency).
"""

from exudyn_model.simulate import ExudynModelError, simulate

__all__ = ["ExudynModelError", "simulate"]
