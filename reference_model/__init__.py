"""Hand-derived assumed-mode model of a spacecraft with deploying flexible booms.

Derivation: ``docs/reference-model.md``. Conventions: ``docs/conventions.md``.
"""

from reference_model.simulate import ReferenceModelError, simulate

__all__ = ["ReferenceModelError", "simulate"]
