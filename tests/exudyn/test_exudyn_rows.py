"""The output rows made in one compiled pass per block (exudyn_model/rows.py) are the former per-row path's.

The former path, ``outputs.state_row`` on ``ExudynSystem.read_state`` of each output time's raw state with the hub
body's ``hub.hub_mass_properties`` and ``failures.divergence`` on the row, stays the definition; the block path
takes the same raw ODE2 vectors. Perturbed states (hub Euler parameters off the unit sphere, random node
coordinates and rates) of scenarios with uniform and material-varying booms, tip bodies, rigid booms deploying and
growing root elements. Agreement to round-off: 1e-13 of each column's scale (a node column's: the boom's length,
the positions it is a difference of; the angular momentum about the CM: that about the frame origin, which it is
reduced from), against at most 3e-16 measured.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import scenarios

pytest.importorskip("exudyn")

from exudyn_model.failures import divergence  # noqa: E402
from exudyn_model.hub import deployment_at, hub_mass_properties  # noqa: E402
from exudyn_model.initial import initial_state  # noqa: E402
from exudyn_model.mesh import BoomMesh  # noqa: E402
from exudyn_model.momentum import momentum  # noqa: E402
from exudyn_model.options import options_of  # noqa: E402
from exudyn_model.outputs import OutputRows, state_row  # noqa: E402
from exudyn_model.plan import ExudynPlan  # noqa: E402
from exudyn_model.rows import SegmentRows  # noqa: E402
from exudyn_model.system import ExudynSystem, ModelState  # noqa: E402

RNG = np.random.default_rng(24)
RTOL = 1e-13


def _system(name: str, overrides: list[str] | None = None, t: float = 0.0):
    sc = scenarios.load(name, overrides or [])
    plan = ExudynPlan.of(sc, options_of(sc))
    st = initial_state(sc, 4)
    system = ExudynSystem(sc, ModelState(t, st.hub, st.meshes), plan.EA, plan.EI, True)
    return sc, plan, system, st.meshes


def _perturbed(system: ExudynSystem, scale: float) -> tuple[np.ndarray, np.ndarray]:
    n = int(system.mbs.systemData.ODE2Size())
    u = scale * RNG.normal(size=n)
    ud = scale * RNG.normal(size=n)
    u[system.hub_idx[3:]] += 0.01  # Euler parameters off the unit sphere: both paths normalise
    return u, ud


def _former(sc, system, meshes, t, u, ud, root_lengths) -> tuple[dict[str, float], float]:
    """The former path's row of the raw state (u, ud) at t, and |H| about the frame origin (the scale of H_cm)."""
    copies = []
    for m, lr in zip(meshes, root_lengths, strict=True):
        copies.append(BoomMesh(m.index, m.spec, m.element_length, m.q, m.qd, [lr, *m.lengths[1:]]))
    state = system.read_state(t, copies, u, ud)
    dep = deployment_at(sc, t)
    mp = hub_mass_properties(sc, dep)
    return state_row(sc, state, mp), float(np.linalg.norm(momentum(sc, state, mp, dep)[3]))


def _former_row(sc, system, meshes, t, u, ud, root_lengths) -> dict[str, float]:
    return _former(sc, system, meshes, t, u, ud, root_lengths)[0]


def _scale(sc, column: str, former: list[dict[str, float]]) -> float:
    values = np.array([r[column] for r in former])
    s = float(np.abs(values).max())
    if column.startswith("exu_boom") and "_node" in column:
        i = int(column.split("boom")[1].split("_")[0]) - 1
        s = max(s, float(sc.booms[i].length_final_m))
    return s


CASES = [
    ("gg_pitch_impulse_fixed_flexible", [], (0.0, 20.0, 6840.0)),
    ("gg_pitch_impulse_deploying_flexible", [], (0.0, 100.0, 990.0)),  # growing root element at U = 0.1 m/s
    ("gg_pitch_impulse_deploying_rigid", [], (40.0, 500.0)),  # rigid booms: the sliding material's momentum
    ("spin_deploy_flexible_tip_masses", [], (0.0, 30.0, 60.0)),
    ("spin_deploy_tapered_booms", [], (0.0, 30.0, 60.0)),  # properties along the material: Python's sums
]


