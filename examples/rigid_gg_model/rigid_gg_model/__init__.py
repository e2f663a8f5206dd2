"""A rigid spacecraft under gravity-gradient torque: the example model adapter of ``docs/models.md``.

The hub and its rigid, fixed-length booms form one rigid body. Its attitude (scalar-first quaternion of
C_BN) and inertial angular velocity in hub axes obey Euler's equations with the gravity-gradient torque
of a point-mass Earth, T = 3 mu / R^3 (c x J c), c the local vertical in hub axes and J the system inertia
about the system centre of mass; the centre of mass follows the scenario's Kepler orbit. Everything the
model needs from the suite is in ``scenarios``: the scenario, frames, orbit and trajectory schema.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from scenarios import trajectory
from scenarios.frames import angles_from_dcm, dcm_from_quaternion, quaternion_from_dcm
from scenarios.model_interface import ModelFailure, ModelSpec
from scenarios.schema import Scenario

__version__ = "0.1.0"


@dataclass(frozen=True)
class Options:
    """The model's own options: the ``[rigid_gg]`` table of a scenario."""

    rtol: float = 1e-10
    atol: float = 1e-12


def parse_options(table: Mapping[str, Any]) -> Options:
    """Validate the ``[rigid_gg]`` table; errors name the key."""
    known = {"rtol", "atol"}
    for key in table:
        if key not in known:
            raise ValueError(f"rigid_gg.{key}: unknown key (known: {sorted(known)})")
    values = {}
    for key in known & set(table):
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (1e-14 <= v <= 1e-3):
            raise ValueError(f"rigid_gg.{key}: a number in [1e-14, 1e-3], got {v!r}")
        values[key] = float(v)
    return Options(**values)


class RigidModelFailure(ModelFailure):
    """The integration failed; ``t_s`` and ``partial`` as the interface defines."""


def mass_properties(sc: Scenario) -> tuple[float, np.ndarray, np.ndarray]:
    """Total mass, system CM in hub axes (from the hub CM O_0), and the inertia about the system CM."""
    m_hub = sc.hub.mass_kg
    M = m_hub + sum(b.total_mass_kg for b in sc.booms)
    first = np.zeros(3)
    J_O = np.array(sc.hub.inertia, dtype=float)
    for b in sc.booms:
        a, d, L, rho = np.array(b.attach_m), np.array(b.direction), b.length_final_m, b.density_kgpm
        first += rho * L * (a + 0.5 * L * d)
        # a uniform line from a to a + L d, about O_0: integral of rho (|r|^2 1 - r r^T) ds
        s2 = rho * (L**3 / 3.0)
        s1 = rho * (L**2 / 2.0)
        s0 = rho * L
        rr = s0 * np.outer(a, a) + s1 * (np.outer(a, d) + np.outer(d, a)) + s2 * np.outer(d, d)
        J_O += np.trace(rr) * np.eye(3) - rr
    c = first / M
    J = J_O - M * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return M, c, J


