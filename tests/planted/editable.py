"""A model package written into a folder and registered for the process, whose source a test can edit.

``install(folder, sign, version, capabilities)`` writes ``folder/plantmodel/__init__.py`` (the reference model with its
pitch times ``sign``), imports or reloads it and registers its ``SPEC``: editing it (``sign=-1``, a sign bug such as
a flipped torque, or another version) changes its code fingerprint exactly as an edit of a real model would.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

from comparisons.core import registry

SOURCE = """
import reference_model
from scenarios.model_interface import ModelSpec

SIGN = {sign}


def simulate(scenario, options=None, *, progress=False):
    df = reference_model.simulate(scenario)
    df["pitch_rad"] = SIGN * df["pitch_rad"]
    df.attrs["model"] = "plant"
    return df


SPEC = ModelSpec(name="plant", version="{version}", description="the reference model, pitch times SIGN",
                 parse_options=dict, simulate=simulate, capabilities=frozenset({capabilities!r}),
                 column_prefix="ref_")
"""


def install(folder: Path, sign: float = 1.0, version: str = "1.0", capabilities: tuple[str, ...] = ("rigid_booms",)):
    """Write, import (or reload) and register the model; ``folder`` must be on ``sys.path``."""
    package = Path(folder) / "plantmodel"
    package.mkdir(parents=True, exist_ok=True)
    (package / "__init__.py").write_text(SOURCE.format(sign=sign, version=version, capabilities=set(capabilities)))
    importlib.invalidate_caches()
    if "plantmodel" in sys.modules:
        module = importlib.reload(sys.modules["plantmodel"])
    else:
        module = importlib.import_module("plantmodel")
    registry.register(module.SPEC)
    return module