@pytest.mark.parametrize(("name", "overrides", "times"), CASES)
def test_block_rows_equal_state_row(name, overrides, times):
    """Every column of the rows of a block of perturbed states (SegmentRows.values) equals state_row's of the same
    raw states (and the root lengths the deployment gives each), columns in state_row's order."""
    sc, plan, system, meshes = _system(name, overrides)
    rows = OutputRows()
    rec = SegmentRows(sc, plan.consts, system, meshes, rows)
    former, H_O = [], 0.0
    for k, t in enumerate(times):
        u, ud = _perturbed(system, 1e-3 * (k + 1))
        roots = [m.lengths[0] * (1.0 + 0.1 * k) for m in meshes]  # the root element grows between rows
        for m, lr in zip(meshes, roots, strict=True):
            m.lengths[0] = lr
        rec.add(t, u, ud)
        row, h = _former(sc, system, meshes, t, u, ud, roots)
        former.append(row)
        H_O = max(H_O, h)
    values = rec.values(len(times))
    assert list(rec.columns) == list(former[0])
    for j, col in enumerate(rec.columns):
        s = max(_scale(sc, col, former), H_O) if col.startswith("H_") else _scale(sc, col, former)
        for k in range(len(times)):
            assert abs(values[k, j] - former[k][col]) <= RTOL * s, (col, k, values[k, j], former[k][col])


def test_flush_appends_rows_and_frames_like_dicts():
    """flush() appends the block to OutputRows; OutputRows.frame() is pandas.DataFrame of the rows as dicts, also
    across blocks whose node columns differ (NaN where a block has no such column, columns in order of first
    appearance)."""
    sc, plan, system, meshes = _system("gg_pitch_impulse_fixed_flexible")
    rows = OutputRows()
    seen: list[float] = []
    rec = SegmentRows(sc, plan.consts, system, meshes, rows, on_output=seen.append)
    dicts = []
    for t in (0.0, 20.0):
        u, ud = _perturbed(system, 1e-4)
        rec.add(t, u, ud)
        dicts.append(_former_row(sc, system, meshes, t, u, ud, [m.lengths[0] for m in meshes]))
    assert rec.flush() is None and len(rows) == 2 and seen == [0.0, 20.0]
    extra = dict(dicts[-1], t_s=40.0)
    extra["exu_boom1_node99_x_m"] = 1.0  # a block with a column the first one lacks
    rows.append_block(tuple(extra), np.array([list(extra.values())]))
    dicts.append(extra)
    got = rows.frame()
    want = pd.DataFrame(dicts)
    assert list(got.columns) == list(want.columns)
    pd.testing.assert_frame_equal(got, want, check_exact=False, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("bad", ["deflection", "nan"])
def test_divergence_in_a_block_keeps_the_rows_before(bad):
    """A diverged state in a block (a tip deflection beyond DEFLECTION_LIMIT_FRACTION of the length, or a NaN in a
    checked column) ends the block's rows before it: flush returns its time and failures.divergence's reason of the
    former row, and keeps only the rows before it."""
    sc, plan, system, meshes = _system("gg_pitch_impulse_fixed_flexible")
    rows = OutputRows()
    rec = SegmentRows(sc, plan.consts, system, meshes, rows)
    times = (0.0, 20.0, 40.0, 60.0)
    states = [_perturbed(system, 1e-4) for _ in times]
    u2, ud2 = states[2]
    tip = system.boom_idx[0][-1]
    if bad == "deflection":
        u2[tip[1]] += 0.6 * sc.booms[0].length_final_m  # boom 1's tip far off its axis
    else:
        ud2[system.hub_idx[4]] = math.nan  # a non-finite hub rate: omega and H
    for t, (u, ud) in zip(times, states, strict=True):
        rec.add(t, u, ud)
    failure = rec.flush()
    reason = divergence(sc, _former_row(sc, system, meshes, 40.0, u2, ud2, [m.lengths[0] for m in meshes]))
    assert reason is not None
    assert failure == (40.0, reason)
    assert len(rows) == 2 and list(rows.frame().t_s) == [0.0, 20.0]


def test_full_block_and_chunking():
    """add() fills the block; ``full`` says when it must be flushed (Segment flushes then)."""
    sc, plan, system, meshes = _system("gg_pitch_impulse_fixed_flexible")
    rows = OutputRows()
    rec = SegmentRows(sc, plan.consts, system, meshes, rows, chunk_rows=3)
    for k in range(3):
        assert not rec.full
        rec.add(20.0 * k, *_perturbed(system, 1e-4))
    assert rec.full
    assert rec.flush() is None and len(rows) == 3 and rec.n == 0
