"""A Basilisk user's export of a rigid gravity-gradient scenario, with Basilisk's stock modules only.

What a Basilisk user who certifies their own setup against the suite would write (``docs/external/outside-tools.md``):
one rigid ``spacecraft.Spacecraft`` whose mass and inertia are those of the scenario's whole rigid system (hub, rigid
booms, stowed material, tip bodies: :func:`rigid_mass_properties`), Earth point-mass gravity with the scenario's mu
(``simIncludeGravBody``), the stock ``GravityGradientEffector``, the initial orbit from the scenario's elements
(``orbitalMotion.elem2rv``), the initial attitude and rates from ``Scenario.initial_C_BN`` (as the MRP set sigma_BN)
and ``Scenario.initial_omega_BN_B``, Basilisk's RK4 at **its own** step (``--step-s``, not the scenario's output
step), and message recorders / a module logger for sigma_BN, omega_BN_B and ``totRotAngMomPntC_N``. The CSV it
writes is what such a user has: ``time_s`` (the recorder's ns converted), ``sigma_BN_1..3``, ``omega_BN_B_1..3``,
``H_N_1..3``; the booms' length and zero tip deflection are constants the column map takes from the scenario.

It reads the problem through ``scenarios`` (the user's harness) and imports none of the suite's models.

    python examples/outside_tools/basilisk_gravity_gradient.py gg_pitch_impulse_fixed_rigid OUT [--duration-s 3000]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from scenarios import Scenario, load
from scenarios.model_interface import required_capabilities

#: what this setup represents: one rigid body (rigid booms of fixed length, any direction, tip bodies of any inertia),
#: point-mass gravity of any conic. Not: bending, deployment, gravity off, a driven or torqued hub, and no attachment
#: offsets (Basilisk's GravityGradientEffector evaluates the field at the body point B, the hub CM, not at the system
#: CM: exact only when the two coincide).
CAPABILITIES = frozenset({"rigid_booms", "eccentric_orbit", "skew_booms", "tip_masses", "asymmetric_tip_inertia"})
#: the CSV's columns, in order
COLUMNS = ("time_s", *(f"sigma_BN_{k}" for k in (1, 2, 3)), *(f"omega_BN_B_{k}" for k in (1, 2, 3)),
           *(f"H_N_{k}" for k in (1, 2, 3)))  # fmt: skip


class OutsideToolError(ValueError):
    """The scenario needs what this rigid-body setup does not represent, or a setting is out of range."""


def check_representable(scenario: Scenario) -> None:
    """Refuse a scenario that needs a capability this setup lacks (names them), never run it silently wrong."""
    missing = sorted(required_capabilities(scenario) - CAPABILITIES)
    if missing:
        raise OutsideToolError(f"scenario {scenario.name}: a rigid-body setup cannot represent {missing}")


def rigid_mass_properties(scenario: Scenario) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Mass M [kg], system CM c_B [m] (hub axes, from the hub CM O_0) and inertia I_C [kg m^2] about the system CM in
    hub axes, of the hub plus every rigid boom at its length at t = 0.

    With E the identity, per boom of attachment a, unit direction d, density rho, deployed length L, final length
    L_f, tip mass m_t and tip principal moments J (boom axes, rows of C_iB = ``axes_B``):

    * deployed material, a thin rod r(s) = a + s d, 0 <= s <= L: mass rho L, first moment rho L (a + L/2 d),
      inertia about O_0  rho (tr S E - S)  with  S = int r r^T ds = L a a^T + L^2/2 (a d^T + d a^T) + L^3/3 d d^T;
    * stowed material rho (L_f - L) and the tip body: point masses p (at a, at a + L d): m (|p|^2 E - p p^T);
      the tip's own inertia C_iB^T diag(J) C_iB;
    * the hub: its mass at O_0 and its inertia about O_0;
    * then c_B = (sum of first moments) / M and I_C = I_O - M (|c|^2 E - c c^T) (parallel axes).
    """
    E = np.eye(3)
    mass = scenario.hub.mass_kg
    first = np.zeros(3)
    inertia = scenario.hub.inertia.copy()

    def point(m: float, p: NDArray[np.float64]) -> NDArray[np.float64]:
        return m * (float(p @ p) * E - np.outer(p, p))

    for boom in scenario.booms:
        a = np.array(boom.attach_m, dtype=float)
        d = boom.axes_B[0]
        rho, L, L_f = boom.density_kgpm, float(boom.length_m_at(0.0)), boom.length_final_m
        S = L * np.outer(a, a) + L**2 / 2.0 * (np.outer(a, d) + np.outer(d, a)) + L**3 / 3.0 * np.outer(d, d)
        inertia += rho * (np.trace(S) * E - S)
        m_stowed, tip = rho * (L_f - L), a + L * d
        inertia += point(m_stowed, a) + point(boom.tip_mass_kg, tip)
        inertia += boom.axes_B.T @ np.diag(boom.tip_inertia_kgm2) @ boom.axes_B
        mass += rho * L + m_stowed + boom.tip_mass_kg
        first += rho * L * (a + L / 2.0 * d) + m_stowed * a + boom.tip_mass_kg * tip
    c_B = first / mass
    return mass, c_B, inertia - point(mass, c_B)


