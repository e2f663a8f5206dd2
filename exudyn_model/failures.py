"""How an Exudyn run fails: the model's error, the divergence test of an output row, and the reading of Exudyn's
own errors (docs/exudyn-model.md, "Failures and interrupts").

Exudyn calls the pre-step function from C++ and turns any Python exception raised in it into its own ModelError,
whose message keeps only the exception's type name and text; :func:`interrupt_in_message` reads an interrupt back
from that text, :func:`solver_failure` tells a linear-solver failure from a Newton failure.
"""

from __future__ import annotations

import math
import re
from typing import Any

from exudyn_model.outputs import COLUMN_PREFIX
from scenarios.model_interface import ModelFailure
from scenarios.schema import Scenario

#: a tip deflection beyond this fraction of the boom's deployed length is taken as a diverged solution
DEFLECTION_LIMIT_FRACTION = 0.5


class ExudynModelError(ModelFailure):
    """The Exudyn model refused the scenario or failed while running it (docs/trajectory.md, "Model failures").

    ``t_s``: model time of the failure [s] (named in the message as ``at t = ... s``), None for a refused input
    (nothing was run). ``partial``: the trajectory of the output times computed before the failure (schema columns,
    pitch unwrapped, ``attrs`` as a full run), None when no output row exists.
    """


def divergence(scenario: Scenario, row: dict[str, float]) -> str | None:
    """Why the output row is a diverged solution (a non-finite value, a tip deflection beyond
    DEFLECTION_LIMIT_FRACTION of the deployed length), or None. The node columns are NaN before a node exists."""
    nodes = f"{COLUMN_PREFIX}boom"
    bad = [k for k, v in row.items() if not math.isfinite(v) and not k.startswith(nodes)]
    if bad:
        return f"non-finite state ({', '.join(bad[:3])})"
    for i, b in enumerate(scenario.booms):
        if b.rigid:
            continue
        n = i + 1
        d = math.hypot(row[f"boom{n}_tip_v_m"], row[f"boom{n}_tip_w_m"])
        L = row[f"boom{n}_length_m"]
        if d > DEFLECTION_LIMIT_FRACTION * L:
            return (
                f"boom {n} ({b.name}) tip deflection {d:.4g} m exceeds {DEFLECTION_LIMIT_FRACTION:.0%} of its"
                f" length {L:.4g} m (the solution diverged)"
            )
    return None


_USER_FUNCTION_EXCEPTION = re.compile(r"USER FUNCTION[^\n]*\n(\w+):")


def interrupt_in_message(exc: Exception) -> BaseException | None:
    """A KeyboardInterrupt or SystemExit that Exudyn turned into its ModelError, from the message text.

    Only for a signal that reached Python in the pre-step function before its ``try`` took over; Exudyn keeps the
    exception's type name and message as text (``Error in Python USER FUNCTION '...':\\nKeyboardInterrupt: ...``)."""
    m = _USER_FUNCTION_EXCEPTION.search(str(exc))
    if m is None:
        return None
    return {"KeyboardInterrupt": KeyboardInterrupt, "SystemExit": SystemExit}.get(m.group(1), lambda: None)()


def solver_failure(mbs: Any) -> str:
    """What went wrong in a SolveDynamic of system ``mbs`` that raised: the linear solve or the Newton iteration."""
    solver = mbs.sys.get("dynamicSolver")
    if solver is not None and solver.conv.linearSolverFailed:
        return "linear solver failure (singular system Jacobian)"
    return "Newton failure"
