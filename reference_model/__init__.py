"""Hand-derived assumed-mode model of a spacecraft with deploying flexible booms.

Derivation: ``docs/reference-model.md``. Conventions: ``docs/conventions.md``.

``SPEC`` is the model's registration (``scenarios.model_interface.ModelSpec``, entry-point group ``xval.models``
under the name ``reference``); its options table ``[reference]`` is parsed by ``scenarios.schema.ReferenceOptions``.
"""

from reference_model.refinements import refinements
from reference_model.simulate import ReferenceModelError, simulate
from scenarios.model_interface import CAPABILITIES, ModelSpec, package_version

__all__ = ["SPEC", "ReferenceModelError", "simulate"]


SPEC = ModelSpec(
    name="reference",
    version=package_version(),
    description="assumed modes (cantilever eigenfunctions of s/L(t)), Kane's equations, numba + scipy LSODA",
    simulate=simulate,
    capabilities=frozenset(CAPABILITIES),
    column_prefix="ref_",
    source_packages=("reference_model", "scenarios"),
    refinements=refinements,
)
