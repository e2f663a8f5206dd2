"""The per-step work of one solver segment: Exudyn's pre-step function (deployment parameters, loads, output rows,
divergence checks).

A segment is one ``SolveDynamic`` call with a constant step and a constant mesh. Exudyn calls the pre-step function
once per step with the END time of the coming step, the system holding the state at its start. Its seams are public
and documented: :meth:`Segment.on_step` (the whole per-step work) and :meth:`Segment.set_loads` (the loads of one
step); tests wrap them to inject an interrupt or a non-finite state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exudyn_model.drive import HubDriveJoint
from exudyn_model.gravity import tip_body_loads
from exudyn_model.hub import deployment_at
from exudyn_model.loads import SegmentSchedule, StateLoads
from exudyn_model.material import root_update
from exudyn_model.mechanism import mechanism_loads
from exudyn_model.mesh import BoomMesh
from exudyn_model.outputs import OutputRows
from exudyn_model.plan import ExudynPlan
from exudyn_model.rows import SegmentRows
from exudyn_model.system import ExudynSystem, ModelState
from scenarios.model_interface import interrupt_cause


class Segment:
    """Per-step work of one solver segment: deployment parameters, loads, output sampling, divergence checks.

    The pre-step function is called by Exudyn, which turns any Python exception raised in it into its own ModelError
    (message text only, the original exception is lost). So it catches everything: a KeyboardInterrupt,
    SystemExit or other non-Exception (``interrupt``), an Exudyn error (``exudyn_error``), any other exception
    (``error``, a programming error) and a divergence (``failure``), and then returns False, which ends
    SolveDynamic after the current step as a success; the run (``exudyn_model/cable.py``) raises what was recorded.

    ``rows``: the run's output rows: the raw states of the output times are kept and made rows in blocks
    (``exudyn_model/rows.py``; :meth:`finish` makes the last ones); ``t_start``, ``n_steps``: the segment's start
    and number of steps, for the table of time-only quantities (None: a segment that only records a final row).
    """

    def __init__(
        self,
        plan: ExudynPlan,
        system: ExudynSystem,
        meshes: list[BoomMesh],
        h: float,
        rows: OutputRows,
        deploying: bool,
        on_output: Callable[[float], None] | None = None,
        t_start: float | None = None,
        n_steps: int = 0,
    ):
        scenario = plan.scenario
        self.sc = scenario
        self.system = system
        self.meshes = meshes
        self.h = h
        self.out_times = plan.out_times
        self.rows = rows
        self.deploying = deploying
        self.gravity = scenario.orbit.gravity
        self.last_t = float("nan")
        self.rigid_deploying = deploying and any(b.rigid and not b.profile.is_fixed for b in scenario.booms)
        self.on_output = on_output
        self.interrupt: BaseException | None = None
        self.exudyn_error: Exception | None = None
        self.error: Exception | None = None
        self.failure: tuple[float, str] | None = None  # (time, reason) of a diverged solution
        # per-step arithmetic (exudyn_model/loads.py): time-only quantities tabulated for the n_steps steps from
        # t_start, state-dependent loads on stacked arrays of all booms
        consts = plan.consts
        self.schedule = SegmentSchedule(scenario, consts, t_start, h, n_steps) if t_start is not None else None
        self.loads = StateLoads(
            scenario, consts, meshes, system.hub_ref, system.hub_idx, system.boom_idx, system.boom_qref
        )
        self.deploying_meshes = [
            (m, els[0], m.material_length)
            for m, els in zip(meshes, system.boom_elements, strict=True)
            if not m.spec.profile.is_fixed
        ]
        self.drive_joint: HubDriveJoint | None = None  # a driven hub's joint: its torque joins the output rows
        from exudyn_model.kernel import checked_prediction  # numba: imported with the first run

        self._predict = checked_prediction
        self._no_udd = np.zeros(0)
        self.recorder = SegmentRows(
            scenario, consts, system, meshes, rows, on_output, drive=scenario.hub_drive is not None
        )
        self.tip_bodies = any(b.has_tip_body for b in scenario.booms)
        self.mesh_row = {m.index: j for j, m in enumerate(meshes)}
        # root elements' masses per length of booms with a distribution (set every step; the others keep theirs)
        self.root_mpl = (
            {m.index: float(self.loads.elem_rho[j]) for m, j in zip(meshes, self.loads.root_elem, strict=True)}
            if any(m.spec.distribution is not None for m in meshes)
            else {}
        )

    def _keep_if_output(self, t: float, u: NDArray, ud: NDArray) -> bool:
        """Keep the raw state (u, ud) for the output row if ``t`` is the next output time, and make the rows when
        the kept states fill a block; False (``failure`` set) if a row of that block diverged."""
        rec = self.recorder
        k = len(self.rows) + rec.n
        if k < len(self.out_times) and abs(t - self.out_times[k]) <= 1e-7 * max(1.0, self.h):
            if rec.drive and self.drive_joint is None:
                raise RuntimeError("internal: a driven hub's output row without its joint")
            rec.add(float(self.out_times[k]), u, ud, None if self.drive_joint is None else self.drive_joint.torque_B())
            if rec.full:
                return self.finish()
        return True

    def finish(self) -> bool:
        """The rows of the output times kept so far (``SegmentRows.flush``): called at the segment's end. False if one
        diverged: ``failure`` is then the earlier of it and one already recorded (a later non-finite step)."""
        failure = self.recorder.flush()
        if failure is None:
            return True
        if self.failure is None or failure[0] <= self.failure[0]:
            self.failure = failure
        return False

    def record_final(self, t: float) -> bool:
        """The row of the system's current state, at time ``t``, if that is the next output time (the run's last
        row); False (``failure`` set, the row not kept) if it diverged."""
        sd = self.system.mbs.systemData
        u, ud = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        return self._keep_if_output(t, u, ud) and self.finish()

    def prestep(self, mbs: Any, t: float) -> bool:
        """Exudyn's pre-step function: :meth:`on_step`, never raising (see the class); False stops the solver."""
        try:
            return self.on_step(mbs, t)
        except Exception as exc:  # noqa: BLE001 - recorded, re-raised by the run after SolveDynamic returns
            import exudyn as exu

            interrupt = interrupt_cause(exc)
            if interrupt is not None:
                self.interrupt = interrupt
            elif isinstance(exc, exu.ExudynError):
                self.exudyn_error = exc
            else:
                self.error = exc
            return False
        except BaseException as exc:  # KeyboardInterrupt, SystemExit, a signal handler's exception: not a failure
            self.interrupt = exc
            return False

    def on_step(self, mbs: Any, t: float) -> bool:
        """The work of the step ending at ``t`` (Exudyn passes the END time of the coming step; the system holds the
        state at its start): the finite-state check, the output row at an output time, and the loads. False: stop
        (``failure`` set)."""
        self.last_t = t
        h = self.h
        t0 = t - h
        sd = mbs.systemData
        u = np.asarray(sd.GetODE2Coordinates())
        ud = np.asarray(sd.GetODE2Coordinates_t())
        loads = self.gravity or self.deploying
        udd = np.asarray(sd.GetODE2Coordinates_tt()) if loads else self._no_udd
        # the finite check and the loads' state, the predicted END-of-step one (a start-of-step evaluation lags by a
        # step), in one compiled call
        up, udp = np.empty_like(u), np.empty_like(ud)
        if not self._predict(u, ud, udd, h, up, udp):
            self.failure = (t0, "non-finite state (the solution diverged)")
            return False
        if not self._keep_if_output(t0, u, ud):
            return False
        if loads:
            self.set_loads(mbs, up, udp, t, t - 0.5 * h)
        return True

    def apply_initial_loads(self, mbs: Any, t: float) -> None:
        """Loads at the segment start, set before the solver computes its initial accelerations.

        Without them a fresh system starts with zero loads, and generalized-alpha's first velocity update
        (v1 = v0 + h ((1 - gamma) a0 + gamma a1)) loses half a step of every load impulse at each restart: this was
        the whole first-order angular-momentum drift through a deployment (one lost h T / 2 per segment).
        """
        import exudyn as exu

        if not (self.gravity or self.deploying):
            return
        sd = mbs.systemData
        u = np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
        ud = np.asarray(sd.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Initial))
        # these loads belong to the step that follows t (its profile piece)
        self.set_loads(mbs, u, ud, t, t + 0.5 * self.h)

    def set_loads(self, mbs: Any, u: NDArray, ud: NDArray, t: float, piece_t: float) -> None:
        """All loads of the step ending at t, from the state (u, ud): deployment parameters, inertia of the sliding
        root material, the mechanism's reaction on the hub, and gravity. ``piece_t`` selects the profile piece
        (segments end at rate breakpoints, so a step never straddles one)."""
        tab, k = self.schedule.lookup(t, piece_t)
        system = self.system
        if self.deploying:
            self._set_deployment_parameters(mbs, tab, k)
        F, T, node_forces, C_NB, r_h = self.loads.compute(
            u,
            ud,
            tab.R[k],
            tab.lengths[k],
            tab.stowed[k],
            tab.rates[k],
            exit_rho=tab.exit_rho[k],
            mechanism=self.deploying and not self.rigid_deploying,
            root_inertia=self.deploying,
            gravity=self.gravity,
        )
        if self.gravity and self.tip_bodies:  # tidal loads of the tip bodies (gravity.tip_body_loads), in Python
            state = self._read_state(t, u, ud)
            views, start = [], 0
            for m in state.meshes:  # node_forces is stacked over the meshes in order: per-mesh views, in place
                views.append(node_forces[start : start + m.q.shape[0]])
                start += m.q.shape[0]
            dF, dT = tip_body_loads(self.sc, r_h, C_NB, state.meshes, views, t, tab.R[k], self.loads.mu)
            F, T = F + dF, T + dT
        if self.rigid_deploying:  # the momentum-based correction of rigid booms needs the whole model state
            dF, dT = mechanism_loads(self.sc, self._read_state(t, u, ud), deployment_at(self.sc, t, piece_t), self.h)
            F, T = F + dF, T + dT
        mbs.SetLoadParameter(system.lForce, "loadVector", F)
        mbs.SetLoadParameter(system.lTorque, "loadVector", T)
        if system.node_loads is not None:  # all flexible nodes' forces in one vector (ExudynSystem.node_loads)
            mbs.SetObjectParameter(system.node_loads, "forceVector", node_forces.reshape(-1))

    def _read_state(self, t: float, u: NDArray, ud: NDArray) -> ModelState:
        """The model state of (u, ud), on copies of the meshes (the segment's own meshes stay the solver's)."""
        meshes = [BoomMesh(m.index, m.spec, m.element_length, m.q, m.qd, list(m.lengths)) for m in self.meshes]
        return self.system.read_state(t, meshes, u, ud)

    def _set_deployment_parameters(self, mbs: Any, tab: SegmentSchedule, k: int) -> None:
        """L(t) on the root elements, stowed mass and rigid booms on the hub body (row k of the schedule)."""
        lengths = tab.lengths[k]
        changed = False
        for m, el, material in self.deploying_meshes:
            lr = float(lengths[m.index]) - material
            if lr != m.lengths[0]:
                m.lengths[0] = lr
                mbs.SetObjectParameter(el, "length", lr)
                if m.spec.distribution is not None:  # the root element's material changes as it grows
                    ru = root_update(m.spec, material, lr)
                    self.root_mpl[m.index] = ru.mass_per_length
                    mbs.SetObjectParameter(el, "massPerLength", ru.mass_per_length)
                    mbs.SetObjectParameter(el, "bendingStiffness", ru.bending_stiffness)
                    obj = self.system.material_mass_objects[m.index][0]
                    row = self.mesh_row[m.index]
                    mbs.SetObjectParameter(obj, "massMatrix", ru.dM)
                    mbs.SetObjectParameter(obj, "stiffnessMatrix", ru.dK)
                    mbs.SetObjectParameter(obj, "forceVector", -ru.dK @ self.system.boom_qref[row][:2].reshape(12))
                    self.loads.set_root_quadrature(row, material, lr, ru)
                changed = True
        if changed:
            self.loads.set_root_lengths(
                np.array([m.lengths[0] for m in self.meshes]),
                np.array([self.root_mpl[m.index] for m in self.meshes]) if self.root_mpl else None,
            )
        oH = self.system.oH
        mbs.SetObjectParameter(oH, "mass", float(tab.mass[k]))
        mbs.SetObjectParameter(oH, "inertia", tab.inertia6[k])
        mbs.SetObjectParameter(oH, "centerOfMass", tab.com[k])
