"""The reference model's time line: where it is cut, how an interval between cuts is split into pieces, which
output times each piece owns, and the deployment-rate jumps at the cuts.

The right-hand side jumps at the cuts, so no integration step straddles one (docs/reference-model.md 5.2): the
deployment breakpoints (the rates jump), the times a step of a boom's material reaches the exit (the momentum flux
``rho(L) U^2`` jumps, 10.3), and the entries of a commanded hub torque (4.8) or a hub drive's table (section 5a).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
from numpy.typing import NDArray

from scenarios.schema import BoomSpec, Scenario


def material_step_times(boom: BoomSpec) -> list[float]:
    """Times at which the deployed length L(t) passes a step station of the boom's material (none when uniform)."""
    if boom.distribution is None:
        return []
    t, L = boom.profile.t_s, boom.profile.length_m
    out = []
    for sigma in boom.distribution.steps_m:
        for k in range(len(t) - 1):
            lo, hi = sorted((L[k], L[k + 1]))
            if L[k] != L[k + 1] and lo < sigma < hi:
                out.append(t[k] + (sigma - L[k]) * (t[k + 1] - t[k]) / (L[k + 1] - L[k]))
    return out


def cuts(scenario: Scenario, t_end: float) -> list[float]:
    """0, ``t_end`` and every time in between where the right-hand side jumps, sorted."""
    out = {0.0, t_end}
    for boom in scenario.booms:
        out.update(t for t in boom.profile.breakpoints_s if 0.0 < t < t_end)
        out.update(t for t in material_step_times(boom) if 0.0 < t < t_end)
    for table in (scenario.hub_torque, scenario.hub_drive):  # at most one of them (scenarios.schema)
        if table is not None:
            out.update(t for t in table.breakpoints_s if 0.0 < t < t_end)
    return sorted(out)


def pieces(t0: float, t1: float, length_s: float | None) -> Iterator[tuple[float, float]]:
    """The interval ``[t0, t1]`` between two cuts in pieces of at most ``length_s`` (None: one piece, however
    short); a remainder below 1e-12 of ``t1`` is no piece."""
    if length_s is None:
        yield t0, t1
        return
    while t0 < t1 - 1e-12 * max(1.0, t1):
        end = min(t1, t0 + length_s)
        yield t0, end
        t0 = end


def output_times(
    times: NDArray[np.float64], t0: float, t1: float, *, last: bool, after: float | None
) -> NDArray[np.float64]:
    """The output times the piece ``[t0, t1)`` owns (``[t0, t1]`` for the run's last piece), none at or before the
    last row written (``after``), within 1e-9 s of the ends. An output time a few ulp before ``t0`` (a breakpoint's
    float sum) is ``t0`` itself: scipy refuses output times outside the interval."""
    mask = (times >= t0 - 1e-9) & ((times < t1 - 1e-9) | (last & (times <= t1 + 1e-9)))
    mask &= times >= (after + 1e-9 if after is not None else -1.0)
    return np.clip(times[mask], t0, t1)


def rate_jumps(booms: Sequence[BoomSpec], t: float) -> NDArray[np.float64]:
    """The jump of each boom's deployment rate at t (zeros where none jumps; doc 5.2)."""
    eps = 1e-9 * max(1.0, abs(t))
    return np.array([b.profile.rate_at(t + eps) - b.profile.rate_at(t - eps) for b in booms])
