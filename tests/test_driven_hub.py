"""A driven hub ([hub_drive]): the prescribed profile, the Kane, Ryan & Banerjee (1987) spin-up in both models, the
centrifugal stiffening of a beam on a hub turning at a constant rate, and the extrusion from a rotating base.

Every run here is short (the spin-up's 30 s of model time, 3 s per model); the tolerances say where they come from.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest
from scipy.integrate import quad

from scenarios.library import apply_overrides, library_paths, load, read_toml
from scenarios.model_interface import required_capabilities
from scenarios.schema import Scenario
from scenarios.tables import ScenarioError

ref_sim = importlib.import_module("reference_model.simulate")
exu_sim = importlib.import_module("exudyn_model.simulate")

#: Southwell coefficient of the first flapping mode of a uniform cantilever rotating about its root (hub radius 0)
SOUTHWELL_K1 = 1.193


def _library(name: str, overrides: list[str] | None = None) -> Scenario:
    path = library_paths()[name]
    return Scenario.from_dict(apply_overrides(read_toml(path), overrides or [])) if overrides else load(path)


def _with_drive(drive: dict, **top) -> Scenario:
    data = read_toml(library_paths()["literature_kane_spinup"])
    data.pop("hub_drive")
    data["hub_drive"] = drive
    data.update(top)
    return Scenario.from_dict(data)


# --------------------------------------------------------------------------- the profile
def test_spinup_profile_matches_its_closed_form():
    """The spin-up of Kane et al. (1987): theta' is the published (Omega_s / T_s) [t - (T_s / 2 pi) sin(2 pi t/T_s)],
    theta its integral (adaptive quadrature of theta', to 1e-10 rad) and theta'' its derivative (central
    differences, truncation ~h^2 theta'''' ~ 1e-7), continuous at T_s where Omega_s is then held; theta(T_s) =
    Omega_s T_s / 2. Tolerances: quadrature and finite-difference error, not physics."""
    sc = _library("literature_kane_spinup")
    d = sc.hub_drive
    W, T = 6.0, 15.0
    for t in (0.0, 0.7, 3.0, 7.5, 11.2, 14.99, 15.0, 22.0):
        theta, rate, acc = d.angle_rate_accel(t)
        tt = min(t, T)
        assert rate == pytest.approx((W / T) * (tt - T / (2 * math.pi) * math.sin(2 * math.pi * tt / T)), abs=1e-12)
        integral, _ = quad(lambda s: d.angle_rate_accel(s)[1], 0.0, t, epsabs=1e-12, epsrel=1e-12, limit=200)
        assert theta == pytest.approx(integral, abs=1e-9)
        if t > 1e-3:
            h = 1e-4
            fd = (d.angle_rate_accel(t + h)[1] - d.angle_rate_accel(t - h)[1]) / (2 * h)
            assert acc == pytest.approx(fd, abs=1e-6)
    assert d.angle_rate_accel(T)[0] == pytest.approx(W * T / 2, rel=1e-14)
    assert d.angle_rate_accel(T - 1e-9)[2] == pytest.approx(0.0, abs=1e-8)  # smooth: no acceleration jump at T_s
    assert d.max_abs_accel_radps2() == pytest.approx(2 * W / T)


def test_time_tables_interpolate_as_stated():
    """The two table forms: ``rate_radps`` alone is piecewise linear in the rate, its angle the exact integral;
    with ``angle_rad`` the angle is the cubic Hermite through the angles and rates (it passes through both at the
    entries, and a cubic theta(t) = t^3 sampled with its rates is reproduced exactly). Tolerances: round-off."""
    lin = _with_drive({"axis": [0.0, 0.0, 2.0], "t_s": [0.0, 2.0, 5.0], "rate_radps": [0.0, 1.0, 1.0]}).hub_drive
    assert lin.axis == (0.0, 0.0, 1.0)
    assert lin.angle_rate_accel(1.0) == pytest.approx((0.25, 0.5, 0.5))
    assert lin.angle_rate_accel(6.0) == pytest.approx((1.0 + 3.0 + 1.0, 1.0, 0.0))
    ts = [0.0, 0.5, 1.2, 1.5]
    cubic = _with_drive(
        {"axis": [0.0, 0.0, 1.0], "t_s": ts, "angle_rad": [t**3 for t in ts], "rate_radps": [3 * t * t for t in ts]},
        output={"duration_s": 1.5, "step_s": 0.05},
    ).hub_drive
    for t in np.linspace(0.0, 1.499, 17):
        assert cubic.angle_rate_accel(t) == pytest.approx((t**3, 3 * t * t, 6 * t), abs=1e-12)


@pytest.mark.parametrize(
    ("drive", "extra", "key"),
    [
        ({"axis": [0.0, 0.0, 1.0]}, {}, "hub_drive.spinup_rate_radps"),
        ({"axis": [0.0, 0.0, 0.0], "spinup_rate_radps": 1.0, "spinup_time_s": 1.0}, {}, "hub_drive.axis"),
        ({"axis": [0.0, 0.0, 1.0], "spinup_rate_radps": 6.0, "spinup_time_s": 0.1}, {}, "hub_drive.spinup_time_s"),
        ({"axis": [0.0, 0.0, 1.0], "t_s": [0.0, 1.0], "angle_rad": [0.0, 1.0]}, {}, "hub_drive.rate_radps"),
        ({"axis": [0.0, 0.0, 1.0], "t_s": [1.0, 2.0], "rate_radps": [0.0, 1.0]}, {}, "hub_drive.t_s"),
        (
            {"axis": [0.0, 0.0, 1.0], "spinup_rate_radps": 1.0, "spinup_time_s": 1.0},
            {"initial": {"pitch_rate_radps": 0.1}},
            "initial.pitch_rate_radps",
        ),
    ],
)
def test_invalid_drives_are_refused_naming_the_key(drive, extra, key):
    """A drive without a profile, a zero axis, a too fast spin-up (120 rad/s^2 > 100), a table without rates, one not
    starting at 0 and an initial rate given with a drive are refused, each naming the key to change."""
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        _with_drive(drive, **extra)


def test_driven_hub_capability():
    """A [hub_drive] requires `driven_hub`; the built-in models declare it, the Basilisk and example models do not
    (they report such a scenario as not applicable)."""
    from basilisk_model.options import CAPABILITIES as BSK
    from exudyn_model import SPEC as EXU
    from reference_model import SPEC as REF

    sc = _library("literature_kane_spinup")
    assert "driven_hub" in required_capabilities(sc)
    assert "driven_hub" in REF.capabilities and "driven_hub" in EXU.capabilities
    assert "driven_hub" not in BSK


# --------------------------------------------------------------------------- Kane, Ryan & Banerjee (1987)
@pytest.fixture(scope="module")
def kane_runs():
    sc = _library("literature_kane_spinup")
    return sc, ref_sim.simulate(sc), exu_sim.simulate(sc)


def test_kane_spinup_bounded_returns_and_models_agree(kane_runs):
    """The spin-up with the geometrically right theory: the in-plane tip deflection lags by a bounded peak (here
    0.575 m at t = 6.75 s in the reference model; the paper's figure is not checked, docs/literature.md) during the
    spin-up and returns toward zero once the rate is held (|v| < 1 % of the peak over the last 15 s: the residual free
    vibration). The two models agree to 2 % of the peak over the whole run (measured 0.7 %, 4 mm: 2 modes against
    8 elements) and the hub follows the prescribed angle (both models' hub rate is theta' to the Exudyn integrator's
    velocity error, 1e-4 relative). The drive torques agree to 5 % of their peak (measured 0.5 %; the joint
    reaction is the more discretisation-sensitive quantity)."""
    sc, ref, exu = kane_runs
    t = ref.t_s.to_numpy()
    v_ref, v_exu = ref.boom1_tip_v_m.to_numpy(), exu.boom1_tip_v_m.to_numpy()
    peak = np.abs(v_ref).max()
    assert 0.3 < peak < 1.0
    assert np.abs(v_ref[t > 15.0]).max() < 0.01 * peak
    assert np.abs(v_exu[t > 15.0]).max() < 0.02 * peak
    assert np.abs(v_ref - v_exu).max() < 0.02 * peak
    theta_dot = np.array([sc.hub_drive.angle_rate_accel(x)[1] for x in t])
    assert np.abs(ref.omega_z_radps.to_numpy() - theta_dot).max() < 1e-12
    assert np.abs(exu.omega_z_radps.to_numpy() - theta_dot).max() < 2e-3 * 6.0
    tq_ref, tq_exu = ref.ref_hub_torque_z_Nm.to_numpy(), exu.exu_hub_torque_z_Nm.to_numpy()
    assert np.abs(tq_ref - tq_exu).max() < 0.05 * np.abs(tq_ref).max()


def test_kane_spinup_without_foreshortening_diverges(kane_runs):
    """Without the foreshortening (geometric stiffening) terms the in-plane frequency falls as
    omega^2 = omega_0^2 - Omega^2, and the beam diverges once the rate passes omega_0 = 3.80 rad/s: the classic
    failure of the linear theory that Kane et al. (1987) exposed. The reference model stops (deflection beyond half
    the length) after the rate passes omega_0, with the tip beyond 5 x the correct peak."""
    _, ref, _ = kane_runs
    correct_peak = np.abs(ref.boom1_tip_v_m.to_numpy()).max()
    sc = _library("literature_kane_spinup_no_stiffening")
    with pytest.raises(ref_sim.ReferenceModelError) as info:
        ref_sim.simulate(sc)
    err = info.value
    omega0 = 1.8751**2 * math.sqrt(14000.0 / 1.2) / 10.0**2
    t_cross = next(t for t in np.arange(0, 15, 0.001) if sc.hub_drive.angle_rate_accel(t)[1] > omega0)
    assert err.t_s > t_cross
    assert np.abs(err.partial.boom1_tip_v_m.to_numpy()).max() > 5.0 * correct_peak


# --------------------------------------------------------------------------- centrifugal stiffening
def _zero_crossing_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Angular frequency from the mean spacing of the upward zero crossings (linearly interpolated)."""
    k = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    tc = t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
    return 2.0 * math.pi * (len(tc) - 1) / (tc[-1] - tc[0])


@pytest.mark.parametrize("model", ["reference", "exudyn"])
def test_constant_rate_stiffening_follows_southwell(model):
    """A 10 m cantilever on a hub driven at a constant Omega = 3 rad/s (Omega / sqrt(EI / rho L^4) = 2.8), released
    from a 1 % first-mode deflection in both planes: the flapping (out-of-plane) frequency follows Southwell's
    omega^2 = omega_0^2 + k Omega^2, k = 1.193 for the first mode of a uniform cantilever rotating about its root,
    and the lead-lag (in-plane) one omega^2 = omega_0^2 + (k - 1) Omega^2. Tolerance 1 %: Southwell's form with a
    constant k is within 0.2 % of the exact rotating-beam eigenvalue at this rate, the frequency read from ~12 zero
    crossings to ~0.3 %, and the omitted stiffening would be 30 % off (flap) and 10 % (lag)."""
    sc = _with_drive(
        {"axis": [0.0, 0.0, 1.0], "t_s": [0.0, 1.0], "rate_radps": [3.0, 3.0]},
        output={"duration_s": 16.0, "step_s": 0.01},
    )
    data = dict(sc.raw)
    data["booms"] = [dict(data["booms"][0], tip_v_initial_fraction=0.01, tip_w_initial_fraction=0.01)]
    if model == "reference":
        data["reference"] = {"modes_per_direction": 4}
    sc = Scenario.from_dict(data)
    df = (ref_sim if model == "reference" else exu_sim).simulate(sc)
    t = df.t_s.to_numpy()
    omega0_sq = (1.8751**2 * math.sqrt(14000.0 / 1.2) / 100.0) ** 2
    W = 3.0
    flap = _zero_crossing_frequency(t, df.boom1_tip_w_m.to_numpy())
    lag = _zero_crossing_frequency(t, df.boom1_tip_v_m.to_numpy())
    assert flap == pytest.approx(math.sqrt(omega0_sq + SOUTHWELL_K1 * W * W), rel=0.01)
    assert lag == pytest.approx(math.sqrt(omega0_sq + (SOUTHWELL_K1 - 1.0) * W * W), rel=0.01)


# --------------------------------------------------------------------------- extrusion from a rotating base
def test_extrusion_from_rotating_base_models_agree():
    """A beam extruded at 1 m/s from a base turning at 2 rad/s (after Banerjee & Kane 1989), both models: the Coriolis
    load 2 rho Omega U bends it in the plane of rotation during the extrusion, and the stop at 10 m (t = 8 s) starts
    a free vibration of ~0.4 m. The models agree to 5 % of the peak tip deflection (measured 2.5 %, 10 mm: element
    births against the modes of the deployed length; the scenario's criterion is the default 10 % normalized),
    follow the same length and the same prescribed hub angle."""
    sc = _library("literature_extrusion_rotating_base_1p0")
    ref, exu = ref_sim.simulate(sc), exu_sim.simulate(sc)
    v_ref, v_exu = ref.boom1_tip_v_m.to_numpy(), exu.boom1_tip_v_m.to_numpy()
    peak = np.abs(v_ref).max()
    assert 0.2 < peak < 0.8
    assert np.abs(v_ref - v_exu).max() < 0.05 * peak
    assert np.abs(ref.boom1_length_m.to_numpy() - exu.boom1_length_m.to_numpy()).max() < 1e-9
    assert np.abs(np.unwrap(ref.pitch_rad.to_numpy()) - np.unwrap(exu.pitch_rad.to_numpy())).max() < 1e-6


# --------------------------------------------------------------------------- gravity, a skewed axis, a light hub
def test_driven_hub_with_gravity_skew_axis_light_hub_deploying_models_agree():
    """The extrusion at 1 m/s with everything a driven hub meets in a spacecraft: gravity on in a 500 km orbit, a
    skewed drive axis (0.3, 1, 0.2) at 0.5 rad/s, a 30 deg initial roll, the boom attached off the hub CM, and a
    light (50 kg) hub that the boom's reaction moves. Both models follow the prescribed attitude (the angles against
    the orbital frame agree to 1e-8 rad: the constraint and the prescription are the same), the tips agree to 5 %
    of their peak (measured 2.3 % in v, 2.6 % in w) and the angular momentum to 1 % of |H| (measured 0.3 %). The
    Exudyn model's linear-momentum restoration after its element splits keeps the system CM on the orbit point
    (measured 0.25 mm, against 3.5 m of boom reach change; a restoration that also turned the hub would fight the
    drive)."""
    sc = _library(
        "literature_extrusion_rotating_base_1p0",
        [
            "orbit.gravity=true",
            "orbit.perigee_altitude_m=5e5",
            "hub.mass_kg=50.0",
            "hub.inertia_kgm2=[10.0, 10.0, 10.0]",
            "hub_drive.axis=[0.3, 1.0, 0.2]",
            "hub_drive.rate_radps=[0.5, 0.5]",
            "booms.1.normal=[0.0, 1.0, 0.0]",
            "booms.1.attach_m=[0.3, 0.0, 0.1]",
            "initial.roll_deg=30.0",
        ],
    )
    assert {"driven_hub", "gravity_gradient_on_booms", "deployment"} <= required_capabilities(sc)
    ref, exu = ref_sim.simulate(sc), exu_sim.simulate(sc)
    for angle in ("roll_rad", "yaw_rad", "pitch_rad"):
        assert np.abs(ref[angle].to_numpy() - exu[angle].to_numpy()).max() < 1e-8
    for tip in ("boom1_tip_v_m", "boom1_tip_w_m"):
        peak = np.abs(ref[tip].to_numpy()).max()
        assert peak > 0.05
        assert np.abs(ref[tip].to_numpy() - exu[tip].to_numpy()).max() < 0.05 * peak
    H_ref = ref[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    H_exu = exu[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.abs(H_ref - H_exu).max() < 0.01 * np.linalg.norm(H_ref, axis=1).max()
    assert exu.exu_cm_offset_m.abs().max() < 1e-3


@pytest.mark.exudyn
def test_literature_suite_validates_at_coarse_setting(tmp_path):
    """The literature problems (Kane's spin-up, the extrusion from a rotating base at two rates) and the six-boom
    general configuration over its first 450 s (suite ``literature-coarse``) run in both models and meet their own
    criteria (reasons in the TOMLs; nothing relaxed for the coarse run but the six-boom frequency, optional there
    with its reason). The six-boom window holds the damper start at 100 s and the stops at 360 and 380 s, where a
    rate-jump reaction on the wrong body (the whole model instead of the hub, as Exudyn had it) left the tips
    20-60x too small: this is the CI check of that."""
    pytest.importorskip("exudyn")
    import json

    from comparisons.cli import main
    from scenarios.suites import suite

    out = tmp_path / "literature"
    args = ["--out", str(out), "--no-recording", "--no-plots", "--quiet", "--workers", "0"]
    rc = main(["validate", "--suite", "literature-coarse", *args])
    results = json.loads((out / "metrics.json").read_text())["scenarios"]
    assert set(results) == {e.name for e in suite("literature-coarse")}
    failed = {n: (r["verdict"], r["worst_channel"], r["error"]) for n, r in results.items() if r["verdict"] != "pass"}
    assert not failed and rc == 0
