"""How the reference model fails (docs/trajectory.md, "Model failures"; docs/reference-model.md 5.2): its error,
what counts as a diverged solution, and what it refuses to run rather than run wrong."""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from reference_model.model import ReferenceModel
from scenarios.model_interface import ModelFailure
from scenarios.schema import Scenario

#: a modal deflection beyond this fraction of the boom length leaves the model's validity
DEFLECTION_LIMIT_FRACTION = 0.5


class ReferenceModelError(ModelFailure):
    """The integration failed or diverged (docs/trajectory.md, "Model failures").

    ``t_s``: model time of the failure [s] (named in the message as ``at t = ... s``). ``partial``: the trajectory
    of the output times computed before the failure (schema columns and extras, pitch unwrapped, ``attrs`` as a full
    run), None when no output row exists. ``state``: the model's state vector at ``t_s`` (for diagnosis).
    """

    def __init__(self, message: str, t_s: float, state: NDArray[np.float64], partial: pd.DataFrame | None):
        super().__init__(message, t_s, partial)
        self.state = state


class Stop(Exception):
    """An integration that cannot go on: why (``reason``, the message's middle), when, and the state vector there.
    The run loop turns it into :class:`ReferenceModelError` with the rows computed before it."""

    def __init__(self, reason: str, t_s: float, state: NDArray[np.float64]):
        super().__init__(reason)
        self.reason = reason
        self.t_s = t_s
        self.state = state


def deflection_limits(model: ReferenceModel) -> NDArray[np.float64]:
    """The largest modal amplitude each modal coordinate may reach, ``DEFLECTION_LIMIT_FRACTION`` of its boom's
    final length."""
    limits = np.zeros(model.n_q)
    for b in model.booms:
        limits[b.q_slice] = DEFLECTION_LIMIT_FRACTION * b.spec.total_length_m
    return limits


def first_divergence(Z: NDArray[np.float64], a_rows: slice, limits: NDArray[np.float64]) -> int | None:
    """The first column of the states ``Z`` (one per column, the modal amplitudes in ``a_rows``) that is not finite
    or has an amplitude beyond its limit; None when there is none."""
    bad = ~np.all(np.isfinite(Z), axis=0)
    if limits.size:
        bad |= np.any(np.abs(Z[a_rows]) > limits[:, None], axis=0)
    return int(np.argmax(bad)) if np.any(bad) else None


def divergence_reason(model: ReferenceModel, y: NDArray[np.float64], limits: NDArray[np.float64]) -> str:
    """Why the full state ``y`` counts as diverged, naming the boom."""
    if not np.all(np.isfinite(y)):
        return "non-finite state (the solution diverged)"
    a = np.abs(y[7 : 7 + model.n_q])
    for b in model.booms:
        sl = b.q_slice
        if sl.stop > sl.start and np.any(a[sl] > limits[sl]):
            return (
                f"boom {b.index + 1} ({b.spec.name}) modal deflection {a[sl].max():.4g} m exceeds"
                f" {DEFLECTION_LIMIT_FRACTION:.0%} of its length {b.spec.total_length_m:.4g} m (the solution diverged)"
            )
    return f"a boom deflection exceeded {DEFLECTION_LIMIT_FRACTION:.0%} of its length (the solution diverged)"


def refuse_unmodelled(scenario: Scenario) -> None:
    """Refuse what the model does not represent rather than run it wrong: a tip body with J_y != J_z on a flexible
    boom (capability ``asymmetric_tip_inertia_on_flexible_booms``, not declared; docs/reference-model.md, section
    9.4). The comparisons never run such a scenario (not applicable); this guards a direct call."""
    for i, b in enumerate(scenario.booms):
        if not b.rigid and b.tip_inertia_kgm2[1] != b.tip_inertia_kgm2[2]:
            raise ReferenceModelError(
                f"booms[{i + 1}].tip_inertia_kgm2: a tip body with J_y != J_z ({b.tip_inertia_kgm2[1]:g}, "
                f"{b.tip_inertia_kgm2[2]:g}) on a flexible boom is not modelled (the body turns with the tip slope, "
                "which carries J_y = J_z only: docs/reference-model.md, section 9.4); rigid = true, or J_y = J_z",
                0.0,
                np.zeros(0),
                None,
            )
