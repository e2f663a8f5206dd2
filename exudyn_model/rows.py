"""Output rows of one solver segment: the raw states of its output times kept, their rows made in one compiled pass.

At an output time the pre-step function only copies the raw ODE2 coordinates and rates (and a driven hub's torque,
which Exudyn holds for the current state only). Every :data:`CHUNK_ROWS` output times and at the segment's end,
:meth:`SegmentRows.flush` turns the kept states into rows: the state-dependent part in one call of the numba kernel
``kernel.output_rows`` (hub pose and rates, momentum, node positions in hub axes), the time-only part (hub body mass
properties, orbital frame) vectorised over the times, the attitude angles in one ``angles_from_dcm`` on the stack.
The rows are ``outputs.state_row`` of each state to round-off (tests/exudyn/test_exudyn_rows.py), and the divergence
check (``failures.divergence``) runs on the block: a diverged row ends the rows before it, as it did per row.

Booms whose properties vary along the material keep their momentum sums in Python (``momentum.material_momentum``,
per row); rigid booms deploying add their sliding material's momentum per row (``hub.rigid_flow_momentum_B``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exudyn_model.drive import TORQUE_COLUMNS
from exudyn_model.failures import DEFLECTION_LIMIT_FRACTION, divergence
from exudyn_model.hermite import DN_GAUSS, N_GAUSS
from exudyn_model.hub import Deployment, rigid_flow_momentum_B
from exudyn_model.kinematics import cross
from exudyn_model.loads import BoomConstants, SegmentSchedule
from exudyn_model.mesh import BoomMesh
from exudyn_model.momentum import material_momentum, tip_node_momentum
from exudyn_model.outputs import COLUMN_PREFIX, OutputRows
from exudyn_model.quadrature import W_GAUSS, XI_GAUSS
from scenarios.frames import angles_from_dcm
from scenarios.schema import Scenario

#: output times kept before their rows are made: the compiled pass's cost spread over this many rows, and the
#: longest a diverged solution runs on before the divergence check stops it (64 output intervals)
CHUNK_ROWS = 64


def _node_columns(boom: int, n_nodes: int) -> list[str]:
    return [f"{COLUMN_PREFIX}boom{boom}_node{k}_{c}_m" for k in range(n_nodes) for c in "xyz"]


class SegmentRows:
    """The output rows of one segment's system (``system``: its ``ExudynSystem``; ``meshes``: the segment's meshes,
    whose root lengths change with the deployment), appended to ``rows``; ``on_output(t)`` after each row kept;
    ``drive``: whether the rows carry a driven hub's torque columns (``drive.TORQUE_COLUMNS``)."""

    def __init__(
        self,
        scenario: Scenario,
        consts: BoomConstants,
        system: Any,
        meshes: list[BoomMesh],
        rows: OutputRows,
        on_output: Callable[[float], None] | None = None,
        drive: bool = False,
        chunk_rows: int = CHUNK_ROWS,
    ):
        self.sc = scenario
        self.c = consts
        self.meshes = meshes
        self.rows = rows
        self.on_output = on_output
        self.drive = drive
        n_ode2 = int(system.mbs.systemData.ODE2Size())
        self.hub_ref = np.ascontiguousarray(system.hub_ref, dtype=float)
        self.hub_idx = np.ascontiguousarray(system.hub_idx, dtype=np.int64)
        counts = [len(m.q) for m in meshes]
        self.mesh_start = np.concatenate(([0], np.cumsum(counts))).astype(np.int64)
        self.idx = np.concatenate([*system.boom_idx, np.zeros((0, 6), dtype=np.int64)]).astype(np.int64)
        self.qref = np.ascontiguousarray(np.concatenate([*system.boom_qref, np.zeros((0, 6))]), dtype=float)
        self.mesh_boom = np.array([m.index for m in meshes], dtype=np.int64)
        self.mesh_rho = np.array([float(m.spec.density_kgpm) for m in meshes])
        self.mesh_uniform = np.array([m.spec.distribution is None for m in meshes], dtype=np.bool_)
        self.mesh_tip = np.array([m.spec.has_tip_body for m in meshes], dtype=np.bool_)
        self.tip_mass = np.array([m.spec.tip_mass_kg for m in meshes], dtype=float)
        self.tip_J = np.array([m.spec.tip_inertia_kgm2[1] for m in meshes], dtype=float)
        self.elem_len = np.concatenate([np.zeros(0)] + [np.asarray(m.lengths, dtype=float) for m in meshes])
        self.axes = np.ascontiguousarray(np.array([b.axes_B for b in scenario.booms], dtype=float).reshape(-1, 3, 3))
        self.rigid_flow = any(b.rigid and not b.profile.is_fixed for b in scenario.booms)
        # the block's columns, in state_row's order
        in_mesh = {m.index: j for j, m in enumerate(meshes)}
        cols = ["t_s", "orbit_fraction", "roll_rad", "yaw_rad", "pitch_rad"]
        cols += ["omega_x_radps", "omega_y_radps", "omega_z_radps", "H_x_Nms", "H_y_Nms", "H_z_Nms"]
        self._boom_cols: list[int] = []  # column of boom{i}_length_m
        for i in range(len(scenario.booms)):
            n = i + 1
            self._boom_cols.append(len(cols))
            cols += [f"boom{n}_length_m", f"boom{n}_tip_v_m", f"boom{n}_tip_w_m", f"{COLUMN_PREFIX}boom{n}_n_elements"]
            cols += _node_columns(n, counts[in_mesh[i]] if i in in_mesh else 2)
        cols.append(f"{COLUMN_PREFIX}cm_offset_m")
        if drive:
            cols += list(TORQUE_COLUMNS)
        self.columns = tuple(cols)
        self._in_mesh = in_mesh
        self._checked = np.array([not c.startswith(f"{COLUMN_PREFIX}boom") for c in cols])  # divergence's columns
        self.U = np.empty((chunk_rows, n_ode2))
        self.UD = np.empty((chunk_rows, n_ode2))
        self.t = np.empty(chunk_rows)
        self.root_len = np.empty((chunk_rows, len(meshes)))
        self.torque = np.empty((chunk_rows, 3))
        self.n = 0
        from exudyn_model.kernel import output_rows  # numba: imported with the first run, not with the package

        self._kernel = output_rows

    @property
    def full(self) -> bool:
        return self.n == self.t.shape[0]

    def add(self, t: float, u: NDArray[np.float64], ud: NDArray[np.float64], torque_B: NDArray | None = None) -> None:
        """Keep the raw state (u, ud) of output time t (and the drive's torque, hub axes); flush first when full."""
        k = self.n
        self.t[k] = t
        self.U[k] = u
        self.UD[k] = ud
        for j, m in enumerate(self.meshes):
            self.root_len[k, j] = m.lengths[0]
        if self.drive:
            self.torque[k] = torque_B
        self.n = k + 1

    def flush(self) -> tuple[float, str] | None:
        """The rows of the states kept, appended to ``rows`` up to the first diverged one: its (time, reason)
        (``failures.divergence``), or None."""
        n = self.n
        if n == 0:
            return None
        self.n = 0
        values = self.values(n)
        failure = None
        cand = ~np.isfinite(values[:, self._checked]).all(axis=1)
        for i, b in enumerate(self.sc.booms):
            if not b.rigid:
                j = self._boom_cols[i]
                cand |= np.hypot(values[:, j + 1], values[:, j + 2]) > DEFLECTION_LIMIT_FRACTION * values[:, j]
        keep = n
        for r in np.flatnonzero(cand):  # the rows divergence() decides on (the same test, its message)
            reason = divergence(self.sc, dict(zip(self.columns, values[r].tolist(), strict=True)))
            if reason is not None:
                keep, failure = int(r), (float(values[r, 0]), reason)
                break
        self.rows.append_block(self.columns, values[:keep].copy())
        if self.on_output is not None:
            for t in values[:keep, 0]:
                self.on_output(float(t))
        return failure

    def values(self, n: int) -> NDArray[np.float64]:
        """The rows (n, len(columns)) of the first n states kept."""
        sc, c = self.sc, self.c
        times = self.t[:n].copy()
        tab = SegmentSchedule.at_times(sc, c, times, times)
        m = tab.mass
        com = tab.com
        i6 = tab.inertia6  # [J00, J11, J22, J12, J02, J01] about O_0
        J = np.empty((n, 3, 3))
        J[:, 0, 0], J[:, 1, 1], J[:, 2, 2] = i6[:, 0], i6[:, 1], i6[:, 2]
        J[:, 1, 2] = J[:, 2, 1] = i6[:, 3]
        J[:, 0, 2] = J[:, 2, 0] = i6[:, 4]
        J[:, 0, 1] = J[:, 1, 0] = i6[:, 5]
        cc = np.einsum("ni,ni->n", com, com)
        J_cm = J - m[:, None, None] * (cc[:, None, None] * np.eye(3) - np.einsum("ni,nj->nij", com, com))
        Pf = np.zeros((n, 3))
        Hf = np.zeros((n, 3))
        if self.rigid_flow:
            for r in range(n):
                Pf[r], Hf[r] = rigid_flow_momentum_B(sc, Deployment(tuple(tab.lengths[r]), tuple(tab.rates[r])))
        n_nodes = self.idx.shape[0]
        C_NB = np.empty((n, 3, 3))
        w_B = np.empty((n, 3))
        MSPH = np.empty((n, 10))
        nodes_B = np.empty((n, n_nodes, 3))
        tip_vw = np.empty((n, len(self.meshes), 2))
        U = np.ascontiguousarray(self.U[:n])
        UD = np.ascontiguousarray(self.UD[:n])
        root_len = np.ascontiguousarray(self.root_len[:n])
        self._kernel(
            U, UD, self.hub_ref, self.hub_idx, self.idx, self.qref, self.mesh_start, self.mesh_boom, self.mesh_rho,
            self.mesh_uniform, self.mesh_tip, self.tip_mass, self.tip_J, self.elem_len, root_len, m,
            np.ascontiguousarray(com), J_cm, Pf, Hf, np.ascontiguousarray(tab.rates), c.attach, self.axes,
            N_GAUSS, DN_GAUSS, XI_GAUSS, W_GAUSS, C_NB, w_B, MSPH, nodes_B, tip_vw,
        )  # fmt: skip
        for j, mesh in enumerate(self.meshes):  # booms with properties along the material: their sums in Python
            if self.mesh_uniform[j]:
                continue
            i0, i1 = self.mesh_start[j], self.mesh_start[j + 1]
            for r in range(n):
                q = self.qref[i0:i1] + U[r][self.idx[i0:i1]]
                qd = UD[r][self.idx[i0:i1]]
                lengths = [float(root_len[r, j]), *mesh.lengths[1:]]
                one = BoomMesh(mesh.index, mesh.spec, mesh.element_length, q, qd, lengths)
                parts = [material_momentum(one, float(tab.rates[r, mesh.index]))]
                if mesh.spec.has_tip_body:
                    parts.append(tip_node_momentum(one))
                for dM, dS, dP, dH in parts:
                    MSPH[r] += np.concatenate(([dM], dS, dP, dH))
        M, S, P, H = MSPH[:, 0], MSPH[:, 1:4], MSPH[:, 4:7], MSPH[:, 7:10]
        r_cm = S / M[:, None]
        H_cm = H - cross(r_cm, P)  # sum (r - r_cm) x m (v - v_cm) = H_O - r_cm x P
        C_BO = np.swapaxes(C_NB, 1, 2) @ np.swapaxes(sc.orbit.kepler.dcm_orbital_from_inertial_stack(times), 1, 2)
        roll, yaw, pitch = angles_from_dcm(C_BO, sc.attitude.convention)
        out = np.empty((n, len(self.columns)))
        out[:, 0] = times
        out[:, 1] = times / sc.orbit.kepler.period_s
        out[:, 2], out[:, 3], out[:, 4] = roll, yaw, pitch
        out[:, 5:8] = w_B
        out[:, 8:11] = H_cm
        for i, b in enumerate(sc.booms):
            col = self._boom_cols[i]
            L = tab.lengths[:, i]
            out[:, col] = L
            j = self._in_mesh.get(i)
            if j is not None:
                out[:, col + 1 : col + 3] = tip_vw[:, j]
                out[:, col + 3] = len(self.meshes[j].lengths)
                i0, i1 = self.mesh_start[j], self.mesh_start[j + 1]
                out[:, col + 4 : col + 4 + 3 * (i1 - i0)] = nodes_B[:, i0:i1].reshape(n, -1)
            else:  # a boom without a mesh (rigid): its root and tip on the hub
                a = np.array(b.attach_m)
                axes = b.axes_B
                tip = a + L[:, None] * axes[0]
                rel = tip - a
                out[:, col + 1] = rel @ axes[1]
                out[:, col + 2] = rel @ axes[2]
                out[:, col + 3] = 0.0
                out[:, col + 4 : col + 7] = a
                out[:, col + 7 : col + 10] = tip
        k = len(self.columns) - (4 if self.drive else 1)
        out[:, k] = np.linalg.norm(r_cm, axis=1)
        if self.drive:
            out[:, k + 1 :] = self.torque[:n]
        return out
