"""The Basilisk model (basilisk_model, docs/basilisk-model.md): a Basilisk hub with lumped booms (chains of rigid
links and rotational springs), checked against closed forms, conservation laws, convergence orders and the
reference model."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("Basilisk")

import scenarios  # noqa: E402
from basilisk_model import SPEC, BasiliskModelError, BasiliskOptions, parse_options  # noqa: E402
from basilisk_model import simulate as bsk_simulate  # noqa: E402
from basilisk_model.attitude import mrp_to_dcm  # noqa: E402
from basilisk_model.build import BasiliskSimulation  # noqa: E402
from basilisk_model.chain import planar_chain_frequencies  # noqa: E402
from basilisk_model.plan import make_plan  # noqa: E402
from scenarios.shapes import BETA1  # noqa: E402


def _rigid_system_inertia(sc: scenarios.Scenario) -> np.ndarray:
    """Hub plus uniform rigid rods about the system CM (booms attached at the hub CM in these scenarios)."""
    J = sc.hub.inertia.copy()
    for b in sc.booms:
        m, L = b.density_kgpm * b.length_start_m, b.length_start_m
        e = np.asarray(b.direction)
        J += m * L * L / 3.0 * (np.eye(3) - np.outer(e, e))
    return J


# ---------------------------------------------------------------------------------------------- rigid Fig. 3
def test_rigid_fig3_pitch_peak_matches_pendulum_and_reference():
    """Rigid Fig. 3 case (gg_pitch_impulse_fixed_rigid, one orbit): the pitch peak equals the closed-form
    libration of the rigid pendulum in a circular orbit, phi'' = -(3/2) n^2 k sin 2 phi with k = (I_y - I_x) / I_z,
    phi'(0) = n: sin^2 phi_max = 1 / (3 k). Tolerance 1e-6 deg: the sampled peak is refined by a parabola through
    the three samples around it (error ~ dt^4 phi'''' ~ 1e-9 rad); Basilisk's RK4 at 1 s steps is ~1e-12. The
    whole pitch history matches the reference model within 1e-6 rad (its rtol 1e-8 over one orbit)."""
    sc = scenarios.load("gg_pitch_impulse_fixed_rigid")
    df = bsk_simulate(sc)
    J = _rigid_system_inertia(sc)
    k = (J[1, 1] - J[0, 0]) / J[2, 2]
    peak_closed = np.degrees(np.arcsin(np.sqrt(1.0 / (3.0 * k))))
    p = df["pitch_rad"].to_numpy()
    i = int(np.argmax(p))
    y0, y1, y2 = p[i - 1 : i + 2]
    peak = np.degrees(y1 + 0.125 * (y2 - y0) ** 2 / (2 * y1 - y0 - y2))
    assert abs(peak - peak_closed) < 1e-6, (peak, peak_closed)

    import reference_model

    ref = reference_model.simulate(sc)
    assert np.max(np.abs(df["pitch_rad"].to_numpy() - ref["pitch_rad"].to_numpy())) < 1e-6
    assert np.max(np.abs(df["H_z_Nms"].to_numpy() - ref["H_z_Nms"].to_numpy())) < 1e-6 * np.abs(ref["H_z_Nms"]).max()


@pytest.mark.parametrize("integrator", ["rk4", "rkf45", "rkf78"])
def test_eccentric_rigid_pitch_matches_classical_equation(integrator: str):
    """analytic_pitch_eccentric (rigid booms, e = 0.1, one orbit from perigee at rest relative to the orbital frame):
    the pitch equals the classical planar pitch equation in true anomaly, (1 + e cos v) phi'' - 2 e sin v (1 + phi')
    + 3 k sin phi cos phi = 0 (Modi & Brereton), integrated by scipy at rtol 1e-11, within 1e-6 rad with Basilisk's
    RK4 (1 s steps) and adaptive RKF45 and RKF78 (every truncation error far below that)."""
    from scipy.integrate import solve_ivp

    sc = scenarios.load("analytic_pitch_eccentric")
    df = bsk_simulate(sc, options=BasiliskOptions(integrator=integrator))
    J = _rigid_system_inertia(sc)
    k = (J[1, 1] - J[0, 0]) / J[2, 2]
    e = sc.orbit.eccentricity
    nu = sc.orbit.kepler.true_anomaly_rad(df["t_s"].to_numpy())

    def rhs(v, y):
        phi, dphi = y
        return [dphi, (2 * e * np.sin(v) * (1 + dphi) - 3 * k * np.sin(phi) * np.cos(phi)) / (1 + e * np.cos(v))]

    sol = solve_ivp(rhs, (nu[0], nu[-1]), [0.0, 0.0], t_eval=nu, rtol=1e-11, atol=1e-13, method="DOP853")
    assert np.max(np.abs(df["pitch_rad"].to_numpy() - sol.y[0])) < 1e-6
    assert np.max(np.abs(sol.y[0])) > 0.05  # the eccentricity drives a real libration


# ---------------------------------------------------------------------------------------------- conservation
GENERAL_FIXED = (
    "orbit.gravity=false",
    "booms.*.deploy_rate_mps=0.0",
    "booms.*.length_final_m=5.0",
    "booms.1.attach_m=[0.3, 0.1, -0.2]",
    "booms.1.direction=[1.0, 0.2, 0.1]",
    "booms.1.tip_v_initial_fraction=0.03",
    "booms.1.tip_w_initial_fraction=-0.02",
    "booms.2.attach_m=[-0.2, 0.4, 0.1]",
    "booms.2.bending_stiffness_v_Nm2=4.0",
    "booms.2.bending_stiffness_w_Nm2=12.0",
    "booms.2.tip_w_initial_fraction=0.05",
    "booms.3.rigid=true",
    "booms.4.attach_m=[0.0, -0.3, 0.25]",
    "booms.4.normal=[1.0, 0.0, 1.0]",
    "initial.roll_rate_radps=0.02",
    "initial.yaw_rate_radps=-0.01",
    "output.duration_s=60.0",
    "output.step_s=0.5",
)


def test_angular_momentum_conserved_gravity_off_spinning_flexible():
    """Gravity off, a spinning and tumbling hub with fixed-length flexible booms (offset, skew, anisotropic, deflected
    in both planes, one rigid): the system angular momentum about the CM is constant (no external load) to the
    integrator's accuracy: drift below 1e-8 relative at the default step (h * omega_max = 1; measured 4.0e-9) and
    falling at least 4x when the step halves (measured 8.5e-10; 4e-11 at a quarter), so it is RK4 truncation and
    no missing or spurious torque. At t = 0
    the links are at rest relative to the hub, so H(0) = I_C omega (rigid-body value, from the model's own link
    kinematics): Basilisk's H is the schema's (about the system CM, inertial axes) to 1e-10."""
    sc = scenarios.load("spin_deploy_flexible", overrides=GENERAL_FIXED)
    assert not SPEC.missing(sc)
    opts = BasiliskOptions(links_per_boom=4)
    df = bsk_simulate(sc, options=opts)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    drift = np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])
    assert drift < 1e-8, drift
    assert np.max(np.abs(df[["boom1_tip_v_m", "boom2_tip_w_m", "boom4_tip_v_m"]].to_numpy())) > 1e-3  # it vibrates
    half = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=4, max_step_fastest_mode=0.5))
    H2 = half[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.max(np.linalg.norm(H2 - H2[0], axis=1)) / np.linalg.norm(H2[0]) < drift / 4.0

    model = BasiliskSimulation(make_plan(sc, opts))
    _, sigma, omega = model.hub_state()
    C_BN = mrp_to_dcm(sigma)
    frames, c_B = model.configuration()
    hub = model.plan.hub
    d = hub.r_BcB_B - c_B
    I_C = hub.I_Bc_B + hub.mass_kg * ((d @ d) * np.eye(3) - np.outer(d, d))
    for chain, (C_BS, cms, _) in zip(model.plan.chains, frames):
        for k in range(chain.n_links):
            r = cms[k] - c_B
            I_C += C_BS[k] @ chain.link_inertia_S @ C_BS[k].T + chain.link_mass_kg * (
                (r @ r) * np.eye(3) - np.outer(r, r)
            )
    H0 = C_BN.T @ (I_C @ omega)
    assert np.allclose(H[0], H0, rtol=0, atol=1e-10 * np.linalg.norm(H0)), (H[0], H0)


def test_torque_free_rigid_axisymmetric_conserves_h():
    """analytic_torque_free_axisymmetric (four rigid booms folded into Basilisk's hub, gravity off, 600 s): H constant
    to RK4 truncation: below 2e-9 relative at the default 200 steps per revolution (measured 6.3e-10) and falling
    ~16x per halved step (fourth order; measured 4.0e-11 at 400), and the rates match the reference model within
    1e-8 rad/s (both integrators far below that)."""
    sc = scenarios.load("analytic_torque_free_axisymmetric")

    def drift(df):
        H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
        return np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])

    df = bsk_simulate(sc)
    assert drift(df) < 2e-9
    assert drift(bsk_simulate(sc, options=BasiliskOptions(steps_per_revolution=400.0))) < drift(df) / 8.0
    import reference_model

    ref = reference_model.simulate(sc)
    cols = ["omega_x_radps", "omega_y_radps", "omega_z_radps"]
    assert np.max(np.abs(df[cols].to_numpy() - ref[cols].to_numpy())) < 1e-8


# ---------------------------------------------------------------------------------------------- frequency
def test_first_clamped_frequency_converges_second_order():
    """analytic_cantilever_modes (one 10 m boom on a 1e9 kg hub, gravity off): the first bending frequency fitted
    from the tip history (a) equals the linear planar chain's first eigenfrequency (basilisk_model.chain, the exact
    value of the discretisation) within 2e-4 (RK4 phase error and the amplitude nonlinearity at 1 % tip deflection),
    (b) converges to Euler-Bernoulli's beta1 = 1.8751 with a fitted order 2 +- 0.2 from N = 2, 4, 8 links (root spring
    2 EI / l), and (c) the chain eigenvalues alone show order 2.00 +- 0.02 up to 64 links."""
    from conftest import fit_sinusoids

    sc = scenarios.load("analytic_cantilever_modes", overrides=["output.duration_s=30.0"])
    b = sc.booms[0]
    w_eb = BETA1**2 / b.length_start_m**2 * np.sqrt(b.bending_stiffness_v_Nm2 / b.density_kgpm)
    errs = []
    for n in (2, 4, 8):
        df = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=n))
        t = df["t_s"].to_numpy()
        w_fit = fit_sinusoids(t, df["boom1_tip_v_m"].to_numpy(), 1)[0]
        w_chain = planar_chain_frequencies(
            n, b.length_start_m, b.density_kgpm, b.bending_stiffness_v_Nm2, "half_segment"
        )[0]
        assert abs(w_fit / w_chain - 1.0) < 2e-4, (n, w_fit, w_chain)
        errs.append(abs(w_fit / w_eb - 1.0))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.2), (errs, orders)
    assert errs[-1] < 0.01
    chain_errs = [
        abs(planar_chain_frequencies(n, 10.0, 0.023024, 7.85, "half_segment")[0] / w_eb - 1.0) for n in (16, 32, 64)
    ]
    assert np.all(np.abs(np.log2(np.array(chain_errs[:-1]) / np.array(chain_errs[1:])) - 2.0) < 0.02)
    uniform = [abs(planar_chain_frequencies(n, 10.0, 0.023024, 7.85, "uniform")[0] / w_eb - 1.0) for n in (32, 64)]
    assert abs(np.log2(uniform[0] / uniform[1]) - 1.0) < 0.05  # every spring EI / l: first order only


# ---------------------------------------------------------------------------------------------- flexible Fig. 3
def test_flexible_fig3_tip_against_reference_model():
    """Flexible Fig. 3 (gg_pitch_impulse_fixed_flexible, fixed 100 m booms, first quarter orbit): with the per-link
    tidal loads the tip deflection history matches the reference model's within 3 % of its peak at 8 links (the
    discretisation error measured in docs/basilisk-model.md: 1.35 % over an orbit with the hub's 1535 kg m^2 about
    the boom axis, 1.9 % over this quarter with 18 kg m^2) and has its sign at the reference's peak; the pitch
    within 1e-3 rad. Basilisk's gravity-gradient effector alone (no tidal bending of the links; the whole couple on
    the hub) gets the tip wrong by more than its whole size (measured +0.66 m against -0.15 m, or +0.85 m against
    -0.9 mm). The system CM stays on the Kepler orbit within 1 mm (Basilisk's gravity acts at its CM; the model's
    own link kinematics reproduce that CM)."""
    import reference_model

    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=3400.0"])
    ref = reference_model.simulate(sc)
    df = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=8))
    tip_ref = ref["boom1_tip_v_m"].to_numpy()
    tip = df["boom1_tip_v_m"].to_numpy()
    peak = np.abs(tip_ref).max()
    i = int(np.argmax(np.abs(tip_ref)))
    assert np.sign(tip[i]) == np.sign(tip_ref[i])
    assert np.max(np.abs(tip - tip_ref)) < 0.03 * peak
    assert np.allclose(df["boom2_tip_v_m"], df["boom1_tip_v_m"], atol=1e-9)  # symmetric booms
    assert np.max(np.abs(df["pitch_rad"].to_numpy() - ref["pitch_rad"].to_numpy())) < 1e-3
    assert df["bsk_cm_orbit_error_m"].max() < 1e-3
    hub_only = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=4, tidal_loads="hub_only"))
    assert np.max(np.abs(hub_only["boom1_tip_v_m"].to_numpy() - tip_ref)) > peak


@pytest.mark.parametrize(("hold", "order"), [("extrapolated", 2.0), ("step_start", 1.0)])
def test_tidal_load_hold_order(hold: str, order: float):
    """The per-link tidal loads are constant over each Basilisk step: taken at the step start they are first order in
    the step, extrapolated to the step midpoint second order. Measured on the flexible Fig. 3 case (2 links, 2000 s,
    tip deflection at the end) with steps 16, 8, 4 s against 0.5 s: fitted orders within 0.35 of 1 and 2 (RK4's own
    error, fourth order, is below 1e-9 m here)."""
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=2000.0", "output.step_s=16.0"])

    def tip(h: float) -> float:
        opts = BasiliskOptions(links_per_boom=2, step_s=h, max_step_fastest_mode=2.5, load_hold=hold)
        return float(bsk_simulate(sc, options=opts)["boom1_tip_v_m"].iloc[-1])

    fine = tip(0.5)
    errs = np.array([abs(tip(h) - fine) for h in (16.0, 8.0, 4.0)])
    fitted = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(fitted - order) < 0.35), (errs, fitted)


# ---------------------------------------------------------------------------------------------- contract
def test_deployment_is_not_applicable():
    """A deploying scenario needs "deployment", which the model does not declare (no Basilisk effector moves material
    from the hub onto a growing chain): SPEC.missing names it (the suite reports it not applicable and never runs it)
    and simulate, called directly, refuses instead of running wrong, a ValueError naming the key."""
    sc = scenarios.load("gg_pitch_impulse_deploying_flexible")
    missing = SPEC.missing(sc)
    assert any(m.startswith("deployment:") for m in missing), missing
    with pytest.raises(ValueError, match=r"booms\[1\]\.deploy_rate_mps: .*deployment"):
        bsk_simulate(sc)
    assert not SPEC.missing(scenarios.load("gg_pitch_impulse_fixed_flexible"))
    assert not SPEC.missing(scenarios.load("analytic_pitch_eccentric"))


def test_options_validated_naming_the_key():
    """parse_options: defaults for an empty table, and every bad value is a ValueError naming basilisk.KEY."""
    assert parse_options({}) == BasiliskOptions()
    assert parse_options({"links_per_boom": 16, "integrator": "rkf78"}).links_per_boom == 16
    for table, key in [
        ({"links_per_boom": 0}, "links_per_boom"),
        ({"links_per_boom": 65}, "links_per_boom"),
        ({"links_per_boom": 4.0}, "links_per_boom"),
        ({"step_s": float("nan")}, "step_s"),
        ({"step_s": 0.0}, "step_s"),
        ({"max_step_fastest_mode": 3.0}, "max_step_fastest_mode"),
        ({"integrator": "euler"}, "integrator"),
        ({"tidal_loads": True}, "tidal_loads"),
        ({"unknown_key": 1}, "unknown_key"),
    ]:
        with pytest.raises(ValueError, match=f"basilisk.{key}"):
            parse_options(table)


def test_a_run_parses_its_options_once(monkeypatch: pytest.MonkeyPatch):
    """simulate(scenario, options=None): the scenario's [basilisk] table is parsed once when no options are given,
    never when they are (the standard signature; the model's own options= keyword took raw tables too)."""
    import basilisk_model

    calls = [0]

    def counting(table):
        calls[0] += 1
        return parse_options(table)

    monkeypatch.setattr(basilisk_model, "parse_options", counting)
    sc = scenarios.load("gg_tip_planar_symmetric", ["output.duration_s=40.0", "basilisk.links_per_boom=2"])
    df = basilisk_model.simulate(sc)
    assert calls[0] == 1 and df.attrs["model_settings"]["links_per_boom"] == 2
    calls[0] = 0
    again = basilisk_model.simulate(sc, parse_options({"links_per_boom": 2}))
    assert calls[0] == 0 and again.equals(df)


def test_refinements_are_valid_options():
    """SPEC.refinements (xval converge): a links study around the scenario's value and a step study, every point's
    overrides valid [basilisk] options, resolutions increasing with the links / decreasing step."""
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible")
    points = SPEC.studies.refinements(sc, SPEC.options(sc))
    links = [p for p in points if p.study == "basilisk links"]
    assert [p.resolution for p in links] == [4.0, 8.0, 16.0]
    for p in points:
        table = {}
        for o in p.overrides:
            key, value = o.split("=", 1)
            assert key.startswith("basilisk.")
            table[key.removeprefix("basilisk.")] = int(value) if key.endswith("links_per_boom") else float(value)
        parse_options(table)


def test_divergence_is_a_model_failure_with_partial(monkeypatch: pytest.MonkeyPatch):
    """A tip deflection beyond the limit fraction of the boom length is a divergence: BasiliskModelError (a
    ModelFailure) naming the time, with t_s and the partial trajectory before it. The limit is lowered to 1e-3 of
    the length, and the run is the flexible Fig. 3 case with Basilisk's gravity-gradient effector alone, whose tip
    grows steadily to ~0.7 m on 100 m in the first quarter orbit, so it crosses the limit within the run."""
    from scenarios.model_interface import ModelFailure

    monkeypatch.setattr(importlib.import_module("basilisk_model.outputs"), "DEFLECTION_LIMIT_FRACTION", 1e-3)
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=3000.0"])
    with pytest.raises(BasiliskModelError, match=r"at t = \d+\.\d+ s") as info:
        bsk_simulate(sc, options=BasiliskOptions(links_per_boom=2, tidal_loads="hub_only"))
    exc = info.value
    assert isinstance(exc, ModelFailure)
    assert 0.0 < exc.t_s < 3000.0
    assert exc.partial is not None and exc.partial["t_s"].iloc[-1] < exc.t_s
    assert np.all(np.abs(exc.partial["boom1_tip_v_m"]) <= 0.1)


def test_basilisk_error_is_a_model_failure(monkeypatch: pytest.MonkeyPatch):
    """An exception from Basilisk during the run (here injected at the third output step) becomes a
    BasiliskModelError naming the last good time, with the rows computed before it as ``partial``."""
    calls = {"n": 0}
    original = BasiliskSimulation.run_to

    def failing(self, t_ns: int) -> None:
        calls["n"] += 1
        if calls["n"] == 3:
            raise RuntimeError("SWIG director method error")
        original(self, t_ns)

    monkeypatch.setattr(BasiliskSimulation, "run_to", failing)
    sc = scenarios.load("gg_pitch_impulse_fixed_rigid", overrides=["output.duration_s=200.0"])
    with pytest.raises(BasiliskModelError, match=r"after t = 40\.000 s") as info:
        bsk_simulate(sc)
    assert info.value.t_s == 40.0
    assert list(info.value.partial["t_s"]) == [0.0, 20.0, 40.0]


def test_keyboard_interrupt_propagates(monkeypatch: pytest.MonkeyPatch):
    """An interrupt inside the Python tidal-load module (called from Basilisk's C++ loop, where SWIG would turn it
    into a RuntimeError) reaches the caller as KeyboardInterrupt, never as a model failure."""
    calls = {"n": 0}
    modules = importlib.import_module("basilisk_model.modules")
    original = modules.tidal_loads

    def interrupted(*args):
        calls["n"] += 1
        if calls["n"] > 10:
            raise KeyboardInterrupt
        return original(*args)

    monkeypatch.setattr(modules, "tidal_loads", interrupted)
    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=["output.duration_s=400.0"])
    with pytest.raises(KeyboardInterrupt):
        bsk_simulate(sc, options=BasiliskOptions(links_per_boom=2))


def test_schema_and_metadata():
    """The trajectory follows the schema on the scenario's grid; attrs name the model and its settings."""
    from scenarios import trajectory

    sc = scenarios.load("gg_tip_planar_symmetric", overrides=["output.duration_s=200.0"])
    df = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=2))
    trajectory.validate(df, sc, extra_prefix="bsk_")
    assert df.attrs["model"] == "basilisk"
    assert df.attrs["model_settings"]["links_per_boom"] == 2
    for i, b in enumerate(sc.booms, start=1):  # the initial tip deflection is exact (links end on the curve)
        assert abs(df[f"boom{i}_tip_v_m"].iloc[0] - b.tip_v_initial_fraction * b.length_start_m) < 1e-9
    assert abs(df["boom1_tip_v_m"].iloc[0]) > 1.0


def test_import_is_light():
    """Importing basilisk_model does not import Basilisk (heavy imports happen inside simulate)."""
    code = "import sys, basilisk_model; print('Basilisk' in sys.modules)"
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root)
    assert out.stdout.strip() == "False"
