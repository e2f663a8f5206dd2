"""A commanded hub torque: a time table of torque components in hub axes (``[hub_torque]``).

The torque acts on the hub body, a pure couple (no force), with components given in the hub axes B: it is
body-fixed and turns with the hub (a thruster pair or a reaction wheel mounted on the hub). The table
``t_s`` (from 0, strictly increasing) with ``torque_x_Nm``, ``torque_y_Nm``, ``torque_z_Nm`` (one value per entry)
is read with a stated interpolation:

* ``"linear"`` (the default): piecewise linear between the entries;
* ``"step"``: a zero-order hold, the value of entry k holds on ``t_k <= t < t_{k+1}``.

**After the last entry the torque is zero** (in both interpolations): a command table ends, a thruster firing
stops; holding the last value instead would leave a scenario spinning up for ever if its author forgot to end the
table with zeros. A linear table whose last entry is not zero therefore drops to zero at its last time (a jump). In
a step table the last entry's value would act for no time at all: it must be zero (refused otherwise, so that no
number of the file is silently ignored).

The torque is continuous with its derivative between the entries; it may jump or kink at the entries
(``breakpoints_s``): integrators cut their time line there and use :meth:`HubTorqueSpec.piece_at` on each piece,
so a step's end is never evaluated with the next piece's value. There is no ``impulse_B``: the components are
body-fixed, the hub turns, and the integral of the components is no angular impulse (the inertial impulse is
``int C_NB tau_B dt``, which depends on the motion).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from scenarios.tables import ScenarioError, Table

#: the interpolations a ``[hub_torque]`` table can state
INTERPOLATIONS = ("linear", "step")
#: the torque component keys, in hub-axis order x, y, z
COMPONENT_KEYS = ("torque_x_Nm", "torque_y_Nm", "torque_z_Nm")
#: the shortest interval between two entries (s): an integrator must be able to cut its time line there
MIN_INTERVAL_S = 1e-6


@dataclass(frozen=True)
class HubTorqueSpec:
    """A commanded torque on the hub, hub axes, as a time table; see the module docstring."""

    t_s: tuple[float, ...]
    torque_Nm: tuple[tuple[float, float, float], ...]  # one (x, y, z) per entry, hub axes
    interpolation: str = "linear"

    def piece_at(self, t: float) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
        """``(t_ref, tau_ref, slope)`` of the piece that holds at t: ``tau(t') = tau_ref + slope (t' - t_ref)`` on
        the whole piece, its end included (pass a time inside the piece, e.g. the midpoint of a cut interval)."""
        ts = self.t_s
        if t >= ts[-1] or t < 0.0:
            return 0.0, np.zeros(3), np.zeros(3)
        k = max(0, int(np.searchsorted(ts, t, side="right")) - 1)
        v0 = np.array(self.torque_Nm[k], dtype=float)
        if self.interpolation == "step":
            return ts[k], v0, np.zeros(3)
        v1 = np.array(self.torque_Nm[k + 1], dtype=float)
        return ts[k], v0, (v1 - v0) / (ts[k + 1] - ts[k])

    def torque_B_at(self, t: float) -> NDArray[np.float64]:
        """The torque on the hub at t (hub axes, N m), right-continuous at the entries; zero for t >= the last entry
        (and before t = 0)."""
        t_ref, tau, slope = self.piece_at(t)
        return tau + slope * (t - t_ref)

    @property
    def breakpoints_s(self) -> tuple[float, ...]:
        """Times where the torque may jump or kink: every entry after the first (the last one ends the command)."""
        return tuple(self.t_s[1:])

    def abs_integral_bound_Nms(self, weight: NDArray[np.float64] | None = None) -> float:
        """An upper bound of ``int |W tau| dt`` over the whole table, ``W`` a 3 x 3 matrix (the identity when None;
        on a linear piece |W tau| is at most the larger end value). With ``W = J^-1`` the rate a rigid body of
        inertia J gains from a torque about a principal axis; with W = I the angular momentum the command adds at
        most."""
        W = np.eye(3) if weight is None else np.asarray(weight, dtype=float)
        total = 0.0
        for k in range(len(self.t_s) - 1):
            h = self.t_s[k + 1] - self.t_s[k]
            a = float(np.linalg.norm(W @ np.array(self.torque_Nm[k])))
            b = a if self.interpolation == "step" else float(np.linalg.norm(W @ np.array(self.torque_Nm[k + 1])))
            total += h * max(a, b)
        return total

    # ------------------------------------------------------------------ reading
    @classmethod
    def from_table(cls, t: Table) -> HubTorqueSpec:
        interpolation = t.str("interpolation", "linear", choices=INTERPOLATIONS)
        ts = t.float_list("t_s")
        if ts[0] != 0.0:
            raise ScenarioError(f"{t.key('t_s')}: the table starts at t = 0, got {ts[0]:g}")
        for a, b in zip(ts[:-1], ts[1:]):
            if b <= a:
                raise ScenarioError(f"{t.key('t_s')}: times must be strictly increasing ({a:g} then {b:g})")
            if b - a < MIN_INTERVAL_S * max(1.0, b):
                raise ScenarioError(
                    f"{t.key('t_s')}: entries {a:.17g} and {b:.17g} are closer than {MIN_INTERVAL_S:g} x max(1, t) s "
                    "(too short for an integrator to cut its time line at both)"
                )
        columns = []
        for key in COMPONENT_KEYS:
            values = t.float_list(key)
            if len(values) != len(ts):
                raise ScenarioError(f"{t.key(key)}: {len(values)} entries for {len(ts)} times (t_s)")
            columns.append(values)
        torque = tuple((x, y, z) for x, y, z in zip(*columns, strict=True))
        if interpolation == "step":
            for key, values in zip(COMPONENT_KEYS, columns, strict=True):
                if values[-1] != 0.0:
                    raise ScenarioError(
                        f"{t.key(key)}: the last entry of a step table ends the command (the torque is zero after "
                        f"it), so its value must be 0, got {values[-1]:g}"
                    )
        spec = cls(ts, torque, interpolation)
        t.finish()
        return spec
