"""A test-only model with planted bugs: the reference model's trajectory with one deliberate error.

It measures the judge, not the physics: with ``bug = "none"`` it is the reference model's own answer, so every
difference ``certify`` sees comes from the planted bug. Each bug is an error a real model of this problem could make
(``tests/comparisons/test_detection_power.py`` certifies each one and generates ``docs/detection-power.md``):

* physics: the gravity-gradient torque's sign flipped (a rigid-body integration of its own, for rigid fixed-length
  booms: the reference model has no such switch), the orbital rate 10 % or 1 % high (mu scaled by 1.1^2 or 1.01^2,
  so the orbit and the tidal field agree with each other but not with the scenario), the booms' attachment offsets
  ignored, the tip bodies ignored, the bending stiffness doubled;
* output: a constant bias on one body rate, every output one step late, one tip channel's sign, the attitude angles
  extracted in the wrong rotation sequence, one angle written in degrees, the angular momentum in hub axes instead of
  inertial ones; and ``bias``: a constant error of a given size on a given channel (the smallest error each criterion
  detects is checked with it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

import reference_model
from scenarios import Scenario, apply_overrides
from scenarios import trajectory as schema
from scenarios.frames import CONVENTIONS, angles_from_dcm, dcm_body_from_orbital
from scenarios.model_interface import ModelFailure, ModelSpec

BUGS = {
    "none": "no bug: the reference model's trajectory",
    "gravity_gradient_sign": "the gravity-gradient torque with its sign flipped (rigid fixed-length booms)",
    "orbital_rate_10pct": "the orbital rate 10 % high",
    "orbital_rate_1pct": "the orbital rate 1 % high",
    "rate_bias_1e-5": "a constant bias of 1e-5 rad/s on omega_x",
    "offsets_ignored": "the booms' attachment offsets ignored (attached at the hub centre of mass)",
    "tip_masses_ignored": "the tip bodies ignored (no tip mass, no tip inertia)",
    "time_shift_one_step": "every output one output step late",
    "tip_sign": "boom 1's tip_v with the wrong sign",
    "angle_sequence": "the attitude angles extracted in another rotation sequence than the scenario's",
    "deg_rad_slip": "pitch written in degrees",
    "momentum_in_hub_axes": "the angular momentum in hub axes instead of inertial ones",
    "stiffness_doubled": "the booms' bending stiffness doubled",
    "bias": "a constant error `value` on the channel `channel`",
}


@dataclass(frozen=True)
class Options:
    bug: str = "none"
    channel: str = "omega_x_radps"
    value: float = 0.0


def parse_options(table: Mapping[str, Any]) -> Options:
    for key in table:
        if key not in ("bug", "channel", "value"):
            raise ValueError(f"planted.{key}: unknown key (known: bug, channel, value)")
    bug = table.get("bug", "none")
    if bug not in BUGS:
        raise ValueError(f"planted.bug: one of {sorted(BUGS)}, got {bug!r}")
    value = table.get("value", 0.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"planted.value: a finite number, got {value!r}")
    return Options(bug, str(table.get("channel", "omega_x_radps")), float(value))


class PlantedFailure(ModelFailure):
    pass


def _transformed(scenario: Scenario, overrides: list[tuple[str, Any]]) -> Scenario:
    return Scenario.from_dict(apply_overrides(scenario.raw, overrides))


_RUNS: dict[str, pd.DataFrame] = {}


def _reference(scenario: Scenario) -> pd.DataFrame:
    """The reference model's trajectory of a scenario, memoised by what it depends on (the physical problem and the
    [reference] table, not the [planted] one): the bugs that only change the output share one run."""
    key = scenario.model_input_hash("reference")
    if key not in _RUNS:
        _RUNS[key] = reference_model.simulate(scenario)
    df = _RUNS[key]
    out = df.copy()
    out.attrs = dict(df.attrs)
    return out


def _physics(scenario: Scenario, bug: str) -> Scenario:
    mu = scenario.orbit.mu_m3ps2
    booms = range(1, len(scenario.booms) + 1)
    grid = [("output.duration_s", scenario.output.duration_s), ("output.step_s", scenario.output.step_s)]
    if bug == "orbital_rate_10pct":  # the same output grid: a duration given in orbits would follow the period
        return _transformed(scenario, [("orbit.mu_m3ps2", mu * 1.1**2), *grid])
    if bug == "orbital_rate_1pct":
        return _transformed(scenario, [("orbit.mu_m3ps2", mu * 1.01**2), *grid])
    if bug == "offsets_ignored":
        return _transformed(scenario, [(f"booms.{i}.attach_m", [0.0, 0.0, 0.0]) for i in booms])
    if bug == "tip_masses_ignored":
        return _transformed(scenario, [(f"booms.{i}.tip_mass_kg", 0.0) for i in booms]
                            + [(f"booms.{i}.tip_inertia_kgm2", [0.0, 0.0, 0.0]) for i in booms])  # fmt: skip
    if bug == "stiffness_doubled":
        over = []
        for i, b in enumerate(scenario.booms, start=1):
            if not b.rigid and b.distribution is None:
                over += [(f"booms.{i}.bending_stiffness_v_Nm2", 2.0 * b.bending_stiffness_v_Nm2),
                         (f"booms.{i}.bending_stiffness_w_Nm2", 2.0 * b.bending_stiffness_w_Nm2)]  # fmt: skip
        return _transformed(scenario, over) if over else scenario
    return scenario


def _rigid_gg(scenario: Scenario, sign: float) -> pd.DataFrame:
    """Hub and rigid fixed booms as one rigid body (quaternion of C_BN, body rates) under sign x the gravity-gradient
    torque; the reference model's trajectory carries everything else (lengths, zero tips)."""
    from scipy.integrate import solve_ivp

    from scenarios.frames import dcm_from_quaternion, euler_rate_matrix, quaternion_from_dcm

    ref = _reference(scenario)
    J = np.array(scenario.hub.inertia, dtype=float)
    m_total = scenario.total_mass_kg
    first = np.zeros(3)
    for b in scenario.booms:
        a, d = np.array(b.attach_m), np.array(b.direction)
        L, rho, m_t = b.length_final_m, b.density_kgpm, b.tip_mass_kg
        rr = rho * (L * np.outer(a, a) + L**2 / 2 * (np.outer(a, d) + np.outer(d, a)) + L**3 / 3 * np.outer(d, d))
        tip = a + L * d
        rr += m_t * np.outer(tip, tip)
        J += np.trace(rr) * np.eye(3) - rr
        first += rho * L * (a + 0.5 * L * d) + m_t * tip
        C = np.array(b.axes_B).T  # boom axes -> hub axes
        J += C @ np.diag(b.tip_inertia_kgm2) @ C.T
    c = first / m_total
    J -= m_total * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    J_inv = np.linalg.inv(J)
    kep, ini, conv = scenario.orbit.kepler, scenario.initial, scenario.attitude.convention
    C_BO = dcm_body_from_orbital(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv)
    rates = np.array([ini.roll_rate_radps, ini.yaw_rate_radps, ini.pitch_rate_radps])
    w0 = euler_rate_matrix(ini.roll_rad, ini.yaw_rad, ini.pitch_rad, conv) @ rates + C_BO @ np.array(
        [0.0, 0.0, float(kep.true_anomaly_rate_radps(0.0))])  # fmt: skip
    mu = scenario.orbit.mu_m3ps2 if scenario.orbit.gravity else 0.0

    def rhs(t, y):
        q, w = y[:4] / np.linalg.norm(y[:4]), y[4:]
        R_N = kep.state_N(t)[0]
        R = float(np.linalg.norm(R_N))
        u = dcm_from_quaternion(q) @ (R_N / R)
        torque = sign * 3.0 * mu / R**3 * np.cross(u, J @ u)
        q0, q1, q2, q3 = q
        qdot = 0.5 * np.array([-q1 * w[0] - q2 * w[1] - q3 * w[2], q0 * w[0] - q3 * w[1] + q2 * w[2],
                               q3 * w[0] + q0 * w[1] - q1 * w[2], -q2 * w[0] + q1 * w[1] + q0 * w[2]])  # fmt: skip
        return np.concatenate((qdot, J_inv @ (torque - np.cross(w, J @ w))))

    t = scenario.times_s()
    y0 = np.concatenate((quaternion_from_dcm(C_BO @ kep.dcm_orbital_from_inertial(0.0)), w0))
    sol = solve_ivp(rhs, (0.0, float(t[-1])), y0, method="DOP853", t_eval=t, rtol=1e-10, atol=1e-12)
    if sol.status != 0:
        raise PlantedFailure(f"planted: rigid integration failed ({sol.message})", None, None)
    for k, tk in enumerate(sol.t):
        C_BN = dcm_from_quaternion(sol.y[:4, k] / np.linalg.norm(sol.y[:4, k]))
        angles = angles_from_dcm(C_BN @ kep.dcm_orbital_from_inertial(float(tk)).T, conv)
        ref.loc[k, ["roll_rad", "yaw_rad", "pitch_rad"]] = [float(a) for a in angles]
        ref.loc[k, ["omega_x_radps", "omega_y_radps", "omega_z_radps"]] = sol.y[4:, k]
        ref.loc[k, ["H_x_Nms", "H_y_Nms", "H_z_Nms"]] = C_BN.T @ (J @ sol.y[4:, k])
    ref["pitch_rad"] = np.unwrap(ref["pitch_rad"].to_numpy())
    return ref