def simulate(scenario: Scenario, duration_s: float, step_s: float) -> dict[str, NDArray[np.float64]]:
    """Run the Basilisk setup; the recorded columns of :data:`COLUMNS`, one row per Basilisk step."""
    check_representable(scenario)
    longest_s = 10.0 * scenario.output.duration_s
    if not (0.0 < duration_s <= longest_s):
        raise OutsideToolError(f"--duration-s: must be in (0, {longest_s:g}] s, got {duration_s:g}")
    if not (1e-3 <= step_s <= duration_s):
        raise OutsideToolError(f"--step-s: must be in [0.001, duration {duration_s:g}] s, got {step_s:g}")
    from Basilisk.simulation import GravityGradientEffector, spacecraft, svIntegrators
    from Basilisk.utilities import RigidBodyKinematics, SimulationBaseClass, macros, orbitalMotion, simIncludeGravBody

    sim = SimulationBaseClass.SimBaseClass()
    step_ns = macros.sec2nano(step_s)
    sim.CreateNewProcess("dynamics").addTask(sim.CreateNewTask("dynTask", step_ns))

    sc = spacecraft.Spacecraft()
    sc.ModelTag = "boomSat"
    mass, c_B, I_C = rigid_mass_properties(scenario)
    sc.hub.mHub = mass
    sc.hub.r_BcB_B = c_B.reshape(3, 1).tolist()  # the system CM from the body point B (the hub CM)
    sc.hub.IHubPntBc_B = I_C.tolist()  # about the system CM, hub axes
    sc.setIntegrator(svIntegrators.svIntegratorRK4(sc))
    sim.AddModelToTask("dynTask", sc)

    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    earth.mu = scenario.orbit.mu_m3ps2  # the scenario's mu, not Basilisk's default Earth value
    grav.addBodiesTo(sc)
    gg = GravityGradientEffector.GravityGradientEffector()
    gg.ModelTag = sc.ModelTag
    gg.addPlanetName(earth.planetName)
    sc.addDynamicEffector(gg)
    sim.AddModelToTask("dynTask", gg)

    # the scenario's orbit: perigee on inertial X, orbit normal Z (docs/conventions.md), so i = Omega = omega = 0
    orbit = scenario.orbit
    oe = orbitalMotion.ClassicElements()
    oe.a = (orbit.earth_radius_m + orbit.perigee_altitude_m) / (1.0 - orbit.eccentricity)
    oe.e = orbit.eccentricity
    oe.i = oe.Omega = oe.omega = 0.0
    oe.f = orbit.true_anomaly0_rad
    r_N, v_N = orbitalMotion.elem2rv(orbit.mu_m3ps2, oe)
    sc.hub.r_CN_NInit = np.reshape(r_N, (3, 1)).tolist()
    sc.hub.v_CN_NInit = np.reshape(v_N, (3, 1)).tolist()
    sc.hub.sigma_BNInit = np.reshape(RigidBodyKinematics.C2MRP(scenario.initial_C_BN()), (3, 1)).tolist()
    sc.hub.omega_BN_BInit = scenario.initial_omega_BN_B().reshape(3, 1).tolist()

    state_log = sc.scStateOutMsg.recorder(step_ns)
    h_log = sc.logger("totRotAngMomPntC_N", step_ns)
    sim.AddModelToTask("dynTask", state_log)
    sim.AddModelToTask("dynTask", h_log)
    sim.InitializeSimulation()
    n_steps = math.ceil(duration_s / step_s - 1e-9)  # the last row at or just past the duration: it covers the grid
    sim.ConfigureStopTime(n_steps * step_ns)
    sim.ExecuteSimulation()

    t_s = np.asarray(state_log.times(), dtype=float) * macros.NANO2SEC
    out = {"time_s": t_s}
    for name, data in (("sigma_BN", state_log.sigma_BN), ("omega_BN_B", state_log.omega_BN_B),
                       ("H_N", h_log.totRotAngMomPntC_N)):  # fmt: skip
        data = np.asarray(data, dtype=float).reshape(len(t_s), 3)
        for k in range(3):
            out[f"{name}_{k + 1}"] = data[:, k]
    return out


def write_csv(columns: dict[str, NDArray[np.float64]], path: Path) -> None:
    """The columns, full precision (``repr`` of each float)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for row in zip(*(columns[c] for c in COLUMNS)):
            w.writerow([repr(float(x)) for x in row])


def run(scenario_name: str, out_dir: Path, *, duration_s: float | None = None, step_s: float = 1.0,
        overrides: Sequence[str] = ()) -> Path:  # fmt: skip
    """Simulate ``scenario_name`` (with ``overrides``, ``KEY=VALUE``) for ``duration_s`` (default: the scenario's)
    at Basilisk step ``step_s``; write ``out_dir/NAME.csv`` (the name ``xval certify --trajectories`` looks up) and
    return its path."""
    scenario = load(scenario_name, overrides)
    duration = scenario.output.duration_s if duration_s is None else float(duration_s)
    columns = simulate(scenario, duration, step_s)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{scenario.name}.csv"
    write_csv(columns, path)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="library name or .toml path (a rigid, fixed-boom scenario)")
    p.add_argument("out", type=Path, help="folder for NAME.csv")
    p.add_argument("--duration-s", type=float, default=None, help="cut the run short (default: the scenario's)")
    p.add_argument("--step-s", type=float, default=1.0, help="Basilisk's RK4 step and recording period [s]")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override")
    args = p.parse_args(argv)
    try:
        path = run(args.scenario, args.out, duration_s=args.duration_s, step_s=args.step_s, overrides=args.set)
    except ValueError as exc:  # ScenarioError and OutsideToolError are ValueErrors
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