def simulate(scenario: Scenario, options: Options | None = None, *, progress: bool = False) -> pd.DataFrame:
    """The trajectory of ``scenario`` on its output grid (docs/trajectory.md). ``options``: the scenario's parsed
    ``[rigid_gg]`` table (the suite parses it once and passes it; None: parsed here)."""
    wall0 = time.perf_counter()
    if any(not b.rigid or not b.profile.is_fixed for b in scenario.booms):
        raise RigidModelFailure("rigid_gg represents rigid booms of fixed length only", None, None)
    opts = parse_options(scenario.model_table("rigid_gg")) if options is None else options
    _, _, J = mass_properties(scenario)
    J_inv = np.linalg.inv(J)
    kep = scenario.orbit.kepler
    mu = scenario.orbit.mu_m3ps2 if scenario.orbit.gravity else 0.0
    # C_BN(0) and omega_BN_B(0) as the problem statement composes them from the scenario's angles and angle rates
    # (its attitude convention, rates relative to the orbital frame, plus theta'(0)): docs/conventions.md
    y0 = np.concatenate((quaternion_from_dcm(scenario.initial_C_BN()), scenario.initial_omega_BN_B()))

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        q, w = y[:4], y[4:]
        C_BN = dcm_from_quaternion(q)
        R_N = kep.state_N(t)[0]
        R = float(np.linalg.norm(R_N))
        c = C_BN @ (R_N / R)
        torque = 3.0 * mu / R**3 * np.cross(c, J @ c)
        wdot = J_inv @ (torque - np.cross(w, J @ w))
        q0, q1, q2, q3 = q
        # scalar-first quaternion of C_BN, body rates: qdot = 1/2 Omega(w) q
        qdot = 0.5 * np.array(
            [
                -q1 * w[0] - q2 * w[1] - q3 * w[2],
                q0 * w[0] - q3 * w[1] + q2 * w[2],
                q3 * w[0] + q0 * w[1] - q1 * w[2],
                -q2 * w[0] + q1 * w[1] + q0 * w[2],
            ]
        )
        return np.concatenate((qdot, wdot))

    times = scenario.times_s()
    sol = solve_ivp(rhs, (0.0, float(times[-1])), y0, method="DOP853", t_eval=times, rtol=opts.rtol, atol=opts.atol)
    n = sol.t.size
    df = _frame(scenario, sol.t, sol.y, J)
    settings = {"rtol": opts.rtol, "atol": opts.atol, "integrator": "DOP853"}
    df.attrs.update(trajectory.metadata(scenario, "rigid_gg", settings, time.perf_counter() - wall0))
    if sol.status != 0 or n != times.size or not np.all(np.isfinite(sol.y)):
        t_fail = float(sol.t[-1]) if n else None
        raise RigidModelFailure(f"rigid_gg: the integrator stopped at t = {t_fail} s ({sol.message})", t_fail, df)
    trajectory.validate(df, scenario, extra_prefix="rgg_")
    return df


def _frame(sc: Scenario, t: np.ndarray, y: np.ndarray, J: np.ndarray) -> pd.DataFrame:
    kep = sc.orbit.kepler
    rows = []
    for k, tk in enumerate(t):
        q, w = y[:4, k], y[4:, k]
        C_BN = dcm_from_quaternion(q / np.linalg.norm(q))
        roll, yaw, pitch = angles_from_dcm(C_BN @ kep.dcm_orbital_from_inertial(float(tk)).T, sc.attitude.convention)
        row = {"t_s": tk, "orbit_fraction": tk / kep.period_s}
        row.update({"roll_rad": float(roll), "yaw_rad": float(yaw), "pitch_rad": float(pitch)})
        row.update({"omega_x_radps": w[0], "omega_y_radps": w[1], "omega_z_radps": w[2]})
        for i, b in enumerate(sc.booms, start=1):
            row.update({f"boom{i}_length_m": b.length_final_m, f"boom{i}_tip_v_m": 0.0, f"boom{i}_tip_w_m": 0.0})
        H = C_BN.T @ (J @ w)
        row.update({"H_x_Nms": H[0], "H_y_Nms": H[1], "H_z_Nms": H[2]})
        rows.append(row)
    df = pd.DataFrame(rows, columns=trajectory.required_columns(len(sc.booms)))
    if len(df):
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    return df


SPEC = ModelSpec(
    name="rigid_gg",
    version=__version__,
    description="example adapter: hub and rigid booms as one rigid body under gravity-gradient torque (DOP853)",
    parse_options=parse_options,
    simulate=simulate,
    capabilities=frozenset({"rigid_booms", "eccentric_orbit", "gravity_off", "attachment_offsets", "skew_booms"}),
    column_prefix="rgg_",
)

__all__ = ["SPEC", "Options", "RigidModelFailure", "mass_properties", "parse_options", "simulate"]