def _output(df: pd.DataFrame, scenario: Scenario, opts: Options) -> pd.DataFrame:
    bug = opts.bug
    if bug == "rate_bias_1e-5":
        df["omega_x_radps"] += 1e-5
    elif bug == "bias":
        df[opts.channel] += opts.value
    elif bug == "time_shift_one_step":
        cols = [c for c in df.columns if c not in ("t_s", "orbit_fraction")]
        df[cols] = df[cols].shift(1).bfill()
    elif bug == "tip_sign":
        df["boom1_tip_v_m"] *= -1.0
    elif bug == "deg_rad_slip":
        df["pitch_rad"] *= 180.0 / math.pi
    elif bug == "angle_sequence":
        conv = scenario.attitude.convention
        wrong = next(c for c in CONVENTIONS if c != conv)
        for k in range(len(df)):
            C = dcm_body_from_orbital(df.roll_rad[k], df.yaw_rad[k], df.pitch_rad[k], conv)
            df.loc[k, ["roll_rad", "yaw_rad", "pitch_rad"]] = [float(a) for a in angles_from_dcm(C, wrong)]
        df["pitch_rad"] = np.unwrap(df["pitch_rad"].to_numpy())
    elif bug == "momentum_in_hub_axes":
        kep, conv = scenario.orbit.kepler, scenario.attitude.convention
        for k, tk in enumerate(df.t_s):
            C_BN = dcm_body_from_orbital(df.roll_rad[k], df.yaw_rad[k], df.pitch_rad[k], conv) @ (
                kep.dcm_orbital_from_inertial(float(tk)))  # fmt: skip
            H_N = df.loc[k, ["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy(dtype=float)
            df.loc[k, ["H_x_Nms", "H_y_Nms", "H_z_Nms"]] = C_BN @ H_N
    return df


def simulate(scenario: Scenario, options: Options | None = None, *, progress: bool = False) -> pd.DataFrame:
    opts = parse_options(scenario.model_table("planted")) if options is None else options
    rigid_fixed = all(b.rigid and b.profile.is_fixed for b in scenario.booms)
    if opts.bug == "gravity_gradient_sign" and rigid_fixed:
        df = _rigid_gg(scenario, -1.0)
    else:
        df = _reference(_physics(scenario, opts.bug))
    df = _output(df, scenario, opts)
    df = df[[c for c in df.columns if c in schema.required_columns(len(scenario.booms))]].copy()
    df.attrs = schema.metadata(scenario, "planted", {"bug": opts.bug}, 0.0)
    return df


SPEC = ModelSpec(
    name="planted",
    version="1.0",
    description="test only: the reference model's trajectory with one planted bug ([planted] bug = ...)",
    simulate=simulate,
    capabilities=reference_model.SPEC.capabilities,
    parse_options=parse_options,
)
