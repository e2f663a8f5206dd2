"""An in-house rigid-body simulator's export: quaternions at the integrator's own variable steps.

Another outside tool (``docs/external/outside-tools.md``), written without Basilisk and without the suite's models:
the hub and its rigid booms as one rigid body (:func:`rigid_inertia`), Euler's equations with the gravity-gradient
torque ``3 mu / r^5 (r_B x I r_B)`` of a point-mass Earth, quaternion kinematics, the system CM on a Keplerian orbit
propagated by its own Kepler solver (:class:`Kepler`), integrated by ``scipy.integrate.solve_ivp`` (RK45, its
default, or DOP853; rtol 1e-10) and written at **every step the integrator took** (``t_eval=None``), as such a
tool writes them:

``t`` [s], ``qx, qy, qz, qw`` (scalar last: the quaternion of the rotation body -> inertial, C_NB, as
``scipy.spatial.transform.Rotation.as_quat`` gives it), ``wx, wy, wz`` [deg/s] (inertial rate, body axes),
``Hx, Hy, Hz`` [N m s] (angular momentum about the CM, inertial axes).

It reads the scenario through ``scenarios`` (the user's harness) and imports neither the suite's models nor
``comparisons``.

    python examples/outside_tools/rigid_body_scipy.py gg_roll_impulse_fixed_rigid OUT [--duration-s 3000]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from scenarios import Scenario, load
from scenarios.model_interface import required_capabilities

#: what this simulator represents: one rigid body (rigid booms of fixed length along any direction, tip bodies of
#: any inertia, booms at the hub CM) on any conic orbit. Not: bending, deployment, gravity off, a driven or torqued
#: hub, attachment offsets (the torque is taken about the hub CM's orbit point)
CAPABILITIES = frozenset({"rigid_booms", "eccentric_orbit", "skew_booms", "tip_masses", "asymmetric_tip_inertia"})
COLUMNS = ("t", "qx", "qy", "qz", "qw", "wx", "wy", "wz", "Hx", "Hy", "Hz")
METHODS = ("RK45", "DOP853")


class OutsideToolError(ValueError):
    """The scenario needs what this rigid-body simulator does not represent, or a setting is out of range."""


def rigid_inertia(scenario: Scenario) -> NDArray[np.float64]:
    """Inertia [kg m^2] of hub + rigid booms (at their t = 0 length) + stowed material + tip bodies about the system
    CM, hub axes. Each part about its own centre, then moved to the system CM c (parallel axes, E the identity):

    * hub: its inertia about O_0, mass m_h at O_0;
    * deployed rod of length L, density rho along unit d from a: mass rho L at its midpoint a + L/2 d, own inertia
      rho L^3 / 12 (E - d d^T);
    * stowed material rho (L_f - L) at a, tip mass at a + L d with its own C_iB^T diag(J) C_iB;
    * I_C = sum (I_own + m (|p - c|^2 E - (p - c)(p - c)^T)).
    """
    E = np.eye(3)
    parts: list[tuple[float, NDArray[np.float64], NDArray[np.float64]]] = [
        (scenario.hub.mass_kg, np.zeros(3), scenario.hub.inertia)
    ]
    for b in scenario.booms:
        a, d = np.array(b.attach_m, dtype=float), b.axes_B[0]
        L = float(b.length_m_at(0.0))
        m_rod = b.density_kgpm * L
        parts.append((m_rod, a + 0.5 * L * d, m_rod * L**2 / 12.0 * (E - np.outer(d, d))))
        parts.append((b.density_kgpm * (b.length_final_m - L), a, np.zeros((3, 3))))
        parts.append((b.tip_mass_kg, a + L * d, b.axes_B.T @ np.diag(b.tip_inertia_kgm2) @ b.axes_B))
    mass = sum(m for m, _, _ in parts)
    c = sum(m * p for m, p, _ in parts) / mass
    return sum(J + m * (float((p - c) @ (p - c)) * E - np.outer(p - c, p - c)) for m, p, J in parts)


@dataclass(frozen=True)
class Kepler:
    """Two-body orbit in the inertial X-Y plane, perigee on +X, counter-clockwise about +Z."""

    mu_m3ps2: float
    a_m: float
    e: float
    nu0_rad: float

    @property
    def n_radps(self) -> float:
        return math.sqrt(self.mu_m3ps2 / self.a_m**3)

    def position_N(self, t_s: float) -> NDArray[np.float64]:
        e, half = self.e, self.nu0_rad / 2.0
        E0 = 2.0 * math.atan2(math.sqrt(1.0 - e) * math.sin(half), math.sqrt(1.0 + e) * math.cos(half))
        M = E0 - e * math.sin(E0) + self.n_radps * t_s
        E = M + e * math.sin(M)
        for _ in range(60):  # Newton on M = E - e sin E
            dE = (E - e * math.sin(E) - M) / (1.0 - e * math.cos(E))
            E -= dE
            if abs(dE) < 1e-15 * (1.0 + abs(E)):
                break
        return np.array([self.a_m * (math.cos(E) - e), self.a_m * math.sqrt(1.0 - e * e) * math.sin(E), 0.0])


def dcm_from_quat(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """C_NB of the scalar-last unit quaternion q = (v, w): (w^2 - v.v) E + 2 v v^T + 2 w [v x]."""
    v, w = q[:3] / np.linalg.norm(q), q[3] / np.linalg.norm(q)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return (w * w - v @ v) * np.eye(3) + 2.0 * np.outer(v, v) + 2.0 * w * vx


def simulate(scenario: Scenario, duration_s: float, method: str = "RK45",
             rtol: float = 1e-10) -> dict[str, NDArray[np.float64]]:  # fmt: skip
    """Integrate; the columns of :data:`COLUMNS` at every accepted step of the integrator."""
    missing = sorted(required_capabilities(scenario) - CAPABILITIES)
    if missing:
        raise OutsideToolError(f"scenario {scenario.name}: a rigid-body simulator cannot represent {missing}")
    if not (1e-13 <= rtol <= 1e-3):
        raise OutsideToolError(f"--rtol: must be in [1e-13, 1e-3], got {rtol:g}")
    if method not in METHODS:
        raise OutsideToolError(f"--method: one of {list(METHODS)}, got {method!r}")
    longest_s = 10.0 * scenario.output.duration_s
    if not (0.0 < duration_s <= longest_s):
        raise OutsideToolError(f"--duration-s: must be in (0, {longest_s:g}] s, got {duration_s:g}")
    from scipy.integrate import solve_ivp
    from scipy.spatial.transform import Rotation

    I_B = rigid_inertia(scenario)
    I_inv = np.linalg.inv(I_B)
    o = scenario.orbit
    orbit = Kepler(o.mu_m3ps2, (o.earth_radius_m + o.perigee_altitude_m) / (1.0 - o.eccentricity), o.eccentricity,
                   o.true_anomaly0_rad)  # fmt: skip

    def rhs(t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        q, w = y[:4], y[4:]
        C_NB = dcm_from_quat(q)
        r_B = C_NB.T @ orbit.position_N(t)
        r = float(np.linalg.norm(r_B))
        torque = 3.0 * orbit.mu_m3ps2 / r**5 * np.cross(r_B, I_B @ r_B)
        w_dot = I_inv @ (torque - np.cross(w, I_B @ w))
        v, s = q[:3], q[3]
        q_dot = np.concatenate((0.5 * (s * w + np.cross(v, w)), [-0.5 * float(v @ w)]))  # q' = q (x) (w, 0) / 2
        return np.concatenate((q_dot, w_dot))

    q0 = Rotation.from_matrix(scenario.initial_C_BN().T).as_quat()  # of C_NB, body -> inertial, scalar last
    y0 = np.concatenate((q0, scenario.initial_omega_BN_B()))
    sol = solve_ivp(rhs, (0.0, duration_s), y0, method=method, rtol=rtol, atol=rtol * 1e-3, t_eval=None)
    if not sol.success:
        raise OutsideToolError(f"solve_ivp failed at t = {sol.t[-1]:g} s: {sol.message}")
    quat = Rotation.from_quat(sol.y[:4].T).as_quat()  # normalised, the sign kept continuous
    omega = sol.y[4:].T
    H_N = np.einsum("nij,jk,nk->ni", Rotation.from_quat(quat).as_matrix(), I_B, omega)
    out = {"t": sol.t}
    out.update({name: quat[:, k] for k, name in enumerate(("qx", "qy", "qz", "qw"))})
    out.update({name: np.degrees(omega[:, k]) for k, name in enumerate(("wx", "wy", "wz"))})
    out.update({name: H_N[:, k] for k, name in enumerate(("Hx", "Hy", "Hz"))})
    return out


def run(scenario_name: str, out_dir: Path, *, duration_s: float | None = None, method: str = "RK45",
        rtol: float = 1e-10, overrides: Sequence[str] = ()) -> Path:  # fmt: skip
    """Simulate ``scenario_name`` (with ``overrides``) for ``duration_s`` (default: the scenario's); write
    ``out_dir/NAME.csv`` and return its path."""
    scenario = load(scenario_name, overrides)
    duration = scenario.output.duration_s if duration_s is None else float(duration_s)
    columns = simulate(scenario, duration, method, rtol)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{scenario.name}.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for row in zip(*(columns[c] for c in COLUMNS)):
            w.writerow([repr(float(x)) for x in row])
    return path


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="library name or .toml path (a rigid, fixed-boom scenario)")
    p.add_argument("out", type=Path, help="folder for NAME.csv")
    p.add_argument("--duration-s", type=float, default=None, help="cut the run short (default: the scenario's)")
    p.add_argument("--method", choices=METHODS, default="RK45")
    p.add_argument("--rtol", type=float, default=1e-10)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override")
    args = p.parse_args(argv)
    try:
        path = run(args.scenario, args.out, duration_s=args.duration_s, method=args.method, rtol=args.rtol,
                   overrides=args.set)  # fmt: skip
    except ValueError as exc:  # ScenarioError and OutsideToolError are ValueErrors
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
